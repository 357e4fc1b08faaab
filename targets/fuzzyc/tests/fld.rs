//! `fuzzyc eval --data`: fuzzylite's FLD data in and out, checked against
//! fuzzylite itself on the FLL the compiler writes.

use std::path::Path;
use std::process::{Command, Output};

fn fuzzyc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fuzzyc"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .env("NO_COLOR", "1")
        .output()
        .expect("run fuzzyc")
}

fn rows(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .skip(1)
        .map(|l| l.split_whitespace().map(|w| w.parse().unwrap()).collect())
        .collect()
}

#[test]
fn eval_data_equals_fuzzylite_on_its_own_fld() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fld");
    std::fs::create_dir_all(&dir).unwrap();
    for name in ["p3dx", "avoid", "p3dx-5x5"] {
        let sub = dir.join(name);
        let _ = std::fs::remove_dir_all(&sub);
        let d = sub.to_str().unwrap();
        let o = fuzzyc(&[
            "build",
            &format!("examples/{name}.fz"),
            "--target",
            "fll",
            "-o",
            d,
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        // One file, named after the controller.
        let fll = std::fs::read_dir(&sub)
            .unwrap()
            .next()
            .unwrap()
            .unwrap()
            .path();
        let reference = dir.join(format!("{name}-ref.fld"));
        let run = Command::new("fuzzylite")
            .arg("-i")
            .arg(&fll)
            .args(["-of", "fld", "-decimals", "9", "-values", "30", "-o"])
            .arg(&reference)
            .output()
            .expect("fuzzylite is not installed (Debian package `fuzzylite`; scripts/test.sh installs it)");
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let ours = dir.join(format!("{name}-ours.fld"));
        let o = fuzzyc(&[
            "eval",
            &format!("examples/{name}.fz"),
            "--data",
            reference.to_str().unwrap(),
            "-o",
            ours.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let (want, got) = (
            std::fs::read_to_string(&reference).unwrap(),
            std::fs::read_to_string(&ours).unwrap(),
        );
        assert_eq!(
            want.lines().next(),
            got.lines().next(),
            "{name}: the header"
        );
        let (want, got) = (rows(&want), rows(&got));
        assert!(want.len() >= 900, "{name}: {} rows", want.len());
        assert_eq!(want.len(), got.len(), "{name}");
        for (w, g) in want.iter().zip(&got) {
            for (a, b) in w.iter().zip(g) {
                assert!(
                    (a - b).abs() <= 1e-6 * a.abs().max(1.0),
                    "{name}: {w:?} vs {g:?}"
                );
            }
        }
    }
}

#[test]
fn a_malformed_fld_is_refused_at_its_line_and_column() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fld-bad");
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.fld");
    std::fs::write(&bad, "e de\n1 2\n3 x4\n").unwrap();
    let o = fuzzyc(&["eval", "examples/p3dx.fz", "--data", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.fld:3:3: `x4` is not a number"), "{err}");
    let missing = dir.join("missing.fld");
    std::fs::write(&missing, "e speed\n1 2\n").unwrap();
    let o = fuzzyc(&[
        "eval",
        "examples/p3dx.fz",
        "--data",
        missing.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("no column is named after input `de`"), "{err}");
}

//! `fuzzyc compare` regenerates `docs/control.md`, and the tuned follower
//! meets the goal docs and README state: `fuzzyc sim examples/p3dx-tuned.fz
//! --path … --start …` with no other option settles within 20 s to
//! RMS |e| ≤ 10 mm with no more than 150 mm of overshoot on the 1 m and
//! 1.5 m circles from inside and outside and on the Fig. 9 ellipse, and
//! settles on the Fig. 10 polyline.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fuzzy-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// `fuzzyc compare --out DIR` writes the figures and a `control.md` equal
/// to the committed one; `BLESS_CONTROL=1` rewrites `docs/` instead.
#[test]
fn fuzzyc_compare_regenerates_the_committed_docs() {
    let bless = std::env::var_os("BLESS_CONTROL").is_some();
    let out = if bless {
        root().join("docs")
    } else {
        temp_dir("compare")
    };
    let o = Command::new(env!("CARGO_BIN_EXE_fuzzyc"))
        .args(["compare", "--out"])
        .arg(&out)
        .current_dir(root())
        .output()
        .expect("run fuzzyc compare");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    assert!(
        stderr.contains("running examples/p3dx-tuned.fz on 16 scenarios"),
        "progress on stderr: {stderr}"
    );
    for f in [
        "control-fig7-circle-outside.svg",
        "control-fig8-circle-inside.svg",
        "control-fig9-ellipse.svg",
        "control-fig10-polyline.svg",
    ] {
        let svg = std::fs::read_to_string(out.join(f)).unwrap();
        assert!(
            svg.contains("target path") && svg.contains("examples/p3dx-tuned.fz"),
            "{f}"
        );
    }
    let md = std::fs::read_to_string(out.join("control.md")).unwrap();
    let committed = std::fs::read_to_string(root().join("docs/control.md")).unwrap_or_default();
    assert!(
        md == committed,
        "docs/control.md is out of date: run `fuzzyc compare --out docs` \
         (or BLESS_CONTROL=1 cargo test -p fuzzyc --test compare) and commit docs/"
    );
    if !bless {
        let _ = std::fs::remove_dir_all(&out);
    }
}

/// One `fuzzyc sim` run's settling time (None: not settled), RMS and
/// overshoot, read from its summary.
fn sim(path: &str, start: &str) -> (Option<f32>, f32, f32) {
    let out = temp_dir("compare-sim");
    let o = Command::new(env!("CARGO_BIN_EXE_fuzzyc"))
        .args([
            "sim",
            "examples/p3dx-tuned.fz",
            "--path",
            path,
            "--start",
            start,
        ])
        .arg("--out")
        .arg(&out)
        .current_dir(root())
        .output()
        .expect("run fuzzyc sim");
    let _ = std::fs::remove_dir_all(&out);
    let text = String::from_utf8_lossy(&o.stdout).to_string();
    assert_eq!(o.status.code(), Some(0), "{text}");
    let value = |label: &str| -> Option<f32> {
        let line = text.lines().find(|l| l.starts_with(label))?;
        line[label.len()..].split_whitespace().next()?.parse().ok()
    };
    (
        value("settling time"),
        value("RMS |e| settled").expect("RMS line"),
        value("overshoot").expect("overshoot line"),
    )
}

#[test]
fn the_tuned_follower_meets_its_goal_with_sim_defaults() {
    let runs = [
        ("circle:0,0,1500", "2500,0,90"),
        ("circle:0,0,1500", "1000,0,90"),
        ("circle:0,0,1000", "1500,0,90"),
        ("circle:0,0,1000", "500,0,90"),
        ("ellipse:-1200,0,1200,0,4000", "2500,0,90"),
    ];
    for (path, start) in runs {
        let (settling, rms, overshoot) = sim(path, start);
        let t = settling.unwrap_or_else(|| panic!("{path} from {start}: not settled"));
        assert!(
            t <= 20.0 && rms <= 10.0 && overshoot <= 150.0,
            "{path} from {start}: settling {t} s, RMS {rms} mm, overshoot {overshoot} mm"
        );
    }
    let (settling, rms, _) = sim("polyline:docs/fig10-path.csv", "-500,-400,0");
    assert!(
        settling.is_some(),
        "the Fig. 10 polyline settles (RMS {rms})"
    );
}

//! Every command on fuzzylite's FLL and MATLAB's FIS: an engine in the
//! fixed-point class compiles and simulates as its `.fz` does; one outside
//! it is evaluated, plotted and converted, and refused by the fixed-point
//! back ends with its first feature outside the class, at its line and
//! column.

use std::path::Path;
use std::process::{Command, Output};

const EXAMPLES: &str = "/usr/share/doc/fuzzylite/examples";

fn fuzzyc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fuzzyc"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .env("NO_COLOR", "1")
        .output()
        .expect("run fuzzyc")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn tipper(ext: &str) -> String {
    let p = format!("{EXAMPLES}/hybrid/tipper.{ext}");
    assert!(
        Path::new(&p).exists(),
        "{p} is missing: install Debian's `fuzzylite` package (scripts/test.sh does)"
    );
    p
}

#[test]
fn the_papers_controller_as_fll_compiles_and_simulates_as_its_fz() {
    let fll = "examples/p3dx-export.fll";
    let o = fuzzyc(&["check", fll]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        !text(&o).contains("outside the fixed-point class"),
        "{}",
        text(&o)
    );
    // The same C, but for the file name in its header comment.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("formats-c");
    let c = |file: &str, sub: &str| {
        let d = dir.join(sub);
        let o = fuzzyc(&[
            "build",
            file,
            "--target",
            "c",
            "--strategy",
            "inline",
            "-o",
            d.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", text(&o));
        std::fs::read_to_string(d.join("p3dx.c"))
            .unwrap()
            .replace(file, "FILE")
    };
    assert_eq!(c(fll, "fll"), c("examples/p3dx.fz", "fz"));
    // The simulator gives the same run.
    let sim = |file: &str| {
        let out = dir.join(format!("sim-{}", file.replace('/', "-")));
        let o = fuzzyc(&[
            "sim",
            file,
            "--path",
            "circle:0,0,1000",
            "--seconds",
            "20",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", text(&o));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    assert_eq!(sim(fll), sim("examples/p3dx.fz"));
}

#[test]
fn an_engine_outside_the_fixed_point_class_is_evaluated_and_refused_by_name() {
    for file in [tipper("fll"), tipper("fis")] {
        let o = fuzzyc(&["check", &file]);
        assert!(o.status.success(), "{}", text(&o));
        assert!(
            text(&o).contains(
                "outside the fixed-point class, so fixed-point code by the table strategy only"
            ),
            "{}",
            text(&o)
        );
        let o = fuzzyc(&["eval", &file, "--at", "service=3,food=8"]);
        assert!(o.status.success(), "{}", text(&o));
        // The FLL's Takagi-Sugeno output is fuzzylite 6's weighted average
        // (0.8·5 + 0.2·15 + 0.5·25) / 1.5; a FIS holds one engine type, and
        // fuzzylite reads tipper.fis's second output as a Mamdani one.
        if file.ends_with(".fll") {
            assert!(text(&o).contains("tsTip = 13\n"), "{}", text(&o));
        }
        // Fixed point: NaN defaults have no code, and the inline strategy
        // takes no Mamdani output; the float back end takes the class only.
        for target in ["c", "rust-fixed"] {
            let o = fuzzyc(&["build", &file, "--target", target]);
            assert_eq!(o.status.code(), Some(1), "{}", text(&o));
            assert!(
                text(&o).contains("defaults to NaN (its value where no rule fires), which no integer code stands for"),
                "{}",
                text(&o)
            );
            let o = fuzzyc(&[
                "build",
                &file,
                "--target",
                target,
                "--default",
                "0",
                "--strategy",
                "inline",
            ]);
            assert_eq!(o.status.code(), Some(1), "{}", text(&o));
            assert!(
                text(&o).contains(
                    "the inline strategy takes Takagi–Sugeno and Tsukamoto engines, not the \
                     Centroid defuzzifier of output `mTip`"
                ),
                "{}",
                text(&o)
            );
        }
        let o = fuzzyc(&["build", &file, "--target", "rust-float"]);
        assert_eq!(o.status.code(), Some(1), "{}", text(&o));
        assert!(
            text(&o).contains("is a Triangle (fixed point takes constant terms)"),
            "{}",
            text(&o)
        );
        let o = fuzzyc(&["build", &file, "--target", "fll"]);
        assert!(o.status.success(), "{}", text(&o));
        assert!(
            text(&o).contains("defuzzifier: Centroid 100"),
            "{}",
            text(&o)
        );
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("formats-plot");
        let o = fuzzyc(&[
            "plot",
            &file,
            "--out",
            dir.to_str().unwrap(),
            "--grid",
            "11",
        ]);
        assert!(o.status.success(), "{}", text(&o));
        for svg in [
            "tipper-service-membership.svg",
            "tipper-mTip-membership.svg",
            "tipper-mTip-surface.svg",
        ] {
            let s = std::fs::read_to_string(dir.join(svg)).unwrap_or_else(|e| panic!("{svg}: {e}"));
            assert!(s.contains("<svg"), "{svg}");
        }
    }
    // The FLL refusals point at the term, and at the output.
    let o = fuzzyc(&["build", &tipper("fll"), "--target", "rust-float"]);
    assert!(text(&o).contains("tipper.fll:27:"), "{}", text(&o));
    let o = fuzzyc(&["build", &tipper("fll"), "--target", "c"]);
    assert!(
        text(&o).contains("tipper.fll:18:1: output `mTip` defaults to NaN"),
        "{}",
        text(&o)
    );
}

#[test]
fn explain_shows_an_engines_rules_and_fuzzy_sets() {
    let o = fuzzyc(&[
        "eval",
        &tipper("fll"),
        "--at",
        "service=3,food=8",
        "--explain",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let t = text(&o);
    for line in [
        "  service: poor=0.8  good=0.2  excellent=0",
        "block `mamdani`: rules fired (3 of 4), degree (weight included):",
        "  0.5      if service is excellent or food is delicious then mTip is generous with 0.5",
        "  tsTip = 13   (WeightedAverage of cheap:0.8 average:0.2 generous:0.5)",
    ] {
        assert!(t.contains(line), "no `{line}` in\n{t}");
    }
}

#[test]
fn a_malformed_fll_or_fis_is_refused_at_its_line_and_column() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("formats-bad");
    std::fs::create_dir_all(&dir).unwrap();
    let fll = dir.join("bad.fll");
    std::fs::write(
        &fll,
        "Engine: bad\nInputVariable: x\n  range: 0 1\n  term: a Triangel 0 1 2\n",
    )
    .unwrap();
    let o = fuzzyc(&["check", fll.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("bad.fll:4:11"), "{}", text(&o));
    assert!(text(&o).contains("Triangel"), "{}", text(&o));
    let fis = dir.join("bad.fis");
    std::fs::write(
        &fis,
        "[System]\nName='bad'\n\n[Input1]\nName='x'\nRange=[0 1]\nMF1='a':'trimff',[0 1 2]\n",
    )
    .unwrap();
    let o = fuzzyc(&["check", fis.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("bad.fis:7:"), "{}", text(&o));
    assert!(text(&o).contains("trimff"), "{}", text(&o));
}

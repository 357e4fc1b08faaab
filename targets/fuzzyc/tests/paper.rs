//! The paper's experiments: `fuzzyc paper` regenerates `docs/`, and the
//! runs show what the docs claim (the printed Table 1 oscillates, the
//! corrected one converges on the circles, fixed point tracks float).

use std::path::{Path, PathBuf};
use std::process::Command;

use fuzzy_targets::lower::Strategy;
use fuzzyc::evaluators::Backend;
use fuzzyc::paper::{Tables, write_paper};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn load(name: &str) -> fuzzy_dsl::ir::Controller {
    let src = std::fs::read_to_string(root().join("examples").join(name)).unwrap();
    fuzzy_dsl::compile(&src).controller.expect("valid example")
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fuzzy-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// `fuzzyc paper` writes every figure and a `paper.md` equal to the
/// committed `docs/paper.md`; `BLESS_PAPER=1` rewrites `docs/` instead.
#[test]
fn fuzzyc_paper_regenerates_the_committed_docs() {
    let bless = std::env::var_os("BLESS_PAPER").is_some();
    let out = if bless {
        root().join("docs")
    } else {
        temp_dir("paper")
    };
    let o = Command::new(env!("CARGO_BIN_EXE_fuzzyc"))
        .args(["paper", "--out"])
        .arg(&out)
        .current_dir(root())
        .output()
        .expect("run fuzzyc paper");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    assert!(
        stderr.contains("running Fig. 10"),
        "progress on stderr: {stderr}"
    );
    for f in [
        "fig7-circle-outside.svg",
        "fig8-circle-inside.svg",
        "fig9-ellipse.svg",
        "fig10-polyline.svg",
    ] {
        let svg = std::fs::read_to_string(out.join(f)).unwrap();
        assert!(svg.contains("target path") && svg.contains("x (m)"), "{f}");
    }
    let e = std::fs::read_to_string(out.join("fig7-error.svg")).unwrap();
    assert!(e.contains("t (s)") && e.contains("Table 1 corrected"));
    let md = std::fs::read_to_string(out.join("paper.md")).unwrap();
    let committed = std::fs::read_to_string(root().join("docs/paper.md")).unwrap_or_default();
    assert!(
        md == committed,
        "docs/paper.md is out of date: run `fuzzyc paper --out docs` \
         (or BLESS_PAPER=1 cargo test -p fuzzyc --test paper) and commit docs/"
    );
    if !bless {
        let _ = std::fs::remove_dir_all(&out);
    }
}

#[test]
fn printed_table_oscillates_corrected_converges_fixed_tracks_float() {
    let (printed, corrected) = (load("p3dx.fz"), load("p3dx-corrected.fz"));
    let dir = temp_dir("paper-metrics");
    let r = write_paper(
        &Tables {
            printed: &printed,
            corrected: &corrected,
        },
        &dir,
        |_| {},
    )
    .unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    for fig in ["fig7-circle-outside", "fig8-circle-inside"] {
        for b in Backend::ALL {
            let p = r.row(fig, "printed", b).unwrap();
            let c = r.row(fig, "corrected", b).unwrap();
            // Table 1 as printed never settles: e swings over more than
            // ±20 cm to the end of the run.
            assert_eq!(p.settling_s, None, "{fig} {b} printed: {p:?}");
            assert!(p.final_spread_mm > 400.0, "{fig} {b} printed: {p:?}");
            // The corrected table settles within a minute onto a steady
            // circle: e still by 2 mm, standing error under 10 cm.
            let t = c.settling_s.expect("corrected settles");
            assert!(t < 60.0 && c.final_spread_mm < 2.0, "{fig} {b}: {c:?}");
            assert!(c.final_mm > 0.0 && c.rms_mm < 100.0, "{fig} {b}: {c:?}");
            assert!(c.rms_mm < p.rms_mm / 2.0, "{fig} {b}");
            // And it goes round: more than 1.5 laps of a 9.4 m circle.
            assert!(c.progress_fraction > 1.5, "{fig} {b}: {c:?}");
        }
    }
    // The fixed-point trajectory stays close to the f32 one over the Fig. 7
    // run: within 1 cm for the inline strategy (0.5 mm/s bound) with either
    // table; within 2 cm for the table strategy (bound 4.9 mm/s under its
    // 6 mm/s tolerance, 13 mm measured) with the corrected table, whose loop
    // is stable.
    let d = |t: &str, s: Strategy| {
        r.fixed_vs_float_mm
            .iter()
            .find(|(tt, b, _)| *tt == t && *b == Backend::Fixed(s))
            .map(|x| x.2)
            .unwrap()
    };
    assert!(d("printed", Strategy::Inline) < 10.0);
    assert!(d("corrected", Strategy::Inline) < 10.0);
    assert!(d("corrected", Strategy::Table) < 20.0);
    // The ellipse and the polyline: the corrected table halves the error.
    for fig in ["fig9-ellipse", "fig10-polyline"] {
        let p = r.row(fig, "printed", Backend::Interp).unwrap();
        let c = r.row(fig, "corrected", Backend::Interp).unwrap();
        assert!(c.rms_mm < p.rms_mm / 2.0, "{fig}: {p:?} vs {c:?}");
    }
    let line = r
        .row("fig10-polyline", "corrected", Backend::Interp)
        .unwrap();
    assert!(line.finished && line.progress_fraction > 0.99, "{line:?}");
}

//! fuzzylite 6 as a peer of the reference interpreter.
//!
//! Every `.fz` controller under `examples/`, and one more written below that
//! uses every shape, product AND and `if` rules over three inputs, is
//! exported with `fuzzy_targets::fll::emit` and evaluated by the `fuzzylite`
//! command (Debian package `fuzzylite`) on a dense grid of inputs: uniform
//! points, every breakpoint exactly, and points beyond each range, fed raw so
//! that fuzzylite's own clamping (`lock-range: true`) is checked too. Each
//! output must agree with `Controller::eval` to 1e-6.
//!
//! fuzzylite compares numbers with a tolerance of 1e-6 (its `macheps`): a
//! rule whose strength is below it does not fire, and an input within it of
//! a breakpoint counts as on the breakpoint. Grid points inside those bands
//! (none, for the controllers here) are left out and counted.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use fuzzy_dsl::ir::Controller;

/// The largest difference allowed between fuzzylite and the interpreter.
const TOLERANCE: f64 = 1e-6;

/// Points this close to fuzzylite's comparison tolerance are ambiguous.
const BAND: f64 = 1e-5;

/// A controller with product AND, every shape (vertical sides and plateaus
/// included), gaps where no rule fires, rules that name only some outputs,
/// and three inputs.
const MIXER: &str = r#"
controller mixer {
    input t: i16 degC in -20.0 ..= 60.0 {
        cold = ramp(10.0, -5.0)
        mild = trap(0.0, 10.0, 20.0, 30.0)
        warm = trap(20.0, 30.0, 30.0, 45.0)
        hot  = rect(40.0, 60.0)
    }
    input h: u8 pct in 0.0 ..= 100.0 {
        dry    = trap(0.0, 0.0, 20.0, 40.0)
        ok     = tri(30.0, 50.0, 70.0)
        wet    = tri(60.0, 80.0, 80.0)
        soaked = rect(90.0, 100.0)
        muggy  = ramp(55.0, 95.0)
    }
    input w: i16 in -10.0 ..= 10.0 {
        back = trap(-10.0, -7.5, -5.0, -2.5)
        calm = tri(-2.5, 0.0, 2.5)
        gust = ramp(2.5, 7.5)
        any_ = rect(-10.0, 10.0)
    }

    output fan: u8 pct in 0.0 ..= 100.0 { off = 0.0 low = 30.0 mid = 55.5 high = 90.0 }
    output vent: i16 { shut = -1.0 half = 0.5 open = 1.0 }
    default (fan, vent) = (12.5, -0.25);

    and = product;

    if t is cold then fan is off;
    if t is mild and h is ok then fan is low, vent is half;
    if t is mild and h is wet and w is calm then fan is mid;
    if t is warm and h is dry then fan is low, vent is shut;
    if t is warm and h is muggy and w is gust then fan is high, vent is open;
    if t is hot then fan is high;
    if t is hot and h is soaked and w is back then vent is shut;
    if h is soaked and w is calm then vent is open;
    if w is back and t is warm then vent is half;
    if t is mild and w is any_ and h is muggy then fan is mid;
}
"#;

/// The `fuzzylite` command, after checking that it is there and is version 6.
fn fuzzylite() -> &'static str {
    const INSTALL: &str = "the fuzzylite peer test needs the `fuzzylite` command of fuzzylite 6: \
        install the Debian packages `fuzzylite` and `libfuzzylite-dev` \
        (apt-get install fuzzylite libfuzzylite-dev)";
    let out = Command::new("fuzzylite")
        .arg("--help")
        .output()
        .unwrap_or_else(|e| panic!("{INSTALL}; running `fuzzylite --help` failed: {e}"));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("version: 6."),
        "{INSTALL}; `fuzzylite --help` does not say `version: 6.`:\n{text}"
    );
    "fuzzylite"
}

/// A scratch directory for one controller's files.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("fuzzylite")
        .join(name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn compile(what: &str, src: &str) -> Controller {
    let checked = fuzzy_dsl::compile(src);
    checked
        .controller
        .unwrap_or_else(|| panic!("{what} does not check: {:?}", checked.diagnostics))
}

/// Every `.fz` file under `examples/`, in a stable order.
fn examples() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                if path.file_name().is_some_and(|n| n != "target") {
                    walk(&path, out);
                }
            } else if path.extension().is_some_and(|e| e == "fz") {
                out.push(path);
            }
        }
    }
    let mut out = Vec::new();
    walk(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples"),
        &mut out,
    );
    out.sort();
    out
}

/// Every breakpoint of every term of input `k`, in or out of its range.
fn shape_breakpoints(c: &Controller, k: usize) -> Vec<f64> {
    c.inputs[k]
        .terms
        .iter()
        .flat_map(|t| t.shape.breakpoints())
        .collect()
}

/// The values fed for input `k`: `n` uniform points over the range (snapped
/// to a breakpoint they miss by rounding only), every breakpoint, and points
/// beyond both ends.
fn axis(c: &Controller, k: usize, n: usize) -> Vec<f64> {
    let input = &c.inputs[k];
    let (lo, hi) = (input.lo, input.hi);
    let span = hi - lo;
    let mut bps = shape_breakpoints(c, k);
    bps.extend([lo, hi]);
    let mut v: Vec<f64> = (0..n)
        .map(|i| {
            let x = lo + span * i as f64 / (n - 1) as f64;
            bps.iter()
                .copied()
                .find(|b| (x - b).abs() <= 1e-9 * span)
                .unwrap_or(x)
        })
        .collect();
    v.extend(&bps);
    v.extend([lo - span / 4.0, lo - 1.0, hi + 1.0, hi + span / 4.0]);
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// Every combination of the axes.
fn grid(axes: &[Vec<f64>]) -> Vec<Vec<f64>> {
    axes.iter().fold(vec![vec![]], |acc, axis| {
        acc.iter()
            .flat_map(|p| {
                axis.iter().map(move |&x| {
                    let mut q = p.clone();
                    q.push(x);
                    q
                })
            })
            .collect()
    })
}

/// Whether fuzzylite's tolerant comparisons may legitimately decide `p`
/// differently: an input near (not on) a breakpoint, or a rule strength that
/// is positive but near zero.
fn ambiguous(c: &Controller, p: &[f64]) -> bool {
    let ex = c.explain(p);
    let near_breakpoint = ex.inputs.iter().enumerate().any(|(k, &x)| {
        shape_breakpoints(c, k)
            .iter()
            .any(|&b| x != b && (x - b).abs() < BAND)
    });
    near_breakpoint || ex.strengths.iter().any(|&z| z > 0.0 && z < BAND)
}

/// What one peer run measured.
struct Report {
    compared: usize,
    skipped: usize,
    max_diff: Vec<f64>,
    failures: Vec<String>,
}

/// Exports `c` and has fuzzylite evaluate it at `points` (fed as they are):
/// one row of outputs per point.
fn evaluate(label: &str, c: &Controller, points: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let exe = fuzzylite();
    let fll = fuzzy_targets::fll::emit(c);
    let dir = scratch(label);
    let engine = dir.join(format!("{}.fll", c.name));
    let data = dir.join(format!("{}.in.fld", c.name));
    let result = dir.join(format!("{}.out.fld", c.name));
    std::fs::write(&engine, &fll).unwrap();
    let _ = std::fs::remove_file(&result);
    let mut text = String::new();
    for p in points {
        let row: Vec<String> = p.iter().map(|x| format!("{x:?}")).collect();
        writeln!(text, "{}", row.join(" ")).unwrap();
    }
    std::fs::write(&data, text).unwrap();

    let out = Command::new(exe)
        .arg("-i")
        .arg(&engine)
        .args(["-if", "fll", "-of", "fld", "-d"])
        .arg(&data)
        .arg("-o")
        .arg(&result)
        .args(["-decimals", "17", "-dheader", "true", "-dinputs", "true"])
        .output()
        .expect("run fuzzylite");
    // fuzzylite reports errors on its output and still exits with 0.
    let said = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.status.success() && said.trim().is_empty(),
        "{label}: fuzzylite failed on {} ({}):\n{said}",
        engine.display(),
        out.status
    );

    let got = std::fs::read_to_string(&result)
        .unwrap_or_else(|e| panic!("{label}: no {} from fuzzylite: {e}", result.display()));
    let mut lines = got.lines();
    let names: Vec<&str> = fll
        .lines()
        .filter_map(|l| {
            l.strip_prefix("InputVariable: ")
                .or_else(|| l.strip_prefix("OutputVariable: "))
        })
        .collect();
    let header: Vec<&str> = lines.next().unwrap_or("").split_whitespace().collect();
    assert_eq!(header, names, "{label}: fuzzylite's columns");
    let rows: Vec<&str> = lines.filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(
        rows.len(),
        points.len(),
        "{label}: fuzzylite evaluated {} of {} points",
        rows.len(),
        points.len()
    );
    let ni = c.inputs.len();
    points
        .iter()
        .zip(rows)
        .map(|(p, row)| {
            let vals: Vec<f64> = row
                .split_whitespace()
                .map(|s| {
                    s.parse()
                        .unwrap_or_else(|_| panic!("{label}: `{s}` in `{row}`"))
                })
                .collect();
            assert_eq!(vals.len(), ni + c.outputs.len(), "{label}: row `{row}`");
            for (x, echoed) in p.iter().zip(&vals) {
                assert!(
                    (x - echoed).abs() <= 1e-9 * x.abs().max(1.0),
                    "{label}: fuzzylite read {x} as {echoed}"
                );
            }
            vals[ni..].to_vec()
        })
        .collect()
}

/// Has fuzzylite evaluate `c` on the grid with `n` uniform points per axis
/// and compares with the interpreter.
fn peer(label: &str, c: &Controller, n: usize) -> Report {
    let axes: Vec<Vec<f64>> = (0..c.inputs.len()).map(|k| axis(c, k, n)).collect();
    let points = grid(&axes);
    let theirs = evaluate(label, c, &points);
    let no = c.outputs.len();
    let mut report = Report {
        compared: 0,
        skipped: 0,
        max_diff: vec![0.0; no],
        failures: Vec::new(),
    };
    for (p, vals) in points.iter().zip(&theirs) {
        if ambiguous(c, p) {
            report.skipped += 1;
            continue;
        }
        report.compared += 1;
        let ours = c.eval(p);
        for (o, (&a, &b)) in ours.iter().zip(vals).enumerate() {
            // A NaN from either side counts as an infinite difference.
            let d = if a.is_nan() || b.is_nan() {
                f64::INFINITY
            } else {
                (a - b).abs()
            };
            report.max_diff[o] = report.max_diff[o].max(d);
            if d > TOLERANCE && report.failures.len() < 12 {
                report.failures.push(format!(
                    "{label}: at {p:?} {} is {a} here, {b} in fuzzylite ({:?})",
                    c.outputs[o].name,
                    c.explain(p)
                ));
            }
        }
    }
    let diffs: Vec<String> = c
        .outputs
        .iter()
        .zip(&report.max_diff)
        .map(|(o, d)| format!("{} {d:e}", o.name))
        .collect();
    println!(
        "{label}: {} points compared, {} left out near fuzzylite's tolerance; max |difference|: {}",
        report.compared,
        report.skipped,
        diffs.join(", ")
    );
    report
}

/// Fails with every disagreement found.
fn assert_agrees(label: &str, r: &Report) {
    assert!(
        r.failures.is_empty(),
        "fuzzylite disagrees with the interpreter:\n{}",
        r.failures.join("\n")
    );
    assert!(
        r.skipped * 100 <= r.compared,
        "{label}: {} of {} points left out as ambiguous: move the grid",
        r.skipped,
        r.compared + r.skipped
    );
}

fn uniform_points(inputs: usize) -> usize {
    match inputs {
        0 | 1 => 401,
        2 => 41,
        3 => 21,
        _ => 7,
    }
}

#[test]
fn examples_agree_with_fuzzylite() {
    let files = examples();
    assert!(
        files.iter().any(|f| f.ends_with("p3dx.fz")),
        "examples/p3dx.fz not found among {files:?}"
    );
    for file in files {
        let label = file.file_name().unwrap().to_string_lossy().into_owned();
        let c = compile(&label, &std::fs::read_to_string(&file).unwrap());
        let r = peer(&label, &c, uniform_points(c.inputs.len()));
        assert_agrees(&label, &r);
    }
}

#[test]
fn every_shape_and_product_agree_with_fuzzylite() {
    let c = compile("mixer", MIXER);
    let r = peer("mixer", &c, uniform_points(c.inputs.len()));
    assert_agrees("mixer", &r);
    assert_eq!(r.skipped, 0);
}

#[test]
fn mixer_exercises_what_it_claims() {
    use fuzzy_dsl::ir::{And, Shape};
    let c = compile("mixer", MIXER);
    assert_eq!(c.and, And::Product);
    assert_eq!(c.inputs.len(), 3);
    let shapes: Vec<Shape> = c
        .inputs
        .iter()
        .flat_map(|i| i.terms.iter().map(|t| t.shape))
        .collect();
    assert!(shapes.iter().any(|s| matches!(s, Shape::Triangle { .. })));
    assert!(shapes.iter().any(|s| matches!(s, Shape::Trapezoid { .. })));
    assert!(shapes.iter().any(|s| matches!(s, Shape::Rectangle { .. })));
    assert!(
        shapes
            .iter()
            .any(|s| matches!(s, Shape::Ramp { from, to } if from > to))
    );
    assert!(
        shapes
            .iter()
            .any(|s| matches!(s, Shape::Ramp { from, to } if from < to))
    );
    assert!(shapes.iter().any(Shape::is_discontinuous));
    assert!(c.rules.iter().any(|r| r.antecedent.len() == 3));
    // Some grid points reach the defaults, others a blend of several rules.
    let axes: Vec<Vec<f64>> = (0..3).map(|k| axis(&c, k, 21)).collect();
    let points = grid(&axes);
    for o in 0..c.outputs.len() {
        let sums: Vec<f64> = points.iter().map(|p| c.explain(p).sums[o]).collect();
        assert!(sums.contains(&0.0), "output {o} never defaults");
        assert!(sums.iter().any(|&s| s > 0.0), "output {o} never fires");
    }
}

/// The one place fuzzylite and the interpreter part ways, which is why
/// [`ambiguous`] points are left out: a rule weaker than fuzzylite's
/// tolerance does not fire, so the output falls back to its default.
#[test]
fn fuzzylite_ignores_rules_weaker_than_its_tolerance() {
    let c = compile(
        "faint",
        r#"
        controller faint {
            input x: i16 in 0.0 ..= 1.0 { up = ramp(0.0, 1.0) }
            output y: i16 { one = 1.0 }
            default y = -1.0;
            if x is up then y is one;
        }
        "#,
    );
    let points = [vec![5e-7], vec![2e-6], vec![0.5]];
    let theirs = evaluate("faint", &c, &points);
    assert_eq!(c.eval(&points[0]), [1.0]);
    assert_eq!(theirs[0], [-1.0], "a strength of 5e-7 fires in fuzzylite");
    assert!(ambiguous(&c, &points[0]));
    for (p, t) in points[1..].iter().zip(&theirs[1..]) {
        assert_eq!(c.eval(p), *t);
    }
}

//! The inline strategy for engines: fuzzylite's Takagi–Sugeno and
//! Tsukamoto examples, and synthetic engines of three and four inputs
//! whose generated C agrees bit-exactly with the plan.

use std::path::{Path, PathBuf};
use std::process::Command;

use fuzzy_dsl::Format;
use fuzzy_dsl::engine::Engine;

use crate::lower::bound::Rng;
use crate::lower::{
    LowerError, LowerOptions, Method, Model, Plan, Strategy, Unsupported, lower_model,
};

const EXAMPLES: &str = "/usr/share/doc/fuzzylite/examples";

fn read(path: &str) -> Engine {
    let file = Path::new(EXAMPLES).join(path);
    let source = std::fs::read_to_string(&file).unwrap_or_else(|e| {
        panic!(
            "{}: {e}: install the Debian package `fuzzylite` (scripts/test.sh does)",
            file.display()
        )
    });
    Format::Fll
        .read(&source)
        .engine
        .unwrap_or_else(|| panic!("{path}: not read"))
}

fn fz(source: &str) -> Engine {
    let checked = Format::Fz.read(source);
    checked
        .engine
        .unwrap_or_else(|| panic!("not compiled: {:?}", checked.diagnostics))
}

fn inline(m: &Model, tolerance: Option<f64>) -> Result<Plan, LowerError> {
    lower_model(
        m,
        &LowerOptions {
            strategy: Some(Strategy::Inline),
            tolerance,
            rounding: false,
            ..LowerOptions::default()
        },
    )
}

/// The plan at `codes` against the interpreter at the decoded inputs, in
/// output units: within the stated bound.
fn within_bound(m: &Model, plan: &Plan, codes: &[i64], what: &str) {
    let got = plan.eval(codes);
    let x: Vec<f64> = codes.iter().map(|&c| c as f64).collect();
    let mut want = vec![0.0; m.outputs.len()];
    m.eval_into(&x, &mut want);
    for (o, ((g, w), e)) in got.iter().zip(&want).zip(&plan.bound.errors).enumerate() {
        let err = (*g as f64 - w).abs() * m.outputs[o].encoding.scale.abs();
        assert!(
            err <= e.max + 1e-9,
            "{what}: output {o} at {codes:?}: off by {err}, above the stated {}",
            e.max
        );
    }
}

/// Random points of the code domain, with its corners.
fn points(plan: &Plan, n: usize, seed: u64) -> Vec<Vec<i64>> {
    let mut rng = Rng::new(seed);
    let mut v: Vec<Vec<i64>> = (0..n)
        .map(|_| plan.inputs.iter().map(|i| rng.range(i.lo, i.hi)).collect())
        .collect();
    v.push(plan.inputs.iter().map(|i| i.lo).collect());
    v.push(plan.inputs.iter().map(|i| i.hi).collect());
    v
}

/// fuzzylite's Takagi–Sugeno and Tsukamoto examples with the defaults and
/// tolerances `fuzzyc` builds them with (tests/fixed_examples.rs), the
/// largest error measured inline, and whether a table is read.
const CASES: &[(&str, f64, Option<f64>, f64, bool)] = &[
    (
        "takagi-sugeno/ObstacleAvoidance.fll",
        0.0,
        None,
        0.001,
        false,
    ),
    (
        "takagi-sugeno/SimpleDimmer.fll",
        0.5,
        Some(0.3),
        0.001,
        false,
    ),
    (
        "takagi-sugeno/octave/cubic_approximator.fll",
        0.0,
        None,
        0.01,
        false,
    ),
    (
        "takagi-sugeno/octave/heart_disease_risk.fll",
        0.0,
        None,
        0.001,
        false,
    ),
    (
        "takagi-sugeno/octave/linear_tip_calculator.fll",
        0.0,
        None,
        0.001,
        false,
    ),
    (
        "takagi-sugeno/octave/sugeno_tip_calculator.fll",
        0.0,
        None,
        0.005,
        false,
    ),
    ("tsukamoto/tsukamoto.fll", 0.0, Some(0.5), 0.5, true),
];

#[test]
fn fuzzylites_takagi_sugeno_and_tsukamoto_examples_lower_inline_within_their_tolerance() {
    for &(path, default, tolerance, largest, tables) in CASES {
        let e = read(path);
        let m = Model::engine(&e, &vec![Some(default); e.outputs.len()])
            .unwrap_or_else(|err| panic!("{path}: no model: {err}"));
        let plan = inline(&m, tolerance).unwrap_or_else(|err| panic!("{path}: {err}"));
        assert_eq!(plan.strategy, Strategy::Inline, "{path}");
        assert_eq!(plan.bound.method, Method::Exhaustive, "{path}");
        assert!(
            plan.bound.max() <= largest,
            "{path}: bound {} above {largest}",
            plan.bound.max()
        );
        assert_eq!(plan.table_bytes() > 0, tables, "{path}: {}", plan.summary);
        for p in points(&plan, 2000, 7) {
            within_bound(&m, &plan, &p, path);
        }
        println!(
            "{path}: bound {:?}, {} table bytes, cost {}: {}",
            plan.bound.errors.iter().map(|e| e.max).collect::<Vec<_>>(),
            plan.table_bytes(),
            plan.program.cost(),
            plan.summary
        );
    }
}

#[test]
fn engines_outside_takagi_sugeno_and_tsukamoto_are_refused_by_name() {
    for (path, words) in [
        (
            "mamdani/SimpleDimmer.fll",
            "the Centroid defuzzifier of output `Power`",
        ),
        (
            "takagi-sugeno/approximation.fll",
            "the Function term `fx` of output `trueFx`",
        ),
        ("mamdani/SimpleDimmerChained.fll", "Mamdani"),
    ] {
        let e = read(path);
        let err = super::supports(&e).expect_err(path);
        let text = err.to_string();
        assert!(text.contains(words), "{path}: {text}");
        assert!(text.contains("the table strategy"), "{path}: {text}");
        assert!(
            matches!(
                err,
                LowerError::Unsupported(Unsupported::EngineInline { .. })
            ),
            "{path}"
        );
    }
}

/// A Takagi–Sugeno engine of three inputs: Gaussian and Bell terms, a
/// Linear and two Constant terms, product `and`, a hedge, a weight.
const TS3: &str = "\
controller ts3 {
    input a: u8 in 0.0 ..= 1.0 as 0 ..= 255 {
        L = gaussian(0.0, 0.35)
        H = gaussian(1.0, 0.35)
    }
    input b: u8 in 0.0 ..= 1.0 as 0 ..= 127 {
        L = gaussian(0.0, 0.4)
        H = bell(1.0, 0.5, 2.0)
    }
    input c: u8 in -1.0 ..= 1.0 as 0 ..= 63 {
        N = ramp(1.0, -1.0)
        P = gaussian(1.0, 0.8)
    }
    output y: i16 in -2.0 ..= 2.0 as -20000 ..= 20000 {
        Z = 0.0
        A = linear(1.0, -0.5, 0.25, 0.1)
        B = 1.5
    }
    defuzzifier y = weighted_average(takagi_sugeno);
    default y = 0.0;
    tolerance y = 0.02;
    and = product;
    or = max;
    if a is L and b is L then y is Z;
    if a is H and b is very L then y is A;
    if a is H and b is H or c is P then y is B with 0.75;
    if c is N and a is L then y is A;
}
";

/// A Takagi–Sugeno engine of four inputs, minimum `and`, a weighted sum.
const TS4: &str = "\
controller ts4 {
    input a: u8 in 0.0 ..= 1.0 as 0 ..= 31 { L = gaussian(0.0, 0.5) H = gaussian(1.0, 0.5) }
    input b: u8 in 0.0 ..= 1.0 as 0 ..= 31 { L = gaussian(0.0, 0.5) H = gaussian(1.0, 0.5) }
    input c: u8 in 0.0 ..= 1.0 as 0 ..= 31 { L = tri(-1.0, 0.0, 1.0) H = tri(0.0, 1.0, 2.0) }
    input d: u8 in 0.0 ..= 1.0 as 0 ..= 31 { L = gaussian(0.0, 0.5) H = sigmoid(0.5, 10.0) }
    output y: u16 in 0.0 ..= 4.0 as 0 ..= 4000 {
        One = 1.0
        Two = 2.0
        Lin = linear(0.5, 0.5, 0.5, 0.5, 0.0)
    }
    defuzzifier y = weighted_sum(takagi_sugeno);
    default y = 0.0;
    tolerance y = 0.02;
    and = min;
    if a is L and b is L then y is One;
    if a is H and c is H then y is Two;
    if b is H and d is H then y is Lin;
    if d is L and c is L then y is One;
}
";

fn tool(name: &str, package: &str) -> String {
    let found = Command::new(name).arg("--version").output().is_ok();
    assert!(
        found,
        "`{name}` is missing: install the Debian package `{package}` (scripts/test.sh does)"
    );
    name.to_string()
}

/// A C program reading codes from standard input and printing each
/// evaluation's outputs.
fn harness(plan: &Plan, header: &str) -> String {
    let base = crate::names::c_snake(&plan.name);
    let fields: Vec<String> = plan
        .inputs
        .iter()
        .map(|i| crate::names::c_snake(&i.name))
        .collect();
    let outs: Vec<String> = plan
        .outputs
        .iter()
        .map(|o| crate::names::c_snake(&o.name))
        .collect();
    let n = fields.len();
    let mut s = format!("#include <stdio.h>\n#include \"{header}\"\nint main(void) {{\n");
    s += &format!("    long x[{n}];\n");
    let scans: Vec<String> = (0..n).map(|k| format!("&x[{k}]")).collect();
    s += &format!(
        "    while (scanf(\"{}\", {}) == {n}) {{\n",
        vec!["%ld"; n].join(" "),
        scans.join(", ")
    );
    s += &format!("        {base}_inputs in;\n");
    for (k, f) in fields.iter().enumerate() {
        s += &format!("        in.{f} = x[{k}];\n");
    }
    s += &format!("        {base}_outputs out = {base}_eval(in);\n");
    let args: Vec<String> = outs.iter().map(|o| format!("(long)out.{o}")).collect();
    s += &format!(
        "        printf(\"{}\\n\", {});\n    }}\n    return 0;\n}}\n",
        vec!["%ld"; outs.len()].join(" "),
        args.join(", ")
    );
    s
}

/// Compiles the plan's C strictly with `cc` (and with avr-gcc for the
/// ATmega328P), runs it at `points` and returns its outputs.
fn run_c(plan: &Plan, points: &[Vec<i64>]) -> Vec<Vec<i64>> {
    let files = crate::c::emit(plan, "test.fz");
    let dir: PathBuf = std::env::temp_dir().join(format!(
        "fuzzy-engine-inline-{}-{}",
        std::process::id(),
        plan.name
    ));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(&files.header_name), &files.header).unwrap();
    std::fs::write(dir.join(&files.source_name), &files.source).unwrap();
    std::fs::write(dir.join("main.c"), harness(plan, &files.header_name)).unwrap();
    let strict = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"];
    let avr = Command::new(tool("avr-gcc", "gcc-avr"))
        .args(["-mmcu=atmega328p", "-Os", "-c"])
        .args(strict)
        .arg(dir.join(&files.source_name))
        .arg("-o")
        .arg(dir.join("avr.o"))
        .output()
        .unwrap();
    assert!(
        avr.status.success(),
        "avr-gcc failed:\n{}",
        String::from_utf8_lossy(&avr.stderr)
    );
    let exe = dir.join("eval");
    let out = Command::new(tool("cc", "gcc"))
        .args(strict)
        .args(["-O2", "-o"])
        .arg(&exe)
        .arg(dir.join("main.c"))
        .arg(dir.join(&files.source_name))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "cc failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let input: String = points
        .iter()
        .map(|p| {
            p.iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join(" ")
                + "\n"
        })
        .collect();
    let mut child = Command::new(&exe)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    {
        use std::io::Write;
        child
            .stdin
            .take()
            .unwrap()
            .write_all(input.as_bytes())
            .unwrap();
    }
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success());
    let _ = std::fs::remove_dir_all(&dir);
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| l.split(' ').map(|v| v.parse().unwrap()).collect())
        .collect()
}

#[test]
fn engines_of_three_and_four_inputs_lower_inline_and_their_c_equals_the_plan() {
    for (source, inputs, tables) in [(TS3, 3, 5), (TS4, 4, 6)] {
        let e = fz(source);
        assert_eq!(e.inputs.len(), inputs);
        let m = Model::engine(&e, &[]).unwrap();
        let plan = inline(&m, None).unwrap_or_else(|err| panic!("{}: {err}", e.name));
        assert_eq!(plan.bound.method, Method::Exhaustive, "{}", e.name);
        assert!(plan.bound.max() <= 0.02, "{}: {:?}", e.name, plan.bound);
        assert_eq!(
            plan.program.tables.len(),
            tables,
            "{}: {}",
            e.name,
            plan.summary
        );
        let pts = points(&plan, 3000, 11);
        for p in &pts {
            within_bound(&m, &plan, p, &e.name);
        }
        let got = run_c(&plan, &pts);
        assert_eq!(got.len(), pts.len(), "{}", e.name);
        for (p, g) in pts.iter().zip(&got) {
            assert_eq!(
                g,
                &plan.eval(p),
                "{} at {p:?}: C differs from the plan",
                e.name
            );
        }
        println!(
            "{}: bound {:.4}, {} table bytes, cost {}, {}",
            e.name,
            plan.bound.max(),
            plan.table_bytes(),
            plan.program.cost(),
            plan.summary
        );
    }
}

#[test]
fn auto_takes_inline_for_three_inputs_and_the_cheaper_for_one() {
    let m = Model::engine(&fz(TS3), &[]).unwrap();
    let opts = LowerOptions {
        strategy: Some(Strategy::Auto),
        rounding: false,
        ..LowerOptions::default()
    };
    let plan = lower_model(&m, &opts).unwrap();
    assert_eq!(plan.strategy, Strategy::Inline);
    assert!(
        plan.summary.contains("table: not available"),
        "{}",
        plan.summary
    );
    let e = read("takagi-sugeno/octave/heart_disease_risk.fll");
    let m = Model::engine(&e, &[Some(0.0)]).unwrap();
    let plan = lower_model(&m, &opts).unwrap();
    assert!(plan.summary.starts_with("auto took"), "{}", plan.summary);
    assert!(plan.summary.contains("table: ~"), "{}", plan.summary);
    assert!(plan.summary.contains("inline: ~"), "{}", plan.summary);
}

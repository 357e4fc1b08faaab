//! Integer codes as a user declares them (`in 0.0 ..= 1.0 as 0 ..= 200`):
//! honoured by lowering, stated in the generated code and the JSON report,
//! kept by `convert`, and used by `eval --backend fixed`, whose outputs are
//! within the stated bound of the interpreter; and the refusals of
//! `--default`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn fuzzyc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fuzzyc"))
        .args(args)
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

/// A dimmer outside the fixed-point class (Gaussian terms, a Mamdani
/// output) with the codes declared.
const DIMMER: &str = "\
controller dimmer {
    input light: u8 in 0.0 ..= 1.0 as 0 ..= 200 {
        DARK = gaussian(0.0, 0.25)
        BRIGHT = gaussian(1.0, 0.25)
    }
    output power: u16 in 0.0 ..= 1.0 as 0 ..= 1000 {
        LOW = tri(0.0, 0.25, 0.5)
        HIGH = tri(0.5, 0.75, 1.0)
    }
    defuzzifier power = centroid(100);
    default power = 0.5;
    if light is DARK then power is HIGH;
    if light is BRIGHT then power is LOW;
}
";

fn dir() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("codes");
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn number(s: &str, after: &str) -> f64 {
    let i = s
        .find(after)
        .unwrap_or_else(|| panic!("no `{after}` in:\n{s}"));
    s[i + after.len()..]
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn declared_codes_are_honoured_stated_and_kept() {
    let d = dir();
    let fz = d.join("dimmer.fz");
    std::fs::write(&fz, DIMMER).unwrap();
    let f = fz.to_str().unwrap();
    let out = d.join("out");
    let o = fuzzyc(&[
        "build",
        f,
        "--target",
        "c,rust-fixed,json",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));

    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("dimmer.json")).unwrap()).unwrap();
    let i = &v["inputs"][0];
    assert_eq!(i["codes"], serde_json::json!([0, 200]), "{v}");
    assert_eq!(i["carrier"], "u8");
    assert!((i["scale"].as_f64().unwrap() - 0.005).abs() < 1e-15, "{i}");
    let out0 = &v["outputs"][0];
    assert!(
        (out0["scale"].as_f64().unwrap() - 0.001).abs() < 1e-15,
        "{out0}"
    );
    let table = &v["strategies"][0];
    assert_eq!(table["strategy"], "table");
    let b = &table["outputs"][0];
    assert_eq!(b["rounding"]["method"], "proven", "{b}");
    let bound = b["bound"].as_f64().unwrap();
    let parts = b["at_codes"]["bound"].as_f64().unwrap() + b["rounding"]["bound"].as_f64().unwrap();
    assert!((bound - parts).abs() < 1e-12, "{b}");
    // The default tolerance of an output with codes: a hundredth of its range.
    assert_eq!(b["tolerance"], 0.01);

    let h = std::fs::read_to_string(out.join("dimmer.h")).unwrap();
    assert!(
        h.contains(
            "input `light`: u8 codes 0 ..= 200 for 0 ..= 1; code = round((x - 0) / 0.005), clamped to 0 ..= 200"
        ),
        "{h}"
    );
    assert!(
        h.contains("output `power`: u16; value = 0 + 0.001 · code"),
        "{h}"
    );
    let rs = std::fs::read_to_string(out.join("dimmer_fixed.rs")).unwrap();
    assert!(rs.contains("code = round((x - 0) / 0.005)"), "{rs}");

    // `--strategy auto` takes the table, the one strategy for an engine
    // outside the class, and says so.
    let o = fuzzyc(&["report", f, "--json", "--strategy", "auto"]);
    assert!(o.status.success(), "{}", text(&o));
    let a: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let s = &a["strategies"][0];
    assert_eq!(s["strategy"], "table", "{s}");
    assert_eq!(s["asked"], "auto", "{s}");
    assert!(
        s["summary"]
            .as_str()
            .unwrap()
            .starts_with("auto took table, the one strategy for an engine outside"),
        "{s}"
    );

    // `convert` keeps the codes.
    let o = fuzzyc(&["convert", f, "--to", "fz"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("as 0 ..= 200"), "{}", text(&o));
    assert!(text(&o).contains("as 0 ..= 1000"), "{}", text(&o));

    // Fixed point against the interpreter at real inputs between codes:
    // within the stated bound.
    for x in [0.0, 0.0012, 0.2, 0.4975, 0.5, 0.7331, 1.0] {
        let at = format!("light={x}");
        let fixed = fuzzyc(&["eval", f, "--backend", "fixed", "--at", &at]);
        assert!(fixed.status.success(), "{}", text(&fixed));
        let float = fuzzyc(&["eval", f, "--at", &at]);
        let (a, b) = (
            number(&String::from_utf8_lossy(&fixed.stdout), "power = "),
            number(&String::from_utf8_lossy(&float.stdout), "power = "),
        );
        assert!(
            (a - b).abs() <= bound,
            "at {x}: fixed {a}, interpreter {b}, bound {bound}"
        );
        // The output is a whole number of its codes.
        assert!(((a * 1000.0).round() - a * 1000.0).abs() < 1e-6, "{a}");
    }
}

#[test]
fn defaults_on_the_command_line_are_checked() {
    let d = dir();
    let fz = d.join("nan.fz");
    // A float-only output may default to NaN (one with a carrier must
    // declare a number: the check says so).
    let text_nan = DIMMER
        .replace(
            "output power: u16 in 0.0 ..= 1.0 as 0 ..= 1000",
            "output power in 0.0 ..= 1.0",
        )
        .replace("default power = 0.5;", "default power = nan;");
    std::fs::write(&fz, text_nan).unwrap();
    let f = fz.to_str().unwrap();
    let o = fuzzyc(&["build", f, "--target", "c"]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        text(&o).contains("nan.fz:6:5: output `power` defaults to NaN"),
        "{}",
        text(&o)
    );
    let o = fuzzyc(&["build", f, "--target", "c", "--default", "dim=1"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("`dimmer` has no output `dim` (its outputs: power)"),
        "{}",
        text(&o)
    );
    let o = fuzzyc(&["build", f, "--target", "c", "--default", "power=inf"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("expected a finite number"),
        "{}",
        text(&o)
    );
    let o = fuzzyc(&["build", f, "--target", "c", "--default", "power=0.5"]);
    assert!(o.status.success(), "{}", text(&o));
    // The class declares its defaults.
    let o = fuzzyc(&[
        "build",
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/p3dx.fz"),
        "--target",
        "c",
        "--default",
        "1",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("declares the default of every output"),
        "{}",
        text(&o)
    );
}

/// A Takagi–Sugeno engine of three inputs (Gaussian terms, a Linear term).
const TS3: &str = "\
controller ts3 {
    input a: u8 in 0.0 ..= 1.0 as 0 ..= 63 { L = gaussian(0.0, 0.35) H = gaussian(1.0, 0.35) }
    input b: u8 in 0.0 ..= 1.0 as 0 ..= 63 { L = gaussian(0.0, 0.4) H = bell(1.0, 0.5, 2.0) }
    input c: u8 in -1.0 ..= 1.0 as 0 ..= 63 { N = ramp(1.0, -1.0) P = gaussian(1.0, 0.8) }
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
}
";

#[test]
fn engines_of_three_inputs_compile_inline_when_takagi_sugeno_and_are_refused_when_mamdani() {
    let d = dir();
    let f = d.join("ts3.fz");
    std::fs::write(&f, TS3).unwrap();
    let f = f.to_string_lossy().into_owned();
    let out = d.join("ts3-c");
    let o = fuzzyc(&[
        "build",
        &f,
        "--target",
        "c,json",
        "-o",
        &out.to_string_lossy(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("by the inline strategy"), "{}", text(&o));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("ts3.json")).unwrap()).unwrap();
    let s = &v["strategies"][0];
    assert_eq!(s["strategy"], "inline", "{s}");
    let bound = s["outputs"][0]["at_codes"]["bound"].as_f64().unwrap();
    assert!(bound > 0.0 && bound <= 0.02, "{s}");
    assert!(s["table_bytes"].as_u64().unwrap() > 0, "{s}");
    // The table strategy does not take three inputs, and says what does.
    let o = fuzzyc(&["build", &f, "--target", "c", "--strategy", "table"]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        text(&o).contains("the table strategy takes one or two inputs, not 3 (the inline strategy takes this engine"),
        "{}",
        text(&o)
    );
    // A Mamdani output of three inputs: neither strategy, both reasons.
    let m = d.join("m3.fz");
    std::fs::write(
        &m,
        TS3.replace("weighted_average(takagi_sugeno)", "centroid(100)")
            .replace("Z = 0.0", "Z = tri(-2.0, -1.0, 0.0)")
            .replace(
                "A = linear(1.0, -0.5, 0.25, 0.1)",
                "A = tri(-1.0, 0.0, 1.0)",
            )
            .replace("B = 1.5", "B = tri(0.0, 1.0, 2.0)"),
    )
    .unwrap();
    let o = fuzzyc(&["build", &m.to_string_lossy(), "--target", "c"]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        text(&o).contains("not the Centroid defuzzifier of output `y`")
            && text(&o).contains("the table strategy takes one or two inputs, not 3"),
        "{}",
        text(&o)
    );
}

//! The 18 engines Debian's fuzzylite package ships with reference data, in
//! fixed point, from the installed package (`scripts/test.sh` installs it),
//! as a user runs them:
//!
//! - `fuzzyc build X.fll --target c,rust-fixed,json` (one lowering): the C
//!   compiles with the host `cc` and with `avr-gcc -mmcu=atmega328p`, both
//!   `-std=c99 -Wall -Wextra -Werror -pedantic`, the Rust with `rustc -D
//!   warnings`, and the JSON (what `fuzzyc report X.fll --json --strategy
//!   table` prints, checked equal on one engine) states the bound of each
//!   output, its part at the codes (exhaustive) and its part for rounding a
//!   real input to its code (proven);
//! - `fuzzyc eval X.fll --backend fixed --data X.fld` is within the stated
//!   bound of X.fld's reference outputs at every row (where the reference
//!   is NaN, no rule fires: of the declared default).
//!
//! Each engine is built with the options of [`OPTIONS`], which say why:
//! the Takagi–Sugeno and Tsukamoto engines by the inline strategy (but
//! one, kept on the table strategy), the others by the table strategy.
//! `cargo test -p fuzzyc --test fixed_examples -- --nocapture` prints the
//! table.

use std::path::{Path, PathBuf};
use std::process::Command;

mod examples;
use examples::{EXAMPLES, engines, fld, fuzzyc, ok};

/// How one engine is built: its options, or the words its refusal must
/// contain.
type Build = Result<&'static [&'static str], &'static str>;

/// Each engine's options, and why they are needed; `Err`: refused, with
/// the words the refusal must contain.
const OPTIONS: &[(&str, Build, &str)] = &[
    (
        "hybrid/ObstacleAvoidance",
        Ok(&["--default", "0"]),
        "fuzzylite's default is NaN",
    ),
    ("hybrid/tipper", Ok(&["--default", "0"]), "as above"),
    (
        "mamdani/AllTerms",
        Ok(&["--default", "0", "--tolerance", "0.2"]),
        "Rectangle, Binary and Discrete terms make the output jump, which an \
         interpolated table smears over a code",
    ),
    (
        "mamdani/Laundry",
        Ok(&["--default", "0", "--tolerance", "80"]),
        "MeanOfMaximum jumps from one plateau to another: the bound is as large \
         as the jumps",
    ),
    (
        "mamdani/ObstacleAvoidance",
        Ok(&["--default", "0"]),
        "fuzzylite's default is NaN",
    ),
    (
        "mamdani/SimpleDimmer",
        Ok(&["--default", "0.5", "--tolerance", "0.3"]),
        "no rule fires at either end of the range: the output jumps to the default there",
    ),
    (
        "mamdani/SimpleDimmerChained",
        Ok(&["--default", "0.5", "--tolerance", "0.3"]),
        "as SimpleDimmer",
    ),
    (
        "mamdani/SimpleDimmerInverse",
        Ok(&["--default", "0.5", "--tolerance", "0.3"]),
        "as SimpleDimmer",
    ),
    (
        "mamdani/octave/investment_portfolio",
        Ok(&["--default", "0"]),
        "fuzzylite's default is NaN",
    ),
    (
        "mamdani/octave/mamdani_tip_calculator",
        Ok(&["--default", "0"]),
        "as above",
    ),
    (
        "takagi-sugeno/ObstacleAvoidance",
        Ok(&["--default", "0"]),
        "as above",
    ),
    (
        "takagi-sugeno/SimpleDimmer",
        Ok(&[
            "--default",
            "0.5",
            "--tolerance",
            "0.3",
            "--strategy",
            "inline",
        ]),
        "as mamdani/SimpleDimmer; inline (Takagi–Sugeno)",
    ),
    (
        "takagi-sugeno/approximation",
        Err("keeps its previous value when no rule fires (lock-previous)"),
        "fixed-point code is stateless",
    ),
    (
        "takagi-sugeno/octave/cubic_approximator",
        Ok(&["--default", "0", "--strategy", "inline"]),
        "fuzzylite's default is NaN; inline (Takagi–Sugeno)",
    ),
    (
        "takagi-sugeno/octave/heart_disease_risk",
        Ok(&["--default", "0", "--strategy", "inline"]),
        "as above",
    ),
    (
        "takagi-sugeno/octave/linear_tip_calculator",
        Ok(&["--default", "0", "--strategy", "inline"]),
        "as above",
    ),
    (
        "takagi-sugeno/octave/sugeno_tip_calculator",
        Ok(&["--default", "0", "--strategy", "inline"]),
        "as above",
    ),
    (
        "tsukamoto/tsukamoto",
        Ok(&[
            "--default",
            "0",
            "--tolerance",
            "0.5",
            "--strategy",
            "inline",
        ]),
        "Tsukamoto's inverse of a Sigmoid term jumps to the range's end at a degree of 1, \
         which a degree in 2^15 steps cannot tell from one just below; inline (Tsukamoto)",
    ),
];

fn text(o: &std::process::Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Runs `cmd`, failing the test with its output if it fails.
fn run(cmd: &mut Command, what: &str) {
    let o = cmd
        .output()
        .unwrap_or_else(|e| panic!("{what}: cannot run {cmd:?}: {e}"));
    assert!(o.status.success(), "{what}: {cmd:?}:\n{}", text(&o));
}

/// A tool the test needs, or a loud failure naming the Debian package.
fn tool(name: &str, package: &str) -> String {
    let found = Command::new(name).arg("--version").output().is_ok();
    assert!(
        found,
        "`{name}` is missing: install the Debian package `{package}` (scripts/test.sh does)"
    );
    name.to_string()
}

/// One output's stated bound: at the codes, and for rounding an input.
struct Stated {
    name: String,
    at_codes: f64,
    rounding: f64,
    default: f64,
}

/// What one engine gave: a row of the printed table.
struct Row {
    engine: String,
    summary: String,
    bytes: u64,
    rows: usize,
    outputs: Vec<(Stated, f64)>,
}

/// The built strategy's part of a JSON report (`want`: its name): each
/// output's bound, the summary and the table bytes.
fn stated(tag: &str, v: &serde_json::Value, want: &str) -> (Vec<Stated>, String, u64) {
    let s = v["strategies"]
        .as_array()
        .and_then(|a| a.iter().find(|s| s["strategy"] == want))
        .unwrap_or_else(|| panic!("{tag}: no {want} strategy in {v}"));
    assert_eq!(s["available"], true, "{tag}: {s}");
    let outputs = s["outputs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| Stated {
            name: o["name"].as_str().unwrap().to_string(),
            at_codes: o["at_codes"]["bound"].as_f64().unwrap(),
            rounding: o["rounding"]["bound"]
                .as_f64()
                .unwrap_or_else(|| panic!("{tag}: no rounding bound in {o}")),
            default: o["default"].as_f64().unwrap(),
        })
        .collect();
    (
        outputs,
        s["summary"].as_str().unwrap().to_string(),
        s["table_bytes"].as_u64().unwrap(),
    )
}

fn json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Builds C and Rust, compiles them; evaluates X.fld in fixed point and
/// checks it against the reference.
fn engine(base: &Path, dir: &Path) -> Option<Row> {
    let key = base
        .strip_prefix(EXAMPLES)
        .unwrap()
        .to_string_lossy()
        .into_owned();
    let tag = key.replace('/', "-");
    let (_, opts, _) = OPTIONS
        .iter()
        .find(|(k, ..)| *k == key)
        .unwrap_or_else(|| panic!("{key}: no options in OPTIONS"));
    let fll = base.with_extension("fll").to_string_lossy().into_owned();
    let opts = match opts {
        Ok(o) => *o,
        Err(words) => {
            let o = fuzzyc(&["build", &fll, "--target", "c"]);
            assert_eq!(o.status.code(), Some(1), "{tag}: {}", text(&o));
            assert!(text(&o).contains(words), "{tag}: {}", text(&o));
            return None;
        }
    };
    let out = dir.join(&tag);
    std::fs::create_dir_all(&out).unwrap();
    let o = out.to_string_lossy().into_owned();

    let with = |args: &[&str]| {
        let mut v: Vec<&str> = args.to_vec();
        v.extend(opts);
        v.iter().map(|s| s.to_string()).collect::<Vec<String>>()
    };
    let call = |args: Vec<String>| {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        ok(&fuzzyc(&a), &tag);
    };
    call(with(&[
        "build",
        &fll,
        "--target",
        "c,rust-fixed,json",
        "-o",
        &o,
    ]));
    let report: PathBuf = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "json"))
        .unwrap_or_else(|| panic!("{tag}: no JSON report written"));
    let report = json(&report);
    let want = opts
        .iter()
        .position(|o| *o == "--strategy")
        .map_or("table", |k| opts[k + 1]);
    let (stated, summary, bytes) = stated(&tag, &report, want);
    // `report --json` says the same, on one engine (each lowers again).
    if key == "takagi-sugeno/ObstacleAvoidance" {
        let mut args = vec!["report", fll.as_str(), "--json", "--strategy", "table"];
        args.extend(opts);
        let o = fuzzyc(&args);
        ok(&o, &tag);
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(
            v, report,
            "{tag}: report --json and build --target json differ"
        );
    }
    let c: PathBuf = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "c"))
        .unwrap_or_else(|| panic!("{tag}: no C source written"));
    let strict = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-c"];
    run(
        Command::new(tool("cc", "gcc"))
            .args(strict)
            .arg(&c)
            .arg("-o")
            .arg(out.join("host.o")),
        &tag,
    );
    run(
        Command::new(tool("avr-gcc", "gcc-avr"))
            .args(["-mmcu=atmega328p", "-Os"])
            .args(strict)
            .arg(&c)
            .arg("-o")
            .arg(out.join("avr.o")),
        &tag,
    );
    let rs: PathBuf = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.to_string_lossy().ends_with("_fixed.rs"))
        .unwrap_or_else(|| panic!("{tag}: no Rust source written"));
    let lib = out.join("crate.rs");
    std::fs::write(
        &lib,
        format!(
            "#![no_std]\n#![forbid(unsafe_code)]\npub mod engine {{\n    include!({rs:?});\n}}\n"
        ),
    )
    .unwrap();
    run(
        Command::new(std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into()))
            .args(["--edition", "2024", "--crate-type", "lib", "-D", "warnings"])
            .args(["--emit", "obj", "--crate-name", "engine", "-o"])
            .arg(out.join("rust.o"))
            .arg(&lib),
        &tag,
    );

    // Every reference row, in fixed point.
    let data = base.with_extension("fld");
    let got = out.join("fixed.fld");
    call(with(&[
        "eval",
        &fll,
        "--backend",
        "fixed",
        "--data",
        &data.to_string_lossy(),
        "-o",
        &got.to_string_lossy(),
    ]));
    let (wn, wr) = fld(&data);
    let (gn, gr) = fld(&got);
    assert_eq!(wr.len(), gr.len(), "{tag}: rows");
    let mut outputs = vec![];
    for s in stated {
        let w = wn.iter().position(|n| *n == s.name).unwrap();
        let g = gn.iter().position(|n| *n == s.name).unwrap();
        let bound = s.at_codes + s.rounding;
        let mut worst = 0.0f64;
        for (row, (a, b)) in wr.iter().zip(&gr).enumerate() {
            let (want, got) = (a[w], b[g]);
            let want = if want.is_nan() { s.default } else { want };
            let d = (want - got).abs();
            // Both files hold 9 decimals.
            assert!(
                d <= bound + 2e-9 * want.abs().max(1.0),
                "{tag}: `{}` at row {}: reference {want}, fixed point {got}, off by {d}, \
                 above the stated bound {bound} ({} at the codes + {} rounding)",
                s.name,
                row + 2,
                s.at_codes,
                s.rounding
            );
            worst = worst.max(d);
        }
        outputs.push((s, worst));
    }
    Some(Row {
        engine: key,
        summary,
        bytes,
        rows: wr.len(),
        outputs,
    })
}

#[test]
fn the_18_engines_build_to_c_and_rust_and_stay_within_their_bounds() {
    let all = engines();
    assert_eq!(all.len(), 18, "engines with reference data: {all:?}");
    assert_eq!(OPTIONS.len(), 18);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fixed-examples");
    std::fs::create_dir_all(&dir).unwrap();
    // Two at a time: most of the work is in fuzzyc, cc and rustc.
    let (a, b) = all.split_at(all.len() / 2);
    let rows: Vec<Option<Row>> = std::thread::scope(|s| {
        let h = s.spawn(|| a.iter().map(|e| engine(e, &dir)).collect::<Vec<_>>());
        let mut r: Vec<Option<Row>> = b.iter().map(|e| engine(e, &dir)).collect();
        let mut first = h.join().expect("the other half");
        first.append(&mut r);
        first
    });
    println!(
        "| engine | table bytes, plan | rows | output: stated bound (at codes + rounding), largest difference on X.fld |"
    );
    println!("|---|---|---|---|");
    for (base, row) in all.iter().zip(&rows) {
        let Some(r) = row else {
            let key = base.strip_prefix(EXAMPLES).unwrap().to_string_lossy();
            let why = OPTIONS.iter().find(|o| o.0 == key).map_or("", |o| o.2);
            println!("| {key} | refused: {why} | | |");
            continue;
        };
        let outs: Vec<String> = r
            .outputs
            .iter()
            .map(|(s, worst)| {
                format!(
                    "{}: {:.4} ({:.4} + {:.4}), {:.4}",
                    s.name,
                    s.at_codes + s.rounding,
                    s.at_codes,
                    s.rounding,
                    worst
                )
            })
            .collect();
        println!(
            "| {} | {} B, {} | {} | {} |",
            r.engine,
            r.bytes,
            r.summary,
            r.rows,
            outs.join("; ")
        );
    }
    let built = rows.iter().filter(|r| r.is_some()).count();
    assert_eq!(built, 17, "every engine but the lock-previous one builds");
}

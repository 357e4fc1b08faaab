//! The C back end, compiled by the host `cc` and run: for every controller
//! under `examples/` and both strategies, the C program's outputs equal the
//! plan's bit for bit on a dense grid, and the plan stays within its stated
//! bound of the interpreter. The same C must build clean for an ATmega328P.

use std::path::{Path, PathBuf};
use std::process::Command;

use fuzzy_targets::lower::{self, LowerOptions, Plan, Strategy};

fn examples() -> Vec<(String, fuzzy_dsl::ir::Controller)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let mut out = Vec::new();
    for e in std::fs::read_dir(&dir).expect("examples/") {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "fz") {
            let src = std::fs::read_to_string(&p).unwrap();
            let c = fuzzy_dsl::compile(&src)
                .controller
                .unwrap_or_else(|| panic!("{} has errors", p.display()));
            out.push((p.file_name().unwrap().to_string_lossy().into_owned(), c));
        }
    }
    assert!(!out.is_empty());
    out
}

/// Grid points over each input's range and a little beyond, with every
/// breakpoint ±1.
/// The strategies that take `c`: the table strategy takes one or two
/// inputs (`tests/tests/signals.rs` holds its refusal of three).
fn strategies(c: &fuzzy_dsl::ir::Controller) -> Vec<Strategy> {
    if c.inputs.len() <= 2 {
        vec![Strategy::Inline, Strategy::Table]
    } else {
        vec![Strategy::Inline]
    }
}

fn grid(c: &fuzzy_dsl::ir::Controller, n: usize) -> Vec<Vec<i64>> {
    let axes: Vec<Vec<i64>> = c
        .inputs
        .iter()
        .map(|i| {
            let (lo, hi) = (i.lo.ceil() as i64, i.hi.floor() as i64);
            let mut v: Vec<i64> = (0..n)
                .map(|k| lo + (hi - lo) * k as i64 / (n as i64 - 1))
                .collect();
            for b in i.breakpoints() {
                let b = b.round() as i64;
                v.extend([b - 1, b, b + 1]);
            }
            v.extend([
                (lo - 7).max(i.carrier.min()),
                (hi + 7).min(i.carrier.max()),
                i.carrier.min(),
                i.carrier.max(),
            ]);
            // Every value is one the carrier type can hold.
            for x in &mut v {
                *x = (*x).clamp(i.carrier.min(), i.carrier.max());
            }
            v.sort_unstable();
            v.dedup();
            v
        })
        .collect();
    let mut points = vec![vec![]];
    for axis in &axes {
        points = points
            .into_iter()
            .flat_map(|p| {
                axis.iter().map(move |&x| {
                    let mut q = p.clone();
                    q.push(x);
                    q
                })
            })
            .collect();
    }
    points
}

fn harness(plan: &Plan, header: &str) -> String {
    let base = fuzzy_targets::names::c_snake(&plan.name);
    let fields: Vec<String> = plan
        .inputs
        .iter()
        .map(|i| fuzzy_targets::names::c_snake(&i.name))
        .collect();
    let outs: Vec<String> = plan
        .outputs
        .iter()
        .map(|o| fuzzy_targets::names::c_snake(&o.name))
        .collect();
    let mut s = format!("#include <stdio.h>\n#include \"{header}\"\nint main(void) {{\n");
    s += &format!("    long x[{}];\n", fields.len());
    let scans: Vec<String> = (0..fields.len()).map(|k| format!("&x[{k}]")).collect();
    let fmt = vec!["%ld"; fields.len()].join(" ");
    s += &format!(
        "    while (scanf(\"{fmt}\", {}) == {}) {{\n",
        scans.join(", "),
        fields.len()
    );
    s += &format!("        {base}_inputs in;\n");
    for (k, f) in fields.iter().enumerate() {
        s += &format!("        in.{f} = x[{k}];\n");
    }
    s += &format!("        {base}_outputs out = {base}_eval(in);\n");
    let pf = vec!["%ld"; outs.len()].join(" ");
    let args: Vec<String> = outs.iter().map(|o| format!("(long)out.{o}")).collect();
    s += &format!(
        "        printf(\"{pf}\\n\", {});\n    }}\n    return 0;\n}}\n",
        args.join(", ")
    );
    s
}

fn tool(name: &str) -> PathBuf {
    let found = Command::new("sh")
        .arg("-c")
        .arg(format!("command -v {name}"))
        .output()
        .unwrap();
    assert!(
        found.status.success(),
        "`{name}` is missing: install it (scripts/test.sh does: apt-get install gcc gcc-avr avr-libc)"
    );
    PathBuf::from(String::from_utf8(found.stdout).unwrap().trim())
}

fn run_c(name: &str, plan: &Plan, points: &[Vec<i64>]) -> Vec<Vec<i64>> {
    let files = fuzzy_targets::c::emit(plan, name);
    let dir = std::env::temp_dir().join(format!(
        "fuzzy-c-{}-{}-{:?}",
        std::process::id(),
        plan.name,
        plan.strategy
    ));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(&files.header_name), &files.header).unwrap();
    std::fs::write(dir.join(&files.source_name), &files.source).unwrap();
    std::fs::write(dir.join("main.c"), harness(plan, &files.header_name)).unwrap();
    let exe = dir.join("eval");
    let cc = tool("cc");
    let out = Command::new(&cc)
        .args([
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            "-O2",
            "-o",
        ])
        .arg(&exe)
        .arg(dir.join("main.c"))
        .arg(dir.join(&files.source_name))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "cc failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stderr),
        files.source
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
    // Written from a thread while the output is read: with many points
    // both pipes fill, and writing everything first would deadlock.
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || {
        use std::io::Write;
        stdin.write_all(input.as_bytes())
    });
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    text.lines()
        .map(|l| l.split(' ').map(|v| v.parse().unwrap()).collect())
        .collect()
}

#[test]
fn c_equals_the_plan_and_the_plan_keeps_its_bound() {
    for (name, c) in examples() {
        for strategy in strategies(&c) {
            let plan = lower::lower(
                &c,
                &LowerOptions {
                    strategy: Some(strategy),
                    ..LowerOptions::default()
                },
            )
            .unwrap_or_else(|e| panic!("{name} {strategy:?}: {e}"));
            // Three inputs: fewer grid nodes per axis.
            let points = grid(&c, if c.inputs.len() > 2 { 9 } else { 41 });
            let got = run_c(&name, &plan, &points);
            assert_eq!(got.len(), points.len());
            let mut worst = 0.0f64;
            for (p, g) in points.iter().zip(&got) {
                assert_eq!(
                    g,
                    &plan.eval(p),
                    "{name} {strategy:?} at {p:?}: C differs from the plan"
                );
                let x: Vec<f64> = p.iter().map(|&v| v as f64).collect();
                for (k, ((gv, want), e)) in
                    g.iter().zip(c.eval(&x)).zip(&plan.bound.errors).enumerate()
                {
                    let err = (*gv as f64 - want).abs();
                    worst = worst.max(err);
                    // A sampled bound is the largest error its points found,
                    // a lower bound on the true maximum: other points are
                    // held to the tolerance instead.
                    let limit = if plan.bound.method.is_proof() {
                        e.max
                    } else {
                        c.outputs[k].tolerance
                    };
                    assert!(
                        err <= limit + 1e-9,
                        "{name} {strategy:?} at {p:?}: error {err} above {limit} ({})",
                        plan.bound.method.name()
                    );
                }
            }
            println!(
                "{name} {strategy:?}: {} points, C == plan, max error {worst:.3} (stated {:.3})",
                points.len(),
                plan.bound.max()
            );
        }
    }
}

#[test]
fn c_builds_clean_for_the_atmega328p() {
    let avr = tool("avr-gcc");
    for (name, c) in examples() {
        for strategy in strategies(&c) {
            let plan = lower::lower(
                &c,
                &LowerOptions {
                    strategy: Some(strategy),
                    ..LowerOptions::default()
                },
            )
            .unwrap();
            let files = fuzzy_targets::c::emit(&plan, &name);
            let dir = std::env::temp_dir().join(format!(
                "fuzzy-avr-{}-{:?}",
                std::process::id(),
                strategy
            ));
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(dir.join(&files.header_name), &files.header).unwrap();
            std::fs::write(dir.join(&files.source_name), &files.source).unwrap();
            let out = Command::new(&avr)
                .args([
                    "-mmcu=atmega328p",
                    "-Os",
                    "-std=c99",
                    "-Wall",
                    "-Wextra",
                    "-Werror",
                    "-pedantic",
                    "-c",
                    "-o",
                ])
                .arg(dir.join("out.o"))
                .arg(dir.join(&files.source_name))
                .output()
                .unwrap();
            let _ = std::fs::remove_dir_all(&dir);
            assert!(
                out.status.success(),
                "avr-gcc {name} {strategy:?}:\n{}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
    }
}

fn paper() -> fuzzy_dsl::ir::Controller {
    fuzzy_dsl::compile(include_str!("../../examples/p3dx.fz"))
        .controller
        .unwrap()
}

/// Whether `text` says "constant time" anywhere but in "not constant time".
fn says_constant_time(text: &str) -> bool {
    text.to_lowercase()
        .replace("not constant time", "")
        .contains("constant time")
}

/// The symbols an object file needs from elsewhere (`avr-nm -u`).
fn undefined_avr_symbols(source: &str, header: (&str, &str)) -> Vec<String> {
    let dir = std::env::temp_dir().join(format!(
        "fuzzy-c-claims-{}-{}",
        std::process::id(),
        source.len()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(header.0), header.1).unwrap();
    std::fs::write(dir.join("eval.c"), source).unwrap();
    let obj = dir.join("eval.o");
    let out = Command::new(tool("avr-gcc"))
        .args(["-mmcu=atmega328p", "-Os", "-std=c99", "-c", "-o"])
        .arg(&obj)
        .arg(dir.join("eval.c"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let nm = Command::new(tool("avr-nm"))
        .arg("-u")
        .arg(&obj)
        .output()
        .unwrap();
    assert!(nm.status.success());
    let _ = std::fs::remove_dir_all(&dir);
    String::from_utf8(nm.stdout)
        .unwrap()
        .split_whitespace()
        .filter(|w| w.starts_with("__"))
        .map(str::to_string)
        .collect()
}

#[test]
fn headers_claim_what_holds_per_strategy() {
    let c = paper();
    for strategy in [Strategy::Inline, Strategy::Table] {
        let plan = lower::lower(
            &c,
            &LowerOptions {
                strategy: Some(strategy),
                ..LowerOptions::default()
            },
        )
        .unwrap();
        let f = fuzzy_targets::c::emit(&plan, "p3dx.fz");
        let h = &f.header;
        let calls = undefined_avr_symbols(&f.source, (&f.header_name, h));
        let divisions: Vec<&String> = calls.iter().filter(|s| s.contains("div")).collect();
        match strategy {
            Strategy::Inline => {
                // Both divisions by steps of restoring division: no
                // library division, and the header says constant time
                // (tests/tests/avr_simavr.rs holds it on the ATmega328P).
                assert_eq!(plan.ops().divs, 0);
                assert_eq!(plan.ops().div_steps, (2, 16));
                assert!(says_constant_time(h), "{h}");
                assert!(h.contains("No branch on data and no library call"), "{h}");
                assert!(!h.contains("Not constant time"), "{h}");
                assert!(divisions.is_empty(), "{calls:?}");
            }
            Strategy::Table => {
                assert_eq!(plan.ops().divs, 0);
                assert!(says_constant_time(h), "{h}");
                assert!(h.contains("No branch on data and no division"), "{h}");
                assert!(divisions.is_empty(), "{calls:?}");
            }
            Strategy::Auto => unreachable!("a plan is of a concrete strategy"),
        }
        // Exhaustive: proven, never sampled.
        assert!(h.contains("proven"), "{h}");
        assert!(!h.contains("sampled"), "{h}");
        // The sizes stated are the tables printed.
        let printed: usize = plan
            .program
            .tables
            .iter()
            .map(|t| {
                let decl = format!("P3DX_{}[{}]", t.name, t.data.len());
                assert!(f.source.contains(&decl), "{decl}");
                t.data.len() * t.ty.bytes()
            })
            .sum();
        assert!(h.contains(&format!("Tables: {printed} bytes.")), "{h}");
    }
}

#[test]
fn a_sampled_bound_says_sampled() {
    let plan = lower::lower(
        &paper(),
        &LowerOptions {
            strategy: Some(Strategy::Table),
            max_exhaustive: 0,
            samples: 1000,
            prove: false,
            ..LowerOptions::default()
        },
    )
    .unwrap();
    assert!(matches!(plan.bound.method, lower::Method::Sampled { .. }));
    let h = fuzzy_targets::c::emit(&plan, "p3dx.fz").header;
    assert!(!h.contains("proven"), "{h}");
    assert!(
        h.contains("sampled, a lower bound on the true maximum"),
        "{h}"
    );
    for o in &plan.outputs {
        let field = format!("{}; /**< within", fuzzy_targets::names::c_snake(&o.name));
        let line = h.lines().find(|l| l.contains(&field)).unwrap();
        assert!(
            line.contains("(sampled, a lower bound on the true maximum)"),
            "{line}"
        );
    }
}

#[test]
fn rules_that_never_fire_leave_no_unused_parameter() {
    // The only term lies beyond the input's range: every output is its
    // default, and `in` was left unused (`-Werror=unused-parameter`).
    let c = fuzzy_dsl::compile(
        "controller idle { input x: i16 in 0.0 ..= 10.0 { A = tri(20.0, 30.0, 40.0) } \
         output y: i16 in 0.0 ..= 100.0 { L = 100.0 } default y = 7.0; \
         if x is A then y is L; }",
    )
    .controller
    .expect("the controller checks");
    let plan = lower::lower(&c, &LowerOptions::default()).unwrap();
    let files = fuzzy_targets::c::emit(&plan, "idle.fz");
    assert!(files.source.contains("(void)in;"), "{}", files.source);
    let points = vec![vec![0], vec![5], vec![10]];
    assert_eq!(run_c("idle.fz", &plan, &points), vec![vec![7]; 3]);
}

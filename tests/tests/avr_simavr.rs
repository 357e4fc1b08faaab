//! Golden runs on an emulated ATmega328P: the generated C of the paper's
//! controller, both strategies, built by `avr-gcc -Os -mmcu=atmega328p`
//! with `tests/avr/golden.c` and run in simavr through the libsimavr
//! harness `tests/avr/harness.c` (built here by the host `cc`), on the same
//! input list as the Cortex-M runs. Every output must equal `Plan::eval`
//! and stay within the stated bound of the interpreter; the harness's exit
//! code must be the program's.
//!
//! Cycles: each strategy must take the same number of cycles on every
//! input of the list (the inline strategy's divisions are steps of
//! restoring division, no library call), and no more than its recorded
//! figure, [`AVR_TABLE_CYCLES`] and [`AVR_INLINE_CYCLES`]: a regression
//! check, exact as simavr is deterministic. A deliberately data-dependent
//! evaluator (`tests/avr/data_dependent.c`) under the same harness shows the
//! constancy check fails when it must. `cargo test -p fuzzy-tests --test
//! avr_simavr -- --nocapture` prints the counts.
//!
//! The generated Rust on the same footing: `examples/firmware-avr/golden`,
//! the paper's controller through `fuzzy!` for both strategies, built by
//! nightly Rust for `avr-none` with `-C target-cpu=atmega328p`, speaks the
//! protocol of `tests/avr/golden.c` to the same harness. Its outputs must
//! equal the C's bit for bit, its counts be constant and at most
//! [`AVR_RUST_TABLE_CYCLES`] and [`AVR_RUST_INLINE_CYCLES`], its evaluator's
//! flash at most [`AVR_RUST_TABLE_FLASH`] and [`AVR_RUST_INLINE_FLASH`].

mod emu;

use std::path::{Path, PathBuf};
use std::process::Command;

use emu::avr::{harness, run};
use emu::{Spread, inputs};
use fuzzy_targets::lower::{Plan, Strategy};

/// The table strategy's cycles per evaluation on the ATmega328P (call and
/// return included, the empty interval subtracted), as last measured: a
/// regression guard, exact because the emulation is deterministic. Lower it
/// when the code gets faster; raising it is a decision, not a fix.
pub const AVR_TABLE_CYCLES: u64 = 249;

/// The inline strategy's cycles per evaluation on the ATmega328P, as
/// [`AVR_TABLE_CYCLES`]: 1,851–1,875 (not constant) with libgcc's
/// `__udivmodsi4`, before the divisions became steps of restoring division.
pub const AVR_INLINE_CYCLES: u64 = 918;

/// The generated Rust's cycles per evaluation on the ATmega328P, table
/// strategy, as [`AVR_TABLE_CYCLES`] (the call of `p3dx_eval` included,
/// the empty interval subtracted). 885–888 (not constant) with the `i32`
/// locals of 32-bit targets, before the narrow evaluation for 16-bit ones.
pub const AVR_RUST_TABLE_CYCLES: u64 = 438;

/// The same for the inline strategy: 1,778–1,790 (not constant) before.
pub const AVR_RUST_INLINE_CYCLES: u64 = 1703;

/// The generated Rust's evaluator on the ATmega328P, table strategy:
/// `p3dx_eval`'s code and the tables' bytes (which also take RAM: Rust
/// statics are in `.data`), as last measured.
pub const AVR_RUST_TABLE_FLASH: u64 = 1232;

/// The same for the inline strategy (no tables).
pub const AVR_RUST_INLINE_FLASH: u64 = 2640;

/// `golden_inputs.h`: the input list as a PROGMEM array.
pub fn inputs_header() -> String {
    let mut s = format!(
        "/* The golden input list (examples/firmware/golden/src/inputs.rs). */\n\
         #define GOLDEN_COUNT {}\n\
         static const int16_t GOLDEN_INPUTS[GOLDEN_COUNT][2] PROGMEM = {{\n",
        inputs::COUNT
    );
    for (e, de) in inputs::Golden::new() {
        // -32768 is written as an expression: the literal 32768 is an int overflow on AVR.
        let lit = |v: i16| {
            if v == i16::MIN {
                "INT16_MIN".to_string()
            } else {
                v.to_string()
            }
        };
        s += &format!("    {{{}, {}}},\n", lit(e), lit(de));
    }
    s + "};\n"
}

/// What a run printed: the empty interval's cycles, then per input the
/// outputs and the cycles.
struct Run {
    empty: u64,
    evals: Vec<([i64; 2], u64)>,
}

fn parse(text: &str) -> Run {
    let mut cycles = Vec::new();
    let mut bytes = Vec::new();
    for l in text.lines() {
        if let Some(c) = l.strip_prefix("cycles ") {
            cycles.push(c.parse::<u64>().unwrap());
        } else if let Some(b) = l.strip_prefix("out ") {
            bytes.push(b.parse::<u8>().unwrap());
        }
    }
    assert_eq!(cycles.len(), inputs::COUNT + 1, "intervals in:\n{text}");
    assert_eq!(bytes.len(), inputs::COUNT * 4);
    let word = |k: usize| i16::from_le_bytes([bytes[k], bytes[k + 1]]) as i64;
    Run {
        empty: cycles[0],
        evals: (0..inputs::COUNT)
            .map(|k| ([word(4 * k), word(4 * k + 2)], cycles[k + 1]))
            .collect(),
    }
}

/// Builds the golden program for `plan` with avr-gcc into `dir`; with
/// `eval_source`, that file provides `p3dx_eval` instead of the generated
/// source (the generated header still declares it).
fn build_avr(plan: &Plan, dir: &Path, eval_source: Option<&Path>) -> PathBuf {
    let avr = emu::tool("avr-gcc", "gcc-avr avr-libc");
    let files = fuzzy_targets::c::emit(plan, "p3dx.fz");
    assert_eq!(files.header_name, "p3dx.h");
    std::fs::write(dir.join(&files.header_name), &files.header).unwrap();
    std::fs::write(dir.join(&files.source_name), &files.source).unwrap();
    std::fs::write(dir.join("golden_inputs.h"), inputs_header()).unwrap();
    let elf = dir.join("golden.elf");
    let out = Command::new(avr)
        .args([
            "-mmcu=atmega328p",
            "-Os",
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-I",
        ])
        .arg(dir)
        .arg("-o")
        .arg(&elf)
        .arg(emu::root().join("tests/avr/golden.c"))
        .arg(eval_source.map_or_else(|| dir.join(&files.source_name), Path::to_path_buf))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "avr-gcc failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    elf
}

/// Runs the golden program built into `dir` and returns what it printed;
/// fails on a nonzero exit code.
fn run_golden(harness: &Path, elf: &Path, what: &str) -> Run {
    let (code, text) = run(harness, elf);
    assert_eq!(code, 0, "{what}: harness exit code; output:\n{text}");
    parse(&text)
}

/// Cycles per evaluation, the empty interval subtracted.
fn cycles(r: &Run) -> Vec<u64> {
    r.evals.iter().map(|&(_, c)| c - r.empty).collect()
}

#[test]
fn atmega328p_golden_run_in_simavr() {
    let dir = std::env::temp_dir().join(format!("fuzzy-simavr-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let harness = harness(&dir);
    let c = emu::paper();
    for strategy in [Strategy::Inline, Strategy::Table] {
        let plan = emu::plan(strategy);
        let sub = dir.join(format!("{strategy:?}"));
        std::fs::create_dir_all(&sub).unwrap();
        let elf = build_avr(&plan, &sub, None);
        let r = run_golden(&harness, &elf, &format!("{strategy:?}"));
        let mut worst = [0.0f64; 2];
        for ((e, de), (got, _)) in inputs::Golden::new().zip(&r.evals) {
            let p = [e as i64, de as i64];
            assert_eq!(
                got.as_slice(),
                plan.eval(&p).as_slice(),
                "{strategy:?} at e={e}, de={de}: the AVR differs from the plan"
            );
            let want = c.eval(&[e as f64, de as f64]);
            for o in 0..2 {
                let err = (got[o] as f64 - want[o]).abs();
                assert!(
                    err <= plan.bound.errors[o].max + 1e-9,
                    "{strategy:?} at e={e}, de={de}: error {err} above the stated {}",
                    plan.bound.errors[o].max
                );
                worst[o] = worst[o].max(err);
            }
        }
        let spread = Spread::of(&cycles(&r));
        println!(
            "ATmega328P {strategy:?}: {} inputs, max error {worst:?} (stated {:.3}), \
             cycles per evaluation {spread}",
            inputs::COUNT,
            plan.bound.max(),
        );
        let (recorded, name) = match strategy {
            Strategy::Table => (AVR_TABLE_CYCLES, "AVR_TABLE_CYCLES"),
            _ => (AVR_INLINE_CYCLES, "AVR_INLINE_CYCLES"),
        };
        let n = spread.assert_constant(&format!("ATmega328P {strategy:?} cycles"));
        assert!(
            n <= recorded,
            "ATmega328P {strategy:?}: {n} cycles per evaluation, above the recorded \
             {recorded} ({name} in tests/tests/avr_simavr.rs)"
        );
        if n < recorded {
            println!(
                "ATmega328P {strategy:?}: {n} cycles, below the recorded {recorded}: lower {name}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The constancy check of the golden run can fail: the same program and
/// harness with a `p3dx_eval` whose cycles depend on its input.
#[test]
fn a_data_dependent_evaluator_is_seen_as_not_constant() {
    let dir = std::env::temp_dir().join(format!("fuzzy-simavr-dd-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let harness = harness(&dir);
    let plan = emu::plan(Strategy::Table);
    let source = emu::root().join("tests/avr/data_dependent.c");
    let elf = build_avr(&plan, &dir, Some(&source));
    let r = run_golden(&harness, &elf, "data-dependent");
    let spread = Spread::of(&cycles(&r));
    println!("ATmega328P data-dependent evaluator: cycles per evaluation {spread}");
    assert!(
        !spread.is_constant(),
        "the deliberately data-dependent evaluator took {spread}: the cycle measurement \
         does not see the input"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_harness_returns_the_programs_exit_code_and_fails_a_hang() {
    let dir = std::env::temp_dir().join(format!("fuzzy-simavr-exit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let harness = harness(&dir);
    let avr = emu::tool("avr-gcc", "gcc-avr avr-libc");
    for (name, body, want) in [
        ("seven", "GPIOR2 = 7; for (;;) {}", 7),
        ("hang", "for (;;) { GPIOR0 = 1; }", 3),
        ("sleep", "cli(); sleep_cpu(); for (;;) {}", 3),
    ] {
        let src = dir.join(format!("{name}.c"));
        std::fs::write(
            &src,
            format!(
                "#include <avr/io.h>\n#include <avr/interrupt.h>\n#include <avr/sleep.h>\n\
                 int main(void) {{ sleep_enable(); {body} }}\n"
            ),
        )
        .unwrap();
        let elf = dir.join(format!("{name}.elf"));
        let out = Command::new(&avr)
            .args(["-mmcu=atmega328p", "-Os", "-o"])
            .arg(&elf)
            .arg(&src)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let out = Command::new("timeout")
            .arg("120")
            .arg(&harness)
            .args(["-l", "1000000"])
            .arg(&elf)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(want), "{name}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Builds `examples/firmware-avr/golden` for the ATmega328P with the
/// nightly toolchain; the directory of its two ELFs.
fn build_rust_golden() -> PathBuf {
    emu::build_avr_rust(
        "avr5/crtatmega328p.o",
        &[
            "-p",
            "fuzzy-golden-avr",
            // After the workspace's ATmega1284P: the last -C target-cpu wins.
            "--config",
            r#"build.rustflags=["-C","target-cpu=atmega328p"]"#,
        ],
        "examples/firmware-avr/golden",
    )
}

/// The evaluator's bytes in a Rust golden ELF, by `avr-nm -S`: the code
/// of `p3dx_eval` (the generated `eval` inlined into it) and the tables
/// (the statics of module `p3dx`, all in `.data`: flash for their initial
/// values and RAM; binutils-avr does not demangle v0 names, whose path
/// holds `4p3dx`).
fn rust_evaluator_bytes(elf: &Path) -> (u64, u64) {
    let nm = emu::tool("avr-nm", "binutils-avr");
    let out = Command::new(nm).arg("-S").arg(elf).output().unwrap();
    assert!(out.status.success());
    let (mut code, mut tables) = (None, 0);
    for l in String::from_utf8(out.stdout).unwrap().lines() {
        let f: Vec<&str> = l.split_whitespace().collect();
        let [_, size, kind, name] = f[..] else {
            continue;
        };
        let size = u64::from_str_radix(size, 16).unwrap();
        if name == "p3dx_eval" {
            code = Some(size);
        } else if (name.contains("::p3dx::") || name.contains("4p3dx"))
            && matches!(kind, "d" | "D" | "r" | "R" | "b" | "B")
        {
            tables += size;
        }
    }
    (code.expect("no p3dx_eval in the ELF"), tables)
}

/// The library routines `p3dx_eval` calls, by `avr-objdump -d`.
fn rust_evaluator_calls(elf: &Path) -> Vec<String> {
    let objdump = emu::tool("avr-objdump", "binutils-avr");
    let out = Command::new(objdump).arg("-d").arg(elf).output().unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    let body = text
        .split("<p3dx_eval>:\n")
        .nth(1)
        .expect("no p3dx_eval in the disassembly");
    let body = body.split("\n\n").next().unwrap();
    let mut calls: Vec<String> = body
        .lines()
        .filter(|l| l.contains("call"))
        .filter_map(|l| Some(l.rsplit_once('<')?.1.trim_end_matches('>').to_string()))
        .collect();
    calls.sort();
    calls
}

#[test]
fn generated_rust_on_the_atmega328p_equals_the_c() {
    let dir = std::env::temp_dir().join(format!("fuzzy-simavr-rust-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let harness = harness(&dir);
    let elfs = build_rust_golden();
    for strategy in [Strategy::Inline, Strategy::Table] {
        let plan = emu::plan(strategy);
        let sub = dir.join(format!("{strategy:?}"));
        std::fs::create_dir_all(&sub).unwrap();
        let c_elf = build_avr(&plan, &sub, None);
        let c = run_golden(&harness, &c_elf, &format!("C {strategy:?}"));
        let name = format!("golden-{}.elf", format!("{strategy:?}").to_lowercase());
        let rust_elf = elfs.join(&name);
        let r = run_golden(&harness, &rust_elf, &format!("Rust {strategy:?}"));
        for ((e, de), (got, want)) in inputs::Golden::new().zip(r.evals.iter().zip(&c.evals)) {
            assert_eq!(
                got.0, want.0,
                "{strategy:?} at e={e}, de={de}: the Rust on the AVR differs from the C"
            );
            assert_eq!(
                got.0.as_slice(),
                plan.eval(&[e as i64, de as i64]).as_slice(),
                "{strategy:?} at e={e}, de={de}: the Rust on the AVR differs from the plan"
            );
        }
        let (rs, cs) = (Spread::of(&cycles(&r)), Spread::of(&cycles(&c)));
        let (code, tables) = rust_evaluator_bytes(&rust_elf);
        // The C's evaluator alone, as the benchmarks measure it.
        let obj = sub.join("p3dx.o");
        let out = Command::new(emu::tool("avr-gcc", "gcc-avr"))
            .args(["-mmcu=atmega328p", "-Os", "-std=c99", "-c", "-o"])
            .arg(&obj)
            .arg(sub.join("p3dx.c"))
            .output()
            .unwrap();
        assert!(out.status.success());
        let c_size = emu::avr::size(&obj);
        let n = rs.assert_constant(&format!("ATmega328P Rust {strategy:?} cycles"));
        let m = cs.assert_constant(&format!("ATmega328P C {strategy:?} cycles"));
        println!(
            "ATmega328P {strategy:?}: Rust {n} cycles, C {m} ({:.2}×); evaluator flash Rust {} B \
             (code {code} + tables {tables}), C {} B; RAM Rust {tables} B (the tables), C {} B; \
             Rust calls {:?}",
            n as f64 / m as f64,
            code + tables,
            c_size.flash(),
            c_size.ram(),
            rust_evaluator_calls(&rust_elf),
        );
        let (recorded, flash, names) = match strategy {
            Strategy::Table => (
                AVR_RUST_TABLE_CYCLES,
                AVR_RUST_TABLE_FLASH,
                "AVR_RUST_TABLE_CYCLES, AVR_RUST_TABLE_FLASH",
            ),
            _ => (
                AVR_RUST_INLINE_CYCLES,
                AVR_RUST_INLINE_FLASH,
                "AVR_RUST_INLINE_CYCLES, AVR_RUST_INLINE_FLASH",
            ),
        };
        assert!(
            n <= recorded && code + tables <= flash,
            "ATmega328P Rust {strategy:?}: {n} cycles, {} B, above the recorded {recorded} \
             cycles, {flash} B ({names} in tests/tests/avr_simavr.rs)",
            code + tables
        );
        if n < recorded || code + tables < flash {
            println!("ATmega328P Rust {strategy:?}: below the recorded figures: lower {names}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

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

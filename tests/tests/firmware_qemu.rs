//! Golden runs on emulated Cortex-M chips: the firmware under
//! `examples/firmware/golden` (the paper's controller through `fuzzy!`, both
//! strategies) is built for thumbv7m and thumbv6m, run under
//! `qemu-system-arm` on the LM3S6965 and the micro:bit, and every line it
//! prints is checked: equal to `Plan::eval` bit for bit, and within the
//! plan's stated bound of the interpreter.
//!
//! Instructions: the firmware's `count` binary brackets every evaluation
//! with two marker functions, and the TCG plugin of
//! `scripts/bench/insn_count.c` (built here) counts the instructions between
//! them. The table strategy must execute the same number of instructions on
//! every input of the list, on both cores, and so must the inline strategy
//! on Cortex-M3; a deliberately data-dependent function in the
//! same binary must be seen as not constant. `cargo test -p fuzzy-tests
//! --test firmware_qemu -- --nocapture` prints the counts.

mod emu;

use std::sync::OnceLock;

use emu::{Machine, Spread, inputs};
use fuzzy_targets::lower::Strategy;

fn golden(machine: Machine) {
    let elf = emu::firmware_elf(machine, "golden");
    let out = emu::run_qemu(machine, &elf, &[], &emu::firmware_dir());
    let text = String::from_utf8(out.stdout).unwrap();
    let plans = [emu::plan(Strategy::Inline), emu::plan(Strategy::Table)];
    let c = emu::paper();
    let mut lines = text.lines();
    let mut worst = [[0.0f64; 2]; 2];
    for (k, (e, de)) in inputs::Golden::new().enumerate() {
        let line = lines
            .next()
            .unwrap_or_else(|| panic!("{machine:?}: output ends after {k} lines:\n{text}"));
        let v: Vec<i64> = line
            .split(' ')
            .map(|x| x.parse().unwrap_or_else(|_| panic!("bad line {line:?}")))
            .collect();
        assert_eq!(v.len(), 6, "{machine:?}: bad line {line:?}");
        assert_eq!((v[0], v[1]), (e as i64, de as i64), "{machine:?}: line {k}");
        let want = c.eval(&[e as f64, de as f64]);
        for (s, plan) in plans.iter().enumerate() {
            let got = &v[2 + 2 * s..4 + 2 * s];
            assert_eq!(
                got,
                plan.eval(&[e as i64, de as i64]).as_slice(),
                "{machine:?} {:?} at e={e}, de={de}: differs from the plan",
                plan.strategy
            );
            for o in 0..2 {
                let err = (got[o] as f64 - want[o]).abs();
                assert!(
                    err <= plan.bound.errors[o].max + 1e-9,
                    "{machine:?} {:?} at e={e}, de={de}: error {err} above the stated {}",
                    plan.strategy,
                    plan.bound.errors[o].max
                );
                worst[s][o] = worst[s][o].max(err);
            }
        }
    }
    assert_eq!(
        lines.next(),
        Some(format!("done {}", inputs::COUNT).as_str())
    );
    assert_eq!(lines.next(), None);
    println!(
        "{machine:?}: {} inputs; max error inline {:?} (stated {:.3}), table {:?} (stated {:.3})",
        inputs::COUNT,
        worst[0],
        plans[0].bound.max(),
        worst[1],
        plans[1].bound.max()
    );
}

#[test]
fn golden_inputs_cover_corners_breakpoints_and_random() {
    let all: Vec<_> = inputs::Golden::new().collect();
    assert_eq!(all.len(), inputs::COUNT);
    assert!(all.len() >= 200);
    for must in [
        (-150, -100),
        (0, 0),
        (150, 100),
        (i16::MIN, i16::MAX),
        (1001, -501),
    ] {
        assert!(all.contains(&must), "{must:?} missing");
    }
    let random = &all[all.len() - inputs::RANDOM..];
    let distinct: std::collections::HashSet<_> = random.iter().collect();
    assert!(distinct.len() > inputs::RANDOM * 9 / 10);
    assert!(random.iter().any(|&(e, _)| e > 1000) && random.iter().any(|&(_, d)| d < -500));
}

#[test]
fn cortex_m3_lm3s6965_golden_run() {
    golden(Machine::Lm3s6965);
}

#[test]
fn cortex_m0_microbit_golden_run() {
    golden(Machine::Microbit);
}

/// Per-input instruction counts of the `count` binary on `machine`, the
/// empty interval subtracted: inline, table, data-dependent. One qemu run
/// per machine and test process.
fn instructions(machine: Machine) -> &'static [Vec<u64>; 3] {
    static RUNS: [OnceLock<[Vec<u64>; 3]>; 2] = [OnceLock::new(), OnceLock::new()];
    RUNS[machine as usize].get_or_init(|| {
        let elf = emu::firmware_elf(machine, "count");
        let iv = emu::count_instructions(machine, &elf, "fuzzy_mark_start", "fuzzy_mark_end");
        let n = inputs::COUNT;
        assert_eq!(
            iv.len(),
            1 + 3 * n,
            "{machine:?}: intervals counted (1 empty, then {n} per function)"
        );
        let empty = iv[0];
        let part = |k: usize| -> Vec<u64> {
            iv[1 + k * n..1 + (k + 1) * n]
                .iter()
                .map(|v| v - empty)
                .collect()
        };
        [part(0), part(1), part(2)]
    })
}

fn table_is_constant(machine: Machine) {
    let [inline, table, _] = instructions(machine);
    let inline = Spread::of(inline);
    let table = Spread::of(table);
    println!("{machine:?} inline: instructions per evaluation {inline}");
    println!("{machine:?} table: instructions per evaluation {table}");
    table.assert_constant(&format!("{machine:?} table instruction counts"));
    // The inline strategy's divisions are steps of long division, no
    // library call: its generated docs say constant time on Cortex-M3.
    inline.assert_constant(&format!("{machine:?} inline instruction counts"));
}

#[test]
fn cortex_m3_lm3s6965_table_instructions_are_constant() {
    table_is_constant(Machine::Lm3s6965);
}

/// What the generated Rust says of Cortex-M0 (thumbv6m), held here: on
/// Thumb-1 (no conditional execution) LLVM turns the table code's input
/// clamps and min/max into branches, so its instruction count varies and
/// the docs say "not constant time there". When the code becomes
/// branch-free on thumbv6m this test fails: then assert constancy, as on
/// the M3, and change the text in `targets/src/print.rs`.
#[test]
fn cortex_m0_microbit_table_instructions_vary_as_the_docs_say() {
    let [_, table, _] = instructions(Machine::Microbit);
    let table = Spread::of(table);
    println!("Microbit table: instructions per evaluation {table}");
    assert!(
        !table.is_constant(),
        "the table strategy now takes {table} instructions on every input on Cortex-M0: \
         it is constant time there; say so in targets/src/print.rs and assert it"
    );
    let code = fuzzy_targets::rust_fixed::emit(&emu::plan(Strategy::Table), &Default::default())
        .expect("the paper's table plan prints");
    assert!(
        code.contains("Cortex-M0 (thumbv6m)") && code.contains("not constant time there"),
        "the generated docs must say what this test measures: {code}"
    );
}

/// The constancy check can fail: the same binary, plugin and markers around
/// a function whose instruction count depends on its input.
#[test]
fn a_data_dependent_function_is_seen_as_not_constant() {
    for machine in Machine::ALL {
        let [inline, table, dd] = instructions(machine);
        let dd = Spread::of(dd);
        println!(
            "{machine:?}: instructions per evaluation: inline {}, table {}, data-dependent \
             function {dd}",
            Spread::of(inline),
            Spread::of(table)
        );
        assert!(
            !dd.is_constant(),
            "{machine:?}: the deliberately data-dependent function took {dd}: the \
             instruction count does not see the input"
        );
    }
}

//! Golden runs on emulated Cortex-M chips: the firmware under
//! `examples/firmware/golden` (the paper's controller through `fuzzy!`, both
//! strategies) is built for thumbv7m and thumbv6m, run under
//! `qemu-system-arm` on the LM3S6965 and the micro:bit, and every line it
//! prints is checked: equal to `Plan::eval` bit for bit, and within the
//! plan's stated bound of the interpreter.

mod emu;

use emu::{Machine, inputs};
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

//! The closed-loop firmware (`examples/firmware/follower`, binary `hil`) on
//! both emulated chips, against the virtual Pioneer 3-DX, beside the
//! simulator: `fuzzyc hil`'s run ([`fuzzyc::commands::hil_run::run`]) on
//! the LM3S6965 (Cortex-M3) and the micro:bit's nRF51822 (Cortex-M0) at
//! once, 30 s of robot time each on the circle `circle:0,1500,1500` from
//! (0, −500) facing +x (the start of the firmware's recorded run: 500 mm
//! outside, the circle centred (0, 2000) mm in the odometry frame), the
//! simulator's motion model; and `fuzzy_sim::simulate_with` of the same
//! controller (`examples/p3dx-tuned.fz`: e, e′ and the path's curvature,
//! inline strategy, the firmware's own code through `fuzzy!`), path, start
//! and motion.
//!
//! Measured in one run (settling / RMS settled / standing error /
//! overshoot / progress): simulator 7.9 s / 6.5 / −4.2 / 31.0 mm /
//! 4.35 m; Cortex-M3 8.3 s / 5.1 / −1.2 / 30.6 mm / 4.30 m; Cortex-M0
//! 8.3 s / 5.3 / −1.6 / 30.0 mm / 4.29 m; 300 of 300 SIPs answered on each
//! chip, no bad checksum on either side, 30.4 s of wall time for both
//! chips at once, each trajectory within 67 mm of the simulator's. The
//! firmware holds the three SIPs after SETO, so it starts 0.3 s after the
//! simulator, which shows in the progress and in the distance between the
//! trajectories. The tolerances below are a few times those differences
//! (they were set on Table 1 corrected, whose runs differed as much).

mod emu;

use std::thread;

use emu::Machine;
use fuzzy_runtime::kinematics::Pose;
use fuzzy_sim::{Metrics, Motion, SimOptions, simulate_with};
use fuzzyc::commands::hil_chip::Chip;
use fuzzyc::commands::hil_run::{self, HilError, HilOptions, HilReport};

// The firmware's controller: the tuned follower, e, e′ and the path's
// curvature (three inputs, the inline strategy).
fuzzy_macros::fuzzy!(
    file = "../examples/p3dx-tuned.fz",
    strategy = inline,
    module = p3dx
);

/// Robot time of each run, s.
const SECONDS: f32 = 30.0;

fn options(chip: Chip, firmware: std::path::PathBuf) -> HilOptions {
    HilOptions {
        chip,
        firmware,
        path: fuzzy_sim::parse_path("circle:0,1500,1500").unwrap(),
        start: Pose::from_p2os(0.0, -500.0, 0.0),
        motion: Motion::Simulator,
        seconds: SECONDS,
        operator: None,
    }
}

fn machine(chip: Chip) -> Machine {
    match chip {
        Chip::Lm3s6965 => Machine::Lm3s6965,
        Chip::Microbit => Machine::Microbit,
    }
}

fn close(what: &str, chip: Chip, got: f32, want: f32, tol: f32) {
    assert!(
        (got - want).abs() <= tol,
        "{chip:?}: {what} {got:.2}, the simulator's {want:.2} (tolerance {tol})"
    );
}

#[test]
fn the_firmware_follows_the_circle_on_both_chips_as_the_simulator_does() {
    emu::tool("qemu-system-arm", "qemu-system-arm");
    let runs: Vec<(Chip, HilOptions)> = Chip::ALL
        .into_iter()
        .map(|c| (c, options(c, emu::firmware_elf(machine(c), "hil"))))
        .collect();
    let sim_opts = SimOptions {
        start: runs[0].1.start,
        seconds: SECONDS,
        motion: Motion::Simulator,
        ..SimOptions::default()
    };
    let sim = simulate_with(p3dx::Fixed, p3dx::SIGNALS, &runs[0].1.path, &sim_opts);
    let want = Metrics::of(&sim);
    eprintln!("simulator:\n{}", want.summary());
    let handles: Vec<_> = runs
        .into_iter()
        .map(|(chip, opts)| {
            thread::spawn(move || {
                let r = hil_run::run(&opts, &mut |line| eprintln!("[{chip:?}] {line}"));
                (chip, r)
            })
        })
        .collect();
    for h in handles {
        let (chip, r) = h.join().unwrap();
        let report: HilReport = r.unwrap_or_else(|e| panic!("{chip:?}: {e}"));
        let m = Metrics::of(&report.trace);
        let f = report.firmware;
        eprintln!(
            "{chip:?}: {} SIPs sent, {} VEL2 received, robot bad checksums {}, firmware {f:?}, \
             {:.1} s wall, trajectory within {:.0} mm of the simulator's\n{}",
            report.sips_sent,
            report.vel2_heard,
            report.robot_bad_checksums,
            report.wall_s,
            report.trace.max_distance(&sim),
            m.summary()
        );
        let expected = (SECONDS * 10.0) as u32;
        assert_eq!(f.sips, expected, "{chip:?}: SIPs used\n{}", report.output);
        assert!(
            report.vel2_heard * 100 >= expected * 95,
            "{chip:?}: {} VEL2 for {expected} SIPs",
            report.vel2_heard
        );
        assert_eq!(
            (f.bad_checksums, f.bad_sips, f.rx_overruns, f.refused),
            (0, 0, 0, 0),
            "{chip:?}: {f:?}"
        );
        assert_eq!(report.robot_bad_checksums, 0, "{chip:?}");
        let (Some(t), Some(t_sim)) = (m.settling_s, want.settling_s) else {
            panic!("{chip:?}: not settled ({m:?}; simulator {want:?})");
        };
        close("settling time, s", chip, t, t_sim, 2.0);
        close("RMS |e| settled, mm", chip, m.rms_mm, want.rms_mm, 10.0);
        close("standing error, mm", chip, m.final_mm, want.final_mm, 10.0);
        close(
            "overshoot, mm",
            chip,
            m.overshoot_mm,
            want.overshoot_mm,
            20.0,
        );
        close("progress, m", chip, m.progress_m, want.progress_m, 0.3);
        // And on the chip, as in the simulator, within 10 mm of the line.
        assert!(m.rms_mm <= 10.0, "{chip:?}: RMS {} mm", m.rms_mm);
        let d = report.trace.max_distance(&sim);
        assert!(
            d < 200.0,
            "{chip:?}: {d:.0} mm from the simulator's trajectory"
        );
    }
}

#[test]
fn a_missing_firmware_names_the_command_that_builds_it() {
    emu::tool("qemu-system-arm", "qemu-system-arm");
    for chip in Chip::ALL {
        let opts = options(chip, "no/such/hil".into());
        let e = hil_run::run(&opts, &mut |_| {}).unwrap_err();
        assert!(matches!(e, HilError::NoFirmware { .. }), "{e:?}");
        let text = e.to_string();
        assert!(
            text.contains("cargo build --release --bin hil")
                && text.contains(chip.rust_target())
                && text.contains("--firmware"),
            "{text}"
        );
    }
}

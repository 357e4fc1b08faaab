//! `fuzzyc hil`: the firmware in a closed loop on an emulated chip, against
//! the virtual robot of `fuzzyc robot`, with the metrics of `fuzzyc sim`.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use fuzzy_runtime::kinematics::Pose;
use fuzzy_sim::Metrics;
use fuzzy_sim::spec::{OwnedPathSpec, outline};

use crate::failure::{self, Failure};
use crate::plot::{self, Run};
use crate::values;

use super::hil_chip::Chip;
use super::hil_run::{self, HilError, HilOptions, HilReport, SLACK_S};

/// `fuzzyc hil`
#[derive(Debug, Args)]
#[command(
    after_help = "What happens: the virtual Pioneer 3-DX of `fuzzyc robot` listens on a free
loopback port, at --start in its room; the chip's emulator starts with the
chip's UART connected to it and semihosting on. The firmware
(examples/firmware/follower, binary `hil`: the tuned follower
examples/p3dx-tuned.fz through fuzzy!, inline strategy, fed e, e′ and the
path's curvature) reads the path from
hil.cfg, connects (SYNC0, SYNC1, SYNC2, OPEN, ENABLE 1, SETO), answers each
SIP with one VEL2 for --duration seconds of robot time, leaves (ENABLE 0,
CLOSE) and prints its counters. The metrics are those of `fuzzyc sim`,
computed from the robot's true trajectory; compare them with
`fuzzyc sim examples/p3dx-tuned.fz --backend fixed`
on the same --path, --start and --motion.

The path and the start are in the room's frame, as for `fuzzyc sim`; the
firmware gets the path in its odometry frame (it starts at (0, 0) facing +x).
Past the end of an open path the firmware commands 0 and answers SIPs to the
end of --duration; the metrics end there, as `fuzzyc sim`'s run does.
The emulator is killed after --duration + 25 s of wall time, and on any
error. Build the firmware first (both chips):
  (cd examples/firmware && cargo build --release --bin hil \\
     --target thumbv7m-none-eabi --target thumbv6m-none-eabi)

With --operator ADDR (LM3S6965 only: the micro:bit's nRF51 has a single
UART), the chip's second UART (UART1) is the operator's radio: the emulator
listens on ADDR for `fuzzyc operator --tcp ADDR --key-file ...` and the
firmware waits, stopped, for an authenticated START (built-in key: the test
key 000102030405060708090a0b0c0d0e0f unless FUZZY_OPERATOR_KEY was set when
it was built). STOP, START, a new path and the speed scale then come from
the operator, and telemetry goes back at 4 Hz.

Exit codes: 0 done; 2 bad usage, a missing emulator or firmware, or an
emulator run that failed or timed out.

Examples:
  fuzzyc hil --chip lm3s6965 --path circle:0,1500,1500 --start 0,-500,0 --duration 30
  fuzzyc hil --chip microbit --path ellipse:-1000,1500,1000,1500,3000 --out out/hil
  fuzzyc hil --chip lm3s6965 --path polyline:docs/fig10-path.csv --motion wheels
  fuzzyc hil --chip lm3s6965 --operator 127.0.0.1:9000 --path circle:0,1500,1500 --duration 30"
)]
pub struct HilArgs {
    /// The chip, and so the emulator and the firmware's default path.
    #[arg(long, value_enum, default_value_t = Chip::Lm3s6965)]
    pub chip: Chip,
    /// The firmware's ELF. Default: where `cargo build --release --bin hil`
    /// in examples/firmware puts it for the chip (run from the repository's root).
    #[arg(long, value_name = "ELF")]
    pub firmware: Option<PathBuf>,
    /// The path to follow, as for `fuzzyc sim` (circle:XC,YC,R,
    /// ellipse:X1,Y1,X2,Y2,K, polyline:FILE.csv, arcs:FILE.csv; at most 64 points).
    #[arg(long, value_name = "SPEC", allow_hyphen_values = true, value_parser = values::path)]
    pub path: OwnedPathSpec,
    /// Start pose `x,y,heading`: mm, mm, degrees from the x-axis. Default:
    /// as `fuzzyc sim`'s (0.5 m outside a circle or ellipse, a polyline's
    /// first point). The room's walls only shape the sonar readings, which
    /// the firmware does not use.
    #[arg(long, value_name = "X,Y,HEADING", allow_hyphen_values = true, value_parser = values::start)]
    pub start: Option<Pose>,
    /// How the virtual robot's wheels follow VEL2 (`--motion`).
    #[command(flatten)]
    pub motion: values::MotionOpt,
    /// Robot time to run, s (the robot's clock is the wall clock).
    #[arg(
        long,
        default_value_t = 60.0,
        value_name = "T",
        allow_hyphen_values = true,
        value_parser = values::seconds
    )]
    pub duration: f32,
    /// Serve the operator link (the chip's second UART) on this TCP
    /// address for `fuzzyc operator --tcp ADDR`; the robot waits for START.
    #[arg(long, value_name = "ADDR")]
    pub operator: Option<SocketAddr>,
    /// Also write `trace.csv`, `trajectory.svg` and `error.svg` here, as `fuzzyc sim` does.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// Runs `fuzzyc hil`.
pub fn run(args: &HilArgs) -> Result<ExitCode, Failure> {
    if let Some(out) = &args.out {
        failure::prepare_dir(out, "--out")?;
    }
    let path = &args.path;
    let start = args.start.unwrap_or_else(|| path.default_start());
    let opts = HilOptions {
        chip: args.chip,
        firmware: args
            .firmware
            .clone()
            .unwrap_or_else(|| args.chip.default_firmware()),
        path: path.clone(),
        start,
        motion: args.motion.model(),
        seconds: args.duration,
        operator: args.operator,
    };
    eprintln!(
        "running {} on the {} ({}) for {} s of robot time from ({:.0}, {:.0}) mm, heading \
         {:.1}°, {} motion; the emulator is killed after {:.0} s ...",
        opts.firmware.display(),
        path,
        args.chip.about(),
        args.duration,
        start.x,
        start.y,
        start.theta().to_degrees(),
        opts.motion,
        args.duration + SLACK_S
    );
    if let Some(op) = args.operator {
        eprintln!(
            "the operator link listens on {op}: `fuzzyc operator --tcp {op} --key-file KEY \
             --script \"start; ...\"`; the robot waits for START"
        );
    }
    let report = hil_run::run(&opts, &mut |line| eprintln!("  {line}")).map_err(|e| match e {
        HilError::NoEmulator { .. }
        | HilError::NoFirmware { .. }
        | HilError::TooManyPoints(_)
        | HilError::NoOperatorUart(_) => Failure::Usage(e.to_string()),
        e => Failure::Serve(e.to_string()),
    })?;
    finish(args, path, &report)
}

fn finish(args: &HilArgs, path: &OwnedPathSpec, report: &HilReport) -> Result<ExitCode, Failure> {
    let f = &report.firmware;
    eprintln!(
        "robot: {} SIPs sent, {} VEL2 received, {} packets with a bad checksum; firmware: {} SIPs \
         used, {} VEL2 sent, {} bad checksums, {} bytes skipped, {} receive overruns; {:.1} s of \
         wall time",
        report.sips_sent,
        report.vel2_heard,
        report.robot_bad_checksums,
        f.sips,
        f.vel2,
        f.bad_checksums,
        f.skipped_bytes,
        f.rx_overruns,
        report.wall_s
    );
    let trace = &report.trace;
    if let Some(s) = trace.first_non_finite() {
        return Err(Failure::Usage(format!(
            "the path error is not finite at t = {} s (x = {}, y = {} mm); no metrics",
            s.t_s, s.pose.x, s.pose.y
        )));
    }
    if let Some(out) = &args.out {
        let title = format!("firmware on the {} ({})", path, args.chip.name());
        let svg = plot::trajectory(
            &title,
            &outline(path, 360),
            &[Run {
                label: format!("{} (true trajectory)", args.chip.name()),
                points: trace.points(),
            }],
        )?;
        let err_svg = plot::time_series(
            &format!("e(t): {title}"),
            "e (mm)",
            &[(
                "e".to_string(),
                trace.samples.iter().map(|s| (s.t_s, s.e_mm)).collect(),
            )],
        )?;
        let out = Some(out.as_path());
        failure::write_output(out, "trace.csv", &trace.csv())?;
        failure::write_output(out, "trajectory.svg", &svg)?;
        failure::write_output(out, "error.svg", &err_svg)?;
    }
    print!("{}", Metrics::of(trace).summary());
    Ok(ExitCode::SUCCESS)
}

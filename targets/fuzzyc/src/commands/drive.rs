//! `fuzzyc drive`: the runtime's path-following loop against a robot.

use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use clap::Args;
use fuzzy_runtime::host::{Driver, SERIAL_BAUDS, connect_tcp, open_serial};
use fuzzy_runtime::p2os::{LinkConfig, P3DX};
use fuzzy_sim::Metrics;
use fuzzy_sim::spec::{OwnedPathSpec, outline};

use crate::drive::{DriveEnd, DriveError, DriveOptions, DriveReport, Status, drive_evaluator};
use crate::evaluators::{self, Evaluator};
use crate::plot::{self, Run};

use crate::commands::sim::{BackendArg, backend};
use crate::failure::{self, Failure};
use crate::values::{self, StrategyArg};

/// `fuzzyc drive`
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("link").required(true).args(["tcp", "serial"])))]
#[command(
    after_help = "The path is in the robot's odometry frame: the robot starts at (0, 0)
facing +x (SETO is sent first). A circle whose bottom point is the start,
followed counter-clockwise, is circle:0,R,R.

The run ends after --seconds, at the end of an open path, on Ctrl-C,
SIGTERM or SIGHUP, when the link is lost, or when the path error stops
being finite; each time the robot is sent STOP, then ENABLE 0 and CLOSE,
and the log is written. --out is checked (created, writable) before
connecting. Exit codes: 0 time up or path end, 130 stopped by Ctrl-C,
SIGTERM or SIGHUP, 3 link lost, no connection or a non-finite path error,
2 bad usage (--out not a writable directory, say).

Examples:
  fuzzyc robot --tcp 127.0.0.1:8101 &
  fuzzyc drive examples/p3dx-corrected.fz --tcp 127.0.0.1:8101 --path circle:0,1500,1500 --seconds 60
  fuzzyc drive examples/p3dx.fz --serial /dev/ttyUSB0 --baud 9600 --path polyline:route.csv"
)]
pub struct DriveArgs {
    /// The controller (`.fz`, `.fll` or `.fis`): inputs fed by the signals it names (e mm, e′ mm/s by default), outputs (v_L, v_R mm/s).
    pub file: PathBuf,
    /// A robot or simulator over TCP, `HOST:PORT` (simulators use port 8101).
    #[arg(long, value_name = "HOST:PORT")]
    pub tcp: Option<String>,
    /// A robot on a serial port (its RS-232 host port).
    #[arg(long, value_name = "DEV")]
    pub serial: Option<String>,
    /// Baud rate for `--serial` (Pioneers use 9600 or 38400; 50 to 4000000).
    #[arg(long, default_value_t = SERIAL_BAUDS[0], value_parser = clap::value_parser!(u32).range(50..=4_000_000))]
    pub baud: u32,
    /// The path, in the odometry frame (mm): circle:XC,YC,R, ellipse:X1,Y1,X2,Y2,K,
    /// polyline:FILE.csv or arcs:FILE.csv.
    #[arg(long, value_name = "SPEC", allow_hyphen_values = true, value_parser = values::path)]
    pub path: OwnedPathSpec,
    /// Length of the run, s.
    #[arg(
        long,
        default_value_t = 60.0,
        value_name = "T",
        allow_hyphen_values = true,
        value_parser = values::seconds
    )]
    pub seconds: f32,
    /// Evaluator, as for `fuzzyc sim`.
    #[arg(long, value_enum, default_value_t = BackendArg::Interp)]
    pub backend: BackendArg,
    /// Fixed-point strategy for `--backend fixed`.
    #[arg(long, value_enum)]
    pub strategy: Option<StrategyArg>,
    /// DistConvFactor: mm per position unit in SIPs (0.485 on a stock P3-DX,
    /// 1.0 for firmware that reports mm; above 0, at most 10).
    #[arg(long, default_value_t = 0.485, value_name = "F", value_parser = values::dist_conv, allow_hyphen_values = true)]
    pub dist_conv: f32,
    /// Directory for `trace.csv` and `trajectory.svg`.
    #[arg(long, default_value = "out/drive", value_name = "DIR")]
    pub out: PathBuf,
}

/// Runs `fuzzyc drive`.
pub fn run(args: &DriveArgs) -> Result<ExitCode, Failure> {
    let path = &args.path;
    let seconds = args.seconds;
    // Before connecting: a run's log must have somewhere to go.
    failure::prepare_dir(&args.out, "--out")?;
    let c = failure::load(&args.file)?.into_controller()?;
    let b = backend(args.backend, args.strategy, c.strategy);
    let ev =
        Evaluator::new(&c, b).map_err(|e| Failure::Evaluator(args.file.clone(), Box::new(e)))?;
    let signals =
        evaluators::signals(&c).map_err(|e| Failure::Evaluator(args.file.clone(), Box::new(e)))?;
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // SIGINT, SIGTERM and SIGHUP (ctrlc's `termination` feature) all
        // ask the loop to stop the robot and write the log; another signal
        // while stopping is ignored, as the stop is bounded.
        if let Err(e) = ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst)) {
            eprintln!("warning: cannot catch Ctrl-C ({e}): it would end the run without STOP");
        }
    }
    let opts = DriveOptions {
        seconds,
        profile: P3DX.with_dist_conv(args.dist_conv),
        ..DriveOptions::default()
    };
    let live = std::io::stderr().is_terminal();
    let mut last_print = Instant::now() - Duration::from_secs(1);
    let mut status = |s: &Status| {
        // A live line on a terminal; one line a second otherwise (logs).
        let every = if live { 100 } else { 1000 };
        if last_print.elapsed() >= Duration::from_millis(every) {
            last_print = Instant::now();
            let mut err = std::io::stderr().lock();
            let _ = if live {
                write!(err, "\r{s}")
            } else {
                writeln!(err, "{s}")
            };
            let _ = err.flush();
        }
    };
    let report = match (&args.tcp, &args.serial) {
        (Some(addr), _) => {
            eprintln!("connecting to {addr} over TCP ...");
            let stream = connect_tcp(addr.as_str()).map_err(|error| {
                Failure::Robot(DriveError::Open {
                    target: addr.clone(),
                    error,
                    hint: " (is `fuzzyc robot` running?)",
                })
            })?;
            let mut d = Driver::new(stream, LinkConfig::default());
            drive_evaluator(&mut d, ev, &signals, path, &opts, &stop, &mut status)
        }
        (None, Some(dev)) => {
            eprintln!("opening {dev} at {} baud ...", args.baud);
            let port = open_serial(dev, args.baud).map_err(|e| {
                Failure::Robot(DriveError::Open {
                    target: dev.clone(),
                    error: e.into(),
                    hint: "",
                })
            })?;
            let mut d = Driver::new(port, LinkConfig::default());
            drive_evaluator(&mut d, ev, &signals, path, &opts, &stop, &mut status)
        }
        (None, None) => {
            return Err(Failure::Usage(
                "give --tcp HOST:PORT or --serial DEV".into(),
            ));
        }
    };
    if live {
        eprintln!();
    }
    finish(args, &c.name, path, report)
}

fn finish(
    args: &DriveArgs,
    name: &str,
    path: &OwnedPathSpec,
    report: DriveReport,
) -> Result<ExitCode, Failure> {
    // What was sent, not what the robot did: the link only says the bytes
    // left; a robot that froze may never read them.
    let stopped = if report.stopped_cleanly {
        "STOP, ENABLE 0 and CLOSE sent to the robot"
    } else {
        "could not send STOP / CLOSE: the robot's own watchdog stops its wheels \
         about 2 s after the last command it read"
    };
    eprintln!(
        "{} SIPs used; {} packets with a bad checksum, {} bytes skipped",
        report.sips, report.stats.bad_checksum, report.stats.skipped_bytes
    );
    if !report.trace.samples.is_empty() {
        let out = Some(args.out.as_path());
        failure::write_output(out, "trace.csv", &report.trace.csv())?;
        let svg = plot::trajectory(
            &format!("{name} driving the {}", path),
            &outline(path, 360),
            &[Run {
                label: format!("{name} (odometry)"),
                points: report.trace.points(),
            }],
        )?;
        failure::write_output(out, "trajectory.svg", &svg)?;
        if report.trace.first_non_finite().is_none() {
            print!("{}", Metrics::of(&report.trace).summary());
        } else {
            eprintln!("no metrics: the path error was not finite");
        }
    }
    match report.end {
        Ok(DriveEnd::TimeUp) => {
            eprintln!("time up after {} s: {stopped}", args.seconds);
            Ok(ExitCode::SUCCESS)
        }
        Ok(DriveEnd::PathEnd) => {
            eprintln!("end of the path reached: {stopped}");
            Ok(ExitCode::SUCCESS)
        }
        Ok(DriveEnd::Interrupted) if report.sips == 0 && report.trace.samples.is_empty() => {
            eprintln!("interrupted before the run started: CLOSE sent, the link closed");
            Ok(ExitCode::from(130))
        }
        Ok(DriveEnd::Interrupted) => {
            eprintln!("interrupted: {stopped}");
            Ok(ExitCode::from(130))
        }
        Err(e @ DriveError::SipTimeout(_)) if report.stopped_cleanly => {
            eprintln!(
                "{stopped}; the robot had stopped answering, so whether it read them \
                 is not known (its watchdog stops the wheels about 2 s after the last \
                 command it read)"
            );
            Err(Failure::Robot(e))
        }
        Err(e) => {
            eprintln!("{stopped}");
            Err(Failure::Robot(e))
        }
    }
}

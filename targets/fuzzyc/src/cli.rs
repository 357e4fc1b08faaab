//! The command line: the subcommands, each defined in its own module
//! under [`crate::commands`] with its arguments beside it.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::commands;

/// Check, evaluate and compile fuzzy controllers written in `.fz`,
/// fuzzylite's FLL or MATLAB's FIS.
///
/// A controller has inputs with membership terms, outputs and rules:
/// Mamdani, Takagi–Sugeno or Tsukamoto, as fuzzylite 6 defines them.
/// `fuzzyc` checks it, evaluates it with the reference interpreter (the
/// same answers as fuzzylite), converts between the formats, and compiles
/// it to branch-free integer C and Rust for microcontrollers, with its
/// worst-case error against the interpreter stated.
#[derive(Debug, Parser)]
#[command(name = "fuzzyc", version, propagate_version = true)]
#[command(after_help = "Examples:
  fuzzyc check examples/p3dx.fz
  fuzzyc eval tipper.fll --data tipper.fld -o out.fld
  fuzzyc convert tipper.fis -o tipper.fz
  fuzzyc eval examples/p3dx.fz --at e=120,de=-30 --explain
  fuzzyc eval examples/p3dx.fz --grid 21 > surface.csv
  fuzzyc build examples/p3dx.fz --target fll -o out/
  fuzzyc build examples/p3dx.fz --target c --strategy table -o out/
  fuzzyc report examples/p3dx.fz
  fuzzyc p2os decode capture.txt
  fuzzyc tune examples/p3dx-tunable.fz --generations 20
  fuzzyc robot --tcp 127.0.0.1:8101
  fuzzyc operator --serial /dev/ttyUSB1 --key-file robot.key --path circle:0,1500,1500

Exit codes: 0 done; 1 the controller is invalid or cannot be compiled as
asked; 2 bad usage or a file that cannot be read or written; 3 the robot
did not connect or the link to it was lost; 4 a figure could not be drawn;
130 interrupted (`drive`: Ctrl-C, SIGTERM or SIGHUP, after stopping the
robot and writing the log).")]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Check a controller and print every error and warning.
    ///
    /// Exits with 1 if there is an error, 0 if there are only warnings.
    Check(commands::check::CheckArgs),
    /// Evaluate a controller with the reference interpreter.
    ///
    /// `--at` evaluates one point (add `--explain` for the degrees of every
    /// term and the strength of every rule); `--grid N` prints the control
    /// surface on an N×N grid over the inputs' ranges as CSV.
    Eval(commands::eval::EvalArgs),
    /// Convert a controller between `.fz`, FLL and FIS (read) and `.fz`,
    /// FLL (written).
    Convert(commands::convert::ConvertArgs),
    /// Compile a controller for a target.
    Build(commands::build::BuildArgs),
    /// Compare the fixed-point strategies: error bound, table bytes, operations.
    Report(commands::report::ReportArgs),
    /// Tools for the P2OS protocol of Pioneer robots.
    #[command(subcommand)]
    P2os(commands::p2os::P2osCommand),
    /// Serve a virtual Pioneer 3-DX over TCP, as the Pioneer simulators do.
    ///
    /// It answers the P2OS connection sequence, sends a SIP every 100 ms after
    /// OPEN (on absolute deadlines: no drift), answers CONFIG with its limits,
    /// obeys VEL, RVEL, VEL2, STOP, ESTOP, ENABLE, SETO and PULSE, and stops
    /// its wheels after 2 s of silence; --motion picks how its wheels follow
    /// the commands (the simulator's model by default). One client at a time: another
    /// that connects meanwhile reads a line saying so and is closed at once;
    /// a client that sends no packet for --idle-timeout (5 s) is dropped.
    Robot(commands::robot::RobotArgs),
    /// Simulate the closed loop on a path: CSV log, SVG plot, metrics.
    ///
    /// The paper's Section 6: every 100 ms the runtime's path follower
    /// computes e and e′ and the controller's wheel speeds; VEL2 quantises
    /// them to 20 mm/s, the robot follows within the limits of the motion
    /// model (--motion: the MobileRobots simulator's by default) and the
    /// model (6) moves it in 10 ms steps.
    Sim(commands::sim::SimArgs),
    /// Tune a controller's tunable constants by a genetic algorithm.
    ///
    /// The constants declared `const M = 150.0 tune LO ..= HI;` are searched
    /// within their ranges on closed-loop runs (the paper's paths, a 1 m
    /// circle, seeded noise): cost RMS |e| with penalties for overshoot,
    /// slow settling and runs that never settle. Writes the tuned `.fz`, a
    /// plot of the cost by generation and a before/after table.
    Tune(commands::tune::TuneArgs),
    /// Reproduce the paper's Figs. 7-10 and write the metrics table.
    ///
    /// Runs Table 1 as printed and the corrected table on the four paths,
    /// the circles with every backend, and writes SVGs and `paper.md`.
    Paper(commands::paper::PaperArgs),
    /// Compare path followers on training and held-out runs.
    ///
    /// Each controller on the tuner's scenarios and on held-out ones (other
    /// radii, sharper bends, more noise, another slip), the last also in
    /// fixed point and on the per-wheel model; writes `control.md` and its
    /// trajectories on the paper's figures.
    Compare(commands::compare::CompareArgs),
    /// Follow a path with a robot over TCP or a serial port.
    ///
    /// The runtime's loop (P2OS driver and path follower) against a real
    /// Pioneer or `fuzzyc robot`: a live status line, a CSV log and a plot.
    Drive(commands::drive::DriveArgs),
    /// Run the firmware on an emulated chip in a closed loop with the virtual robot.
    ///
    /// The `hil` firmware of examples/firmware on qemu's LM3S6965 or micro:bit,
    /// its UART on the virtual Pioneer 3-DX's TCP port: the P2OS connection,
    /// one VEL2 per SIP, then the metrics of `fuzzyc sim` from the robot's true
    /// trajectory.
    Hil(commands::hil::HilArgs),
    /// The operator's console for a robot's radio link: STOP, START, paths.
    ///
    /// Sends authenticated commands (STOP, START, a path, the speed scale)
    /// to a robot's operator station over TCP or a serial radio modem,
    /// shows its telemetry live and logs every frame; keys on a terminal,
    /// or a script (--script, or standard input) for tests and demos.
    Operator(commands::operator::OperatorArgs),
    /// Draw membership functions and control surfaces as SVG.
    ///
    /// Each input's terms, and each output's surface from the interpreter
    /// beside the fixed-point code's, with a map of the error.
    Plot(commands::plot::PlotArgs),
}

/// Runs the command line: parses it, runs the subcommand, prints a failure
/// and returns its exit code ([`crate::Failure::exit_code`]).
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Check(args) => commands::check::run(&args),
        Command::Eval(args) => commands::eval::run(&args),
        Command::Convert(args) => commands::convert::run(&args),
        Command::Build(args) => commands::build::run(&args),
        Command::Report(args) => commands::report::run(&args),
        Command::P2os(commands::p2os::P2osCommand::Decode(args)) => commands::p2os::decode(&args),
        Command::Robot(args) => commands::robot::run(&args),
        Command::Sim(args) => commands::sim::run(&args),
        Command::Tune(args) => commands::tune::run(&args),
        Command::Paper(args) => commands::paper::run(&args),
        Command::Compare(args) => commands::compare::run(&args),
        Command::Drive(args) => commands::drive::run(&args),
        Command::Plot(args) => commands::plot::run(&args),
        Command::Hil(args) => commands::hil::run(&args),
        Command::Operator(args) => commands::operator::run(&args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

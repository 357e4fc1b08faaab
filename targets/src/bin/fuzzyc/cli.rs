//! Command-line interface definition.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

/// Check, evaluate and compile fuzzy controllers written in `.fz`.
///
/// A `.fz` file describes a zero-order Sugeno controller: inputs with
/// membership terms, singleton outputs and a rule table. `fuzzyc` checks it,
/// evaluates it with the reference interpreter, and compiles it for
/// microcontrollers and for peers such as fuzzylite.
#[derive(Debug, Parser)]
#[command(name = "fuzzyc", version, propagate_version = true)]
#[command(after_help = "Examples:
  fuzzyc check examples/p3dx.fz
  fuzzyc eval examples/p3dx.fz --at e=120,de=-30 --explain
  fuzzyc eval examples/p3dx.fz --grid 21 > surface.csv
  fuzzyc build examples/p3dx.fz --target fll -o out/
  fuzzyc build examples/p3dx.fz --target c --strategy table -o out/
  fuzzyc report examples/p3dx.fz
  fuzzyc p2os decode capture.txt
  fuzzyc robot --tcp 127.0.0.1:8101")]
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
    Check(CheckArgs),
    /// Evaluate a controller with the reference interpreter.
    ///
    /// `--at` evaluates one point (add `--explain` for the degrees of every
    /// term and the strength of every rule); `--grid N` prints the control
    /// surface on an N×N grid over the inputs' ranges as CSV.
    Eval(EvalArgs),
    /// Compile a controller for a target.
    Build(BuildArgs),
    /// Compare the fixed-point strategies: error bound, table bytes, operations.
    Report(ReportArgs),
    /// Tools for the P2OS protocol of Pioneer robots.
    #[command(subcommand)]
    P2os(P2osCommand),
    /// Serve a virtual Pioneer 3-DX over TCP, as the Pioneer simulators do.
    ///
    /// It answers the P2OS connection sequence, sends a SIP every 100 ms after
    /// OPEN, obeys VEL, RVEL, VEL2, STOP, ESTOP, ENABLE, SETO and PULSE, and
    /// stops its wheels after 2 s of silence. One client at a time.
    Robot(RobotArgs),
    /// Simulate the closed loop on a path: CSV log, SVG plot, metrics.
    ///
    /// The paper's Section 6: every 100 ms the runtime's path follower
    /// computes e and e′ and the controller's wheel speeds; VEL2 quantises
    /// them to 20 mm/s, the wheels follow within the P3-DX's acceleration
    /// limits and the model (6) moves the robot in 10 ms steps.
    Sim(crate::sim::SimArgs),
    /// Reproduce the paper's Figs. 7-10 and write the metrics table.
    ///
    /// Runs Table 1 as printed and the corrected table on the four paths,
    /// the circles with every backend, and writes SVGs and `paper.md`.
    Paper(crate::paper::PaperArgs),
    /// Follow a path with a robot over TCP or a serial port.
    ///
    /// The runtime's loop (P2OS driver and path follower) against a real
    /// Pioneer or `fuzzyc robot`: a live status line, a CSV log and a plot.
    Drive(crate::drive::DriveArgs),
    /// Draw membership functions and control surfaces as SVG.
    ///
    /// Each input's terms, and each output's surface from the interpreter
    /// beside the fixed-point code's, with a map of the error.
    Plot(crate::plot::PlotArgs),
}

/// `fuzzyc report`
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// The `.fz` file.
    pub file: PathBuf,
    /// Table densities (sub-cells per breakpoint cell) for the trade-off table.
    #[arg(long, value_delimiter = ',', default_values_t = [2u32, 4, 6, 8, 16])]
    pub densities: Vec<u32>,
}

/// `fuzzyc p2os ...`
#[derive(Debug, Subcommand)]
pub enum P2osCommand {
    /// Decode packets: hex, one packet a line (`FA FB 03 1D 00 1D`), or a raw
    /// capture with `--raw`; prints each packet's type, fields and checksum.
    Decode(P2osDecodeArgs),
}

/// `fuzzyc p2os decode`
#[derive(Debug, Args)]
pub struct P2osDecodeArgs {
    /// The capture; standard input if absent or `-`.
    pub file: Option<PathBuf>,
    /// The input is raw bytes as read from the serial line, not hex text.
    #[arg(long)]
    pub raw: bool,
}

/// `fuzzyc robot`
#[derive(Debug, Args)]
pub struct RobotArgs {
    /// Address to listen on (loopback by default, port 8101 as the Pioneer simulators).
    #[arg(long, default_value = "127.0.0.1:8101", value_name = "HOST:PORT")]
    pub tcp: String,
    /// Serve on a new pseudo-terminal instead of TCP; its device path is printed.
    #[arg(long, conflicts_with = "tcp")]
    pub pty: bool,
    /// The rectangular room, `WIDTH,HEIGHT` in mm (the sonars see its walls).
    #[arg(long, value_name = "W,H", allow_hyphen_values = true)]
    pub room: Option<String>,
    /// Start pose `x,y,theta`: mm, mm, degrees from the x-axis (P2OS convention).
    #[arg(long, value_name = "X,Y,THETA", allow_hyphen_values = true)]
    pub start: Option<String>,
    /// Add seeded wheel-speed noise.
    #[arg(long, value_name = "SEED")]
    pub noise_seed: Option<u64>,
    /// Standard deviation of that noise, mm/s.
    #[arg(long, default_value_t = 5.0, value_name = "MM_S")]
    pub noise_mm_s: f32,
    /// Fault injection: the probability that each byte sent is dropped.
    #[arg(long, default_value_t = 0.0, value_name = "P")]
    pub drop: f32,
    /// Fault injection: the probability that each byte sent has a bit flipped.
    #[arg(long, default_value_t = 0.0, value_name = "P")]
    pub corrupt: f32,
    /// Fault injection: the probability that a whole packet sent is corrupted
    /// (every byte with a bit flipped), as a burst of line noise.
    #[arg(long, default_value_t = 0.0, value_name = "P")]
    pub corrupt_packets: f32,
    /// Fault injection: latency added to every byte sent, ms.
    #[arg(long, default_value_t = 0, value_name = "MS")]
    pub delay_ms: u32,
}

/// `fuzzyc check`
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The `.fz` file.
    pub file: PathBuf,
}

/// `fuzzyc eval`
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("mode").required(true).args(["at", "grid"])))]
pub struct EvalArgs {
    /// The `.fz` file.
    pub file: PathBuf,
    /// Input values, as `name=value` pairs separated by commas: `e=12,de=-3`.
    #[arg(long, value_name = "NAME=VALUE,...", allow_hyphen_values = true)]
    pub at: Option<String>,
    /// With `--at`: show each term's degree and each rule's strength.
    #[arg(long, requires = "at")]
    pub explain: bool,
    /// Print the outputs on an N×N grid (N points for one input) as CSV.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(2..=2001))]
    pub grid: Option<u32>,
}

/// `fuzzyc build`
#[derive(Debug, Args)]
pub struct BuildArgs {
    /// The `.fz` file.
    pub file: PathBuf,
    /// What to generate.
    #[arg(long, value_enum)]
    pub target: Target,
    /// Fixed-point strategy for `c` (and `rust-fixed`): the `.fz`'s `strategy`, else inline.
    #[arg(long, value_enum)]
    pub strategy: Option<StrategyArg>,
    /// Directory to write into (created if missing); standard output if absent.
    #[arg(short, long, value_name = "DIR")]
    pub output: Option<PathBuf>,
}

/// A fixed-point strategy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum StrategyArg {
    /// Membership, rule strengths and one division per output.
    Inline,
    /// An interpolated control surface computed at build time.
    Table,
}

/// A code-generation target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Target {
    /// fuzzylite's FLL language, for evaluation by a peer.
    Fll,
    /// C99 fixed point: a header and a source (`NAME.h`, `NAME.c`).
    C,
    /// Rust, `f32`, `core` only.
    RustFloat,
    /// Rust fixed point: branch-free, panic-free, `core` only.
    RustFixed,
}

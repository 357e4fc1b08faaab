//! `fuzzyc sim`: the closed loop of the paper's Section 6 on one path.

use std::path::PathBuf;
use std::process::ExitCode;

use crate::plot::{self, Run};
use clap::{Args, ValueEnum};
use fuzzy_runtime::kinematics::Pose;
use fuzzy_sim::spec::{OwnedPathSpec, outline};
use fuzzy_sim::{Metrics, SensorNoise, SimOptions};
use fuzzy_targets::lower::Strategy;

use crate::evaluators::{self, Backend, Evaluator};

use crate::failure::{self, Failure};
use crate::values::{self, StrategyArg};

/// `fuzzyc sim`
#[derive(Debug, Args)]
#[command(
    after_help = "Paths (mm; followed counter-clockwise, e > 0 outside / right of travel):
  circle:XC,YC,R            (7)
  ellipse:X1,Y1,X2,Y2,K     (9): foci and the sum of distances K
  polyline:FILE.csv         (12)-(15): one `x,y` a line, a line `closed` closes it
  arcs:FILE.csv             (16): arcs through the robot and the next two points
Every coordinate and length is at most 1e6 mm (1 km) in magnitude, a start
heading at most 360°: positions are f32, which still resolves 1/16 mm there.
A CSV may start with a UTF-8 byte-order mark; a bad line is named with its
line and column.

Examples:
  fuzzyc sim examples/p3dx.fz --path circle:0,0,1500 --start 2500,0,90
  fuzzyc sim examples/p3dx-corrected.fz --path circle:0,0,1500 --backend fixed --strategy table
  fuzzyc sim examples/p3dx.fz --path polyline:docs/fig10-path.csv --start -500,-400,0 --noise-seed 1
  fuzzyc sim examples/p3dx.fz --path circle:0,1500,1500 --start 0,0,0 --motion wheels
  fuzzyc sim examples/p3dx-tuned.fz --path circle:0,0,1000 --start 1500,0,90 --slip 0,0.05"
)]
pub struct SimArgs {
    /// The controller (`.fz`, `.fll` or `.fis`): inputs (e mm, e′ mm/s), outputs (v_L, v_R mm/s).
    pub file: PathBuf,
    /// The path to follow (see below).
    #[arg(long, value_name = "SPEC", allow_hyphen_values = true, value_parser = values::path)]
    pub path: OwnedPathSpec,
    /// Start pose `x,y,heading`: mm, mm, degrees from the x-axis (P2OS
    /// convention). Default: 0.5 m outside a circle or ellipse heading
    /// along it, or a polyline's first point heading along it.
    #[arg(long, value_name = "X,Y,HEADING", allow_hyphen_values = true, value_parser = values::start)]
    pub start: Option<Pose>,
    /// Evaluator: `interp` (f64 reference), `float` (the rust_float
    /// arithmetic in f32), `fixed` (the fixed-point plan, bit-exact with
    /// the generated code).
    #[arg(long, value_enum, default_value_t = BackendArg::Interp)]
    pub backend: BackendArg,
    /// Fixed-point strategy for `--backend fixed`: the `.fz`'s, else inline.
    #[arg(long, value_enum)]
    pub strategy: Option<StrategyArg>,
    /// Length of the run, s (an open path ends it earlier).
    #[arg(
        long,
        default_value_t = 60.0,
        value_name = "T",
        allow_hyphen_values = true,
        value_parser = values::seconds
    )]
    pub seconds: f32,
    /// Seed of Gaussian noise on the pose the controller sees (none without it).
    #[arg(long, value_name = "SEED")]
    pub noise_seed: Option<u64>,
    /// Standard deviation of that noise on x and y, mm (0 to 10000).
    #[arg(long, default_value_t = 5.0, value_name = "MM", value_parser = values::noise_mm, allow_hyphen_values = true)]
    pub noise_mm: f32,
    /// Standard deviation of that noise on the heading, degrees (0 to 180).
    #[arg(long, default_value_t = 0.5, value_name = "DEG", value_parser = values::noise_deg, allow_hyphen_values = true)]
    pub noise_deg: f32,
    /// Low-pass e′ with this time constant, s (0: the plain Δe/Δt of (8); at most 3600).
    #[arg(long, default_value_t = 0.0, value_name = "S", value_parser = values::time_constant, allow_hyphen_values = true)]
    pub rate_tau: f32,
    /// How the wheels follow VEL2 (`--motion`).
    #[command(flatten)]
    pub motion: values::MotionOpt,
    /// Each command takes effect this long after the pose it was computed
    /// from, ms (0 to 10000): a robot reports its pose in a SIP and acts on
    /// a command at its own next cycle, so a real loop runs late.
    #[arg(long, default_value_t = 0, value_name = "MS", value_parser = values::latency_ms)]
    pub latency: u32,
    /// Wheel slip `LEFT,RIGHT`: the fraction of each wheel's speed lost to
    /// the floor, 0 to 0.5 each (none by default). The robot moves on what
    /// the wheels keep and the controller sees where it went, so unequal
    /// slip is a steady pull to one side.
    #[arg(long, value_name = "LEFT,RIGHT", value_parser = values::slip)]
    pub slip: Option<[f32; 2]>,
    /// Directory for `trace.csv`, `trajectory.svg` and `error.svg`.
    #[arg(long, default_value = "out/sim", value_name = "DIR")]
    pub out: PathBuf,
}

/// An evaluator on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BackendArg {
    /// The reference interpreter, f64.
    Interp,
    /// The rust_float back end's arithmetic, f32.
    Float,
    /// The fixed-point plan (bit-exact with the generated C and Rust).
    Fixed,
}

/// The backend for `--backend` and `--strategy`, given the controller's own strategy.
pub fn backend(arg: BackendArg, s: Option<StrategyArg>, declared: Option<Strategy>) -> Backend {
    match arg {
        BackendArg::Interp => Backend::Interp,
        BackendArg::Float => Backend::Float,
        BackendArg::Fixed => {
            Backend::Fixed(values::strategy(s).or(declared).unwrap_or(Strategy::Inline))
        }
    }
}

/// Runs `fuzzyc sim`.
pub fn run(args: &SimArgs) -> Result<ExitCode, Failure> {
    let path = &args.path;
    let start = args.start.unwrap_or_else(|| path.default_start());
    let seconds = args.seconds;
    failure::prepare_dir(&args.out, "--out")?;
    let c = failure::load(&args.file)?.into_controller()?;
    let b = backend(args.backend, args.strategy, c.strategy);
    if matches!(b, Backend::Fixed(_)) {
        eprintln!(
            "lowering `{}` to fixed point ({b}) and measuring its error ...",
            c.name
        );
    }
    let ev =
        Evaluator::new(&c, b).map_err(|e| Failure::Evaluator(args.file.clone(), Box::new(e)))?;
    let signals =
        evaluators::signals(&c).map_err(|e| Failure::Evaluator(args.file.clone(), Box::new(e)))?;
    let opts = SimOptions {
        start,
        seconds,
        noise: args.noise_seed.map(|seed| SensorNoise {
            seed,
            position_mm: args.noise_mm,
            heading_rad: args.noise_deg.to_radians(),
        }),
        rate_tau_s: args.rate_tau,
        motion: args.motion.model(),
        latency_ms: args.latency,
        slip: args.slip.unwrap_or_default(),
        ..SimOptions::default()
    };
    eprintln!(
        "simulating `{}` ({b}, {} motion) on the {} for {seconds} s from ({:.0}, {:.0}) mm, heading {:.1}° ...",
        c.name,
        opts.motion,
        path,
        start.x,
        start.y,
        start.theta().to_degrees()
    );
    let trace = evaluators::simulate(ev, &signals, path, &opts);
    if let Some(s) = trace.first_non_finite() {
        return Err(Failure::Usage(format!(
            "the run stopped at t = {} s: the path error is not finite there (e = {} mm, \
             e′ = {} mm/s at x = {}, y = {} mm); no metrics",
            s.t_s, s.e_mm, s.de_mm_s, s.pose.x, s.pose.y
        )));
    }
    let m = Metrics::of(&trace);
    let title = format!("{} ({b}) on the {}", c.name, path);
    let svg = plot::trajectory(
        &title,
        &outline(path, 360),
        &[Run {
            label: format!("{} ({b})", c.name),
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
    let out = Some(args.out.as_path());
    failure::write_output(out, "trace.csv", &trace.csv())?;
    failure::write_output(out, "trajectory.svg", &svg)?;
    failure::write_output(out, "error.svg", &err_svg)?;
    print!("{}", m.summary());
    Ok(ExitCode::SUCCESS)
}

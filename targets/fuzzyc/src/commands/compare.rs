//! `fuzzyc compare`: path followers side by side on the training and
//! held-out scenarios ([`crate::compare`]), written as `control.md` and
//! the last controller's trajectories on the paper's figures.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use fuzzy_targets::plan_file::{self, PlanFile};

use crate::compare::{Entry, write_control};
use crate::failure::{self, Failure};

/// The controllers of `docs/control.md`, in its order.
pub const DEFAULT_FILES: [&str; 5] = [
    "examples/p3dx.fz",
    "examples/p3dx-corrected.fz",
    "examples/p3dx-bias.fz",
    "examples/p3dx-integral.fz",
    "examples/p3dx-tuned.fz",
];

/// `fuzzyc compare`
#[derive(Debug, Args)]
#[command(
    after_help = "Runs each controller on the tuner's eight training scenarios and on
eight held-out ones the tuner never saw (other radii, a start at the
centre, a tighter ellipse, polylines with 60° and 90° bends, more noise,
another wheel slip), 90 s each, with `fuzzyc sim`'s closed loop on the
simulator's motion model. Each tuned controller (one with tunable
constants) also runs with the fixed-point plans of each strategy it takes
(from its .plan file when there is one) and the per-wheel model.

Writes into DIR: control.md (the controllers, the scenarios, how many runs
meet the goal of RMS |e| <= 10 mm after settling, overshoot <= 150 mm and
settling within 20 s, every run's metrics) and control-fig7-circle-outside.svg,
control-fig8-circle-inside.svg, control-fig9-ellipse.svg,
control-fig10-polyline.svg (the last controller on the paper's runs).

Examples:
  fuzzyc compare --out docs
  fuzzyc compare examples/p3dx-corrected.fz my-tuned.fz --out out/compare"
)]
pub struct CompareArgs {
    /// The controllers (`.fz`, `.fll` or `.fis`), in the order of the
    /// tables; the last is the one drawn. Default: the
    /// printed, corrected, bias-tuned, integral and tuned examples.
    pub files: Vec<PathBuf>,
    /// Directory to write into (created if missing).
    #[arg(long, default_value = "out/compare", value_name = "DIR")]
    pub out: PathBuf,
}

/// Runs `fuzzyc compare`.
pub fn run(args: &CompareArgs) -> Result<ExitCode, Failure> {
    failure::prepare_dir(&args.out, "--out")?;
    let files: Vec<PathBuf> = if args.files.is_empty() {
        DEFAULT_FILES.iter().map(PathBuf::from).collect()
    } else {
        args.files.clone()
    };
    let mut entries = Vec::new();
    for f in &files {
        let loaded = failure::load(f)?;
        let source = loaded.source.clone();
        let controller = loaded.into_controller()?;
        // A plan file that cannot be read is left aside: the fixed-point
        // runs then search and measure here, which is only slower.
        let plan = std::fs::read_to_string(plan_file::path_for(f))
            .ok()
            .and_then(|t| PlanFile::parse(&t).ok());
        entries.push(Entry {
            file: f.display().to_string(),
            source,
            controller,
            plan,
        });
    }
    let report = write_control(&entries, &args.out, |line| eprintln!("{line} ..."))
        .map_err(|e| Failure::Usage(e.to_string()))?;
    for f in &report.written {
        eprintln!("wrote {}", f.display());
    }
    Ok(ExitCode::SUCCESS)
}

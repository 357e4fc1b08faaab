//! `fuzzyc paper`: the paper's Figs. 7–10 and the metrics table.

use std::path::PathBuf;
use std::process::ExitCode;

use crate::paper::{Tables, write_paper_with};
use clap::Args;

use crate::failure::{self, Failure};
use crate::values::MotionArg;

/// `fuzzyc paper`
#[derive(Debug, Args)]
#[command(
    after_help = "Writes into DIR: fig7-circle-outside.svg, fig8-circle-inside.svg,
fig9-ellipse.svg, fig10-polyline.svg, fig7-error.svg, fig10-path.csv and
paper.md (the paths, the metrics table, the backends side by side, and the
fixed-point against float comparison).

Example:
  fuzzyc paper --out docs"
)]
pub struct PaperArgs {
    /// Directory to write into (created if missing).
    #[arg(long, default_value = "docs", value_name = "DIR")]
    pub out: PathBuf,
    /// Table 1 as printed.
    #[arg(long, default_value = "examples/p3dx.fz", value_name = "FILE")]
    pub printed: PathBuf,
    /// The corrected table.
    #[arg(
        long,
        default_value = "examples/p3dx-corrected.fz",
        value_name = "FILE"
    )]
    pub corrected: PathBuf,
    /// How the wheels follow VEL2 (see `fuzzyc sim --help`). `wheels`, the
    /// model docs/paper.md was made with, keeps the published figures
    /// reproducible; `simulator` reruns them on the MobileRobots
    /// simulator's model.
    #[arg(long, value_enum, default_value_t = MotionArg::Wheels, value_name = "MODEL")]
    pub motion: MotionArg,
}

/// Runs `fuzzyc paper`.
pub fn run(args: &PaperArgs) -> Result<ExitCode, Failure> {
    let printed = failure::load(&args.printed)?.into_controller()?;
    let corrected = failure::load(&args.corrected)?.into_controller()?;
    let tables = Tables {
        printed: &printed,
        corrected: &corrected,
    };
    let motion = args.motion.motion();
    let report = write_paper_with(&tables, &args.out, motion, |line| eprintln!("{line} ..."))
        .map_err(|e| Failure::Usage(e.to_string()))?;
    for f in &report.files {
        eprintln!("wrote {}", f.display());
    }
    for (t, b, d) in &report.fixed_vs_float_mm {
        println!("Fig. 7, {t} table: {b} trajectory within {d:.2} mm of float");
    }
    Ok(ExitCode::SUCCESS)
}

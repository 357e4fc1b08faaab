//! One module per subcommand, each with its arguments (`…Args`) beside
//! the function that runs it.

pub mod build;
pub mod check;
pub mod compare;
pub mod convert;
pub mod drive;
pub mod eval;
pub mod hil;
pub mod hil_chip;
pub mod hil_run;
pub mod operator;
pub mod p2os;
pub mod paper;
pub mod plot;
pub mod report;
pub mod robot;
pub mod sim;
pub mod tune;

use fuzzy_targets::lower::{LowerOptions, Progress, Stage, Strategy};

/// Stages estimated at less than this many seconds go unannounced.
const ANNOUNCE_SECONDS: f64 = 2.0;

/// Lowering options with `strategy` (else the controller's) whose long
/// stages are announced on stderr with their estimate before they start.
pub(crate) fn lower_options(strategy: Option<Strategy>) -> LowerOptions {
    LowerOptions {
        strategy,
        progress: Some(Progress(announce)),
        ..LowerOptions::default()
    }
}

fn announce(stage: &Stage) {
    if stage.seconds() >= ANNOUNCE_SECONDS {
        eprintln!(
            "  {}: about {:.1e} evaluation steps (~{:.0} s at opt-level 1; at most {:.1e} in all)",
            stage.task,
            stage.steps as f64,
            stage.seconds(),
            stage.limit as f64
        );
    }
}

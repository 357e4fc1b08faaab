//! `fuzzyc check`: every error and warning of a controller.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::failure::{Failure, compile};

/// `fuzzyc check`
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The controller: `.fz`, fuzzylite's `.fll` or MATLAB's `.fis`.
    pub file: PathBuf,
}

/// `fuzzyc check`
pub fn run(args: &CheckArgs) -> Result<ExitCode, Failure> {
    let (loaded, warnings) = compile(&args.file)?;
    let e = &loaded.engine;
    let blocks = match e.blocks.len() {
        1 => String::new(),
        n => format!(" in {n} blocks"),
    };
    eprintln!(
        "{}: controller `{}` is valid: {} inputs, {} outputs, {} rules{blocks}, {warnings} warning{}",
        args.file.display(),
        e.name,
        e.inputs.len(),
        e.outputs.len(),
        e.rule_count(),
        if warnings == 1 { "" } else { "s" }
    );
    if let Err((line, col, feature)) = &loaded.controller {
        let fixed = if e.inputs.len() <= 2 {
            "fixed-point code by the table strategy only (no inline strategy, no simulation)"
        } else {
            "float evaluation only (the table strategy takes one or two inputs; no simulation)"
        };
        eprintln!(
            "{}:{line}:{col}: outside the fixed-point class, so {fixed}: {feature}",
            args.file.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

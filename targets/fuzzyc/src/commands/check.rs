//! `fuzzyc check`: every error and warning of a controller.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use crate::failure::{Failure, compile};

/// `fuzzyc check`
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The `.fz` file.
    pub file: PathBuf,
}

/// `fuzzyc check`
pub fn run(args: &CheckArgs) -> Result<ExitCode, Failure> {
    let (c, warnings) = compile(&args.file)?;
    eprintln!(
        "{}: controller `{}` is valid: {} inputs, {} outputs, {} rules, {warnings} warning{}",
        args.file.display(),
        c.name,
        c.inputs.len(),
        c.outputs.len(),
        c.rules.len(),
        if warnings == 1 { "" } else { "s" }
    );
    Ok(ExitCode::SUCCESS)
}

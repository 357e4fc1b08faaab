//! `fuzzyc convert`: a controller from one format to another.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use fuzzy_dsl::Format;

use crate::failure::{self, Failure};

/// `fuzzyc convert`
#[derive(Debug, Args)]
#[command(
    after_help = "The output's format is its extension's (`.fz`, `.fll`); without -o,
`.fz` goes to standard output (or the format given by --to).

Examples:
  fuzzyc convert tipper.fll -o tipper.fz     fuzzylite's FLL as .fz
  fuzzyc convert tipper.fis -o tipper.fz     MATLAB's FIS as .fz
  fuzzyc convert examples/p3dx.fz --to fll   .fz as FLL, for fuzzylite"
)]
pub struct ConvertArgs {
    /// The controller: `.fz`, fuzzylite's `.fll` or MATLAB's `.fis`.
    pub file: PathBuf,
    /// Write here (`.fz` or `.fll`); standard output if absent.
    #[arg(short, long, value_name = "OUT")]
    pub output: Option<PathBuf>,
    /// The format to write, if not the output's extension.
    #[arg(long, value_enum)]
    pub to: Option<To>,
}

/// A format `convert` writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum To {
    /// This toolchain's `.fz`, with tables where the rules form a grid.
    Fz,
    /// fuzzylite's FLL.
    Fll,
}

/// Runs `fuzzyc convert`.
pub fn run(args: &ConvertArgs) -> Result<ExitCode, Failure> {
    let to = match (args.to, &args.output) {
        (Some(to), _) => to,
        (None, Some(path)) => match Format::from_path(path) {
            Some(Format::Fll) => To::Fll,
            Some(Format::Fz) => To::Fz,
            Some(Format::Fis) => {
                return Err(Failure::Usage(format!(
                    "{}: convert writes `.fz` and `.fll`, not `.fis`",
                    path.display()
                )));
            }
            None => {
                return Err(Failure::Usage(format!(
                    "{}: give the output a `.fz` or `.fll` extension, or --to",
                    path.display()
                )));
            }
        },
        (None, None) => To::Fz,
    };
    let loaded = failure::load(&args.file)?;
    let text = match to {
        To::Fz => fuzzy_dsl::syntax::write(&loaded.engine).map_err(|e| {
            Failure::Usage(format!(
                "{}: cannot be written as .fz: {e}",
                args.file.display()
            ))
        })?,
        To::Fll => fuzzy_dsl::fll::write(&loaded.engine),
    };
    match &args.output {
        Some(path) => {
            std::fs::write(path, &text).map_err(|e| Failure::Io(path.clone(), e))?;
            eprintln!("wrote {}", path.display());
        }
        None => print!("{text}"),
    }
    Ok(ExitCode::SUCCESS)
}

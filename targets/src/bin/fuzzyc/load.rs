//! Reading a `.fz` file and reporting its diagnostics.

use std::fmt;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use fuzzy_dsl::ir::Controller;

use crate::cli::CheckArgs;

/// Why a command could not finish.
#[derive(Debug)]
pub enum Failure {
    /// The file could not be read or written.
    Io(PathBuf, std::io::Error),
    /// The controller has errors; they were already printed.
    Invalid(usize),
    /// A bad command-line value.
    Usage(String),
}

impl Failure {
    /// The exit code: 1 for a bad controller, 2 for bad usage or I/O.
    pub fn exit_code(&self) -> u8 {
        match self {
            Failure::Invalid(_) => 1,
            Failure::Io(..) | Failure::Usage(_) => 2,
        }
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::Io(p, e) => write!(f, "{}: {e}", p.display()),
            Failure::Invalid(n) => write!(
                f,
                "the controller has {n} error{}",
                if *n == 1 { "" } else { "s" }
            ),
            Failure::Usage(m) => f.write_str(m),
        }
    }
}

/// A checked controller and where it came from.
pub struct Loaded {
    /// The checked controller.
    pub controller: Controller,
}

fn color() -> bool {
    std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none()
}

/// Reads, parses and checks `path`, printing every diagnostic to stderr.
/// Returns the controller and the number of warnings.
fn compile(path: &Path) -> Result<(Controller, usize), Failure> {
    let source = std::fs::read_to_string(path).map_err(|e| Failure::Io(path.to_path_buf(), e))?;
    let checked = fuzzy_dsl::compile(&source);
    let name = path.display().to_string();
    eprint!("{}", checked.diagnostics.render(&name, &source, color()));
    let errors = checked.diagnostics.iter().filter(|d| d.is_error()).count();
    let warnings = checked.diagnostics.len() - errors;
    match checked.controller {
        Some(c) => Ok((c, warnings)),
        None => Err(Failure::Invalid(errors)),
    }
}

/// Loads a controller for a command that goes on to use it.
pub fn load(path: &Path) -> Result<Loaded, Failure> {
    compile(path).map(|(controller, _)| Loaded { controller })
}

/// `fuzzyc check`
pub fn check(args: &CheckArgs) -> Result<ExitCode, Failure> {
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

/// Writes `text` to `dir/name`, or to stdout when no directory is given.
pub fn write_output(dir: Option<&Path>, name: &str, text: &str) -> Result<(), Failure> {
    match dir {
        None => {
            print!("{text}");
            Ok(())
        }
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(|e| Failure::Io(dir.to_path_buf(), e))?;
            let path = dir.join(name);
            std::fs::write(&path, text).map_err(|e| Failure::Io(path.clone(), e))?;
            eprintln!("wrote {}", path.display());
            Ok(())
        }
    }
}

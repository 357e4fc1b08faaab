//! Reading a `.fz` file and reporting its diagnostics; the one failure
//! type of every command, and writing outputs.

use std::fmt;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use fuzzy_dsl::Format;
use fuzzy_dsl::engine::Engine;
use fuzzy_dsl::ir::Controller;
use fuzzy_targets::lower::LowerError;

use crate::drive::DriveError;
use crate::evaluators::EvaluatorError;
use crate::plot::PlotError;

/// Why a command could not finish: one type for every failure of every
/// command, each class with its exit code.
#[derive(Debug)]
pub enum Failure {
    /// A file could not be read or written.
    Io(PathBuf, std::io::Error),
    /// The controller has errors; they were already printed.
    Invalid(usize),
    /// A bad combination of command-line values (single values are
    /// checked by clap's value parsers).
    Usage(String),
    /// The controller is valid but cannot be compiled as asked.
    Lower(PathBuf, Box<LowerError>),
    /// An evaluator for the simulator could not be built.
    Evaluator(PathBuf, Box<EvaluatorError>),
    /// A back end could not print the program.
    Emit(PathBuf, fuzzy_targets::rust_fixed::EmitError),
    /// A figure could not be drawn.
    Plot(PlotError),
    /// The robot did not connect, or the link to it was lost.
    Robot(DriveError),
    /// A server or pseudo-terminal for the virtual robot could not be set up.
    Serve(String),
    /// A data file (FLD) is malformed or does not fit the controller.
    Data(PathBuf, crate::fld::FldError),
    /// The engine is valid but outside the class the command's back end
    /// compiles: the file, the line and column, and the feature.
    Unsupported(PathBuf, usize, usize, String),
    /// The engine has no integer codes for fixed point: the file, the line
    /// and column of the variable, and why.
    Model(PathBuf, usize, usize, fuzzy_targets::lower::ModelError),
}

impl Failure {
    /// The exit code: 1 for a controller that is invalid or cannot be
    /// compiled as asked, 2 for bad usage or a file, 3 for the robot's
    /// link, 4 for a figure that could not be drawn.
    pub fn exit_code(&self) -> u8 {
        match self {
            Failure::Invalid(_)
            | Failure::Lower(..)
            | Failure::Evaluator(..)
            | Failure::Emit(..)
            | Failure::Unsupported(..)
            | Failure::Model(..) => 1,
            Failure::Io(..) | Failure::Usage(_) | Failure::Serve(_) | Failure::Data(..) => 2,
            Failure::Robot(_) => 3,
            Failure::Plot(_) => 4,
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
            Failure::Usage(m) | Failure::Serve(m) => f.write_str(m),
            Failure::Lower(p, e) => write!(f, "{}: {e}", p.display()),
            Failure::Evaluator(p, e) => write!(f, "{}: {e}", p.display()),
            Failure::Emit(p, e) => write!(f, "{}: {e}", p.display()),
            Failure::Plot(e) => write!(f, "{e}"),
            Failure::Robot(e) => write!(f, "{e}"),
            Failure::Data(p, e) => write!(f, "{}:{e}", p.display()),
            Failure::Model(p, line, col, e) => write!(f, "{}:{line}:{col}: {e}", p.display()),
            Failure::Unsupported(p, line, col, feature) => write!(
                f,
                "{}:{line}:{col}: the fixed-point and simulator back ends do not take this engine: {feature}",
                p.display()
            ),
        }
    }
}

/// A checked engine, its fixed-point controller if it has one, and where
/// they came from.
pub struct Loaded {
    /// The file.
    pub path: PathBuf,
    /// The engine.
    pub engine: Engine,
    /// The fixed-point controller, or the line, column and name of the
    /// engine's first feature outside that class.
    pub controller: Result<Controller, (usize, usize, String)>,
    /// The file's text.
    pub source: String,
}

impl Loaded {
    /// The line and column of the variable called `name`, else 1:1.
    pub fn position_of(&self, name: &str) -> (usize, usize) {
        let e = &self.engine;
        let span = e
            .inputs
            .iter()
            .find(|i| i.name == name)
            .map(|i| i.span)
            .or_else(|| e.outputs.iter().find(|o| o.name == name).map(|o| o.span));
        span.map_or((1, 1), |s| fuzzy_dsl::diag::line_col(&self.source, s.start))
    }
}

impl Loaded {
    /// The fixed-point controller, for commands that compile or simulate
    /// it; an engine outside that class is refused, naming the feature.
    pub fn into_controller(self) -> Result<Controller, Failure> {
        self.controller
            .map_err(|(line, col, feature)| Failure::Unsupported(self.path, line, col, feature))
    }
}

fn color() -> bool {
    std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none()
}

/// Reads, parses and checks `path` — `.fll` as fuzzylite's FLL, `.fis` as
/// MATLAB's FIS, anything else as `.fz` — printing every diagnostic to
/// stderr. Returns what was loaded and the number of warnings.
pub fn compile(path: &Path) -> Result<(Loaded, usize), Failure> {
    let source = std::fs::read_to_string(path).map_err(|e| Failure::Io(path.to_path_buf(), e))?;
    let format = Format::from_path(path).unwrap_or(Format::Fz);
    let checked = format.read(&source);
    let name = path.display().to_string();
    eprint!("{}", checked.diagnostics.render(&name, &source, color()));
    let errors = checked.diagnostics.iter().filter(|d| d.is_error()).count();
    let warnings = checked.diagnostics.len() - errors;
    let Some(engine) = checked.engine else {
        return Err(Failure::Invalid(errors.max(1)));
    };
    let controller = checked.controller.ok_or_else(|| {
        let u = checked
            .unsupported
            .unwrap_or(fuzzy_dsl::engine::Unsupported {
                feature: "an engine outside the fixed-point class".into(),
                span: fuzzy_dsl::Span::default(),
            });
        let (line, col) = fuzzy_dsl::diag::line_col(&source, u.span.start);
        (line, col, u.feature)
    });
    Ok((
        Loaded {
            path: path.to_path_buf(),
            engine,
            controller,
            source,
        },
        warnings,
    ))
}

/// Loads an engine for a command that goes on to use it.
pub fn load(path: &Path) -> Result<Loaded, Failure> {
    compile(path).map(|(loaded, _)| loaded)
}

/// Makes sure `dir` can take a command's outputs before a long run (a
/// robot run cannot be repeated): creates it if missing and checks that a
/// file can be created in it. A path that exists and is not a directory is
/// a usage error.
pub fn prepare_dir(dir: &Path, option: &str) -> Result<(), Failure> {
    if dir.exists() && !dir.is_dir() {
        return Err(Failure::Usage(format!(
            "{option} {}: exists and is not a directory",
            dir.display()
        )));
    }
    std::fs::create_dir_all(dir).map_err(|e| Failure::Io(dir.to_path_buf(), e))?;
    let probe = dir.join(format!(".fuzzyc-write-check-{}", std::process::id()));
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .map_err(|e| Failure::Io(dir.to_path_buf(), e))?;
    std::fs::remove_file(&probe).map_err(|e| Failure::Io(probe, e))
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

impl From<PlotError> for Failure {
    fn from(e: PlotError) -> Self {
        Failure::Plot(e)
    }
}

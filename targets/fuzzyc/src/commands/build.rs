//! `fuzzyc build`: a controller compiled for a target.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, ValueEnum};
use fuzzy_targets::lower;
use fuzzy_targets::plan_file;

use crate::failure::{self, Failure};

/// `fuzzyc build`
#[derive(Debug, Args)]
pub struct BuildArgs {
    /// The controller: `.fz`, fuzzylite's `.fll` or MATLAB's `.fis`.
    pub file: PathBuf,
    /// What to generate.
    #[arg(long, value_enum)]
    pub target: Target,
    /// Directory to write into (created if missing); standard output if absent.
    #[arg(short, long, value_name = "DIR")]
    pub output: Option<PathBuf>,
    /// `c`, `rust-fixed`: how to lower to fixed point.
    #[command(flatten)]
    pub fixed: crate::fixed::FixedArgs,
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
    /// The plan file beside the `.fz` (`NAME.plan`, or in `-o DIR`): each
    /// strategy's searched choices and proven bound, which `fuzzy!` reuses
    /// so that a rebuild costs it well under a second.
    Plan,
}

/// Runs `fuzzyc build`.
pub fn run(args: &BuildArgs) -> Result<ExitCode, Failure> {
    let loaded = failure::load(&args.file)?;
    let out = args.output.as_deref();
    // FLL covers the whole model: any engine is written.
    let c = match args.target {
        Target::Fll => {
            let name = fuzzy_targets::names::c_snake(&loaded.engine.name);
            let text = fuzzy_dsl::fll::write(&loaded.engine);
            failure::write_output(out, &format!("{name}.fll"), &text)?;
            return Ok(ExitCode::SUCCESS);
        }
        // Any engine of one or two inputs: by the table strategy.
        Target::C | Target::RustFixed => {
            let plan = crate::fixed::plan(&loaded, &args.fixed)?;
            return emit_fixed(args, &plan);
        }
        _ => loaded.into_controller()?,
    };
    let name = fuzzy_targets::names::c_snake(&c.name);
    match args.target {
        Target::Fll => {
            failure::write_output(out, &format!("{name}.fll"), &fuzzy_targets::fll::emit(&c))?
        }
        Target::Plan => {
            let source = std::fs::read_to_string(&args.file)
                .map_err(|e| Failure::Io(args.file.clone(), e))?;
            eprintln!(
                "lowering `{}` with each strategy, searching and measuring its error ...",
                c.name
            );
            let plan = plan_file::prepare(&source, &c)
                .map_err(|e| Failure::Lower(args.file.clone(), Box::new(e)))?;
            let path = plan_file::path_for(&args.file);
            let file_name = path.file_name().map_or_else(
                || format!("{name}.{}", plan_file::EXTENSION),
                |n| n.to_string_lossy().into_owned(),
            );
            let dir = out.or(path.parent()).filter(|d| !d.as_os_str().is_empty());
            failure::write_output(
                Some(dir.unwrap_or(std::path::Path::new("."))),
                &file_name,
                &plan.render(),
            )?
        }
        Target::RustFloat => {
            let text = fuzzy_targets::rust_float::try_emit(&c, &Default::default())
                .map_err(|e| Failure::Emit(args.file.clone(), e))?;
            failure::write_output(out, &format!("{name}_float.rs"), &text)?
        }
        // Written above.
        Target::C | Target::RustFixed => {}
    }
    Ok(ExitCode::SUCCESS)
}

/// Writes the C or fixed-point Rust of `plan`, after its bound.
fn emit_fixed(args: &BuildArgs, plan: &lower::Plan) -> Result<ExitCode, Failure> {
    let out = args.output.as_deref();
    let name = fuzzy_targets::names::c_snake(&plan.name);
    for (o, e) in plan.outputs.iter().zip(&plan.bound.errors) {
        eprintln!(
            "  {}: worst-case error {:.3} ({})",
            o.name, e.max, plan.bound.method
        );
    }
    if args.target == Target::RustFixed {
        let text = fuzzy_targets::rust_fixed::emit(plan, &Default::default())
            .map_err(|e| Failure::Emit(args.file.clone(), e))?;
        failure::write_output(out, &format!("{name}_fixed.rs"), &text)?;
    } else {
        let files = fuzzy_targets::c::emit(plan, &args.file.display().to_string());
        failure::write_output(out, &files.header_name, &files.header)?;
        failure::write_output(out, &files.source_name, &files.source)?;
    }
    Ok(ExitCode::SUCCESS)
}

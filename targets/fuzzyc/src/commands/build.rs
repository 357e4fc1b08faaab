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
    /// What to generate; several, comma-separated (`c,rust-fixed,json`),
    /// share one lowering.
    #[arg(long, value_enum, value_delimiter = ',', required = true)]
    pub target: Vec<Target>,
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
    /// The fixed-point plan's report, as `fuzzyc report --json` prints it
    /// for the strategy built (`NAME.json`).
    Json,
    /// The plan file beside the `.fz` (`NAME.plan`, or in `-o DIR`): each
    /// strategy's searched choices and proven bound, which `fuzzy!` reuses
    /// so that a rebuild costs it well under a second.
    Plan,
}

/// Runs `fuzzyc build`.
pub fn run(args: &BuildArgs) -> Result<ExitCode, Failure> {
    let loaded = failure::load(&args.file)?;
    let out = args.output.as_deref();
    let mut targets = args.target.clone();
    targets.sort_by_key(|t| *t as u8);
    targets.dedup();
    // The fixed-point targets share one plan, lowered once: any engine of
    // one or two inputs (by the table strategy) or of the class.
    let fixed: Vec<Target> = targets
        .iter()
        .copied()
        .filter(|t| matches!(t, Target::C | Target::RustFixed | Target::Json))
        .collect();
    if !fixed.is_empty() {
        let plan = crate::fixed::plan(&loaded, &args.fixed)?;
        emit_fixed(args, &loaded, &plan, &fixed)?;
    }
    for t in targets {
        match t {
            // FLL covers the whole model: any engine is written.
            Target::Fll => {
                let name = fuzzy_targets::names::c_snake(&loaded.engine.name);
                let text = fuzzy_dsl::fll::write(&loaded.engine);
                failure::write_output(out, &format!("{name}.fll"), &text)?;
            }
            Target::RustFloat => {
                let c = classic(&loaded)?;
                let name = fuzzy_targets::names::c_snake(&c.name);
                let text = fuzzy_targets::rust_float::try_emit(c, &Default::default())
                    .map_err(|e| Failure::Emit(args.file.clone(), e))?;
                failure::write_output(out, &format!("{name}_float.rs"), &text)?
            }
            Target::Plan => {
                let c = classic(&loaded)?;
                let name = fuzzy_targets::names::c_snake(&c.name);
                let source = std::fs::read_to_string(&args.file)
                    .map_err(|e| Failure::Io(args.file.clone(), e))?;
                eprintln!(
                    "lowering `{}` with each strategy, searching and measuring its error ...",
                    c.name
                );
                let plan = plan_file::prepare(&source, c)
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
            // Written above.
            Target::C | Target::RustFixed | Target::Json => {}
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The controller of the fixed-point class, for the targets only it has.
fn classic(loaded: &failure::Loaded) -> Result<&fuzzy_dsl::ir::Controller, Failure> {
    loaded.controller.as_ref().map_err(|(line, col, feature)| {
        Failure::Unsupported(loaded.path.clone(), *line, *col, feature.clone())
    })
}

/// Writes the C, fixed-point Rust or JSON report of `plan`, after its
/// bound.
fn emit_fixed(
    args: &BuildArgs,
    loaded: &failure::Loaded,
    plan: &lower::Plan,
    targets: &[Target],
) -> Result<(), Failure> {
    let out = args.output.as_deref();
    let name = fuzzy_targets::names::c_snake(&plan.name);
    for (k, (o, e)) in plan.outputs.iter().zip(&plan.bound.errors).enumerate() {
        let rounding =
            plan.bound
                .rounding
                .as_ref()
                .and_then(|r| r.of(k))
                .map_or(String::new(), |r| {
                    format!(
                        " at the codes, {r:.3} for rounding a real input, {:.3} in all",
                        e.max + r
                    )
                });
        eprintln!(
            "  {}: worst-case error {:.3}{rounding} ({})",
            o.name, e.max, plan.bound.method
        );
    }
    for t in targets {
        match t {
            Target::RustFixed => {
                let text = fuzzy_targets::rust_fixed::emit(plan, &Default::default())
                    .map_err(|e| Failure::Emit(args.file.clone(), e))?;
                failure::write_output(out, &format!("{name}_fixed.rs"), &text)?;
            }
            Target::C => {
                let files = fuzzy_targets::c::emit(plan, &args.file.display().to_string());
                failure::write_output(out, &files.header_name, &files.header)?;
                failure::write_output(out, &files.source_name, &files.source)?;
            }
            Target::Json => {
                let v = super::report::json(loaded, &[(plan.strategy, Ok(plan.clone()))]);
                failure::write_output(out, &format!("{name}.json"), &format!("{v:#}\n"))?;
            }
            Target::Fll | Target::RustFloat | Target::Plan => {}
        }
    }
    Ok(())
}

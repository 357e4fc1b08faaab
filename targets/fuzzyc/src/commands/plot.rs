//! `fuzzyc plot`: membership functions and control surfaces as SVG.

use std::path::PathBuf;
use std::process::ExitCode;

use crate::plot::engine;
use crate::plot::surface::{Grid2, membership, surfaces};
use clap::Args;
use fuzzy_dsl::engine::{Engine, VarRef};
use fuzzy_targets::lower::{self, Method, Strategy};

use crate::failure::{self, Failure};
use crate::values::{self, StrategyArg};

/// `fuzzyc plot`
#[derive(Debug, Args)]
#[command(after_help = "Writes into DIR:
  NAME-INPUT-membership.svg   each input's terms
  NAME-OUTPUT-surface.svg     each output (two-input controllers): the interpreter's
                              surface, the fixed-point code's and the error map between
                              them, side by side, at the same integer input points

An engine outside the fixed-point class (Mamdani, first-order Takagi-Sugeno,
Gaussian terms, ...) gets each variable's terms and, with two inputs, each
output's surface from the interpreter alone.

Each input is drawn over its breakpoints widened by half their span on each
side (within its declared range), where the surface changes.

Example:
  fuzzyc plot examples/p3dx.fz --out out/plots --strategy table")]
pub struct PlotArgs {
    /// The controller: `.fz`, fuzzylite's `.fll` or MATLAB's `.fis`.
    pub file: PathBuf,
    /// Directory to write into (created if missing).
    #[arg(long, default_value = "out/plot", value_name = "DIR")]
    pub out: PathBuf,
    /// Fixed-point strategy to compare: the `.fz`'s, else inline.
    #[arg(long, value_enum)]
    pub strategy: Option<StrategyArg>,
    /// Grid points per input axis.
    #[arg(long, default_value_t = 81, value_parser = clap::value_parser!(u32).range(2..=401))]
    pub grid: u32,
}

/// Runs `fuzzyc plot`.
pub fn run(args: &PlotArgs) -> Result<ExitCode, Failure> {
    let loaded = failure::load(&args.file)?;
    let out = Some(args.out.as_path());
    let draw = Failure::Plot;
    let c = match loaded.controller {
        Ok(c) => c,
        Err(_) => return plot_engine(&loaded.engine, args),
    };
    let name = fuzzy_targets::names::c_snake(&c.name);
    for (k, input) in c.inputs.iter().enumerate() {
        let svg = membership(&c, k).map_err(draw)?;
        failure::write_output(out, &format!("{name}-{}-membership.svg", input.name), &svg)?;
    }
    if c.inputs.len() != 2 {
        eprintln!(
            "`{}` has {} input(s): control surfaces are drawn for two-input controllers only",
            c.name,
            c.inputs.len()
        );
        return Ok(ExitCode::SUCCESS);
    }
    let s = values::strategy(args.strategy)
        .or(c.strategy)
        .unwrap_or(Strategy::Inline);
    eprintln!(
        "lowering `{}` to fixed point ({s:?}) and measuring its error ...",
        c.name
    );
    let plan = lower::lower(&c, &super::lower_options(Some(s)))
        .map_err(|e| Failure::Lower(args.file.clone(), Box::new(e)))?;
    let g = Grid2::evaluate(&c, &plan, args.grid as usize);
    let label = s.name();
    let kind = match plan.bound.method {
        Method::Exhaustive => "proven bound, every integer input",
        Method::Proven { .. } => "proven upper bound by interval evaluation, every integer input",
        _ => "sampled bound, a lower bound on the true maximum",
    };
    for (o, output) in c.outputs.iter().enumerate() {
        let svg = surfaces(&c, &g, o, label).map_err(draw)?;
        failure::write_output(out, &format!("{name}-{}-surface.svg", output.name), &svg)?;
        println!(
            "{}: worst error of the {label} fixed point on the {}×{} grid {:.3} ({kind} {:.3})",
            output.name,
            g.xs.len(),
            g.ys.len(),
            g.max_error(o),
            plan.bound.errors[o].max
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// An engine outside the fixed-point class: each variable's terms, and each
/// output's surface from the interpreter when there are two inputs.
fn plot_engine(e: &Engine, args: &PlotArgs) -> Result<ExitCode, Failure> {
    let name = fuzzy_targets::names::c_snake(&e.name);
    let out = Some(args.out.as_path());
    let vars = (0..e.inputs.len())
        .map(|k| (VarRef::Input(k), &e.inputs[k].name))
        .chain((0..e.outputs.len()).map(|k| (VarRef::Output(k), &e.outputs[k].name)));
    for (var, var_name) in vars {
        if let Some(svg) = engine::terms(e, var).map_err(Failure::Plot)? {
            failure::write_output(out, &format!("{name}-{var_name}-membership.svg"), &svg)?;
        }
    }
    let finite = e
        .inputs
        .iter()
        .all(|i| i.range.0.is_finite() && i.range.1.is_finite());
    if e.inputs.len() != 2 || !finite {
        eprintln!(
            "`{}` has {} input(s): control surfaces are drawn for two inputs with finite ranges",
            e.name,
            e.inputs.len()
        );
        return Ok(ExitCode::SUCCESS);
    }
    for (o, output) in e.outputs.iter().enumerate() {
        let svg = engine::surface(e, o, args.grid as usize).map_err(Failure::Plot)?;
        failure::write_output(out, &format!("{name}-{}-surface.svg", output.name), &svg)?;
    }
    Ok(ExitCode::SUCCESS)
}

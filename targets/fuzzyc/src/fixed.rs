//! The fixed-point plan of a loaded file, shared by `build`, `eval
//! --backend fixed` and `report`: a controller of the fixed-point class by
//! its strategy, any other engine by the table strategy over its codes
//! ([`Model::engine`]).

use clap::Args;
use fuzzy_targets::lower::{self, LowerOptions, Model, Plan, Strategy};

use crate::failure::{Failure, Loaded};
use crate::values::{self, DefaultArg, StrategyArg};

/// The options of fixed-point lowering, shared by `build`, `eval --backend
/// fixed` and `report`.
#[derive(Debug, Clone, Default, Args)]
pub struct FixedArgs {
    /// Fixed-point strategy: the `.fz`'s `strategy`, else inline for the
    /// fixed-point class; an engine outside it takes the table strategy.
    #[arg(long, value_enum)]
    pub strategy: Option<StrategyArg>,
    /// The value of OUTPUT (or, without `OUTPUT=`, of every output) where
    /// no rule fires, for an engine whose default is NaN (fuzzylite's usual
    /// default), which no integer code stands for. Repeatable.
    #[arg(long = "default", value_name = "[OUTPUT=]VALUE", value_parser = values::default_arg)]
    pub defaults: Vec<DefaultArg>,
    /// The largest error allowed on every output, in its units, instead of
    /// the declared tolerances (an engine without one: a hundredth of each
    /// output's range).
    #[arg(long, value_name = "UNITS", value_parser = tolerance)]
    pub tolerance: Option<f64>,
}

fn tolerance(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("expected a positive number, got `{}`", text.trim())),
    }
}

impl FixedArgs {
    fn options(&self, strategy: Option<Strategy>, rounding: bool) -> LowerOptions {
        LowerOptions {
            tolerance: self.tolerance,
            rounding,
            ..crate::commands::lower_options(strategy)
        }
    }
}

/// Lowers `loaded` to a plan, printing which strategy and why.
pub fn plan(loaded: &Loaded, args: &FixedArgs) -> Result<Plan, Failure> {
    lowered(loaded, args, true)
}

/// As [`plan`], without bounding the rounding of inputs (for a caller that
/// only evaluates the plan: the same program).
pub fn plan_to_evaluate(loaded: &Loaded, args: &FixedArgs) -> Result<Plan, Failure> {
    lowered(loaded, args, false)
}

fn lowered(loaded: &Loaded, args: &FixedArgs, rounding: bool) -> Result<Plan, Failure> {
    let strategy = values::strategy(args.strategy);
    let defaults = &args.defaults;
    let path = &loaded.path;
    match &loaded.controller {
        Ok(c) => {
            if let Some(d) = defaults.first() {
                return Err(Failure::Usage(format!(
                    "--default {d}: `{}` declares the default of every output (the fixed-point \
                     class has no NaN default); change it in the file",
                    c.name
                )));
            }
            eprintln!(
                "lowering `{}` to fixed point and measuring its error ...",
                c.name
            );
            lower::lower(c, &args.options(strategy, rounding))
                .map_err(|e| Failure::Lower(path.clone(), Box::new(e)))
        }
        Err((line, col, feature)) => {
            if strategy == Some(Strategy::Inline) {
                return Err(Failure::Unsupported(
                    path.clone(),
                    *line,
                    *col,
                    format!(
                        "{feature}; the inline strategy takes the fixed-point class only, \
                         the table strategy any engine of one or two inputs (--strategy table)"
                    ),
                ));
            }
            let e = &loaded.engine;
            if e.inputs.is_empty() || e.inputs.len() > 2 {
                return Err(Failure::Unsupported(
                    path.clone(),
                    *line,
                    *col,
                    format!(
                        "{feature}; outside the fixed-point class, only the table strategy \
                         compiles an engine, and it takes one or two inputs, not {}: evaluate \
                         it in floating point (`fuzzyc eval`), or bring it into the class \
                         (`fuzzyc check` names what keeps it out)",
                        e.inputs.len()
                    ),
                ));
            }
            let given = resolve(e, defaults)?;
            let m = Model::engine(e, &given).map_err(|err| {
                let (line, col) = loaded.position_of(err.variable());
                Failure::Model(path.clone(), line, col, err)
            })?;
            eprintln!(
                "lowering `{}` to fixed point by the table strategy (the engine is outside the \
                 class the inline strategy takes: {}:{line}:{col}: {feature}) ...",
                e.name,
                path.display()
            );
            for i in &m.inputs {
                eprintln!(
                    "  input {}: {} codes {} ..= {} for {} ..= {}",
                    i.name,
                    i.carrier.name(),
                    i.lo,
                    i.hi,
                    fuzzy_dsl::Num(i.encoding.decode(i.lo as f64)),
                    fuzzy_dsl::Num(i.encoding.decode(i.hi as f64)),
                );
            }
            lower::lower_model(
                &m,
                &args.options(strategy.or(Some(Strategy::Table)), rounding),
            )
            .map_err(|err| Failure::Lower(path.clone(), Box::new(err)))
        }
    }
}

/// The default each output of `e` gets from `defaults` (`None`: its own).
fn resolve(
    e: &fuzzy_dsl::engine::Engine,
    defaults: &[DefaultArg],
) -> Result<Vec<Option<f64>>, Failure> {
    let mut out = vec![None; e.outputs.len()];
    for d in defaults {
        match &d.output {
            None => out.iter_mut().for_each(|o| *o = Some(d.value)),
            Some(name) => {
                let Some(k) = e.outputs.iter().position(|o| &o.name == name) else {
                    let names: Vec<&str> = e.outputs.iter().map(|o| o.name.as_str()).collect();
                    return Err(Failure::Usage(format!(
                        "--default {d}: `{}` has no output `{name}` (its outputs: {})",
                        e.name,
                        names.join(", ")
                    )));
                };
                out[k] = Some(d.value);
            }
        }
    }
    Ok(out)
}

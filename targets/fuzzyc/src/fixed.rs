//! The fixed-point plan of a loaded file, shared by `build`, `eval
//! --backend fixed` and `report`: a controller of the fixed-point class by
//! its strategy, any other engine over its codes ([`Model::engine`]) by
//! the strategy asked for, else the table strategy (one or two inputs) or
//! the inline one (Takagi–Sugeno and Tsukamoto engines of more).

use clap::Args;
use fuzzy_targets::lower::{self, LowerOptions, Model, Plan, Strategy};

use crate::failure::{Failure, Loaded};
use crate::values::{self, DefaultArg, StrategyArg};

/// The options of fixed-point lowering, shared by `build`, `eval --backend
/// fixed` and `report`.
#[derive(Debug, Clone, Default, Args)]
pub struct FixedArgs {
    /// Fixed-point strategy: the `.fz`'s `strategy`, else inline for the
    /// fixed-point class; an engine outside it takes the table strategy
    /// (one or two inputs), else inline (Takagi–Sugeno and Tsukamoto).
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
            let e = &loaded.engine;
            let n = e.inputs.len();
            // Table where it applies, else inline (Takagi–Sugeno and
            // Tsukamoto engines of any number of inputs).
            let strategy = strategy.or(e.strategy).unwrap_or(if n <= 2 {
                Strategy::Table
            } else {
                Strategy::Inline
            });
            let inline = lower::engine_inline::supports(e);
            let refusal = match (strategy, &inline) {
                (Strategy::Table, _) if n == 0 || n > 2 => Some(format!(
                    "the table strategy takes one or two inputs, not {n}{}",
                    if inline.is_ok() {
                        " (the inline strategy takes this engine: --strategy inline)"
                    } else {
                        ""
                    }
                )),
                (Strategy::Inline | Strategy::Auto, Err(why)) if n == 0 || n > 2 => {
                    Some(match why {
                        lower::LowerError::Unsupported(lower::Unsupported::EngineInline {
                            feature,
                        }) => format!(
                            "the inline strategy takes Takagi–Sugeno and Tsukamoto engines, \
                             not {feature}, and the table strategy takes one or two inputs, \
                             not {n}"
                        ),
                        e => words(e),
                    })
                }
                (Strategy::Inline, Err(why)) => Some(words(why)),
                _ => None,
            };
            if let Some(why) = refusal {
                return Err(Failure::Unsupported(
                    path.clone(),
                    *line,
                    *col,
                    format!(
                        "{feature}; outside the fixed-point class, {why}: evaluate it in \
                         floating point (`fuzzyc eval`), or bring it into the class (`fuzzyc \
                         check` names what keeps it out)"
                    ),
                ));
            }
            let given = resolve(e, defaults)?;
            let m = Model::engine(e, &given).map_err(|err| {
                let (line, col) = loaded.position_of(err.variable());
                Failure::Model(path.clone(), line, col, err)
            })?;
            eprintln!(
                "lowering `{}` to fixed point by the {strategy} strategy for engines (it is \
                 outside the fixed-point class: {}:{line}:{col}: {feature}) ...",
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
            lower::lower_model(&m, &args.options(Some(strategy), rounding))
                .map_err(|err| Failure::Lower(path.clone(), Box::new(err)))
        }
    }
}

/// A refusal in words, without the `unsupported:` of its kind.
fn words(e: &lower::LowerError) -> String {
    match e {
        lower::LowerError::Unsupported(u) => u.to_string(),
        e => e.to_string(),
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

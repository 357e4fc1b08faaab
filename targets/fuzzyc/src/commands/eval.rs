//! `fuzzyc eval`: the reference interpreter from the command line.

use std::fmt::Write as _;
use std::process::ExitCode;

use fuzzy_dsl::engine::Engine;
use fuzzy_dsl::ir::Controller;

use crate::failure::{self, Failure};
use clap::Args;
use std::path::PathBuf;

/// `fuzzyc eval`
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("mode").required(true).args(["at", "grid", "data"])))]
pub struct EvalArgs {
    /// The controller: `.fz`, fuzzylite's `.fll` or MATLAB's `.fis`.
    pub file: PathBuf,
    /// Input values, as `name=value` pairs separated by commas: `e=12,de=-3`.
    #[arg(long, value_name = "NAME=VALUE,...", allow_hyphen_values = true)]
    pub at: Option<String>,
    /// With `--at`: show each term's degree and each rule's strength.
    #[arg(long, requires = "at")]
    pub explain: bool,
    /// Print the outputs on an N×N grid (N points for one input) as CSV.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(2..=2001))]
    pub grid: Option<u32>,
    /// Evaluate every row of an FLD file (fuzzylite's data format: a header
    /// of names, then whitespace-separated columns). Columns named as inputs
    /// are read, others ignored, so fuzzylite's reference data can be fed
    /// back; writes FLD (inputs, then outputs, 9 decimals, `nan` for NaN).
    #[arg(long, value_name = "IN.fld")]
    pub data: Option<PathBuf>,
    /// What evaluates: the reference interpreter (`interpreter`, floating
    /// point, fuzzylite's semantics) or the fixed-point plan (`fixed`,
    /// bit-exact with the generated C and Rust: each input encoded to its
    /// code, `round((x − offset) / scale)` clamped to its codes, each output
    /// decoded from its code).
    #[arg(long, value_enum, default_value_t = Backend::Interpreter)]
    pub backend: Backend,
    /// With `--backend fixed`: how to lower.
    #[command(flatten)]
    pub fixed: crate::fixed::FixedArgs,
    /// With `--data`: write the FLD here instead of to standard output.
    #[arg(
        short = 'o',
        long = "output",
        value_name = "OUT.fld",
        requires = "data"
    )]
    pub output: Option<PathBuf>,
}

/// What `eval` evaluates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
    /// The reference interpreter.
    Interpreter,
    /// The fixed-point plan, as the generated code computes.
    Fixed,
}

/// Runs `fuzzyc eval`.
pub fn run(args: &EvalArgs) -> Result<ExitCode, Failure> {
    let loaded = failure::load(&args.file)?;
    let e = &loaded.engine;
    if args.backend == Backend::Fixed {
        if args.explain || args.grid.is_some() {
            return Err(Failure::Usage(
                "--backend fixed takes `--at` or `--data` (no --explain, no --grid)".into(),
            ));
        }
        let plan = crate::fixed::plan_to_evaluate(&loaded, &args.fixed)?;
        let text = match (&args.at, &args.data) {
            (Some(at), _) => {
                let x = parse_point(e, at)?;
                let y = plan.eval_values(&x).ok_or_else(|| {
                    Failure::Usage("--backend fixed: an input is NaN, which has no code".into())
                })?;
                outputs(e, &y)
            }
            (None, Some(path)) => data_fixed(e, &plan, path)?,
            (None, None) => {
                return Err(Failure::Usage(
                    "give `--at NAME=VALUE,...` or `--data IN.fld`".into(),
                ));
            }
        };
        return finish(args, &text);
    }
    let text = match (&args.at, args.grid) {
        (Some(at), _) => {
            let x = parse_point(e, at)?;
            if args.explain {
                match &loaded.controller {
                    Ok(c) => explain(c, &x),
                    Err(_) => explain_engine(e, &x),
                }
            } else {
                outputs(e, &e.eval(&mut e.state(), &x))
            }
        }
        (None, Some(n)) => grid(e, n as usize)?,
        (None, None) => match &args.data {
            Some(path) => data(e, path)?,
            None => {
                return Err(Failure::Usage(
                    "give `--at NAME=VALUE,...`, `--grid N` or `--data IN.fld`".into(),
                ));
            }
        },
    };
    finish(args, &text)
}

/// Writes `text` to `--output`, else to standard output.
fn finish(args: &EvalArgs, text: &str) -> Result<ExitCode, Failure> {
    match &args.output {
        Some(path) => {
            std::fs::write(path, text).map_err(|e| Failure::Io(path.clone(), e))?;
            eprintln!("wrote {}", path.display());
        }
        None => print!("{text}"),
    }
    Ok(ExitCode::SUCCESS)
}

/// The columns of `table` that hold `c`'s inputs, in declaration order.
fn input_columns(
    c: &Engine,
    table: &crate::fld::Fld,
    path: &std::path::Path,
) -> Result<Vec<usize>, Failure> {
    c.inputs
        .iter()
        .map(|i| {
            table
                .names
                .iter()
                .position(|n| *n == i.name)
                .ok_or_else(|| {
                    Failure::Data(
                        path.into(),
                        crate::fld::FldError {
                            line: 1,
                            column: 1,
                            message: format!(
                                "no column is named after input `{}` (columns: {})",
                                i.name,
                                table.names.join(", ")
                            ),
                        },
                    )
                })
        })
        .collect()
}

/// Every row of the FLD file at `path` by the fixed-point plan.
fn data_fixed(
    c: &Engine,
    plan: &fuzzy_targets::lower::Plan,
    path: &std::path::Path,
) -> Result<String, Failure> {
    let text = std::fs::read_to_string(path).map_err(|e| Failure::Io(path.into(), e))?;
    let table = crate::fld::parse(&text).map_err(|e| Failure::Data(path.into(), e))?;
    let columns = input_columns(c, &table, path)?;
    let names: Vec<String> = plan
        .inputs
        .iter()
        .map(|i| i.name.clone())
        .chain(plan.outputs.iter().map(|o| o.name.clone()))
        .collect();
    let mut rows = Vec::with_capacity(table.rows.len());
    for (n, row) in table.rows.iter().enumerate() {
        let x: Vec<f64> = columns.iter().map(|&k| row[k]).collect();
        let y = plan.eval_values(&x).ok_or_else(|| {
            Failure::Data(
                path.into(),
                crate::fld::FldError {
                    line: table.lines.get(n).copied().unwrap_or(1),
                    column: 1,
                    message: "an input is NaN, which has no fixed-point code".into(),
                },
            )
        })?;
        rows.push(x.into_iter().chain(y).collect::<Vec<f64>>());
    }
    Ok(crate::fld::write(&names, &rows))
}

/// Every row of the FLD file at `path` evaluated in order (an output that
/// locks its previous value carries it from row to row, as fuzzylite
/// does): FLD text with the inputs, then the outputs.
fn data(c: &Engine, path: &std::path::Path) -> Result<String, Failure> {
    let text = std::fs::read_to_string(path).map_err(|e| Failure::Io(path.into(), e))?;
    let table = crate::fld::parse(&text).map_err(|e| Failure::Data(path.into(), e))?;
    let columns = input_columns(c, &table, path)?;
    let names: Vec<String> = c
        .inputs
        .iter()
        .map(|i| i.name.clone())
        .chain(c.outputs.iter().map(|o| o.name.clone()))
        .collect();
    let long = table.rows.len() >= 100_000;
    let mut rows = Vec::with_capacity(table.rows.len());
    let mut state = c.state();
    for (n, row) in table.rows.iter().enumerate() {
        let x: Vec<f64> = columns.iter().map(|&k| row[k]).collect();
        let y = c.eval(&mut state, &x);
        rows.push(x.into_iter().chain(y).collect::<Vec<f64>>());
        if long && n % 50_000 == 0 {
            eprint!("\r  {} of {} rows", n, table.rows.len());
        }
    }
    if long {
        eprintln!("\r  {} of {} rows", table.rows.len(), table.rows.len());
    }
    Ok(crate::fld::write(&names, &rows))
}

/// Parses `e=12,de=-3` into one value per input, in declaration order.
pub fn parse_point(c: &Engine, at: &str) -> Result<Vec<f64>, Failure> {
    let mut values: Vec<Option<f64>> = vec![None; c.inputs.len()];
    let names = || {
        c.inputs
            .iter()
            .map(|i| i.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    for pair in at.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (name, value) = pair.split_once('=').ok_or_else(|| {
            Failure::Usage(format!("`{pair}` is not NAME=VALUE (inputs: {})", names()))
        })?;
        let k = c.input_index(name.trim()).ok_or_else(|| {
            Failure::Usage(format!(
                "no input is called `{}` (inputs: {})",
                name.trim(),
                names()
            ))
        })?;
        let v: f64 = match value.trim().parse::<f64>() {
            Ok(v) if v.is_finite() => v,
            // `1e400` parses as infinity; `inf` and `nan` are spelled out.
            Ok(v) if v.is_infinite() && value.trim().bytes().any(|b| b.is_ascii_digit()) => {
                return Err(Failure::Usage(format!(
                    "`{}` is out of range for f64: its magnitude must be below 1.8e308 (for input `{name}`)",
                    value.trim()
                )));
            }
            _ => {
                return Err(Failure::Usage(format!(
                    "`{}` is not a number (for input `{name}`)",
                    value.trim()
                )));
            }
        };
        if values[k].replace(v).is_some() {
            return Err(Failure::Usage(format!("input `{name}` is given twice")));
        }
    }
    let missing: Vec<&str> = c
        .inputs
        .iter()
        .zip(&values)
        .filter(|(_, v)| v.is_none())
        .map(|(i, _)| i.name.as_str())
        .collect();
    if !missing.is_empty() {
        return Err(Failure::Usage(format!(
            "no value for input{} {}",
            plural(missing.len()),
            missing.join(", ")
        )));
    }
    Ok(values.into_iter().flatten().collect())
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

fn unit(u: &Option<String>) -> String {
    u.as_ref().map(|u| format!(" {u}")).unwrap_or_default()
}

fn outputs(c: &Engine, y: &[f64]) -> String {
    let mut s = String::new();
    for (o, v) in c.outputs.iter().zip(y) {
        let _ = writeln!(s, "{} = {}{}", o.name, fmt(*v), unit(&o.unit));
    }
    s
}

/// Numbers as people read them: up to 6 decimals, no trailing zeros.
fn fmt(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

fn explain(c: &Controller, x: &[f64]) -> String {
    let ex = c.explain(x);
    let mut s = String::from("inputs (after clamping to their ranges):\n");
    for ((i, raw), v) in c.inputs.iter().zip(x).zip(&ex.inputs) {
        let clamped = if raw != v {
            format!("  (given {}, clamped)", fmt(*raw))
        } else {
            String::new()
        };
        let _ = writeln!(s, "  {} = {}{}{clamped}", i.name, fmt(*v), unit(&i.unit));
    }
    s.push_str("degrees:\n");
    for (i, d) in c.inputs.iter().zip(&ex.degrees) {
        let terms: Vec<String> = i
            .terms
            .iter()
            .zip(d)
            .map(|(t, d)| format!("{}={}", t.name, fmt(*d)))
            .collect();
        let _ = writeln!(s, "  {}: {}", i.name, terms.join("  "));
    }
    let fired: Vec<usize> = (0..c.rules.len())
        .filter(|&r| ex.strengths[r] > 0.0)
        .collect();
    let _ = writeln!(
        s,
        "rules fired ({} of {}), strength z (11):",
        fired.len(),
        c.rules.len()
    );
    for r in fired {
        let _ = writeln!(
            s,
            "  z = {:<8} {}",
            fmt(ex.strengths[r]),
            c.describe_rule(r)
        );
    }
    s.push_str("outputs (10):\n");
    for ((o, y), sum) in c.outputs.iter().zip(&ex.outputs).zip(&ex.sums) {
        let how = if *sum > 0.0 {
            format!("Σz = {}", fmt(*sum))
        } else {
            "no rule fired: the default".to_string()
        };
        let _ = writeln!(s, "  {} = {}{}   ({how})", o.name, fmt(*y), unit(&o.unit));
    }
    s
}

fn grid(c: &Engine, n: usize) -> Result<String, Failure> {
    if c.inputs.len() > 2 {
        return Err(Failure::Usage(format!(
            "--grid covers one or two inputs; `{}` has {}: evaluate points with --at",
            c.name,
            c.inputs.len()
        )));
    }
    if let Some(i) = c
        .inputs
        .iter()
        .find(|i| !(i.range.0.is_finite() && i.range.1.is_finite()))
    {
        return Err(Failure::Usage(format!(
            "--grid spans each input's range; input `{}` has an infinite end: evaluate points with --at or --data",
            i.name
        )));
    }
    let axis = |k: usize| -> Vec<f64> {
        let (lo, hi) = c.inputs[k].range;
        (0..n)
            .map(|j| lo + (hi - lo) * j as f64 / (n - 1) as f64)
            .collect()
    };
    let mut state = c.state();
    let mut s = String::new();
    let header: Vec<&str> = c
        .inputs
        .iter()
        .map(|i| i.name.as_str())
        .chain(c.outputs.iter().map(|o| o.name.as_str()))
        .collect();
    let _ = writeln!(s, "{}", header.join(","));
    let a = axis(0);
    let b = if c.inputs.len() == 2 {
        axis(1)
    } else {
        vec![f64::NAN]
    };
    for &x in &a {
        for &y in &b {
            let point: Vec<f64> = if y.is_nan() { vec![x] } else { vec![x, y] };
            let out = c.eval(&mut state, &point);
            let row: Vec<String> = point.iter().chain(&out).map(|v| fmt(*v)).collect();
            let _ = writeln!(s, "{}", row.join(","));
        }
    }
    Ok(s)
}

/// `--explain` for an engine outside the fixed-point class: each term's
/// degree, each rule that fired with its degree, each output's fuzzy set.
fn explain_engine(e: &Engine, x: &[f64]) -> String {
    let ex = e.explain(&mut e.state(), x);
    let mut s = String::from("inputs (as used; clamped where the range is locked):\n");
    for (i, v) in e.inputs.iter().zip(&ex.inputs) {
        let _ = writeln!(s, "  {} = {}{}", i.name, fmt(*v), unit(&i.unit));
    }
    s.push_str("degrees:\n");
    for (i, v) in e.inputs.iter().zip(&ex.inputs) {
        let terms: Vec<String> = i
            .terms
            .iter()
            .map(|t| format!("{}={}", t.name, fmt(t.membership(*v))))
            .collect();
        let _ = writeln!(s, "  {}: {}", i.name, terms.join("  "));
    }
    for (b, (block, degrees)) in e.blocks.iter().zip(&ex.degrees).enumerate() {
        let fired: Vec<usize> = (0..block.rules.len())
            .filter(|&r| degrees.get(r).is_some_and(|&d| d > 0.0))
            .collect();
        let name = if block.name.is_empty() {
            format!("block {}", b + 1)
        } else {
            format!("block `{}`", block.name)
        };
        let _ = writeln!(
            s,
            "{name}: rules fired ({} of {}), degree (weight included):",
            fired.len(),
            block.rules.len()
        );
        for r in fired {
            let _ = writeln!(
                s,
                "  {:<8} {}",
                fmt(degrees[r]),
                describe(e, &block.rules[r])
            );
        }
    }
    s.push_str("outputs:\n");
    for ((o, y), set) in e.outputs.iter().zip(&ex.outputs).zip(&ex.fuzzy) {
        let terms: Vec<String> = set
            .iter()
            .map(|a| format!("{}:{}", o.terms[a.term].name, fmt(a.degree)))
            .collect();
        let how = match (&o.defuzzifier, terms.is_empty()) {
            (_, true) => "no rule fired".to_string(),
            (Some(d), false) => format!("{} of {}", d.name(), terms.join(" ")),
            (None, false) => terms.join(" "),
        };
        let _ = writeln!(s, "  {} = {}{}   ({how})", o.name, fmt(*y), unit(&o.unit));
    }
    s
}

/// A rule as `.fz` and FLL write it.
fn describe(e: &Engine, r: &fuzzy_dsl::engine::Rule) -> String {
    use fuzzy_dsl::engine::{Antecedent, VarRef};
    fn cond(e: &Engine, a: &Antecedent, top: bool) -> String {
        match a {
            Antecedent::Is(p) => {
                let (var, terms) = match p.variable {
                    VarRef::Input(i) => (&e.inputs[i].name, &e.inputs[i].terms),
                    VarRef::Output(o) => (&e.outputs[o].name, &e.outputs[o].terms),
                };
                let mut words: Vec<&str> = vec![var, "is"];
                words.extend(p.hedges.iter().map(|h| h.name()));
                if let Some(t) = p.term {
                    words.push(&terms[t].name);
                }
                words.join(" ")
            }
            Antecedent::And(l, r) | Antecedent::Or(l, r) => {
                let op = if matches!(a, Antecedent::And(..)) {
                    "and"
                } else {
                    "or"
                };
                let text = format!("{} {op} {}", cond(e, l, false), cond(e, r, false));
                if top { text } else { format!("({text})") }
            }
        }
    }
    let then: Vec<String> = r
        .consequent
        .iter()
        .map(|c| {
            let o = &e.outputs[c.output];
            let mut words: Vec<&str> = vec![&o.name, "is"];
            words.extend(c.hedges.iter().map(|h| h.name()));
            words.push(&o.terms[c.term].name);
            words.join(" ")
        })
        .collect();
    let weight = if r.weight == 1.0 {
        String::new()
    } else {
        format!(" with {}", fuzzy_dsl::Num(r.weight))
    };
    format!(
        "if {} then {}{weight}",
        cond(e, &r.antecedent, true),
        then.join(", ")
    )
}

//! Writes an engine as readable `.fz`.
//!
//! Rules that form a grid over one or two inputs (one term per input,
//! joined by `and`, no hedge, weight 1, the same outputs) become a table;
//! the others are written as `if` rules. Names that are not `.fz`
//! identifiers are renamed (letters, digits and `_` kept, the rest made
//! `_`), each renaming listed in a comment at the top.

use std::collections::HashSet;
use std::fmt::Write as _;

use crate::diag::Num;
use crate::engine::{
    Antecedent, Conclusion, Defuzzifier, Engine, Proposition, Rule, RuleBlock, SNorm, TNorm, Term,
    TermKind, VarRef, WeightedKind,
};
use crate::limits;

/// Why an engine cannot be written as `.fz`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WriteError {
    /// What cannot be written, and why.
    pub message: String,
}

impl std::fmt::Display for WriteError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for WriteError {}

fn refuse<T>(message: String) -> Result<T, WriteError> {
    Err(WriteError { message })
}

/// Words a name written by the writer avoids.
const RESERVED: &[&str] = &[
    "controller",
    "const",
    "input",
    "output",
    "in",
    "default",
    "tolerance",
    "rules",
    "by",
    "if",
    "is",
    "and",
    "then",
    "or",
    "with",
    "block",
    "function",
    "inf",
    "nan",
    "any",
    "_",
];

/// The `.fz` text of `engine`: tables where the rules form a grid. A
/// formula is written as it was read, or from its tree (with the new names)
/// when a variable is renamed or its text is not a sequence of Rust tokens.
/// A fixed-point output without a tolerance is written without one, and
/// reads back with the default (0.5). Refuses a description holding `"` or
/// `\`, a unit without a carrier type or that is not a `.fz` unit, and a
/// rule naming a variable or term the engine does not have.
pub fn write(engine: &Engine) -> Result<String, WriteError> {
    indices(engine)?;
    let mut renames: Vec<(String, String)> = Vec::new();
    let mut var_names = Namer::default();
    let ins: Vec<String> = engine
        .inputs
        .iter()
        .map(|i| var_names.name(&i.name, &mut renames))
        .collect();
    let outs: Vec<String> = engine
        .outputs
        .iter()
        .map(|o| var_names.name(&o.name, &mut renames))
        .collect();
    let vars_renamed = renames.len();
    let name = Namer::default().name(&engine.name, &mut renames);
    let in_terms: Vec<Vec<String>> = engine
        .inputs
        .iter()
        .map(|i| term_names(&i.terms, &mut renames))
        .collect();
    let out_terms: Vec<Vec<String>> = engine
        .outputs
        .iter()
        .map(|o| term_names(&o.terms, &mut renames))
        .collect();
    let mut block_namer = Namer::default();
    let block_names: Vec<String> = engine
        .blocks
        .iter()
        .map(|b| {
            if b.name.is_empty() {
                String::new()
            } else {
                block_namer.name(&b.name, &mut renames)
            }
        })
        .collect();
    let names = Names {
        ins,
        outs,
        in_terms,
        out_terms,
        vars_renamed: vars_renamed > 0,
    };

    let mut w = String::new();
    let _ = writeln!(w, "controller {name} {{");
    for (from, to) in &renames {
        let from: String = from
            .chars()
            .map(|c| if c.is_control() { '?' } else { c })
            .collect();
        let _ = writeln!(w, "    // renamed: {from:?} is written `{to}`");
    }
    if !engine.description.is_empty() {
        let _ = writeln!(w, "    description = {};", string(&engine.description)?);
    }
    if let Some(s) = engine.strategy {
        let _ = writeln!(w, "    strategy = {};", s.name());
    }
    for (k, i) in engine.inputs.iter().enumerate() {
        let v = &names.ins[k];
        let _ = writeln!(
            w,
            "\n    input {v}{} in {} ..= {}{} {{",
            carrier_unit(i.carrier, i.unit.as_deref(), v)?,
            num(i.range.0),
            num(i.range.1),
            codes(i.codes)
        );
        write_terms(&mut w, &i.terms, &names.in_terms[k], &names)?;
        w.push_str("    }\n");
        if !i.lock_range {
            let _ = writeln!(w, "    lock_range {v} = false;");
        }
        if !i.enabled {
            let _ = writeln!(w, "    enabled {v} = false;");
        }
        if !i.description.is_empty() {
            let _ = writeln!(w, "    description {v} = {};", string(&i.description)?);
        }
    }
    if !engine.outputs.is_empty() {
        w.push('\n');
    }
    for (k, o) in engine.outputs.iter().enumerate() {
        let v = &names.outs[k];
        let _ = write!(
            w,
            "    output {v}{} in {} ..= {}{} {{",
            carrier_unit(o.carrier, o.unit.as_deref(), v)?,
            num(o.range.0),
            num(o.range.1),
            codes(o.codes)
        );
        let short = o
            .terms
            .iter()
            .all(|t| matches!(t.kind, TermKind::Constant { .. }) && t.height == 1.0)
            && o.terms.len() <= 8;
        if short {
            for (t, n) in o.terms.iter().zip(&names.out_terms[k]) {
                let _ = write!(w, " {n} = {} ", term_body(t, &names)?);
            }
            w.push_str("}\n");
        } else {
            w.push('\n');
            write_terms(&mut w, &o.terms, &names.out_terms[k], &names)?;
            w.push_str("    }\n");
        }
    }
    match engine.outputs.len() {
        0 => {}
        1 => {
            let _ = writeln!(
                w,
                "    default {} = {};",
                names.outs[0],
                num(engine.outputs[0].default)
            );
        }
        _ => {
            let vs: Vec<String> = engine.outputs.iter().map(|o| num(o.default)).collect();
            let _ = writeln!(
                w,
                "    default ({}) = ({});",
                names.outs.join(", "),
                vs.join(", ")
            );
        }
    }
    write_tolerances(&mut w, engine, &names)?;
    for (k, o) in engine.outputs.iter().enumerate() {
        let v = &names.outs[k];
        let weighted_ts = Some(Defuzzifier::WeightedAverage {
            kind: WeightedKind::TakagiSugeno,
        });
        if o.defuzzifier != weighted_ts {
            let _ = writeln!(w, "    defuzzifier {v} = {};", defuzzifier(o.defuzzifier));
        }
        if let Some(a) = o.aggregation {
            let _ = writeln!(w, "    aggregation {v} = {};", snorm(a));
        }
        if o.lock_range {
            let _ = writeln!(w, "    lock_range {v} = true;");
        }
        if o.lock_previous {
            let _ = writeln!(w, "    lock_previous {v} = true;");
        }
        if !o.enabled {
            let _ = writeln!(w, "    enabled {v} = false;");
        }
        if !o.description.is_empty() {
            let _ = writeln!(w, "    description {v} = {};", string(&o.description)?);
        }
    }
    for (k, b) in engine.blocks.iter().enumerate() {
        let settings = block_settings(b);
        let top = k == 0
            && b.name.is_empty()
            && b.description.is_empty()
            && (!b.rules.is_empty() || !settings.is_empty());
        w.push('\n');
        if top {
            for s in &settings {
                let _ = writeln!(w, "    {s}");
            }
            write_rules(&mut w, engine, b, &names, "    ");
        } else {
            let bn = if b.name.is_empty() {
                String::new()
            } else {
                format!(" {}", block_names[k])
            };
            let _ = writeln!(w, "    block{bn} {{");
            if !b.description.is_empty() {
                let _ = writeln!(w, "        description = {};", string(&b.description)?);
            }
            for s in &settings {
                let _ = writeln!(w, "        {s}");
            }
            write_rules(&mut w, engine, b, &names, "        ");
            w.push_str("    }\n");
        }
    }
    w.push_str("}\n");
    let header = format!("controller {name} {{\n");
    if w[header.len()..].starts_with('\n') {
        w.remove(header.len());
    }
    Ok(w)
}

/// Refuses an engine whose rules name a variable or term it does not have.
fn indices(e: &Engine) -> Result<(), WriteError> {
    let terms = |v: VarRef| match v {
        VarRef::Input(i) => e.inputs.get(i).map(|x| (x.name.as_str(), x.terms.len())),
        VarRef::Output(o) => e.outputs.get(o).map(|x| (x.name.as_str(), x.terms.len())),
    };
    let check = |v: VarRef, t: Option<usize>| -> Result<(), WriteError> {
        let Some((name, n)) = terms(v) else {
            return refuse(format!(
                "a rule names {v:?}, which the engine does not have"
            ));
        };
        match t {
            Some(t) if t >= n => refuse(format!("a rule names no term {t} of `{name}`")),
            _ => Ok(()),
        }
    };
    for b in &e.blocks {
        for r in &b.rules {
            let mut stack = vec![&r.antecedent];
            while let Some(a) = stack.pop() {
                match a {
                    Antecedent::Is(p) => {
                        check(p.variable, p.term)?;
                        let named_any = match p.variable {
                            VarRef::Input(i) => &e.inputs[i].terms,
                            VarRef::Output(o) => &e.outputs[o].terms,
                        }
                        .iter()
                        .any(|t| t.name == "any");
                        if p.term.is_none() && named_any {
                            return refuse(
                                "a rule says `is any` of a variable with a term called `any`, \
                                 which .fz reads as that term"
                                    .to_string(),
                            );
                        }
                    }
                    Antecedent::And(l, r) | Antecedent::Or(l, r) => {
                        stack.push(l);
                        stack.push(r);
                    }
                }
            }
            for c in &r.consequent {
                check(VarRef::Output(c.output), Some(c.term))?;
            }
        }
    }
    Ok(())
}

/// The names as written.
struct Names {
    ins: Vec<String>,
    outs: Vec<String>,
    in_terms: Vec<Vec<String>>,
    out_terms: Vec<Vec<String>>,
    /// Whether a variable is renamed: formulas are then written from their
    /// trees, with the new names.
    vars_renamed: bool,
}

impl Names {
    fn var(&self, v: VarRef) -> &str {
        match v {
            VarRef::Input(i) => &self.ins[i],
            VarRef::Output(o) => &self.outs[o],
        }
    }

    fn term(&self, v: VarRef, t: usize) -> &str {
        match v {
            VarRef::Input(i) => &self.in_terms[i][t],
            VarRef::Output(o) => &self.out_terms[o][t],
        }
    }
}

/// Words a term's name avoids: those that end a condition, and `_` (an
/// empty table cell).
const RESERVED_TERMS: &[&str] = &["and", "or", "then", "with", "_"];

/// Gives each name a `.fz` identifier, unique among those it gave.
struct Namer {
    used: HashSet<String>,
    reserved: &'static [&'static str],
}

impl Default for Namer {
    fn default() -> Namer {
        Namer {
            used: HashSet::new(),
            reserved: RESERVED,
        }
    }
}

impl Namer {
    fn name(&mut self, name: &str, renames: &mut Vec<(String, String)>) -> String {
        let mut s: String = name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '_' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        if s.len() > limits::MAX_NAME_BYTES - 4 {
            s.truncate(limits::MAX_NAME_BYTES - 4);
        }
        if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit()) {
            s.insert(0, '_');
        }
        if self.reserved.contains(&s.as_str()) {
            s.push('_');
        }
        let mut out = s.clone();
        let mut k = 2;
        while self.used.contains(&out) {
            out = format!("{s}_{k}");
            k += 1;
        }
        self.used.insert(out.clone());
        if out != name {
            renames.push((name.to_string(), out.clone()));
        }
        out
    }
}

fn term_names(terms: &[Term], renames: &mut Vec<(String, String)>) -> Vec<String> {
    let mut namer = Namer {
        used: HashSet::new(),
        reserved: RESERVED_TERMS,
    };
    terms.iter().map(|t| namer.name(&t.name, renames)).collect()
}

/// A number as `.fz` writes it: shortest round trip, `.0` on whole
/// numbers, `inf` and `nan` by name.
fn num(x: f64) -> String {
    if x.is_nan() {
        return "nan".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf".into() } else { "-inf".into() };
    }
    let s = Num(x).to_string();
    if s.contains(['.', 'e']) { s } else { s + ".0" }
}

fn string(s: &str) -> Result<String, WriteError> {
    if s.contains(['"', '\\']) {
        return refuse(format!(
            "the description {s:?} holds a `\"` or a `\\`, which a .fz string cannot"
        ));
    }
    Ok(format!("\"{s}\""))
}

/// ` as lo ..= hi`, or nothing.
fn codes(c: Option<(i64, i64)>) -> String {
    c.map(|(lo, hi)| format!(" as {lo} ..= {hi}"))
        .unwrap_or_default()
}

fn carrier_unit(
    carrier: Option<crate::ir::Carrier>,
    unit: Option<&str>,
    var: &str,
) -> Result<String, WriteError> {
    match (carrier, unit) {
        (None, None) => Ok(String::new()),
        (Some(c), None) => Ok(format!(": {}", c.name())),
        (Some(c), Some(u)) if unit_ok(u) => Ok(format!(": {} {u}", c.name())),
        (Some(_), Some(u)) => refuse(format!("the unit `{u}` of `{var}` is not a .fz unit")),
        (None, Some(u)) => refuse(format!(
            "`{var}` has the unit `{u}` but no carrier type: .fz writes a unit after the carrier"
        )),
    }
}

/// Whether `u` reads as a `.fz` unit: names, each with an optional `^N`,
/// joined by `/` or `*`.
fn unit_ok(u: &str) -> bool {
    u.split(['/', '*']).all(|atom| {
        let (name, power) = match atom.split_once('^') {
            Some((n, p)) => (n, Some(p)),
            None => (atom, None),
        };
        let ident = name.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
            && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            && name != "in";
        let power_ok = power.is_none_or(|p| {
            !p.is_empty()
                && p.starts_with(|c: char| c.is_ascii_digit())
                && p.chars()
                    .all(|c| c.is_ascii_digit() || c == '.' || c == '_')
        });
        ident && power_ok
    })
}

fn write_terms(
    w: &mut String,
    terms: &[Term],
    names: &[String],
    all: &Names,
) -> Result<(), WriteError> {
    let width = names.iter().map(|n| n.len()).max().unwrap_or(0);
    for (t, n) in terms.iter().zip(names) {
        let _ = writeln!(w, "        {n:<width$} = {}", term_body(t, all)?);
    }
    Ok(())
}

fn args(v: &[f64]) -> String {
    v.iter().map(|&x| num(x)).collect::<Vec<_>>().join(", ")
}

fn term_body(t: &Term, names: &Names) -> Result<String, WriteError> {
    let call = |f: &str, v: &[f64]| format!("{f}({})", args(v));
    let body = match &t.kind {
        TermKind::Triangle { a, b, c } => call("tri", &[*a, *b, *c]),
        TermKind::Trapezoid { a, b, c, d } => call("trap", &[*a, *b, *c, *d]),
        TermKind::Rectangle { start, end } => call("rect", &[*start, *end]),
        TermKind::Ramp { start, end } => call("ramp", &[*start, *end]),
        TermKind::Discrete { points } => {
            if points.is_empty() {
                return refuse(format!("the discrete term `{}` has no point", t.name));
            }
            let v: Vec<f64> = points.iter().flat_map(|&(x, y)| [x, y]).collect();
            call("discrete", &v)
        }
        TermKind::Gaussian { mean, sd } => call("gaussian", &[*mean, *sd]),
        TermKind::GaussianProduct {
            mean_a,
            sd_a,
            mean_b,
            sd_b,
        } => call("gaussian_product", &[*mean_a, *sd_a, *mean_b, *sd_b]),
        TermKind::Bell {
            center,
            width,
            slope,
        } => call("bell", &[*center, *width, *slope]),
        TermKind::PiShape {
            bottom_left,
            top_left,
            top_right,
            bottom_right,
        } => call(
            "pi_shape",
            &[*bottom_left, *top_left, *top_right, *bottom_right],
        ),
        TermKind::SShape { start, end } => call("s_shape", &[*start, *end]),
        TermKind::ZShape { start, end } => call("z_shape", &[*start, *end]),
        TermKind::Sigmoid { inflection, slope } => call("sigmoid", &[*inflection, *slope]),
        TermKind::SigmoidDifference {
            left,
            rising,
            falling,
            right,
        } => call("sigmoid_difference", &[*left, *rising, *falling, *right]),
        TermKind::SigmoidProduct {
            left,
            rising,
            falling,
            right,
        } => call("sigmoid_product", &[*left, *rising, *falling, *right]),
        TermKind::Cosine { center, width } => call("cosine", &[*center, *width]),
        TermKind::Concave { inflection, end } => call("concave", &[*inflection, *end]),
        TermKind::Spike { center, width } => call("spike", &[*center, *width]),
        TermKind::Binary { start, direction } => call("binary", &[*start, *direction]),
        TermKind::Constant { value } if t.height == 1.0 => return Ok(num(*value)),
        TermKind::Constant { value } => call("constant", &[*value]),
        TermKind::Linear { coefficients } => call("linear", coefficients),
        TermKind::Function(f) => {
            let text = if !names.vars_renamed && formula_ok(&f.text).is_ok() {
                f.text.trim().to_string()
            } else {
                f.to_fll(&|v| names.var(v).to_string())
            };
            formula_ok(&text).map_err(|why| WriteError {
                message: format!("the formula of `{}`, `{text}`: {why}", t.name),
            })?;
            format!("function({text})")
        }
    };
    Ok(if t.height == 1.0 {
        body
    } else {
        format!("{body} * {}", num(t.height))
    })
}

/// Whether a formula can stand between `function(` and `)` as Rust tokens.
fn formula_ok(text: &str) -> Result<(), &'static str> {
    let mut depth = 0i64;
    for c in text.chars() {
        match c {
            '(' => depth += 1,
            ')' => {
                depth -= 1;
                if depth < 0 {
                    return Err("its brackets do not balance");
                }
            }
            '"' | '\'' | '\\' | '`' | '{' | '}' | '[' | ']' => {
                return Err("it holds a character .fz keeps out of formulas");
            }
            c if !(c.is_ascii_graphic() || c == ' ') => {
                return Err("it holds a character that is not a Rust token");
            }
            _ => {}
        }
    }
    if depth != 0 {
        return Err("its brackets do not balance");
    }
    if text.contains("//") || text.contains("/*") {
        return Err("it holds a comment's start");
    }
    if text.trim().is_empty() {
        return Err("it is empty");
    }
    Ok(())
}

fn write_tolerances(w: &mut String, engine: &Engine, names: &Names) -> Result<(), WriteError> {
    let default = |o: &crate::engine::OutputVariable| {
        o.carrier.map(|_| match o.codes {
            Some(_) => crate::check::default_tolerance(o.range),
            None => 0.5,
        })
    };
    let first = engine.outputs.first().and_then(|o| o.tolerance);
    let all_same = first.is_some() && engine.outputs.iter().all(|o| o.tolerance == first);
    // A fixed-point output without a tolerance reads back with the default.
    let differs =
        |o: &crate::engine::OutputVariable| o.tolerance.is_some() && o.tolerance != default(o);
    let any_differs = engine.outputs.iter().any(differs);
    if !any_differs {
        return Ok(());
    }
    if all_same && let Some(t) = first {
        let _ = writeln!(w, "    tolerance = {};", num(t));
        return Ok(());
    }
    for (o, n) in engine.outputs.iter().zip(&names.outs) {
        if differs(o)
            && let Some(t) = o.tolerance
        {
            let _ = writeln!(w, "    tolerance {n} = {};", num(t));
        }
    }
    Ok(())
}

fn tnorm(t: TNorm) -> &'static str {
    match t {
        TNorm::Minimum => "min",
        TNorm::AlgebraicProduct => "product",
        t => crate::check::tnorm_name(t),
    }
}

fn snorm(s: SNorm) -> &'static str {
    match s {
        SNorm::Maximum => "max",
        s => crate::check::snorm_name(s),
    }
}

fn defuzzifier(d: Option<Defuzzifier>) -> String {
    let kind = |k: WeightedKind| match k {
        WeightedKind::Automatic => "automatic",
        WeightedKind::TakagiSugeno => "takagi_sugeno",
        WeightedKind::Tsukamoto => "tsukamoto",
    };
    match d {
        None => "none".into(),
        Some(Defuzzifier::WeightedAverage { kind: k }) => format!("weighted_average({})", kind(k)),
        Some(Defuzzifier::WeightedSum { kind: k }) => format!("weighted_sum({})", kind(k)),
        Some(d) => {
            let snake: String = d
                .name()
                .chars()
                .enumerate()
                .flat_map(|(i, c)| {
                    let sep = (i > 0 && c.is_ascii_uppercase()).then_some('_');
                    sep.into_iter().chain([c.to_ascii_lowercase()])
                })
                .collect();
            format!("{snake}({})", d.resolution().unwrap_or(100))
        }
    }
}

fn block_settings(b: &RuleBlock) -> Vec<String> {
    let mut out = Vec::new();
    if b.conjunction != Some(TNorm::Minimum) {
        out.push(format!("and = {};", b.conjunction.map_or("none", tnorm)));
    }
    if let Some(s) = b.disjunction {
        out.push(format!("or = {};", snorm(s)));
    }
    if let Some(t) = b.implication {
        out.push(format!("implication = {};", tnorm(t)));
    }
    if !b.enabled {
        out.push("enabled = false;".into());
    }
    out
}

/// A rule as a grid cell: its inputs, their terms, its outputs, their terms.
#[derive(PartialEq)]
struct Cell {
    by: Vec<usize>,
    at: Vec<usize>,
    outs: Vec<usize>,
    terms: Vec<usize>,
}

fn plain(a: &Antecedent) -> Option<(usize, usize)> {
    match a {
        Antecedent::Is(Proposition {
            variable: VarRef::Input(i),
            hedges,
            term: Some(t),
            ..
        }) if hedges.is_empty() => Some((*i, *t)),
        _ => None,
    }
}

fn cell(r: &Rule) -> Option<Cell> {
    if r.weight != 1.0 || r.consequent.is_empty() {
        return None;
    }
    let pairs = match &r.antecedent {
        Antecedent::And(a, b) => {
            let (a, b) = (plain(a)?, plain(b)?);
            if a.0 == b.0 {
                return None;
            }
            vec![a, b]
        }
        a => vec![plain(a)?],
    };
    let mut outs = Vec::new();
    let mut terms = Vec::new();
    for c in &r.consequent {
        if !c.hedges.is_empty() || outs.contains(&c.output) {
            return None;
        }
        outs.push(c.output);
        terms.push(c.term);
    }
    Some(Cell {
        by: pairs.iter().map(|p| p.0).collect(),
        at: pairs.iter().map(|p| p.1).collect(),
        outs,
        terms,
    })
}

fn write_rules(w: &mut String, engine: &Engine, b: &RuleBlock, names: &Names, indent: &str) {
    let cells: Vec<Option<Cell>> = b.rules.iter().map(cell).collect();
    let mut k = 0;
    while k < b.rules.len() {
        // The longest run from k that forms a table in row-major order.
        let mut end = k + 1;
        if let Some(first) = &cells[k] {
            while let Some(Some(next)) = cells.get(end) {
                let prev = cells[end - 1].as_ref().map(|c| &c.at);
                if next.by == first.by
                    && next.outs == first.outs
                    && prev.is_some_and(|p| next.at > *p)
                {
                    end += 1;
                } else {
                    break;
                }
            }
        }
        if end - k >= 2 {
            let group: Vec<&Cell> = cells[k..end].iter().flatten().collect();
            write_table(w, engine, &group, names, indent);
        } else {
            let _ = writeln!(w, "{indent}{}", if_rule(&b.rules[k], names));
        }
        k = end;
    }
}

fn write_table(w: &mut String, engine: &Engine, group: &[&Cell], names: &Names, indent: &str) {
    let first = group[0];
    let outs: Vec<&str> = first.outs.iter().map(|&o| names.outs[o].as_str()).collect();
    let head = if outs.len() == 1 {
        outs[0].to_string()
    } else {
        format!("({})", outs.join(", "))
    };
    let by: Vec<&str> = first.by.iter().map(|&i| names.ins[i].as_str()).collect();
    let _ = writeln!(w, "{indent}rules {head} by {} {{", by.join(", "));
    let row_input = first.by[0];
    let rows = engine.inputs[row_input].terms.len();
    let cols = first.by.get(1).map_or(1, |&c| engine.inputs[c].terms.len());
    let mut grid = vec![vec!["_".to_string(); cols]; rows];
    // One-letter terms run together (`HL`), as a hand-written table does.
    let single = first
        .outs
        .iter()
        .all(|&o| names.out_terms[o].iter().all(|t| t.len() == 1));
    let sep = if single { "" } else { "/" };
    for c in group {
        let text: Vec<&str> = c
            .outs
            .iter()
            .zip(&c.terms)
            .map(|(&o, &t)| names.out_terms[o][t].as_str())
            .collect();
        let col = c.at.get(1).copied().unwrap_or(0);
        grid[c.at[0]][col] = text.join(sep);
    }
    let labels = &names.in_terms[row_input];
    let label_w = labels.iter().map(|l| l.len() + 1).max().unwrap_or(0);
    let col_labels: Option<&Vec<String>> = first.by.get(1).map(|&c| &names.in_terms[c]);
    let col_w: Vec<usize> = (0..cols)
        .map(|j| {
            let header = col_labels.map_or(0, |h| h[j].len());
            grid.iter()
                .map(|r| r[j].len())
                .max()
                .unwrap_or(0)
                .max(header)
        })
        .collect();
    if let Some(h) = col_labels {
        let mut line = format!("{indent}    {:label_w$}", "");
        for (j, l) in h.iter().enumerate() {
            let _ = write!(line, "  {:<width$}", l, width = col_w[j]);
        }
        let _ = writeln!(w, "{}", line.trim_end());
    }
    for (r, row) in grid.iter().enumerate() {
        let mut line = format!("{indent}    {:<label_w$}", format!("{}:", labels[r]));
        for (j, cell) in row.iter().enumerate() {
            let _ = write!(line, "  {:<width$}", cell, width = col_w[j]);
        }
        let _ = writeln!(w, "{}", line.trim_end());
    }
    let _ = writeln!(w, "{indent}}}");
}

fn if_rule(r: &Rule, names: &Names) -> String {
    let mut s = format!("if {} then ", antecedent(&r.antecedent, names));
    let cons: Vec<String> = r.consequent.iter().map(|c| conclusion(c, names)).collect();
    s.push_str(&cons.join(", "));
    if r.weight != 1.0 {
        let _ = write!(s, " with {}", num(r.weight));
    }
    s.push(';');
    s
}

fn antecedent(a: &Antecedent, names: &Names) -> String {
    match a {
        Antecedent::Is(p) => {
            let mut s = format!("{} is", names.var(p.variable));
            for h in &p.hedges {
                let _ = write!(s, " {}", h.name());
            }
            if let Some(t) = p.term {
                let _ = write!(s, " {}", names.term(p.variable, t));
            }
            s
        }
        Antecedent::And(l, r) => {
            let l_s = antecedent(l, names);
            let r_s = antecedent(r, names);
            let l_s = if matches!(**l, Antecedent::Or(..)) {
                format!("({l_s})")
            } else {
                l_s
            };
            let r_s = if matches!(**r, Antecedent::Is(_)) {
                r_s
            } else {
                format!("({r_s})")
            };
            format!("{l_s} and {r_s}")
        }
        Antecedent::Or(l, r) => {
            let l_s = antecedent(l, names);
            let r_s = antecedent(r, names);
            let r_s = if matches!(**r, Antecedent::Or(..)) {
                format!("({r_s})")
            } else {
                r_s
            };
            format!("{l_s} or {r_s}")
        }
    }
}

fn conclusion(c: &Conclusion, names: &Names) -> String {
    let mut s = format!("{} is", names.outs[c.output]);
    for h in &c.hedges {
        let _ = write!(s, " {}", h.name());
    }
    let _ = write!(s, " {}", names.out_terms[c.output][c.term]);
    s
}

/// `engine` with every span set to the empty span at 0: two engines read
/// from different texts compare equal this way when they mean the same.
pub fn without_spans(engine: &Engine) -> Engine {
    use crate::Span;
    fn antecedent(a: &mut Antecedent) {
        let mut stack = vec![a];
        while let Some(a) = stack.pop() {
            match a {
                Antecedent::Is(p) => p.span = Span::default(),
                Antecedent::And(l, r) | Antecedent::Or(l, r) => {
                    stack.push(l);
                    stack.push(r);
                }
            }
        }
    }
    let mut e = engine.clone();
    for i in &mut e.inputs {
        i.span = Span::default();
        i.terms.iter_mut().for_each(|t| t.span = Span::default());
    }
    for o in &mut e.outputs {
        o.span = Span::default();
        o.terms.iter_mut().for_each(|t| t.span = Span::default());
    }
    for b in &mut e.blocks {
        b.span = Span::default();
        for r in &mut b.rules {
            r.span = Span::default();
            antecedent(&mut r.antecedent);
            r.consequent
                .iter_mut()
                .for_each(|c| c.span = Span::default());
        }
    }
    e
}

/// Whether `a` and `b` are the same engine, spans aside; numbers compare by
/// their printed value, so a NaN default equals a NaN default.
pub fn same_engine(a: &Engine, b: &Engine) -> bool {
    format!("{:?}", without_spans(a)) == format!("{:?}", without_spans(b))
}

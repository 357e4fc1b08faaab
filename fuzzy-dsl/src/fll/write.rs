//! Writing FLL.
//!
//! The writer covers the whole engine model, in the order and with the keys
//! fuzzylite 6's `FllExporter` uses:
//!
//! ```text
//! Engine: name
//! description: …                      (when not empty)
//! InputVariable: name
//!   description: …                    (when not empty)
//!   enabled: true|false
//!   range: min max
//!   lock-range: true|false
//!   term: name Class parameters [height]
//! OutputVariable: name
//!   description, enabled, range, lock-range as above
//!   aggregation: SNorm|none
//!   defuzzifier: Centroid 100 | WeightedAverage TakagiSugeno | none
//!   default: number
//!   lock-previous: true|false
//!   term: …
//! RuleBlock: name
//!   description: …                    (when not empty)
//!   enabled: true|false
//!   conjunction: TNorm|none
//!   disjunction: SNorm|none
//!   implication: TNorm|none
//!   activation: General
//!   rule: if a is very A and (b is B or b is not C) then y is Y with 0.5
//! ```
//!
//! Numbers are written in the shortest form that reads back as the same
//! `f64` (fuzzylite reads them with `Op::toScalar`, C++'s `>>` on a
//! double): `0.1`, `1e-300`, `2.5e20`, and `nan`, `inf`, `-inf`.
//!
//! A term's height is written after its parameters when it is not 1, as
//! fuzzylite reads it; `Constant`, `Linear` and `Function` terms have no
//! height in fuzzylite (their parameters take the whole line), so theirs is
//! not written. A `Function` is written by its text when that text reads
//! back to its tree, else regenerated from the tree ([`Function::to_fll`]).
//!
//! In a rule, a compound operand is put in brackets unless it is the left
//! operand of the same connective, so the tree reads back as it is whatever
//! the precedence of `and` and `or`: `a and b and c` is `(a and b) and c`.
//!
//! Names are written as they are where fuzzylite reads them back: names of
//! `[a-zA-Z_0-9.]` that are no word of its rules (`if`, `is`, `and`, a
//! hedge such as `very` …). Any other character becomes `_`, and a name
//! that is such a word, or that collides after that, gets `_` appended
//! until it is free in its scope (the variables; one variable's terms). Every text is written
//! on one line (a line break in a description becomes a space); fuzzylite
//! reads a `#` as the start of a comment. The integer carriers, units,
//! tolerances and the fixed-point strategy of a `.fz` have no place in FLL
//! and are not written.

use std::fmt::Write;

use crate::Num;
use crate::engine::{
    Activation, Antecedent, Conclusion, Defuzzifier, Engine, Function, Hedge, Proposition, Term,
    TermKind, VarRef,
};

/// Writes `engine` as FLL that fuzzylite 6 reads back to the same engine.
///
/// ```
/// use fuzzy_dsl::engine::*;
/// use fuzzy_dsl::Span;
/// let engine = Engine {
///     name: "demo".into(),
///     description: String::new(),
///     inputs: vec![InputVariable {
///         name: "x".into(),
///         description: String::new(),
///         enabled: true,
///         range: (0.0, 1.0),
///         lock_range: false,
///         terms: vec![Term {
///             name: "low".into(),
///             kind: TermKind::Ramp { start: 1.0, end: 0.0 },
///             height: 0.5,
///             span: Span::default(),
///         }],
///         carrier: None,
///         codes: None,
///         unit: None,
///         span: Span::default(),
///     }],
///     outputs: vec![],
///     blocks: vec![],
///     strategy: None,
/// };
/// let fll = fuzzy_dsl::fll::write(&engine);
/// assert!(fll.starts_with("Engine: demo\nInputVariable: x\n"));
/// assert!(fll.contains("  range: 0 1\n"));
/// assert!(fll.contains("  term: low Ramp 1 0 0.5\n"));
/// ```
pub fn write(engine: &Engine) -> String {
    let engine = &fll_names(engine);
    let mut s = String::new();
    let _ = writeln!(s, "Engine: {}", line(&engine.name));
    description(&mut s, "", &engine.description);

    for input in &engine.inputs {
        let _ = writeln!(s, "InputVariable: {}", line(&input.name));
        description(&mut s, "  ", &input.description);
        let _ = writeln!(s, "  enabled: {}", input.enabled);
        let _ = writeln!(s, "  range: {} {}", num(input.range.0), num(input.range.1));
        let _ = writeln!(s, "  lock-range: {}", input.lock_range);
        for t in &input.terms {
            term(&mut s, engine, t);
        }
    }

    for output in &engine.outputs {
        let _ = writeln!(s, "OutputVariable: {}", line(&output.name));
        description(&mut s, "  ", &output.description);
        let _ = writeln!(s, "  enabled: {}", output.enabled);
        let _ = writeln!(
            s,
            "  range: {} {}",
            num(output.range.0),
            num(output.range.1)
        );
        let _ = writeln!(s, "  lock-range: {}", output.lock_range);
        let _ = writeln!(
            s,
            "  aggregation: {}",
            output.aggregation.map_or("none", |n| n.name())
        );
        let _ = writeln!(
            s,
            "  defuzzifier: {}",
            output.defuzzifier.map_or("none".into(), defuzzifier)
        );
        let _ = writeln!(s, "  default: {}", num(output.default));
        let _ = writeln!(s, "  lock-previous: {}", output.lock_previous);
        for t in &output.terms {
            term(&mut s, engine, t);
        }
    }

    for block in &engine.blocks {
        if block.name.is_empty() {
            s.push_str("RuleBlock:\n");
        } else {
            let _ = writeln!(s, "RuleBlock: {}", line(&block.name));
        }
        description(&mut s, "  ", &block.description);
        let _ = writeln!(s, "  enabled: {}", block.enabled);
        let _ = writeln!(
            s,
            "  conjunction: {}",
            block.conjunction.map_or("none", |n| n.name())
        );
        let _ = writeln!(
            s,
            "  disjunction: {}",
            block.disjunction.map_or("none", |n| n.name())
        );
        let _ = writeln!(
            s,
            "  implication: {}",
            block.implication.map_or("none", |n| n.name())
        );
        let activation = match block.activation {
            Activation::General => "General",
        };
        let _ = writeln!(s, "  activation: {activation}");
        for rule in &block.rules {
            s.push_str("  rule: if ");
            antecedent(&mut s, engine, &rule.antecedent);
            s.push_str(" then ");
            for (k, c) in rule.consequent.iter().enumerate() {
                if k > 0 {
                    s.push_str(" and ");
                }
                conclusion(&mut s, engine, c);
            }
            if rule.weight.to_bits() != 1f64.to_bits() {
                let _ = write!(s, " with {}", num(rule.weight));
            }
            s.push('\n');
        }
    }
    s
}

/// The shortest text fuzzylite reads back as exactly `x`.
fn num(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else {
        Num(x).to_string()
    }
}

/// `text` on one line.
fn line(text: &str) -> String {
    text.replace(['\r', '\n'], " ")
}

fn description(s: &mut String, indent: &str, text: &str) {
    let text = line(text);
    let text = text.trim();
    if !text.is_empty() {
        let _ = writeln!(s, "{indent}description: {text}");
    }
}

fn defuzzifier(d: Defuzzifier) -> String {
    match d {
        Defuzzifier::WeightedAverage { kind } | Defuzzifier::WeightedSum { kind } => {
            format!("{} {}", d.name(), kind.name())
        }
        Defuzzifier::Centroid { resolution }
        | Defuzzifier::Bisector { resolution }
        | Defuzzifier::MeanOfMaximum { resolution }
        | Defuzzifier::SmallestOfMaximum { resolution }
        | Defuzzifier::LargestOfMaximum { resolution } => format!("{} {resolution}", d.name()),
    }
}

fn term(s: &mut String, engine: &Engine, t: &Term) {
    let params: Vec<f64> = match &t.kind {
        TermKind::Triangle { a, b, c } => vec![*a, *b, *c],
        TermKind::Trapezoid { a, b, c, d } => vec![*a, *b, *c, *d],
        TermKind::Rectangle { start, end }
        | TermKind::Ramp { start, end }
        | TermKind::SShape { start, end }
        | TermKind::ZShape { start, end } => vec![*start, *end],
        TermKind::Discrete { points } => points.iter().flat_map(|&(x, y)| [x, y]).collect(),
        TermKind::Gaussian { mean, sd } => vec![*mean, *sd],
        TermKind::GaussianProduct {
            mean_a,
            sd_a,
            mean_b,
            sd_b,
        } => vec![*mean_a, *sd_a, *mean_b, *sd_b],
        TermKind::Bell {
            center,
            width,
            slope,
        } => vec![*center, *width, *slope],
        TermKind::PiShape {
            bottom_left,
            top_left,
            top_right,
            bottom_right,
        } => vec![*bottom_left, *top_left, *top_right, *bottom_right],
        TermKind::Sigmoid { inflection, slope } => vec![*inflection, *slope],
        TermKind::SigmoidDifference {
            left,
            rising,
            falling,
            right,
        }
        | TermKind::SigmoidProduct {
            left,
            rising,
            falling,
            right,
        } => vec![*left, *rising, *falling, *right],
        TermKind::Cosine { center, width } | TermKind::Spike { center, width } => {
            vec![*center, *width]
        }
        TermKind::Concave { inflection, end } => vec![*inflection, *end],
        TermKind::Binary { start, direction } => vec![*start, *direction],
        TermKind::Constant { value } => vec![*value],
        TermKind::Linear { coefficients } => coefficients.clone(),
        TermKind::Function(f) => {
            let _ = writeln!(
                s,
                "  term: {} Function {}",
                line(&t.name),
                formula(engine, f)
            );
            return;
        }
    };
    let _ = write!(s, "  term: {} {}", line(&t.name), t.kind.name());
    for p in params {
        let _ = write!(s, " {}", num(p));
    }
    if !t.kind.is_value() && t.height.to_bits() != 1f64.to_bits() {
        let _ = write!(s, " {}", num(t.height));
    }
    s.push('\n');
}

/// A function's formula: its text when that reads back to its tree.
fn formula(engine: &Engine, f: &Function) -> String {
    let text = f.text.trim();
    let one_line = !text.contains(['\n', '\r', '#']);
    if one_line
        && Function::parse(text, &|name| engine.variable(name))
            .is_ok_and(|back| back.root == f.root)
    {
        return text.split_whitespace().collect::<Vec<_>>().join(" ");
    }
    f.to_fll(&|v| var_name(engine, v).to_string())
}

fn var_name(engine: &Engine, v: VarRef) -> &str {
    match v {
        VarRef::Input(i) => engine.inputs.get(i).map_or("", |i| i.name.as_str()),
        VarRef::Output(i) => engine.outputs.get(i).map_or("", |o| o.name.as_str()),
    }
}

fn term_name(engine: &Engine, v: VarRef, t: usize) -> &str {
    let terms = match v {
        VarRef::Input(i) => engine.inputs.get(i).map(|i| &i.terms),
        VarRef::Output(i) => engine.outputs.get(i).map(|o| &o.terms),
    };
    terms
        .and_then(|ts| ts.get(t))
        .map_or("", |t| t.name.as_str())
}

fn hedges(s: &mut String, hedges: &[Hedge]) {
    for h in hedges {
        s.push_str(h.name());
        s.push(' ');
    }
}

fn proposition(s: &mut String, engine: &Engine, p: &Proposition) {
    s.push_str(&line(var_name(engine, p.variable)));
    s.push_str(" is ");
    hedges(s, &p.hedges);
    match p.term {
        Some(t) => s.push_str(&line(term_name(engine, p.variable, t))),
        None => {
            // `any` ends the hedges; drop the space after it.
            s.pop();
        }
    }
}

/// Writes an antecedent; the loop walks down left operands of the same
/// connective, so a long chain costs no stack, and brackets bound the depth
/// of the rest as they bound the source's.
fn antecedent(s: &mut String, engine: &Engine, a: &Antecedent) {
    match a {
        Antecedent::Is(p) => proposition(s, engine, p),
        Antecedent::And(..) | Antecedent::Or(..) => {
            let and = matches!(a, Antecedent::And(..));
            // The chain of left operands joined by this connective.
            let mut rights = Vec::new();
            let mut left = a;
            while let (Antecedent::And(l, r), true) | (Antecedent::Or(l, r), false) = (left, and) {
                rights.push(r.as_ref());
                left = l;
            }
            operand(s, engine, left);
            let word = if and { " and " } else { " or " };
            for r in rights.into_iter().rev() {
                s.push_str(word);
                operand(s, engine, r);
            }
        }
    }
}

fn operand(s: &mut String, engine: &Engine, a: &Antecedent) {
    if let Antecedent::Is(p) = a {
        proposition(s, engine, p);
    } else {
        s.push('(');
        antecedent(s, engine, a);
        s.push(')');
    }
}

fn conclusion(s: &mut String, engine: &Engine, c: &Conclusion) {
    let output = VarRef::Output(c.output);
    s.push_str(&line(var_name(engine, output)));
    s.push_str(" is ");
    hedges(s, &c.hedges);
    s.push_str(&line(term_name(engine, output, c.term)));
}

/// Words fuzzylite's rule parser reads as keywords or hedges, so they cannot
/// name a variable or a term.
const RESERVED: [&str; 12] = [
    "if",
    "is",
    "then",
    "and",
    "or",
    "with",
    "not",
    "any",
    "very",
    "somewhat",
    "extremely",
    "seldom",
];

/// `engine` with every name fuzzylite could not read back made readable
/// (see the module's documentation).
fn fll_names(engine: &Engine) -> Engine {
    let mut e = engine.clone();
    let mut vars: Vec<&mut String> = Vec::new();
    let (inputs, outputs) = (&mut e.inputs, &mut e.outputs);
    for i in inputs.iter_mut() {
        escape(i.terms.iter_mut().map(|t| &mut t.name).collect());
    }
    for o in outputs.iter_mut() {
        escape(o.terms.iter_mut().map(|t| &mut t.name).collect());
    }
    vars.extend(inputs.iter_mut().map(|i| &mut i.name));
    vars.extend(outputs.iter_mut().map(|o| &mut o.name));
    escape(vars);
    e
}

/// Makes the names of one scope readable and distinct; a name that already
/// is stays as it is.
fn escape(mut names: Vec<&mut String>) {
    let readable = |n: &str| {
        !n.is_empty()
            && n.bytes()
                .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'.')
    };
    let bad = |n: &str| !readable(n) || RESERVED.contains(&n);
    let mut taken: std::collections::HashSet<String> = names
        .iter()
        .filter(|n| !bad(n))
        .map(|n| n.to_string())
        .collect();
    for name in names.iter_mut().filter(|n| bad(n)) {
        let mut n: String = name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '.' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        if n.is_empty() {
            n.push('_');
        }
        while taken.contains(&n) || RESERVED.contains(&n.as_str()) {
            n.push('_');
        }
        taken.insert(n.clone());
        **name = n;
    }
}

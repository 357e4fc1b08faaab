//! The check of a file outside the fixed-point class: the engine model
//! built from the syntax tree, every problem reported at its span.

use std::collections::HashMap;

use super::consts::{self, Scope};
use super::{Cx, snorm, tnorm, unknown, unknown_of};
use crate::diag::{Diagnostic, Num, Span};
use crate::engine::{
    Activation, Antecedent, Conclusion, Defuzzifier, Engine, Function, Hedge, InputVariable,
    OutputVariable, Proposition, Rule, RuleBlock, TNorm, Term, TermKind, VarRef, WeightedKind,
};
use crate::ir::{Carrier, Strategy};
use crate::limits;
use crate::syntax::ast::{self, Condition, Expr, Item, TermBody, Value};

/// The term functions, with their number of arguments (`None`: any).
pub(crate) const TERMS: &[(&str, Option<usize>, &str)] = &[
    ("tri", Some(3), "tri(a, b, c)"),
    ("triangle", Some(3), "triangle(a, b, c)"),
    ("trap", Some(4), "trap(a, b, c, d)"),
    ("trapezoid", Some(4), "trapezoid(a, b, c, d)"),
    ("rect", Some(2), "rect(start, end)"),
    ("rectangle", Some(2), "rectangle(start, end)"),
    ("ramp", Some(2), "ramp(start, end)"),
    ("discrete", None, "discrete(x0, y0, x1, y1, ...)"),
    ("gaussian", Some(2), "gaussian(mean, sd)"),
    (
        "gaussian_product",
        Some(4),
        "gaussian_product(mean_a, sd_a, mean_b, sd_b)",
    ),
    ("bell", Some(3), "bell(center, width, slope)"),
    (
        "pi_shape",
        Some(4),
        "pi_shape(bottom_left, top_left, top_right, bottom_right)",
    ),
    ("s_shape", Some(2), "s_shape(start, end)"),
    ("z_shape", Some(2), "z_shape(start, end)"),
    ("sigmoid", Some(2), "sigmoid(inflection, slope)"),
    (
        "sigmoid_difference",
        Some(4),
        "sigmoid_difference(left, rising, falling, right)",
    ),
    (
        "sigmoid_product",
        Some(4),
        "sigmoid_product(left, rising, falling, right)",
    ),
    ("cosine", Some(2), "cosine(center, width)"),
    ("concave", Some(2), "concave(inflection, end)"),
    ("spike", Some(2), "spike(center, width)"),
    ("binary", Some(2), "binary(start, direction)"),
    ("constant", Some(1), "constant(value)"),
    ("linear", None, "linear(c0, c1, ..., k)"),
];

use crate::limits::MAX_RESOLUTION;

/// Builds the engine of `def`; `None` when a stage could not finish (the
/// caller drops the engine anyway when there is an error).
pub(crate) fn build(cx: &mut Cx, def: &ast::ControllerDef) -> Option<Engine> {
    let mut consts = consts::collect(cx, def);
    if cx.over {
        return None;
    }
    for (n, v) in [("inf", f64::INFINITY), ("nan", f64::NAN)] {
        consts.entry(n.to_string()).or_insert((v, Span::default()));
    }
    let scope = Scope { consts: &consts };
    let in_defs: Vec<&ast::InputDef> = def
        .items
        .iter()
        .filter_map(|i| match i {
            Item::Input(i) => Some(i),
            _ => None,
        })
        .collect();
    let out_defs: Vec<&ast::OutputDef> = def
        .items
        .iter()
        .filter_map(|i| match i {
            Item::Output(o) => Some(o),
            _ => None,
        })
        .collect();
    if in_defs.len() > limits::MAX_INPUTS {
        cx.over_limit(Diagnostic::error(
            in_defs[limits::MAX_INPUTS].name.span,
            format!(
                "{} inputs; the limit is {}",
                in_defs.len(),
                limits::MAX_INPUTS
            ),
            "one too many",
        ));
    }
    if out_defs.len() > limits::MAX_OUTPUTS {
        cx.over_limit(Diagnostic::error(
            out_defs[limits::MAX_OUTPUTS].name.span,
            format!(
                "{} outputs; the limit is {}",
                out_defs.len(),
                limits::MAX_OUTPUTS
            ),
            "one too many",
        ));
    }
    for (name, terms) in in_defs
        .iter()
        .map(|i| (&i.name, &i.terms))
        .chain(out_defs.iter().map(|o| (&o.name, &o.terms)))
    {
        if terms.len() > limits::MAX_TERMS {
            cx.over_limit(Diagnostic::error(
                terms[limits::MAX_TERMS].span,
                format!(
                    "`{}` has {} terms; the limit is {}",
                    name.name,
                    terms.len(),
                    limits::MAX_TERMS
                ),
                "one too many",
            ));
        }
    }
    if cx.over || !within_rule_limit(cx, &def.items) {
        return None;
    }
    let mut seen = HashMap::new();
    for id in in_defs
        .iter()
        .map(|i| &i.name)
        .chain(out_defs.iter().map(|o| &o.name))
    {
        cx.unique(&mut seen, "variable", id);
    }
    let in_names: Vec<&str> = in_defs.iter().map(|i| i.name.name.as_str()).collect();
    let out_names: Vec<&str> = out_defs.iter().map(|o| o.name.name.as_str()).collect();
    let lookup = |n: &str| -> Option<VarRef> {
        in_names
            .iter()
            .position(|x| *x == n)
            .map(VarRef::Input)
            .or_else(|| out_names.iter().position(|x| *x == n).map(VarRef::Output))
    };
    let n_inputs = in_defs.len();
    let mut ok = true;
    let mut inputs = Vec::new();
    for i in &in_defs {
        let carrier = i.carrier.as_ref().and_then(|c| super::vars::carrier(cx, c));
        ok &= i.carrier.is_none() || carrier.is_some();
        let range = range(cx, &i.range, &scope);
        let codes = i
            .codes
            .as_ref()
            .map(|r| codes(cx, r, &scope, carrier, i.carrier.is_some(), range));
        ok &= !matches!(codes, Some(None));
        let terms = terms(cx, &i.name, &i.terms, &scope, n_inputs, &lookup);
        ok &= range.is_some();
        inputs.push(InputVariable {
            name: i.name.name.clone(),
            description: String::new(),
            enabled: true,
            range: range.unwrap_or((0.0, 1.0)),
            lock_range: true,
            terms,
            carrier,
            codes: codes.flatten(),
            unit: i.unit.as_ref().map(|u| u.text.clone()),
            span: i.span,
        });
    }
    let mut outputs = Vec::new();
    let mut range_given = Vec::new();
    for o in &out_defs {
        let carrier = o.carrier.as_ref().and_then(|c| super::vars::carrier(cx, c));
        ok &= o.carrier.is_none() || carrier.is_some();
        let range = o.range.as_ref().map(|r| range(cx, r, &scope));
        ok &= !matches!(range, Some(None));
        range_given.push(range.is_some());
        let codes = o
            .codes
            .as_ref()
            .map(|r| codes(cx, r, &scope, carrier, o.carrier.is_some(), range.flatten()));
        ok &= !matches!(codes, Some(None));
        let codes = codes.flatten();
        let terms = terms(cx, &o.name, &o.terms, &scope, n_inputs, &lookup);
        outputs.push(OutputVariable {
            name: o.name.name.clone(),
            description: String::new(),
            enabled: true,
            range: range.flatten().unwrap_or((0.0, 1.0)),
            lock_range: false,
            aggregation: None,
            defuzzifier: Some(Defuzzifier::WeightedAverage {
                kind: WeightedKind::TakagiSugeno,
            }),
            default: f64::NAN,
            lock_previous: false,
            terms,
            carrier,
            codes,
            unit: o.unit.as_ref().map(|u| u.text.clone()),
            // Half a unit where the codes are the units; a hundredth of the
            // range where codes carry it.
            tolerance: carrier.map(|_| match (codes, range.flatten()) {
                (Some(_), Some((lo, hi))) => default_tolerance((lo, hi)),
                _ => 0.5,
            }),
            span: o.span,
        });
    }
    if inputs.is_empty() && outputs.is_empty() {
        cx.error(
            Diagnostic::error(
                def.name.span,
                "the controller has no variable",
                "this controller",
            )
            .with_note("declare one: `input x in 0.0 ..= 1.0 { Low = ramp(1.0, 0.0) }`"),
        );
    }
    let mut engine = Engine {
        name: def.name.name.clone(),
        description: String::new(),
        inputs,
        outputs,
        blocks: Vec::new(),
        strategy: None,
    };
    defaults_and_tolerances(cx, def, &scope, &mut engine);
    for (k, o) in out_defs.iter().enumerate() {
        if range_given[k] {
            continue;
        }
        let out = &mut engine.outputs[k];
        let values: Option<Vec<f64>> = out
            .terms
            .iter()
            .map(|t| match t.kind {
                TermKind::Constant { value } => Some(value),
                _ => None,
            })
            .collect();
        match values {
            Some(values) => {
                out.range = values
                    .into_iter()
                    .chain([out.default].into_iter().filter(|d| !d.is_nan()))
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                        (lo.min(v), hi.max(v))
                    });
                if out.range.0 > out.range.1 {
                    out.range = (0.0, 0.0);
                }
            }
            None => cx.error(
                Diagnostic::error(
                    o.name.span,
                    format!("output `{}` needs a range", o.name.name),
                    "declared without `in lo ..= hi`",
                )
                .with_note(
                    "only an output whose terms are all constants takes their hull as its range",
                ),
            ),
        }
    }
    variable_settings(cx, def, &mut engine);
    blocks(cx, def, &scope, &mut engine);
    ok.then_some(engine)
}

fn range(cx: &mut Cx, r: &ast::Range, scope: &Scope<'_>) -> Option<(f64, f64)> {
    let lo = scope.eval(cx, &r.lo);
    let hi = scope.eval(cx, &r.hi);
    let (lo, hi) = (lo?, hi?);
    if lo.is_nan() || hi.is_nan() || lo > hi {
        cx.error(
            Diagnostic::error(
                r.span,
                format!("empty range: {} ..= {}", Num(lo), Num(hi)),
                "the lower end is above the upper end",
            )
            .with_note("write the range as `lo ..= hi` with lo ≤ hi"),
        );
        return None;
    }
    Some((lo, hi))
}

/// The default tolerance of an output whose range `lo ..= hi` integer
/// codes carry: a hundredth of the range.
pub(crate) fn default_tolerance((lo, hi): (f64, f64)) -> f64 {
    (hi - lo) / 100.0
}

/// `as lo ..= hi`: integer codes within the carrier, for a finite range.
fn codes(
    cx: &mut Cx,
    r: &ast::Range,
    scope: &Scope<'_>,
    carrier: Option<Carrier>,
    carrier_written: bool,
    range: Option<(f64, f64)>,
) -> Option<(i64, i64)> {
    let lo = scope.eval(cx, &r.lo);
    let hi = scope.eval(cx, &r.hi);
    let (lo, hi) = (lo?, hi?);
    let Some(c) = carrier else {
        if !carrier_written {
            cx.error(
                Diagnostic::error(r.span, "codes without a carrier type", "codes of what type?")
                    .with_note("codes are integers of the carrier: write e.g. `x: u8 in 0.0 ..= 1.0 as 0 ..= 255`"),
            );
        }
        return None;
    };
    let whole = |v: f64| v.fract() == 0.0 && v >= c.min() as f64 && v <= c.max() as f64;
    if !(whole(lo) && whole(hi)) {
        cx.error(
            Diagnostic::error(
                r.span,
                format!(
                    "codes {} ..= {} are not integers of {}",
                    Num(lo),
                    Num(hi),
                    c.name()
                ),
                "not whole numbers of the carrier",
            )
            .with_note(format!("{} holds {} ..= {}", c.name(), c.min(), c.max())),
        );
        return None;
    }
    if lo >= hi {
        cx.error(
            Diagnostic::error(
                r.span,
                format!("empty codes: {} ..= {}", Num(lo), Num(hi)),
                "the first code is not below the last",
            )
            .with_note("the first code stands for the range's start, the last for its end: e.g. `as 0 ..= 255`"),
        );
        return None;
    }
    match range {
        Some((a, b)) if a.is_finite() && b.is_finite() && a < b => Some((lo as i64, hi as i64)),
        Some(_) => {
            cx.error(
                Diagnostic::error(r.span, "codes for a range that is not finite", "codes")
                    .with_note("codes carry a finite range `lo ..= hi` with lo < hi"),
            );
            None
        }
        None => None,
    }
}

fn terms(
    cx: &mut Cx,
    var: &ast::Ident,
    defs: &[ast::TermDef],
    scope: &Scope<'_>,
    n_inputs: usize,
    lookup: &dyn Fn(&str) -> Option<VarRef>,
) -> Vec<Term> {
    let mut seen = HashMap::new();
    let mut out = Vec::new();
    for t in defs {
        cx.unique(&mut seen, "term", &t.name);
        let kind = term_kind(cx, t, scope, n_inputs, lookup);
        let height = match &t.height {
            Some(h) => scope.eval(cx, h),
            None => Some(1.0),
        };
        // A broken term stays, so that rules naming it are not reported
        // too; the engine is dropped for the error.
        out.push(Term {
            name: t.name.name.clone(),
            kind: kind.unwrap_or(TermKind::Constant { value: f64::NAN }),
            height: height.unwrap_or(1.0),
            span: t.span,
        });
    }
    if defs.is_empty() {
        cx.warn(
            Diagnostic::warning(
                var.span,
                format!("`{}` has no terms", var.name),
                "declared here",
            )
            .with_note("no rule can name it"),
        );
    }
    out
}

fn term_kind(
    cx: &mut Cx,
    t: &ast::TermDef,
    scope: &Scope<'_>,
    n_inputs: usize,
    lookup: &dyn Fn(&str) -> Option<VarRef>,
) -> Option<TermKind> {
    let c = match &t.body {
        TermBody::Value(e) => {
            return scope.eval(cx, e).map(|value| TermKind::Constant { value });
        }
        TermBody::Formula { text, span } => {
            return match Function::parse(text, lookup) {
                Ok(f) => Some(TermKind::Function(f)),
                Err(e) => {
                    let at = (span.start + e.offset).min(span.end);
                    cx.error(Diagnostic::error(
                        Span::new(at, (at + 1).min(span.end.max(at))),
                        format!("formula of `{}`: {}", t.name.name, e.message),
                        "here",
                    ));
                    None
                }
            };
        }
        TermBody::Call(c) => c,
    };
    let name = c.name.name.as_str();
    let Some(&(_, arity, form)) = TERMS.iter().find(|(n, ..)| *n == name) else {
        let known = TERMS.iter().map(|(n, ..)| *n);
        let id = &c.name;
        cx.error(
            unknown(id, "term function", known)
                .with_note("a term is `NAME = function(arguments)` or `NAME = number`"),
        );
        return None;
    };
    let n = c.args.len();
    let wrong = match (name, arity) {
        (_, Some(a)) => (a != n).then(|| format!("{a} arguments")),
        ("discrete", None) => (n < 2 || !n.is_multiple_of(2))
            .then(|| "an even number of arguments, at least 2 (x, y pairs)".to_string()),
        _ => (n != n_inputs && n != n_inputs + 1).then(|| {
            format!(
                "{n_inputs} or {} arguments (one coefficient per input, then an optional constant)",
                n_inputs + 1
            )
        }),
    };
    if let Some(want) = wrong {
        cx.error(
            Diagnostic::error(
                c.span,
                format!("`{name}` takes {want}, not {n}"),
                format!("expected {want}"),
            )
            .with_note(format!("write `{form}`")),
        );
        return None;
    }
    let vals: Vec<Option<f64>> = c.args.iter().map(|e| scope.eval(cx, e)).collect();
    let v: Vec<f64> = vals.into_iter().collect::<Option<_>>()?;
    Some(match name {
        "tri" | "triangle" => TermKind::Triangle {
            a: v[0],
            b: v[1],
            c: v[2],
        },
        "trap" | "trapezoid" => TermKind::Trapezoid {
            a: v[0],
            b: v[1],
            c: v[2],
            d: v[3],
        },
        "rect" | "rectangle" => TermKind::Rectangle {
            start: v[0],
            end: v[1],
        },
        "ramp" => TermKind::Ramp {
            start: v[0],
            end: v[1],
        },
        "discrete" => TermKind::Discrete {
            points: v.chunks(2).map(|p| (p[0], p[1])).collect(),
        },
        "gaussian" => TermKind::Gaussian {
            mean: v[0],
            sd: v[1],
        },
        "gaussian_product" => TermKind::GaussianProduct {
            mean_a: v[0],
            sd_a: v[1],
            mean_b: v[2],
            sd_b: v[3],
        },
        "bell" => TermKind::Bell {
            center: v[0],
            width: v[1],
            slope: v[2],
        },
        "pi_shape" => TermKind::PiShape {
            bottom_left: v[0],
            top_left: v[1],
            top_right: v[2],
            bottom_right: v[3],
        },
        "s_shape" => TermKind::SShape {
            start: v[0],
            end: v[1],
        },
        "z_shape" => TermKind::ZShape {
            start: v[0],
            end: v[1],
        },
        "sigmoid" => TermKind::Sigmoid {
            inflection: v[0],
            slope: v[1],
        },
        "sigmoid_difference" => TermKind::SigmoidDifference {
            left: v[0],
            rising: v[1],
            falling: v[2],
            right: v[3],
        },
        "sigmoid_product" => TermKind::SigmoidProduct {
            left: v[0],
            rising: v[1],
            falling: v[2],
            right: v[3],
        },
        "cosine" => TermKind::Cosine {
            center: v[0],
            width: v[1],
        },
        "concave" => TermKind::Concave {
            inflection: v[0],
            end: v[1],
        },
        "spike" => TermKind::Spike {
            center: v[0],
            width: v[1],
        },
        "binary" => TermKind::Binary {
            start: v[0],
            direction: v[1],
        },
        "constant" => TermKind::Constant { value: v[0] },
        _ => TermKind::Linear { coefficients: v },
    })
}

fn output_index(e: &Engine) -> HashMap<&str, usize> {
    e.outputs
        .iter()
        .enumerate()
        .map(|(k, o)| (o.name.as_str(), k))
        .collect()
}

fn defaults_and_tolerances(
    cx: &mut Cx,
    def: &ast::ControllerDef,
    scope: &Scope<'_>,
    engine: &mut Engine,
) {
    let names: Vec<String> = engine.outputs.iter().map(|o| o.name.clone()).collect();
    let index: HashMap<&str, usize> = names
        .iter()
        .enumerate()
        .map(|(k, n)| (n.as_str(), k))
        .collect();
    let mut given: HashMap<usize, Span> = HashMap::new();
    let mut tolerance_given: HashMap<Option<usize>, Span> = HashMap::new();
    let mut global = None;
    for item in &def.items {
        match item {
            Item::Default {
                names,
                values,
                span,
            } => {
                if names.len() != values.len() {
                    cx.error(
                        Diagnostic::error(
                            *span,
                            format!(
                                "`default` names {} outputs but gives {} values",
                                names.len(),
                                values.len()
                            ),
                            "count these",
                        )
                        .with_note("write one value per output: `default (a, b) = (0.0, nan);`"),
                    );
                }
                for (name, value) in names.iter().zip(values) {
                    let Some(v) = scope.eval(cx, value) else {
                        continue;
                    };
                    let Some(&k) = index.get(name.name.as_str()) else {
                        cx.error(unknown(name, "output", index.keys().copied()));
                        continue;
                    };
                    if let Some(first) = given.get(&k) {
                        cx.error(
                            Diagnostic::error(
                                name.span,
                                format!("output `{}` has two defaults", name.name),
                                "second default",
                            )
                            .with_label(*first, "first default"),
                        );
                        continue;
                    }
                    given.insert(k, name.span);
                    let o = &mut engine.outputs[k];
                    if v.is_nan() && o.carrier.is_some() {
                        cx.error(
                            Diagnostic::error(
                                value.span(),
                                format!(
                                    "output `{}` has a carrier type, so its default must be a number",
                                    o.name
                                ),
                                "nan has no fixed-point value",
                            )
                            .with_note("give a number, or drop the carrier type to make the output float-only"),
                        );
                    }
                    o.default = v;
                }
            }
            Item::Tolerance {
                output,
                value,
                span,
            } => {
                let Some(v) = scope.eval(cx, value) else {
                    continue;
                };
                if v.is_nan() || v <= 0.0 {
                    cx.error(Diagnostic::error(
                        value.span(),
                        "a tolerance must be above zero",
                        "not above zero",
                    ));
                    continue;
                }
                let k = match output {
                    None => None,
                    Some(name) => match index.get(name.name.as_str()) {
                        Some(&k) => Some(k),
                        None => {
                            cx.error(unknown(name, "output", index.keys().copied()));
                            continue;
                        }
                    },
                };
                if let Some(first) = tolerance_given.insert(k, *span) {
                    cx.error(
                        Diagnostic::error(*span, "tolerance given twice", "second")
                            .with_label(first, "first"),
                    );
                    continue;
                }
                match k {
                    None => global = Some(v),
                    Some(k) => engine.outputs[k].tolerance = Some(v),
                }
            }
            _ => {}
        }
    }
    for (k, o) in engine.outputs.iter_mut().enumerate() {
        if !tolerance_given.contains_key(&Some(k))
            && let Some(t) = global
        {
            o.tolerance = Some(t);
        }
        if !given.contains_key(&k) {
            cx.error(
                Diagnostic::error(o.span, format!("output `{}` has no default", o.name), "declared here")
                    .with_note(format!(
                        "add `default {} = 0.0;` (or another value; `nan` for a float-only output): it is returned where no rule fires",
                        o.name
                    )),
            );
        }
    }
}

/// A `true` or `false` setting.
fn flag(cx: &mut Cx, value: &Value) -> Option<bool> {
    match value.name().map(|n| n.name.as_str()) {
        Some("true") => Some(true),
        Some("false") => Some(false),
        _ => {
            cx.error(Diagnostic::error(
                value.span(),
                "expected `true` or `false`",
                "not `true` or `false`",
            ));
            None
        }
    }
}

fn text(cx: &mut Cx, value: &Value) -> Option<String> {
    match value {
        Value::Text { text, .. } => Some(text.clone()),
        _ => {
            cx.error(Diagnostic::error(
                value.span(),
                "expected a string, such as \"what it is for\"",
                "not a string",
            ));
            None
        }
    }
}

fn none_or<T>(
    cx: &mut Cx,
    value: &Value,
    what: &str,
    names: &str,
    find: impl Fn(&str) -> Option<T>,
) -> Option<Option<T>> {
    let found = value.name().and_then(|n| {
        if n.name == "none" {
            Some(None)
        } else {
            find(&n.name).map(Some)
        }
    });
    if found.is_none() {
        cx.error(
            Diagnostic::error(
                value.span(),
                format!("unknown {what} `{}`", snippet(value)),
                format!(
                    "not {} {what}",
                    if what.starts_with('S') { "an" } else { "a" }
                ),
            )
            .with_note(format!("{what}s: {names}, or `none`")),
        );
    }
    found
}

fn snippet(value: &Value) -> String {
    match value {
        Value::Expr(Expr::Name(id)) => id.name.clone(),
        Value::Call(c) => format!("{}(...)", c.name.name),
        Value::Text { text, .. } => format!("\"{text}\""),
        Value::Expr(_) => "a number".to_string(),
    }
}

const TNORMS: &str = "`min`, `product`, `bounded_difference`, `drastic_product`, \
                      `einstein_product`, `hamacher_product`, `nilpotent_minimum`";
const SNORMS: &str = "`max`, `algebraic_sum`, `bounded_sum`, `drastic_sum`, `einstein_sum`, \
                      `hamacher_sum`, `nilpotent_maximum`, `normalized_sum`, `unbounded_sum`";

fn defuzzifier(cx: &mut Cx, value: &Value) -> Option<Option<Defuzzifier>> {
    let (name, args) = match value {
        Value::Expr(Expr::Name(id)) => (id, &[][..]),
        Value::Call(c) => (&c.name, &c.args[..]),
        _ => (
            &ast::Ident {
                name: String::new(),
                span: value.span(),
            },
            &[][..],
        ),
    };
    let integral = Defuzzifier::integral(&camel(&name.name), Defuzzifier::DEFAULT_RESOLUTION)
        .filter(|_| {
            name.name
                .chars()
                .all(|c| c.is_ascii_lowercase() || c == '_')
        });
    if name.name == "none" && args.is_empty() {
        return Some(None);
    }
    if let Some(d) = integral {
        let resolution = match args {
            [] => Defuzzifier::DEFAULT_RESOLUTION,
            [Expr::Number { text, span }] => {
                match text.replace('_', "").parse::<u32>() {
                    Ok(r) if (1..=MAX_RESOLUTION).contains(&r) => r,
                    _ => {
                        cx.error(Diagnostic::error(
                        *span,
                        format!("resolution `{text}` is not a whole number from 1 to {MAX_RESOLUTION}"),
                        "expected a whole number",
                    ));
                        return None;
                    }
                }
            }
            _ => {
                cx.error(Diagnostic::error(
                    value.span(),
                    format!("`{}` takes one resolution, a whole number", name.name),
                    "expected `(100)` or nothing",
                ));
                return None;
            }
        };
        return Some(Defuzzifier::integral(d.name(), resolution));
    }
    if matches!(name.name.as_str(), "weighted_average" | "weighted_sum") {
        let kind = match args {
            [] => WeightedKind::Automatic,
            [Expr::Name(k)] if weighted_kind(&k.name).is_some() => {
                weighted_kind(&k.name).unwrap_or(WeightedKind::Automatic)
            }
            _ => {
                cx.error(
                    Diagnostic::error(
                        value.span(),
                        format!("`{}` takes one kind", name.name),
                        "expected a kind",
                    )
                    .with_note("kinds: `takagi_sugeno`, `tsukamoto`, `automatic`"),
                );
                return None;
            }
        };
        return Some(Some(if name.name == "weighted_average" {
            Defuzzifier::WeightedAverage { kind }
        } else {
            Defuzzifier::WeightedSum { kind }
        }));
    }
    cx.error(
        Diagnostic::error(value.span(), format!("unknown defuzzifier `{}`", snippet(value)), "not a defuzzifier")
            .with_note("defuzzifiers: `centroid(100)`, `bisector(100)`, `mean_of_maximum(100)`, `smallest_of_maximum(100)`, `largest_of_maximum(100)` (the resolution is optional), `weighted_average(takagi_sugeno | tsukamoto | automatic)`, `weighted_sum(...)`, or `none`"),
    );
    None
}

pub(crate) fn weighted_kind(name: &str) -> Option<WeightedKind> {
    match name {
        "automatic" => Some(WeightedKind::Automatic),
        "takagi_sugeno" => Some(WeightedKind::TakagiSugeno),
        "tsukamoto" => Some(WeightedKind::Tsukamoto),
        _ => None,
    }
}

/// `mean_of_maximum` to `MeanOfMaximum`.
fn camel(s: &str) -> String {
    s.split('_')
        .map(|w| {
            let mut c = w.chars();
            match c.next() {
                Some(f) => f.to_ascii_uppercase().to_string() + c.as_str(),
                None => String::new(),
            }
        })
        .collect()
}

/// Settings of one variable: `defuzzifier v = centroid(200);` ...
fn variable_settings(cx: &mut Cx, def: &ast::ControllerDef, engine: &mut Engine) {
    let mut seen: HashMap<(String, String), Span> = HashMap::new();
    let outputs = output_index(engine);
    let outputs: HashMap<String, usize> = outputs
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
    for item in &def.items {
        let Item::Setting {
            key,
            target: Some(target),
            value,
            span,
        } = item
        else {
            continue;
        };
        let k = key.name.as_str();
        if !matches!(
            k,
            "defuzzifier"
                | "aggregation"
                | "lock_range"
                | "lock_previous"
                | "enabled"
                | "description"
        ) {
            cx.error(
                Diagnostic::error(key.span, format!("unknown setting `{k}` of a variable"), "not a setting of a variable")
                    .with_note("settings of a variable: `defuzzifier`, `aggregation`, `lock_previous` (outputs), `lock_range`, `enabled`, `description`"),
            );
            continue;
        }
        if let Some(first) = seen.insert((k.to_string(), target.name.clone()), *span) {
            cx.error(
                Diagnostic::error(
                    *span,
                    format!("`{k} {}` given twice", target.name),
                    "second",
                )
                .with_label(first, "first"),
            );
            continue;
        }
        let var = engine.variable(&target.name);
        let Some(var) = var else {
            let known: Vec<String> = engine
                .inputs
                .iter()
                .map(|i| i.name.clone())
                .chain(engine.outputs.iter().map(|o| o.name.clone()))
                .collect();
            cx.error(unknown(
                target,
                "variable",
                known.iter().map(String::as_str),
            ));
            continue;
        };
        let output_only = matches!(k, "defuzzifier" | "aggregation" | "lock_previous");
        match var {
            VarRef::Input(_) if output_only => {
                cx.error(Diagnostic::error(
                    target.span,
                    format!(
                        "`{}` is an input; `{k}` is a setting of outputs",
                        target.name
                    ),
                    "an input",
                ));
            }
            VarRef::Input(i) => {
                let input = &mut engine.inputs[i];
                match k {
                    "lock_range" => {
                        if let Some(b) = flag(cx, value) {
                            input.lock_range = b
                        }
                    }
                    "enabled" => {
                        if let Some(b) = flag(cx, value) {
                            input.enabled = b
                        }
                    }
                    _ => {
                        if let Some(t) = text(cx, value) {
                            input.description = t
                        }
                    }
                }
            }
            VarRef::Output(o) => {
                let _ = &outputs;
                let out = &mut engine.outputs[o];
                match k {
                    "lock_range" => {
                        if let Some(b) = flag(cx, value) {
                            out.lock_range = b
                        }
                    }
                    "lock_previous" => {
                        if let Some(b) = flag(cx, value) {
                            out.lock_previous = b
                        }
                    }
                    "enabled" => {
                        if let Some(b) = flag(cx, value) {
                            out.enabled = b
                        }
                    }
                    "description" => {
                        if let Some(t) = text(cx, value) {
                            out.description = t
                        }
                    }
                    "aggregation" => {
                        if let Some(a) = none_or(cx, value, "S-norm", SNORMS, snorm) {
                            out.aggregation = a
                        }
                    }
                    _ => {
                        if let Some(d) = defuzzifier(cx, value) {
                            out.defuzzifier = d
                        }
                    }
                }
            }
        }
    }
}

/// Counts the rules as written (each non-empty table cell one), blocks
/// included; more than [`limits::MAX_RULES`] stops the check.
fn within_rule_limit(cx: &mut Cx, items: &[Item]) -> bool {
    let mut spans = Vec::new();
    fn walk(items: &[Item], spans: &mut Vec<Span>) {
        for i in items {
            match i {
                Item::Table(t) => spans.extend(
                    t.rows
                        .iter()
                        .flat_map(|r| &r.cells)
                        .filter(|c| !(c.parts.len() == 1 && c.parts[0].name == "_"))
                        .map(|c| c.span),
                ),
                Item::Rule(r) => spans.push(r.span),
                Item::Block(b) => walk(&b.items, spans),
                _ => {}
            }
        }
    }
    walk(items, &mut spans);
    if spans.len() <= limits::MAX_RULES {
        return true;
    }
    cx.over_limit(Diagnostic::error(
        spans[limits::MAX_RULES],
        format!("{} rules; the limit is {}", spans.len(), limits::MAX_RULES),
        "the first rule over the limit",
    ));
    false
}

/// The rule blocks: the top-level rules and block settings first (when
/// there are any), then each `block`.
fn blocks(cx: &mut Cx, def: &ast::ControllerDef, scope: &Scope<'_>, engine: &mut Engine) {
    let top: Vec<&Item> = def
        .items
        .iter()
        .filter(|i| match i {
            Item::Table(_) | Item::Rule(_) => true,
            Item::Setting {
                key, target: None, ..
            } => matches!(
                key.name.as_str(),
                "and" | "or" | "implication" | "activation" | "enabled"
            ),
            _ => false,
        })
        .collect();
    // Engine-level settings.
    let mut seen: HashMap<&str, Span> = HashMap::new();
    for item in &def.items {
        let Item::Setting {
            key,
            target: None,
            value,
            ..
        } = item
        else {
            continue;
        };
        match key.name.as_str() {
            "and" | "or" | "implication" | "activation" | "enabled" => {}
            "description" => {
                if cx.unique(&mut seen, "setting", key)
                    && let Some(t) = text(cx, value)
                {
                    engine.description = t;
                }
            }
            "strategy" => {
                if !cx.unique(&mut seen, "setting", key) {
                    continue;
                }
                match value.name().and_then(|n| Strategy::from_name(&n.name)) {
                    Some(s) => engine.strategy = Some(s),
                    None => cx.error(Diagnostic::error(
                        value.span(),
                        format!("unknown strategy `{}`", snippet(value)),
                        Strategy::expected(),
                    )),
                }
            }
            other => cx.error(
                Diagnostic::error(key.span, format!("unknown setting `{other}`"), "not a setting")
                    .with_note("settings: `and`, `or`, `implication`, `activation`, `enabled`, `description`, `strategy`; of a variable (`key NAME = value;`): `defuzzifier`, `aggregation`, `lock_range`, `lock_previous`, `enabled`, `description`"),
            ),
        }
    }
    if !top.is_empty() {
        let b = block(
            cx,
            String::new(),
            &top,
            false,
            Span::default(),
            scope,
            engine,
        );
        engine.blocks.push(b);
    }
    for item in &def.items {
        if let Item::Block(b) = item {
            let items: Vec<&Item> = b.items.iter().collect();
            let name = b.name.as_ref().map(|n| n.name.clone()).unwrap_or_default();
            let rb = block(cx, name, &items, true, b.span, scope, engine);
            engine.blocks.push(rb);
        }
    }
    if engine.blocks.is_empty() {
        cx.error(
            Diagnostic::error(def.name.span, "the controller has no rules", "this controller")
                .with_note("add a table `rules (out) by a, b { ... }`, rules `if a is X then out is Y;`, or a `block { ... }`"),
        );
    }
}

#[allow(clippy::too_many_arguments)]
fn block(
    cx: &mut Cx,
    name: String,
    items: &[&Item],
    own: bool,
    span: Span,
    scope: &Scope<'_>,
    engine: &Engine,
) -> RuleBlock {
    let mut b = RuleBlock {
        name,
        description: String::new(),
        enabled: true,
        conjunction: Some(TNorm::Minimum),
        disjunction: None,
        implication: None,
        activation: Activation::General,
        rules: Vec::new(),
        span,
    };
    let mut seen: HashMap<&str, Span> = HashMap::new();
    for item in items {
        match item {
            Item::Setting {
                key, target, value, ..
            } => {
                if let Some(t) = target {
                    cx.error(Diagnostic::error(
                        t.span,
                        format!(
                            "a setting of a block names no variable: `{} = ...;`",
                            key.name
                        ),
                        "not here",
                    ));
                    continue;
                }
                let k = key.name.as_str();
                let known = matches!(k, "and" | "or" | "implication" | "activation" | "enabled")
                    || (own && k == "description");
                if !known {
                    cx.error(
                        Diagnostic::error(key.span, format!("unknown setting `{k}` of a block"), "not a setting of a block")
                            .with_note("settings of a block: `and`, `or`, `implication`, `activation`, `enabled`, `description`"),
                    );
                    continue;
                }
                if !cx.unique(&mut seen, "setting", key) {
                    continue;
                }
                match k {
                    "and" => {
                        if let Some(t) = none_or(cx, value, "T-norm", TNORMS, tnorm) {
                            b.conjunction = t
                        }
                    }
                    "implication" => {
                        if let Some(t) = none_or(cx, value, "T-norm", TNORMS, tnorm) {
                            b.implication = t
                        }
                    }
                    "or" => {
                        if let Some(s) = none_or(cx, value, "S-norm", SNORMS, snorm) {
                            b.disjunction = s
                        }
                    }
                    "activation" => {
                        if value.name().map(|n| n.name.as_str()) != Some("general") {
                            cx.error(
                                Diagnostic::error(
                                    value.span(),
                                    format!("unknown activation `{}`", snippet(value)),
                                    "not an activation",
                                )
                                .with_note("the one activation is `general`: every rule, in order"),
                            );
                        }
                    }
                    "enabled" => {
                        if let Some(f) = flag(cx, value) {
                            b.enabled = f
                        }
                    }
                    _ => {
                        if let Some(t) = text(cx, value) {
                            b.description = t
                        }
                    }
                }
            }
            Item::Table(t) => table(cx, t, engine, &mut b.rules),
            Item::Rule(r) => {
                if let Some(rule) = if_rule(cx, r, scope, engine) {
                    b.rules.push(rule);
                }
            }
            Item::Block(inner) => cx.error(Diagnostic::error(
                inner.span,
                "a block inside a block",
                "blocks do not nest",
            )),
            _ => cx.error(Diagnostic::error(
                item_span(item),
                "only settings and rules go in a block",
                "not in a block",
            )),
        }
    }
    // A connective needs its norm: fuzzylite reads such a rule, then throws
    // when it evaluates it (and FLL written from it would not read back).
    for (conj, missing, word) in [
        (true, b.conjunction.is_none(), "and"),
        (false, b.disjunction.is_none(), "or"),
    ] {
        let users: Vec<Span> = b
            .rules
            .iter()
            .filter(|r| crate::fll::uses(&r.antecedent, conj))
            .map(|r| r.span)
            .collect();
        if let (true, Some(&first)) = (missing, users.first()) {
            let example = if conj { "min" } else { "max" };
            let mut d = Diagnostic::error(
                first,
                format!("the rule uses `{word}`, but its block has no `{word}` norm"),
                format!("uses `{word}`"),
            )
            .with_note(format!(
                "declare one in the block (at the top for the first block): `{word} = {example};`"
            ));
            if users.len() > 1 {
                d = d.with_note(format!(
                    "{} more rules of the block use it",
                    users.len() - 1
                ));
            }
            cx.error(d);
        }
    }
    b
}

fn item_span(item: &Item) -> Span {
    match item {
        Item::Const { span, .. }
        | Item::Default { span, .. }
        | Item::Tolerance { span, .. }
        | Item::Setting { span, .. } => *span,
        Item::Input(i) => i.span,
        Item::Output(o) => o.span,
        Item::Table(t) => t.span,
        Item::Rule(r) => r.span,
        Item::Block(b) => b.span,
    }
}

fn var_names(engine: &Engine) -> Vec<&str> {
    engine
        .inputs
        .iter()
        .map(|i| i.name.as_str())
        .chain(engine.outputs.iter().map(|o| o.name.as_str()))
        .collect()
}

fn terms_of(engine: &Engine, v: VarRef) -> (&str, &[Term]) {
    match v {
        VarRef::Input(i) => (&engine.inputs[i].name, &engine.inputs[i].terms),
        VarRef::Output(o) => (&engine.outputs[o].name, &engine.outputs[o].terms),
    }
}

fn term_of(cx: &mut Cx, engine: &Engine, v: VarRef, id: &ast::Ident) -> Option<usize> {
    let (name, terms) = terms_of(engine, v);
    let k = terms.iter().position(|t| t.name == id.name);
    if k.is_none() {
        let what = match v {
            VarRef::Input(_) => "input",
            VarRef::Output(_) => "output",
        };
        cx.error(unknown_of(
            id,
            "term",
            Some(&format!("{what} `{name}`")),
            terms.iter().map(|t| t.name.as_str()),
        ));
    }
    k
}

fn hedges(cx: &mut Cx, words: &[ast::Ident]) -> Option<Vec<Hedge>> {
    let mut out = Vec::new();
    let mut ok = true;
    for w in words {
        match Hedge::from_name(&w.name) {
            Some(Hedge::Any) => {
                cx.error(
                    Diagnostic::error(w.span, "`any` names no term", "a term follows it")
                        .with_note("write `x is any` (or `x is not any`), with no term after it"),
                );
                ok = false;
            }
            Some(h) => out.push(h),
            None => {
                cx.error(unknown(w, "hedge", Hedge::ALL.iter().map(|h| h.name())));
                ok = false;
            }
        }
    }
    ok.then_some(out)
}

fn proposition(cx: &mut Cx, c: &ast::Clause, engine: &Engine) -> Option<Proposition> {
    let Some(v) = engine.variable(&c.var.name) else {
        cx.error(unknown(&c.var, "variable", var_names(engine).into_iter()));
        return None;
    };
    let hs = hedges(cx, &c.hedges);
    let (_, terms) = terms_of(engine, v);
    let any = c.term.name == "any" && !terms.iter().any(|t| t.name == "any");
    let term = if any {
        None
    } else {
        Some(term_of(cx, engine, v, &c.term)?)
    };
    let mut hedges = hs?;
    if any {
        hedges.push(Hedge::Any);
    }
    Some(Proposition {
        variable: v,
        hedges,
        term,
        span: c.span,
    })
}

fn conclusion(cx: &mut Cx, c: &ast::Clause, engine: &Engine) -> Option<Conclusion> {
    let Some(o) = engine.output_index(&c.var.name) else {
        let mut d = unknown(
            &c.var,
            "output",
            engine.outputs.iter().map(|o| o.name.as_str()),
        );
        if engine.input_index(&c.var.name).is_some() {
            d = Diagnostic::error(
                c.var.span,
                format!("`{}` is an input, not an output", c.var.name),
                "an input",
            )
            .with_note("conclusions and the outputs of a table name outputs");
        }
        cx.error(d);
        return None;
    };
    let hs = hedges(cx, &c.hedges);
    let term = term_of(cx, engine, VarRef::Output(o), &c.term)?;
    Some(Conclusion {
        output: o,
        hedges: hs?,
        term,
        span: c.span,
    })
}

fn antecedent(cx: &mut Cx, c: &Condition, engine: &Engine) -> Option<Antecedent> {
    match c {
        Condition::Is(clause) => proposition(cx, clause, engine).map(Antecedent::Is),
        Condition::And(all) | Condition::Or(all) => {
            let parts: Vec<Option<Antecedent>> =
                all.iter().map(|c| antecedent(cx, c, engine)).collect();
            let mut parts = parts.into_iter().collect::<Option<Vec<_>>>()?.into_iter();
            let first = parts.next()?;
            let is_and = matches!(c, Condition::And(_));
            Some(parts.fold(first, |a, b| {
                if is_and {
                    Antecedent::And(Box::new(a), Box::new(b))
                } else {
                    Antecedent::Or(Box::new(a), Box::new(b))
                }
            }))
        }
    }
}

fn if_rule(cx: &mut Cx, r: &ast::IfRule, scope: &Scope<'_>, engine: &Engine) -> Option<Rule> {
    if r.conditions.len() > limits::MAX_EXPR_OPS {
        cx.error(
            Diagnostic::error(
                r.conditions[limits::MAX_EXPR_OPS].span,
                format!(
                    "this rule has {} conditions; the limit is {}",
                    r.conditions.len(),
                    limits::MAX_EXPR_OPS
                ),
                "one too many",
            )
            .with_note("split the rule, or raise fuzzy_dsl::limits::MAX_EXPR_OPS"),
        );
        return None;
    }
    if r.conclusions.len() > limits::MAX_OUTPUTS * 4 {
        cx.error(Diagnostic::error(
            r.conclusions[limits::MAX_OUTPUTS * 4].span,
            format!(
                "this rule has {} conclusions; the limit is {}",
                r.conclusions.len(),
                limits::MAX_OUTPUTS * 4
            ),
            "one too many",
        ));
        return None;
    }
    let a = antecedent(cx, &r.condition, engine);
    let cons: Vec<Option<Conclusion>> = r
        .conclusions
        .iter()
        .map(|c| conclusion(cx, c, engine))
        .collect();
    let weight = match &r.weight {
        None => Some(1.0),
        Some(w) => scope.eval(cx, w).filter(|v| {
            let ok = v.is_finite();
            if !ok {
                cx.error(Diagnostic::error(
                    w.span(),
                    "a weight must be a finite number",
                    "not finite",
                ));
            }
            ok
        }),
    };
    Some(Rule {
        antecedent: a?,
        consequent: cons.into_iter().collect::<Option<_>>()?,
        weight: weight?,
        span: r.span,
    })
}

fn table(cx: &mut Cx, t: &ast::Table, engine: &Engine, rules: &mut Vec<Rule>) {
    let mut outs = Vec::new();
    let mut seen = HashMap::new();
    let mut heads_ok = true;
    for o in &t.outputs {
        heads_ok &= cx.unique(&mut seen, "table output", o);
        match engine.output_index(&o.name) {
            Some(k) => outs.push(k),
            None => {
                cx.error(unknown(
                    o,
                    "output",
                    engine.outputs.iter().map(|o| o.name.as_str()),
                ));
                heads_ok = false;
            }
        }
    }
    let mut by = Vec::new();
    for id in &t.by {
        match engine.input_index(&id.name) {
            Some(k) if by.contains(&k) => {
                cx.error(Diagnostic::error(
                    id.span,
                    format!("the table is by `{}` twice", id.name),
                    "used twice",
                ));
                return;
            }
            Some(k) => by.push(k),
            None => {
                cx.error(unknown(
                    id,
                    "input",
                    engine.inputs.iter().map(|i| i.name.as_str()),
                ));
                return;
            }
        }
    }
    let cells = t.rows.len() * t.header.len().max(1);
    if cells > limits::MAX_TABLE_CELLS {
        cx.error(Diagnostic::error(
            t.span,
            format!(
                "the table has {cells} cells; the limit is {}",
                limits::MAX_TABLE_CELLS
            ),
            "this table",
        ));
        return;
    }
    let (row_input, col_input) = (by[0], by.get(1).copied());
    let mut columns: Vec<Option<usize>> = Vec::new();
    match col_input {
        Some(col) => {
            if t.header.is_empty() {
                cx.error(Diagnostic::error(
                    t.span,
                    format!(
                        "the table is by two inputs but has no header naming the terms of `{}`",
                        t.by[1].name
                    ),
                    "this table",
                ));
                return;
            }
            let mut seen = HashMap::new();
            for h in &t.header {
                let first = cx.unique(&mut seen, "column", h);
                let term = term_of(cx, engine, VarRef::Input(col), h);
                columns.push(if first { term } else { None });
            }
            missing(cx, engine, col, &t.header, t.header_span, "columns");
        }
        None => {
            if !t.header.is_empty() {
                cx.error(Diagnostic::error(
                    t.header_span,
                    "a table by one input has no header",
                    "unexpected header",
                ));
                return;
            }
            columns.push(None);
        }
    }
    let labels: Vec<ast::Ident> = t.rows.iter().map(|r| r.label.clone()).collect();
    let mut seen = HashMap::new();
    for row in &t.rows {
        if !cx.unique(&mut seen, "row", &row.label) {
            continue;
        }
        let row_term = term_of(cx, engine, VarRef::Input(row_input), &row.label);
        if row.cells.len() != columns.len() {
            let cells_span = row.cells.iter().fold(row.label.span, |s, c| s.to(c.span));
            cx.error(
                Diagnostic::error(
                    cells_span,
                    format!(
                        "row `{}` has {} cells; the table has {} columns",
                        row.label.name,
                        row.cells.len(),
                        columns.len()
                    ),
                    format!("expected {} cells", columns.len()),
                )
                .with_note("write `_` for a cell with no rule"),
            );
            continue;
        }
        for (cell, col_term) in row.cells.iter().zip(&columns) {
            if cell.parts.len() == 1 && cell.parts[0].name == "_" {
                continue;
            }
            if !heads_ok {
                continue;
            }
            let Some(consequent) = cell_terms(cx, engine, &outs, cell) else {
                continue;
            };
            let Some(rt) = row_term else { continue };
            let is = |v: usize, t: usize| {
                Antecedent::Is(Proposition {
                    variable: VarRef::Input(v),
                    hedges: Vec::new(),
                    term: Some(t),
                    span: cell.span,
                })
            };
            let antecedent = match (col_input, col_term) {
                (None, _) => is(row_input, rt),
                (Some(ci), Some(ct)) => {
                    Antecedent::And(Box::new(is(row_input, rt)), Box::new(is(ci, *ct)))
                }
                (Some(_), None) => continue,
            };
            rules.push(Rule {
                antecedent,
                consequent: consequent
                    .into_iter()
                    .map(|(o, s)| Conclusion {
                        output: o,
                        hedges: Vec::new(),
                        term: s,
                        span: cell.span,
                    })
                    .collect(),
                weight: 1.0,
                span: cell.span,
            });
        }
    }
    missing(cx, engine, row_input, &labels, t.span, "rows");
}

fn missing(
    cx: &mut Cx,
    engine: &Engine,
    input: usize,
    listed: &[ast::Ident],
    span: Span,
    what: &str,
) {
    let i = &engine.inputs[input];
    let absent: Vec<String> = i
        .terms
        .iter()
        .filter(|t| !listed.iter().any(|l| l.name == t.name))
        .map(|t| format!("`{}`", t.name))
        .collect();
    if !absent.is_empty() {
        cx.error(
            Diagnostic::error(
                span,
                format!(
                    "the table's {what} miss terms of `{}`: {}",
                    i.name,
                    absent.join(", ")
                ),
                format!("{what} must list every term of `{}`", i.name),
            )
            .with_note("write `_` in the cells of a row or column that has no rule"),
        );
    }
}

fn cell_terms(
    cx: &mut Cx,
    engine: &Engine,
    outs: &[usize],
    cell: &ast::Cell,
) -> Option<Vec<(usize, usize)>> {
    let k = outs.len();
    if cell.parts.len() > 1 || k == 1 {
        if cell.parts.len() != k {
            cx.error(Diagnostic::error(
                cell.span,
                format!(
                    "cell names {} terms; the table assigns {k} outputs",
                    cell.parts.len()
                ),
                format!("expected {k} terms"),
            ));
            return None;
        }
        let mut out = Vec::new();
        for (part, &o) in cell.parts.iter().zip(outs) {
            out.push((o, term_of(cx, engine, VarRef::Output(o), part)?));
        }
        return Some(out);
    }
    let id = &cell.parts[0];
    let terms: Vec<Vec<&str>> = outs
        .iter()
        .map(|&o| {
            engine.outputs[o]
                .terms
                .iter()
                .map(|t| t.name.as_str())
                .collect()
        })
        .collect();
    let mut parses = super::rules::split(&id.name, &terms);
    if parses.len() == 1 {
        return Some(
            parses
                .remove(0)
                .into_iter()
                .zip(outs)
                .map(|(t, &o)| (o, t))
                .collect(),
        );
    }
    cx.error(
        Diagnostic::error(
            id.span,
            if parses.is_empty() {
                format!("cell `{}` does not name one term of each output", id.name)
            } else {
                format!("cell `{}` can be read in more than one way", id.name)
            },
            "cannot be read as one term per output",
        )
        .with_note("separate the terms with `/`, e.g. `High/Low`"),
    );
    None
}

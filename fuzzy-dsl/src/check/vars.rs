//! Inputs, outputs and their terms.

use std::collections::HashMap;

use super::Cx;
use super::consts::Scope;
use crate::diag::{Diagnostic, Num, Span};
use crate::ir::{self, Carrier, Shape};
use crate::limits;
use crate::syntax::ast::{self, Item};

/// Checks every input and output. Each comes back even when broken (with
/// placeholders where a part was wrong) so that later stages can resolve
/// names without repeating errors; the IR is only built when there is none.
pub(crate) fn collect(
    cx: &mut Cx,
    def: &ast::ControllerDef,
    scope: &Scope<'_>,
) -> (Vec<Option<ir::Input>>, Vec<Option<ir::Output>>) {
    let mut names: HashMap<&str, Span> = HashMap::new();
    let mut inputs = Vec::new();
    let mut outputs = Vec::new();
    let declared_in: Vec<&ast::Ident> = def
        .items
        .iter()
        .filter_map(|i| match i {
            Item::Input(i) => Some(&i.name),
            _ => None,
        })
        .collect();
    let declared_out: Vec<&ast::Ident> = def
        .items
        .iter()
        .filter_map(|i| match i {
            Item::Output(o) => Some(&o.name),
            _ => None,
        })
        .collect();
    for (what, declared, max) in [
        ("inputs", &declared_in, limits::MAX_INPUTS),
        ("outputs", &declared_out, limits::MAX_OUTPUTS),
    ] {
        if declared.len() > max {
            cx.over_limit(Diagnostic::error(
                declared[max].span,
                format!("{} {what}; the limit is {max}", declared.len()),
                "one too many",
            ));
        }
    }
    if cx.over {
        return (inputs, outputs);
    }
    for item in &def.items {
        match item {
            Item::Input(i) => {
                cx.unique(&mut names, "variable", &i.name);
                inputs.push(Some(input(cx, i, scope)));
            }
            Item::Output(o) => {
                cx.unique(&mut names, "variable", &o.name);
                outputs.push(Some(output(cx, o, scope)));
            }
            _ => {}
        }
    }
    signals_complete(cx, def);
    if inputs.is_empty() {
        cx.error(Diagnostic::error(def.name.span, "the controller has no input", "this controller").with_note(
            "declare one: `input e: i16 mm in -1000.0 ..= 1000.0 { N = ramp(0.0, -150.0) ... }`",
        ));
    }
    if outputs.is_empty() {
        cx.error(
            Diagnostic::error(
                def.name.span,
                "the controller has no output",
                "this controller",
            )
            .with_note("declare one: `output v: i16 mm/s { L = 100.0 M = 200.0 H = 300.0 }`"),
        );
    }
    (inputs, outputs)
}

/// The signal an input names after `from`, if it is one of
/// [`ir::SIGNALS`]; a unit other than the signal's is warned about.
fn signal(cx: &mut Cx, id: &ast::Ident) -> Option<String> {
    if ir::SIGNALS.iter().any(|(s, _)| *s == id.name) {
        Some(id.name.clone())
    } else {
        cx.error(super::unknown(
            id,
            "signal",
            ir::SIGNALS.iter().map(|(s, _)| *s),
        ));
        None
    }
}

/// A controller that names one input's signal names every input's, each
/// signal once: the follower feeds all its inputs or none of them.
fn signals_complete(cx: &mut Cx, def: &ast::ControllerDef) {
    let ins: Vec<&ast::InputDef> = def
        .items
        .iter()
        .filter_map(|it| match it {
            Item::Input(i) => Some(i),
            _ => None,
        })
        .collect();
    let Some(named) = ins.iter().find_map(|i| i.signal.as_ref()) else {
        return;
    };
    let mut seen: HashMap<&str, Span> = HashMap::new();
    for i in &ins {
        match &i.signal {
            None => cx.error(
                Diagnostic::error(
                    i.name.span,
                    format!("input `{}` names no signal", i.name.name),
                    "no `from` here",
                )
                .with_label(named.span, "another input names its signal here")
                .with_note(format!(
                    "a controller that names one input's signal names them all: add `from` and \
                     one of {} after the range",
                    signal_list()
                )),
            ),
            Some(s) => {
                if let Some(first) = seen.get(s.name.as_str()) {
                    cx.error(
                        Diagnostic::error(
                            s.span,
                            format!("signal `{}` feeds two inputs", s.name),
                            "named again here",
                        )
                        .with_label(*first, "first named here")
                        .with_note("each signal feeds one input"),
                    );
                } else {
                    seen.insert(&s.name, s.span);
                }
                let want = ir::SIGNALS
                    .iter()
                    .find(|(n, _)| *n == s.name)
                    .map(|(_, u)| *u);
                if let (Some(want), Some(unit)) = (want, &i.unit)
                    && unit.text != want
                {
                    cx.warn(
                        Diagnostic::warning(
                            unit.span,
                            format!(
                                "signal `{}` is in {want}, the input in {}",
                                s.name, unit.text
                            ),
                            "this unit",
                        )
                        .with_label(s.span, format!("gives {want}"))
                        .with_note(format!("the follower feeds `{}` in {want}", s.name)),
                    );
                }
            }
        }
    }
}

fn signal_list() -> String {
    ir::SIGNALS
        .iter()
        .map(|(s, u)| format!("`{s}` ({u})"))
        .collect::<Vec<_>>()
        .join(", ")
}

pub(crate) fn carrier(cx: &mut Cx, id: &ast::Ident) -> Option<Carrier> {
    let c = Carrier::from_name(&id.name);
    if c.is_none() {
        cx.error(
            Diagnostic::error(id.span, format!("unknown carrier type `{}`", id.name), "not an integer carrier type")
                .with_note("the carrier is the integer type of the variable in MCU code: one of i8, i16, i32, u8, u16, u32"),
        );
    }
    c
}

fn range(cx: &mut Cx, r: &ast::Range, scope: &Scope<'_>) -> Option<(f64, f64)> {
    let lo = scope.eval(cx, &r.lo);
    let hi = scope.eval(cx, &r.hi);
    let (lo, hi) = (lo?, hi?);
    if lo >= hi {
        cx.error(
            Diagnostic::error(
                r.span,
                format!("empty range: {} ..= {}", Num(lo), Num(hi)),
                "the lower end is not below the upper end",
            )
            .with_note("write the range as `lo ..= hi` with lo < hi"),
        );
        return None;
    }
    Some((lo, hi))
}

fn check_fits(cx: &mut Cx, c: Carrier, carrier_span: Span, lo: f64, hi: f64, span: Span) {
    if lo.round() < c.min() as f64 || hi.round() > c.max() as f64 {
        let better = Carrier::ALL
            .into_iter()
            .find(|k| lo.round() >= k.min() as f64 && hi.round() <= k.max() as f64)
            .map(|k| format!("`{}` holds it", k.name()))
            .unwrap_or_else(|| "no carrier holds it: scale the unit".to_string());
        cx.error(
            Diagnostic::error(
                carrier_span,
                format!(
                    "carrier type `{}` is too small for {} ..= {}",
                    c.name(),
                    Num(lo),
                    Num(hi)
                ),
                format!("`{}` holds {} ..= {}", c.name(), c.min(), c.max()),
            )
            .with_label(span, "this needs a wider type")
            .with_note(better),
        );
    }
}

/// Why the float back end cannot print `v` as an `f32` constant: it
/// overflows, or it is not zero and rounds to zero.
pub(crate) fn not_f32(v: f64) -> Option<String> {
    let x = v as f32;
    if !x.is_finite() {
        let inf = if v > 0.0 { "inf" } else { "-inf" };
        Some(format!(
            "{} is not representable as f32 (it rounds to {inf})",
            Num(v)
        ))
    } else if v != 0.0 && x == 0.0 {
        Some(format!(
            "{} is not representable as f32 (it rounds to 0)",
            Num(v)
        ))
    } else {
        None
    }
}

/// Reports a value the float back end prints that `f32` cannot hold;
/// returns whether it can.
pub(crate) fn float_value(cx: &mut Cx, span: Span, v: f64, what: &str) -> bool {
    let Some(why) = not_f32(v) else {
        return true;
    };
    cx.error(
        Diagnostic::error(span, why, format!("{what} is printed in the f32 code"))
            .with_note("the rust-float back end evaluates in f32: keep every value within ±3.4e38 and nonzero ones above 1e-45 in magnitude, or change the unit"),
    );
    false
}

/// The range's ends as `f32`, which the float code clamps the input to.
fn float_range(cx: &mut Cx, r: &ast::Range, lo: f64, hi: f64) {
    let ok = float_value(cx, r.lo.span(), lo, "the range's lower end")
        & float_value(cx, r.hi.span(), hi, "the range's upper end");
    if ok && lo as f32 >= hi as f32 {
        cx.error(
            Diagnostic::error(
                r.span,
                format!(
                    "the range {} ..= {} is empty in f32: both ends round to {}",
                    Num(lo),
                    Num(hi),
                    lo as f32
                ),
                "too narrow for f32",
            )
            .with_note("the rust-float back end clamps the input to the range in f32: widen it, or change the unit"),
        );
    }
}

/// The slopes `1 / (b − a)` of a term's sides, which the float code
/// multiplies by: each must be an `f32`.
fn float_slopes(cx: &mut Cx, t: &ast::TermDef, s: &Shape) {
    let sides: Vec<(f64, f64)> = match *s {
        Shape::Triangle { a, b, c } => vec![(a, b), (b, c)],
        Shape::Trapezoid { a, b, c, d } => vec![(a, b), (c, d)],
        Shape::Ramp { from, to } => vec![(from.min(to), from.max(to))],
        Shape::Rectangle { .. } => vec![],
    };
    for (a, b) in sides {
        if a >= b {
            continue; // a step: no slope
        }
        let slope = 1.0 / (b - a);
        let Some(why) = not_f32(slope) else {
            continue;
        };
        cx.error(
            Diagnostic::error(
                t.span,
                format!(
                    "the slope of `{}` between {} and {} is 1 / {}: {why}",
                    t.name.name,
                    Num(a),
                    Num(b),
                    Num(b - a)
                ),
                "the float code multiplies by this slope",
            )
            .with_note(format!(
                "the rust-float back end evaluates in f32: make the side {}, or change the unit",
                if slope.abs() > 1.0 {
                    "wider"
                } else {
                    "narrower"
                }
            )),
        );
        return;
    }
}

/// The integers of the carrier in the declared range, which fixed-point
/// code takes: none is an error, one a warning (the input is a constant).
fn integers(cx: &mut Cx, i: &ast::InputDef, c: Carrier, lo: f64, hi: f64) {
    let first = (lo.ceil() as i64).max(c.min());
    let last = (hi.floor() as i64).min(c.max());
    let note = "fixed-point code carries an input as an integer in its unit: scale the unit (e.g. µm for mm) so that the range holds many integers";
    if first > last {
        cx.error(
            Diagnostic::error(
                i.range.span,
                format!(
                    "input `{}` has no `{}` value: no integer lies in {} ..= {}",
                    i.name.name,
                    c.name(),
                    Num(lo),
                    Num(hi)
                ),
                "no integer in this range",
            )
            .with_note(note),
        );
    } else if first == last {
        cx.warn(
            Diagnostic::warning(
                i.range.span,
                format!(
                    "input `{}` takes a single `{}` value, {first}, in {} ..= {}",
                    i.name.name,
                    c.name(),
                    Num(lo),
                    Num(hi)
                ),
                "one integer in this range",
            )
            .with_note(note),
        );
    }
}

fn input(cx: &mut Cx, i: &ast::InputDef, scope: &Scope<'_>) -> ir::Input {
    let errors_before = cx.diags.len();
    let carrier_id = i.carrier.as_ref().expect("classic: a carrier");
    let c = carrier(cx, carrier_id);
    let r = range(cx, &i.range, scope);
    if let (Some(c), Some((lo, hi))) = (c, r) {
        let errors = cx.diags.len();
        check_fits(cx, c, carrier_id.span, lo, hi, i.range.span);
        if cx.diags.len() == errors {
            integers(cx, i, c, lo, hi);
        }
        float_range(cx, &i.range, lo, hi);
    }
    if i.terms.is_empty() {
        cx.error(Diagnostic::error(
            i.name.span,
            format!("input `{}` has no terms", i.name.name),
            "declared here",
        ));
    }
    if i.terms.len() > limits::MAX_TERMS {
        cx.over_limit(Diagnostic::error(
            i.terms[limits::MAX_TERMS].span,
            format!(
                "input `{}` has {} terms; the limit is {}",
                i.name.name,
                i.terms.len(),
                limits::MAX_TERMS
            ),
            "one too many",
        ));
    }
    let mut seen = HashMap::new();
    let mut terms = Vec::new();
    for t in &i.terms {
        cx.unique(&mut seen, "term", &t.name);
        let shape = shape(cx, t, scope);
        if let Some(s) = &shape {
            float_slopes(cx, t, s);
        }
        let shape = shape.unwrap_or(Shape::Rectangle { a: 0.0, b: 0.0 });
        terms.push(ir::Term {
            name: t.name.name.clone(),
            shape,
            span: t.span,
        });
    }
    let (lo, hi) = r.unwrap_or((0.0, 1.0));
    let input = ir::Input {
        name: i.name.name.clone(),
        carrier: c.unwrap_or(Carrier::I32),
        unit: i.unit.as_ref().map(|u| u.text.clone()),
        lo,
        hi,
        signal: i.signal.as_ref().and_then(|s| signal(cx, s)),
        terms,
        span: i.span,
    };
    if cx.diags.len() == errors_before {
        coverage(cx, &input, i);
    }
    input
}

fn shape(cx: &mut Cx, t: &ast::TermDef, scope: &Scope<'_>) -> Option<Shape> {
    let call = t.call().expect("classic: an input term is a call");
    let shape_id = &call.name;
    let args = &call.args;
    let arity = match shape_id.name.as_str() {
        "tri" | "triangle" => 3,
        "trap" | "trapezoid" => 4,
        "ramp" | "rect" | "rectangle" => 2,
        other => {
            cx.error(
                Diagnostic::error(shape_id.span, format!("unknown shape `{other}`"), "not a shape").with_note(
                    "shapes: tri(a, b, c), trap(a, b, c, d), ramp(from, to) for shoulders, rect(a, b)",
                ),
            );
            return None;
        }
    };
    if args.len() != arity {
        cx.error(Diagnostic::error(
            t.span,
            format!(
                "`{}` takes {arity} arguments, not {}",
                shape_id.name,
                args.len()
            ),
            format!("expected {arity} arguments"),
        ));
        return None;
    }
    let vals: Vec<Option<f64>> = args.iter().map(|e| scope.eval(cx, e)).collect();
    let v: Vec<f64> = vals.into_iter().collect::<Option<_>>()?;
    let mut printable = true;
    for (e, &x) in args.iter().zip(&v) {
        printable &= float_value(cx, e.span(), x, "this breakpoint");
    }
    if !printable {
        return None;
    }
    let ordered = |cx: &mut Cx, strict_ends: bool| {
        for k in 1..v.len() {
            if v[k] < v[k - 1] {
                cx.error(
                    Diagnostic::error(
                        args[k].span(),
                        format!(
                            "breakpoints of `{}` are out of order: {} comes after {}",
                            t.name.name,
                            Num(v[k]),
                            Num(v[k - 1])
                        ),
                        format!("{} is below {}", Num(v[k]), Num(v[k - 1])),
                    )
                    .with_label(args[k - 1].span(), "the breakpoint before it")
                    .with_note(format!(
                        "`{}` takes its breakpoints in increasing order",
                        shape_id.name
                    )),
                );
                return false;
            }
        }
        if strict_ends && v[0] == v[v.len() - 1] {
            cx.error(Diagnostic::error(
                t.span,
                format!("term `{}` has zero width", t.name.name),
                "all breakpoints are equal",
            ));
            return false;
        }
        true
    };
    Some(match arity {
        3 => {
            ordered(cx, true).then_some(())?;
            Shape::Triangle {
                a: v[0],
                b: v[1],
                c: v[2],
            }
        }
        4 => {
            ordered(cx, true).then_some(())?;
            Shape::Trapezoid {
                a: v[0],
                b: v[1],
                c: v[2],
                d: v[3],
            }
        }
        _ if shape_id.name == "ramp" => {
            if v[0] == v[1] {
                cx.error(
                    Diagnostic::error(
                        t.span,
                        format!("ramp `{}` has zero width", t.name.name),
                        "from == to",
                    )
                    .with_note(
                        "a ramp goes from degree 0 at `from` to 1 at `to`; they must differ",
                    ),
                );
                return None;
            }
            Shape::Ramp {
                from: v[0],
                to: v[1],
            }
        }
        _ => {
            ordered(cx, true).then_some(())?;
            Shape::Rectangle { a: v[0], b: v[1] }
        }
    })
}

/// Warns about parts of the range where no term is above zero: there no rule
/// fires and the outputs fall back to their defaults.
fn coverage(cx: &mut Cx, input: &ir::Input, def: &ast::InputDef) {
    let max_degree = |x: f64| {
        input
            .terms
            .iter()
            .map(|t| t.shape.degree(x))
            .fold(0.0, f64::max)
    };
    let pts = input.breakpoints();
    // Between two breakpoints every degree is linear, so the maximum is zero
    // on the open interval exactly when it is zero at the midpoint.
    let mut gaps: Vec<(f64, f64)> = Vec::new();
    let mut add = |a: f64, b: f64| match gaps.last_mut() {
        Some(last) if last.1 == a => last.1 = b,
        _ => gaps.push((a, b)),
    };
    for (k, &p) in pts.iter().enumerate() {
        if max_degree(p) == 0.0 {
            add(p, p);
        }
        if let Some(&q) = pts.get(k + 1)
            && max_degree((p + q) / 2.0) == 0.0
        {
            add(p, q);
        }
    }
    for (a, b) in gaps {
        let (a, b) = (Num(a), Num(b));
        let (what, label) = if a == b {
            (
                format!("at {a}", a = a),
                format!("no term of `{}` is above zero at {a}", input.name),
            )
        } else {
            (
                format!("on {a} ..= {b}"),
                format!("no term of `{}` is above zero on {a} ..= {b}", input.name),
            )
        };
        cx.warn(
            Diagnostic::warning(
                def.range.span,
                format!("input `{}` has no term above zero {what}", input.name),
                label,
            )
            .with_note("no rule fires there, so every output falls back to its default"),
        );
    }
}

fn output(cx: &mut Cx, o: &ast::OutputDef, scope: &Scope<'_>) -> ir::Output {
    let carrier_id = o.carrier.as_ref().expect("classic: a carrier");
    let c = carrier(cx, carrier_id);
    let r = o.range.as_ref().and_then(|r| range(cx, r, scope));
    if let (Some(c), Some((lo, hi)), Some(rd)) = (c, r, o.range.as_ref()) {
        check_fits(cx, c, carrier_id.span, lo, hi, rd.span);
    }
    if o.terms.is_empty() {
        cx.error(Diagnostic::error(
            o.name.span,
            format!("output `{}` has no terms", o.name.name),
            "declared here",
        ));
    }
    if o.terms.len() > limits::MAX_TERMS {
        cx.over_limit(Diagnostic::error(
            o.terms[limits::MAX_TERMS].span,
            format!(
                "output `{}` has {} terms; the limit is {}",
                o.name.name,
                o.terms.len(),
                limits::MAX_TERMS
            ),
            "one too many",
        ));
    }
    let mut out = ir::Output {
        name: o.name.name.clone(),
        carrier: c.unwrap_or(Carrier::I32),
        unit: o.unit.as_ref().map(|u| u.text.clone()),
        range: r,
        terms: Vec::new(),
        default: 0.0,
        tolerance: 0.5,
        span: o.span,
    };
    let carrier_known = c.is_some();
    let mut seen = HashMap::new();
    for s in &o.terms {
        cx.unique(&mut seen, "term", &s.name);
        let ast::TermBody::Value(value) = &s.body else {
            unreachable!("classic: an output term is a value")
        };
        let v = scope
            .eval(cx, value)
            .filter(|&v| float_value(cx, value.span(), v, "this singleton"));
        if let (Some(v), true) = (v, carrier_known) {
            check_output_value(
                cx,
                &out,
                v,
                value.span(),
                &format!("singleton `{}`", s.name.name),
            );
        }
        out.terms.push(ir::Singleton {
            name: s.name.name.clone(),
            value: v.unwrap_or(0.0),
            span: s.span,
        });
    }
    out
}

/// Checks that a value of output `o` (a singleton, the default) lies in its
/// declared range and fits its carrier.
pub(crate) fn check_output_value(cx: &mut Cx, o: &ir::Output, v: f64, span: Span, what: &str) {
    if let Some((lo, hi)) = o.range
        && (v < lo || v > hi)
    {
        cx.error(Diagnostic::error(
            span,
            format!(
                "{what} = {} is outside the range of `{}` ({} ..= {})",
                Num(v),
                o.name,
                Num(lo),
                Num(hi)
            ),
            "outside the output's range",
        ));
        return;
    }
    let c = o.carrier;
    if v.round() < c.min() as f64 || v.round() > c.max() as f64 {
        cx.error(Diagnostic::error(
            span,
            format!(
                "{what} = {} does not fit `{}`'s carrier type `{}`",
                Num(v),
                o.name,
                c.name()
            ),
            format!("`{}` holds {} ..= {}", c.name(), c.min(), c.max()),
        ));
    }
}

//! Which files are in the fixed-point class the original checker builds an
//! [`ir::Controller`](crate::ir::Controller) for: every variable with a
//! carrier, piecewise-linear input terms, singleton outputs, one block of
//! rules joined by `and` alone, no hedge, no weight, no setting beyond `and`
//! and `strategy`. Such a file goes through that checker unchanged (same
//! controller, same diagnostics); any other goes through [`super::engine`].
//!
//! The test is on the syntax alone, so a misspelt shape or setting stays in
//! the class and gets the class's diagnostic.

use std::collections::HashSet;

use crate::engine::Unsupported;
use crate::syntax::ast::{self, Expr, Item, TermBody};

/// The term functions beyond the fixed-point class's four shapes.
pub(crate) const ENGINE_TERMS: &[&str] = &[
    "discrete",
    "gaussian",
    "gaussian_product",
    "bell",
    "pi_shape",
    "s_shape",
    "z_shape",
    "sigmoid",
    "sigmoid_difference",
    "sigmoid_product",
    "cosine",
    "concave",
    "spike",
    "binary",
    "constant",
    "linear",
];

/// Whether `c` is a term of the engine model beyond the four shapes,
/// with as many arguments as it takes: one with the wrong number stays in
/// the class, whose check calls it an unknown shape.
fn engine_term(c: &ast::Call) -> bool {
    let name = c.name.name.as_str();
    if !ENGINE_TERMS.contains(&name) {
        return false;
    }
    let n = c.args.len();
    match super::engine::TERMS.iter().find(|t| t.0 == name) {
        Some((_, Some(a), _)) => *a == n,
        _ if name == "discrete" => n >= 2 && n.is_multiple_of(2),
        _ => true,
    }
}

/// The settings beyond `and` and `strategy`.
pub(crate) const ENGINE_SETTINGS: &[&str] = &[
    "or",
    "implication",
    "activation",
    "enabled",
    "description",
    "defuzzifier",
    "aggregation",
    "lock_range",
    "lock_previous",
];

/// The first feature of `def` outside the fixed-point class, if any.
pub(crate) fn outside(def: &ast::ControllerDef) -> Option<Unsupported> {
    let consts: HashSet<&str> = def
        .items
        .iter()
        .filter_map(|i| match i {
            Item::Const { name, .. } => Some(name.name.as_str()),
            _ => None,
        })
        .collect();
    let no = |feature: &str, span| {
        Some(Unsupported {
            feature: feature.to_string(),
            span,
        })
    };
    fn special<'a>(e: &'a Expr, consts: &HashSet<&str>) -> Option<&'a ast::Ident> {
        special_name(e, consts)
    }
    for item in &def.items {
        match item {
            Item::Input(i) => {
                if i.carrier.is_none() {
                    return no("an input without a carrier type (float only)", i.name.span);
                }
                for e in [&i.range.lo, &i.range.hi] {
                    if let Some(s) = special(e, &consts) {
                        return no(&format!("`{}` in a range", s.name), s.span);
                    }
                }
                if let Some(c) = &i.codes {
                    return no("integer codes `as lo ..= hi`", c.span);
                }
                for t in &i.terms {
                    if let Some(h) = &t.height {
                        return no("a term with a height", h.span());
                    }
                    match &t.body {
                        TermBody::Call(c) => {
                            if engine_term(c) {
                                return no(&format!("a `{}` term", c.name.name), c.name.span);
                            }
                            if let Some(s) = c.args.iter().find_map(|e| special(e, &consts)) {
                                return no(&format!("`{}` in a term", s.name), s.span);
                            }
                        }
                        TermBody::Formula { span, .. } => {
                            return no("a `function` term", *span);
                        }
                        TermBody::Value(e) => return no("a constant input term", e.span()),
                    }
                }
            }
            Item::Output(o) => {
                if o.carrier.is_none() {
                    return no("an output without a carrier type (float only)", o.name.span);
                }
                if let Some(r) = &o.range {
                    for e in [&r.lo, &r.hi] {
                        if let Some(s) = special(e, &consts) {
                            return no(&format!("`{}` in a range", s.name), s.span);
                        }
                    }
                }
                if let Some(c) = &o.codes {
                    return no("integer codes `as lo ..= hi`", c.span);
                }
                for t in &o.terms {
                    if let Some(h) = &t.height {
                        return no("a term with a height", h.span());
                    }
                    match &t.body {
                        TermBody::Value(e) => {
                            if let Some(s) = special(e, &consts) {
                                return no(&format!("`{}` in a term", s.name), s.span);
                            }
                        }
                        TermBody::Call(c) => {
                            return no(
                                &format!("an output term `{}(...)` (not a singleton)", c.name.name),
                                c.name.span,
                            );
                        }
                        TermBody::Formula { span, .. } => {
                            return no("a `function` term", *span);
                        }
                    }
                }
            }
            Item::Default { values, .. } => {
                if let Some(s) = values.iter().find_map(|e| special(e, &consts)) {
                    return no(&format!("a `{}` default", s.name), s.span);
                }
            }
            Item::Setting {
                key, target, value, ..
            } => {
                if ENGINE_SETTINGS.contains(&key.name.as_str()) {
                    return no(&format!("the setting `{}`", key.name), key.span);
                }
                if let Some(t) = target {
                    return no("a setting of one variable", t.span);
                }
                match value.name() {
                    None => return no("a setting whose value is not a name", value.span()),
                    Some(v)
                        if key.name == "and"
                            && (v.name == "none" || crate::check::tnorm(&v.name).is_some()) =>
                    {
                        if !matches!(
                            v.name.as_str(),
                            "min" | "minimum" | "product" | "prod" | "algebraic_product"
                        ) {
                            return no(&format!("the conjunction `{}`", v.name), v.span);
                        }
                    }
                    Some(_) => {}
                }
            }
            Item::Rule(r) => {
                if r.condition.has_or() {
                    return no("a rule with `or`", r.span);
                }
                if let Some(w) = &r.weight {
                    return no("a rule weight", w.span());
                }
                if let Some(c) = r
                    .conditions
                    .iter()
                    .chain(&r.conclusions)
                    .find(|c| !c.hedges.is_empty())
                {
                    return no("a hedge", c.hedges[0].span);
                }
                if let Some(c) = r.conditions.iter().find(|c| c.term.name == "any") {
                    return no("the hedge `any`", c.term.span);
                }
            }
            Item::Block(b) => return no("a rule block", b.span),
            Item::Const { .. } | Item::Tolerance { .. } | Item::Table(_) => {}
        }
    }
    None
}

/// The first `inf` or `nan` in `e` that no constant defines.
fn special_name<'a>(e: &'a Expr, consts: &HashSet<&str>) -> Option<&'a ast::Ident> {
    match e {
        Expr::Number { .. } => None,
        Expr::Name(id) => (matches!(id.name.as_str(), "inf" | "nan")
            && !consts.contains(id.name.as_str()))
        .then_some(id),
        Expr::Neg { operand, .. } => special_name(operand, consts),
        Expr::Binary { lhs, rhs, .. } => {
            special_name(lhs, consts).or_else(|| special_name(rhs, consts))
        }
    }
}

//! Constants and arithmetic: every number is finite, every name defined
//! before use.

use std::collections::HashMap;

use super::{Cx, unknown};
use crate::diag::{Diagnostic, Num, Span};
use crate::limits;
use crate::syntax::ast::{self, BinOp, Expr, Item};

/// The constants in scope, by name: value and where defined.
pub(crate) struct Scope<'a> {
    pub(crate) consts: &'a HashMap<String, (f64, Span)>,
}

/// Evaluates the `const` items in order. A constant may use the ones above it.
/// More than [`limits::MAX_CONSTS`] is an error that stops the check after
/// this stage ([`Cx::over_limit`]).
pub(crate) fn collect(cx: &mut Cx, def: &ast::ControllerDef) -> HashMap<String, (f64, Span)> {
    let mut consts: HashMap<String, (f64, Span)> = HashMap::new();
    let mut broken: HashMap<String, Span> = HashMap::new();
    let items: Vec<(&ast::Ident, &Expr, Option<&ast::Range>)> = def
        .items
        .iter()
        .filter_map(|i| match i {
            Item::Const {
                name, value, tune, ..
            } => Some((name, value, tune.as_ref())),
            _ => None,
        })
        .collect();
    if items.len() > limits::MAX_CONSTS {
        cx.over_limit(Diagnostic::error(
            items[limits::MAX_CONSTS].0.span,
            format!(
                "{} constants; the limit is {}",
                items.len(),
                limits::MAX_CONSTS
            ),
            "the first constant over the limit",
        ));
        return consts;
    }
    // Where each name is defined, for "used before it is defined".
    let mut defined: HashMap<&str, Vec<Span>> = HashMap::new();
    for (name, _, _) in &items {
        defined
            .entry(name.name.as_str())
            .or_default()
            .push(name.span);
    }
    for (name, value, tune) in items {
        if let Some((_, first)) = consts.get(&name.name) {
            cx.error(
                Diagnostic::error(
                    name.span,
                    format!("constant `{}` is defined twice", name.name),
                    "defined again here",
                )
                .with_label(*first, "first defined here"),
            );
            continue;
        }
        let later = Later {
            defined: Some(&defined),
            after: name.span.start,
        };
        let scope = Scope { consts: &consts };
        let mut v = scope.eval_with(cx, value, &broken, &later);
        if let (Some(r), Some(x)) = (tune, v) {
            let lo = scope.eval_with(cx, &r.lo, &broken, &later);
            let hi = scope.eval_with(cx, &r.hi, &broken, &later);
            if let (Some(lo), Some(hi)) = (lo, hi) {
                if lo >= hi {
                    cx.error(Diagnostic::error(
                        r.span,
                        format!("the tuning range of `{}` is empty", name.name),
                        format!("{} ..= {}: expected lo < hi", Num(lo), Num(hi)),
                    ));
                    v = None;
                } else if !(lo..=hi).contains(&x) {
                    cx.error(
                        Diagnostic::error(
                            value.span(),
                            format!(
                                "`{}` = {} is outside its tuning range {} ..= {}",
                                name.name,
                                Num(x),
                                Num(lo),
                                Num(hi)
                            ),
                            "this value",
                        )
                        .with_label(r.span, "the range"),
                    );
                    v = None;
                }
            } else {
                v = None;
            }
        }
        match v {
            Some(v) => {
                consts.insert(name.name.clone(), (v, name.span));
            }
            None => {
                broken.insert(name.name.clone(), name.span);
            }
        }
    }
    consts
}

/// The constants defined after the one being evaluated.
struct Later<'a> {
    defined: Option<&'a HashMap<&'a str, Vec<Span>>>,
    after: usize,
}

impl Later<'_> {
    const NONE: Later<'static> = Later {
        defined: None,
        after: usize::MAX,
    };

    /// Where `name` is defined after the current constant, if it is.
    fn find(&self, name: &str) -> Option<Span> {
        self.defined?
            .get(name)?
            .iter()
            .copied()
            .find(|s| s.start > self.after)
    }
}

impl Scope<'_> {
    /// Evaluates `e`, reporting what is wrong with it; `None` if anything is.
    pub(crate) fn eval(&self, cx: &mut Cx, e: &Expr) -> Option<f64> {
        self.eval_with(cx, e, &HashMap::new(), &Later::NONE)
    }

    fn eval_with(
        &self,
        cx: &mut Cx,
        e: &Expr,
        broken: &HashMap<String, Span>,
        later: &Later<'_>,
    ) -> Option<f64> {
        let v = match e {
            Expr::Number { text, span } => {
                let clean: String = text.chars().filter(|&c| c != '_').collect();
                match clean.parse::<f64>() {
                    Ok(v) if v.is_finite() => v,
                    _ => {
                        cx.error(Diagnostic::error(
                            *span,
                            format!("number `{text}` overflows"),
                            "too large for a 64-bit float",
                        ));
                        return None;
                    }
                }
            }
            Expr::Name(id) => {
                if let Some((v, _)) = self.consts.get(&id.name) {
                    *v
                } else if broken.contains_key(&id.name) {
                    return None; // already reported where it was defined
                } else if let Some(at) = later.find(&id.name) {
                    cx.error(
                        Diagnostic::error(
                            id.span,
                            format!("constant `{}` is used before it is defined", id.name),
                            "used here",
                        )
                        .with_label(at, "defined later here"),
                    );
                    return None;
                } else {
                    cx.error(unknown(
                        id,
                        "constant",
                        self.consts.keys().map(String::as_str),
                    ));
                    return None;
                }
            }
            Expr::Neg { operand, .. } => -self.eval_with(cx, operand, broken, later)?,
            Expr::Binary { op, lhs, rhs, span } => {
                let a = self.eval_with(cx, lhs, broken, later);
                let b = self.eval_with(cx, rhs, broken, later);
                let (a, b) = (a?, b?);
                if *op == BinOp::Div && b == 0.0 {
                    cx.error(Diagnostic::error(
                        rhs.span(),
                        "division by zero",
                        "this is zero",
                    ));
                    return None;
                }
                let v = match op {
                    BinOp::Add => a + b,
                    BinOp::Sub => a - b,
                    BinOp::Mul => a * b,
                    BinOp::Div => a / b,
                };
                if !v.is_finite() {
                    cx.error(Diagnostic::error(
                        *span,
                        "arithmetic overflows",
                        "the result is too large for a 64-bit float",
                    ));
                    return None;
                }
                v
            }
        };
        Some(v)
    }
}

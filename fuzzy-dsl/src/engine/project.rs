//! The class of engines the fixed-point back ends compile, and the two
//! conversions between it and the engine model.

use crate::Span;

/// A feature of an engine outside the class a conversion accepts.
#[derive(Debug, Clone, PartialEq)]
pub struct Unsupported {
    /// What the feature is, e.g. "a Gaussian term".
    pub feature: String,
    /// Where it was written.
    pub span: Span,
}

use crate::engine::{
    Activation, Antecedent, Conclusion, Defuzzifier, Engine, InputVariable, OutputVariable,
    Proposition, Rule, RuleBlock, TNorm, Term, TermKind, VarRef, WeightedKind,
};
use crate::ir::{And, Carrier, Controller, Shape};

impl Engine {
    /// The engine of a fixed-point controller: inputs locked to their
    /// ranges, singleton outputs read by a weighted average, one rule block
    /// whose conjunction is the controller's AND.
    ///
    /// fuzzylite fires a rule only when its degree exceeds 10⁻⁶; the
    /// controller's own interpreter ([`Controller::eval`]) counts every
    /// degree above 0, so the two differ where every firing rule is that
    /// weak.
    pub fn from_controller(c: &Controller) -> Engine {
        let inputs = c
            .inputs
            .iter()
            .map(|i| InputVariable {
                name: i.name.clone(),
                description: String::new(),
                enabled: true,
                range: (i.lo, i.hi),
                lock_range: true,
                terms: i
                    .terms
                    .iter()
                    .map(|t| Term {
                        name: t.name.clone(),
                        kind: shape_kind(t.shape),
                        height: 1.0,
                        span: t.span,
                    })
                    .collect(),
                carrier: Some(i.carrier),
                codes: None,
                unit: i.unit.clone(),
                span: i.span,
            })
            .collect();
        let outputs = c
            .outputs
            .iter()
            .map(|o| OutputVariable {
                name: o.name.clone(),
                description: String::new(),
                enabled: true,
                range: o.range.unwrap_or_else(|| singleton_hull(o)),
                lock_range: false,
                aggregation: None,
                defuzzifier: Some(Defuzzifier::WeightedAverage {
                    kind: WeightedKind::TakagiSugeno,
                }),
                default: o.default,
                lock_previous: false,
                terms: o
                    .terms
                    .iter()
                    .map(|s| Term {
                        name: s.name.clone(),
                        kind: TermKind::Constant { value: s.value },
                        height: 1.0,
                        span: s.span,
                    })
                    .collect(),
                carrier: Some(o.carrier),
                codes: None,
                unit: o.unit.clone(),
                tolerance: Some(o.tolerance),
                span: o.span,
            })
            .collect();
        let rules = c
            .rules
            .iter()
            .map(|r| {
                let mut props = r.antecedent.iter().map(|&(i, t)| {
                    Antecedent::Is(Proposition {
                        variable: VarRef::Input(i),
                        hedges: Vec::new(),
                        term: Some(t),
                        span: r.span,
                    })
                });
                let first = props.next().expect("a checked rule has a condition");
                let antecedent =
                    props.fold(first, |a, b| Antecedent::And(Box::new(a), Box::new(b)));
                Rule {
                    antecedent,
                    consequent: r
                        .consequent
                        .iter()
                        .map(|&(o, s)| Conclusion {
                            output: o,
                            hedges: Vec::new(),
                            term: s,
                            span: r.span,
                        })
                        .collect(),
                    weight: 1.0,
                    span: r.span,
                }
            })
            .collect();
        Engine {
            name: c.name.clone(),
            description: String::new(),
            inputs,
            outputs,
            blocks: vec![RuleBlock {
                name: String::new(),
                description: String::new(),
                enabled: true,
                conjunction: Some(match c.and {
                    And::Min => TNorm::Minimum,
                    And::Product => TNorm::AlgebraicProduct,
                }),
                disjunction: None,
                implication: None,
                activation: Activation::General,
                rules,
                span: Span::default(),
            }],
            strategy: c.strategy,
        }
    }
}

fn shape_kind(s: Shape) -> TermKind {
    match s {
        Shape::Triangle { a, b, c } => TermKind::Triangle { a, b, c },
        Shape::Trapezoid { a, b, c, d } => TermKind::Trapezoid { a, b, c, d },
        Shape::Ramp { from, to } => TermKind::Ramp {
            start: from,
            end: to,
        },
        Shape::Rectangle { a, b } => TermKind::Rectangle { start: a, end: b },
    }
}

/// The smallest range holding every singleton and the default.
fn singleton_hull(o: &crate::ir::Output) -> (f64, f64) {
    o.terms
        .iter()
        .map(|s| s.value)
        .chain([o.default])
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        })
}

impl Engine {
    /// The first feature outside the fixed-point back ends' class, if any:
    /// inputs with piecewise-linear terms of height 1 (triangle,
    /// trapezoid, rectangle, ramp), locked to a finite range or flat beyond
    /// it; outputs of constant terms read by a weighted average with a
    /// number for default, no lock-previous; rules that are conjunctions
    /// (minimum or algebraic product) of propositions on inputs, without
    /// hedges or weights, concluding at most once on each output; every
    /// variable and block enabled.
    pub fn unsupported(&self) -> Option<Unsupported> {
        let at = |feature: String, span: Span| Some(Unsupported { feature, span });
        for i in &self.inputs {
            let what = format!("input `{}`", i.name);
            if i.codes.is_some() {
                return at(format!("{what} has integer codes (`as`)"), i.span);
            }
            if !i.enabled {
                return at(format!("{what} is disabled"), i.span);
            }
            if !(i.range.0.is_finite() && i.range.1.is_finite()) {
                return at(format!("{what} has an infinite range"), i.span);
            }
            for t in &i.terms {
                if as_shape(&t.kind).is_none() {
                    return at(
                        format!(
                            "term `{}` of {what} is a {} (fixed point takes triangle, trapezoid, rectangle and ramp)",
                            t.name,
                            t.kind.name()
                        ),
                        t.span,
                    );
                }
                if t.height != 1.0 {
                    return at(
                        format!("term `{}` of {what} has a height other than 1", t.name),
                        t.span,
                    );
                }
            }
            if !i.lock_range {
                let outside = i.terms.iter().filter_map(|t| as_shape(&t.kind)).any(|s| {
                    s.breakpoints()
                        .iter()
                        .any(|&b| b < i.range.0 || b > i.range.1)
                });
                if outside {
                    return at(
                        format!(
                            "{what} is not locked to its range and a term changes beyond it (fixed point clamps inputs to their range)"
                        ),
                        i.span,
                    );
                }
            }
        }
        for o in &self.outputs {
            let what = format!("output `{}`", o.name);
            if o.codes.is_some() {
                return at(format!("{what} has integer codes (`as`)"), o.span);
            }
            if !o.enabled {
                return at(format!("{what} is disabled"), o.span);
            }
            for t in &o.terms {
                if !matches!(t.kind, TermKind::Constant { .. }) {
                    return at(
                        format!(
                            "term `{}` of {what} is a {} (fixed point takes constant terms)",
                            t.name,
                            t.kind.name()
                        ),
                        t.span,
                    );
                }
            }
            match o.defuzzifier {
                Some(Defuzzifier::WeightedAverage {
                    kind: WeightedKind::TakagiSugeno | WeightedKind::Automatic,
                }) => {}
                Some(d) => {
                    return at(
                        format!(
                            "{what} is defuzzified by {} (fixed point takes WeightedAverage)",
                            d.name()
                        ),
                        o.span,
                    );
                }
                None => return at(format!("{what} has no defuzzifier"), o.span),
            }
            if !o.default.is_finite() {
                return at(
                    format!(
                        "{what} has default {} (fixed point needs a number)",
                        crate::Num(o.default)
                    ),
                    o.span,
                );
            }
            if o.lock_previous {
                return at(format!("{what} locks its previous value"), o.span);
            }
            if o.lock_range {
                let (lo, hi) = o.range;
                let leaves = o.terms.iter().any(|t| match t.kind {
                    TermKind::Constant { value } => !(lo..=hi).contains(&value),
                    _ => false,
                });
                if leaves || !(lo..=hi).contains(&o.default) {
                    return at(
                        format!("{what} is locked to a range its terms or default leave"),
                        o.span,
                    );
                }
            }
        }
        let mut and = None;
        for b in &self.blocks {
            let what = if b.name.is_empty() {
                "a rule block".to_string()
            } else {
                format!("rule block `{}`", b.name)
            };
            if !b.enabled {
                return at(format!("{what} is disabled"), b.span);
            }
            for r in &b.rules {
                if r.weight != 1.0 {
                    return at(
                        format!(
                            "a rule has weight {} (fixed point takes weight 1)",
                            crate::Num(r.weight)
                        ),
                        r.span,
                    );
                }
                let mut uses_and = false;
                if let Some(u) = conjunctive(&r.antecedent, &mut uses_and) {
                    return Some(u);
                }
                if uses_and {
                    match b.conjunction {
                        Some(TNorm::Minimum | TNorm::AlgebraicProduct) => {}
                        Some(t) => {
                            return at(
                                format!(
                                    "{what} has conjunction {} (fixed point takes Minimum and AlgebraicProduct)",
                                    t.name()
                                ),
                                b.span,
                            );
                        }
                        None => {
                            return at(format!("{what} uses `and` but has no conjunction"), r.span);
                        }
                    }
                    if and.is_some_and(|a| Some(a) != b.conjunction) {
                        return at(
                            format!("{what}'s conjunction differs from an earlier block's"),
                            b.span,
                        );
                    }
                    and = b.conjunction;
                }
                for (k, c) in r.consequent.iter().enumerate() {
                    if !c.hedges.is_empty() {
                        return at("a hedge in a conclusion".into(), c.span);
                    }
                    if r.consequent[..k].iter().any(|p| p.output == c.output) {
                        return at(
                            format!(
                                "a rule concludes twice on output `{}`",
                                self.outputs[c.output].name
                            ),
                            c.span,
                        );
                    }
                }
            }
        }
        None
    }
}

/// The first feature of `a` that is not a conjunction of plain
/// propositions on inputs; sets `uses_and` where there is an `and`.
fn conjunctive(a: &Antecedent, uses_and: &mut bool) -> Option<Unsupported> {
    match a {
        Antecedent::Is(p) => {
            let feature = if let Some(h) = p.hedges.first() {
                format!("the hedge `{}`", h.name())
            } else if matches!(p.variable, VarRef::Output(_)) {
                "a condition on an output".to_string()
            } else {
                return None;
            };
            Some(Unsupported {
                feature,
                span: p.span,
            })
        }
        Antecedent::And(l, r) => {
            *uses_and = true;
            conjunctive(l, uses_and).or_else(|| conjunctive(r, uses_and))
        }
        Antecedent::Or(l, _) => Some(Unsupported {
            feature: "`or`".into(),
            span: span_of(l),
        }),
    }
}

fn span_of(a: &Antecedent) -> Span {
    match a {
        Antecedent::Is(p) => p.span,
        Antecedent::And(l, _) | Antecedent::Or(l, _) => span_of(l),
    }
}

/// The fixed-point shape of a piecewise-linear term.
fn as_shape(k: &TermKind) -> Option<Shape> {
    Some(match *k {
        TermKind::Triangle { a, b, c } => Shape::Triangle { a, b, c },
        TermKind::Trapezoid { a, b, c, d } => Shape::Trapezoid { a, b, c, d },
        TermKind::Rectangle { start, end } => Shape::Rectangle { a: start, b: end },
        TermKind::Ramp { start, end } => Shape::Ramp {
            from: start,
            to: end,
        },
        _ => return None,
    })
}

impl Engine {
    /// The fixed-point controller of this engine, or the first feature
    /// outside the fixed-point back ends' class ([`Engine::unsupported`]).
    ///
    /// The controller is the one the `.fz` checker builds from the
    /// engine's `.fz` text ([`crate::syntax::write`]), so every check of
    /// the language holds for it. A variable without an integer type takes
    /// the narrowest that holds its range (for an output, the range of its
    /// values and default).
    pub fn to_controller(&self) -> Result<Controller, Unsupported> {
        if let Some(u) = self.unsupported() {
            return Err(u);
        }
        let mut e = self.clone();
        for i in &mut e.inputs {
            i.carrier = i.carrier.or_else(|| narrowest(i.range));
        }
        for o in &mut e.outputs {
            if o.carrier.is_none() {
                let values = o.terms.iter().filter_map(|t| match t.kind {
                    TermKind::Constant { value } => Some(value),
                    _ => None,
                });
                let hull = values
                    .chain([o.default, o.range.0, o.range.1])
                    .filter(|v| v.is_finite())
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                        (lo.min(v), hi.max(v))
                    });
                o.carrier = narrowest(hull);
            }
        }
        fixed_point_form(&mut e);
        let text = crate::syntax::write(&e).map_err(|w| Unsupported {
            feature: format!("its `.fz` form cannot be written: {}", w.message),
            span: Span::default(),
        })?;
        // `check`, not `compile`: no projection again.
        let checked = match crate::syntax::parse(&text) {
            Ok(ast) => crate::check(&ast),
            Err(diagnostics) => crate::Checked {
                engine: None,
                controller: None,
                unsupported: None,
                diagnostics,
            },
        };
        checked.controller.ok_or_else(|| Unsupported {
            feature: checked
                .diagnostics
                .iter()
                .find(|d| d.is_error())
                .map_or_else(
                    || "an engine the `.fz` checker refuses".to_string(),
                    |d| format!("its `.fz` form is refused: {}", d.message),
                ),
            span: Span::default(),
        })
    }
}

/// The engine in the form the `.fz` fixed-point class writes, with the same
/// values wherever [`Engine::unsupported`] accepts it: inputs locked (a term
/// of an unlocked input is flat beyond the range), outputs unlocked (a
/// weighted average of constants in the range stays in it), a weighted
/// average (Automatic is Takagi–Sugeno on constants), no norm the rules do
/// not use, no description, every block's rules in one block.
fn fixed_point_form(e: &mut Engine) {
    fn uses_and(a: &Antecedent) -> bool {
        matches!(a, Antecedent::And(..))
    }
    e.description.clear();
    for i in &mut e.inputs {
        i.lock_range = true;
        i.description.clear();
    }
    for o in &mut e.outputs {
        o.lock_range = false;
        o.aggregation = None;
        o.defuzzifier = Some(Defuzzifier::WeightedAverage {
            kind: WeightedKind::TakagiSugeno,
        });
        o.description.clear();
    }
    let conjunction = e
        .blocks
        .iter()
        .find(|b| b.rules.iter().any(|r| uses_and(&r.antecedent)))
        .and_then(|b| b.conjunction)
        .unwrap_or(TNorm::Minimum);
    let rules = e.blocks.iter().flat_map(|b| b.rules.clone()).collect();
    e.blocks = vec![RuleBlock {
        name: String::new(),
        description: String::new(),
        enabled: true,
        conjunction: Some(conjunction),
        disjunction: None,
        implication: None,
        activation: Activation::General,
        rules,
        span: Span::default(),
    }];
}

/// The narrowest integer type holding `lo..=hi` (rounded out).
fn narrowest((lo, hi): (f64, f64)) -> Option<Carrier> {
    Carrier::ALL
        .into_iter()
        .find(|c| c.min() as f64 <= lo.floor() && hi.ceil() <= c.max() as f64)
}

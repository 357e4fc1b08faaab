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
use crate::ir::{And, Controller, Shape};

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
    /// The fixed-point controller of this engine, or the first feature
    /// outside the fixed-point back ends' class.
    pub fn to_controller(&self) -> Result<Controller, Unsupported> {
        Err(Unsupported {
            feature: "an engine read from FLL or FIS (not yet projected)".into(),
            span: Span::default(),
        })
    }
}

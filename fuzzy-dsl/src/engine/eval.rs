//! The reference interpreter of the engine model: fuzzylite 6's
//! `Engine::process`.
//!
//! One evaluation clears every output's fuzzy set, activates each enabled
//! rule block in order (a rule fires when its degree exceeds fuzzylite's
//! tolerance 10⁻⁶), then defuzzifies each enabled output in order. A
//! `Function` term reads the outputs as they stand at that moment: those
//! already defuzzified in this evaluation, the previous values of the rest.

use crate::engine::norms::{bound, is_eq, is_gt, is_le, is_lt};
use crate::engine::terms::Values;
use crate::engine::{
    Antecedent, Defuzzifier, Engine, Function, Hedge, OutputVariable, SNorm, TNorm, VarRef,
    WeightedKind,
};

/// What an engine remembers between evaluations: each output's value (read
/// by `Function` terms and kept by a disabled output) and its last finite
/// value (for `lock-previous`).
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Each output's value after the last evaluation (NaN before the first).
    pub values: Vec<f64>,
    /// Each output's last finite value before the last evaluation, as
    /// fuzzylite's `previousValue` (NaN while there is none).
    pub previous: Vec<f64>,
}

/// One activated term of an output's fuzzy set (fuzzylite's `Activated`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Activated {
    /// The term's index in its output.
    pub term: usize,
    /// The degree it was activated with (after the conclusion's hedges).
    pub degree: f64,
    /// The implication that cuts the term by the degree.
    pub implication: Option<TNorm>,
}

/// What one evaluation computed, for explaining it.
#[derive(Debug, Clone, PartialEq)]
pub struct Explanation {
    /// Each input's value as used (clamped when its range is locked).
    pub inputs: Vec<f64>,
    /// Each rule's activation degree (weight included), by block then rule;
    /// a disabled block's rules are NaN.
    pub degrees: Vec<Vec<f64>>,
    /// Each output's fuzzy set: its activated terms, in order.
    pub fuzzy: Vec<Vec<Activated>>,
    /// Each output's value.
    pub outputs: Vec<f64>,
}

impl Engine {
    /// A fresh state: every output NaN.
    pub fn state(&self) -> State {
        State {
            values: vec![f64::NAN; self.outputs.len()],
            previous: vec![f64::NAN; self.outputs.len()],
        }
    }

    /// Evaluates the engine at `inputs` (one per input, in declaration
    /// order; a missing one is NaN), as fuzzylite's `Engine::process`, and
    /// returns each output's value.
    pub fn eval(&self, state: &mut State, inputs: &[f64]) -> Vec<f64> {
        let mut out = Vec::new();
        self.eval_into(state, inputs, &mut out);
        out
    }

    /// [`Engine::eval`], writing the outputs into `out` (cleared first).
    pub fn eval_into(&self, state: &mut State, inputs: &[f64], out: &mut Vec<f64>) {
        let x = self.input_values(inputs);
        let mut fuzzy = vec![Vec::new(); self.outputs.len()];
        self.activate(state, &x, &mut fuzzy, None);
        self.defuzzify(state, &x, &fuzzy);
        out.clear();
        out.extend_from_slice(&state.values);
    }

    /// [`Engine::eval`], recording every rule's degree and every output's
    /// fuzzy set.
    pub fn explain(&self, state: &mut State, inputs: &[f64]) -> Explanation {
        let x = self.input_values(inputs);
        let mut fuzzy = vec![Vec::new(); self.outputs.len()];
        let mut degrees = Vec::with_capacity(self.blocks.len());
        self.activate(state, &x, &mut fuzzy, Some(&mut degrees));
        self.defuzzify(state, &x, &fuzzy);
        Explanation {
            inputs: x,
            degrees,
            fuzzy,
            outputs: state.values.clone(),
        }
    }

    /// The inputs as the engine holds them: clamped when locked.
    fn input_values(&self, inputs: &[f64]) -> Vec<f64> {
        self.inputs
            .iter()
            .enumerate()
            .map(|(k, v)| {
                let x = inputs.get(k).copied().unwrap_or(f64::NAN);
                if v.lock_range {
                    bound(x, v.range.0, v.range.1)
                } else {
                    x
                }
            })
            .collect()
    }

    /// Activates every enabled rule block: each rule whose degree exceeds
    /// the tolerance adds its conclusions to the outputs' fuzzy sets.
    fn activate(
        &self,
        state: &mut State,
        x: &[f64],
        fuzzy: &mut [Vec<Activated>],
        mut degrees: Option<&mut Vec<Vec<f64>>>,
    ) {
        fit(state, self.outputs.len());
        for block in &self.blocks {
            if !block.enabled {
                if let Some(d) = degrees.as_deref_mut() {
                    d.push(vec![f64::NAN; block.rules.len()]);
                }
                continue;
            }
            let mut block_degrees = Vec::new();
            for rule in &block.rules {
                let ctx = Ctx {
                    engine: self,
                    x,
                    outputs: &state.values,
                    fuzzy,
                    conjunction: block.conjunction,
                    disjunction: block.disjunction,
                };
                let mut degree = rule.weight * ctx.degree(&rule.antecedent);
                if degrees.is_some() {
                    block_degrees.push(degree);
                }
                if !is_gt(degree, 0.0) {
                    continue;
                }
                for c in &rule.consequent {
                    let Some(output) = self.outputs.get(c.output) else {
                        continue;
                    };
                    if !output.enabled {
                        continue;
                    }
                    // fuzzylite 6 hedges the rule's degree in place: the
                    // hedged degree carries to the conclusions after.
                    degree = Hedge::apply_all(&c.hedges, degree);
                    fuzzy[c.output].push(Activated {
                        term: c.term,
                        degree,
                        implication: block.implication,
                    });
                }
            }
            if let Some(d) = degrees.as_deref_mut() {
                d.push(block_degrees);
            }
        }
    }

    /// Defuzzifies every enabled output in order into `state`.
    fn defuzzify(&self, state: &mut State, x: &[f64], fuzzy: &[Vec<Activated>]) {
        fit(state, self.outputs.len());
        for (k, output) in self.outputs.iter().enumerate() {
            if !output.enabled {
                continue;
            }
            if state.values[k].is_finite() {
                state.previous[k] = state.values[k];
            }
            let set = &fuzzy[k];
            let values = Values {
                inputs: x,
                outputs: &state.values,
            };
            let result = if set.is_empty() {
                None
            } else {
                output
                    .defuzzifier
                    .and_then(|d| defuzzify(output, d, set, values))
            };
            let result = match result {
                Some(v) => v,
                None if output.lock_previous && !state.previous[k].is_nan() => state.previous[k],
                None => output.default,
            };
            state.values[k] = if output.lock_range {
                bound(result, output.range.0, output.range.1)
            } else {
                result
            };
        }
    }
}

/// Makes a state from another engine safe to use.
fn fit(state: &mut State, n: usize) {
    state.values.resize(n, f64::NAN);
    state.previous.resize(n, f64::NAN);
}

/// What an antecedent's degree depends on.
struct Ctx<'a> {
    engine: &'a Engine,
    x: &'a [f64],
    outputs: &'a [f64],
    fuzzy: &'a [Vec<Activated>],
    conjunction: Option<TNorm>,
    disjunction: Option<SNorm>,
}

impl Ctx<'_> {
    /// The antecedent's degree, as fuzzylite 6's
    /// `Antecedent::activationDegree` (NaN where the block lacks the
    /// operator a rule uses, where fuzzylite throws).
    fn degree(&self, a: &Antecedent) -> f64 {
        match a {
            Antecedent::And(l, r) => match self.conjunction {
                Some(t) => t.compute(self.degree(l), self.degree(r)),
                None => f64::NAN,
            },
            Antecedent::Or(l, r) => match self.disjunction {
                Some(s) => s.compute(self.degree(l), self.degree(r)),
                None => f64::NAN,
            },
            Antecedent::Is(p) => {
                let enabled = match p.variable {
                    VarRef::Input(i) => self.engine.inputs.get(i).is_some_and(|v| v.enabled),
                    VarRef::Output(o) => self.engine.outputs.get(o).is_some_and(|v| v.enabled),
                };
                if !enabled {
                    return 0.0;
                }
                if p.hedges.last() == Some(&Hedge::Any) {
                    return Hedge::apply_all(&p.hedges, f64::NAN);
                }
                let Some(t) = p.term else {
                    return f64::NAN;
                };
                let d = match p.variable {
                    VarRef::Input(i) => {
                        let (Some(term), Some(&x)) = (
                            self.engine.inputs.get(i).and_then(|v| v.terms.get(t)),
                            self.x.get(i),
                        ) else {
                            return f64::NAN;
                        };
                        let values = Values {
                            inputs: self.x,
                            outputs: self.outputs,
                        };
                        term.membership_in(x, values)
                    }
                    VarRef::Output(o) => match (self.fuzzy.get(o), self.engine.outputs.get(o)) {
                        (Some(set), Some(output)) => activation_degree(set, t, output),
                        _ => f64::NAN,
                    },
                };
                Hedge::apply_all(&p.hedges, d)
            }
        }
    }
}

/// An output's fuzzy set's degree for `term` so far (fuzzylite 6's
/// `Aggregated::activationDegree`): the aggregation of the degrees it was
/// activated with, their sum without one.
fn activation_degree(set: &[Activated], term: usize, output: &OutputVariable) -> f64 {
    set.iter()
        .filter(|a| a.term == term)
        .fold(0.0, |acc, a| match output.aggregation {
            Some(s) => s.compute(acc, a.degree),
            None => acc + a.degree,
        })
}

/// The membership of an output's aggregated fuzzy set at `z` (fuzzylite 6's
/// `Aggregated::membership`), once [`integrable`] holds.
fn aggregated(output: &OutputVariable, set: &[Activated], z: f64, values: Values<'_>) -> f64 {
    let mut mu = 0.0;
    for a in set {
        if let (Some(term), Some(imp), Some(agg)) =
            (output.terms.get(a.term), a.implication, output.aggregation)
        {
            mu = agg.compute(mu, imp.compute(term.membership_in(z, values), a.degree));
        }
    }
    mu
}

/// Whether an integral defuzzifier can read the fuzzy set; fuzzylite 6
/// throws (and the output takes its default, or its previous value) when
/// the output has no aggregation or an activated term no implication.
fn integrable(output: &OutputVariable, set: &[Activated]) -> bool {
    output.aggregation.is_some()
        && set
            .iter()
            .all(|a| a.implication.is_some() && a.term < output.terms.len())
}

/// The defuzzified value of a non-empty fuzzy set; `None` where fuzzylite
/// throws.
fn defuzzify(
    output: &OutputVariable,
    d: Defuzzifier,
    set: &[Activated],
    values: Values<'_>,
) -> Option<f64> {
    let (min, max) = output.range;
    let mu = |z: f64| aggregated(output, set, z, values);
    match d {
        Defuzzifier::WeightedAverage { kind } | Defuzzifier::WeightedSum { kind } => {
            let kind = match kind {
                WeightedKind::Automatic => {
                    let first = output.terms.get(set[0].term)?;
                    if first.kind.is_value() {
                        WeightedKind::TakagiSugeno
                    } else {
                        WeightedKind::Tsukamoto
                    }
                }
                k => k,
            };
            let (mut sum, mut weights) = (0.0, 0.0);
            for a in set {
                let term = output.terms.get(a.term)?;
                let w = a.degree;
                let z = match kind {
                    WeightedKind::Tsukamoto => term.tsukamoto(w, min, max, values),
                    _ => term.membership_in(w, values),
                };
                sum += w * z;
                weights += w;
            }
            Some(match d {
                Defuzzifier::WeightedAverage { .. } => sum / weights,
                _ => sum,
            })
        }
        _ if !integrable(output, set) => None,
        _ if !(min + max).is_finite() => Some(f64::NAN),
        Defuzzifier::Centroid { resolution } => {
            let n = resolution.max(1);
            let dx = (max - min) / n as f64;
            let (mut area, mut moment) = (0.0, 0.0);
            for i in 0..n {
                let z = min + (i as f64 + 0.5) * dx;
                let y = mu(z);
                moment += y * z;
                area += y;
            }
            Some(moment / area)
        }
        Defuzzifier::Bisector { resolution } => {
            let n = resolution.max(1);
            let dx = (max - min) / n as f64;
            let (mut left, mut right) = (0u32, 0u32);
            let (mut left_area, mut right_area) = (0.0, 0.0);
            let (mut x_left, mut x_right) = (min, max);
            for _ in 0..n {
                if is_le(left_area, right_area) {
                    x_left = min + (left as f64 + 0.5) * dx;
                    left_area += mu(x_left);
                    left += 1;
                } else {
                    x_right = max - (right as f64 + 0.5) * dx;
                    right_area += mu(x_right);
                    right += 1;
                }
            }
            Some((left_area * x_right + right_area * x_left) / (left_area + right_area))
        }
        Defuzzifier::MeanOfMaximum { resolution } => {
            let n = resolution.max(1);
            let dx = (max - min) / n as f64;
            let mut y_max = -1.0;
            let (mut smallest, mut largest) = (min, max);
            let mut plateau = false;
            for i in 0..n {
                let z = min + (i as f64 + 0.5) * dx;
                let y = mu(z);
                if is_gt(y, y_max) {
                    y_max = y;
                    smallest = z;
                    largest = z;
                    plateau = true;
                } else if is_eq(y, y_max) && plateau {
                    largest = z;
                } else if is_lt(y, y_max) {
                    plateau = false;
                }
            }
            Some((largest + smallest) / 2.0)
        }
        Defuzzifier::SmallestOfMaximum { resolution } => {
            let n = resolution.max(1);
            let dx = (max - min) / n as f64;
            let mut y_max = -1.0;
            let mut smallest = min;
            for i in 0..n {
                let z = min + (i as f64 + 0.5) * dx;
                let y = mu(z);
                if is_gt(y, y_max) {
                    y_max = y;
                    smallest = z;
                }
            }
            Some(smallest)
        }
        Defuzzifier::LargestOfMaximum { resolution } => {
            let n = resolution.max(1);
            let dx = (max - min) / n as f64;
            let mut y_max = -1.0;
            let mut largest = max;
            for i in 0..n {
                let z = max - (i as f64 + 0.5) * dx;
                let y = mu(z);
                if is_gt(y, y_max) {
                    y_max = y;
                    largest = z;
                }
            }
            Some(largest)
        }
    }
}

/// A `Function` term's value at `x` with the variables in `values` (NaN
/// for a variable beyond them).
pub(crate) fn function_value(f: &Function, x: f64, values: Values<'_>) -> f64 {
    f.eval(x, &|v| match v {
        VarRef::Input(i) => values.inputs.get(i).copied().unwrap_or(f64::NAN),
        VarRef::Output(o) => values.outputs.get(o).copied().unwrap_or(f64::NAN),
    })
}

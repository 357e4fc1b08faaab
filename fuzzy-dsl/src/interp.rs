//! The reference interpreter: the definition of what a controller computes.
//!
//! - each input is clamped to its declared range;
//! - a rule's strength zᵢ is the AND (min, as the paper's (11), or product)
//!   of its antecedent degrees;
//! - each output is Σ zᵢ·Sᵢ / Σ zᵢ over the rules that name it (10), and its
//!   declared default where that sum of strengths is zero — never NaN.
//!
//! Everything is `f64`; back ends are measured against it.

use crate::engine::Interval;
use crate::ir::{And, Controller, Shape};

/// Why the controller gave what it gave at one point.
#[derive(Debug, Clone, PartialEq)]
pub struct Explanation {
    /// The inputs after clamping to their ranges.
    pub inputs: Vec<f64>,
    /// `degrees[i][t]`: the degree of term `t` of input `i`.
    pub degrees: Vec<Vec<f64>>,
    /// `strengths[r]`: the strength zᵣ of rule `r` (11).
    pub strengths: Vec<f64>,
    /// `sums[o]`: Σ zᵢ over the rules that name output `o`; zero means the
    /// default was used.
    pub sums: Vec<f64>,
    /// The outputs (10).
    pub outputs: Vec<f64>,
}

impl Controller {
    /// Evaluates the controller at `inputs` (one per input, in declaration
    /// order; missing ones count as 0, extra ones are ignored).
    pub fn eval(&self, inputs: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.outputs.len()];
        self.eval_into(inputs, &mut out);
        out
    }

    /// As [`Controller::eval`], writing into `out` without allocating
    /// (`out` must hold one value per output; extra ones are left alone).
    pub fn eval_into(&self, inputs: &[f64], out: &mut [f64]) {
        const STACK: usize = crate::limits::MAX_OUTPUTS;
        let mut num = [0.0f64; STACK];
        let mut den = [0.0f64; STACK];
        for rule in &self.rules {
            let z = self.strength(rule, inputs);
            for &(o, s) in &rule.consequent {
                num[o] += z * self.outputs[o].terms[s].value;
                den[o] += z;
            }
        }
        for (o, (slot, output)) in out.iter_mut().zip(&self.outputs).enumerate() {
            *slot = if den[o] > 0.0 {
                num[o] / den[o]
            } else {
                output.default
            };
        }
    }

    /// The degree of term `term` of input `input` at the raw value `x`
    /// (clamped first).
    pub fn degree(&self, input: usize, term: usize, x: f64) -> f64 {
        let i = &self.inputs[input];
        i.terms[term].shape.degree(i.clamp(x))
    }

    fn strength(&self, rule: &crate::ir::Rule, inputs: &[f64]) -> f64 {
        let mut z = match self.and {
            And::Min => f64::INFINITY,
            And::Product => 1.0,
        };
        for &(i, t) in &rule.antecedent {
            let d = self.degree(i, t, inputs.get(i).copied().unwrap_or(0.0));
            z = match self.and {
                And::Min => z.min(d),
                And::Product => z * d,
            };
        }
        if z.is_finite() { z } else { 0.0 }
    }

    /// An interval per output holding every value [`Controller::eval`]
    /// gives (in `f64`, as computed) for inputs `x` with `lo[k] <= x[k] <=
    /// hi[k]` (finite bounds, either order; a missing input counts as 0):
    /// the interval arithmetic behind proven bounds over boxes too large to
    /// evaluate point by point.
    ///
    /// Each degree's interval is exact over the floats of the box (a shape
    /// is monotone between its breakpoints, so its extremes are at the
    /// box's ends and at each breakpoint and its neighbouring floats);
    /// strengths follow, min and product being monotone. The weighted
    /// average (10) over independent strengths `zᵢ ∈ [lᵢ, hᵢ]` takes its
    /// extremes where the rules of the largest (or smallest) singletons
    /// are strongest and the rest weakest, and is widened by its rounding
    /// error; the default is included where every strength may be zero.
    pub fn eval_box(&self, lo: &[f64], hi: &[f64]) -> Vec<Interval> {
        let degrees: Vec<Vec<(f64, f64)>> = self
            .inputs
            .iter()
            .enumerate()
            .map(|(k, i)| {
                let (a, b) = (
                    lo.get(k).copied().unwrap_or(0.0),
                    hi.get(k).copied().unwrap_or(0.0),
                );
                let (a, b) = (i.clamp(a.min(b)), i.clamp(a.max(b)));
                i.terms
                    .iter()
                    .map(|t| degree_range(&t.shape, a, b))
                    .collect()
            })
            .collect();
        let strengths: Vec<(f64, f64)> = self
            .rules
            .iter()
            .map(|r| {
                let mut z = match self.and {
                    And::Min => (f64::INFINITY, f64::INFINITY),
                    And::Product => (1.0, 1.0),
                };
                for &(i, t) in &r.antecedent {
                    let d = degrees[i][t];
                    z = match self.and {
                        And::Min => (z.0.min(d.0), z.1.min(d.1)),
                        And::Product => (z.0 * d.0, z.1 * d.1),
                    };
                }
                if z.1.is_finite() { z } else { (0.0, 0.0) }
            })
            .collect();
        self.outputs
            .iter()
            .enumerate()
            .map(|(o, output)| {
                let mut terms: Vec<(f64, f64, f64)> = vec![];
                for (r, z) in self.rules.iter().zip(&strengths) {
                    for &(ro, s) in &r.consequent {
                        if ro == o {
                            terms.push((z.0, z.1, output.terms[s].value));
                        }
                    }
                }
                weighted_average_range(&mut terms, output.default)
            })
            .collect()
    }

    /// Evaluates and explains: every degree, every rule's strength.
    pub fn explain(&self, inputs: &[f64]) -> Explanation {
        let clamped: Vec<f64> = self
            .inputs
            .iter()
            .enumerate()
            .map(|(k, i)| i.clamp(inputs.get(k).copied().unwrap_or(0.0)))
            .collect();
        let degrees = self
            .inputs
            .iter()
            .zip(&clamped)
            .map(|(i, &x)| i.terms.iter().map(|t| t.shape.degree(x)).collect())
            .collect();
        let strengths: Vec<f64> = self
            .rules
            .iter()
            .map(|r| self.strength(r, inputs))
            .collect();
        let mut sums = vec![0.0; self.outputs.len()];
        for (r, z) in self.rules.iter().zip(&strengths) {
            for &(o, _) in &r.consequent {
                sums[o] += z;
            }
        }
        Explanation {
            inputs: clamped,
            degrees,
            strengths,
            sums,
            outputs: self.eval(inputs),
        }
    }

    /// A rule as text: `if de is N and e is Z then v_l is L, v_r is H`.
    pub fn describe_rule(&self, rule: usize) -> String {
        let r = &self.rules[rule];
        let ante: Vec<String> = r
            .antecedent
            .iter()
            .map(|&(i, t)| {
                format!(
                    "{} is {}",
                    self.inputs[i].name, self.inputs[i].terms[t].name
                )
            })
            .collect();
        let cons: Vec<String> = r
            .consequent
            .iter()
            .map(|&(o, s)| {
                format!(
                    "{} is {}",
                    self.outputs[o].name, self.outputs[o].terms[s].name
                )
            })
            .collect();
        format!("if {} then {}", ante.join(" and "), cons.join(", "))
    }
}

/// The least and greatest degree of `shape` over the floats of `a ..= b`
/// (`a <= b`): between breakpoints a shape is constant or a ratio of a
/// difference by a positive constant, monotone in `f64` too, so its
/// extremes over a piece are at the piece's last floats.
fn degree_range(shape: &Shape, a: f64, b: f64) -> (f64, f64) {
    let mut lo = shape.degree(a).min(shape.degree(b));
    let mut hi = shape.degree(a).max(shape.degree(b));
    for p in shape.breakpoints() {
        for x in [p.next_down(), p, p.next_up()] {
            if a <= x && x <= b {
                let d = shape.degree(x);
                lo = lo.min(d);
                hi = hi.max(d);
            }
        }
    }
    (lo, hi)
}

/// The range of `Σ zᵢ·vᵢ / Σ zᵢ` over `zᵢ ∈ [lᵢ, hᵢ]` (`terms` holds
/// `(lᵢ, hᵢ, vᵢ)`, `0 <= lᵢ <= hᵢ`), with `default` where every `zᵢ` may
/// be 0. A ratio of linear functions over a box takes its extremes at a
/// vertex; the greatest is where the rules of the `k` largest singletons
/// are at `hᵢ` and the others at `lᵢ`, for some `k` (the least likewise).
/// Widened by twice the rounding error of either sum and the division.
fn weighted_average_range(terms: &mut [(f64, f64, f64)], default: f64) -> Interval {
    if terms.iter().all(|t| t.1 <= 0.0) {
        return Interval {
            lo: default,
            hi: default,
        };
    }
    let ratio = |terms: &[(f64, f64, f64)], k: usize| {
        let (mut num, mut den) = (0.0, 0.0);
        for (j, &(l, h, v)) in terms.iter().enumerate() {
            let z = if j < k { h } else { l };
            num += z * v;
            den += z;
        }
        (den > 0.0).then(|| num / den)
    };
    let mut hi = f64::NEG_INFINITY;
    let mut lo = f64::INFINITY;
    terms.sort_by(|x, y| y.2.total_cmp(&x.2));
    for k in 0..=terms.len() {
        if let Some(r) = ratio(terms, k) {
            hi = hi.max(r);
        }
    }
    terms.reverse();
    for k in 0..=terms.len() {
        if let Some(r) = ratio(terms, k) {
            lo = lo.min(r);
        }
    }
    // Each sum of n products errs by at most (n + 1)·u of its terms'
    // magnitudes (u = ε/2), so the computed ratio is within about
    // (2n + 4)·u·max|v| of the exact one; the reference's and the
    // candidates' errors add up.
    let v = terms.iter().map(|t| t.2.abs()).fold(0.0, f64::max);
    let slack = (2 * terms.len() + 6) as f64 * f64::EPSILON * v;
    let (mut lo, mut hi) = (lo - slack, hi + slack);
    if terms.iter().all(|t| t.0 <= 0.0) {
        lo = lo.min(default);
        hi = hi.max(default);
    }
    Interval { lo, hi }
}

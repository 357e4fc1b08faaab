//! The reference interpreter: the definition of what a controller computes.
//!
//! - each input is clamped to its declared range;
//! - a rule's strength zᵢ is the AND (min, as the paper's (11), or product)
//!   of its antecedent degrees;
//! - each output is Σ zᵢ·Sᵢ / Σ zᵢ over the rules that name it (10), and its
//!   declared default where that sum of strengths is zero — never NaN.
//!
//! Everything is `f64`; back ends are measured against it.

use crate::ir::{And, Controller};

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

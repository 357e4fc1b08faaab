//! The four ways the closed loop can evaluate a controller, each as a
//! [`fuzzy_runtime::Controller`] so the runtime's own loop drives them.
//!
//! - `interp`: the reference interpreter (`f64`), outputs rounded to the
//!   nearest integer (half away from zero).
//! - `float`: the arithmetic of the `rust_float` back end's generated code
//!   reproduced in `f32` — inputs clamped in `f32`, each side of a term
//!   as `(x − a)·(1/(b − a))` with the reciprocal folded in advance, min or
//!   product AND (11), one `f32` division per output (10), and the same
//!   rounding the `fuzzy!` macro's `Float` controller applies. It is an
//!   evaluator of the generated code's formula, not the compiled code, so
//!   `f32` rounding may differ from it in the last bit.
//! - `fixed`: [`Plan::eval`], which is bit-exact with the generated
//!   fixed-point code (C and Rust), inline or table strategy.

use std::fmt;

use fuzzy_dsl::ir::{And, Controller as Ir, Shape};
use fuzzy_runtime::Controller;

use fuzzy_targets::lower::{self, LowerError, LowerOptions, Plan, Strategy};

/// Which evaluator the closed loop uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Backend {
    /// The reference interpreter, `f64`.
    Interp,
    /// The `rust_float` arithmetic in `f32`.
    Float,
    /// The fixed-point plan ([`Plan::eval`]) with a strategy.
    Fixed(Strategy),
}

impl Backend {
    /// Every backend, in the order the paper's tables show them.
    pub const ALL: [Backend; 4] = [
        Backend::Interp,
        Backend::Float,
        Backend::Fixed(Strategy::Inline),
        Backend::Fixed(Strategy::Table),
    ];
}

/// A short name: `interp`, `float`, `fixed-inline`, `fixed-table`.
impl fmt::Display for Backend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Backend::Interp => f.write_str("interp"),
            Backend::Float => f.write_str("float"),
            Backend::Fixed(s) => write!(f, "fixed-{s}"),
        }
    }
}

/// A controller with two inputs `(e, e′)` and two outputs `(v_L, v_R)`,
/// evaluated by one [`Backend`].
#[derive(Debug, Clone)]
pub enum Evaluator {
    /// The interpreter.
    Interp(Ir),
    /// The `f32` formula of `rust_float`.
    Float(FloatEval),
    /// The fixed-point plan.
    Fixed(Box<Plan>),
}

/// Why a controller cannot be used in the closed loop.
#[derive(Debug)]
pub enum EvaluatorError {
    /// It does not have exactly two inputs and two outputs.
    Shape {
        /// Its inputs.
        inputs: usize,
        /// Its outputs.
        outputs: usize,
    },
    /// Lowering to fixed point failed.
    Lower(LowerError),
}

impl fmt::Display for EvaluatorError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Shape { inputs, outputs } => write!(
                f,
                "a path follower needs 2 inputs (e, e′) and 2 outputs (v_L, v_R); \
                 this controller has {inputs} input(s) and {outputs} output(s)"
            ),
            Self::Lower(e) => write!(f, "cannot lower to fixed point: {e}"),
        }
    }
}

impl std::error::Error for EvaluatorError {}

impl Evaluator {
    /// An evaluator of `c` with `backend`. The controller's inputs are
    /// taken as `(e, e′)` and its outputs as `(v_L, v_R)`, in declaration order.
    pub fn new(c: &Ir, backend: Backend) -> Result<Self, EvaluatorError> {
        if c.inputs.len() != 2 || c.outputs.len() != 2 {
            return Err(EvaluatorError::Shape {
                inputs: c.inputs.len(),
                outputs: c.outputs.len(),
            });
        }
        Ok(match backend {
            Backend::Interp => Evaluator::Interp(c.clone()),
            Backend::Float => Evaluator::Float(FloatEval::new(c)),
            Backend::Fixed(strategy) => {
                let opts = LowerOptions {
                    strategy: Some(strategy),
                    ..LowerOptions::default()
                };
                Evaluator::Fixed(Box::new(
                    lower::lower(c, &opts).map_err(EvaluatorError::Lower)?,
                ))
            }
        })
    }
}

/// Rounds half away from zero, saturating (as the `fuzzy!` macro's
/// float controller does).
pub fn round_i32(x: f64) -> i32 {
    let r = if x >= 0.0 { x + 0.5 } else { x - 0.5 };
    r as i32
}

impl Controller<2, 2> for Evaluator {
    fn eval(&mut self, inputs: [i32; 2]) -> [i32; 2] {
        match self {
            Evaluator::Interp(c) => {
                let o = c.eval(&[f64::from(inputs[0]), f64::from(inputs[1])]);
                [round_i32(o[0]), round_i32(o[1])]
            }
            Evaluator::Float(f) => {
                let o = f.eval([inputs[0] as f32, inputs[1] as f32]);
                [round_i32(f64::from(o[0])), round_i32(f64::from(o[1]))]
            }
            Evaluator::Fixed(p) => {
                let o = p.eval(&[i64::from(inputs[0]), i64::from(inputs[1])]);
                let sat = |v: i64| v.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32;
                [sat(o[0]), sat(o[1])]
            }
        }
    }
}

/// One side of a term in `f32`, as `rust_float` writes it.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Side {
    /// `(x − a)·r`, or a step at `a` when the side is vertical.
    Rise { a: f32, r: Option<f32> },
    /// `(d − x)·r`, or a step at `d`.
    Fall { d: f32, r: Option<f32> },
}

impl Side {
    fn rise(a: f64, b: f64) -> Self {
        Side::Rise {
            a: a as f32,
            r: (a != b).then(|| (1.0 / (b - a)) as f32),
        }
    }

    fn fall(c: f64, d: f64) -> Self {
        Side::Fall {
            d: d as f32,
            r: (c != d).then(|| (1.0 / (d - c)) as f32),
        }
    }

    fn at(self, x: f32) -> f32 {
        match self {
            Side::Rise { a, r: Some(r) } => (x - a) * r,
            Side::Rise { a, r: None } => f32::from(u8::from(x >= a)),
            Side::Fall { d, r: Some(r) } => (d - x) * r,
            Side::Fall { d, r: None } => f32::from(u8::from(x <= d)),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Term32 {
    Tri(Side, Side),
    Trap(Side, Side),
    Ramp(Side),
    Rect(f32, f32),
}

impl Term32 {
    fn new(shape: &Shape) -> Self {
        match *shape {
            Shape::Triangle { a, b, c } => Term32::Tri(Side::rise(a, b), Side::fall(b, c)),
            Shape::Trapezoid { a, b, c, d } => Term32::Trap(Side::rise(a, b), Side::fall(c, d)),
            Shape::Ramp { from, to } if from < to => Term32::Ramp(Side::rise(from, to)),
            Shape::Ramp { from, to } => Term32::Ramp(Side::fall(to, from)),
            Shape::Rectangle { a, b } => Term32::Rect(a as f32, b as f32),
        }
    }

    // `max` then `min`, as the generated code writes it (and as it treats NaN).
    #[allow(clippy::manual_clamp)]
    fn degree(self, x: f32) -> f32 {
        match self {
            Term32::Tri(r, f) => r.at(x).min(f.at(x)).max(0.0),
            Term32::Trap(r, f) => r.at(x).min(1.0).min(f.at(x)).max(0.0),
            Term32::Ramp(s) => s.at(x).max(0.0).min(1.0),
            Term32::Rect(a, b) => f32::from(u8::from(x >= a && x <= b)),
        }
    }
}

/// The `rust_float` back end's arithmetic, in `f32`, for any controller
/// with up to [`fuzzy_dsl::limits::MAX_INPUTS`] inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct FloatEval {
    ranges: Vec<(f32, f32)>,
    terms: Vec<Vec<Term32>>,
    and: And,
    /// Per rule: the antecedent `(input, term)` pairs.
    rules: Vec<Vec<(usize, usize)>>,
    /// Per output: `(rule, singleton)` pairs and the default.
    outputs: Vec<(Vec<(usize, f32)>, f32)>,
}

impl FloatEval {
    /// Prepares `c` for `f32` evaluation.
    pub fn new(c: &Ir) -> Self {
        let outputs = c
            .outputs
            .iter()
            .enumerate()
            .map(|(o, out)| {
                let terms = c
                    .rules
                    .iter()
                    .enumerate()
                    .filter_map(|(r, rule)| {
                        rule.consequent
                            .iter()
                            .find(|&&(oo, _)| oo == o)
                            .map(|&(_, s)| (r, out.terms[s].value as f32))
                    })
                    .collect();
                (terms, out.default as f32)
            })
            .collect();
        FloatEval {
            ranges: c
                .inputs
                .iter()
                .map(|i| (i.lo as f32, i.hi as f32))
                .collect(),
            terms: c
                .inputs
                .iter()
                .map(|i| i.terms.iter().map(|t| Term32::new(&t.shape)).collect())
                .collect(),
            and: c.and,
            rules: c.rules.iter().map(|r| r.antecedent.clone()).collect(),
            outputs,
        }
    }

    /// Evaluates at `x` (one value per input; missing ones count as 0).
    #[allow(clippy::manual_clamp)]
    pub fn eval_slice(&self, x: &[f32]) -> Vec<f32> {
        let clamped: Vec<f32> = self
            .ranges
            .iter()
            .enumerate()
            .map(|(k, &(lo, hi))| x.get(k).copied().unwrap_or(0.0).max(lo).min(hi))
            .collect();
        let z: Vec<f32> = self
            .rules
            .iter()
            .map(|ante| {
                let mut degs = ante
                    .iter()
                    .map(|&(i, t)| self.terms[i][t].degree(clamped[i]));
                let first = degs.next().unwrap_or(1.0);
                degs.fold(first, |acc, d| match self.and {
                    And::Min => acc.min(d),
                    And::Product => acc * d,
                })
            })
            .collect();
        self.outputs
            .iter()
            .map(|(terms, default)| {
                if terms.is_empty() {
                    return *default;
                }
                let num: f32 = terms.iter().map(|&(r, s)| z[r] * s).sum();
                let den: f32 = terms.iter().map(|&(r, _)| z[r]).sum();
                // As the generated code: one reciprocal of Σ z, shared.
                if den > 0.0 {
                    num * (1.0 / den)
                } else {
                    *default
                }
            })
            .collect()
    }

    /// Evaluates a two-input, two-output controller.
    pub fn eval(&self, x: [f32; 2]) -> [f32; 2] {
        let o = self.eval_slice(&x);
        [
            o.first().copied().unwrap_or(0.0),
            o.get(1).copied().unwrap_or(0.0),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> Ir {
        let src = include_str!("../../../examples/p3dx.fz");
        fuzzy_dsl::compile(src)
            .controller
            .expect("p3dx.fz is valid")
    }

    #[test]
    fn every_backend_agrees_with_the_interpreter_on_a_grid() {
        let c = paper();
        let mut evals: Vec<(Backend, Evaluator)> = Backend::ALL
            .iter()
            .map(|&b| (b, Evaluator::new(&c, b).unwrap()))
            .collect();
        for e in (-400..=400).step_by(17) {
            for de in (-250..=250).step_by(13) {
                let want = c.eval(&[f64::from(e), f64::from(de)]);
                for (b, ev) in &mut evals {
                    let got = ev.eval([e, de]);
                    for k in 0..2 {
                        let err = (f64::from(got[k]) - want[k]).abs();
                        // Rounding to integers costs 0.5; the fixed plans
                        // add their declared tolerance (6 mm/s) at most.
                        let tol = if matches!(b, Backend::Fixed(_)) {
                            6.5
                        } else {
                            0.5 + 1e-3
                        };
                        assert!(err <= tol, "{b} at ({e}, {de}): {got:?} vs {want:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn float_matches_the_interpreter_closely() {
        let c = paper();
        let f = FloatEval::new(&c);
        for &(e, de) in &[(0.0, 0.0), (75.0, -50.0), (-149.0, 99.0), (3000.0, -3000.0)] {
            let want = c.eval(&[e, de]);
            let got = f.eval([e as f32, de as f32]);
            for k in 0..2 {
                assert!(
                    (f64::from(got[k]) - want[k]).abs() < 1e-3,
                    "{got:?} vs {want:?}"
                );
            }
        }
    }

    #[test]
    fn a_controller_of_the_wrong_shape_is_refused() {
        let src = "controller one { input x: i16 in -10.0 ..= 10.0 { A = tri(-10.0, 0.0, 10.0) } \
                   output y: i16 { L = 1.0 } default y = 0.0; rules y by x { A: L } }";
        let checked = fuzzy_dsl::compile(src);
        let Some(c) = checked.controller else {
            panic!("test controller invalid: {:?}", checked.diagnostics)
        };
        let err = Evaluator::new(&c, Backend::Interp).unwrap_err();
        assert!(err.to_string().contains("1 input(s)"), "{err}");
    }
}

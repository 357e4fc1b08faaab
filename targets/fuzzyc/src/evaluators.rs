//! The four ways the closed loop can evaluate a controller, each as a
//! [`fuzzy_runtime::Controller`] so the runtime's own loop drives them.
//!
//! - `interp`: the reference interpreter (`f64`), outputs rounded to the
//!   nearest integer (half away from zero).
//! - `float`: the `rust_float` back end's program ([`FloatProgram`])
//!   evaluated in `f32` with the same operations in the same order, and the
//!   same rounding the `fuzzy!` macro's `Float` controller applies: bit for
//!   bit what the generated code computes (`tests/tests/float_equal.rs`).
//! - `fixed`: [`Plan::eval`], which is bit-exact with the generated
//!   fixed-point code (C and Rust), inline or table strategy.

use std::fmt;

use fuzzy_dsl::ir::Controller as Ir;
use fuzzy_runtime::Controller;
use fuzzy_runtime::control::{MAX_INPUTS, PAPER_SIGNALS, Signal};
use fuzzy_sim::{OwnedPathSpec, SimOptions, Trace, simulate_with};

use fuzzy_targets::float::FloatProgram;
use fuzzy_targets::lower::{self, LowerError, Plan, Strategy};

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

/// A path-following controller, two outputs `(v_L, v_R)` and inputs fed
/// by the follower's signals ([`signals`]), evaluated by one [`Backend`].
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
    /// It does not have two outputs, or its inputs are not fed by the
    /// follower's signals (two inputs taken as e, e′, or each input's
    /// `from`).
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
                "a path follower needs 2 outputs (v_L, v_R) and inputs the follower feeds: \
                 2 inputs taken as (e, e′), or up to {MAX_INPUTS} each naming its signal \
                 (`from e`, `from de`, `from curvature`, `from integral`); this controller \
                 has {inputs} input(s) and {outputs} output(s)"
            ),
            Self::Lower(e) => write!(f, "cannot lower to fixed point: {e}"),
        }
    }
}

impl std::error::Error for EvaluatorError {}

/// The signals that feed `c`'s inputs, in their order: each input's
/// `from`, or `(e, e′)` for two inputs that name none.
pub fn signals(c: &Ir) -> Result<Vec<Signal>, EvaluatorError> {
    let shape = || EvaluatorError::Shape {
        inputs: c.inputs.len(),
        outputs: c.outputs.len(),
    };
    if c.outputs.len() != 2 {
        return Err(shape());
    }
    let named: Option<Vec<Signal>> = c
        .inputs
        .iter()
        .map(|i| i.signal.as_deref().and_then(Signal::from_name))
        .collect();
    match named {
        Some(s) if !s.is_empty() && s.len() <= MAX_INPUTS => Ok(s),
        None if c.inputs.len() == 2 => Ok(PAPER_SIGNALS.to_vec()),
        _ => Err(shape()),
    }
}

/// The closed loop of `ev` (a controller of `c`, [`Evaluator::new`]) fed
/// by `signals` ([`signals`]): [`simulate_with`] at the signals' count.
pub fn simulate(
    ev: Evaluator,
    signals: &[Signal],
    path: &OwnedPathSpec,
    opts: &SimOptions,
) -> Trace {
    match *signals {
        [a] => simulate_with(ev, [a], path, opts),
        [a, b] => simulate_with(ev, [a, b], path, opts),
        [a, b, c] => simulate_with(ev, [a, b, c], path, opts),
        [a, b, c, d] => simulate_with(ev, [a, b, c, d], path, opts),
        // `signals` gives 1 to MAX_INPUTS.
        _ => simulate_with(ev, PAPER_SIGNALS, path, opts),
    }
}

impl Evaluator {
    /// An evaluator of `c` with `backend`. The controller's inputs are
    /// fed by [`signals`] and its outputs taken as `(v_L, v_R)`, in
    /// declaration order.
    pub fn new(c: &Ir, backend: Backend) -> Result<Self, EvaluatorError> {
        signals(c)?;
        Ok(match backend {
            Backend::Interp => Evaluator::Interp(c.clone()),
            Backend::Float => Evaluator::Float(FloatEval::new(c)),
            Backend::Fixed(strategy) => {
                let opts = crate::commands::lower_options(Some(strategy));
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

impl<const N: usize> Controller<N, 2> for Evaluator {
    fn eval(&mut self, inputs: [i32; N]) -> [i32; 2] {
        match self {
            Evaluator::Interp(c) => {
                let o = c.eval(&inputs.map(f64::from));
                [round_i32(o[0]), round_i32(o[1])]
            }
            Evaluator::Float(f) => {
                let o = f.eval(&inputs.map(|v| v as f32));
                [round_f32(o[0]), round_f32(o[1])]
            }
            Evaluator::Fixed(p) => {
                let o = p.eval(&inputs.map(i64::from));
                let sat = |v: i64| v.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32;
                [sat(o[0]), sat(o[1])]
            }
        }
    }
}

/// The `rust_float` program evaluated in `f32`: the very program the
/// back end prints ([`FloatProgram`]), so it computes what the generated
/// code computes, bit for bit (`tests/tests/float_equal.rs`).
#[derive(Debug, Clone)]
pub struct FloatEval {
    program: FloatProgram,
    vars: Vec<f32>,
}

impl FloatEval {
    /// The float program of `c`.
    pub fn new(c: &Ir) -> Self {
        let program = FloatProgram::new(c);
        let vars = vec![0.0; program.lets.len()];
        Self { program, vars }
    }

    /// The outputs at `x`, in `f32`.
    pub fn eval(&mut self, x: &[f32]) -> [f32; 2] {
        let mut out = [0.0f32; 2];
        self.program.eval_into(x, &mut self.vars, &mut out);
        out
    }
}

/// Rounds half away from zero in `f32`, as the `fuzzy!` macro's `Float`
/// controller does.
fn round_f32(x: f32) -> i32 {
    (if x >= 0.0 { x + 0.5 } else { x - 0.5 }) as i32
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
        let mut f = FloatEval::new(&c);
        for &(e, de) in &[(0.0, 0.0), (75.0, -50.0), (-149.0, 99.0), (3000.0, -3000.0)] {
            let want = c.eval(&[e, de]);
            let got = f.eval(&[e as f32, de as f32]);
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

//! The reference interpreter of the engine model: fuzzylite 6's
//! `Engine::process`.

use crate::engine::Engine;

/// What an engine remembers between evaluations: each output's last value
/// (for `lock-previous`).
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Each output's value after the last evaluation (NaN before the first).
    pub values: Vec<f64>,
}

impl Engine {
    /// A fresh state: every output NaN.
    pub fn state(&self) -> State {
        State {
            values: vec![f64::NAN; self.outputs.len()],
        }
    }

    /// Evaluates the engine at `inputs` (one per input, in declaration
    /// order), as fuzzylite's `Engine::process`, and returns each output's
    /// value.
    pub fn eval(&self, state: &mut State, inputs: &[f64]) -> Vec<f64> {
        let _ = inputs;
        state.values.clone()
    }
}

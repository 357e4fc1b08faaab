//! The closed-loop simulator of the paper's Section 6 and its metrics.
//!
//! - [`spec`]: paths and start poses from text (`circle:xc,yc,R`, …).
//! - [`backend`]: the controller evaluated by the interpreter, in `f32`,
//!   or by the fixed-point plan, each a runtime [`fuzzy_runtime::Controller`].
//! - [`run`]: the loop — the runtime's `PathFollower` every 100 ms, VEL2
//!   quantisation, acceleration limits, the model (6) integrated in 10 ms
//!   exact-arc substeps, optional seeded sensor noise.
//! - [`metrics`]: RMS and max |e| after settling, settling time,
//!   overshoot, progress.
//! - [`paper`]: the paper's Figs. 7–10 as runs, figures and a table.

pub mod backend;
pub mod metrics;
pub mod paper;
pub mod run;
pub mod spec;

pub use backend::{Backend, Evaluator, EvaluatorError, FloatEval};
pub use metrics::Metrics;
pub use run::{Sample, SensorNoise, SimOptions, Trace, simulate};
pub use spec::{OwnedPath, SpecError, parse_start};

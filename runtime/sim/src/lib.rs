//! The robot side on a host (`std`), over any [`fuzzy_runtime::Controller`]:
//! no compiler here.
//!
//! - [`robot`]: a virtual Pioneer 3-DX speaking P2OS — the sans-IO
//!   [`robot::VirtualRobot`] and its TCP server ([`robot::serve_tcp`]).
//! - [`closed_loop`]: the closed loop of the paper's Section 6: the
//!   runtime's control step every 100 ms on the model (6).
//! - [`motion`]: how the speeds follow the commands ([`Motion`]: each
//!   wheel ramped, or the MobileRobots simulator's separate translation
//!   and rotation), one implementation for both of the above.
//! - [`metrics`]: RMS and max |e| after settling, settling time,
//!   overshoot, progress.
//! - [`spec`]: paths and start poses from text (`circle:xc,yc,R`, …).
//! - [`rng`]: the seeded generator behind noise and faults.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod closed_loop;
pub mod metrics;
pub mod motion;
pub mod rng;
pub mod robot;
pub mod spec;

pub use closed_loop::{Sample, SensorNoise, SimOptions, Trace, simulate, simulate_with};
pub use metrics::Metrics;
pub use motion::{Drive, Limits, Motion, Setpoint};
pub use rng::Rng;
pub use spec::{OwnedPathSpec, SpecError, outline, parse_path, parse_start};

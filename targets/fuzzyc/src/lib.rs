//! `fuzzyc`, the command line of the fuzzy toolchain, and the one crate
//! that knows everything: the compiler (`fuzzy-dsl`, `fuzzy-targets`), the
//! runtime (`fuzzy-runtime`) and the simulator (`fuzzy-sim`).
//!
//! - [`cli`] and [`commands`]: one module per subcommand, its arguments
//!   beside it; [`values`]: the values several commands share.
//! - [`evaluators`]: the compiler's evaluators (interpreter, float, fixed
//!   point) as runtime [`fuzzy_runtime::Controller`]s, which is how the
//!   simulator and `drive` reach the compiler.
//! - [`paper`]: the paper's Figs. 7–10; [`compare`]: path followers side
//!   by side on training and held-out runs; [`plot`]: the SVG figures;
//!   [`drive`]: the runtime's loop against a robot over P2OS.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod cli;
pub mod commands;
pub mod compare;
pub mod drive;
pub mod evaluators;
pub mod failure;
pub mod fixed;
pub mod fld;
pub mod paper;
pub mod plot;
pub mod tune;
pub mod values;

pub use failure::Failure;

//! The `.fz` fuzzy-controller language.
//!
//! ```text
//!  .fz text ──► syntax::parse ──► check ──► ir::Controller ──► interp (f64 reference)
//! ```
//!
//! [`compile`] runs the whole front end and returns the checked controller
//! with every diagnostic; back ends (in `fuzzy-targets`) take only the
//! [`ir::Controller`] it produces.
//!
//! ```
//! let checked = fuzzy_dsl::compile(r#"
//!     controller demo {
//!         input x: i16 in -100.0 ..= 100.0 { N = ramp(0.0, -100.0) P = ramp(0.0, 100.0) }
//!         output y: i16 { L = -50.0 H = 50.0 }
//!         default y = 0.0;
//!         rules y by x { N: L  P: H }
//!     }
//! "#);
//! let c = checked.controller.expect("no errors");
//! assert_eq!(c.eval(&[50.0]), vec![50.0]);
//! ```
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod check;
pub mod diag;
pub mod engine;
pub mod fis;
pub mod fll;
mod format;
pub mod interp;
pub mod ir;
pub mod limits;
pub mod names;
pub mod syntax;
pub mod tune;

pub use check::{Checked, check, compile};
pub use diag::{Diagnostic, Diagnostics, Num, Severity, Span};
pub use format::Format;

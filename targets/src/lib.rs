//! Lowering and back ends for fuzzy controllers, and the `fuzzyc` command.
//!
//! Every back end takes a checked [`fuzzy_dsl::ir::Controller`], so nothing
//! unchecked can reach an emitter:
//!
//! ```text
//! ir::Controller ──► lower ──► Plan (fixed point: scales, tables, error bound)
//!        │                       ├──► rust_fixed
//!        │                       └──► c
//!        ├──► rust_float
//!        └──► fll (fuzzylite)
//! ```
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod fll;

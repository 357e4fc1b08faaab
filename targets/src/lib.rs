//! Lowering and back ends for fuzzy controllers, and the expansion of `fuzzy!`.
//!
//! Every back end takes a checked [`fuzzy_dsl::ir::Controller`], so nothing
//! unchecked can reach an emitter:
//!
//! ```text
//! ir::Controller ──► lower ──► Plan (fixed point: scales, tables, error bound)
//!        │                       ├──► rust_fixed
//!        │                       └──► c
//!        ├──► float (FloatProgram) ──► rust_float
//!        └──► fll (fuzzylite)
//! ```
//!
//! [`expand`] is the `fuzzy!` macro's expansion. This crate knows no CLI,
//! plot, terminal, serial port or robot: the `fuzzyc` crate wires it to
//! those.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod c;
pub mod expand;
pub mod fll;
pub mod float;
pub mod lower;
pub mod names;
pub mod plan_file;
mod print;
pub mod rust_fixed;
pub mod rust_float;

/// Formats generated Rust with prettyplease.
pub fn format_rust(tokens: proc_macro2::TokenStream) -> String {
    match syn::parse2::<syn::File>(tokens.clone()) {
        Ok(file) => prettyplease::unparse(&file),
        // Generated code always parses; keep the raw tokens rather than lose them.
        Err(_) => tokens.to_string(),
    }
}

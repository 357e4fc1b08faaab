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
//!
//! Around them: [`sim`], the closed-loop simulator of the paper's Section 6
//! (the runtime's path follower on the model (6)), [`plot`] for its figures,
//! and [`drive`], the same loop against a robot over P2OS; these three, and
//! the command, come with the `cli` feature (on by default; `fuzzy!` builds
//! without it).
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod c;
#[cfg(feature = "cli")]
pub mod drive;
pub mod expand;
pub mod fll;
pub mod lower;
pub mod names;
pub mod plan_file;
#[cfg(feature = "cli")]
pub mod plot;
pub mod rust_fixed;
pub mod rust_float;
#[cfg(feature = "cli")]
pub mod sim;

/// Formats generated Rust with prettyplease.
pub fn format_rust(tokens: proc_macro2::TokenStream) -> String {
    match syn::parse2::<syn::File>(tokens.clone()) {
        Ok(file) => prettyplease::unparse(&file),
        // Generated code always parses; keep the raw tokens rather than lose them.
        Err(_) => tokens.to_string(),
    }
}

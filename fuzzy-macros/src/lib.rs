//! The `fuzzy!` proc macro: a `.fz` controller compiled into a Rust module,
//! inline or from a file.
//!
//! ```ignore
//! fuzzy_macros::fuzzy!(file = "examples/p3dx.fz");   // relative to CARGO_MANIFEST_DIR
//! let out = p3dx::eval(p3dx::Inputs { e: 120, de: -30 });
//! ```
//!
//! The macro is a thin driver: parsing, checking, lowering and code
//! generation live in `fuzzy-dsl` and `fuzzy-targets`
//! (`fuzzy_targets::expand::expand`). The generated module uses
//! `::fuzzy_runtime::Controller`, so the calling crate depends on
//! `fuzzy-runtime`.
#![forbid(unsafe_code)]

use proc_macro::TokenStream;

/// Compiles a fuzzy controller into a module named after it, holding the
/// fixed-point `eval` (with its `Inputs`/`Outputs` in the carrier types), the
/// `f32` `float::eval`, and `Fixed`/`Float`, which implement
/// `fuzzy_runtime::Controller`.
///
/// `fuzzy! { controller name { ... } }` takes the `.fz` text inline;
/// `fuzzy!(file = "path.fz")` reads it relative to `CARGO_MANIFEST_DIR`;
/// `strategy = inline | table` chooses the fixed-point strategy.
#[proc_macro]
pub fn fuzzy(input: TokenStream) -> TokenStream {
    fuzzy_targets::expand::expand(input.into()).into()
}

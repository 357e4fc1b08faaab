//! The `fuzzy!` proc macro: a fuzzy controller (`.fz`, fuzzylite's FLL or
//! MATLAB's FIS) compiled into a Rust module, inline or from a file.
//!
//! ```ignore
//! fuzzy_macros::fuzzy!(file = "examples/p3dx.fz");   // relative to CARGO_MANIFEST_DIR
//! let out = p3dx::eval(p3dx::Inputs { e: 120, de: -30 });
//! ```
//!
//! The macro is a thin driver: parsing, checking, lowering and code
//! generation live in `fuzzy-dsl` and `fuzzy-targets`
//! (`fuzzy_targets::expand::expand`). This crate is the only dependency a
//! caller needs; one that also depends on `fuzzy-runtime` gets the
//! `Controller` impls as well.
#![forbid(unsafe_code)]

use proc_macro::TokenStream;

/// Compiles a fuzzy controller into a module named after it, holding the
/// fixed-point `eval` (with its `Inputs`/`Outputs` in the carrier types) and
/// the `f32` `float::eval`.
///
/// ```ignore
/// fuzzy!(file = "p3dx.fz");                                 // relative to CARGO_MANIFEST_DIR
/// fuzzy!(file = "p3dx.fz", strategy = table, module = p3dx_table);
/// fuzzy! { controller steer { ... } }                       // the .fz text inline
/// fuzzy! { strategy = table, module = steer_table; controller steer { ... } }
/// ```
///
/// Options, `key = value` separated by commas, are the same in both forms
/// (inline, they come before the controller and end with `;`):
/// - `file = "path.fz"` (file form only): the controller's file, relative to
///   `CARGO_MANIFEST_DIR`; a `.fll` (fuzzylite) or `.fis` (MATLAB) file is
///   read as such;
/// - `strategy = inline | table | auto`: the fixed-point strategy (default: the
///   controller's `strategy`, else inline for the fixed-point class, and for
///   an engine outside it the table for one or two inputs, inline for more);
/// - `module = name`: the module's name (default: the controller's, in
///   snake case);
/// - `default = 0.0`: every output's value where no rule fires, for an
///   engine whose outputs default to NaN (fuzzylite's usual default), which
///   no integer code stands for.
///
/// An unknown or repeated option is an error under it.
///
/// **Engines outside the fixed-point class** (Mamdani, Takagi–Sugeno and
/// Tsukamoto engines with any terms, norms, hedges and defuzzifiers, as
/// fuzzylite defines them) compile to fixed point over integer codes of
/// their variables (declared in `.fz` with `as lo ..= hi`, else chosen by
/// the compiler): `eval` takes each input's code and returns each output's
/// code, and its docs say how to encode and decode them and bound the error
/// end to end. Such a module has no `float` module and no `Float`: the `f32`
/// back end takes the fixed-point class only. An engine no strategy takes is
/// an error naming why.
///
/// **Plan files.** Choosing the table density and proving the error bound
/// (every integer input against the reference interpreter) is slow in an
/// unoptimised proc macro. In the file form, a plan file beside the `.fz`
/// (`p3dx.fz` → `p3dx.plan`, written by `fuzzy_targets::plan_file::prepare`)
/// records both; the macro uses an entry only if it matches the source text,
/// the options and the compiler version, and the program lowered with its
/// choices is the very one it measured. Otherwise it searches and measures
/// itself. The module's docs state the bound, how it was obtained, and
/// whether it came from the plan file.
///
/// **The runtime.** If the calling crate depends on `fuzzy-runtime` (under
/// any name), the module also has `Fixed` and `Float` (`Fixed` alone for
/// an engine outside the class), which implement
/// `fuzzy_runtime::Controller<N, M>` (inputs and outputs as `i32` arrays);
/// otherwise they are not generated.
#[proc_macro]
pub fn fuzzy(input: TokenStream) -> TokenStream {
    fuzzy_targets::expand::expand(input.into()).into()
}

//! Parsing: `.fz` text to the syntax tree ([`ast`]), with spans.

pub mod ast;
mod parse;

pub use parse::parse;
mod write;

pub use write::{WriteError, same_engine, without_spans, write};

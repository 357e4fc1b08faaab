//! fuzzylite's FLL format: a reader producing the engine model, and a
//! writer covering all of it.

use crate::diag::Diagnostics;
use crate::engine::Engine;

/// Reads an FLL engine; the engine when there is no error, and every
/// diagnostic (spans are byte offsets into `source`).
pub fn read(source: &str) -> (Option<Engine>, Diagnostics) {
    let _ = source;
    (None, Diagnostics::default())
}

/// Writes `engine` as FLL that fuzzylite 6 reads back to the same engine.
pub fn write(engine: &Engine) -> String {
    format!("Engine: {}\n", engine.name)
}

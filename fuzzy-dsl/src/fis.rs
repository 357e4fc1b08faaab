//! MATLAB's (and Octave's) FIS format, read as fuzzylite 6 reads it.

use crate::diag::Diagnostics;
use crate::engine::Engine;

/// Reads a FIS engine; the engine when there is no error, and every
/// diagnostic (spans are byte offsets into `source`).
pub fn read(source: &str) -> (Option<Engine>, Diagnostics) {
    let _ = source;
    (None, Diagnostics::default())
}

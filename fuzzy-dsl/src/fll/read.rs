//! Reading FLL.

use crate::diag::Diagnostics;
use crate::engine::Engine;

/// Reads an FLL engine; the engine when there is no error, and every
/// diagnostic (spans are byte offsets into `source`).
pub fn read(source: &str) -> (Option<Engine>, Diagnostics) {
    let _ = source;
    (None, Diagnostics::default())
}

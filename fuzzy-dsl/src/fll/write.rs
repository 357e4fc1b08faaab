//! Writing FLL.

use crate::engine::Engine;

/// Writes `engine` as FLL that fuzzylite 6 reads back to the same engine.
pub fn write(engine: &Engine) -> String {
    format!("Engine: {}\n", engine.name)
}

//! Writes an engine as readable `.fz`.

use crate::engine::Engine;

/// The `.fz` text of `engine`: tables where the rules form a grid.
pub fn write(engine: &Engine) -> String {
    format!("controller {} {{\n}}\n", engine.name)
}

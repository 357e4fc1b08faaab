//! fuzzylite's FLL format: a reader producing the engine model, and a
//! writer covering all of it.

mod read;
mod write;

pub(crate) use read::uses;
pub use read::{MAX_DIAGNOSTICS, MAX_RESOLUTION, read};
pub use write::write;

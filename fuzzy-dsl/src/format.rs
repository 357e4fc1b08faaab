//! The formats a controller is read from, chosen by the file's extension.

use std::path::Path;

use crate::check::Checked;

/// A controller's source format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    /// This toolchain's `.fz`.
    Fz,
    /// fuzzylite's FLL (`.fll`).
    Fll,
    /// MATLAB's or Octave's FIS (`.fis`).
    Fis,
}

impl Format {
    /// Every format.
    pub const ALL: [Format; 3] = [Format::Fz, Format::Fll, Format::Fis];

    /// The file extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Fz => "fz",
            Format::Fll => "fll",
            Format::Fis => "fis",
        }
    }

    /// The format of `path`, by its extension (any case); `None` for an
    /// extension that names none.
    pub fn from_path(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Format::ALL.into_iter().find(|f| f.extension() == ext)
    }

    /// Reads and checks `source` in this format: the engine, the
    /// fixed-point controller where the engine is in its class, and every
    /// diagnostic.
    pub fn read(self, source: &str) -> Checked {
        match self {
            Format::Fz => crate::compile(source),
            Format::Fll => Checked::from_engine(crate::fll::read(source)),
            Format::Fis => Checked::from_engine(crate::fis::read(source)),
        }
    }
}

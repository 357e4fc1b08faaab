//! The table strategy (in progress).

use fuzzy_dsl::ir::Controller;

use super::{LowerError, LowerOptions, Plan};

/// How one output's table entries encode its values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EntryFormat {
    /// The entry type.
    pub ty: super::Ty,
    /// Value = offset + entry · 2^-shift.
    pub offset: i64,
    /// Fraction bits of an entry.
    pub shift: u32,
}

/// The grid of a table plan.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Sub-cells per breakpoint cell on every axis.
    pub density: u32,
}

/// The table strategy.
pub(super) fn lower(_c: &Controller, _opts: &LowerOptions) -> Result<Plan, LowerError> {
    Err(LowerError::Unsupported("table".into()))
}

/// `(density, bytes, max error)` for each density.
pub fn table_tradeoff(_c: &Controller, _d: &[u32]) -> Vec<(u32, usize, f64)> {
    vec![]
}

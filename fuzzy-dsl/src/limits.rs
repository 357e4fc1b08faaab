//! Limits on the size of a controller, enforced by the parser and the check
//! pass with a clear error. They keep generated code small and every
//! exhaustive analysis finite; raise them here if a controller needs more.

/// Largest source accepted, in bytes.
pub const MAX_SOURCE_BYTES: usize = 1 << 20;
/// Deepest nesting of brackets (`(`, `{`, `[`) in the source.
pub const MAX_NESTING: usize = 32;
/// Longest name (of a constant, variable, term, shape or table cell), in
/// bytes: suggestions for a misspelt name compare it with every known one.
pub const MAX_NAME_BYTES: usize = 64;
/// Most operators (`+ - * /` and unary minus) in one expression, counting
/// those inside its brackets: it bounds the depth of the expression tree, so
/// that no pass over it can exhaust the stack.
pub const MAX_EXPR_OPS: usize = 256;
/// Most constants in one controller.
pub const MAX_CONSTS: usize = 256;
/// Most inputs.
pub const MAX_INPUTS: usize = 8;
/// Most outputs.
pub const MAX_OUTPUTS: usize = 8;
/// Most terms of one input or output.
pub const MAX_TERMS: usize = 32;
/// Most rules, counting each non-empty table cell as one.
pub const MAX_RULES: usize = 1024;
/// Most cells in one rule table (rows × columns).
pub const MAX_TABLE_CELLS: usize = 1024;
/// Most cells an integral defuzzifier (Centroid, Bisector, …) divides an
/// output's range into: each evaluation costs this many memberships per
/// activated term.
pub const MAX_RESOLUTION: u32 = 100_000;
/// Most points of a Discrete term.
pub const MAX_POINTS: usize = 1024;
/// Most rule blocks of an engine.
pub const MAX_BLOCKS: usize = 64;

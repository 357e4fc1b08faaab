//! Lowering and back ends.

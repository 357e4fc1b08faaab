//! The `fuzzy!` proc macro.

//! The fixed-point Rust back end (in progress).

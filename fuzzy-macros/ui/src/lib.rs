//! Empty: the crate holds the `fuzzy!` macro's trybuild UI tests
//! (`tests/ui.rs`, cases in `ok/` and `err/`).

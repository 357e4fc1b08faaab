//! Cross-crate golden tests of the fuzzy toolchain: see the files under `tests/`.

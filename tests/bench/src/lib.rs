//! Host benchmarks of the paper's controller: the benchmark itself is
//! `benches/eval.rs` (`cargo bench --manifest-path tests/bench/Cargo.toml`,
//! run by `scripts/bench.sh`); this library is empty.
#![forbid(unsafe_code)]

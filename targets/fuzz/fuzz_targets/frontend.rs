//! The whole compiler on arbitrary text: parse, check, the diagnostics
//! rendered, then every back end. Nothing may panic; a controller that
//! `check` accepts either lowers with each strategy or is refused with a
//! typed error ([`LowerError`]), and a plan either prints or is refused
//! with an [`EmitError`](fuzzy_targets::rust_fixed::EmitError).
//!
//! Bounded per input: sources over 16 KiB are skipped (the parser's own
//! limits are tested by the hostile corpus), the error bound is measured
//! exhaustively only on domains of at most 4,096 points and otherwise on
//! 512 random points, the table strategy is given its smallest density
//! rather than searching for the one that meets the tolerance, and the work
//! of lowering is capped at 10⁷ evaluation steps (a larger job is refused
//! with `LowerError::Cost` before it starts, which is itself exercised).
#![no_main]

use fuzzy_targets::lower::{self, LowerOptions, Strategy};
use libfuzzer_sys::fuzz_target;

/// Largest source tried, bytes.
const MAX_LEN: usize = 16 << 10;

fuzz_target!(|data: &[u8]| {
    if data.len() > MAX_LEN {
        return;
    }
    let Ok(source) = std::str::from_utf8(data) else {
        return;
    };
    let checked = fuzzy_dsl::compile(source);
    let _ = checked.diagnostics.render("fuzz.fz", source, false);
    let Some(c) = checked.controller else {
        // A valid file outside the fixed-point class has an engine and the
        // reason it has no controller.
        assert!(
            checked.diagnostics.has_errors()
                || (checked.engine.is_some() && checked.unsupported.is_some()),
            "a controller refused without an error or a reason"
        );
        return;
    };
    let _ = fuzzy_targets::fll::emit(&c);
    let _ = fuzzy_targets::rust_float::try_emit(&c, &Default::default());
    for strategy in Strategy::ALL {
        let opts = LowerOptions {
            strategy: Some(strategy),
            density: (strategy == Strategy::Table).then_some(2),
            max_exhaustive: 1 << 12,
            samples: 512,
            max_work: 10_000_000,
            ..LowerOptions::default()
        };
        // A typed refusal is a clean answer; only a panic is a failure.
        let Ok(plan) = lower::lower(&c, &opts) else {
            continue;
        };
        let _ = fuzzy_targets::rust_fixed::emit(&plan, &Default::default());
        let _ = fuzzy_targets::c::emit(&plan, "fuzz.fz");
    }
});

//! The FLL and FIS readers (and `.fz`'s) on arbitrary text. The first byte
//! picks the format (0: FLL, 1: FIS, 2: `.fz`), the rest is the source.
//! Nothing may panic; an engine that is read is evaluated at its inputs'
//! range ends, midpoints and NaN (state carried, as over an FLD file), and
//! written as FLL and as `.fz`, and the FLL it writes must read back
//! without error.
#![no_main]

use fuzzy_dsl::Format;
use libfuzzer_sys::fuzz_target;

/// Largest source tried, bytes.
const MAX_LEN: usize = 16 << 10;

fuzz_target!(|data: &[u8]| {
    let Some((&pick, rest)) = data.split_first() else {
        return;
    };
    if rest.len() > MAX_LEN {
        return;
    }
    let Ok(source) = std::str::from_utf8(rest) else {
        return;
    };
    let format = [Format::Fll, Format::Fis, Format::Fz][usize::from(pick % 3)];
    let checked = format.read(source);
    let _ = checked.diagnostics.render("fuzz", source, false);
    let Some(engine) = checked.engine else {
        assert!(
            checked.diagnostics.has_errors(),
            "an engine refused without an error"
        );
        return;
    };
    let mut state = engine.state();
    let points: [fn((f64, f64)) -> f64; 4] = [
        |(lo, _)| lo,
        |(lo, hi)| lo / 2.0 + hi / 2.0,
        |(_, hi)| hi,
        |_| f64::NAN,
    ];
    for at in points {
        let x: Vec<f64> = engine.inputs.iter().map(|i| at(i.range)).collect();
        let _ = engine.eval(&mut state, &x);
    }
    let fll = fuzzy_dsl::fll::write(&engine);
    let again = Format::Fll.read(&fll);
    assert!(
        again.engine.is_some(),
        "the FLL written does not read back:\n{fll}\n{}",
        again.diagnostics.render("written.fll", &fll, false)
    );
    let _ = fuzzy_dsl::syntax::write(&engine);
});

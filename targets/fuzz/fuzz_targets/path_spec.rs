//! The simulator's command-line geometry on arbitrary text: `--path`
//! (`circle:…`, `ellipse:…`), `--start` and the polyline CSV reader.
//! Nothing may panic, whatever parses is finite, and a byte-order mark
//! at the top of a CSV changes nothing.
//!
//! `polyline:FILE` and `arcs:FILE` name files; they are not opened here
//! (the reader is fuzzed on the file's text directly, by `parse_points`).
#![no_main]

use fuzzy_sim::spec;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if data.len() > 64 << 10 {
        return;
    }
    let text = String::from_utf8_lossy(data);
    // The first line as a --path and a --start, the whole text as a CSV.
    let first = text.lines().next().unwrap_or("");
    if !first.starts_with("polyline:")
        && !first.starts_with("arcs:")
        && let Ok(path) = spec::parse_path(first)
    {
        let _ = spec::outline(&path, 64);
    }
    if let Ok(pose) = spec::parse_start(first) {
        assert!(
            pose.x.is_finite() && pose.y.is_finite() && pose.phi.is_finite(),
            "--start {first:?} parsed to {pose:?}"
        );
    }
    let parsed = spec::parse_points(&text);
    if let Ok((points, _closed)) = &parsed {
        for &(x, y) in points {
            assert!(
                x.is_finite() && y.is_finite(),
                "a polyline point ({x}, {y})"
            );
        }
    }
    // A UTF-8 byte-order mark at the top (which editors on Windows write)
    // changes nothing: the same points, or an error either way.
    if !text.starts_with('\u{feff}') {
        let marked = spec::parse_points(&format!("\u{feff}{text}"));
        assert_eq!(
            marked.as_ref().ok(),
            parsed.as_ref().ok(),
            "a byte-order mark changed the points of {text:?}"
        );
    }
});

//! What the tests of fuzzylite's installed examples share: where they are,
//! running `fuzzyc` and fuzzylite, reading FLD.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub const EXAMPLES: &str = "/usr/share/doc/fuzzylite/examples";

pub fn fuzzyc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fuzzyc"))
        .args(args)
        .env("NO_COLOR", "1")
        .output()
        .expect("run fuzzyc")
}

/// Runs fuzzylite; panics if it is missing or writes nothing (it exits 0
/// even when it cannot read its input).
pub fn fuzzylite(args: &[&str], out: &Path) {
    let _ = std::fs::remove_file(out);
    let run = Command::new("fuzzylite")
        .args(args)
        .arg("-o")
        .arg(out)
        .output()
        .expect(
            "fuzzylite is not installed (Debian package `fuzzylite`; scripts/test.sh installs it)",
        );
    let written = std::fs::metadata(out).map(|m| m.len() > 0).unwrap_or(false);
    assert!(
        run.status.success() && written,
        "fuzzylite {args:?} wrote nothing: {}{}",
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr)
    );
}

pub fn ok(o: &Output, what: &str) {
    assert!(
        o.status.success(),
        "{what}: {}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// An FLD file: its column names and rows.
pub fn fld(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header = lines.next().expect("a header");
    let names = header
        .trim_start_matches('#')
        .split_whitespace()
        .map(String::from)
        .collect();
    let rows = lines
        .map(|l| {
            l.split_whitespace()
                .map(|w| {
                    w.parse::<f64>()
                        .unwrap_or_else(|_| panic!("{}: `{w}`", path.display()))
                })
                .collect()
        })
        .collect();
    (names, rows)
}

/// The examples with reference data, as paths without the extension.
pub fn engines() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let entries = std::fs::read_dir(dir).unwrap_or_else(|e| {
            panic!(
                "{}: {e}: install Debian's `fuzzylite` package (scripts/test.sh does)",
                dir.display()
            )
        });
        for entry in entries {
            let path = entry.unwrap().path();
            if path.is_dir() {
                if path.file_name().is_some_and(|n| n != "original") {
                    walk(&path, out);
                }
            } else if path.extension().is_some_and(|e| e == "fld") {
                out.push(path.with_extension(""));
            }
        }
    }
    let mut v = Vec::new();
    walk(Path::new(EXAMPLES), &mut v);
    v.sort();
    v
}

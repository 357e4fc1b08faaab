//! The committed plan files (`examples/NAME.plan` beside every
//! `examples/NAME.fz`) are current: each equals, byte for byte, what
//! `fuzzy_targets::plan_file::prepare` writes now (the full density search
//! and exhaustive measurement, for both strategies). A stale one would only
//! make `fuzzy!` slow (it ignores stale entries), so this test is what keeps
//! the builds of the firmware and the tests fast.
//!
//! Regenerate after a deliberate change, and review the diff:
//! `FUZZY_PLAN_UPDATE=1 cargo test -p fuzzy-tests --test plan_files`.

use std::path::PathBuf;

use fuzzy_targets::plan_file::{self, PlanFile};

fn examples() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "fz"))
        .collect();
    v.sort();
    v
}

#[test]
fn committed_plan_files_are_current() {
    let update = std::env::var_os("FUZZY_PLAN_UPDATE").is_some();
    let mut stale = vec![];
    let fz = examples();
    assert!(fz.len() >= 4, "the examples are missing: {fz:?}");
    for path in fz {
        let source = std::fs::read_to_string(&path).unwrap();
        let c = fuzzy_dsl::compile(&source).controller.unwrap();
        let file = plan_file::prepare(&source, &c).unwrap();
        let text = file.render();
        assert_eq!(PlanFile::parse(&text).unwrap(), file);
        let plan_path = plan_file::path_for(&path);
        if update {
            std::fs::write(&plan_path, &text).unwrap();
            continue;
        }
        let committed = std::fs::read_to_string(&plan_path).unwrap_or_default();
        if committed != text {
            stale.push(plan_path.display().to_string());
        }
    }
    assert!(
        stale.is_empty(),
        "stale or missing plan files {stale:?}: regenerate them with \
         `FUZZY_PLAN_UPDATE=1 cargo test -p fuzzy-tests --test plan_files` and review the diff"
    );
}

#[test]
fn committed_entries_are_the_ones_the_macro_uses() {
    // Each entry matches the source's key and lowers, with its recorded
    // choices, to the program it measured: what `fuzzy!` checks.
    for path in examples() {
        let source = std::fs::read_to_string(&path).unwrap();
        let c = fuzzy_dsl::compile(&source).controller.unwrap();
        let Ok(text) = std::fs::read_to_string(plan_file::path_for(&path)) else {
            continue; // reported by the test above
        };
        let file = PlanFile::parse(&text).unwrap();
        for e in &file.entries {
            let opts = fuzzy_targets::lower::LowerOptions {
                strategy: Some(e.strategy),
                ..Default::default()
            };
            let (_, source) = plan_file::lower(&source, &c, &opts, Some(&file)).unwrap();
            assert_eq!(
                source,
                plan_file::Source::Recorded,
                "{}: {:?}",
                path.display(),
                e.strategy
            );
        }
    }
}

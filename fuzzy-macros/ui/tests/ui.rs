//! trybuild UI tests of the `fuzzy!` macro: `ok/` must build and run,
//! `err/` must fail with the `.stderr` beside each file (the caret under
//! the offending token). Regenerate after a deliberate change with
//! `TRYBUILD=overwrite cargo test -p fuzzy-macros-ui --test ui` and review the
//! diff.

#[test]
fn ui() {
    let t = trybuild::TestCases::new();
    t.pass("ok/*.rs");
    t.compile_fail("err/*.rs");
}

//! Snapshots of the generated code for the paper's controller, so a review
//! shows what users get. Behaviour is tested elsewhere (golden_rust.rs,
//! c_backend.rs); these catch every change of text. After a deliberate
//! change: `cargo insta review` (or `INSTA_UPDATE=always cargo test -p
//! fuzzy-tests --test snapshots`) and read the diff.

use fuzzy_targets::lower::{self, LowerOptions, Strategy};

fn paper() -> fuzzy_dsl::ir::Controller {
    fuzzy_dsl::compile(include_str!("../../examples/p3dx.fz"))
        .controller
        .unwrap()
}

fn plan(strategy: Strategy) -> lower::Plan {
    lower::lower(
        &paper(),
        &LowerOptions {
            strategy: Some(strategy),
            ..LowerOptions::default()
        },
    )
    .unwrap()
}

#[test]
fn rust_float() {
    insta::assert_snapshot!(fuzzy_targets::rust_float::emit(
        &paper(),
        &Default::default()
    ));
}

#[test]
fn rust_fixed_inline() {
    insta::assert_snapshot!(
        fuzzy_targets::rust_fixed::emit(&plan(Strategy::Inline), &Default::default()).unwrap()
    );
}

#[test]
fn rust_fixed_table() {
    insta::assert_snapshot!(
        fuzzy_targets::rust_fixed::emit(&plan(Strategy::Table), &Default::default()).unwrap()
    );
}

#[test]
fn c_inline() {
    let f = fuzzy_targets::c::emit(&plan(Strategy::Inline), "examples/p3dx.fz");
    insta::assert_snapshot!(format!(
        "// {}\n{}\n// {}\n{}",
        f.header_name, f.header, f.source_name, f.source
    ));
}

#[test]
fn c_table() {
    let f = fuzzy_targets::c::emit(&plan(Strategy::Table), "examples/p3dx.fz");
    insta::assert_snapshot!(format!(
        "// {}\n{}\n// {}\n{}",
        f.header_name, f.header, f.source_name, f.source
    ));
}

#[test]
fn fll() {
    insta::assert_snapshot!(fuzzy_targets::fll::emit(&paper()));
}

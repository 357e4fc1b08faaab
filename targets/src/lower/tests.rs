//! Tests of the lowering against the interpreter.

use super::*;

pub(crate) fn p3dx() -> Controller {
    let src = include_str!("../../../examples/p3dx.fz");
    fuzzy_dsl::compile(src).controller.expect("p3dx checks")
}

pub(crate) fn compile(src: &str) -> Controller {
    let c = fuzzy_dsl::compile(src);
    c.controller.expect("test controller checks")
}

#[test]
fn inline_p3dx_exhaustive_within_half_unit() {
    let c = p3dx();
    let plan = lower(
        &c,
        &LowerOptions {
            strategy: Some(Strategy::Inline),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(plan.bound.method, Method::Exhaustive);
    assert_eq!(plan.bound.points, 2001 * 1001);
    println!(
        "inline p3dx: {:?} {} ops: {}",
        plan.bound,
        plan.summary,
        plan.ops()
    );
    assert!(plan.bound.max() <= 0.5 + TOLERANCE_SLACK);
    assert_eq!(plan.ops().divs, 2);
    assert_eq!(plan.table_bytes(), 0);
}

#[test]
fn table_p3dx_meets_six_in_a_kib() {
    let c = p3dx();
    let opts = LowerOptions {
        strategy: Some(Strategy::Table),
        tolerance: Some(6.0),
        ..Default::default()
    };
    let plan = lower(&c, &opts).unwrap();
    println!(
        "table p3dx: {:?}\n{}\nops: {}\nbytes {}",
        plan.bound,
        plan.summary,
        plan.ops(),
        plan.table_bytes()
    );
    assert_eq!(plan.bound.method, Method::Exhaustive);
    assert!(plan.bound.max() <= 6.0);
    assert!(plan.table_bytes() <= 1024);
    assert_eq!(plan.ops().divs, 0);
    for (d, b, e) in table_tradeoff(&c, &[2, 4, 5, 6, 8, 16]).unwrap() {
        println!("density {d}: {b} bytes, max error {e:.3}");
    }
}

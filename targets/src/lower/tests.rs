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

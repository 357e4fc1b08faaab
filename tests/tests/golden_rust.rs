//! The generated Rust, through the macro, against the plan and the
//! interpreter: the fixed-point `eval` equals `Plan::eval` bit for bit and
//! stays within its stated bound of the interpreter, which the test
//! recomputes; the float `eval` is within 1e-5 relative.

use fuzzy_targets::lower::{self, LowerOptions, Strategy};

fuzzy_macros::fuzzy!(
    file = "../examples/p3dx.fz",
    strategy = inline,
    module = p3dx_inline
);
fuzzy_macros::fuzzy!(
    file = "../examples/p3dx.fz",
    strategy = table,
    module = p3dx_table
);

fn paper() -> fuzzy_dsl::ir::Controller {
    fuzzy_dsl::compile(include_str!("../../examples/p3dx.fz"))
        .controller
        .unwrap()
}

/// Every 7th integer of each range, the range ends and a few values beyond.
fn points() -> Vec<(i16, i16)> {
    let axis = |lo: i16, hi: i16| -> Vec<i16> {
        let mut v: Vec<i16> = (lo..=hi).step_by(7).collect();
        v.extend([
            lo,
            hi,
            lo - 300,
            hi + 300,
            i16::MIN,
            i16::MAX,
            -150,
            150,
            -100,
            100,
            0,
            1,
            -1,
        ]);
        v
    };
    let (es, ds) = (axis(-1000, 1000), axis(-500, 500));
    es.iter()
        .flat_map(|&e| ds.iter().map(move |&d| (e, d)))
        .collect()
}

fn check(strategy: Strategy, eval: impl Fn(i16, i16) -> (i16, i16)) {
    let c = paper();
    let plan = lower::lower(
        &c,
        &LowerOptions {
            strategy: Some(strategy),
            ..LowerOptions::default()
        },
    )
    .unwrap();
    let mut worst = [0.0f64; 2];
    for (e, d) in points() {
        let (l, r) = eval(e, d);
        assert_eq!(
            vec![l as i64, r as i64],
            plan.eval(&[e as i64, d as i64]),
            "at e={e}, de={d}"
        );
        let want = c.eval(&[e as f64, d as f64]);
        for (k, got) in [l, r].into_iter().enumerate() {
            worst[k] = worst[k].max((got as f64 - want[k]).abs());
        }
    }
    for (w, e) in worst.iter().zip(&plan.bound.errors) {
        assert!(
            *w <= e.max + 1e-9,
            "{strategy:?}: {w} above the bound {}",
            e.max
        );
    }
    println!(
        "{strategy:?}: max error on the grid {worst:?}, stated {:?}",
        plan.bound.errors.iter().map(|e| e.max).collect::<Vec<_>>()
    );
}

#[test]
fn fixed_inline_equals_the_plan_within_its_bound() {
    check(Strategy::Inline, |e, de| {
        let o = p3dx_inline::eval(p3dx_inline::Inputs { e, de });
        (o.v_l, o.v_r)
    });
}

#[test]
fn fixed_table_equals_the_plan_within_its_bound() {
    check(Strategy::Table, |e, de| {
        let o = p3dx_table::eval(p3dx_table::Inputs { e, de });
        (o.v_l, o.v_r)
    });
}

#[test]
fn float_is_within_1e_5_relative() {
    let c = paper();
    for (e, d) in points() {
        let o = p3dx_inline::float::eval(p3dx_inline::float::Inputs {
            e: e as f32,
            de: d as f32,
        });
        let want = c.eval(&[e as f64, d as f64]);
        for (got, want) in [o.v_l, o.v_r].into_iter().zip(want) {
            let rel = (got as f64 - want).abs() / want.abs().max(1.0);
            assert!(rel < 1e-5, "at e={e}, de={d}: {got} vs {want}");
        }
    }
}

#[test]
fn the_controller_trait_drives_both() {
    use fuzzy_runtime::Controller;
    let mut fixed = p3dx_table::Fixed;
    let mut float = p3dx_inline::Float;
    // Saturated inputs: e far outside, de far inside: clamped to e = 1000 (P), de = -500 (N): LM.
    assert_eq!(fixed.eval([1_000_000, -1_000_000]), [100, 200]);
    assert_eq!(float.eval([1_000_000, -1_000_000]), [100, 200]);
}

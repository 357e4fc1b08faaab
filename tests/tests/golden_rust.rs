//! The generated Rust, through the macro, for every controller under
//! `examples/` and both strategies: the fixed-point code equals `Plan::eval`
//! bit for bit, and the largest error of the generated code against the
//! interpreter, recomputed here over every integer input of the declared
//! ranges, is exactly the bound the plan states. The float code is within
//! 1e-5 relative of the interpreter.

use fuzzy_runtime::Controller as _;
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
fuzzy_macros::fuzzy!(
    file = "../examples/p3dx-5x5.fz",
    strategy = inline,
    module = fine_inline
);
fuzzy_macros::fuzzy!(
    file = "../examples/p3dx-5x5.fz",
    strategy = table,
    module = fine_table
);
fuzzy_macros::fuzzy!(
    file = "../examples/avoid.fz",
    strategy = inline,
    module = avoid_inline
);
fuzzy_macros::fuzzy!(
    file = "../examples/avoid.fz",
    strategy = table,
    module = avoid_table
);
fuzzy_macros::fuzzy!(
    file = "../examples/p3dx-corrected.fz",
    strategy = inline,
    module = fixed_inline
);
fuzzy_macros::fuzzy!(
    file = "../examples/p3dx-bias.fz",
    strategy = inline,
    module = bias_inline
);
fuzzy_macros::fuzzy!(
    file = "../examples/p3dx-bias.fz",
    strategy = table,
    module = bias_table
);
fuzzy_macros::fuzzy!(
    file = "../examples/p3dx-corrected.fz",
    strategy = table,
    module = fixed_table
);
fuzzy_macros::fuzzy!(
    file = "../examples/p3dx-tuned.fz",
    strategy = inline,
    module = tuned_inline
);
fuzzy_macros::fuzzy!(
    file = "../examples/p3dx-integral.fz",
    strategy = inline,
    module = integral_inline
);

// Inputs named like the float code's own bindings and parameter: each
// must read its own value (`d0_0` shadowed a degree and returned 0).
fuzzy_macros::fuzzy! {
    module = clash;
    controller clash {
        input d0_0: i16 in 0.0 ..= 100.0 { L = ramp(100.0, 0.0) H = ramp(0.0, 100.0) }
        input inputs: i16 in 0.0 ..= 100.0 { A = ramp(0.0, 100.0) }
        input z0: i16 in 0.0 ..= 100.0 { B = ramp(0.0, 100.0) }
        input den0: i16 in 0.0 ..= 100.0 { C = ramp(0.0, 100.0) }
        output y: i16 in 0.0 ..= 100.0 { P = 0.0 Q = 100.0 }
        default y = 0.0;
        if d0_0 is L then y is P;
        if d0_0 is H and inputs is A and z0 is B and den0 is C then y is Q;
    }
}

#[test]
fn inputs_named_like_generated_bindings_read_their_own_values() {
    let c = fuzzy_dsl::compile(
        "controller clash { input d0_0: i16 in 0.0 ..= 100.0 { L = ramp(100.0, 0.0) \
         H = ramp(0.0, 100.0) } input inputs: i16 in 0.0 ..= 100.0 { A = ramp(0.0, 100.0) } \
         input z0: i16 in 0.0 ..= 100.0 { B = ramp(0.0, 100.0) } \
         input den0: i16 in 0.0 ..= 100.0 { C = ramp(0.0, 100.0) } \
         output y: i16 in 0.0 ..= 100.0 { P = 0.0 Q = 100.0 } default y = 0.0; \
         if d0_0 is L then y is P; \
         if d0_0 is H and inputs is A and z0 is B and den0 is C then y is Q; }",
    )
    .controller
    .unwrap();
    for (x, want) in [(100.0f32, 100.0f32), (50.0, 50.0), (0.0, 0.0)] {
        let o = clash::float::eval(clash::float::Inputs {
            d0_0: x,
            inputs: 100.0,
            z0: 100.0,
            den0: 100.0,
        });
        let reference = c.eval(&[x as f64, 100.0, 100.0, 100.0])[0] as f32;
        assert!(
            (o.y - want).abs() < 1e-4 && (reference - want).abs() < 1e-4,
            "{x}: {}",
            o.y
        );
        let f = clash::eval(clash::Inputs {
            d0_0: x as i16,
            inputs: 100,
            z0: 100,
            den0: 100,
        });
        assert_eq!(f.y as f32, want, "{x}");
    }
}

/// The examples this file covers; a new `.fz` under `examples/` must be added.
const COVERED: [&str; 7] = [
    "avoid.fz",
    "p3dx-5x5.fz",
    "p3dx-bias.fz",
    "p3dx-corrected.fz",
    "p3dx-integral.fz",
    "p3dx-tuned.fz",
    "p3dx.fz",
];

fn controller(file: &str) -> fuzzy_dsl::ir::Controller {
    let path = format!("{}/../examples/{file}", env!("CARGO_MANIFEST_DIR"));
    fuzzy_dsl::compile(&std::fs::read_to_string(path).unwrap())
        .controller
        .unwrap()
}

/// Checks one generated evaluator (through the runtime trait, inputs in
/// range) against the plan and the interpreter over the whole domain.
fn check(file: &str, strategy: Strategy, mut generated: impl FnMut([i32; 2]) -> [i32; 2]) {
    let c = controller(file);
    let plan = lower::lower(
        &c,
        &LowerOptions {
            strategy: Some(strategy),
            ..LowerOptions::default()
        },
    )
    .unwrap();
    assert_eq!(
        plan.bound.method,
        lower::Method::Exhaustive,
        "{file}: the domain is small enough to be exhaustive"
    );
    let axis = |k: usize| c.inputs[k].lo.ceil() as i32..=c.inputs[k].hi.floor() as i32;
    let mut worst = vec![0.0f64; c.outputs.len()];
    let mut want = vec![0.0; c.outputs.len()];
    let mut plan_out = vec![0i64; c.outputs.len()];
    let mut scratch = Vec::new();
    for x in axis(0) {
        for y in axis(1) {
            let got = generated([x, y]);
            plan.eval_into(&[x as i64, y as i64], &mut scratch, &mut plan_out);
            assert_eq!(
                got.map(i64::from).to_vec(),
                plan_out,
                "{file} {strategy:?} at ({x}, {y}): code differs from plan"
            );
            c.eval_into(&[x as f64, y as f64], &mut want);
            for k in 0..worst.len() {
                worst[k] = worst[k].max((got[k] as f64 - want[k]).abs());
            }
        }
    }
    for (k, (w, e)) in worst.iter().zip(&plan.bound.errors).enumerate() {
        assert!(
            (w - e.max).abs() < 1e-9,
            "{file} {strategy:?} output {k}: true maximum {w}, stated {}",
            e.max
        );
        assert!(
            *w <= c.outputs[k].tolerance + 1e-9,
            "{file} {strategy:?} output {k}: {w} over the tolerance"
        );
    }
    println!("{file} {strategy:?}: exhaustive maximum error {worst:?} equals the stated bound");
}

#[test]
fn every_example_is_covered() {
    let mut found: Vec<String> =
        std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../examples"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".fz"))
            .collect();
    found.sort();
    assert_eq!(
        found, COVERED,
        "add every example to the fuzzy! calls of this file"
    );
}

#[test]
fn p3dx_inline() {
    check("p3dx.fz", Strategy::Inline, |x| p3dx_inline::Fixed.eval(x));
}

#[test]
fn p3dx_table() {
    check("p3dx.fz", Strategy::Table, |x| p3dx_table::Fixed.eval(x));
}

#[test]
fn p3dx_5x5_inline() {
    check("p3dx-5x5.fz", Strategy::Inline, |x| {
        fine_inline::Fixed.eval(x)
    });
}

#[test]
fn p3dx_5x5_table() {
    check("p3dx-5x5.fz", Strategy::Table, |x| {
        fine_table::Fixed.eval(x)
    });
}

#[test]
fn p3dx_corrected_inline() {
    check("p3dx-corrected.fz", Strategy::Inline, |x| {
        fixed_inline::Fixed.eval(x)
    });
}

#[test]
fn p3dx_corrected_table() {
    check("p3dx-corrected.fz", Strategy::Table, |x| {
        fixed_table::Fixed.eval(x)
    });
}

/// Three inputs are too many points to visit every one (2001 × 1001 ×
/// 12001 for p3dx-tuned.fz): the generated code is held to the plan bit for bit, and to the
/// interpreter within the tolerance, on every combination of each input's
/// breakpoints (±1) and range ends, and on 200,000 points drawn uniformly
/// (a fixed xorshift seed).
#[test]
fn p3dx_tuned_inline_sampled() {
    sampled("p3dx-tuned.fz", |x| tuned_inline::Fixed.eval(x));
    assert_eq!(tuned_inline::SIGNALS.len(), 3);
}

#[test]
fn p3dx_integral_inline_sampled() {
    sampled("p3dx-integral.fz", |x| integral_inline::Fixed.eval(x));
    assert_eq!(integral_inline::SIGNALS.len(), 3);
}

fn sampled(file: &str, eval: impl Fn([i32; 3]) -> [i32; 2]) {
    let c = controller(file);
    let plan = lower::lower(
        &c,
        &LowerOptions {
            strategy: Some(Strategy::Inline),
            ..LowerOptions::default()
        },
    )
    .unwrap();
    let axis = |k: usize| {
        let i = &c.inputs[k];
        let mut v: Vec<i32> = i
            .breakpoints()
            .iter()
            .flat_map(|b| [b.floor() as i32 - 1, b.round() as i32, b.ceil() as i32 + 1])
            .filter(|x| f64::from(*x) >= i.lo && f64::from(*x) <= i.hi)
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    let (a0, a1, a2) = (axis(0), axis(1), axis(2));
    let mut points: Vec<[i32; 3]> = Vec::new();
    for &x in &a0 {
        for &y in &a1 {
            for &z in &a2 {
                points.push([x, y, z]);
            }
        }
    }
    let mut state = 0x5eed_1234_u64;
    let mut next = |lo: f64, hi: f64| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let span = (hi - lo) as u64 + 1;
        (lo as i64 + (state % span) as i64) as i32
    };
    for _ in 0..200_000 {
        let p = [0, 1, 2].map(|k| next(c.inputs[k].lo, c.inputs[k].hi));
        points.push(p);
    }
    let (mut worst, mut want, mut plan_out, mut scratch) =
        (vec![0.0f64; 2], vec![0.0; 2], vec![0i64; 2], Vec::new());
    for p in &points {
        let got = eval(*p);
        plan.eval_into(&p.map(i64::from), &mut scratch, &mut plan_out);
        assert_eq!(
            got.map(i64::from).to_vec(),
            plan_out,
            "{file} at {p:?}: code differs from plan"
        );
        c.eval_into(&p.map(f64::from), &mut want);
        for k in 0..2 {
            worst[k] = worst[k].max((f64::from(got[k]) - want[k]).abs());
        }
    }
    println!(
        "{file}: {} points: worst error {:.3}, {:.3} mm/s (tolerance {})",
        points.len(),
        worst[0],
        worst[1],
        c.outputs[0].tolerance
    );
    for (k, w) in worst.iter().enumerate() {
        assert!(*w <= c.outputs[k].tolerance, "{file}, output {k}: {w}");
    }
}

#[test]
fn p3dx_bias_inline() {
    check("p3dx-bias.fz", Strategy::Inline, |x| {
        bias_inline::Fixed.eval(x)
    });
}

#[test]
fn p3dx_bias_table() {
    check("p3dx-bias.fz", Strategy::Table, |x| {
        bias_table::Fixed.eval(x)
    });
}

#[test]
fn avoid_inline() {
    check("avoid.fz", Strategy::Inline, |x| {
        avoid_inline::Fixed.eval(x)
    });
}

#[test]
fn avoid_table() {
    check("avoid.fz", Strategy::Table, |x| avoid_table::Fixed.eval(x));
}

/// Float code: within 1e-5 relative of the interpreter on a grid.
fn check_float(file: &str, float: impl Fn(f32, f32) -> [f32; 2]) {
    let c = controller(file);
    for i in 0..=60 {
        for j in 0..=60 {
            let x = c.inputs[0].lo + (c.inputs[0].hi - c.inputs[0].lo) * (i as f64 / 50.0 - 0.1);
            let y = c.inputs[1].lo + (c.inputs[1].hi - c.inputs[1].lo) * (j as f64 / 50.0 - 0.1);
            let want = c.eval(&[x, y]);
            for (got, want) in float(x as f32, y as f32).into_iter().zip(want) {
                let rel = (got as f64 - want).abs() / want.abs().max(1.0);
                assert!(rel < 1e-5, "{file} at ({x}, {y}): {got} vs {want}");
            }
        }
    }
}

#[test]
fn float_is_within_1e_5_relative() {
    check_float("p3dx.fz", |e, de| {
        let o = p3dx_inline::float::eval(p3dx_inline::float::Inputs { e, de });
        [o.v_l, o.v_r]
    });
    check_float("p3dx-5x5.fz", |e, de| {
        let o = fine_inline::float::eval(fine_inline::float::Inputs { e, de });
        [o.v_l, o.v_r]
    });
    check_float("avoid.fz", |front, side| {
        let o = avoid_inline::float::eval(avoid_inline::float::Inputs { front, side });
        [o.speed, o.turn]
    });
}

#[test]
fn the_controller_trait_saturates_to_the_carriers() {
    // e far outside, de far below: clamped to e = 1000 (P), de = -500 (N): LM.
    assert_eq!(p3dx_table::Fixed.eval([1_000_000, -1_000_000]), [100, 200]);
    assert_eq!(p3dx_inline::Float.eval([1_000_000, -1_000_000]), [100, 200]);
    // The struct API agrees.
    let o = p3dx_inline::eval(p3dx_inline::Inputs { e: 0, de: 0 });
    assert_eq!((o.v_l, o.v_r), (200, 200));
}

//! `fuzzy!` on engines outside the fixed-point class: a Takagi–Sugeno
//! engine of Gaussian and sigmoid terms over declared integer codes, from a
//! file, its NaN default given by the macro's `default` option; and a
//! Mamdani engine given inline. Each generated `eval` is the plan the
//! compiler lowers, bit for bit, at every code; decoded, it stays within
//! the stated end-to-end bound (error at the codes plus the proven rounding
//! term) of the reference interpreter at real inputs between the codes.

use fuzzy_runtime::Controller as _;
use fuzzy_targets::lower::{self, LowerOptions, Model, Plan};

fuzzy_macros::fuzzy!(file = "tests/engines/bump.fz", default = 0.5);

const DIMMER: &str = "controller dimmer {
    input ambient in 0.0 ..= 1.0 {
        Dark   = trap(-1.0, 0.0, 0.25, 0.5)
        Medium = tri(0.25, 0.5, 0.75)
        Bright = trap(0.5, 0.75, 1.0, 2.0)
    }
    output power in 0.0 ..= 1.0 {
        Low    = tri(0.0, 0.25, 0.5)
        Medium = tri(0.25, 0.5, 0.75)
        High   = tri(0.5, 0.75, 1.0)
    }
    default power = nan;
    defuzzifier power = centroid(200);
    aggregation power = max;
    implication = min;
    rules power by ambient { Dark: High  Medium: Medium  Bright: Low }
}";

fuzzy_macros::fuzzy! {
    default = -1;
    controller dimmer {
        input ambient in 0.0 ..= 1.0 {
            Dark   = trap(-1.0, 0.0, 0.25, 0.5)
            Medium = tri(0.25, 0.5, 0.75)
            Bright = trap(0.5, 0.75, 1.0, 2.0)
        }
        output power in 0.0 ..= 1.0 {
            Low    = tri(0.0, 0.25, 0.5)
            Medium = tri(0.25, 0.5, 0.75)
            High   = tri(0.5, 0.75, 1.0)
        }
        default power = nan;
    defuzzifier power = centroid(200);
        aggregation power = max;
        implication = min;
        rules power by ambient { Dark: High  Medium: Medium  Bright: Low }
    }
}

/// The model and plan the macro builds from `text` with `default`.
fn lowered(text: &str, default: f64) -> (Model, Plan) {
    let checked = fuzzy_dsl::Format::Fz.read(text);
    assert!(checked.controller.is_none(), "the engine is in the class");
    let e = checked.engine.expect("the engine reads");
    let m = Model::engine(&e, &vec![Some(default); e.outputs.len()]).unwrap();
    let plan = lower::lower_model(&m, &LowerOptions::default()).unwrap();
    (m, plan)
}

/// The stated end-to-end bound of output `o`.
fn end_to_end(plan: &Plan, o: usize) -> f64 {
    let rounding = plan.bound.rounding.as_ref().expect("a rounding term");
    plan.bound.errors[o].max + rounding.of(o).expect("the rounding term is proven")
}

/// A seeded xorshift generator of reals in `lo..=hi`.
struct Rng(u64);

impl Rng {
    fn real(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn a_sugeno_engine_from_a_file_is_its_plan_and_within_its_bound() {
    let (m, plan) = lowered(include_str!("engines/bump.fz"), 0.5);
    let mut fixed = bump::Fixed;
    for x in 0..=255u8 {
        for y in 0..=255u8 {
            let out = bump::eval(bump::Inputs { x, y });
            assert_eq!(
                i64::from(out.z),
                plan.eval(&[i64::from(x), i64::from(y)])[0],
                "at codes ({x}, {y})"
            );
            assert_eq!(fixed.eval([i32::from(x), i32::from(y)]), [i32::from(out.z)]);
        }
    }
    let bound = end_to_end(&plan, 0);
    assert!(bound > 0.0 && bound < 1.0, "bound {bound}");
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut worst = 0.0f64;
    for _ in 0..20_000 {
        let (xv, yv) = (rng.real(0.0, 1.0), rng.real(-1.0, 1.0));
        let (cx, cy) = (plan.encode(0, xv).unwrap(), plan.encode(1, yv).unwrap());
        let out = bump::eval(bump::Inputs {
            x: u8::try_from(cx).unwrap(),
            y: u8::try_from(cy).unwrap(),
        });
        let got = plan.decode(0, i64::from(out.z));
        // The reference at the real input (fractional codes).
        let mut r = [0.0];
        m.eval_into(
            &[
                m.inputs[0].encoding.encode(xv),
                m.inputs[1].encoding.encode(yv),
            ],
            &mut r,
        );
        let want = m.outputs[0].encoding.decode(r[0]);
        worst = worst.max((got - want).abs());
        assert!(
            (got - want).abs() <= bound,
            "at ({xv}, {yv}): {got} against {want}, bound {bound}"
        );
    }
    assert!(
        worst > 0.0,
        "a fixed-point plan that is never off is suspicious"
    );
}

#[test]
fn a_mamdani_engine_given_inline_is_its_plan_and_within_its_bound() {
    let (m, plan) = lowered(DIMMER, -1.0);
    assert_eq!(m.outputs[0].default, -1.0);
    let carrier = plan.inputs[0].carrier.name();
    assert_eq!(carrier, "u16", "the auto codes of a one-input engine");
    let bound = end_to_end(&plan, 0);
    assert!(bound > 0.0 && bound < 0.05, "bound {bound}");
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    for ambient in (0..=u16::MAX).step_by(7) {
        let out = dimmer::eval(dimmer::Inputs { ambient });
        assert_eq!(
            i64::from(out.power),
            plan.eval(&[i64::from(ambient)])[0],
            "at code {ambient}"
        );
    }
    for _ in 0..20_000 {
        let a = rng.real(0.0, 1.0);
        let c = plan.encode(0, a).unwrap();
        let out = dimmer::eval(dimmer::Inputs {
            ambient: u16::try_from(c).unwrap(),
        });
        let got = plan.decode(0, i64::from(out.power));
        let mut r = [0.0];
        m.eval_into(&[m.inputs[0].encoding.encode(a)], &mut r);
        let want = m.outputs[0].encoding.decode(r[0]);
        assert!(
            (got - want).abs() <= bound,
            "at {a}: {got} against {want}, bound {bound}"
        );
    }
}

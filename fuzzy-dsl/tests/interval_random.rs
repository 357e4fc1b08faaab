//! `Engine::eval_box` over random engines (every term, norm, hedge and
//! defuzzifier, parameters that coincide, heights and weights that are not
//! 1): wherever it gives an enclosure, every value the interpreter gives at
//! points of the box lies in it.

use fuzzy_dsl::Span;
use fuzzy_dsl::engine::{
    Activation, Antecedent, Defuzzifier, Engine, Hedge, InputVariable, OutputVariable, RuleBlock,
    SNorm, TNorm, Term, TermKind, VarRef,
};

mod random;
use random::{Rng, is, random_engine, rule, then};

/// A finite stand-in for an infinite end of a range.
fn finite(v: f64, other: f64) -> f64 {
    if v.is_finite() {
        v
    } else if v > 0.0 {
        other.max(0.0) + 120.0
    } else {
        other.min(0.0) - 120.0
    }
}

#[test]
fn random_engines_are_enclosed() {
    let mut rng = Rng::new(0x0123_4567_89AB_CDEF, random::INTERVAL);
    let (mut enclosed, mut refused, mut points) = (0usize, 0usize, 0usize);
    let mut reasons = std::collections::BTreeMap::<String, usize>::new();
    for n in 0..6000 {
        let e = random_engine(&mut rng);
        for _ in 0..6 {
            let frac = rng.pick(&[1.2, 1.0, 0.2, 0.01, 1.0 / 255.0, 1e-6, 0.0]);
            let (mut lo, mut hi) = (Vec::new(), Vec::new());
            for v in &e.inputs {
                let (a, b) = (finite(v.range.0, v.range.1), finite(v.range.1, v.range.0));
                let w = (b - a) * frac;
                let start = a - 0.1 * (b - a) + (b - a) * 1.2 * rng.unit();
                lo.push(start);
                hi.push(start + w);
            }
            if rng.chance(50) {
                // A box around one term's parameter, where the tolerance
                // of 10⁻⁶ switches the interpreter's branches.
                let i = rng.below(e.inputs.len());
                let terms = &e.inputs[i].terms;
                let text = format!("{:?}", terms[rng.below(terms.len())].kind);
                let params: Vec<f64> = text
                    .split(|c: char| !(c.is_ascii_digit() || ".-e".contains(c)))
                    .filter_map(|w| w.parse().ok())
                    .collect();
                if !params.is_empty() {
                    let p = rng.pick(&params);
                    let h = rng.pick(&[0.0, 1e-7, 1e-6, 2e-6, 1e-5]);
                    lo[i] = p - h * rng.unit();
                    hi[i] = p + h * rng.unit();
                }
            }
            let enc = match e.eval_box(&lo, &hi) {
                Ok(enc) => enc,
                Err(err) => {
                    refused += 1;
                    let key = match &err {
                        fuzzy_dsl::engine::IntervalError::Unsupported { reason, .. } => {
                            reason.clone()
                        }
                        other => format!("{:?}", std::mem::discriminant(other)),
                    };
                    *reasons.entry(key).or_default() += 1;
                    continue;
                }
            };
            enclosed += 1;
            for k in 0..25 {
                let x: Vec<f64> = lo
                    .iter()
                    .zip(&hi)
                    .map(|(&a, &b)| match (k, rng.below(10)) {
                        (0, _) | (_, 0) => a,
                        (1, _) | (_, 1) => b,
                        _ => (a + (b - a) * rng.unit()).clamp(a, b),
                    })
                    .collect();
                let y = e.eval(&mut e.state(), &x);
                points += 1;
                for (o, (v, en)) in y.iter().zip(&enc).enumerate() {
                    assert!(
                        en.contains(*v),
                        "engine {n}: output {o} at {x:?} is {v}, outside {en:?} over {lo:?}..{hi:?}\n{e:#?}"
                    );
                }
            }
        }
    }
    println!("{enclosed} boxes enclosed ({points} points), {refused} refused: {reasons:#?}");
    assert!(
        enclosed > 3 * refused,
        "{enclosed} enclosed, {refused} refused"
    );
}

/// A shape on [lo, hi]: a triangle, a trapezoid, a Gaussian or a ramp,
/// its parameters in order.
fn plain_shape(rng: &mut Rng, lo: f64, hi: f64) -> TermKind {
    let w = hi - lo;
    let mut p: Vec<f64> = (0..4)
        .map(|_| lo - 0.2 * w + 1.4 * w * rng.unit())
        .collect();
    p.sort_by(f64::total_cmp);
    if rng.chance(20) {
        // A vertical side, as fuzzylite's examples have.
        p[1] = p[0];
    }
    match rng.below(4) {
        0 => TermKind::Triangle {
            a: p[0],
            b: p[1],
            c: p[2],
        },
        1 => TermKind::Trapezoid {
            a: p[0],
            b: p[1],
            c: p[2],
            d: p[3],
        },
        2 => TermKind::Gaussian {
            mean: p[1],
            sd: w * (0.05 + 0.4 * rng.unit()),
        },
        _ => TermKind::Ramp {
            start: p[0],
            end: p[3],
        },
    }
}

/// A Mamdani engine as people write them: inputs on [0, 1], a grid of
/// rules, terms within the ranges, heights and weights 1, an integral
/// defuzzifier.
fn mamdani_engine(rng: &mut Rng) -> Engine {
    let n_in = 1 + rng.below(2);
    let term = |rng: &mut Rng, k: usize, lo: f64, hi: f64| Term {
        name: format!("T{k}"),
        kind: plain_shape(rng, lo, hi),
        height: 1.0,
        span: Span::default(),
    };
    let inputs: Vec<InputVariable> = (0..n_in)
        .map(|i| InputVariable {
            name: format!("in{i}"),
            description: String::new(),
            enabled: true,
            range: (0.0, 1.0),
            lock_range: rng.chance(30),
            terms: (0..2 + rng.below(3))
                .map(|k| term(rng, k, 0.0, 1.0))
                .collect(),
            carrier: None,
            codes: None,
            unit: None,
            span: Span::default(),
        })
        .collect();
    let (olo, ohi) = rng.pick(&[(0.0, 1.0), (-1.0, 1.0), (10.0, 30.0)]);
    let defuzzifier = rng.pick(&[
        Defuzzifier::Centroid { resolution: 100 },
        Defuzzifier::Bisector { resolution: 50 },
        Defuzzifier::MeanOfMaximum { resolution: 200 },
        Defuzzifier::SmallestOfMaximum { resolution: 200 },
        Defuzzifier::LargestOfMaximum { resolution: 200 },
    ]);
    let output = OutputVariable {
        name: "out".into(),
        description: String::new(),
        enabled: true,
        range: (olo, ohi),
        lock_range: rng.chance(30),
        aggregation: Some(if rng.chance(50) {
            SNorm::Maximum
        } else {
            rng.pick(&SNorm::ALL)
        }),
        defuzzifier: Some(defuzzifier),
        default: if rng.chance(50) { f64::NAN } else { olo },
        lock_previous: false,
        terms: (0..2 + rng.below(3))
            .map(|k| term(rng, k, olo, ohi))
            .collect(),
        carrier: None,
        codes: None,
        unit: None,
        tolerance: None,
        span: Span::default(),
    };
    let n_out_terms = output.terms.len();
    let mut rules = Vec::new();
    let cols = if n_in > 1 { inputs[1].terms.len() } else { 1 };
    for ti in 0..inputs[0].terms.len() {
        for tj in 0..cols {
            let mut hedges = Vec::new();
            if rng.chance(15) {
                hedges.push(rng.pick(&Hedge::ALL[..5]));
            }
            let row = is(VarRef::Input(0), hedges, Some(ti));
            let a = if n_in > 1 {
                Antecedent::And(
                    Box::new(row),
                    Box::new(is(VarRef::Input(1), vec![], Some(tj))),
                )
            } else {
                row
            };
            rules.push(rule(a, vec![then(0, rng.below(n_out_terms))], 1.0));
        }
    }
    Engine {
        name: "mamdani".into(),
        description: String::new(),
        inputs,
        outputs: vec![output],
        blocks: vec![RuleBlock {
            name: String::new(),
            description: String::new(),
            enabled: true,
            conjunction: Some(if rng.chance(50) {
                TNorm::Minimum
            } else {
                rng.pick(&TNorm::ALL)
            }),
            disjunction: Some(SNorm::Maximum),
            implication: Some(if rng.chance(50) {
                TNorm::Minimum
            } else {
                rng.pick(&TNorm::ALL)
            }),
            activation: Activation::General,
            rules,
            span: Span::default(),
        }],
        strategy: None,
    }
}

/// Mamdani engines of every integral defuzzifier, over boxes of every size
/// inside their ranges.
#[test]
fn mamdani_engines_are_enclosed() {
    let mut rng = Rng::new(0x5151_7a7a_0f0f_e1e1, random::INTERVAL);
    let mut widths = Vec::new();
    for n in 0..1500 {
        let e = mamdani_engine(&mut rng);
        for _ in 0..4 {
            let frac = rng.pick(&[1.0, 0.1, 1.0 / 255.0, 1.0 / 65535.0, 0.0]);
            let lo: Vec<f64> = (0..e.inputs.len())
                .map(|_| (1.0 - frac) * rng.unit())
                .collect();
            let hi: Vec<f64> = lo.iter().map(|l| l + frac).collect();
            let enc = e
                .eval_box(&lo, &hi)
                .unwrap_or_else(|err| panic!("engine {n}: {err}"));
            if let Some(r) = enc[0].interval() {
                widths.push((
                    frac,
                    r.width() / (e.outputs[0].range.1 - e.outputs[0].range.0),
                ));
            }
            for k in 0..30 {
                let x: Vec<f64> = lo
                    .iter()
                    .zip(&hi)
                    .map(|(&a, &b)| match k {
                        0 => a,
                        1 => b,
                        _ => (a + (b - a) * rng.unit()).clamp(a, b),
                    })
                    .collect();
                let y = e.eval(&mut e.state(), &x)[0];
                assert!(
                    enc[0].contains(y),
                    "engine {n}: {y} at {x:?} outside {:?} over {lo:?}..{hi:?}\n{e:#?}",
                    enc[0]
                );
            }
        }
    }
    // Point boxes: the point.
    let points: Vec<f64> = widths.iter().filter(|w| w.0 == 0.0).map(|w| w.1).collect();
    assert!(points.iter().all(|&w| w <= 1e-6), "point boxes: {points:?}");
}

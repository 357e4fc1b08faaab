//! `Engine::eval_box` over random engines (every term, norm, hedge and
//! defuzzifier, parameters that coincide, heights and weights that are not
//! 1): wherever it gives an enclosure, every value the interpreter gives at
//! points of the box lies in it.

use fuzzy_dsl::Span;
use fuzzy_dsl::engine::{
    Activation, Antecedent, Conclusion, Defuzzifier, Engine, Hedge, InputVariable, OutputVariable,
    Proposition, Rule, RuleBlock, SNorm, TNorm, Term, TermKind, VarRef, WeightedKind,
};

fn is(variable: VarRef, hedges: Vec<Hedge>, term: Option<usize>) -> Antecedent {
    Antecedent::Is(Proposition {
        variable,
        hedges,
        term,
        span: Span::default(),
    })
}

fn then(output: usize, term: usize) -> Conclusion {
    Conclusion {
        output,
        hedges: Vec::new(),
        term,
        span: Span::default(),
    }
}

fn rule(antecedent: Antecedent, consequent: Vec<Conclusion>, weight: f64) -> Rule {
    Rule {
        antecedent,
        consequent,
        weight,
        span: Span::default(),
    }
}

/// A small deterministic generator (xorshift64*), so a failure repeats.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn chance(&mut self, per_cent: usize) -> bool {
        self.below(100) < per_cent
    }
    /// A number in -100..100 with all 53 bits used, or (one time in
    /// four) one of a few, so that parameters coincide.
    fn num(&mut self) -> f64 {
        if self.chance(25) {
            return self.pick(&[-1.0, 0.0, 0.5, 1.0, 2.0, 1e-7]);
        }
        (self.next() >> 11) as f64 / (1u64 << 53) as f64 * 200.0 - 100.0
    }
    /// A number in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn pick<T: Copy>(&mut self, xs: &[T]) -> T {
        xs[self.below(xs.len())]
    }
}

fn random_kind(rng: &mut Rng, output: bool, n_inputs: usize, names: &[String]) -> TermKind {
    let k = if output { 21 } else { 19 };
    let which = rng.below(k);
    let mut n = || rng.num();
    match which {
        0 => TermKind::Triangle {
            a: n(),
            b: n(),
            c: n(),
        },
        1 => TermKind::Trapezoid {
            a: n(),
            b: n(),
            c: n(),
            d: n(),
        },
        2 => TermKind::Rectangle {
            start: n(),
            end: n(),
        },
        3 => TermKind::Ramp {
            start: n(),
            end: n(),
        },
        4 => {
            // Readers take points in increasing x only.
            let mut points = vec![(n(), n()), (n(), n()), (n(), n())];
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            TermKind::Discrete { points }
        }
        5 => TermKind::Gaussian { mean: n(), sd: n() },
        6 => TermKind::GaussianProduct {
            mean_a: n(),
            sd_a: n(),
            mean_b: n(),
            sd_b: n(),
        },
        7 => TermKind::Bell {
            center: n(),
            width: n(),
            slope: n(),
        },
        8 => TermKind::PiShape {
            bottom_left: n(),
            top_left: n(),
            top_right: n(),
            bottom_right: n(),
        },
        9 => TermKind::SShape {
            start: n(),
            end: n(),
        },
        10 => TermKind::ZShape {
            start: n(),
            end: n(),
        },
        11 => TermKind::Sigmoid {
            inflection: n(),
            slope: n(),
        },
        12 => TermKind::SigmoidDifference {
            left: n(),
            rising: n(),
            falling: n(),
            right: n(),
        },
        13 => TermKind::SigmoidProduct {
            left: n(),
            rising: n(),
            falling: n(),
            right: n(),
        },
        14 => TermKind::Cosine {
            center: n(),
            width: n(),
        },
        15 => TermKind::Concave {
            inflection: n(),
            end: n(),
        },
        16 => TermKind::Spike {
            center: n(),
            width: n(),
        },
        17 => TermKind::Binary {
            start: n(),
            direction: f64::INFINITY,
        },
        18 => TermKind::Constant { value: n() },
        19 => TermKind::Linear {
            coefficients: (0..n_inputs + usize::from(rng.chance(50)))
                .map(|_| rng.num())
                .collect(),
        },
        _ => {
            let v = &names[rng.below(names.len())];
            let text = rng.pick(&[
                "{v} * 2 + 1",
                "sin({v}) / (1 + x ^ 2)",
                "max({v}, ~3) % 2",
                "!(gt({v}, 1)) or x",
                "pow(x, 2) - {v} / 3",
                "exp(~{v} / 50) + log(1 + x)",
                "sqrt(fabs({v})) * cos(x)",
                "atan({v}) + tanh(x) - floor({v})",
                "x ^ 0.5 + {v} ^ 3",
                "min({v}, x) + eq({v}, 1) - le(x, 0.5)",
                "{v} / x",
                "cosh({v} / 100) * asin(x) + round({v})",
            ]);
            let text = text.replace("{v}", v);
            let lookup = |s: &str| {
                names.iter().position(|n| n == s).map(|k| {
                    if k < n_inputs {
                        VarRef::Input(k)
                    } else {
                        VarRef::Output(k - n_inputs)
                    }
                })
            };
            TermKind::Function(
                fuzzy_dsl::engine::Function::parse(&text, &lookup)
                    .unwrap_or_else(|e| panic!("the test's formula `{text}`: {}", e.message)),
            )
        }
    }
}

fn random_engine(rng: &mut Rng) -> Engine {
    let n_in = 1 + rng.below(3);
    let n_out = 1 + rng.below(3);
    let names: Vec<String> = (0..n_in)
        .map(|k| format!("in{k}"))
        .chain((0..n_out).map(|k| format!("out{k}")))
        .collect();
    let terms = |rng: &mut Rng, output: bool| -> Vec<Term> {
        (0..1 + rng.below(4))
            .map(|k| Term {
                name: format!("T{k}"),
                kind: random_kind(rng, output, n_in, &names),
                height: if rng.chance(70) { 1.0 } else { rng.num() },
                span: Span::default(),
            })
            .collect()
    };
    let range = |rng: &mut Rng| {
        let (a, b) = (rng.num(), rng.num());
        let (lo, hi) = (a.min(b), a.max(b));
        match rng.below(5) {
            0 => (f64::NEG_INFINITY, hi),
            1 => (lo, f64::INFINITY),
            _ => (lo, hi),
        }
    };
    let descriptions = ["", "", "what it is for", "a line\nand another"];
    let inputs = (0..n_in)
        .map(|k| InputVariable {
            name: names[k].clone(),
            description: rng.pick(&descriptions).into(),
            enabled: rng.chance(80),
            range: range(rng),
            // Input 0 is never locked: the file is never in the fixed-point class.
            lock_range: k != 0 && rng.chance(50),
            terms: terms(rng, false),
            carrier: None,
            codes: None,
            unit: None,
            span: Span::default(),
        })
        .collect();
    let defuzzifiers = [
        None,
        Some(Defuzzifier::Centroid { resolution: 100 }),
        Some(Defuzzifier::Bisector { resolution: 31 }),
        Some(Defuzzifier::MeanOfMaximum { resolution: 500 }),
        Some(Defuzzifier::SmallestOfMaximum { resolution: 1 }),
        Some(Defuzzifier::LargestOfMaximum { resolution: 100 }),
        Some(Defuzzifier::WeightedAverage {
            kind: WeightedKind::TakagiSugeno,
        }),
        Some(Defuzzifier::WeightedAverage {
            kind: WeightedKind::Automatic,
        }),
        Some(Defuzzifier::WeightedSum {
            kind: WeightedKind::Tsukamoto,
        }),
    ];
    let outputs = (0..n_out)
        .map(|k| OutputVariable {
            name: names[n_in + k].clone(),
            description: rng.pick(&descriptions).into(),
            enabled: rng.chance(80),
            range: range(rng),
            lock_range: rng.chance(50),
            aggregation: rng.chance(50).then(|| rng.pick(&SNorm::ALL)),
            defuzzifier: rng.pick(&defuzzifiers),
            default: if rng.chance(30) { f64::NAN } else { rng.num() },
            lock_previous: rng.chance(5),
            terms: terms(rng, true),
            carrier: None,
            codes: None,
            unit: None,
            tolerance: rng.chance(30).then(|| rng.num().abs() + 0.5),
            span: Span::default(),
        })
        .collect::<Vec<_>>();
    let mut e = Engine {
        name: "random".into(),
        description: rng.pick(&descriptions).into(),
        inputs,
        outputs,
        blocks: Vec::new(),
        strategy: None,
    };
    for b in 0..1 + rng.below(3) {
        let mut rules = Vec::new();
        if rng.chance(40) {
            // A grid over one or two inputs.
            let i = rng.below(n_in);
            let j = (i + 1) % n_in;
            let o = rng.below(n_out);
            for ti in 0..e.inputs[i].terms.len() {
                let cols = if j != i { e.inputs[j].terms.len() } else { 1 };
                for tj in 0..cols {
                    if rng.chance(20) {
                        continue;
                    }
                    let row = is(VarRef::Input(i), vec![], Some(ti));
                    let a = if j != i {
                        Antecedent::And(
                            Box::new(row),
                            Box::new(is(VarRef::Input(j), vec![], Some(tj))),
                        )
                    } else {
                        row
                    };
                    let t = rng.below(e.outputs[o].terms.len());
                    rules.push(rule(a, vec![then(o, t)], 1.0));
                }
            }
        }
        for _ in 0..rng.below(5) {
            let antecedent = random_antecedent(rng, &e, 3);
            let mut consequent = Vec::new();
            for o in 0..n_out {
                if consequent.is_empty() || rng.chance(30) {
                    let hedges = (0..rng.below(3))
                        .map(|_| rng.pick(&Hedge::ALL[..5]))
                        .collect();
                    consequent.push(Conclusion {
                        output: o,
                        hedges,
                        term: rng.below(e.outputs[o].terms.len()),
                        span: Span::default(),
                    });
                }
            }
            let weight = rng.pick(&[1.0, 0.5, 1.0 / 3.0, 0.0]);
            rules.push(rule(antecedent, consequent, weight));
        }
        let name = if rng.chance(50) {
            format!("b{b}")
        } else {
            String::new()
        };
        e.blocks.push(RuleBlock {
            name,
            description: rng.pick(&descriptions).into(),
            enabled: rng.chance(80),
            conjunction: rng.chance(80).then(|| rng.pick(&TNorm::ALL)),
            disjunction: rng.chance(60).then(|| rng.pick(&SNorm::ALL)),
            implication: rng.chance(60).then(|| rng.pick(&TNorm::ALL)),
            activation: Activation::General,
            rules,
            span: Span::default(),
        });
    }
    e
}

fn random_antecedent(rng: &mut Rng, e: &Engine, depth: usize) -> Antecedent {
    if depth == 0 || rng.chance(40) {
        let v = if rng.chance(80) {
            VarRef::Input(rng.below(e.inputs.len()))
        } else {
            VarRef::Output(rng.below(e.outputs.len()))
        };
        let n_terms = match v {
            VarRef::Input(i) => e.inputs[i].terms.len(),
            VarRef::Output(o) => e.outputs[o].terms.len(),
        };
        let mut hedges: Vec<Hedge> = (0..rng.below(3))
            .map(|_| rng.pick(&Hedge::ALL[..5]))
            .collect();
        let term = if rng.chance(15) {
            hedges.push(Hedge::Any);
            None
        } else {
            Some(rng.below(n_terms))
        };
        return is(v, hedges, term);
    }
    let (a, b) = (
        Box::new(random_antecedent(rng, e, depth - 1)),
        Box::new(random_antecedent(rng, e, depth - 1)),
    );
    if rng.chance(50) {
        Antecedent::And(a, b)
    } else {
        Antecedent::Or(a, b)
    }
}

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
    let mut rng = Rng(0x0123_4567_89AB_CDEF);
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
    let mut rng = Rng(0x5151_7a7a_0f0f_e1e1);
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

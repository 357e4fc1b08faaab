//! Random engines for the tests: every term, norm, hedge, defuzzifier and
//! setting of the engine model, in a [`Mix`] each test chooses.

#![allow(dead_code)]

use fuzzy_dsl::Span;
use fuzzy_dsl::engine::{
    Activation, Antecedent, Conclusion, Defuzzifier, Engine, Hedge, InputVariable, OutputVariable,
    Proposition, Rule, RuleBlock, SNorm, TNorm, Term, TermKind, VarRef, WeightedKind,
};

pub fn is(variable: VarRef, hedges: Vec<Hedge>, term: Option<usize>) -> Antecedent {
    Antecedent::Is(Proposition {
        variable,
        hedges,
        term,
        span: Span::default(),
    })
}

pub fn then(output: usize, term: usize) -> Conclusion {
    Conclusion {
        output,
        hedges: Vec::new(),
        term,
        span: Span::default(),
    }
}

pub fn rule(antecedent: Antecedent, consequent: Vec<Conclusion>, weight: f64) -> Rule {
    Rule {
        antecedent,
        consequent,
        weight,
        span: Span::default(),
    }
}

/// What the random engines hold, beyond what every test wants.
#[derive(Debug, Clone, Copy)]
pub struct Mix {
    /// Whether one number in four is one of a few (so parameters coincide).
    pub coincide: bool,
    /// The chance, in per cent, of an output with lock-previous.
    pub lock_previous: usize,
    /// The formulas of `function` terms (`{v}` a variable).
    pub formulas: &'static [&'static str],
}

/// Formulas of every test.
const BASE: [&str; 4] = [
    "{v} * 2 + 1",
    "sin({v}) / (1 + x ^ 2)",
    "max({v}, ~3) % 2",
    "!(gt({v}, 1)) or x",
];

/// The `.fz` writer's tests: every feature, as it was first written.
pub const WRITE: Mix = Mix {
    coincide: false,
    lock_previous: 30,
    formulas: &BASE,
};

/// The interval evaluation's tests: coinciding parameters, more functions.
pub const INTERVAL: Mix = Mix {
    coincide: true,
    lock_previous: 5,
    formulas: &[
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
    ],
};

/// A small deterministic generator (xorshift64*), so a failure repeats,
/// with its [`Mix`].
pub struct Rng(u64, Mix);

impl Rng {
    /// A generator from `seed`.
    pub fn new(seed: u64, mix: Mix) -> Rng {
        Rng(seed, mix)
    }
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    pub fn chance(&mut self, per_cent: usize) -> bool {
        self.below(100) < per_cent
    }
    /// A number in -100..100 with all 53 bits used, or (one time in
    /// four) one of a few, so that parameters coincide.
    pub fn num(&mut self) -> f64 {
        if self.1.coincide && self.chance(25) {
            return self.pick(&[-1.0, 0.0, 0.5, 1.0, 2.0, 1e-7]);
        }
        (self.next() >> 11) as f64 / (1u64 << 53) as f64 * 200.0 - 100.0
    }
    /// A number in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn pick<T: Copy>(&mut self, xs: &[T]) -> T {
        xs[self.below(xs.len())]
    }
}

pub fn random_kind(rng: &mut Rng, output: bool, n_inputs: usize, names: &[String]) -> TermKind {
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
            let formulas = rng.1.formulas;
            let text = rng.pick(formulas);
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

pub fn random_engine(rng: &mut Rng) -> Engine {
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
            lock_previous: rng.chance(rng.1.lock_previous),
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
            // A connective a rule uses has its norm (the readers refuse
            // a rule without it); an unused one may be none.
            conjunction: (uses(&rules, true) || rng.chance(80)).then(|| rng.pick(&TNorm::ALL)),
            disjunction: (uses(&rules, false) || rng.chance(60)).then(|| rng.pick(&SNorm::ALL)),
            implication: rng.chance(60).then(|| rng.pick(&TNorm::ALL)),
            activation: Activation::General,
            rules,
            span: Span::default(),
        });
    }
    e
}

pub fn random_antecedent(rng: &mut Rng, e: &Engine, depth: usize) -> Antecedent {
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

/// Whether a rule of `rules` uses `and` (`conj`) or `or`.
pub fn uses(rules: &[Rule], conj: bool) -> bool {
    fn walk(a: &Antecedent, conj: bool) -> bool {
        match a {
            Antecedent::Is(_) => false,
            Antecedent::And(l, r) => conj || walk(l, conj) || walk(r, conj),
            Antecedent::Or(l, r) => !conj || walk(l, conj) || walk(r, conj),
        }
    }
    rules.iter().any(|r| walk(&r.antecedent, conj))
}

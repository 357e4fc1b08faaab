//! The FLL writer against fuzzylite 6: engines built in code are written,
//! read by fuzzylite, exported back by it and evaluated by it.
//!
//! Every test needs the `fuzzylite` binary (fuzzylite 6) and fails when it
//! is missing.

use std::path::PathBuf;
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};

use fuzzy_dsl::Span;
use fuzzy_dsl::engine::*;
use fuzzy_dsl::fll::write;

const EXAMPLES: &str = "/usr/share/doc/fuzzylite/examples";

// ---------------------------------------------------------------- builders

fn term(name: &str, kind: TermKind) -> Term {
    Term {
        name: name.into(),
        kind,
        height: 1.0,
        span: Span::default(),
    }
}

fn high(name: &str, kind: TermKind, height: f64) -> Term {
    Term {
        height,
        ..term(name, kind)
    }
}

fn input(name: &str, range: (f64, f64), terms: Vec<Term>) -> InputVariable {
    InputVariable {
        name: name.into(),
        description: String::new(),
        enabled: true,
        range,
        lock_range: false,
        terms,
        carrier: None,
        codes: None,
        unit: None,
        span: Span::default(),
    }
}

fn output(
    name: &str,
    range: (f64, f64),
    aggregation: Option<SNorm>,
    defuzzifier: Option<Defuzzifier>,
    default: f64,
    terms: Vec<Term>,
) -> OutputVariable {
    OutputVariable {
        name: name.into(),
        description: String::new(),
        enabled: true,
        range,
        lock_range: false,
        aggregation,
        defuzzifier,
        default,
        lock_previous: false,
        terms,
        carrier: None,
        codes: None,
        unit: None,
        tolerance: None,
        span: Span::default(),
    }
}

/// A Takagi–Sugeno output summing `w·1` over its rules (0 when none fires).
fn sum_output(name: &str) -> OutputVariable {
    output(
        name,
        (0.0, 1.0),
        None,
        Some(Defuzzifier::WeightedSum {
            kind: WeightedKind::TakagiSugeno,
        }),
        0.0,
        vec![term("one", TermKind::Constant { value: 1.0 })],
    )
}

fn block(
    name: &str,
    conjunction: Option<TNorm>,
    disjunction: Option<SNorm>,
    implication: Option<TNorm>,
    rules: Vec<Rule>,
) -> RuleBlock {
    RuleBlock {
        name: name.into(),
        description: String::new(),
        enabled: true,
        conjunction,
        disjunction,
        implication,
        activation: Activation::General,
        rules,
        span: Span::default(),
    }
}

fn is_h(variable: VarRef, hedges: &[Hedge], term: Option<usize>) -> Antecedent {
    Antecedent::Is(Proposition {
        variable,
        hedges: hedges.to_vec(),
        term,
        span: Span::default(),
    })
}

fn is(variable: VarRef, term: usize) -> Antecedent {
    is_h(variable, &[], Some(term))
}

fn input_is(i: usize, term: usize) -> Antecedent {
    is(VarRef::Input(i), term)
}

fn any(i: usize) -> Antecedent {
    is_h(VarRef::Input(i), &[Hedge::Any], None)
}

fn and(a: Antecedent, b: Antecedent) -> Antecedent {
    Antecedent::And(Box::new(a), Box::new(b))
}

fn or(a: Antecedent, b: Antecedent) -> Antecedent {
    Antecedent::Or(Box::new(a), Box::new(b))
}

fn then(output: usize, term: usize) -> Conclusion {
    Conclusion {
        output,
        hedges: vec![],
        term,
        span: Span::default(),
    }
}

fn rule(antecedent: Antecedent, consequent: Vec<Conclusion>) -> Rule {
    Rule {
        antecedent,
        consequent,
        weight: 1.0,
        span: Span::default(),
    }
}

fn weighted(r: Rule, weight: f64) -> Rule {
    Rule { weight, ..r }
}

fn engine(name: &str, inputs: Vec<InputVariable>, outputs: Vec<OutputVariable>) -> Engine {
    Engine {
        name: name.into(),
        description: String::new(),
        inputs,
        outputs,
        blocks: vec![],
        strategy: None,
    }
}

fn function(text: &str, e: &Engine) -> TermKind {
    TermKind::Function(
        Function::parse(text, &|n| e.variable(n)).unwrap_or_else(|err| panic!("`{text}`: {err}")),
    )
}

// ---------------------------------------------------------------- fuzzylite

static RUN: AtomicUsize = AtomicUsize::new(0);

/// A fresh scratch directory.
fn scratch() -> PathBuf {
    let n = RUN.fetch_add(1, Ordering::SeqCst);
    let dir = std::env::temp_dir().join(format!("fuzzy-dsl-fll-write-{}-{n}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary directory");
    dir
}

/// Runs fuzzylite on `fll` with `args` (and `-o OUT`); what it wrote to OUT.
fn fuzzylite(fll: &str, args: &[&str], data: Option<&str>) -> String {
    let dir = scratch();
    let engine = dir.join("engine.fll");
    let out = dir.join("out");
    std::fs::write(&engine, fll).expect("writing the engine");
    let mut cmd = Command::new("fuzzylite");
    cmd.arg("-i").arg(&engine).args(args);
    if let Some(data) = data {
        let path = dir.join("data.fld");
        std::fs::write(&path, data).expect("writing the data");
        cmd.arg("-d").arg(path);
    }
    let run = cmd
        .arg("-o")
        .arg(&out)
        .output()
        .expect("fuzzylite 6 must be installed (the `fuzzylite` binary) for these tests");
    let text = std::fs::read_to_string(&out).unwrap_or_default();
    let said = format!(
        "{}{}",
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(
        !text.trim().is_empty() && !said.contains("error]"),
        "fuzzylite refused the engine: {said}\n{fll}"
    );
    let _ = std::fs::remove_dir_all(&dir);
    text
}

/// fuzzylite's own FLL for the engine it read from `fll`.
fn reexport(fll: &str) -> String {
    fuzzylite(fll, &["-of", "fll", "-decimals", "9"], None)
}

/// fuzzylite's values on a grid of `n` points per input.
fn grid(fll: &str, n: usize) -> String {
    let n = n.to_string();
    fuzzylite(fll, &["-of", "fld", "-values", &n, "-decimals", "9"], None)
}

/// fuzzylite's outputs for each row of inputs (in input order).
fn values(fll: &str, names: &[&str], rows: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let mut data = names.join(" ") + "\n";
    for r in rows {
        let cells: Vec<String> = r.iter().map(|v| format!("{v:?}")).collect();
        data += &(cells.join(" ") + "\n");
    }
    let out = fuzzylite(fll, &["-of", "fld", "-decimals", "9"], Some(&data));
    out.lines()
        .skip(1)
        .map(|l| {
            l.split_whitespace()
                .skip(names.len())
                .map(|v| v.parse().unwrap_or_else(|_| panic!("`{v}` in `{l}`")))
                .collect()
        })
        .collect()
}

/// Each line with its runs of white space made one space.
fn normalized(fll: &str) -> Vec<String> {
    fll.lines()
        .map(|l| l.split_whitespace().collect::<Vec<_>>().join(" "))
        .filter(|l| !l.is_empty())
        .collect()
}

/// Whether two FLL lines say the same, numbers compared as numbers (the
/// export prints 9 decimals).
fn same_line(ours: &str, theirs: &str) -> bool {
    let (a, b): (Vec<&str>, Vec<&str>) = (
        ours.split_whitespace().collect(),
        theirs.split_whitespace().collect(),
    );
    a.len() == b.len()
        && a.iter().zip(&b).all(|(x, y)| {
            x == y
                || match (x.parse::<f64>(), y.parse::<f64>()) {
                    (Ok(x), Ok(y)) => {
                        (x.is_nan() && y.is_nan())
                            || x == y
                            || (x - y).abs() <= 1e-9 * x.abs().max(1.0)
                    }
                    _ => false,
                }
        })
}

/// fuzzylite reads `fll` back to what it says: its export has the same
/// lines, key by key, numbers to its 9 decimals.
fn assert_read_back(fll: &str) {
    let ours = normalized(fll);
    let theirs = normalized(&reexport(fll));
    assert_eq!(
        ours.len(),
        theirs.len(),
        "ours:\n{}\nfuzzylite's:\n{}",
        ours.join("\n"),
        theirs.join("\n")
    );
    for (a, b) in ours.iter().zip(&theirs) {
        assert!(same_line(a, b), "we wrote `{a}`, fuzzylite read `{b}`");
    }
}

fn assert_close(ours: &[Vec<f64>], expected: &[Vec<f64>], what: &str) {
    assert_eq!(ours.len(), expected.len(), "{what}: rows");
    for (r, (a, b)) in ours.iter().zip(expected).enumerate() {
        assert_eq!(a.len(), b.len(), "{what}: row {r}: {a:?} vs {b:?}");
        for (k, (x, y)) in a.iter().zip(b).enumerate() {
            assert!(
                (x - y).abs() <= 1e-8 || (x.is_nan() && y.is_nan()),
                "{what}: row {r}, output {k}: fuzzylite {x}, expected {y}"
            );
        }
    }
}

// ---------------------------------------------------------------- examples

fn example(path: &str) -> String {
    let path = format!("{EXAMPLES}/{path}");
    std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{path}: {e} (fuzzylite 6's examples)"))
}

/// fuzzylite's AllTerms example, built in code: every shape term.
fn all_terms() -> Engine {
    let terms = || {
        vec![
            term(
                "A",
                TermKind::Sigmoid {
                    inflection: 0.5,
                    slope: -20.0,
                },
            ),
            term(
                "B",
                TermKind::ZShape {
                    start: 0.0,
                    end: 1.0,
                },
            ),
            term(
                "C",
                TermKind::Ramp {
                    start: 1.0,
                    end: 0.0,
                },
            ),
            term(
                "D",
                TermKind::Triangle {
                    a: 0.5,
                    b: 1.0,
                    c: 1.5,
                },
            ),
            term(
                "E",
                TermKind::Trapezoid {
                    a: 1.0,
                    b: 1.25,
                    c: 1.75,
                    d: 2.0,
                },
            ),
            term(
                "F",
                TermKind::Concave {
                    inflection: 0.85,
                    end: 0.25,
                },
            ),
            term(
                "G",
                TermKind::Rectangle {
                    start: 1.75,
                    end: 2.25,
                },
            ),
            term(
                "H",
                TermKind::Discrete {
                    points: vec![(2.0, 0.0), (2.25, 1.0), (2.5, 0.5), (2.75, 1.0), (3.0, 0.0)],
                },
            ),
            term("I", TermKind::Gaussian { mean: 3.0, sd: 0.2 }),
            term(
                "J",
                TermKind::Cosine {
                    center: 3.25,
                    width: 0.65,
                },
            ),
            term(
                "K",
                TermKind::GaussianProduct {
                    mean_a: 3.5,
                    sd_a: 0.1,
                    mean_b: 3.3,
                    sd_b: 0.3,
                },
            ),
            term(
                "L",
                TermKind::Spike {
                    center: 3.64,
                    width: 1.04,
                },
            ),
            term(
                "M",
                TermKind::Bell {
                    center: 4.0,
                    width: 0.25,
                    slope: 3.0,
                },
            ),
            term(
                "N",
                TermKind::PiShape {
                    bottom_left: 4.0,
                    top_left: 4.5,
                    top_right: 4.5,
                    bottom_right: 5.0,
                },
            ),
            term(
                "O",
                TermKind::Concave {
                    inflection: 5.65,
                    end: 6.25,
                },
            ),
            term(
                "P",
                TermKind::SigmoidDifference {
                    left: 4.75,
                    rising: 10.0,
                    falling: 30.0,
                    right: 5.25,
                },
            ),
            term(
                "Q",
                TermKind::SigmoidProduct {
                    left: 5.25,
                    rising: 20.0,
                    falling: -10.0,
                    right: 5.75,
                },
            ),
            term(
                "R",
                TermKind::Ramp {
                    start: 5.5,
                    end: 6.5,
                },
            ),
            term(
                "S",
                TermKind::SShape {
                    start: 5.5,
                    end: 6.5,
                },
            ),
            term(
                "T",
                TermKind::Sigmoid {
                    inflection: 6.0,
                    slope: 20.0,
                },
            ),
        ]
    };
    let mut e = engine(
        "AllTerms",
        vec![input("AllInputTerms", (0.0, 6.5), terms())],
        vec![output(
            "AllOutputTerms",
            (0.0, 6.5),
            Some(SNorm::Maximum),
            Some(Defuzzifier::Centroid { resolution: 200 }),
            f64::NAN,
            terms(),
        )],
    );
    let rules = (0..20)
        .map(|k| rule(input_is(0, k), vec![then(0, 19 - k)]))
        .collect();
    e.blocks = vec![block(
        "",
        Some(TNorm::Minimum),
        Some(SNorm::Maximum),
        Some(TNorm::Minimum),
        rules,
    )];
    e
}

/// fuzzylite's approximation example, built in code: Constant and Function
/// terms, `any`, two conclusions, lock-previous, a NaN default.
fn approximation() -> Engine {
    let near = (1..=9)
        .map(|k| {
            let k = k as f64;
            term(
                &format!("NEAR_{k}"),
                TermKind::Triangle {
                    a: k - 1.0,
                    b: k,
                    c: k + 1.0,
                },
            )
        })
        .collect();
    let f = [0.84, 0.45, 0.04, -0.18, -0.19, -0.04, 0.09, 0.12, 0.04];
    let constants = f
        .iter()
        .enumerate()
        .map(|(k, &value)| term(&format!("f{}", k + 1), TermKind::Constant { value }))
        .collect();
    let ts = |name: &str, kind: WeightedKind, lock_previous: bool| OutputVariable {
        lock_previous,
        ..output(
            name,
            (-1.0, 1.0),
            None,
            Some(Defuzzifier::WeightedAverage { kind }),
            f64::NAN,
            vec![],
        )
    };
    let mut e = engine(
        "approximation",
        vec![input("inputX", (0.0, 10.0), near)],
        vec![
            OutputVariable {
                terms: constants,
                ..ts("outputFx", WeightedKind::TakagiSugeno, true)
            },
            ts("trueFx", WeightedKind::Automatic, true),
            ts("diffFx", WeightedKind::Automatic, false),
        ],
    );
    let fx = function("sin(inputX)/inputX", &e);
    let diff = function("fabs(outputFx-trueFx)", &e);
    e.outputs[1].terms.push(term("fx", fx));
    e.outputs[2].terms.push(term("diff", diff));
    let mut rules: Vec<Rule> = (0..9)
        .map(|k| rule(input_is(0, k), vec![then(0, k)]))
        .collect();
    rules.push(rule(any(0), vec![then(1, 0), then(2, 0)]));
    e.blocks = vec![block("", None, None, None, rules)];
    e
}

#[test]
fn all_terms_reads_back_as_fuzzylites_example() {
    let ours = write(&all_terms());
    let original = example("mamdani/AllTerms.fll");
    assert_eq!(
        normalized(&reexport(&ours)),
        normalized(&reexport(&original))
    );
    assert_eq!(grid(&ours, 200), grid(&original, 200));
    assert_read_back(&ours);
}

#[test]
fn approximation_reads_back_as_fuzzylites_example() {
    let ours = write(&approximation());
    assert!(
        ours.contains("  term: fx Function sin(inputX)/inputX\n"),
        "{ours}"
    );
    assert!(ours.contains("  rule: if inputX is any then trueFx is fx and diffFx is diff\n"));
    let original = example("takagi-sugeno/approximation.fll");
    assert_eq!(
        normalized(&reexport(&ours)),
        normalized(&reexport(&original))
    );
    assert_eq!(grid(&ours, 300), grid(&original, 300));
    assert_read_back(&ours);
}

#[test]
fn every_shape_keeps_its_height() {
    let mut e = all_terms();
    for (k, t) in e.inputs[0].terms.iter_mut().enumerate() {
        t.height = 0.5 + k as f64 / 64.0;
    }
    let fll = write(&e);
    assert!(fll.contains("  term: A Sigmoid 0.5 -20 0.5\n"), "{fll}");
    assert!(
        fll.contains("  term: H Discrete 2 0 2.25 1 2.5 0.5 2.75 1 3 0 0.609375\n"),
        "{fll}"
    );
    assert!(fll.contains("  term: T Sigmoid 6 20 0.796875\n"), "{fll}");
    assert_read_back(&fll);
    // The rules' degrees scale with the heights, so the values differ from
    // the example's wherever a rule fires.
    assert_ne!(grid(&fll, 50), grid(&example("mamdani/AllTerms.fll"), 50));
}

// ---------------------------------------------------------------- norms

fn tnorm(t: TNorm, a: f64, b: f64) -> f64 {
    match t {
        TNorm::Minimum => a.min(b),
        TNorm::AlgebraicProduct => a * b,
        TNorm::BoundedDifference => (a + b - 1.0).max(0.0),
        TNorm::DrasticProduct => {
            if a.max(b) == 1.0 {
                a.min(b)
            } else {
                0.0
            }
        }
        TNorm::EinsteinProduct => a * b / (2.0 - (a + b - a * b)),
        TNorm::HamacherProduct => a * b / (a + b - a * b),
        TNorm::NilpotentMinimum => {
            if a + b > 1.0 {
                a.min(b)
            } else {
                0.0
            }
        }
    }
}

fn snorm(s: SNorm, a: f64, b: f64) -> f64 {
    match s {
        SNorm::Maximum => a.max(b),
        SNorm::AlgebraicSum => a + b - a * b,
        SNorm::BoundedSum => (a + b).min(1.0),
        SNorm::DrasticSum => {
            if a.min(b) == 0.0 {
                a.max(b)
            } else {
                1.0
            }
        }
        SNorm::EinsteinSum => (a + b) / (1.0 + a * b),
        SNorm::HamacherSum => (a + b - 2.0 * a * b) / (1.0 - a * b),
        SNorm::NilpotentMaximum => {
            if a + b < 1.0 {
                a.max(b)
            } else {
                1.0
            }
        }
        // fuzzylite 6's: normalized by the sum, not by the larger.
        SNorm::NormalizedSum => (a + b) / (a + b).max(1.0),
        SNorm::UnboundedSum => a + b,
    }
}

/// Inputs `a` and `b` whose one term is their value (a ramp over 0..1).
fn unit_inputs(names: &[&str]) -> Vec<InputVariable> {
    names
        .iter()
        .map(|n| {
            input(
                n,
                (0.0, 1.0),
                vec![term(
                    "on",
                    TermKind::Ramp {
                        start: 0.0,
                        end: 1.0,
                    },
                )],
            )
        })
        .collect()
}

const NORM_ROWS: [[f64; 2]; 6] = [
    [0.3, 0.6],
    [0.8, 0.9],
    [0.5, 0.25],
    [0.95, 0.7],
    [1.0, 0.4],
    [0.0, 0.65],
];

#[test]
fn every_tnorm_is_read_by_its_name() {
    let mut e = engine("tnorms", unit_inputs(&["a", "b"]), vec![]);
    for (k, t) in TNorm::ALL.into_iter().enumerate() {
        e.outputs.push(sum_output(&format!("y{k}")));
        e.blocks.push(block(
            &format!("b{k}"),
            Some(t),
            None,
            None,
            vec![rule(and(input_is(0, 0), input_is(1, 0)), vec![then(k, 0)])],
        ));
    }
    let fll = write(&e);
    assert!(fll.contains("RuleBlock: b2\n  enabled: true\n  conjunction: BoundedDifference\n  disjunction: none\n  implication: none\n  activation: General\n  rule: if a is on and b is on then y2 is one\n"), "{fll}");
    assert_read_back(&fll);
    let rows: Vec<Vec<f64>> = NORM_ROWS.iter().map(|r| r.to_vec()).collect();
    let expected: Vec<Vec<f64>> = NORM_ROWS
        .iter()
        .map(|&[a, b]| TNorm::ALL.iter().map(|&t| tnorm(t, a, b)).collect())
        .collect();
    assert_close(&values(&fll, &["a", "b"], &rows), &expected, "T-norms");
}

#[test]
fn every_snorm_is_read_by_its_name() {
    // Two engines, so neither has more than 8 outputs.
    for norms in [&SNorm::ALL[..5], &SNorm::ALL[5..]] {
        let mut e = engine("snorms", unit_inputs(&["a", "b"]), vec![]);
        let mut rules = vec![];
        for (k, &s) in norms.iter().enumerate() {
            e.outputs.push(OutputVariable {
                aggregation: Some(s),
                ..sum_output(&format!("y{k}"))
            });
            let mut b = block(
                &format!("b{k}"),
                None,
                Some(s),
                None,
                vec![rule(or(input_is(0, 0), input_is(1, 0)), vec![then(k, 0)])],
            );
            rules.append(&mut b.rules);
            e.blocks.push(RuleBlock {
                rules: std::mem::take(&mut rules),
                ..b
            });
        }
        let fll = write(&e);
        assert_read_back(&fll);
        let rows: Vec<Vec<f64>> = NORM_ROWS.iter().map(|r| r.to_vec()).collect();
        let expected: Vec<Vec<f64>> = NORM_ROWS
            .iter()
            .map(|&[a, b]| norms.iter().map(|&s| snorm(s, a, b)).collect())
            .collect();
        assert_close(&values(&fll, &["a", "b"], &rows), &expected, "S-norms");
    }
}

// ---------------------------------------------------------------- rules

#[test]
fn brackets_keep_the_rule_tree() {
    let mut e = engine("brackets", unit_inputs(&["a", "b", "c"]), vec![]);
    let (a, b, c) = (|| input_is(0, 0), || input_is(1, 0), || input_is(2, 0));
    let antecedents = [
        and(or(a(), b()), c()),
        or(a(), and(b(), c())),
        and(a(), and(b(), c())),
        or(and(a(), b()), and(b(), c())),
        and(and(a(), b()), c()),
        or(or(a(), b()), c()),
        and(c(), or(a(), or(b(), c()))),
    ];
    let mut rules = vec![];
    for (k, ante) in antecedents.into_iter().enumerate() {
        e.outputs.push(sum_output(&format!("y{k}")));
        rules.push(rule(ante, vec![then(k, 0)]));
    }
    e.blocks = vec![block(
        "",
        Some(TNorm::AlgebraicProduct),
        Some(SNorm::Maximum),
        None,
        rules,
    )];
    let fll = write(&e);
    for text in [
        "if (a is on or b is on) and c is on then y0 is one",
        "if a is on or (b is on and c is on) then y1 is one",
        "if a is on and (b is on and c is on) then y2 is one",
        "if (a is on and b is on) or (b is on and c is on) then y3 is one",
        "if a is on and b is on and c is on then y4 is one",
        "if a is on or b is on or c is on then y5 is one",
        "if c is on and (a is on or (b is on or c is on)) then y6 is one",
    ] {
        assert!(
            fll.contains(&format!("  rule: {text}\n")),
            "no `{text}` in\n{fll}"
        );
    }
    assert!(fll.contains("\nRuleBlock:\n"), "{fll}");
    assert_read_back(&fll);
    let rows: Vec<Vec<f64>> = vec![
        vec![0.9, 0.2, 0.3],
        vec![0.1, 0.7, 0.6],
        vec![0.5, 0.4, 0.8],
    ];
    let expected: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| {
            let (a, b, c) = (r[0], r[1], r[2]);
            vec![
                a.max(b) * c,
                a.max(b * c),
                a * (b * c),
                (a * b).max(b * c),
                a * b * c,
                a.max(b).max(c),
                c * a.max(b.max(c)),
            ]
        })
        .collect();
    assert_close(
        &values(&fll, &["a", "b", "c"], &rows),
        &expected,
        "brackets",
    );
}

fn hedged(x: f64, hedges: &[Hedge]) -> f64 {
    hedges.iter().rev().fold(x, |x, h| match h {
        Hedge::Not => 1.0 - x,
        Hedge::Very => x * x,
        Hedge::Somewhat => x.sqrt(),
        Hedge::Seldom => {
            if x <= 0.5 {
                (x / 2.0).sqrt()
            } else {
                1.0 - ((1.0 - x) / 2.0).sqrt()
            }
        }
        Hedge::Extremely => {
            if x <= 0.5 {
                2.0 * x * x
            } else {
                1.0 - 2.0 * (1.0 - x) * (1.0 - x)
            }
        }
        Hedge::Any => 1.0,
    })
}

#[test]
fn hedges_weights_and_conclusions_are_kept() {
    let mut e = engine("hedges", unit_inputs(&["a"]), vec![]);
    let cases: [&[Hedge]; 8] = [
        &[Hedge::Not],
        &[Hedge::Very],
        &[Hedge::Somewhat],
        &[Hedge::Seldom],
        &[Hedge::Extremely],
        &[Hedge::Not, Hedge::Very],
        &[Hedge::Somewhat, Hedge::Not, Hedge::Extremely],
        &[Hedge::Any],
    ];
    let mut rules = vec![];
    for (k, hs) in cases.iter().enumerate() {
        e.outputs.push(sum_output(&format!("y{k}")));
        let term = (hs.last() != Some(&Hedge::Any)).then_some(0);
        let weight = if k % 2 == 0 { 1.0 } else { 0.5 };
        rules.push(weighted(
            rule(is_h(VarRef::Input(0), hs, term), vec![then(k, 0)]),
            weight,
        ));
    }
    // One rule, two conclusions, one hedged: y0 also gets `very` of 0.25·a.
    rules.push(weighted(
        rule(
            input_is(0, 0),
            vec![
                Conclusion {
                    hedges: vec![Hedge::Very],
                    ..then(0, 0)
                },
                then(1, 0),
            ],
        ),
        0.25,
    ));
    e.blocks = vec![block("", None, None, Some(TNorm::Minimum), rules)];
    let fll = write(&e);
    for text in [
        "if a is not on then y0 is one",
        "if a is very on then y1 is one with 0.5",
        "if a is not very on then y5 is one with 0.5",
        "if a is somewhat not extremely on then y6 is one",
        "if a is any then y7 is one with 0.5",
        "if a is on then y0 is very one and y1 is one with 0.25",
    ] {
        assert!(
            fll.contains(&format!("  rule: {text}\n")),
            "no `{text}` in\n{fll}"
        );
    }
    assert_read_back(&fll);
    let rows: Vec<Vec<f64>> = [0.2, 0.45, 0.7, 0.9].iter().map(|&a| vec![a]).collect();
    let expected: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| {
            let a = r[0];
            let mut ys: Vec<f64> = cases
                .iter()
                .enumerate()
                .map(|(k, hs)| hedged(a, hs) * if k % 2 == 0 { 1.0 } else { 0.5 })
                .collect();
            // A conclusion's hedge applies to the rule's degree, and in
            // fuzzylite 6 it stays applied for the conclusions after it.
            ys[0] += (0.25 * a) * (0.25 * a);
            ys[1] += (0.25 * a) * (0.25 * a);
            ys
        })
        .collect();
    assert_close(&values(&fll, &["a"], &rows), &expected, "hedges");
}

// ---------------------------------------------------------------- terms

#[test]
fn heights_linear_functions_and_locks_are_kept() {
    let mut e = engine(
        "values",
        vec![
            InputVariable {
                lock_range: true,
                description: "clamped\nto 0..1".into(),
                ..input(
                    "a",
                    (0.0, 1.0),
                    vec![
                        term(
                            "A",
                            TermKind::Ramp {
                                start: 0.0,
                                end: 1.0,
                            },
                        ),
                        high(
                            "H",
                            TermKind::Ramp {
                                start: 0.0,
                                end: 1.0,
                            },
                            0.5,
                        ),
                        high(
                            "D",
                            TermKind::Discrete {
                                points: vec![(0.0, 0.0), (1.0, 1.0)],
                            },
                            0.25,
                        ),
                    ],
                )
            },
            input(
                "b",
                (0.0, 10.0),
                vec![term(
                    "B",
                    TermKind::Ramp {
                        start: 0.0,
                        end: 10.0,
                    },
                )],
            ),
            InputVariable {
                enabled: false,
                ..input(
                    "off",
                    (f64::NEG_INFINITY, f64::INFINITY),
                    vec![term(
                        "C",
                        TermKind::Binary {
                            start: 0.0,
                            direction: f64::INFINITY,
                        },
                    )],
                )
            },
        ],
        vec![],
    );
    e.description = "Heights, Linear and Function terms".into();
    let ts = |name: &str, terms: Vec<Term>| {
        output(
            name,
            (-100.0, 100.0),
            None,
            Some(Defuzzifier::WeightedAverage {
                kind: WeightedKind::TakagiSugeno,
            }),
            f64::NAN,
            terms,
        )
    };
    e.outputs = vec![
        ts(
            "lin",
            vec![term(
                "L",
                TermKind::Linear {
                    coefficients: vec![2.0, 3.0, 0.0, 1.0],
                },
            )],
        ),
        sum_output("h"),
        sum_output("h2"),
        sum_output("o"),
        OutputVariable {
            lock_range: true,
            ..ts(
                "clamped",
                vec![term("big", TermKind::Constant { value: 150.0 })],
            )
        },
    ];
    // A Function whose text is not its tree is written from the tree.
    let mut f = function("a * lin + x", &e);
    if let TermKind::Function(f) = &mut f {
        f.text = "anything\nelse".into();
    }
    e.outputs.push(ts("f", vec![term("F", f)]));
    let lin_is_l = is(VarRef::Output(0), 0);
    e.blocks = vec![
        RuleBlock {
            description: "first".into(),
            ..block(
                "values",
                None,
                None,
                None,
                vec![
                    rule(any(0), vec![then(0, 0), then(4, 0), then(5, 0)]),
                    weighted(rule(input_is(0, 1), vec![then(1, 0), then(2, 0)]), 0.5),
                    rule(input_is(0, 2), vec![then(1, 0)]),
                ],
            )
        },
        block(
            "later",
            None,
            None,
            None,
            vec![weighted(rule(lin_is_l, vec![then(3, 0)]), 0.75)],
        ),
        RuleBlock {
            enabled: false,
            ..block(
                "off",
                None,
                None,
                None,
                vec![rule(any(1), vec![then(3, 0)])],
            )
        },
    ];
    let fll = write(&e);
    for text in [
        "Engine: values\ndescription: Heights, Linear and Function terms\nInputVariable: a\n  description: clamped to 0..1\n  enabled: true\n  range: 0 1\n  lock-range: true\n",
        "  term: H Ramp 0 1 0.5\n",
        "  term: D Discrete 0 0 1 1 0.25\n",
        "InputVariable: off\n  enabled: false\n  range: -inf inf\n  lock-range: false\n  term: C Binary 0 inf\n",
        "  term: L Linear 2 3 0 1\n",
        "  default: nan\n",
        "  term: F Function a * lin + x\n",
        "RuleBlock: values\n  description: first\n",
        "  rule: if lin is L then o is one with 0.75\n",
        "RuleBlock: off\n  enabled: false\n",
    ] {
        assert!(fll.contains(text), "no `{text}` in\n{fll}");
    }
    assert_read_back(&fll);
    let rows: Vec<Vec<f64>> = vec![
        vec![0.5, 2.0, 0.0],
        vec![1.5, 10.0, 0.0],
        vec![0.25, 0.0, 0.0],
    ];
    let expected: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| {
            let (a, b) = (r[0].clamp(0.0, 1.0), r[1]);
            let lin = 2.0 * a + 3.0 * b + 1.0;
            // h: 0.5 × (0.5·a) from H, plus 0.25·a from D; h2: H's only.
            vec![lin, 0.5 * a, 0.25 * a, 0.75, 100.0, a * lin + 1.0]
        })
        .collect();
    assert_close(
        &values(&fll, &["a", "b", "off"], &rows),
        &expected,
        "values",
    );
}

// ---------------------------------------------------------------- defuzzifiers

#[test]
fn every_defuzzifier_is_read_with_its_parameter() {
    let mut e = engine("defuzzifiers", unit_inputs(&["a"]), vec![]);
    let triangle = || {
        vec![term(
            "T",
            TermKind::Triangle {
                a: 0.0,
                b: 1.0,
                c: 2.0,
            },
        )]
    };
    let mamdani = [
        Defuzzifier::Centroid { resolution: 100 },
        Defuzzifier::Bisector { resolution: 200 },
        Defuzzifier::MeanOfMaximum { resolution: 300 },
        Defuzzifier::SmallestOfMaximum { resolution: 400 },
        Defuzzifier::LargestOfMaximum { resolution: 500 },
    ];
    for (k, d) in mamdani.into_iter().enumerate() {
        e.outputs.push(output(
            &format!("z{k}"),
            (0.0, 2.0),
            Some(SNorm::Maximum),
            Some(d),
            f64::NAN,
            triangle(),
        ));
    }
    e.outputs.push(output(
        "tsukamoto",
        (0.0, 2.0),
        None,
        Some(Defuzzifier::WeightedAverage {
            kind: WeightedKind::Tsukamoto,
        }),
        f64::NAN,
        vec![term(
            "R",
            TermKind::Ramp {
                start: 0.0,
                end: 2.0,
            },
        )],
    ));
    e.outputs.push(output(
        "automatic",
        (0.0, 2.0),
        None,
        Some(Defuzzifier::WeightedSum {
            kind: WeightedKind::Automatic,
        }),
        f64::INFINITY,
        vec![term("K", TermKind::Constant { value: 1.5 })],
    ));
    e.outputs.push(OutputVariable {
        lock_previous: true,
        ..output(
            "none",
            (0.0, 2.0),
            Some(SNorm::Maximum),
            None,
            -1.0,
            triangle(),
        )
    });
    let consequent = (0..8).map(|k| then(k, 0)).collect();
    e.blocks = vec![block(
        "",
        Some(TNorm::Minimum),
        Some(SNorm::Maximum),
        Some(TNorm::Minimum),
        vec![rule(input_is(0, 0), consequent)],
    )];
    let fll = write(&e);
    for text in [
        "  defuzzifier: Centroid 100\n",
        "  defuzzifier: Bisector 200\n",
        "  defuzzifier: MeanOfMaximum 300\n",
        "  defuzzifier: SmallestOfMaximum 400\n",
        "  defuzzifier: LargestOfMaximum 500\n",
        "  defuzzifier: WeightedAverage Tsukamoto\n",
        "  defuzzifier: WeightedSum Automatic\n  default: inf\n",
        "  aggregation: Maximum\n  defuzzifier: none\n  default: -1\n  lock-previous: true\n",
    ] {
        assert!(fll.contains(text), "no `{text}` in\n{fll}");
    }
    assert_read_back(&fll);
    // At a = 1 the triangle is whole: every integral defuzzifier finds its
    // middle, to its resolution; Tsukamoto inverts the ramp at 1.
    // fuzzylite refuses to evaluate an output without a defuzzifier.
    let mut runnable = e.clone();
    runnable.outputs[7].defuzzifier = Some(Defuzzifier::Centroid { resolution: 100 });
    let got = values(&write(&runnable), &["a"], &[vec![1.0], vec![0.5]]);
    for (k, d) in mamdani.into_iter().enumerate() {
        let cell = 2.0 / f64::from(d.resolution().unwrap_or(1));
        assert!(
            (got[0][k] - 1.0).abs() <= cell,
            "{}: {}",
            d.name(),
            got[0][k]
        );
    }
    assert!((got[0][5] - 2.0).abs() < 1e-9, "Tsukamoto: {}", got[0][5]);
    assert!((got[0][6] - 1.5).abs() < 1e-9, "WeightedSum: {}", got[0][6]);
    assert!(
        (got[1][5] - 1.0).abs() < 1e-9,
        "Tsukamoto at 0.5: {}",
        got[1][5]
    );
    assert!(
        (got[1][6] - 0.75).abs() < 1e-9,
        "WeightedSum at 0.5: {}",
        got[1][6]
    );
    // A cut triangle at 0.5: its maxima span 0.5..1.5.
    assert!((got[1][3] - 0.5).abs() <= 2.0 / 400.0, "SOM: {}", got[1][3]);
    assert!((got[1][4] - 1.5).abs() <= 2.0 / 500.0, "LOM: {}", got[1][4]);
}

// ---------------------------------------------------------------- numbers

/// The binary exponent of a finite nonzero `x`: `x / 2^e` is in 1..2.
fn exponent(x: f64) -> i32 {
    let biased = ((x.to_bits() >> 52) & 0x7ff) as i32;
    if biased == 0 {
        // Subnormal: 2^-1074 times its significand.
        -1074 + (63 - (x.to_bits() & ((1 << 52) - 1)).leading_zeros() as i32)
    } else {
        biased - 1023
    }
}

#[test]
fn numbers_round_trip_exactly() {
    let xs = [
        0.1 + 0.2,
        1.0 / 3.0,
        -2.5e20,
        1e-300,
        5e-324,
        f64::MAX,
        f64::MIN_POSITIVE,
        123456789.12345679,
        -7.0e-5,
        std::f64::consts::PI,
    ];
    let mut e = engine(
        "numbers",
        vec![input("a", (f64::NEG_INFINITY, f64::INFINITY), vec![])],
        vec![],
    );
    for (k, &x) in xs.iter().enumerate() {
        e.outputs.push(output(
            &format!("y{k}"),
            (-0.0, 1.0),
            None,
            Some(Defuzzifier::WeightedSum {
                kind: WeightedKind::TakagiSugeno,
            }),
            f64::NAN,
            vec![term(
                "l",
                TermKind::Linear {
                    coefficients: vec![x, 0.0],
                },
            )],
        ));
    }
    e.blocks = vec![block(
        "",
        None,
        None,
        None,
        vec![rule(
            is_h(VarRef::Input(0), &[Hedge::Any], None),
            (0..xs.len()).map(|k| then(k, 0)).collect(),
        )],
    )];
    let fll = write(&e);
    assert!(fll.contains("  range: -inf inf\n"), "{fll}");
    assert!(fll.contains("  range: -0 1\n"), "{fll}");
    let coefficients: Vec<&str> = fll
        .lines()
        .filter(|l| l.contains(" Linear "))
        .map(|l| l.split_whitespace().nth(3).unwrap_or(""))
        .collect();
    assert_eq!(
        coefficients,
        [
            "0.30000000000000004",
            "0.3333333333333333",
            "-2.5e20",
            "1e-300",
            "5e-324",
            "1.7976931348623157e308",
            "2.2250738585072014e-308",
            "123456789.12345679",
            "-7e-5",
            "3.141592653589793",
        ]
    );
    // fuzzylite reads each as the same double: in row k, a = 2^-e scales
    // x_k to 1..2 exactly (within 2^1023), and fuzzylite prints x_k·a with
    // 20 decimals, which only that double gives.
    let scales: Vec<f64> = xs
        .iter()
        .map(|&x| 2f64.powi((-exponent(x)).min(1023)))
        .collect();
    let mut data = String::from("a\n");
    for s in &scales {
        data += &format!("{s:?}\n");
    }
    let out = fuzzylite(&fll, &["-of", "fld", "-decimals", "20"], Some(&data));
    let rows: Vec<Vec<&str>> = out
        .lines()
        .skip(1)
        .map(|l| l.split_whitespace().collect())
        .collect();
    assert_eq!(rows.len(), xs.len(), "{out}");
    for (k, &x) in xs.iter().enumerate() {
        let expected = format!("{:.20}", x * scales[k]);
        assert_eq!(rows[k][1 + k], expected, "{x:e} read by fuzzylite");
    }
    assert_read_back(&fll);
}

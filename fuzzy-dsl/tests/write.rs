//! `syntax::write`: every engine written as `.fz` reads back to itself, and
//! writing what was read gives the same text.

use std::path::Path;

use fuzzy_dsl::Span;
use fuzzy_dsl::engine::{
    Activation, Antecedent, Conclusion, Defuzzifier, Engine, Hedge, InputVariable, OutputVariable,
    RuleBlock, SNorm, TNorm, Term, TermKind, VarRef, WeightedKind,
};
use fuzzy_dsl::syntax::{same_engine, write};

mod random;
use random::{Rng, is, random_engine, rule, then};

/// Writes `e`, reads it back, and checks both directions; returns the text.
fn round_trip(e: &Engine) -> String {
    let text = write(e).unwrap_or_else(|err| panic!("cannot write {}: {err}", e.name));
    let checked = fuzzy_dsl::compile(&text);
    let back = checked.engine.unwrap_or_else(|| {
        panic!(
            "the written text does not compile:\n{text}\n{}",
            checked.diagnostics.render("written.fz", &text, false)
        )
    });
    assert!(
        same_engine(&back, e),
        "read back differently:\n{text}\n--- wrote\n{e:#?}\n--- read\n{back:#?}"
    );
    let again = write(&back).expect("writes again");
    assert_eq!(again, text, "writing is not stable");
    text
}

fn compile_ok(source: &str) -> fuzzy_dsl::Checked {
    let checked = fuzzy_dsl::compile(source);
    assert!(
        !checked.diagnostics.has_errors(),
        "{}",
        checked.diagnostics.render("case.fz", source, false)
    );
    checked
}

#[test]
fn every_example_round_trips_and_stays_fixed_point() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("examples") {
        let path = entry.expect("entry").path();
        if path.extension().is_none_or(|x| x != "fz") {
            continue;
        }
        let source = std::fs::read_to_string(&path).expect("read");
        let checked = compile_ok(&source);
        let engine = checked.engine.expect("an engine");
        let text = round_trip(&engine);
        let again = fuzzy_dsl::compile(&text);
        assert_eq!(
            again.controller.is_some(),
            checked.controller.is_some(),
            "{}: the written text is in the fixed-point class as the example is",
            path.display()
        );
        assert!(
            text.contains("rules "),
            "{}: tables are kept:\n{text}",
            path.display()
        );
        n += 1;
    }
    assert!(n >= 4, "expected the examples in {}", dir.display());
}

const EVERYTHING: &str = r#"
controller everything {
    description = "every feature of the engine model";
    const W = 0.25;
    input x in -inf ..= inf {
        A = tri(0.0, 0.5, 1.0)
        B = trap(0.0, 0.1, 0.2, 0.3) * 0.5
        C = rect(0.0, 1.0)
        D = ramp(1.0, 0.0)
        E = discrete(0.0, 0.0, 0.5, 1.0, 1.0, 0.0)
        F = gaussian(0.5, 0.1)
        G = gaussian_product(0.2, 0.1, 0.8, 0.1)
        H = bell(0.5, 0.2, 2.0)
        I = pi_shape(0.0, 0.2, 0.8, 1.0)
        J = s_shape(0.0, 1.0)
        K = z_shape(0.0, 1.0)
        L = sigmoid(0.5, 10.0)
        M = sigmoid_difference(0.2, 10.0, 10.0, 0.8)
        N = sigmoid_product(0.2, 10.0, -10.0, 0.8)
        O = cosine(0.5, 1.0)
        P = concave(0.5, 1.0)
        Q = spike(0.5, 1.0)
        R = binary(0.5, inf)
        S = W
    }
    lock_range x = false;
    description x = "the first input";
    input y: i16 mm in 0.0 ..= 100.0 { Lo = ramp(100.0, 0.0) Hi = ramp(0.0, 100.0) }
    enabled y = false;
    input w in 0.0 ..= 1.0 { Neg = ramp(1.0, 0.0), Pos = ramp(0.0, 1.0) }

    output z in 0.0 ..= 1.0 {
        Low = tri(0.0, 0.0, 0.5)
        High = tri(0.5, 1.0, 1.0) * 0.75
    }
    output s in -10.0 ..= 10.0 {
        C1 = 1.5
        C2 = constant(2.0) * 0.5
        Lin = linear(1.0, -2.0, 0.5, 3.0)
        Fn = function(y + sin(x) * 2)
    }
    output t: i16 in 0.0 ..= 100.0 { T1 = 10.0 T2 = 90.0 }
    default (z, s, t) = (nan, 0.0, 50.0);
    tolerance t = 2.0;
    defuzzifier z = centroid(200);
    aggregation z = max;
    lock_range z = true;
    lock_previous z = true;
    defuzzifier s = weighted_sum(automatic);
    enabled s = false;
    description s = "a Takagi-Sugeno output";

    and = product;
    or = algebraic_sum;
    implication = min;
    if x is A or x is B and y is Hi then z is High;
    if (x is not very C or x is any) and y is somewhat Lo then z is seldom Low with 0.5;
    if x is extremely D or (x is E or x is F) then s is C1, t is T1;
    rules (s, t) by y { Lo: C2/T1  Hi: Lin/T2 }
    rules t by y, w {
             Neg  Pos
        Lo:  T1   _
        Hi:  T2   T1
    }

    block mamdani {
        description = "the second block";
        and = einstein_product;
        or = hamacher_sum;
        implication = drastic_product;
        activation = general;
        enabled = false;
        if s is Fn and (x is G and x is H) then z is Low;
    }
    block {
        and = none;
        rules z by w { Neg: Low  Pos: _ }
    }
}
"#;

#[test]
fn a_file_with_every_feature_round_trips() {
    let checked = compile_ok(EVERYTHING);
    assert!(checked.controller.is_none());
    let why = checked.unsupported.expect("a reason");
    assert!(!why.feature.is_empty());
    let e = checked.engine.expect("an engine");
    assert_eq!(e.inputs[0].terms.len(), 19);
    assert_eq!(e.inputs[0].terms[1].height, 0.5);
    assert_eq!(e.inputs[0].range, (f64::NEG_INFINITY, f64::INFINITY));
    assert!(!e.inputs[0].lock_range);
    assert!(e.inputs[2].lock_range, "inputs are locked unless told");
    assert!(!e.inputs[1].enabled);
    assert!(e.outputs[0].default.is_nan());
    assert_eq!(
        e.outputs[0].defuzzifier,
        Some(Defuzzifier::Centroid { resolution: 200 })
    );
    assert_eq!(e.outputs[0].aggregation, Some(SNorm::Maximum));
    assert_eq!(e.outputs[2].tolerance, Some(2.0));
    assert_eq!(e.outputs[1].tolerance, None);
    assert!(matches!(e.outputs[1].terms[3].kind, TermKind::Function(_)));
    assert_eq!(e.blocks.len(), 3);
    assert_eq!(e.blocks[0].conjunction, Some(TNorm::AlgebraicProduct));
    assert_eq!(e.blocks[0].disjunction, Some(SNorm::AlgebraicSum));
    assert_eq!(e.blocks[0].rules.len(), 3 + 2 + 3);
    assert_eq!(e.blocks[0].rules[1].weight, 0.5);
    assert_eq!(e.blocks[1].name, "mamdani");
    assert!(!e.blocks[1].enabled);
    assert_eq!(e.blocks[2].conjunction, None);
    // `and` binds tighter than `or`.
    let Antecedent::Or(_, right) = &e.blocks[0].rules[0].antecedent else {
        panic!("an `or` at the top")
    };
    assert!(matches!(**right, Antecedent::And(..)));
    // `x is any` names no term.
    let r = &e.blocks[0].rules[1];
    let Antecedent::And(l, _) = &r.antecedent else {
        panic!("an `and` at the top")
    };
    let Antecedent::Or(_, any) = &**l else {
        panic!("an `or` inside")
    };
    let Antecedent::Is(p) = &**any else {
        panic!("a proposition")
    };
    assert_eq!((p.hedges.clone(), p.term), (vec![Hedge::Any], None));
    let text = round_trip(&e);
    assert!(text.contains("rules t by y, w {"), "{text}");
}

fn term(name: &str, kind: TermKind) -> Term {
    Term {
        name: name.into(),
        kind,
        height: 1.0,
        span: Span::default(),
    }
}

/// A Mamdani engine as a reader of FLL would build it.
fn mamdani() -> Engine {
    let input = |name: &str| InputVariable {
        name: name.into(),
        description: String::new(),
        enabled: true,
        range: (0.0, 1.0),
        lock_range: false,
        terms: vec![
            term(
                "DARK",
                TermKind::Triangle {
                    a: 0.0,
                    b: 0.25,
                    c: 0.5,
                },
            ),
            term(
                "MEDIUM",
                TermKind::Triangle {
                    a: 0.25,
                    b: 0.5,
                    c: 0.75,
                },
            ),
            term(
                "BRIGHT",
                TermKind::Triangle {
                    a: 0.5,
                    b: 0.75,
                    c: 1.0,
                },
            ),
        ],
        carrier: None,
        codes: None,
        unit: None,
        span: Span::default(),
    };
    let output = |name: &str, d: Option<Defuzzifier>| OutputVariable {
        name: name.into(),
        description: String::new(),
        enabled: true,
        range: (0.0, 1.0),
        lock_range: false,
        aggregation: Some(SNorm::Maximum),
        defuzzifier: d,
        default: f64::NAN,
        lock_previous: false,
        terms: vec![
            term(
                "LOW",
                TermKind::Triangle {
                    a: 0.0,
                    b: 0.25,
                    c: 0.5,
                },
            ),
            term(
                "MEDIUM",
                TermKind::Triangle {
                    a: 0.25,
                    b: 0.5,
                    c: 0.75,
                },
            ),
            term(
                "HIGH",
                TermKind::Triangle {
                    a: 0.5,
                    b: 0.75,
                    c: 1.0,
                },
            ),
        ],
        carrier: None,
        codes: None,
        unit: None,
        tolerance: None,
        span: Span::default(),
    };
    let block = |rules| RuleBlock {
        name: String::new(),
        description: String::new(),
        enabled: true,
        conjunction: None,
        disjunction: None,
        implication: Some(TNorm::Minimum),
        activation: Activation::General,
        rules,
        span: Span::default(),
    };
    let a = VarRef::Input(0);
    Engine {
        name: "SimpleDimmer".into(),
        description: String::new(),
        inputs: vec![input("Ambient")],
        outputs: vec![output(
            "Power",
            Some(Defuzzifier::Centroid { resolution: 200 }),
        )],
        blocks: vec![block(vec![
            rule(is(a, vec![], Some(0)), vec![then(0, 2)], 1.0),
            rule(is(a, vec![], Some(1)), vec![then(0, 1)], 1.0),
            rule(is(a, vec![], Some(2)), vec![then(0, 0)], 1.0),
        ])],
        strategy: None,
    }
}

#[test]
fn an_engine_built_in_code_round_trips_as_a_table() {
    let text = round_trip(&mamdani());
    assert!(text.contains("rules Power by Ambient {"), "{text}");
    assert!(text.contains("lock_range Ambient = false;"), "{text}");
    assert!(text.contains("and = none;"), "{text}");
    assert!(text.contains("implication = min;"), "{text}");
}

#[test]
fn every_norm_defuzzifier_and_hedge_round_trips() {
    let mut e = mamdani();
    let a = VarRef::Input(0);
    for (k, t) in TNorm::ALL.into_iter().enumerate() {
        let s = SNorm::ALL[k % SNorm::ALL.len()];
        let mut b = e.blocks[0].clone();
        b.name = format!("b{k}");
        b.conjunction = Some(t);
        b.implication = Some(TNorm::ALL[(k + 1) % TNorm::ALL.len()]);
        b.disjunction = Some(s);
        b.description = "a block".into();
        e.blocks.push(b);
    }
    for (k, s) in SNorm::ALL.into_iter().skip(2).enumerate() {
        let mut o = e.outputs[0].clone();
        o.name = format!("out{k}");
        o.aggregation = Some(s);
        o.defuzzifier = [
            Some(Defuzzifier::Bisector { resolution: 7 }),
            Some(Defuzzifier::MeanOfMaximum { resolution: 100 }),
            Some(Defuzzifier::SmallestOfMaximum { resolution: 100 }),
            Some(Defuzzifier::LargestOfMaximum { resolution: 1000 }),
            Some(Defuzzifier::WeightedAverage {
                kind: WeightedKind::Automatic,
            }),
            Some(Defuzzifier::WeightedSum {
                kind: WeightedKind::Tsukamoto,
            }),
            None,
        ][k];
        o.lock_previous = k % 2 == 0;
        o.lock_range = k % 3 == 0;
        o.default = k as f64 / 3.0;
        e.outputs.push(o);
    }
    // Every hedge, on both sides, and the shapes `or` and `and` nest in.
    let mut rules = Vec::new();
    for (k, h) in Hedge::ALL.into_iter().enumerate() {
        let term = (h != Hedge::Any).then_some(k % 3);
        let c = Conclusion {
            output: 0,
            hedges: if h == Hedge::Any {
                vec![]
            } else {
                vec![h, Hedge::Not]
            },
            term: 1,
            span: Span::default(),
        };
        rules.push(rule(
            is(a, vec![Hedge::Very, h], term),
            vec![c],
            0.25 * k as f64,
        ));
    }
    let p = |t| Box::new(is(a, vec![], Some(t)));
    rules.push(rule(
        Antecedent::And(p(0), Box::new(Antecedent::And(p(1), p(2)))),
        vec![then(0, 0)],
        1.0,
    ));
    rules.push(rule(
        Antecedent::Or(p(0), Box::new(Antecedent::Or(p(1), p(2)))),
        vec![then(0, 0)],
        1.0,
    ));
    rules.push(rule(
        Antecedent::And(Box::new(Antecedent::Or(p(0), p(1))), p(2)),
        vec![then(0, 0)],
        1.0,
    ));
    rules.push(rule(
        Antecedent::Or(Box::new(Antecedent::And(p(0), p(1))), p(2)),
        vec![then(0, 0), then(1, 2)],
        1e-300,
    ));
    // An output's degree in a condition.
    rules.push(rule(
        is(VarRef::Output(0), vec![], Some(2)),
        vec![then(1, 1)],
        1.0,
    ));
    e.blocks.push(RuleBlock {
        name: "hedges".into(),
        rules,
        conjunction: Some(TNorm::HamacherProduct),
        disjunction: Some(SNorm::AlgebraicSum),
        ..e.blocks[0].clone()
    });
    e.outputs[0].defuzzifier = Some(Defuzzifier::WeightedSum {
        kind: WeightedKind::TakagiSugeno,
    });
    e.inputs[0].terms[1].height = 0.125;
    e.inputs[0].range = (f64::NEG_INFINITY, 1e300);
    round_trip(&e);
}

#[test]
fn names_that_are_not_fz_identifiers_are_renamed_with_a_comment() {
    let mut e = mamdani();
    e.name = "simple dimmer".into();
    e.inputs[0].name = "1st input".into();
    e.inputs[0].terms[0].name = "and".into();
    e.inputs[0].terms[1].name = "_".into();
    e.outputs[0].name = "1st-input".into();
    e.outputs[0].terms[0].name = "low power".into();
    e.outputs[0].terms[1].name = "low-power".into();
    let text = write(&e).expect("writes");
    assert!(text.contains("controller simple_dimmer {"), "{text}");
    assert!(
        text.contains("// renamed: \"1st input\" is written `_1st_input`"),
        "{text}"
    );
    assert!(text.contains("output _1st_input_2 in"), "{text}");
    assert!(text.contains("low_power_2"), "{text}");
    let back = compile_ok(&text).engine.expect("an engine");
    // The same engine but for its names.
    let mut renamed = back.clone();
    renamed.name = e.name.clone();
    renamed.inputs[0].name = e.inputs[0].name.clone();
    renamed.outputs[0].name = e.outputs[0].name.clone();
    for (t, o) in renamed.inputs[0].terms.iter_mut().zip(&e.inputs[0].terms) {
        t.name = o.name.clone();
    }
    for (t, o) in renamed.outputs[0].terms.iter_mut().zip(&e.outputs[0].terms) {
        t.name = o.name.clone();
    }
    assert!(same_engine(&renamed, &e), "{text}");
    // Written again, the names need no renaming.
    let without_comments: String = text
        .lines()
        .filter(|l| !l.contains("// renamed"))
        .map(|l| format!("{l}\n"))
        .collect();
    assert_eq!(
        write(&back).expect("writes"),
        without_comments.replacen("{\n\n", "{\n", 1)
    );
}

#[test]
fn what_fz_cannot_say_is_refused_clearly() {
    let mut e = mamdani();
    e.description = "say \"hi\"".into();
    let err = write(&e).expect_err("a quote in a description");
    assert!(err.message.contains("description"), "{}", err.message);
    let mut e = mamdani();
    e.inputs[0].unit = Some("mm".into());
    let err = write(&e).expect_err("a unit without a carrier");
    assert!(err.message.contains("no carrier"), "{}", err.message);
    let mut e = mamdani();
    e.blocks[0].rules[0].consequent[0].term = 7;
    let err = write(&e).expect_err("a term out of range");
    assert!(err.message.contains("no term 7"), "{}", err.message);
}

#[test]
fn a_classic_file_keeps_its_controller_and_a_float_one_says_why_it_has_none() {
    let classic = compile_ok(
        "controller c { input e: i16 in -100.0 ..= 100.0 { N = ramp(0.0, -100.0) P = ramp(0.0, 100.0) }
         output v: i16 { L = 0.0 H = 1.0 } default v = 0.0; and = algebraic_product; rules v by e { N: L  P: H } }",
    );
    let c = classic.controller.expect("a controller");
    assert_eq!(c.and, fuzzy_dsl::ir::And::Product);
    assert!(classic.unsupported.is_none());
    let float = compile_ok(
        "controller c { input e in -100.0 ..= 100.0 { N = ramp(0.0, -100.0) P = ramp(0.0, 100.0) }
         output v { L = 0.0 H = 1.0 } default v = nan; rules v by e { N: L  P: H } }",
    );
    assert!(float.controller.is_none());
    let why = float.unsupported.expect("a reason");
    assert!(!why.feature.is_empty());
    let checked = fuzzy_dsl::check(&fuzzy_dsl::syntax::parse("controller c { input e in 0.0 ..= 1.0 { A = ramp(0.0, 1.0) } output v { L = 0.0 } default v = 0.0; if e is A then v is L; }").expect("parses"));
    let why = checked.unsupported.expect("a reason");
    assert_eq!(why.feature, "an input without a carrier type (float only)");
    let e = float.engine.expect("an engine");
    assert_eq!(e.outputs[0].range, (0.0, 1.0), "the hull of the singletons");
    assert!(e.inputs[0].lock_range);
}

#[test]
fn random_engines_round_trip() {
    let mut rng = Rng::new(0x9E37_79B9_7F4A_7C15, random::WRITE);
    let mut tables = 0;
    for _ in 0..500 {
        let e = random_engine(&mut rng);
        let text = round_trip(&e);
        tables += usize::from(text.contains("rules "));
    }
    assert!(
        tables > 50,
        "only {tables} engines were written with a table"
    );
}

/// Mutations of a file with every feature: no panic, every span inside the
/// text, an engine exactly when there is no error, and every engine that
/// comes out written and read back to itself.
#[test]
fn mutated_files_never_panic_and_valid_ones_round_trip() {
    let pieces = [
        "",
        " ",
        "(",
        ")",
        "{",
        "}",
        ";",
        ",",
        "*",
        "-",
        "inf",
        "nan",
        "and",
        "or",
        "not",
        "any",
        "with",
        "block",
        "function(",
        "\"",
        "1e999",
        "0.5",
        "x",
        "is",
        "=",
        ":",
        "/",
        "..=",
    ];
    let mut rng = Rng::new(0x2545_F491_4F6C_DD1D, random::WRITE);
    let mut valid = 0;
    for _ in 0..3000 {
        let pos = EVERYTHING.floor_char_boundary(rng.below(EVERYTHING.len()));
        let end = EVERYTHING.floor_char_boundary((pos + rng.below(12)).min(EVERYTHING.len()));
        let s = format!(
            "{}{}{}",
            &EVERYTHING[..pos],
            rng.pick(&pieces),
            &EVERYTHING[end..]
        );
        let checked = fuzzy_dsl::compile(&s);
        for d in checked.diagnostics.iter() {
            assert!(d.primary.span.start <= d.primary.span.end && d.primary.span.end <= s.len());
            let _ = d.render("m.fz", &s, false);
        }
        assert_eq!(
            checked.engine.is_some(),
            !checked.diagnostics.has_errors(),
            "{s}"
        );
        if let Some(e) = checked.engine {
            valid += 1;
            let text = write(&e).expect("writes");
            // A renamed name reads back renamed: the names test covers it.
            if !text.contains("// renamed") {
                round_trip(&e);
            }
        }
    }
    assert!(valid > 100, "only {valid} mutations were valid");
}

#[test]
fn a_formula_error_points_into_the_formula() {
    let source = "controller c {
    input x in 0.0 ..= 1.0 { A = ramp(0.0, 1.0) }
    output v in 0.0 ..= 1.0 { L = function(éé + é) M = function(x +) N = function() }
    default v = nan;
    if x is A then v is L;
}";
    let checked = fuzzy_dsl::compile(source);
    let errors: Vec<_> = checked
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .collect();
    assert_eq!(
        errors.len(),
        3,
        "{}",
        checked.diagnostics.render("f.fz", source, false)
    );
    for d in &errors {
        assert!(d.message.starts_with("formula of `"), "{}", d.message);
        let line = &source[..d.primary.span.start];
        assert!(
            line.rsplit("function(")
                .next()
                .is_some_and(|rest| !rest.contains(')'))
        );
        let _ = d.render("f.fz", source, false);
    }
}

/// Brackets hidden from the nesting limit (in a comment or after a quote)
/// are not parsed as a formula's brackets: no stack overflow.
#[test]
fn a_formula_cannot_hide_deep_brackets() {
    let deep = "(".repeat(200_000);
    for (inside, valid) in [
        (format!("/*{deep}*/ x"), true),
        (format!("// {deep}\n x"), true),
        (format!("\"{deep}"), false),
        (format!("x \"{deep}\""), false),
    ] {
        let source = format!(
            "controller c {{ input x in 0.0 ..= 1.0 {{ A = ramp(0.0, 1.0) }}
             output v in 0.0 ..= 1.0 {{ L = function({inside}) }} default v = nan;
             if x is A then v is L; }}"
        );
        let checked = fuzzy_dsl::compile(&source);
        assert_eq!(checked.diagnostics.has_errors(), !valid, "{inside:.20}");
        if let Some(e) = checked.engine {
            let TermKind::Function(f) = &e.outputs[0].terms[0].kind else {
                panic!("a formula")
            };
            assert_eq!(f.text, "x", "a comment before the formula is a comment");
        }
    }
}

/// An FLL engine in the fixed-point class projects to a controller through
/// its `.fz` form, which computes what the engine computes.
#[test]
fn a_fixed_point_fll_engine_projects_through_its_fz_form() {
    let path = "/usr/share/doc/fuzzylite/examples/takagi-sugeno/SimpleDimmer.fll";
    let source = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{path}: {e} (is fuzzylite's documentation installed?)"));
    let checked = fuzzy_dsl::Format::Fll.read(&source);
    let mut engine = checked.engine.expect("reads");
    assert!(checked.controller.is_none(), "its default is NaN");
    // With a number for its default, it is in the fixed-point class.
    engine.outputs[0].default = 0.0;
    let c = engine
        .to_controller()
        .unwrap_or_else(|u| panic!("no controller: {}", u.feature));
    let mut state = engine.state();
    for k in 0..=20 {
        let x = k as f64 / 20.0;
        let want = engine.eval(&mut state, &[x])[0];
        let got = c.eval(&[x])[0];
        assert!(
            (want - got).abs() < 1e-9,
            "at {x}: engine {want}, controller {got}"
        );
    }
}

//! The language's features, each through the whole front end.

fn compile(src: &str) -> fuzzy_dsl::ir::Controller {
    let checked = fuzzy_dsl::compile(src);
    let rendered = checked.diagnostics.render("test.fz", src, false);
    checked.controller.unwrap_or_else(|| panic!("{rendered}"))
}

#[test]
fn if_rules_over_three_inputs_with_product_and() {
    let c = compile(
        "controller three {
            input a: i16 in 0.0 ..= 10.0 { Lo = ramp(10.0, 0.0) Hi = ramp(0.0, 10.0) }
            input b: u8 in 0 ..= 200 { Lo = trap(0, 0, 50, 150) Hi = trap(50, 150, 200, 200) }
            input c: i8 in -100 ..= 100 { Any = rect(-100, 100) }
            output y: i32 in -1000 ..= 1000 { Neg = -500 Pos = 500 }
            default y = 0;
            and = product;
            if a is Hi and b is Hi and c is Any then y is Pos;
            if a is Lo and b is Lo then y is Neg;
        }",
    );
    assert_eq!(c.rules.len(), 2);
    assert_eq!(c.rules[0].antecedent.len(), 3);
    // a = 7.5: Hi = 0.75, Lo = 0.25; b = 100: Lo = (150-100)/100 = 0.5, Hi = 0.5; c: Any = 1.
    // z1 = 0.75·0.5·1 = 0.375, z2 = 0.25·0.5 = 0.125.
    // y = (0.375·500 − 0.125·500) / 0.5 = 125 / 0.5 = 250.
    let y = c.eval(&[7.5, 100.0, 0.0])[0];
    assert!((y - 250.0).abs() < 1e-9, "{y}");
}

#[test]
fn tables_with_separators_empty_cells_and_one_input() {
    let c = compile(
        "controller t {
            const W = 10.0;
            input x: i16 in -W ..= W { Neg = ramp(0.0, -W) Pos = ramp(0.0, W) Zero = tri(-W, 0.0, W) }
            input z: i16 in -W ..= W { Neg = ramp(0.0, -W) Pos = ramp(0.0, W) }
            output left: i16 { Slow = 1.0 Fast = 2.0 }
            output right: i16 { Slow = 1.0 Fast = 2.0 }
            default (left, right) = (0.0, 0.0);
            rules (left, right) by z, x {
                       Neg        Zero         Pos
                Neg:   Fast/Slow  _            Slow/Fast
                Pos:   _          Fast/Fast    _
            }
            rules left by x { Neg: Slow  Zero: Fast  Pos: Slow }
        }",
    );
    // Three non-empty two-input cells plus three one-input rows.
    assert_eq!(c.rules.len(), 6);
    assert_eq!(
        c.describe_rule(0),
        "if z is Neg and x is Neg then left is Fast, right is Slow"
    );
    assert_eq!(c.describe_rule(3), "if x is Neg then left is Slow");
}

#[test]
fn long_names_run_together_when_unambiguous() {
    let c = compile(
        "controller runs {
            input x: i16 in -1 ..= 1 { N = ramp(0, -1) P = ramp(0, 1) Z = tri(-1, 0, 1) }
            output a: i16 { Lo = 1 Hi = 2 }
            output b: i16 { Lo = 1 Hi = 2 }
            default (a, b) = (0, 0);
            rules (a, b) by x { N: HiLo  Z: LoLo  P: LoHi }
        }",
    );
    assert_eq!(c.describe_rule(0), "if x is N then a is Hi, b is Lo");
}

#[test]
fn ambiguous_run_together_cells_are_refused() {
    let src = "controller amb {
        input x: i16 in -1 ..= 1 { N = ramp(0, -1) P = ramp(0, 1) }
        output a: i16 { A = 1 AB = 2 }
        output b: i16 { B = 1 BB = 2 C = 3 }
        default (a, b) = (0, 0);
        rules (a, b) by x { N: ABB  P: AC }
    }";
    let checked = fuzzy_dsl::compile(src);
    assert!(checked.controller.is_none());
    let text = checked.diagnostics.render("amb.fz", src, false);
    assert!(
        text.contains("cell `ABB` can be read as A/BB or AB/B"),
        "{text}"
    );
}

#[test]
fn settings_tolerance_and_strategy_reach_the_ir() {
    let c = compile(
        "controller s {
            input x: i16 in -1 ..= 1 { N = ramp(0, -1) P = ramp(0, 1) }
            output a: i16 { L = 1 H = 2 }
            output b: i16 { L = 1 H = 2 }
            default (a, b) = (0, 0);
            tolerance = 2.0;
            tolerance b = 3.5;
            strategy = table;
            rules (a, b) by x { N: LH  P: HL }
        }",
    );
    assert_eq!(c.outputs[0].tolerance, 2.0);
    assert_eq!(c.outputs[1].tolerance, 3.5);
    assert_eq!(c.strategy, Some(fuzzy_dsl::ir::Strategy::Table));
}

#[test]
fn the_default_is_returned_where_no_rule_fires_never_nan() {
    let c = compile(
        "controller gap {
            input x: i16 in -10 ..= 10 { N = tri(-10, -5, 0) P = tri(0, 5, 10) }
            output y: i16 { L = 1 H = 2 }
            default y = -7;
            rules y by x { N: L  P: H }
        }",
    );
    // At x = 0 and at the ends both triangles are 0.
    assert_eq!(c.eval(&[0.0]), vec![-7.0]);
    assert_eq!(c.eval(&[10.0]), vec![-7.0]);
    assert_eq!(c.eval(&[-99.0]), vec![-7.0]);
    assert_eq!(c.eval(&[5.0]), vec![2.0]);
}

#[test]
fn comments_and_rust_token_spacing_are_accepted() {
    // The text a proc macro sees has tokens separated by spaces: `mm / s`,
    // `- ME`, `..=` kept whole.
    let c = compile(
        "controller spaced { const ME = 150.0 ; /* block */ input e : i16 mm / s ^ 2 in - 1000.0 ..= 1000.0 { N = ramp ( 0.0 , - ME ) P = ramp ( 0.0 , ME ) } output v : i16 { L = 1.0 H = 2.0 } default v = 0.0 ; rules v by e { N : L P : H } // end
        }",
    );
    assert_eq!(c.inputs[0].unit.as_deref(), Some("mm/s^2"));
    assert_eq!(
        c.inputs[0].terms[0].shape,
        fuzzy_dsl::ir::Shape::Ramp {
            from: 0.0,
            to: -150.0
        }
    );
}

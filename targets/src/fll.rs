//! Export to the FuzzyLite Language (FLL) of fuzzylite 6.
//!
//! [`emit`] writes a checked controller as an FLL engine that fuzzylite
//! evaluates to the same values as the reference interpreter
//! ([`fuzzy_dsl::ir::Controller::eval`]):
//!
//! | `.fz`                    | FLL                                              |
//! |--------------------------|--------------------------------------------------|
//! | `controller name`        | `Engine: name`                                   |
//! | `input x … in lo ..= hi` | `InputVariable: x`, `range: lo hi`, `lock-range: true` |
//! | `tri(a, b, c)`           | `Triangle a b c`                                 |
//! | `trap(a, b, c, d)`       | `Trapezoid a b c d`                              |
//! | `ramp(from, to)`         | `Ramp from to`                                   |
//! | `rect(a, b)`             | `Rectangle a b`                                  |
//! | output singleton `H = v` | `Constant v`                                     |
//! | `default y = d`          | `default: d`, `lock-previous: false`             |
//! | (10)                     | `WeightedAverage TakagiSugeno`, `aggregation: none` |
//! | `and = min` / `product`  | `conjunction: Minimum` / `AlgebraicProduct`      |
//! | a rule or table cell     | `rule: if x is A and y is B then v is H and w is L` |
//!
//! Semantics, term by term:
//!
//! - each of fuzzylite's four terms has the edge behaviour of the
//!   [`Shape`] of the same name: a triangle or trapezoid is 0 at its feet and
//!   1 on its peak or plateau (also on a vertical side), a ramp is 0 at
//!   `from` and 1 from `to` on, a rectangle is 1 on both edges;
//! - `lock-range: true` on an input makes fuzzylite clamp the value it is
//!   given to the range, as the interpreter does;
//! - a Takagi–Sugeno weighted average over `Constant` terms without
//!   aggregation is Σ zᵢ·Sᵢ / Σ zᵢ over the triggered rules, and an output
//!   that no rule triggers takes its `default:`.
//!
//! fuzzylite compares floating-point numbers with a tolerance
//! (`fuzzylite::macheps`, 10⁻⁶ by default): it triggers a rule only if its
//! strength is at least about 10⁻⁶, and treats inputs within 10⁻⁶ of a
//! breakpoint as on it. Away from those bands the two evaluations agree to
//! rounding.
//!
//! Numbers are written in Rust's shortest round-trip form, so fuzzylite
//! reads back exactly the `f64` the controller holds. Names are written as
//! declared, except that one equal to a word of fuzzylite's rule syntax
//! (`if`, `is`, `and`, a hedge such as `very`…) gets `_` appended until it is
//! neither such a word nor another name of its scope.

use std::collections::HashSet;
use std::fmt::Write;

use fuzzy_dsl::ir::{And, Controller, Shape};

/// Words fuzzylite's rule parser reads as keywords or hedges, so they cannot
/// name a variable or a term.
const RESERVED: [&str; 12] = [
    "if",
    "is",
    "then",
    "and",
    "or",
    "with",
    "not",
    "any",
    "very",
    "somewhat",
    "extremely",
    "seldom",
];

/// Writes `c` as an FLL engine for fuzzylite 6.
///
/// ```
/// let c = fuzzy_dsl::compile(r#"
///     controller demo {
///         input x: i16 in -100.0 ..= 100.0 { N = ramp(0.0, -100.0) P = ramp(0.0, 100.0) }
///         output y: i16 { L = -50.0 H = 50.0 }
///         default y = 0.0;
///         rules y by x { N: L  P: H }
///     }
/// "#).controller.expect("no errors");
/// let fll = fuzzy_targets::fll::emit(&c);
/// assert!(fll.starts_with("Engine: demo\n"));
/// assert!(fll.contains("  term: N Ramp 0.0 -100.0\n"));
/// assert!(fll.contains("  rule: if x is P then y is H\n"));
/// ```
pub fn emit(c: &Controller) -> String {
    let names = Names::of(c);
    let mut s = String::new();
    let _ = writeln!(s, "Engine: {}", names.engine);

    for (k, input) in c.inputs.iter().enumerate() {
        let _ = writeln!(s, "InputVariable: {}", names.inputs[k]);
        s.push_str("  enabled: true\n");
        let _ = writeln!(s, "  range: {} {}", num(input.lo), num(input.hi));
        s.push_str("  lock-range: true\n");
        for (t, term) in input.terms.iter().enumerate() {
            let _ = writeln!(
                s,
                "  term: {} {}",
                names.input_terms[k][t],
                shape(&term.shape)
            );
        }
    }

    for (k, output) in c.outputs.iter().enumerate() {
        let (lo, hi) = output.range.unwrap_or_else(|| {
            output
                .terms
                .iter()
                .map(|t| t.value)
                .fold((output.default, output.default), |(lo, hi), v| {
                    (lo.min(v), hi.max(v))
                })
        });
        let _ = writeln!(s, "OutputVariable: {}", names.outputs[k]);
        s.push_str("  enabled: true\n");
        let _ = writeln!(s, "  range: {} {}", num(lo), num(hi));
        s.push_str("  lock-range: false\n");
        s.push_str("  aggregation: none\n");
        s.push_str("  defuzzifier: WeightedAverage TakagiSugeno\n");
        let _ = writeln!(s, "  default: {}", num(output.default));
        s.push_str("  lock-previous: false\n");
        for (t, term) in output.terms.iter().enumerate() {
            let _ = writeln!(
                s,
                "  term: {} Constant {}",
                names.output_terms[k][t],
                num(term.value)
            );
        }
    }

    s.push_str("RuleBlock: rules\n");
    s.push_str("  enabled: true\n");
    let conjunction = match c.and {
        And::Min => "Minimum",
        And::Product => "AlgebraicProduct",
    };
    let _ = writeln!(s, "  conjunction: {conjunction}");
    s.push_str("  disjunction: none\n");
    s.push_str("  implication: none\n");
    s.push_str("  activation: General\n");
    for rule in &c.rules {
        let ante: Vec<String> = rule
            .antecedent
            .iter()
            .map(|&(i, t)| format!("{} is {}", names.inputs[i], names.input_terms[i][t]))
            .collect();
        let cons: Vec<String> = rule
            .consequent
            .iter()
            .map(|&(o, t)| format!("{} is {}", names.outputs[o], names.output_terms[o][t]))
            .collect();
        let _ = writeln!(
            s,
            "  rule: if {} then {}",
            ante.join(" and "),
            cons.join(" and ")
        );
    }
    s
}

/// A term's FLL class and parameters.
fn shape(shape: &Shape) -> String {
    match *shape {
        Shape::Triangle { a, b, c } => format!("Triangle {} {} {}", num(a), num(b), num(c)),
        Shape::Trapezoid { a, b, c, d } => {
            format!("Trapezoid {} {} {} {}", num(a), num(b), num(c), num(d))
        }
        Shape::Ramp { from, to } => format!("Ramp {} {}", num(from), num(to)),
        Shape::Rectangle { a, b } => format!("Rectangle {} {}", num(a), num(b)),
    }
}

/// The shortest text that reads back as exactly `x` (`150.0`, `1e-7`).
fn num(x: f64) -> String {
    format!("{x:?}")
}

/// The names the FLL uses, with fuzzylite's reserved words escaped.
struct Names {
    engine: String,
    inputs: Vec<String>,
    input_terms: Vec<Vec<String>>,
    outputs: Vec<String>,
    output_terms: Vec<Vec<String>>,
}

impl Names {
    fn of(c: &Controller) -> Names {
        let variables = escape(
            c.inputs
                .iter()
                .map(|i| i.name.as_str())
                .chain(c.outputs.iter().map(|o| o.name.as_str())),
        );
        let (inputs, outputs) = variables.split_at(c.inputs.len());
        Names {
            engine: c.name.clone(),
            inputs: inputs.to_vec(),
            input_terms: c
                .inputs
                .iter()
                .map(|i| escape(i.terms.iter().map(|t| t.name.as_str())))
                .collect(),
            outputs: outputs.to_vec(),
            output_terms: c
                .outputs
                .iter()
                .map(|o| escape(o.terms.iter().map(|t| t.name.as_str())))
                .collect(),
        }
    }
}

/// The names of one scope, each reserved one suffixed with `_` until it is
/// free.
fn escape<'a>(names: impl Iterator<Item = &'a str> + Clone) -> Vec<String> {
    let mut taken: HashSet<String> = names.clone().map(str::to_string).collect();
    names
        .map(|name| {
            if !RESERVED.contains(&name) {
                return name.to_string();
            }
            let mut n = format!("{name}_");
            while taken.contains(&n) || RESERVED.contains(&n.as_str()) {
                n.push('_');
            }
            taken.insert(n.clone());
            n
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn compile(src: &str) -> Controller {
        let checked = fuzzy_dsl::compile(src);
        checked
            .controller
            .unwrap_or_else(|| panic!("does not check: {:?}", checked.diagnostics))
    }

    fn p3dx() -> Controller {
        compile(include_str!("../../examples/p3dx.fz"))
    }

    fn lines(s: &str) -> Vec<&str> {
        s.lines().collect()
    }

    #[test]
    fn paper_controller_variables() {
        let fll = emit(&p3dx());
        let l = lines(&fll);
        assert_eq!(
            &l[..7],
            [
                "Engine: p3dx",
                "InputVariable: e",
                "  enabled: true",
                "  range: -1000.0 1000.0",
                "  lock-range: true",
                "  term: N Ramp 0.0 -150.0",
                "  term: Z Triangle -150.0 0.0 150.0",
            ]
        );
        assert!(l.contains(&"  term: P Ramp 0.0 100.0"));
        let out = l.iter().position(|x| *x == "OutputVariable: v_l").unwrap();
        assert_eq!(
            &l[out..out + 11],
            [
                "OutputVariable: v_l",
                "  enabled: true",
                "  range: 0.0 400.0",
                "  lock-range: false",
                "  aggregation: none",
                "  defuzzifier: WeightedAverage TakagiSugeno",
                "  default: 0.0",
                "  lock-previous: false",
                "  term: L Constant 100.0",
                "  term: M Constant 200.0",
                "  term: H Constant 300.0",
            ]
        );
    }

    #[test]
    fn paper_controller_rules_follow_table_1() {
        let fll = emit(&p3dx());
        let l = lines(&fll);
        let block = l.iter().position(|x| *x == "RuleBlock: rules").unwrap();
        assert_eq!(
            &l[block..block + 6],
            [
                "RuleBlock: rules",
                "  enabled: true",
                "  conjunction: Minimum",
                "  disjunction: none",
                "  implication: none",
                "  activation: General",
            ]
        );
        let rules: Vec<&str> = l[block + 6..].to_vec();
        assert_eq!(rules.len(), 9);
        assert_eq!(
            rules[0],
            "  rule: if de is N and e is N then v_l is H and v_r is L"
        );
        assert_eq!(
            rules[4],
            "  rule: if de is Z and e is Z then v_l is M and v_r is M"
        );
        assert_eq!(
            rules[8],
            "  rule: if de is P and e is P then v_l is L and v_r is H"
        );
    }

    #[test]
    fn every_shape_product_and_defaults() {
        let c = compile(
            r#"
            controller shapes {
                input x: i16 in -10.0 ..= 10.0 {
                    a = tri(-10.0, -10.0, 0.0)
                    b = trap(-5.0, 0.0, 2.5, 5.0)
                    c = rect(5.0, 10.0)
                    d = ramp(0.1, 1e-7)
                }
                output y: i16 { lo = -0.5 hi = 12.25 }
                default y = 3.0;
                and = product;
                if x is a then y is lo;
                if x is c then y is hi;
            }
            "#,
        );
        let fll = emit(&c);
        for line in [
            "  term: a Triangle -10.0 -10.0 0.0",
            "  term: b Trapezoid -5.0 0.0 2.5 5.0",
            "  term: c Rectangle 5.0 10.0",
            "  term: d Ramp 0.1 1e-7",
            "  range: -0.5 12.25",
            "  default: 3.0",
            "  conjunction: AlgebraicProduct",
            "  rule: if x is a then y is lo",
            "  rule: if x is c then y is hi",
        ] {
            assert!(fll.lines().any(|l| l == line), "no `{line}` in\n{fll}");
        }
    }

    #[test]
    fn numbers_round_trip() {
        for x in [0.1, -1.0 / 3.0, 1e-300, 123456789.125, f64::MAX, -0.0] {
            assert_eq!(num(x).parse::<f64>().unwrap().to_bits(), x.to_bits());
        }
    }

    #[test]
    fn reserved_words_are_escaped() {
        let c = compile(
            r#"
            controller words {
                input very: i16 in 0.0 ..= 1.0 { not = ramp(0.0, 1.0) not_ = ramp(1.0, 0.0) }
                output is: i16 { and = 1.0 }
                default is = 0.0;
                if very is not then is is and;
                if very is not_ then is is and;
            }
            "#,
        );
        let fll = emit(&c);
        assert!(fll.contains("InputVariable: very_\n"), "{fll}");
        assert!(fll.contains("  term: not__ Ramp 0.0 1.0\n"), "{fll}");
        assert!(fll.contains("  term: not_ Ramp 1.0 0.0\n"), "{fll}");
        assert!(
            fll.contains("  rule: if very_ is not__ then is_ is and_\n"),
            "{fll}"
        );
        assert!(
            fll.contains("  rule: if very_ is not_ then is_ is and_\n"),
            "{fll}"
        );
    }
}

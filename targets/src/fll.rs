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
//!   [`Shape`](fuzzy_dsl::ir::Shape) of the same name: a triangle or trapezoid is 0 at its feet and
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
//! The text is [`fuzzy_dsl::fll::write`]'s for the controller's engine
//! ([`Engine::from_controller`]): numbers in their shortest round-trip form,
//! so fuzzylite reads back exactly the `f64` the controller holds; names as
//! declared, except that one equal to a word of fuzzylite's rule syntax
//! (`if`, `is`, `and`, a hedge such as `very`…) gets `_` appended until it is
//! neither such a word nor another name of its scope.

use fuzzy_dsl::engine::Engine;
use fuzzy_dsl::ir::Controller;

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
/// assert!(fll.contains("  term: N Ramp 0 -100\n"));
/// assert!(fll.contains("  rule: if x is P then y is H\n"));
/// ```
pub fn emit(c: &Controller) -> String {
    fuzzy_dsl::fll::write(&Engine::from_controller(c))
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
                "  range: -1000 1000",
                "  lock-range: true",
                "  term: N Ramp 0 -150",
                "  term: Z Triangle -150 0 150",
            ]
        );
        assert!(l.contains(&"  term: P Ramp 0 100"));
        let out = l.iter().position(|x| *x == "OutputVariable: v_l").unwrap();
        assert_eq!(
            &l[out..out + 11],
            [
                "OutputVariable: v_l",
                "  enabled: true",
                "  range: 0 400",
                "  lock-range: false",
                "  aggregation: none",
                "  defuzzifier: WeightedAverage TakagiSugeno",
                "  default: 0",
                "  lock-previous: false",
                "  term: L Constant 100",
                "  term: M Constant 200",
                "  term: H Constant 300",
            ]
        );
    }

    #[test]
    fn paper_controller_rules_follow_table_1() {
        let fll = emit(&p3dx());
        let l = lines(&fll);
        let block = l.iter().position(|x| *x == "RuleBlock:").unwrap();
        assert_eq!(
            &l[block..block + 6],
            [
                "RuleBlock:",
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
            "  term: a Triangle -10 -10 0",
            "  term: b Trapezoid -5 0 2.5 5",
            "  term: c Rectangle 5 10",
            "  term: d Ramp 0.1 1e-7",
            "  range: -0.5 12.25",
            "  default: 3",
            "  conjunction: AlgebraicProduct",
            "  rule: if x is a then y is lo",
            "  rule: if x is c then y is hi",
        ] {
            assert!(fll.lines().any(|l| l == line), "no `{line}` in\n{fll}");
        }
    }

    #[test]
    fn reserved_words_are_escaped() {
        let c = compile(
            r#"
            controller words {
                input very: i16 in 0.0 ..= 1.0 { not = ramp(0.0, 1.0) not_ = ramp(1.0, 0.0) }
                output is: i16 { if = 1.0 }
                default is = 0.0;
                if very is not then is is if;
                if very is not_ then is is if;
            }
            "#,
        );
        let fll = emit(&c);
        assert!(fll.contains("InputVariable: very_\n"), "{fll}");
        assert!(fll.contains("  term: not__ Ramp 0 1\n"), "{fll}");
        assert!(fll.contains("  term: not_ Ramp 1 0\n"), "{fll}");
        assert!(
            fll.contains("  rule: if very_ is not__ then is_ is if_\n"),
            "{fll}"
        );
        assert!(
            fll.contains("  rule: if very_ is not_ then is_ is if_\n"),
            "{fll}"
        );
    }
}

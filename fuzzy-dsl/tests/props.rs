//! Property tests: the front end never panics, the interpreter never yields NaN.

use proptest::prelude::*;

const PAPER: &str = include_str!("../../examples/p3dx.fz");

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn arbitrary_text_never_panics(s in "\\PC{0,200}") {
        let _ = fuzzy_dsl::compile(&s);
    }

    #[test]
    fn mutated_paper_never_panics_and_errors_point_inside(pos in 0usize..PAPER.len(), len in 0usize..12, with in "[ -~]{0,6}") {
        let start = PAPER.floor_char_boundary(pos);
        let end = PAPER.floor_char_boundary((start + len).min(PAPER.len()));
        let mut s = String::from(&PAPER[..start]);
        s.push_str(&with);
        s.push_str(&PAPER[end..]);
        let checked = fuzzy_dsl::compile(&s);
        for d in checked.diagnostics.iter() {
            prop_assert!(d.primary.span.start <= s.len() && d.primary.span.end <= s.len());
            // Rendering must not panic either.
            let _ = d.render("m.fz", &s, false);
        }
        prop_assert_eq!(checked.controller.is_some(), !checked.diagnostics.has_errors());
    }

    #[test]
    fn paper_outputs_stay_within_the_singletons(e in -5000.0f64..5000.0, de in -5000.0f64..5000.0) {
        let c = fuzzy_dsl::compile(PAPER).controller.unwrap();
        for v in c.eval(&[e, de]) {
            // A weighted average of the singletons, up to rounding.
            prop_assert!((100.0 - 1e-9..=300.0 + 1e-9).contains(&v), "{v}");
        }
    }
}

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
        // A valid file has an engine; a controller only in the fixed-point
        // class (a mutation may leave a valid float-only file).
        prop_assert_eq!(checked.engine.is_some(), !checked.diagnostics.has_errors());
        prop_assert!(checked.controller.is_none() || checked.engine.is_some());
    }

    /// A long line anywhere (with multi-byte characters) is cut around the
    /// labels without a panic, and every header keeps the original place.
    #[test]
    fn long_lines_render_in_pieces(pos in 0usize..PAPER.len(), len in 401usize..3000, with in "[ -~]{0,6}") {
        let start = PAPER.floor_char_boundary(pos);
        let s = format!("{}{with}/*{}*/ {}", &PAPER[..start], "é".repeat(len / 2), &PAPER[start..]);
        let checked = fuzzy_dsl::compile(&s);
        for d in checked.diagnostics.iter() {
            let (line, col) = d.line_col(&s);
            let text = d.render("m.fz", &s, false);
            let header = format!("m.fz:{line}:{col}:");
            prop_assert!(text.contains(&header), "{}", text);
        }
    }

    /// The namer splits words as `heck` does, which the back ends used
    /// before it moved here: the same identifiers, up to keyword avoidance.
    #[test]
    fn names_map_as_heck_does(s in "[A-Za-z_][A-Za-z0-9_]{0,10}") {
        use fuzzy_dsl::names;
        use heck::{ToShoutySnakeCase, ToSnakeCase, ToUpperCamelCase};
        let same = |ours: String, theirs: String| {
            ours == theirs || ours == format!("{theirs}_") || ours == format!("_{theirs}")
        };
        prop_assert!(same(names::rust_snake(&s), s.to_snake_case()), "{s}");
        prop_assert!(same(names::c_snake(&s), s.to_snake_case()), "{s}");
        prop_assert!(same(names::shouty(&s), s.to_shouty_snake_case()), "{s}");
        prop_assert!(same(names::rust_type(&s), s.to_upper_camel_case()), "{s}");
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

//! The tunable constants of a `.fz` file, and the file with new values.
//!
//! A constant is tunable when its definition carries a range:
//!
//! ```text
//! const ME = 150.0 tune 20.0 ..= 400.0;   // M of e, mm
//! ```
//!
//! The value is the one the controller has; the range is where a tuner
//! (`fuzzyc tune`) may move it. Every breakpoint, singleton or other
//! constant written with `ME` moves with it. [`tunables`] lists them;
//! [`with_values`] writes the same source with new values in place of the
//! old ones, every other byte (comments, layout, the ranges) kept.
//!
//! ```
//! let src = "controller c {
//!     const M = 150.0 tune 20.0 ..= 400.0;
//!     input e in -1000.0 ..= 1000.0 { N = ramp(0.0, -M) P = ramp(0.0, M) }
//!     output u in -1.0 ..= 1.0 { L = -1.0 R = 1.0 }
//!     default u = 0.0;
//!     rules u by e { N: R  P: L }
//! }";
//! let t = fuzzy_dsl::tune::tunables(src).unwrap();
//! assert_eq!((t[0].name.as_str(), t[0].value, t[0].lo, t[0].hi), ("M", 150.0, 20.0, 400.0));
//! let tuned = fuzzy_dsl::tune::with_values(src, &t, &[37.5]);
//! assert!(tuned.contains("const M = 37.5 tune 20.0 ..= 400.0;"));
//! ```

use std::collections::HashMap;

use crate::check::{Cx, consts};
use crate::diag::{Diagnostics, Span};
use crate::syntax::ast::Item;

/// One tunable constant.
#[derive(Debug, Clone, PartialEq)]
pub struct Tunable {
    /// Its name.
    pub name: String,
    /// Its value in the source.
    pub value: f64,
    /// The lower end of its range.
    pub lo: f64,
    /// The upper end of its range.
    pub hi: f64,
    /// Where its value is written (the expression after `=`).
    pub value_span: Span,
}

/// The tunable constants of `source`, in source order; the diagnostics if
/// it does not parse or its constants do not evaluate (a tuning range
/// that is empty or does not hold the value among them).
pub fn tunables(source: &str) -> Result<Vec<Tunable>, Diagnostics> {
    let def = crate::syntax::parse(source)?;
    let mut cx = Cx::default();
    let values: HashMap<String, (f64, Span)> = consts::collect(&mut cx, &def);
    let diags = cx.diags.sorted();
    if diags.has_errors() {
        return Err(diags);
    }
    let scope = consts::Scope { consts: &values };
    let mut out = Vec::new();
    for item in &def.items {
        let Item::Const {
            name,
            value,
            tune: Some(r),
            ..
        } = item
        else {
            continue;
        };
        // The check above evaluated all three; a failure here would have
        // been reported there.
        let mut cx = Cx::default();
        let (Some(v), Some(lo), Some(hi)) = (
            values.get(&name.name).map(|(v, _)| *v),
            scope.eval(&mut cx, &r.lo),
            scope.eval(&mut cx, &r.hi),
        ) else {
            return Err(cx.diags.sorted());
        };
        out.push(Tunable {
            name: name.name.clone(),
            value: v,
            lo,
            hi,
            value_span: value.span(),
        });
    }
    Ok(out)
}

/// `source` with each tunable's value replaced by the matching entry of
/// `values` (written so that it reads back as the same `f64`). Extra
/// entries of either slice are ignored.
pub fn with_values(source: &str, tunables: &[Tunable], values: &[f64]) -> String {
    let mut edits: Vec<(Span, String)> = tunables
        .iter()
        .zip(values)
        .map(|(t, v)| (t.value_span, number(*v)))
        .collect();
    edits.sort_by_key(|(s, _)| s.start);
    let mut out = String::with_capacity(source.len() + 16 * edits.len());
    let mut at = 0;
    for (span, text) in edits {
        out.push_str(&source[at..span.start]);
        out.push_str(&text);
        at = span.end;
    }
    out.push_str(&source[at..]);
    out
}

/// `v` as a `.fz` number: the shortest decimal that reads back as `v`,
/// with a `.0` on whole numbers (a literal in the language needs no sign
/// of its own: `-5.0` is `-` applied to `5.0`).
fn number(v: f64) -> String {
    let s = format!("{v:?}");
    if s.contains('e') {
        // `{:?}` writes 1e20 or 1e-7; the language reads digits with an
        // exponent, which needs a digit before it, as here.
        s
    } else if s.contains('.') {
        s
    } else {
        format!("{s}.0")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SRC: &str = "controller c {
    const A = 10.0 tune 1.0 ..= 100.0; // first
    const B = A * 2.0;
    const C = -(3.0) tune -10.0 ..= A;
    input e in -1000.0 ..= 1000.0 { N = ramp(0.0, -B) P = ramp(0.0, B) }
    output u in -1.0 ..= 1.0 { L = -1.0 R = 1.0 }
    default u = 0.0;
    rules u by e { N: R  P: L }
}";

    #[test]
    fn lists_and_rewrites_in_place() {
        let t = tunables(SRC).unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!((t[0].value, t[0].lo, t[0].hi), (10.0, 1.0, 100.0));
        // A range may use the constants above it.
        assert_eq!((t[1].value, t[1].lo, t[1].hi), (-3.0, -10.0, 10.0));
        let out = with_values(SRC, &t, &[12.25, -0.1]);
        assert!(out.contains("const A = 12.25 tune 1.0 ..= 100.0; // first"));
        assert!(out.contains("const C = -0.1 tune -10.0 ..= A;"));
        // Everything else is as it was.
        assert_eq!(out.replace("12.25", "10.0").replace("-0.1", "-(3.0)"), SRC);
        let again = tunables(&out).unwrap();
        assert_eq!((again[0].value, again[1].value), (12.25, -0.1));
        assert!(!crate::compile(&out).diagnostics.has_errors());
    }

    #[test]
    fn numbers_read_back_exactly() {
        for v in [0.0, 5.0, -5.0, 0.1, 1.0 / 3.0, 1e20, 1.5e-7, -123456.789] {
            let src = SRC.replacen("const A = 10.0 tune 1.0 ..= 100.0", "const A = 0.0", 1);
            let src = src.replacen(
                "const C = -(3.0) tune -10.0 ..= A",
                "const C = 1.0 tune -1e30 ..= 1e30",
                1,
            );
            let t = tunables(&src).unwrap();
            let out = with_values(&src, &t, &[v]);
            assert_eq!(tunables(&out).unwrap()[0].value, v, "{out}");
        }
    }

    #[test]
    fn bad_ranges_are_errors_with_their_place() {
        let empty = SRC.replacen("tune 1.0 ..= 100.0", "tune 100.0 ..= 1.0", 1);
        let d = tunables(&empty).unwrap_err();
        assert!(
            d.0[0].message.contains("the tuning range of `A` is empty"),
            "{d:?}"
        );
        let outside = SRC.replacen("tune 1.0 ..= 100.0", "tune 20.0 ..= 100.0", 1);
        let d = tunables(&outside).unwrap_err();
        assert!(
            d.0[0]
                .message
                .contains("`A` = 10 is outside its tuning range 20 ..= 100"),
            "{d:?}"
        );
        // The compiler reports the same.
        assert!(crate::compile(&outside).diagnostics.has_errors());
        let syntax = SRC.replacen("tune 1.0 ..= 100.0", "tune 1.0", 1);
        assert!(tunables(&syntax).is_err());
        // No tunables is no error.
        let none = SRC
            .replacen(" tune 1.0 ..= 100.0", "", 1)
            .replacen(" tune -10.0 ..= A", "", 1);
        assert_eq!(tunables(&none).unwrap(), vec![]);
    }
}

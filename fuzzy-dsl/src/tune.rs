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
//! constant written with `ME` moves with it.
//!
//! A rule table is tunable when `tune` follows its inputs
//! (`rules (v_l, v_r) by de, e tune { … }`): each of its cells that is not
//! `_` may become any combination of the outputs' terms, one a
//! [`Tunable`] whose value is the index of its combination in
//! [`Tunable::choices`].
//!
//! [`tunables`] lists them; [`with_values`] writes the same source with
//! new values in place of the old ones, every other byte (comments,
//! layout, the ranges) kept.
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
use crate::diag::{Diagnostic, Diagnostics, Span};
use crate::syntax::ast::{Item, Table};

/// One tunable constant, or one tunable cell of a rule table.
#[derive(Debug, Clone, PartialEq)]
pub struct Tunable {
    /// Its name: the constant's, or `cell ROW/COLUMN` (the row's and the
    /// column's terms; `cell ROW` in a table of one input).
    pub name: String,
    /// Its value in the source: a constant's value, a cell's index in
    /// [`Tunable::choices`].
    pub value: f64,
    /// The lower end of its range (0 for a cell).
    pub lo: f64,
    /// The upper end of its range (a cell's last index).
    pub hi: f64,
    /// Where its value is written (the expression after `=`, or the cell).
    pub value_span: Span,
    /// A cell's texts, one per combination of the outputs' terms, in the
    /// outputs' and their terms' order; empty for a constant.
    pub choices: Vec<String>,
}

impl Tunable {
    /// Whether it is a table's cell (its values are the indices of
    /// [`Tunable::choices`]).
    pub fn is_cell(&self) -> bool {
        !self.choices.is_empty()
    }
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
            choices: Vec::new(),
        });
    }
    for item in &def.items {
        if let Item::Table(t) = item
            && let Some(at) = t.tune
        {
            let n = t
                .outputs
                .iter()
                .map(|o| terms_of(&def.items, &o.name).len())
                .fold(1usize, usize::saturating_mul);
            if n > MAX_CELL_CHOICES {
                let mut d = Diagnostics::default();
                d.0.push(Diagnostic::error(
                    at,
                    format!(
                        "a tunable table's cell may take {n} combinations of its outputs' \
                         terms; at most {MAX_CELL_CHOICES}"
                    ),
                    "tune the outputs' terms in tables of fewer outputs",
                ));
                return Err(d);
            }
            out.extend(cells(&def.items, t));
        }
    }
    Ok(out)
}

/// The most combinations of its outputs' terms a tunable table's cell may
/// take (each cell lists them all).
pub const MAX_CELL_CHOICES: usize = 4096;

/// The names of the terms of output `name`, in order (none if there is no
/// such output).
fn terms_of(items: &[Item], name: &str) -> Vec<String> {
    items
        .iter()
        .find_map(|i| match i {
            Item::Output(d) if d.name.name == name => {
                Some(d.terms.iter().map(|t| t.name.name.clone()).collect())
            }
            _ => None,
        })
        .unwrap_or_default()
}

/// The cells of the tunable table `t`, each with every combination of its
/// outputs' terms. A cell whose terms are not the outputs' is left out
/// (the checker reports it).
fn cells(items: &[Item], t: &Table) -> Vec<Tunable> {
    let terms: Vec<Vec<String>> = t.outputs.iter().map(|o| terms_of(items, &o.name)).collect();
    if terms.iter().any(Vec::is_empty) {
        return Vec::new();
    }
    // Names of one letter each run together (`HL`), as the tables of the
    // examples write them; others are separated by `/`.
    let short = terms.iter().flatten().all(|n| n.chars().count() == 1);
    let mut combos: Vec<Vec<&str>> = vec![Vec::new()];
    for names in &terms {
        combos = combos
            .iter()
            .flat_map(|c| {
                names.iter().map(move |n| {
                    let mut c = c.clone();
                    c.push(n.as_str());
                    c
                })
            })
            .collect();
    }
    let choices: Vec<String> = combos
        .iter()
        .map(|c| c.join(if short { "" } else { "/" }))
        .collect();
    let mut out = Vec::new();
    for row in &t.rows {
        for (j, cell) in row.cells.iter().enumerate() {
            let written: Vec<String> = match cell.parts.as_slice() {
                [one] if one.name == "_" => continue,
                [one] if short && terms.len() > 1 => one.name.chars().map(String::from).collect(),
                parts => parts.iter().map(|p| p.name.clone()).collect(),
            };
            let Some(index) = combos
                .iter()
                .position(|c| c.iter().copied().eq(written.iter().map(String::as_str)))
            else {
                continue;
            };
            let name = match t.header.get(j) {
                Some(col) => format!("cell {}/{}", row.label.name, col.name),
                None => format!("cell {}", row.label.name),
            };
            out.push(Tunable {
                name,
                value: index as f64,
                lo: 0.0,
                hi: (choices.len() - 1) as f64,
                value_span: cell.span,
                choices: choices.clone(),
            });
        }
    }
    out
}

/// `source` with each tunable's value replaced by the matching entry of
/// `values` (written so that it reads back as the same `f64`). Extra
/// entries of either slice are ignored.
pub fn with_values(source: &str, tunables: &[Tunable], values: &[f64]) -> String {
    let mut edits: Vec<(Span, String)> = tunables
        .iter()
        .zip(values)
        .map(|(t, v)| {
            let text = if t.is_cell() {
                let last = t.choices.len() - 1;
                let i = if v.is_finite() {
                    v.round().clamp(0.0, last as f64) as usize
                } else {
                    0
                };
                t.choices[i].clone()
            } else {
                number(*v)
            };
            (t.value_span, text)
        })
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
    fn the_cells_of_a_table_marked_tune_are_tunable() {
        let src = "controller c {
    input a in -1.0 ..= 1.0 { N = ramp(0.0, -1.0) P = ramp(0.0, 1.0) }
    input b in -1.0 ..= 1.0 { N = ramp(0.0, -1.0) P = ramp(0.0, 1.0) }
    output x in 0.0 ..= 2.0 { L = 0.0 H = 2.0 }
    output y in 0.0 ..= 2.0 { L = 0.0 M = 1.0 H = 2.0 }
    default (x, y) = (0.0, 0.0);
    rules (x, y) by a, b tune {
           N    P
        N: LH   _
        P: H/M  HL
    }
}";
        let t = tunables(src).unwrap();
        // Three cells (the `_` is left alone), each one of 2 × 3 pairs.
        let names: Vec<&str> = t.iter().map(|t| t.name.as_str()).collect();
        assert_eq!(names, ["cell N/N", "cell P/N", "cell P/P"]);
        let want = ["LL", "LM", "LH", "HL", "HM", "HH"];
        assert!(
            t.iter()
                .all(|t| t.choices == want && t.lo == 0.0 && t.hi == 5.0)
        );
        assert_eq!(
            t.iter().map(|t| t.value).collect::<Vec<_>>(),
            [2.0, 4.0, 3.0]
        );
        // Rewritten in place, run together as single letters are.
        let out = with_values(src, &t, &[0.0, 5.0, 4.4]);
        assert!(out.contains("N: LL   _\n        P: HH  HM\n"), "{out}");
        assert!(!crate::compile(&out).diagnostics.has_errors(), "{out}");
        let again = tunables(&out).unwrap();
        assert_eq!(
            again.iter().map(|t| t.value).collect::<Vec<_>>(),
            [0.0, 5.0, 4.0]
        );
        // A cell of 13^4 combinations is refused, not listed.
        let many: String = (0..13).map(|k| format!("T{k} = {k}.0 ")).collect();
        let wide = src
            .replace("{ L = 0.0 H = 2.0 }", &format!("{{ {many} }}"))
            .replace("{ L = 0.0 M = 1.0 H = 2.0 }", &format!("{{ {many} }}"))
            .replace("rules (x, y)", "rules (x, y, x, y)");
        let d = tunables(&wide).unwrap_err();
        assert!(d.0[0].message.contains("at most 4096"), "{d:?}");
        // Without `tune`, no cell is.
        assert!(tunables(&src.replace(" tune {", " {")).unwrap().is_empty());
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

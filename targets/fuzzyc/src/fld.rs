//! fuzzylite's FLD data format: a header line of column names, then one
//! line of whitespace-separated numbers per row (`nan`, `inf` and `-inf`
//! spelled out). fuzzylite writes it for `-of fld` and ships its examples'
//! reference data in it.

use std::fmt::{self, Write as _};

/// A parsed FLD file.
#[derive(Debug, Clone, PartialEq)]
pub struct Fld {
    /// The column names, from the header.
    pub names: Vec<String>,
    /// The rows, each with one value per name.
    pub rows: Vec<Vec<f64>>,
    /// The line (from 1) of each row.
    pub lines: Vec<usize>,
}

/// What is wrong with an FLD file, and where (1-based line and column).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FldError {
    /// Line, from 1.
    pub line: usize,
    /// Column (character), from 1.
    pub column: usize,
    /// What was expected.
    pub message: String,
}

impl fmt::Display for FldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}: {}", self.line, self.column, self.message)
    }
}

impl std::error::Error for FldError {}

/// The words of `line` with their 1-based character columns.
fn words(line: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut col = 0;
    let mut start = None;
    let mut out = vec![];
    for (i, ch) in line.char_indices() {
        col += 1;
        match (ch.is_whitespace(), start) {
            (false, None) => start = Some((col, i)),
            (true, Some((c, s))) => {
                out.push((c, &line[s..i]));
                start = None;
            }
            _ => {}
        }
    }
    if let Some((c, s)) = start {
        out.push((c, &line[s..]));
    }
    out.into_iter()
}

/// A value as FLD spells it.
fn value(word: &str) -> Option<f64> {
    match word.to_ascii_lowercase().as_str() {
        "nan" | "-nan" => Some(f64::NAN),
        "inf" | "+inf" | "infinity" => Some(f64::INFINITY),
        "-inf" | "-infinity" => Some(f64::NEG_INFINITY),
        _ => word.parse::<f64>().ok(),
    }
}

/// Parses FLD text. The header is the first non-blank line (a leading `#`
/// is allowed); blank lines are skipped; every row must have one value per
/// name.
pub fn parse(text: &str) -> Result<Fld, FldError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((h, header)) = lines.next() else {
        return Err(FldError {
            line: 1,
            column: 1,
            message: "no header: an FLD file starts with a line of column names".into(),
        });
    };
    let header = header.trim_start().strip_prefix('#').unwrap_or(header);
    let names: Vec<String> = words(header).map(|(_, w)| w.to_string()).collect();
    if names.is_empty() {
        return Err(FldError {
            line: h + 1,
            column: 1,
            message: "the header names no column".into(),
        });
    }
    let mut rows = vec![];
    let mut at = vec![];
    for (n, line) in lines {
        at.push(n + 1);
        let mut row = Vec::with_capacity(names.len());
        for (col, w) in words(line) {
            let v = value(w).ok_or_else(|| FldError {
                line: n + 1,
                column: col,
                message: format!("`{w}` is not a number (nor `nan`, `inf`, `-inf`)"),
            })?;
            row.push(v);
        }
        if row.len() != names.len() {
            return Err(FldError {
                line: n + 1,
                column: 1,
                message: format!(
                    "{} values, but the header names {} columns",
                    row.len(),
                    names.len()
                ),
            });
        }
        rows.push(row);
    }
    Ok(Fld {
        names,
        rows,
        lines: at,
    })
}

/// One value as fuzzylite writes it with `-decimals 9`.
fn show(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        format!("{v:.9}")
    }
}

/// FLD text: the header, then each row with 9 decimals.
pub fn write(names: &[String], rows: &[Vec<f64>]) -> String {
    let mut s = names.join(" ");
    s.push('\n');
    for r in rows {
        let cells: Vec<String> = r.iter().map(|&v| show(v)).collect();
        let _ = writeln!(s, "{}", cells.join(" "));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_what_it_writes() {
        let names = vec!["a".to_string(), "b".to_string()];
        let rows = vec![vec![0.0, -1.5], vec![f64::NAN, f64::INFINITY]];
        let text = write(&names, &rows);
        assert_eq!(text, "a b\n0.000000000 -1.500000000\nnan inf\n");
        let back = parse(&text).unwrap();
        assert_eq!(back.names, names);
        assert_eq!(back.rows[0], rows[0]);
        assert!(back.rows[1][0].is_nan() && back.rows[1][1] == f64::INFINITY);
    }

    #[test]
    fn errors_say_where() {
        let e = parse("x y\n1 2\n3 oops\n").unwrap_err();
        assert_eq!((e.line, e.column), (3, 3), "{e}");
        assert!(e.message.contains("`oops`"));
        let e = parse("x y\n\n1 2 3\n").unwrap_err();
        assert_eq!(e.line, 3, "{e}");
        assert!(e.message.contains("3 values"));
        assert_eq!(parse("  \n").unwrap_err().line, 1);
    }

    #[test]
    fn a_hash_header_and_a_bom_are_taken() {
        let f = parse("\u{feff}#x\ty\n1\t2\n").unwrap();
        assert_eq!(f.names, ["x", "y"]);
        assert_eq!(f.rows, [vec![1.0, 2.0]]);
    }
}

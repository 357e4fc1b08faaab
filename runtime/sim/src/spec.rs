//! Paths and start poses from text: `circle:xc,yc,R`,
//! `ellipse:x1,y1,x2,y2,K`, `polyline:FILE.csv` (and `arcs:FILE.csv`),
//! all in mm; start poses `x,y,heading` in mm, mm and degrees from the
//! x-axis (the P2OS convention; converted to the paper's φ once, by
//! [`Pose::from_p2os`]). The parsers fit clap's `value_parser`.

use std::fmt;
use std::path::{Path, PathBuf};

use fuzzy_runtime::kinematics::Pose;
use fuzzy_runtime::path::{PathSpec, Point};

/// The runtime's path, owning its points so it outlives the text it came
/// from ([`PathSpec::as_slice`] lends it to a loop).
pub type OwnedPathSpec = PathSpec<Vec<Point>>;

/// A bad path or start pose, or an unreadable polyline file.
#[derive(Debug, Clone, PartialEq)]
pub enum SpecError {
    /// No `kind:` prefix.
    Form {
        /// The text given.
        text: String,
    },
    /// A kind other than circle, ellipse, polyline, arcs.
    UnknownKind {
        /// The kind given.
        kind: String,
    },
    /// The wrong number of comma-separated numbers.
    Count {
        /// What was being read, with its form.
        what: &'static str,
        /// Numbers expected.
        expected: usize,
        /// Numbers found.
        found: usize,
    },
    /// A value that is not a finite number.
    NotANumber {
        /// What was being read, with its form.
        what: &'static str,
        /// The value.
        value: String,
    },
    /// A circle's radius at or below zero.
    Radius(f32),
    /// An ellipse whose K does not exceed the focal distance.
    Foci {
        /// K, mm.
        k: f32,
        /// The distance between the foci, mm.
        focal: f32,
    },
    /// A polyline file that cannot be read.
    Read {
        /// The file.
        file: PathBuf,
        /// The system's reason.
        reason: String,
    },
    /// A line of a polyline file that is not `x,y`.
    Line {
        /// The file, if read from one.
        file: Option<PathBuf>,
        /// Line number, from 1.
        line: usize,
        /// The line.
        text: String,
    },
    /// A polyline of fewer than two points.
    TooFewPoints {
        /// The file, if read from one.
        file: Option<PathBuf>,
        /// Points found.
        found: usize,
    },
}

const FORMS: &str = "expected `circle:XC,YC,R`, `ellipse:X1,Y1,X2,Y2,K`, \
                     `polyline:FILE.csv` or `arcs:FILE.csv` (mm)";

impl fmt::Display for SpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let file = |file: &Option<PathBuf>| {
            file.as_ref()
                .map_or(String::new(), |p| format!("{}: ", p.display()))
        };
        match self {
            Self::Form { text } => write!(f, "`{text}`: {FORMS}"),
            Self::UnknownKind { kind } => write!(f, "unknown path kind `{kind}`; {FORMS}"),
            Self::Count {
                what,
                expected,
                found,
            } => write!(
                f,
                "{what}: expected {expected} numbers separated by commas, got {found}"
            ),
            Self::NotANumber { what, value } => {
                write!(f, "{what}: `{value}` is not a finite number")
            }
            Self::Radius(r) => write!(f, "circle: the radius must be above zero, got {r}"),
            Self::Foci { k, focal } => write!(
                f,
                "ellipse: K ({k}) must exceed the distance between the foci ({focal:.1})"
            ),
            Self::Read { file, reason } => write!(
                f,
                "polyline: cannot read `{}`: {reason} (expected a CSV of x,y in mm, one point a line)",
                file.display()
            ),
            Self::Line {
                file: name,
                line,
                text,
            } => write!(
                f,
                "{}line {line}: expected `x,y` (two numbers, mm), got `{text}`",
                file(name)
            ),
            Self::TooFewPoints { file: name, found } => write!(
                f,
                "{}a polyline needs at least 2 points, found {found}",
                file(name)
            ),
        }
    }
}

impl std::error::Error for SpecError {}

/// Parses `n` comma-separated finite numbers; `what` names them in errors.
pub fn numbers(text: &str, n: usize, what: &'static str) -> Result<Vec<f32>, SpecError> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != n {
        return Err(SpecError::Count {
            what,
            expected: n,
            found: parts.len(),
        });
    }
    parts
        .iter()
        .map(|p| {
            p.parse::<f32>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| SpecError::NotANumber {
                    what,
                    value: (*p).to_string(),
                })
        })
        .collect()
}

/// Parses a path (`circle:…`, `ellipse:…`, `polyline:FILE`, `arcs:FILE`);
/// polyline files are read relative to the current directory.
pub fn parse_path(text: &str) -> Result<OwnedPathSpec, SpecError> {
    let (kind, rest) = text.split_once(':').ok_or_else(|| SpecError::Form {
        text: text.to_string(),
    })?;
    match kind.trim() {
        "circle" => {
            let v = numbers(rest, 3, "circle:XC,YC,R")?;
            if v[2] <= 0.0 {
                return Err(SpecError::Radius(v[2]));
            }
            Ok(PathSpec::Circle {
                center: (v[0], v[1]),
                radius: v[2],
            })
        }
        "ellipse" => {
            let v = numbers(rest, 5, "ellipse:X1,Y1,X2,Y2,K")?;
            let focal = ((v[2] - v[0]).powi(2) + (v[3] - v[1]).powi(2)).sqrt();
            if v[4] <= focal {
                return Err(SpecError::Foci { k: v[4], focal });
            }
            Ok(PathSpec::Ellipse {
                focus1: (v[0], v[1]),
                focus2: (v[2], v[3]),
                k: v[4],
            })
        }
        k @ ("polyline" | "arcs") => {
            let (points, closed) = read_points(Path::new(rest.trim()))?;
            Ok(if k == "arcs" {
                PathSpec::Arcs { points, closed }
            } else {
                PathSpec::Polyline { points, closed }
            })
        }
        other => Err(SpecError::UnknownKind {
            kind: other.to_string(),
        }),
    }
}

/// Points along `path` for drawing it (closed curves closed).
pub fn outline<P: AsRef<[Point]>>(path: &PathSpec<P>, n: usize) -> Vec<Point> {
    let n = n.max(8);
    let ring = |f: &dyn Fn(f32) -> Point| -> Vec<Point> {
        (0..=n)
            .map(|i| f(i as f32 / n as f32 * std::f32::consts::TAU))
            .collect()
    };
    match path {
        PathSpec::Circle { center, radius } => {
            ring(&|a: f32| (center.0 + radius * a.cos(), center.1 + radius * a.sin()))
        }
        PathSpec::Ellipse { focus1, focus2, k } => {
            let (cx, cy) = ((focus1.0 + focus2.0) / 2.0, (focus1.1 + focus2.1) / 2.0);
            let (a, c) = (
                k / 2.0,
                ((focus2.0 - focus1.0).hypot(focus2.1 - focus1.1)) / 2.0,
            );
            let b = (a * a - c * c).max(0.0).sqrt();
            let rot = (focus2.1 - focus1.1).atan2(focus2.0 - focus1.0);
            ring(&|t: f32| {
                let (x, y) = (a * t.cos(), b * t.sin());
                (
                    cx + x * rot.cos() - y * rot.sin(),
                    cy + x * rot.sin() + y * rot.cos(),
                )
            })
        }
        PathSpec::Polyline { points, closed } | PathSpec::Arcs { points, closed } => {
            let points = points.as_ref();
            let mut p = points.to_vec();
            if *closed && let Some(&first) = points.first() {
                p.push(first);
            }
            p
        }
    }
}

/// Reads polyline points: one `x,y` pair (mm) a line; blank lines, lines
/// starting with `#` and a non-numeric header line are skipped; a line
/// `closed` (anywhere) closes the path.
pub fn read_points(file: &Path) -> Result<(Vec<Point>, bool), SpecError> {
    let text = std::fs::read_to_string(file).map_err(|e| SpecError::Read {
        file: file.to_path_buf(),
        reason: e.to_string(),
    })?;
    parse_points(&text).map_err(|e| match e {
        SpecError::Line { line, text, .. } => SpecError::Line {
            file: Some(file.to_path_buf()),
            line,
            text,
        },
        SpecError::TooFewPoints { found, .. } => SpecError::TooFewPoints {
            file: Some(file.to_path_buf()),
            found,
        },
        other => other,
    })
}

/// [`read_points`] on text.
pub fn parse_points(text: &str) -> Result<(Vec<Point>, bool), SpecError> {
    let mut points = Vec::new();
    let mut closed = false;
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        if line.eq_ignore_ascii_case("closed") {
            closed = true;
            continue;
        }
        let cols: Vec<&str> = line.split(',').map(str::trim).collect();
        let parsed = match cols.as_slice() {
            [x, y] => x.parse::<f32>().ok().zip(y.parse::<f32>().ok()),
            _ => None,
        };
        match parsed {
            Some((x, y)) if x.is_finite() && y.is_finite() => points.push((x, y)),
            _ if points.is_empty() && n == 0 => {} // a header such as `x_mm,y_mm`
            _ => {
                return Err(SpecError::Line {
                    file: None,
                    line: n + 1,
                    text: line.to_string(),
                });
            }
        }
    }
    if points.len() < 2 {
        return Err(SpecError::TooFewPoints {
            file: None,
            found: points.len(),
        });
    }
    Ok((points, closed))
}

/// Parses `--start x,y,heading` (mm, mm, degrees from the x-axis).
pub fn parse_start(text: &str) -> Result<Pose, SpecError> {
    let v = numbers(text, 3, "X,Y,HEADING (mm, mm, degrees from the x-axis)")?;
    Ok(Pose::from_p2os(v[0], v[1], v[2].to_radians()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn good_specs() {
        assert_eq!(
            parse_path("circle:0,0,1500").unwrap(),
            PathSpec::Circle {
                center: (0.0, 0.0),
                radius: 1500.0
            }
        );
        let e = parse_path("ellipse: -800, 0, 800, 0, 3000").unwrap();
        assert!(matches!(e, PathSpec::Ellipse { k, .. } if k == 3000.0));
        let p = parse_start("100,-200,90").unwrap();
        // 90° from the x-axis faces +y, which is φ = 0.
        assert!(p.phi.abs() < 1e-6 && p.x == 100.0 && p.y == -200.0);
    }

    #[test]
    fn bad_specs_say_what_was_expected() {
        for (text, needle) in [
            ("circle:0,0", "expected 3 numbers"),
            ("circle:0,0,abc", "`abc` is not a finite number"),
            ("circle:0,0,-5", "radius must be above zero"),
            ("square:1", "unknown path kind `square`"),
            ("1,2,3", "expected `circle:"),
            ("ellipse:0,0,1000,0,500", "must exceed the distance"),
            ("polyline:/nonexistent/x.csv", "cannot read"),
        ] {
            let err = parse_path(text).unwrap_err().to_string();
            assert!(err.contains(needle), "{text}: {err}");
        }
        assert!(
            parse_start("1,2")
                .unwrap_err()
                .to_string()
                .contains("expected 3 numbers")
        );
    }

    #[test]
    fn csv_points() {
        let (p, closed) =
            parse_points("x_mm,y_mm\n0,0\n# a comment\n1000, 0\n\n1000,500\n").unwrap();
        assert_eq!(p, vec![(0.0, 0.0), (1000.0, 0.0), (1000.0, 500.0)]);
        assert!(!closed);
        assert!(parse_points("0,0\n1,1\nclosed\n").unwrap().1);
        let err = parse_points("0,0\n1,x\n").unwrap_err().to_string();
        assert!(err.contains("line 2") && err.contains("`1,x`"), "{err}");
        assert!(
            parse_points("0,0\n")
                .unwrap_err()
                .to_string()
                .contains("at least 2")
        );
    }

    #[test]
    fn outlines_lie_on_their_paths() {
        let e: OwnedPathSpec = PathSpec::Ellipse {
            focus1: (-800.0, 200.0),
            focus2: (800.0, 200.0),
            k: 3000.0,
        };
        let mut t = fuzzy_runtime::path::PathTracker::new(e.as_slice());
        for p in outline(&e, 64) {
            assert!(t.error(p).e_mm.abs() < 0.5, "{p:?}");
        }
    }
}

//! Paths and start poses from text: `circle:xc,yc,R`,
//! `ellipse:x1,y1,x2,y2,K`, `polyline:FILE.csv` (and `arcs:FILE.csv`),
//! all in mm; start poses `x,y,heading` in mm, mm and degrees from the
//! x-axis (the P2OS convention; converted to the paper's φ once, by
//! [`Pose::from_p2os`]). The parsers fit clap's `value_parser`.
//!
//! Every number must be finite in `f32` (the runtime's type) and within
//! a real room: coordinates and lengths at most [`MAX_MM`] in magnitude,
//! headings at most [`MAX_HEADING_DEG`]. A polyline file is read up to
//! [`MAX_FILE_BYTES`]; a UTF-8 byte-order mark at its top is skipped.

use std::fmt;
use std::io::Read as _;
use std::path::{Path, PathBuf};

use fuzzy_runtime::kinematics::Pose;
use fuzzy_runtime::path::{PathSpec, Point};

/// The runtime's path, owning its points so it outlives the text it came
/// from ([`PathSpec::as_slice`] lends it to a loop).
pub type OwnedPathSpec = PathSpec<Vec<Point>>;

/// The largest magnitude of a coordinate or a length (radius, K) in a path
/// or a start pose, mm: 1 km, a generous room or field for a P3-DX.
///
/// Why this bound: positions are `f32`, whose 24-bit significand resolves
/// 1/16 mm at 10⁶ mm, well below the 2 mm the robot moves in one 100 ms
/// control step at the slowest VEL2 speed (20 mm/s), so e and e′ = Δe/Δt
/// keep their meaning; at 10⁷ mm the resolution is already 1 mm. Squared
/// distances (10¹² mm² and sums of them) stay far below `f32`'s 3.4·10³⁸,
/// and a figure of the run spans at most a few km.
pub const MAX_MM: f32 = 1.0e6;

/// The largest magnitude of a start heading, degrees (one turn each way).
pub const MAX_HEADING_DEG: f32 = 360.0;

/// The largest polyline file read, bytes (16 MiB, about a million points).
pub const MAX_FILE_BYTES: u64 = 16 << 20;

/// What is wrong with one number.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NumberProblem {
    /// Not a number at all, or infinite or NaN.
    NotFinite,
    /// A finite number too large for `f32` (magnitude 3.4·10³⁸ or more).
    F32Overflow,
    /// A nonzero number too small for a normal `f32` (below 1.2·10⁻³⁸).
    F32Underflow,
    /// A number that `f32` holds, outside the range allowed here.
    Beyond(&'static str),
}

impl fmt::Display for NumberProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotFinite => f.write_str("is not a finite number"),
            Self::F32Overflow => {
                f.write_str("is out of range for f32: its magnitude must be below 3.4e38")
            }
            Self::F32Underflow => {
                f.write_str("is too small for f32: a nonzero magnitude must be at least 1.2e-38")
            }
            Self::Beyond(limit) => write!(f, "is out of range: {limit}"),
        }
    }
}

/// The limit of coordinates and lengths, as [`NumberProblem::Beyond`] says it.
const MM_LIMIT: &str = "coordinates and lengths are at most 1e6 mm (1 km) in magnitude";
/// The limit of headings.
const HEADING_LIMIT: &str = "a heading is at most 360 degrees in magnitude";

/// Parses one number as the runtime holds it: finite in `f32`, and not a
/// nonzero value that `f32` would flush to zero or a subnormal.
pub fn parse_f32(text: &str) -> Result<f32, NumberProblem> {
    let v: f64 = text
        .trim()
        .parse()
        .ok()
        .filter(|v: &f64| v.is_finite())
        .ok_or(NumberProblem::NotFinite)?;
    if v.abs() >= f64::from(f32::MAX) {
        return Err(NumberProblem::F32Overflow);
    }
    if v != 0.0 && v.abs() < f64::from(f32::MIN_POSITIVE) {
        return Err(NumberProblem::F32Underflow);
    }
    Ok(v as f32)
}

/// [`parse_f32`], then at most `max` in magnitude (`limit` says so).
fn parse_within(text: &str, max: f32, limit: &'static str) -> Result<f32, NumberProblem> {
    let v = parse_f32(text)?;
    if v.abs() > max {
        return Err(NumberProblem::Beyond(limit));
    }
    Ok(v)
}

/// A number for people: shortest round-trip digits, scientific when it is
/// very large or very small (`1e-30`, not thirty zeros).
pub fn show(v: f32) -> String {
    let a = v.abs();
    if a == 0.0 || (1e-4..1e9).contains(&a) || !a.is_finite() {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// What is wrong with a line of a polyline file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LineProblem {
    /// Not two comma-separated fields.
    Fields,
    /// A field that is not an acceptable number.
    Number {
        /// The field as written.
        value: String,
        /// Why.
        problem: NumberProblem,
    },
}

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
    /// A value that is not an acceptable number.
    Number {
        /// What was being read, with its form.
        what: &'static str,
        /// The value as written.
        value: String,
        /// Why it is refused.
        problem: NumberProblem,
    },
    /// A circle's radius at or below zero, as written.
    Radius(String),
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
        /// Column of the bad field (the line's start for a bad field
        /// count), in characters from 1.
        column: usize,
        /// The line.
        text: String,
        /// What is wrong with it.
        problem: LineProblem,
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
            Self::Number {
                what,
                value,
                problem,
            } => write!(f, "{what}: `{value}` {problem}"),
            Self::Radius(r) => write!(f, "circle: the radius must be above zero, got {r}"),
            Self::Foci { k, focal } => write!(
                f,
                "ellipse: K ({}) must exceed the distance between the foci ({focal:.1})",
                show(*k)
            ),
            Self::Read { file, reason } => write!(
                f,
                "polyline: cannot read `{}`: {reason} (expected a CSV of x,y in mm, one point a line)",
                file.display()
            ),
            Self::Line {
                file: name,
                line,
                column,
                text,
                problem,
            } => {
                write!(f, "{}line {line}, column {column}: ", file(name))?;
                match problem {
                    LineProblem::Fields => {
                        write!(f, "expected `x,y` (two numbers, mm), got `{text}`")
                    }
                    LineProblem::Number { value, problem } => {
                        write!(f, "`{value}` {problem} (the line is `{text}`)")
                    }
                }
            }
            Self::TooFewPoints { file: name, found } => write!(
                f,
                "{}a polyline needs at least 2 points, found {found}",
                file(name)
            ),
        }
    }
}

impl std::error::Error for SpecError {}

/// Parses `n` comma-separated numbers, each finite in `f32`; `what` names
/// them in errors. Ranges are the caller's.
pub fn numbers(text: &str, n: usize, what: &'static str) -> Result<Vec<f32>, SpecError> {
    numbers_with(text, n, what, |_, v| parse_f32(v))
}

/// [`numbers`], each checked by `parse(index, text)`.
fn numbers_with(
    text: &str,
    n: usize,
    what: &'static str,
    parse: impl Fn(usize, &str) -> Result<f32, NumberProblem>,
) -> Result<Vec<f32>, SpecError> {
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
        .enumerate()
        .map(|(k, p)| {
            parse(k, p).map_err(|problem| SpecError::Number {
                what,
                value: (*p).to_string(),
                problem,
            })
        })
        .collect()
}

/// Coordinates and lengths: within ±[`MAX_MM`].
fn mm(text: &str, n: usize, what: &'static str) -> Result<Vec<f32>, SpecError> {
    numbers_with(text, n, what, |_, v| parse_within(v, MAX_MM, MM_LIMIT))
}

/// Parses a path (`circle:…`, `ellipse:…`, `polyline:FILE`, `arcs:FILE`);
/// polyline files are read relative to the current directory.
pub fn parse_path(text: &str) -> Result<OwnedPathSpec, SpecError> {
    let (kind, rest) = text.split_once(':').ok_or_else(|| SpecError::Form {
        text: text.to_string(),
    })?;
    match kind.trim() {
        "circle" => {
            let v = mm(rest, 3, "circle:XC,YC,R")?;
            if v[2] <= 0.0 {
                let r = rest.rsplit(',').next().unwrap_or("").trim();
                return Err(SpecError::Radius(r.to_string()));
            }
            Ok(PathSpec::Circle {
                center: (v[0], v[1]),
                radius: v[2],
            })
        }
        "ellipse" => {
            let v = mm(rest, 5, "ellipse:X1,Y1,X2,Y2,K")?;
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
/// `closed` (anywhere) closes the path. A UTF-8 byte-order mark at the top
/// is skipped; files over [`MAX_FILE_BYTES`] are refused.
pub fn read_points(file: &Path) -> Result<(Vec<Point>, bool), SpecError> {
    let read = |reason: String| SpecError::Read {
        file: file.to_path_buf(),
        reason,
    };
    let f = std::fs::File::open(file).map_err(|e| read(e.to_string()))?;
    let mut bytes = Vec::new();
    f.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| read(e.to_string()))?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(read(format!("larger than {} MiB", MAX_FILE_BYTES >> 20)));
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        read(format!(
            "not UTF-8 text (byte {} is not valid UTF-8)",
            e.utf8_error().valid_up_to() + 1
        ))
    })?;
    parse_points(&text).map_err(|e| match e {
        SpecError::Line {
            line,
            column,
            text,
            problem,
            ..
        } => SpecError::Line {
            file: Some(file.to_path_buf()),
            line,
            column,
            text,
            problem,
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
    // A byte-order mark is not part of the first line (editors on Windows
    // write one); columns are counted after it, as editors show them.
    let text = text.strip_prefix('\u{FEFF}').unwrap_or(text);
    let mut points = Vec::new();
    let mut closed = false;
    for (n, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        if line.eq_ignore_ascii_case("closed") {
            closed = true;
            continue;
        }
        let column = |field: &str| {
            let at = field.as_ptr() as usize - raw.as_ptr() as usize;
            raw[..at].chars().count() + 1
        };
        let bad = |column: usize, problem: LineProblem| SpecError::Line {
            file: None,
            line: n + 1,
            column,
            text: line.to_string(),
            problem,
        };
        let cols: Vec<&str> = raw.split(',').map(str::trim).collect();
        // A header such as `x_mm,y_mm`: the first line, with no number in it.
        let header = n == 0 && cols.iter().all(|c| parse_f32(c).is_err());
        let [x, y] = cols.as_slice() else {
            if header {
                continue;
            }
            return Err(bad(column(line), LineProblem::Fields));
        };
        let parsed = [x, y].map(|f| (f, parse_within(f, MAX_MM, MM_LIMIT)));
        match parsed {
            [(_, Ok(x)), (_, Ok(y))] => points.push((x, y)),
            _ if header => {}
            [(f, Err(problem)), _] | [_, (f, Err(problem))] => {
                return Err(bad(
                    column(f),
                    LineProblem::Number {
                        value: (*f).to_string(),
                        problem,
                    },
                ));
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

/// Parses `--start x,y,heading` (mm, mm, degrees from the x-axis): x and
/// y within ±[`MAX_MM`], the heading within ±[`MAX_HEADING_DEG`].
pub fn parse_start(text: &str) -> Result<Pose, SpecError> {
    let v = numbers_with(
        text,
        3,
        "X,Y,HEADING (mm, mm, degrees from the x-axis)",
        |k, v| {
            if k == 2 {
                parse_within(v, MAX_HEADING_DEG, HEADING_LIMIT)
            } else {
                parse_within(v, MAX_MM, MM_LIMIT)
            }
        },
    )?;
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
        assert!(
            err.contains("line 2, column 3") && err.contains("`x` is not a finite number"),
            "{err}"
        );
        assert!(err.contains("`1,x`"), "{err}");
        assert!(
            parse_points("0,0\n")
                .unwrap_err()
                .to_string()
                .contains("at least 2")
        );
    }

    #[test]
    fn a_byte_order_mark_keeps_the_first_point() {
        // Before: the BOM made `0,0` unreadable and it was skipped as a header.
        let (p, _) = parse_points("\u{FEFF}0,0\n1000,0\n1000,500\n").unwrap();
        assert_eq!(p, vec![(0.0, 0.0), (1000.0, 0.0), (1000.0, 500.0)]);
        let (p, _) = parse_points("\u{FEFF}x_mm,y_mm\n0,0\n1,1\n").unwrap();
        assert_eq!(p, vec![(0.0, 0.0), (1.0, 1.0)]);
        // Columns are counted as an editor shows them, after the mark.
        let err = parse_points("\u{FEFF}0, nope\n1,1\n")
            .unwrap_err()
            .to_string();
        assert!(err.contains("line 1, column 4"), "{err}");
        // Three numbers on the first line are not a header to skip.
        let err = parse_points("1,2,3\n0,0\n1,1\n").unwrap_err().to_string();
        assert!(err.contains("line 1, column 1: expected `x,y`"), "{err}");
    }

    #[test]
    fn a_bom_file_on_disk_keeps_its_first_point() {
        let file = std::env::temp_dir().join(format!("fuzzy-spec-bom-{}.csv", std::process::id()));
        std::fs::write(&file, b"\xEF\xBB\xBF-500,-400\n1500,-400\n1500,1000\n").unwrap();
        let spec = parse_path(&format!("polyline:{}", file.display())).unwrap();
        let _ = std::fs::remove_file(&file);
        match spec {
            PathSpec::Polyline { points, .. } => assert_eq!(points[0], (-500.0, -400.0)),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn geometry_is_finite_in_f32_and_room_sized() {
        for (text, needle) in [
            // Values f64 holds and f32 does not: said so, not "not a number".
            (
                "circle:0,0,1e300",
                "`1e300` is out of range for f32: its magnitude must be below 3.4e38",
            ),
            (
                "circle:0,0,1e-300",
                "`1e-300` is too small for f32: a nonzero magnitude must be at least 1.2e-38",
            ),
            (
                "circle:0,0,1e20",
                "`1e20` is out of range: coordinates and lengths are at most 1e6 mm",
            ),
            ("circle:1e20,0,1500", "`1e20` is out of range"),
            ("circle:0,0,0", "the radius must be above zero, got 0"),
            ("circle:0,0,-0.0", "the radius must be above zero, got -0.0"),
            ("circle:0,0,inf", "`inf` is not a finite number"),
            ("circle:0,0,NaN", "`NaN` is not a finite number"),
            ("ellipse:0,0,0,0,2e6", "`2e6` is out of range"),
        ] {
            let err = parse_path(text).unwrap_err().to_string();
            assert!(err.contains(needle), "{text}: {err}");
        }
        assert!(parse_path("circle:-1e6,1e6,1e6").is_ok());
        for (text, needle) in [
            (
                "1e20,0,90",
                "`1e20` is out of range: coordinates and lengths",
            ),
            ("0,-1000001,90", "`-1000001` is out of range"),
            (
                "0,0,1e9",
                "`1e9` is out of range: a heading is at most 360 degrees",
            ),
            ("0,0,nan", "`nan` is not a finite number"),
        ] {
            let err = parse_start(text).unwrap_err().to_string();
            assert!(err.contains(needle), "{text}: {err}");
        }
        assert!(parse_start("-1e6,1e6,-360").is_ok());
        let err = parse_points("0,0\n1e7, 0\n").unwrap_err().to_string();
        assert!(
            err.contains("line 2, column 1: `1e7` is out of range"),
            "{err}"
        );
        let err = parse_points("0,0\n1,  3e38\n2,2\n")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("line 2, column 5: `3e38` is out of range"),
            "{err}"
        );
    }

    #[test]
    fn numbers_are_shown_short() {
        assert_eq!(show(1500.0), "1500");
        assert_eq!(show(0.25), "0.25");
        assert_eq!(show(1e-30), "1e-30");
        assert_eq!(show(3e20), "3e20");
        assert_eq!(show(0.0), "0");
    }

    #[test]
    fn a_huge_polyline_file_is_refused_not_read_to_the_end() {
        // /dev/zero never ends: it must be cut at the size limit.
        let zero = Path::new("/dev/zero");
        if zero.exists() {
            let err = read_points(zero).unwrap_err().to_string();
            assert!(err.contains("larger than 16 MiB"), "{err}");
        }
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

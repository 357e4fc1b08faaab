//! Paths and start poses from the command line: `circle:xc,yc,R`,
//! `ellipse:x1,y1,x2,y2,K`, `polyline:FILE.csv` (and `arcs:FILE.csv`),
//! all in mm; start poses `x,y,heading` in mm, mm and degrees from the
//! x-axis (the P2OS convention; converted to the paper's φ once, by
//! [`Pose::from_p2os`]).

use std::fmt;
use std::path::{Path, PathBuf};

use fuzzy_runtime::kinematics::Pose;
use fuzzy_runtime::path::{PathSpec, Point};

/// A path that owns its points, so it outlives the text it came from.
#[derive(Debug, Clone, PartialEq)]
pub enum OwnedPath {
    /// A circle (7), followed counter-clockwise.
    Circle {
        /// Centre, mm.
        center: Point,
        /// Radius, mm.
        radius: f32,
    },
    /// An ellipse (9) by its foci and the sum of distances K, counter-clockwise.
    Ellipse {
        /// First focus, mm.
        focus1: Point,
        /// Second focus, mm.
        focus2: Point,
        /// Sum of distances, mm.
        k: f32,
    },
    /// A polyline (12)–(15), or arcs through its points (16).
    Polyline {
        /// Points in travel order, mm.
        points: Vec<Point>,
        /// Whether the last point joins the first.
        closed: bool,
        /// Follow by arcs (16) instead of segments.
        arcs: bool,
    },
}

/// A bad `--path` or `--start`, or an unreadable polyline file.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecError(pub String);

impl fmt::Display for SpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SpecError {}

const FORMS: &str = "expected `circle:XC,YC,R`, `ellipse:X1,Y1,X2,Y2,K`, \
                     `polyline:FILE.csv` or `arcs:FILE.csv` (mm)";

/// Parses `n` comma-separated finite numbers; `what` names them in errors.
pub fn numbers(text: &str, n: usize, what: &str) -> Result<Vec<f32>, SpecError> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != n {
        return Err(SpecError(format!(
            "{what}: expected {n} numbers separated by commas, got {} in `{text}`",
            parts.len()
        )));
    }
    parts
        .iter()
        .map(|p| {
            p.parse::<f32>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| SpecError(format!("{what}: `{p}` is not a number (in `{text}`)")))
        })
        .collect()
}

impl OwnedPath {
    /// Parses a `--path` value; polyline files are read relative to the
    /// current directory.
    pub fn parse(text: &str) -> Result<Self, SpecError> {
        let (kind, rest) = text
            .split_once(':')
            .ok_or_else(|| SpecError(format!("--path `{text}`: {FORMS}")))?;
        match kind.trim() {
            "circle" => {
                let v = numbers(rest, 3, "--path circle:XC,YC,R")?;
                if v[2] <= 0.0 {
                    return Err(SpecError(format!(
                        "--path circle: the radius must be above zero, got {}",
                        v[2]
                    )));
                }
                Ok(OwnedPath::Circle {
                    center: (v[0], v[1]),
                    radius: v[2],
                })
            }
            "ellipse" => {
                let v = numbers(rest, 5, "--path ellipse:X1,Y1,X2,Y2,K")?;
                let focal = ((v[2] - v[0]).powi(2) + (v[3] - v[1]).powi(2)).sqrt();
                if v[4] <= focal {
                    return Err(SpecError(format!(
                        "--path ellipse: K ({}) must exceed the distance between the foci ({focal:.1})",
                        v[4]
                    )));
                }
                Ok(OwnedPath::Ellipse {
                    focus1: (v[0], v[1]),
                    focus2: (v[2], v[3]),
                    k: v[4],
                })
            }
            k @ ("polyline" | "arcs") => {
                let file = PathBuf::from(rest.trim());
                let (points, closed) = read_points(&file)?;
                Ok(OwnedPath::Polyline {
                    points,
                    closed,
                    arcs: k == "arcs",
                })
            }
            other => Err(SpecError(format!(
                "--path: unknown path kind `{other}`; {FORMS}"
            ))),
        }
    }

    /// The runtime's view of the path, borrowing the points.
    pub fn spec(&self) -> PathSpec<'_> {
        match self {
            OwnedPath::Circle { center, radius } => PathSpec::Circle {
                center: *center,
                radius: *radius,
            },
            OwnedPath::Ellipse { focus1, focus2, k } => PathSpec::Ellipse {
                focus1: *focus1,
                focus2: *focus2,
                k: *k,
            },
            OwnedPath::Polyline {
                points,
                closed,
                arcs: false,
            } => PathSpec::Polyline {
                points,
                closed: *closed,
            },
            OwnedPath::Polyline {
                points,
                closed,
                arcs: true,
            } => PathSpec::Arcs {
                points,
                closed: *closed,
            },
        }
    }

    /// Whether the path has an end.
    pub fn is_open(&self) -> bool {
        matches!(self, OwnedPath::Polyline { closed: false, .. })
    }

    /// A start for when none is given: 0.5 m outside a circle or ellipse
    /// on its +x side, heading counter-clockwise along it; the first point
    /// of a polyline, heading along its first segment.
    pub fn default_start(&self) -> Pose {
        match self {
            OwnedPath::Circle { center, radius } => Pose::from_p2os(
                center.0 + radius + 500.0,
                center.1,
                std::f32::consts::FRAC_PI_2,
            ),
            OwnedPath::Ellipse { focus1, focus2, k } => {
                let (cx, cy) = ((focus1.0 + focus2.0) / 2.0, (focus1.1 + focus2.1) / 2.0);
                let rot = (focus2.1 - focus1.1).atan2(focus2.0 - focus1.0);
                let r = k / 2.0 + 500.0;
                Pose::from_p2os(
                    cx + r * rot.cos(),
                    cy + r * rot.sin(),
                    rot + std::f32::consts::FRAC_PI_2,
                )
            }
            OwnedPath::Polyline { points, .. } => {
                let (a, b) = (points[0], points[1]);
                Pose::from_p2os(a.0, a.1, (b.1 - a.1).atan2(b.0 - a.0))
            }
        }
    }

    /// Points along the path for drawing it (closed curves closed).
    pub fn outline(&self, n: usize) -> Vec<Point> {
        let n = n.max(8);
        let ring = |f: &dyn Fn(f32) -> Point| -> Vec<Point> {
            (0..=n)
                .map(|i| f(i as f32 / n as f32 * std::f32::consts::TAU))
                .collect()
        };
        match self {
            OwnedPath::Circle { center, radius } => {
                ring(&|a: f32| (center.0 + radius * a.cos(), center.1 + radius * a.sin()))
            }
            OwnedPath::Ellipse { focus1, focus2, k } => {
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
            OwnedPath::Polyline { points, closed, .. } => {
                let mut p = points.clone();
                if *closed && let Some(&first) = points.first() {
                    p.push(first);
                }
                p
            }
        }
    }

    /// A short description for logs and reports.
    pub fn describe(&self) -> String {
        match self {
            OwnedPath::Circle { center, radius } => format!(
                "circle, centre ({}, {}) mm, R = {} mm",
                center.0, center.1, radius
            ),
            OwnedPath::Ellipse { focus1, focus2, k } => format!(
                "ellipse, foci ({}, {}) and ({}, {}) mm, K = {} mm",
                focus1.0, focus1.1, focus2.0, focus2.1, k
            ),
            OwnedPath::Polyline {
                points,
                closed,
                arcs,
            } => format!(
                "{} {}polyline of {} points{}",
                if *closed { "closed" } else { "open" },
                if *arcs { "arc-followed " } else { "" },
                points.len(),
                if *arcs { " (16)" } else { " (12)-(15)" }
            ),
        }
    }
}

/// Reads polyline points: one `x,y` pair (mm) a line; blank lines, lines
/// starting with `#` and a non-numeric header line are skipped; a line
/// `closed` (anywhere) closes the path.
pub fn read_points(file: &Path) -> Result<(Vec<Point>, bool), SpecError> {
    let text = std::fs::read_to_string(file).map_err(|e| {
        SpecError(format!(
            "--path polyline: cannot read `{}`: {e} (expected a CSV of x,y in mm, one point a line)",
            file.display()
        ))
    })?;
    parse_points(&text).map_err(|m| SpecError(format!("{}: {m}", file.display())))
}

/// [`read_points`] on text.
pub fn parse_points(text: &str) -> Result<(Vec<Point>, bool), String> {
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
                return Err(format!(
                    "line {}: expected `x,y` (two numbers, mm), got `{line}`",
                    n + 1
                ));
            }
        }
    }
    if points.len() < 2 {
        return Err(format!(
            "a polyline needs at least 2 points, found {}",
            points.len()
        ));
    }
    Ok((points, closed))
}

/// Parses `--start x,y,heading` (mm, mm, degrees from the x-axis).
pub fn parse_start(text: &str) -> Result<Pose, SpecError> {
    let v = numbers(
        text,
        3,
        "--start X,Y,HEADING (mm, mm, degrees from the x-axis)",
    )?;
    Ok(Pose::from_p2os(v[0], v[1], v[2].to_radians()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn good_specs() {
        assert_eq!(
            OwnedPath::parse("circle:0,0,1500").unwrap(),
            OwnedPath::Circle {
                center: (0.0, 0.0),
                radius: 1500.0
            }
        );
        let e = OwnedPath::parse("ellipse: -800, 0, 800, 0, 3000").unwrap();
        assert!(matches!(e, OwnedPath::Ellipse { k, .. } if k == 3000.0));
        let p = parse_start("100,-200,90").unwrap();
        // 90° from the x-axis faces +y, which is φ = 0.
        assert!(p.phi.abs() < 1e-6 && p.x == 100.0 && p.y == -200.0);
    }

    #[test]
    fn bad_specs_say_what_was_expected() {
        for (text, needle) in [
            ("circle:0,0", "expected 3 numbers"),
            ("circle:0,0,abc", "`abc` is not a number"),
            ("circle:0,0,-5", "radius must be above zero"),
            ("square:1", "unknown path kind `square`"),
            ("1,2,3", "expected `circle:"),
            ("ellipse:0,0,1000,0,500", "must exceed the distance"),
            ("polyline:/nonexistent/x.csv", "cannot read"),
        ] {
            let err = OwnedPath::parse(text).unwrap_err().to_string();
            assert!(err.contains(needle), "{text}: {err}");
        }
        assert!(
            parse_start("1,2")
                .unwrap_err()
                .0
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
        let err = parse_points("0,0\n1,x\n").unwrap_err();
        assert!(err.contains("line 2") && err.contains("`1,x`"), "{err}");
        assert!(parse_points("0,0\n").unwrap_err().contains("at least 2"));
    }

    #[test]
    fn outlines_lie_on_their_paths() {
        let e = OwnedPath::Ellipse {
            focus1: (-800.0, 200.0),
            focus2: (800.0, 200.0),
            k: 3000.0,
        };
        let mut t = fuzzy_runtime::path::PathTracker::new(e.spec());
        for p in e.outline(64) {
            assert!(t.error(p).e_mm.abs() < 0.5, "{p:?}");
        }
    }
}

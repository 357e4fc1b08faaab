//! The run a closed-loop firmware is asked for, as text it reads at boot
//! (over semihosting, from the file `hil.cfg` that `fuzzyc hil` writes):
//!
//! ```text
//! # the path in the robot's odometry frame, mm: it starts at (0, 0) facing +x
//! path circle 0 2000 1500
//! # stop after this many control steps (one per SIP, 100 ms each)
//! steps 300
//! # listen to the operator on the second UART (LM3S6965 only)
//! operator on
//! ```
//!
//! One item a line, numbers separated by spaces, `#` starts a comment:
//!
//! - `path circle XC YC R` (7), `path ellipse X1 Y1 X2 Y2 K` (9),
//!   `path polyline open|closed X Y X Y …` (12)–(15) and
//!   `path arcs open|closed X Y X Y …` (16), as `fuzzyc sim --path` takes
//!   them (the host has already read any CSV file);
//! - `steps N`: how many SIPs to answer before leaving (ENABLE 0, CLOSE);
//!   without it the firmware runs until it is stopped;
//! - `operator on|off`: whether the operator link's station
//!   ([`fuzzy_runtime::operator::Station`]) on the second UART holds and
//!   releases the robot. It starts stopped, so with `on` the robot moves
//!   only after an authenticated START. `off`, the default, runs the path
//!   at once, without an operator.
//!
//! The points go into a buffer the caller gives, so the firmware needs no
//! allocator.

use core::fmt;

use fuzzy_runtime::path::{PathSpec, Point};

/// What the text asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunConfig<'p> {
    /// The path, in the odometry frame.
    pub path: PathSpec<&'p [Point]>,
    /// SIPs to answer before leaving; `None`: until stopped.
    pub steps: Option<u32>,
    /// Whether the operator link holds and releases the robot.
    pub operator: bool,
}

/// Why the text is not a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConfigError {
    /// The text is not UTF-8.
    NotText,
    /// No `path` line.
    NoPath,
    /// More than one `path` or `steps` line (the 1-based line number).
    Repeated(usize),
    /// A line that is none of the items (its number).
    UnknownItem(usize),
    /// A path kind that is not circle, ellipse, polyline or arcs (the line).
    UnknownPath(usize),
    /// A number that does not parse, or is not finite (the line).
    BadNumber(usize),
    /// The wrong count of numbers for the item (the line).
    WrongCount(usize),
    /// `open` or `closed` missing before a polyline's points (the line).
    NoClosure(usize),
    /// More points than the firmware's buffer holds (its size).
    TooManyPoints(usize),
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotText => f.write_str("the configuration is not UTF-8 text"),
            Self::NoPath => f.write_str("no `path` line"),
            Self::Repeated(l) => write!(f, "line {l}: given twice"),
            Self::UnknownItem(l) => write!(
                f,
                "line {l}: expected `path …`, `steps N` or `operator on|off`"
            ),
            Self::UnknownPath(l) => {
                write!(f, "line {l}: expected circle, ellipse, polyline or arcs")
            }
            Self::BadNumber(l) => write!(f, "line {l}: expected a finite number"),
            Self::WrongCount(l) => write!(f, "line {l}: wrong count of numbers"),
            Self::NoClosure(l) => write!(f, "line {l}: expected `open` or `closed` first"),
            Self::TooManyPoints(n) => write!(f, "more than {n} points"),
        }
    }
}

impl core::error::Error for ConfigError {}

/// Reads `text`; a polyline's points go into `points`.
pub fn parse<'p>(text: &[u8], points: &'p mut [Point]) -> Result<RunConfig<'p>, ConfigError> {
    let text = core::str::from_utf8(text).map_err(|_| ConfigError::NotText)?;
    let mut path: Option<(Kind, bool, [f32; 5], usize, usize)> = None;
    let mut steps = None;
    let mut operator = None;
    for (i, line) in text.lines().enumerate() {
        let n = i + 1;
        let line = line.split('#').next().unwrap_or_default();
        let mut words = line.split_whitespace();
        match words.next() {
            None => {}
            Some("steps") => {
                if steps.is_some() {
                    return Err(ConfigError::Repeated(n));
                }
                let v = words.next().ok_or(ConfigError::WrongCount(n))?;
                steps = Some(v.parse::<u32>().map_err(|_| ConfigError::BadNumber(n))?);
                if words.next().is_some() {
                    return Err(ConfigError::WrongCount(n));
                }
            }
            Some("operator") => {
                if operator.is_some() {
                    return Err(ConfigError::Repeated(n));
                }
                operator = Some(match (words.next(), words.next()) {
                    (Some("on"), None) => true,
                    (Some("off"), None) => false,
                    _ => return Err(ConfigError::UnknownItem(n)),
                });
            }
            Some("path") => {
                if path.is_some() {
                    return Err(ConfigError::Repeated(n));
                }
                path = Some(parse_path(n, &mut words, points)?);
            }
            Some(_) => return Err(ConfigError::UnknownItem(n)),
        }
    }
    let (kind, closed, v, count, n) = path.ok_or(ConfigError::NoPath)?;
    let pts = &points[..count];
    let path = match kind {
        Kind::Circle => PathSpec::Circle {
            center: (v[0], v[1]),
            radius: v[2],
        },
        Kind::Ellipse => PathSpec::Ellipse {
            focus1: (v[0], v[1]),
            focus2: (v[2], v[3]),
            k: v[4],
        },
        Kind::Polyline if count >= 2 => PathSpec::Polyline {
            points: pts,
            closed,
        },
        Kind::Arcs if count >= 2 => PathSpec::Arcs {
            points: pts,
            closed,
        },
        Kind::Polyline | Kind::Arcs => return Err(ConfigError::WrongCount(n)),
    };
    Ok(RunConfig {
        path,
        steps,
        operator: operator.unwrap_or(false),
    })
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Circle,
    Ellipse,
    Polyline,
    Arcs,
}

fn number(n: usize, word: &str) -> Result<f32, ConfigError> {
    match word.parse::<f32>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(ConfigError::BadNumber(n)),
    }
}

/// One `path` line after its keyword: the kind, whether closed, a curve's
/// numbers, the points written and the line number.
#[allow(clippy::type_complexity)]
fn parse_path<'w>(
    n: usize,
    words: &mut impl Iterator<Item = &'w str>,
    points: &mut [Point],
) -> Result<(Kind, bool, [f32; 5], usize, usize), ConfigError> {
    let kind = match words.next() {
        Some("circle") => Kind::Circle,
        Some("ellipse") => Kind::Ellipse,
        Some("polyline") => Kind::Polyline,
        Some("arcs") => Kind::Arcs,
        _ => return Err(ConfigError::UnknownPath(n)),
    };
    let mut v = [0.0f32; 5];
    match kind {
        Kind::Circle | Kind::Ellipse => {
            let want = if kind == Kind::Circle { 3 } else { 5 };
            let mut got = 0;
            for w in words {
                if got == want {
                    return Err(ConfigError::WrongCount(n));
                }
                v[got] = number(n, w)?;
                got += 1;
            }
            if got != want {
                return Err(ConfigError::WrongCount(n));
            }
            Ok((kind, true, v, 0, n))
        }
        Kind::Polyline | Kind::Arcs => {
            let closed = match words.next() {
                Some("closed") => true,
                Some("open") => false,
                _ => return Err(ConfigError::NoClosure(n)),
            };
            let (mut count, room) = (0, points.len());
            while let Some(x) = words.next() {
                let y = words.next().ok_or(ConfigError::WrongCount(n))?;
                let slot = points
                    .get_mut(count)
                    .ok_or(ConfigError::TooManyPoints(room))?;
                *slot = (number(n, x)?, number(n, y)?);
                count += 1;
            }
            Ok((kind, closed, v, count, n))
        }
    }
}

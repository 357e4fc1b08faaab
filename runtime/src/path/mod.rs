//! Path errors: how far the robot is from the path, in mm, signed so that
//! e > 0 means outside / right of the path (the paper's convention for a
//! path travelled counter-clockwise), and their rate e′.
//!
//! - [`geometry`]: circle (7), ellipse (9), segment (12)–(15) in `f32`.
//! - [`int`]: the same in `i32` mm with an integer square root.
//! - [`Polyline`]: segment by segment, with the switch to the next segment
//!   and the curvature of its corners averaged over a window.
//! - [`ArcFollower`]: arcs through the current point and the next two path
//!   points (16).
//! - [`ErrorRate`]: e′ (8).
//! - [`PathSpec`] / [`PathTracker`]: one value a control loop can hold
//!   without allocation. `PathSpec` is generic over its polyline points:
//!   `PathSpec<&[Point]>` borrows them (firmware), `PathSpec<Vec<Point>>`
//!   owns them (hosts); [`PathSpec::as_slice`] turns one into the other.

mod arc;
pub mod geometry;
pub mod int;
mod polyline;
mod rate;

pub use arc::{Arc, ArcFollower, segment_error};
pub use geometry::{Point, circle_error, ellipse_error, signed_line_error};
pub use polyline::{CORNER_WINDOW_MM, Polyline};
pub use rate::ErrorRate;

use crate::kinematics::Pose;

/// The error to a path at one moment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathError {
    /// Signed error, mm: positive outside / right of the direction of travel.
    pub e_mm: f32,
    /// The path's signed curvature near the robot's projection, 1/m:
    /// positive where the path turns left (counter-clockwise), 0 past the
    /// end. A circle's is 1/R; an ellipse's [`geometry::ellipse_curvature`];
    /// an arc's ±1/R by its sense; a polyline's is its corners' turn
    /// averaged over a window ([`Polyline::curvature_per_m`]), 0 on a
    /// segment away from its corners.
    pub curvature_per_m: f32,
    /// Current segment for polylines (0 for closed curves).
    pub segment: usize,
    /// The end of an open path was passed.
    pub finished: bool,
}

/// A path to follow. `P` holds a polyline's points: a slice borrows them,
/// so a loop can hold a path without allocation; a `Vec` owns them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PathSpec<P> {
    /// A circle (7), followed counter-clockwise.
    Circle {
        /// Centre, mm.
        center: Point,
        /// Radius, mm.
        radius: f32,
    },
    /// An ellipse by its foci and the constant sum of distances K (9),
    /// followed counter-clockwise.
    Ellipse {
        /// First focus, mm.
        focus1: Point,
        /// Second focus, mm.
        focus2: Point,
        /// The sum of the distances to the foci, mm.
        k: f32,
    },
    /// A polyline followed segment by segment (12)–(15).
    Polyline {
        /// The points, in travel order, mm.
        points: P,
        /// Whether the last point joins the first.
        closed: bool,
    },
    /// A polyline followed by arcs (16).
    Arcs {
        /// The points, in travel order, mm.
        points: P,
        /// Whether the last point joins the first.
        closed: bool,
    },
}

impl<P: AsRef<[Point]>> PathSpec<P> {
    /// The same path, borrowing its points.
    pub fn as_slice(&self) -> PathSpec<&[Point]> {
        match self {
            Self::Circle { center, radius } => PathSpec::Circle {
                center: *center,
                radius: *radius,
            },
            Self::Ellipse { focus1, focus2, k } => PathSpec::Ellipse {
                focus1: *focus1,
                focus2: *focus2,
                k: *k,
            },
            Self::Polyline { points, closed } => PathSpec::Polyline {
                points: points.as_ref(),
                closed: *closed,
            },
            Self::Arcs { points, closed } => PathSpec::Arcs {
                points: points.as_ref(),
                closed: *closed,
            },
        }
    }

    /// The path's points, for polylines and arcs (empty for curves).
    pub fn points(&self) -> &[Point] {
        match self {
            Self::Polyline { points, .. } | Self::Arcs { points, .. } => points.as_ref(),
            _ => &[],
        }
    }

    /// Whether the path has an end (an open polyline).
    pub fn is_open(&self) -> bool {
        matches!(
            self,
            Self::Polyline { closed: false, .. } | Self::Arcs { closed: false, .. }
        )
    }

    /// A start for when none is given: 0.5 m outside a circle or ellipse
    /// on its +x side (along the focal axis), heading counter-clockwise
    /// along it; the first point of a polyline, heading along its first
    /// segment (the origin, facing +x, for a polyline of fewer than two
    /// points).
    pub fn default_start(&self) -> Pose {
        use core::f32::consts::FRAC_PI_2;
        match self {
            Self::Circle { center, radius } => {
                Pose::from_p2os(center.0 + radius + 500.0, center.1, FRAC_PI_2)
            }
            Self::Ellipse { focus1, focus2, k } => {
                let (cx, cy) = ((focus1.0 + focus2.0) / 2.0, (focus1.1 + focus2.1) / 2.0);
                let rot = libm::atan2f(focus2.1 - focus1.1, focus2.0 - focus1.0);
                let r = k / 2.0 + 500.0;
                Pose::from_p2os(
                    cx + r * libm::cosf(rot),
                    cy + r * libm::sinf(rot),
                    rot + FRAC_PI_2,
                )
            }
            Self::Polyline { points, .. } | Self::Arcs { points, .. } => match points.as_ref() {
                [a, b, ..] => Pose::from_p2os(a.0, a.1, libm::atan2f(b.1 - a.1, b.0 - a.0)),
                _ => Pose::from_p2os(0.0, 0.0, 0.0),
            },
        }
    }
}

/// A short description for logs and reports.
impl<P: AsRef<[Point]>> core::fmt::Display for PathSpec<P> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Circle { center, radius } => write!(
                f,
                "circle, centre ({}, {}) mm, R = {} mm",
                center.0, center.1, radius
            ),
            Self::Ellipse { focus1, focus2, k } => write!(
                f,
                "ellipse, foci ({}, {}) and ({}, {}) mm, K = {} mm",
                focus1.0, focus1.1, focus2.0, focus2.1, k
            ),
            Self::Polyline { points, closed } | Self::Arcs { points, closed } => {
                let arcs = matches!(self, Self::Arcs { .. });
                write!(
                    f,
                    "{} {}polyline of {} points{}",
                    if *closed { "closed" } else { "open" },
                    if arcs { "arc-followed " } else { "" },
                    points.as_ref().len(),
                    if arcs { " (16)" } else { " (12)-(15)" }
                )
            }
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Follower<'a> {
    Fixed(PathSpec<&'a [Point]>),
    Polyline(Polyline<'a>),
    Arcs(ArcFollower<'a>),
}

/// A path with its follower state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathTracker<'a> {
    spec: PathSpec<&'a [Point]>,
    follower: Follower<'a>,
}

impl<'a> PathTracker<'a> {
    /// A tracker at the start of `spec`.
    pub const fn new(spec: PathSpec<&'a [Point]>) -> Self {
        let follower = match spec {
            PathSpec::Polyline { points, closed } => {
                Follower::Polyline(Polyline::new(points, closed))
            }
            PathSpec::Arcs { points, closed } => Follower::Arcs(ArcFollower::new(points, closed)),
            fixed => Follower::Fixed(fixed),
        };
        Self { spec, follower }
    }

    /// The path.
    pub const fn spec(&self) -> &PathSpec<&'a [Point]> {
        &self.spec
    }

    /// Back to the start.
    pub fn reset(&mut self) {
        *self = Self::new(self.spec);
    }

    /// The error of `p` to a polyline's current segment without advancing
    /// ([`Polyline::error_at`]); `None` for other paths, whose error does
    /// not jump from one piece to the next.
    pub fn error_now(&self, p: Point) -> Option<f32> {
        match &self.follower {
            Follower::Polyline(f) => Some(f.error_at(p)),
            _ => None,
        }
    }

    /// The error at `p` (mm), advancing along polylines.
    pub fn error(&mut self, p: Point) -> PathError {
        match &mut self.follower {
            Follower::Fixed(PathSpec::Circle { center, radius }) => PathError {
                e_mm: circle_error(p, *center, *radius),
                curvature_per_m: per_m(1.0 / *radius),
                segment: 0,
                finished: false,
            },
            Follower::Fixed(PathSpec::Ellipse { focus1, focus2, k }) => PathError {
                e_mm: ellipse_error(p, *focus1, *focus2, *k),
                curvature_per_m: per_m(geometry::ellipse_curvature(p, *focus1, *focus2, *k)),
                segment: 0,
                finished: false,
            },
            Follower::Fixed(_) => PathError {
                e_mm: 0.0,
                curvature_per_m: 0.0,
                segment: 0,
                finished: true,
            },
            Follower::Polyline(f) => f.error(p),
            Follower::Arcs(f) => f.error(p),
        }
    }
}

/// A curvature in 1/mm as 1/m; 0 where it is not finite (a circle of
/// radius 0).
fn per_m(per_mm: f32) -> f32 {
    let k = per_mm * 1000.0;
    if k.is_finite() { k } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curvature_of_each_kind() {
        let mut c = PathTracker::new(PathSpec::Circle {
            center: (0.0, 0.0),
            radius: 1500.0,
        });
        let k = c.error((0.0, 1700.0)).curvature_per_m;
        assert!((k - 1.0 / 1.5).abs() < 1e-6, "{k}");
        // An ellipse with a = 2000, c = 1200, b = 1600: at the ends of the
        // major axis κ = a/b² = 0.78125 /m, at the ends of the minor b/a² =
        // 0.4 /m; and near them, off the ellipse, nearly the same.
        let mut e = PathTracker::new(PathSpec::Ellipse {
            focus1: (-1200.0, 0.0),
            focus2: (1200.0, 0.0),
            k: 4000.0,
        });
        for (p, want) in [
            ((2000.0, 0.0), 0.78125),
            ((-2100.0, 0.0), 0.78125),
            ((0.0, 1600.0), 0.4),
            ((0.0, -1500.0), 0.4),
        ] {
            let k = e.error(p).curvature_per_m;
            assert!((k - want).abs() < 1e-4, "{p:?}: {k}");
        }
        // Rotated and moved, the same ellipse has the same curvatures.
        let mut r = PathTracker::new(PathSpec::Ellipse {
            focus1: (500.0, 500.0 - 1200.0),
            focus2: (500.0, 500.0 + 1200.0),
            k: 4000.0,
        });
        let k = r.error((500.0, 2500.0)).curvature_per_m;
        assert!((k - 0.78125).abs() < 1e-4, "{k}");
        // Straight segments have none; an arc turning left +1/R, right −1/R.
        let pts = [(0.0, 0.0), (1000.0, 0.0), (1000.0, 1000.0)];
        let mut p = PathTracker::new(PathSpec::Polyline {
            points: &pts[..],
            closed: false,
        });
        assert_eq!(p.error((500.0, 10.0)).curvature_per_m, 0.0);
        let mut a = PathTracker::new(PathSpec::Arcs {
            points: &pts[..],
            closed: false,
        });
        // From (0, 0) through (1000, 0) and (1000, 1000): the circle of
        // centre (500, 500), radius 707 mm (√2 /m), turning left.
        let k = a.error((0.0, 0.0)).curvature_per_m;
        assert!((k - core::f32::consts::SQRT_2).abs() < 1e-3, "{k}");
        let right = [(0.0, 0.0), (1000.0, 0.0), (1000.0, -1000.0)];
        let mut a = PathTracker::new(PathSpec::Arcs {
            points: &right[..],
            closed: false,
        });
        let k = a.error((0.0, 0.0)).curvature_per_m;
        assert!((k + core::f32::consts::SQRT_2).abs() < 1e-3, "{k}");
        // Degenerate shapes give 0, never NaN.
        let mut d = PathTracker::new(PathSpec::Ellipse {
            focus1: (0.0, 0.0),
            focus2: (1000.0, 0.0),
            k: 500.0,
        });
        assert_eq!(d.error((0.0, 0.0)).curvature_per_m, 0.0);
        let mut z = PathTracker::new(PathSpec::Circle {
            center: (0.0, 0.0),
            radius: 0.0,
        });
        assert_eq!(z.error((1.0, 0.0)).curvature_per_m, 0.0);
    }

    #[test]
    fn tracker_dispatches_each_kind() {
        let mut c = PathTracker::new(PathSpec::Circle {
            center: (0.0, 0.0),
            radius: 1000.0,
        });
        // (0, 1200): 1200 − 1000 = +200, outside.
        assert!((c.error((0.0, 1200.0)).e_mm - 200.0).abs() < 1e-3);
        let mut e = PathTracker::new(PathSpec::Ellipse {
            focus1: (-400.0, 0.0),
            focus2: (400.0, 0.0),
            k: 1000.0,
        });
        // The centre: 800 − 1000 = −200, inside.
        assert!((e.error((0.0, 0.0)).e_mm + 200.0).abs() < 1e-3);
        let pts = [(0.0, 0.0), (1000.0, 0.0), (1000.0, 1000.0)];
        let mut p = PathTracker::new(PathSpec::Polyline {
            points: &pts[..],
            closed: false,
        });
        assert_eq!(p.error((1010.0, 10.0)).segment, 1);
        p.reset();
        assert_eq!(p.error((10.0, 10.0)).segment, 0);
        let mut a = PathTracker::new(PathSpec::Arcs {
            points: &pts[..],
            closed: false,
        });
        // The arc through (0, −10), (1000, 0), (1000, 1000) passes the robot.
        assert!(a.error((0.0, -10.0)).e_mm.abs() < 1e-2);
    }

    #[test]
    fn sign_on_each_side_of_each_path() {
        // Circle and ellipse: inside negative, outside positive.
        let circle = PathSpec::Circle {
            center: (500.0, 500.0),
            radius: 300.0,
        };
        let ellipse = PathSpec::Ellipse {
            focus1: (300.0, 500.0),
            focus2: (700.0, 500.0),
            k: 800.0,
        };
        for spec in [circle, ellipse] {
            let mut t = PathTracker::new(spec);
            assert!(t.error((500.0, 500.0)).e_mm < 0.0, "{spec:?} inside");
            assert!(t.error((500.0, 2000.0)).e_mm > 0.0, "{spec:?} outside");
        }
        // A counter-clockwise square: outside is right of travel, positive.
        let sq = [(0.0, 0.0), (1000.0, 0.0), (1000.0, 1000.0), (0.0, 1000.0)];
        for spec in [
            PathSpec::Polyline {
                points: &sq[..],
                closed: true,
            },
            PathSpec::Arcs {
                points: &sq[..],
                closed: true,
            },
        ] {
            let mut t = PathTracker::new(spec);
            // The arc through (100, 0), (1000, 0), (1000, 1000) has centre
            // (550, 500) and radius √(450² + 500²) = 672.7; (500, −400) is
            // 901.4 from the centre, outside both the arc and the square.
            t.error((100.0, 0.0));
            assert!(t.error((500.0, -400.0)).e_mm > 0.0, "{spec:?} outside");
            assert!(t.error((500.0, 50.0)).e_mm < 0.0, "{spec:?} inside");
        }
    }
}

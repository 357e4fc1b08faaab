//! Path errors: how far the robot is from the path, in mm, signed so that
//! e > 0 means outside / right of the path (the paper's convention for a
//! path travelled counter-clockwise), and their rate e′.
//!
//! - [`geometry`]: circle (7), ellipse (9), segment (12)–(15) in `f32`.
//! - [`int`]: the same in `i32` mm with an integer square root.
//! - [`Polyline`]: segment by segment, with the switch to the next segment.
//! - [`ArcFollower`]: arcs through the current point and the next two path
//!   points (16).
//! - [`ErrorRate`]: e′ (8).
//! - [`PathSpec`] / [`PathTracker`]: one value a control loop can hold
//!   without allocation.

mod arc;
pub mod geometry;
pub mod int;
mod polyline;
mod rate;

pub use arc::{Arc, ArcFollower, segment_error};
pub use geometry::{Point, circle_error, ellipse_error, signed_line_error};
pub use polyline::Polyline;
pub use rate::ErrorRate;

/// The error to a path at one moment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathError {
    /// Signed error, mm: positive outside / right of the direction of travel.
    pub e_mm: f32,
    /// Current segment for polylines (0 for closed curves).
    pub segment: usize,
    /// The end of an open path was passed.
    pub finished: bool,
}

/// A path to follow. Polylines borrow their points, so a loop can hold a
/// path without allocation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PathSpec<'a> {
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
        points: &'a [Point],
        /// Whether the last point joins the first.
        closed: bool,
    },
    /// A polyline followed by arcs (16).
    Arcs {
        /// The points, in travel order, mm.
        points: &'a [Point],
        /// Whether the last point joins the first.
        closed: bool,
    },
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Follower<'a> {
    Fixed(PathSpec<'a>),
    Polyline(Polyline<'a>),
    Arcs(ArcFollower<'a>),
}

/// A path with its follower state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathTracker<'a> {
    spec: PathSpec<'a>,
    follower: Follower<'a>,
}

impl<'a> PathTracker<'a> {
    /// A tracker at the start of `spec`.
    pub const fn new(spec: PathSpec<'a>) -> Self {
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
    pub const fn spec(&self) -> &PathSpec<'a> {
        &self.spec
    }

    /// Back to the start.
    pub fn reset(&mut self) {
        *self = Self::new(self.spec);
    }

    /// The error at `p` (mm), advancing along polylines.
    pub fn error(&mut self, p: Point) -> PathError {
        match &mut self.follower {
            Follower::Fixed(PathSpec::Circle { center, radius }) => PathError {
                e_mm: circle_error(p, *center, *radius),
                segment: 0,
                finished: false,
            },
            Follower::Fixed(PathSpec::Ellipse { focus1, focus2, k }) => PathError {
                e_mm: ellipse_error(p, *focus1, *focus2, *k),
                segment: 0,
                finished: false,
            },
            Follower::Fixed(_) => PathError {
                e_mm: 0.0,
                segment: 0,
                finished: true,
            },
            Follower::Polyline(f) => f.error(p),
            Follower::Arcs(f) => f.error(p),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
            points: &pts,
            closed: false,
        });
        assert_eq!(p.error((1010.0, 10.0)).segment, 1);
        p.reset();
        assert_eq!(p.error((10.0, 10.0)).segment, 0);
        let mut a = PathTracker::new(PathSpec::Arcs {
            points: &pts,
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
                points: &sq,
                closed: true,
            },
            PathSpec::Arcs {
                points: &sq,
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

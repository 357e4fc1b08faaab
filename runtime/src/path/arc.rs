//! Following a path by arcs through the current point and the next two
//! path points (16).

use super::PathError;
use super::geometry::{Point, signed_line_error};
use super::polyline::Polyline;

/// A circle with the direction it is travelled in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arc {
    /// Centre, mm.
    pub center: Point,
    /// Radius, mm.
    pub radius: f32,
    /// Travelled counter-clockwise.
    pub ccw: bool,
}

impl Arc {
    /// The circle through three points, from the determinant (16):
    ///
    /// ```text
    /// | x²+y²     x   y   1 |
    /// | x₁²+y₁²   x₁  y₁  1 |  = 0
    /// | x₂²+y₂²   x₂  y₂  1 |
    /// | x₃²+y₃²   x₃  y₃  1 |
    /// ```
    ///
    /// Expanding along the first row gives a·(x² + y²) + b·x + c·y + d = 0
    /// with a, b, c, d the signed 3×3 minors; the centre is (−b/2a, −c/2a).
    /// Coordinates are taken relative to the first point, which makes
    /// d = 0 and keeps the arithmetic small. `a` is twice the signed area
    /// of the triangle: positive when `p1 → p2 → p3` turns
    /// counter-clockwise. `None` when the points are (nearly) collinear.
    pub fn through(p1: Point, p2: Point, p3: Point) -> Option<Self> {
        let (x2, y2) = (p2.0 - p1.0, p2.1 - p1.1);
        let (x3, y3) = (p3.0 - p1.0, p3.1 - p1.1);
        let (s2, s3) = (x2 * x2 + y2 * y2, x3 * x3 + y3 * y3);
        // With p1 at the origin the minors are:
        // a = det[[0,0,1],[x2,y2,1],[x3,y3,1]] = x2·y3 − x3·y2
        // b = −det[[0,0,1],[s2,y2,1],[s3,y3,1]] = −(s2·y3 − s3·y2)
        // c = det[[0,0,1],[s2,x2,1],[s3,x3,1]] = s2·x3 − s3·x2
        let a = x2 * y3 - x3 * y2;
        let b = -(s2 * y3 - s3 * y2);
        let c = s2 * x3 - s3 * x2;
        // Collinear when the triangle's area is tiny against its sides.
        let scale = s2.max(s3);
        if scale == 0.0 || libm::fabsf(a) <= 1e-6 * scale {
            return None;
        }
        let (cx, cy) = (-b / (2.0 * a), -c / (2.0 * a));
        Some(Self {
            center: (p1.0 + cx, p1.1 + cy),
            radius: libm::sqrtf(cx * cx + cy * cy),
            ccw: a > 0.0,
        })
    }

    /// Signed curvature, 1/m: 1/R turning left, −1/R turning right (0
    /// for a radius of 0).
    pub fn curvature_per_m(&self) -> f32 {
        let k = 1000.0 / self.radius;
        match (k.is_finite(), self.ccw) {
            (false, _) => 0.0,
            (true, true) => k,
            (true, false) => -k,
        }
    }

    /// Signed error to the arc: (7) for counter-clockwise travel, its
    /// negative for clockwise travel, so e > 0 is always right of the
    /// direction of travel (outside a left turn, inside a right turn).
    pub fn error(&self, p: Point) -> f32 {
        let d = super::geometry::circle_error(p, self.center, self.radius);
        if self.ccw { d } else { -d }
    }
}

/// A follower that approximates a polyline by arcs, as the paper's
/// conclusion proposes.
///
/// When the robot enters segment i (from point i to point i+1), the arc
/// through the robot's position and the next two path points (i+1, i+2)
/// is computed once (16); the error is then measured against that arc
/// until the next segment is entered. Recomputing it at every step would
/// make e identically 0 at the robot. Where the three points are collinear,
/// or no second point follows (the last segment of an open path), the
/// segment error (15) is used instead.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArcFollower<'a> {
    path: Polyline<'a>,
    arc: Option<Arc>,
    arc_segment: Option<usize>,
}

impl<'a> ArcFollower<'a> {
    /// A follower over `points`.
    pub const fn new(points: &'a [Point], closed: bool) -> Self {
        Self {
            path: Polyline::new(points, closed),
            arc: None,
            arc_segment: None,
        }
    }

    /// The arc in use, if any.
    pub const fn arc(&self) -> Option<Arc> {
        self.arc
    }

    /// The underlying polyline state.
    pub const fn polyline(&self) -> &Polyline<'a> {
        &self.path
    }

    /// Back to the start.
    pub fn reset(&mut self) {
        self.path.reset();
        self.arc = None;
        self.arc_segment = None;
    }

    /// Advances along the path, then the signed error.
    pub fn error(&mut self, p: Point) -> PathError {
        self.path.advance(p);
        let seg = self.path.segment();
        if self.arc_segment != Some(seg) {
            self.arc_segment = Some(seg);
            self.arc = self.arc_for(seg, p);
        }
        let mut out = self.path.error(p);
        if let (Some(arc), false) = (self.arc, out.finished) {
            out.e_mm = arc.error(p);
            out.curvature_per_m = arc.curvature_per_m();
        }
        out
    }

    fn arc_for(&self, seg: usize, p: Point) -> Option<Arc> {
        let (_, p1) = self.path.segment_points(seg)?;
        let (_, p2) = self.path.segment_points(seg + 1).or_else(|| {
            self.path
                .closed()
                .then(|| self.path.segment_points(0))
                .flatten()
        })?;
        Arc::through(p, p1, p2)
    }
}

/// The segment error (15) this follower falls back on; re-exported for
/// symmetry with the arc error.
pub fn segment_error(p: Point, a: Point, b: Point) -> f32 {
    signed_line_error(p, a, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f32, b: f32) -> bool {
        (a - b).abs() < 1e-2
    }

    #[test]
    fn circle_through_three_points_by_hand() {
        // (0, 0), (100, 100), (200, 0): the centre (100, 0) is 100 from all
        // three. a = 100·0 − 200·100 = −20000 < 0: clockwise.
        let arc = Arc::through((0.0, 0.0), (100.0, 100.0), (200.0, 0.0)).unwrap();
        assert!(close(arc.center.0, 100.0) && close(arc.center.1, 0.0));
        assert!(close(arc.radius, 100.0));
        assert!(!arc.ccw);
        // Reversed order turns counter-clockwise.
        assert!(
            Arc::through((200.0, 0.0), (100.0, 100.0), (0.0, 0.0))
                .unwrap()
                .ccw
        );
        // Off the origin: (1000, 1000), (1000, 1600), (1600, 1000) lie on the
        // circle of centre (1300, 1300), radius √(300² + 300²) = 424.26.
        let arc = Arc::through((1000.0, 1000.0), (1000.0, 1600.0), (1600.0, 1000.0)).unwrap();
        assert!(close(arc.center.0, 1300.0) && close(arc.center.1, 1300.0));
        assert!(close(arc.radius, 424.264));
    }

    #[test]
    fn collinear_points_have_no_arc() {
        assert_eq!(Arc::through((0.0, 0.0), (1.0, 1.0), (2.0, 2.0)), None);
        assert_eq!(Arc::through((5.0, 5.0), (5.0, 5.0), (5.0, 5.0)), None);
    }

    #[test]
    fn arc_error_sign_is_right_of_travel() {
        // Clockwise arc centre (100, 0), R 100: travelling clockwise, the
        // centre is on the right, so inside (100, 50) is +50.
        let cw = Arc::through((0.0, 0.0), (100.0, 100.0), (200.0, 0.0)).unwrap();
        assert!(close(cw.error((100.0, 50.0)), 50.0));
        assert!(close(cw.error((100.0, 150.0)), -50.0));
        let ccw = Arc::through((200.0, 0.0), (100.0, 100.0), (0.0, 0.0)).unwrap();
        assert!(close(ccw.error((100.0, 150.0)), 50.0));
    }

    #[test]
    fn follower_uses_the_arc_then_falls_back_on_the_last_segment() {
        let pts = [(0.0, 0.0), (100.0, 100.0), (200.0, 0.0)];
        let mut f = ArcFollower::new(&pts, false);
        // At (0, 0) on segment 0: the arc through (0,0), (100,100), (200,0).
        let e = f.error((0.0, 0.0));
        assert!(close(e.e_mm, 0.0));
        assert!(f.arc().is_some());
        assert!(close(f.error((100.0, 50.0)).e_mm, 50.0));
        // Past (100, 100) along segment 0's direction: segment 1 is the last,
        // no second point follows: segment error. Segment 1 runs
        // (100, 100) → (200, 0); (150, 50) is on it → 0; (160, 60) is left
        // of travel: A = −100, B = −100, C = 200·100 − 100·0 = 20000,
        // (−16000 − 6000 + 20000) / 141.42 = −14.14.
        let e = f.error((160.0, 60.0));
        assert_eq!(e.segment, 1);
        assert!(f.arc().is_none());
        assert!(close(e.e_mm, -14.142));
    }

    #[test]
    fn collinear_path_follows_segments() {
        let pts = [(0.0, 0.0), (100.0, 0.0), (200.0, 0.0)];
        let mut f = ArcFollower::new(&pts, false);
        // The robot on the line too: no circle through three collinear points.
        assert!(close(f.error((10.0, 0.0)).e_mm, 0.0));
        assert!(f.arc().is_none());
        let e = f.error((10.0, -3.0));
        assert!(close(e.e_mm, 3.0));
        assert!(close(segment_error((10.0, -3.0), pts[0], pts[1]), 3.0));
    }
}

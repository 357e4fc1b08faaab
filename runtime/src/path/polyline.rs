//! Following a polyline segment by segment, (12)–(15).

use super::PathError;
use super::geometry::{Point, projection, signed_line_error};

/// Half the length of the window over which a polyline's curvature is
/// averaged, mm ([`Polyline::curvature_per_m`]).
///
/// A polyline turns all at once at its corners: its curvature is zero on
/// the segments and infinite at a corner, which tells a controller nothing
/// before the corner is passed. Averaged over ±`CORNER_WINDOW_MM` of path
/// around the robot's projection, a corner that turns by Δψ reads
/// Δψ / (2 · `CORNER_WINDOW_MM`) from `CORNER_WINDOW_MM` before it to as far
/// after it, the curvature of the arc of that length that would round the
/// corner. A controller that turns with the curvature then starts turning
/// before the corner, as a driver does; e itself is still (15), the distance
/// to the current segment.
pub const CORNER_WINDOW_MM: f32 = 150.0;

/// A polyline follower: the error to the current segment, and the switch
/// to the next one when the robot's projection passes the segment's end.
///
/// Open paths end at their last point: once the projection passes it, the
/// follower reports `finished` and keeps measuring against the last
/// segment. Closed paths wrap from the last point back to the first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Polyline<'a> {
    points: &'a [Point],
    closed: bool,
    segment: usize,
    finished: bool,
    window_mm: f32,
}

impl<'a> Polyline<'a> {
    /// A follower starting on the first segment.
    pub const fn new(points: &'a [Point], closed: bool) -> Self {
        Self {
            points,
            closed,
            segment: 0,
            finished: false,
            window_mm: CORNER_WINDOW_MM,
        }
    }

    /// The same follower with the curvature averaged over ±`window_mm` of
    /// path instead of ±[`CORNER_WINDOW_MM`] (a window of 0 or less, or not
    /// finite, reads 0 everywhere, the curvature of the segments).
    pub const fn with_window(mut self, window_mm: f32) -> Self {
        self.window_mm = window_mm;
        self
    }

    /// The points.
    pub const fn points(&self) -> &'a [Point] {
        self.points
    }

    /// Whether the path wraps around.
    pub const fn closed(&self) -> bool {
        self.closed
    }

    /// Index of the current segment (from point `i` to point `i + 1`).
    pub const fn segment(&self) -> usize {
        self.segment
    }

    /// Whether the end of an open path was passed.
    pub const fn finished(&self) -> bool {
        self.finished
    }

    /// Number of segments.
    pub const fn segment_count(&self) -> usize {
        match self.points.len() {
            0 | 1 => 0,
            n if self.closed => n,
            n => n - 1,
        }
    }

    /// The endpoints of segment `i`.
    pub fn segment_points(&self, i: usize) -> Option<(Point, Point)> {
        let n = self.points.len();
        if i >= self.segment_count() {
            return None;
        }
        Some((self.points[i], self.points[(i + 1) % n]))
    }

    /// Back to the first segment.
    pub fn reset(&mut self) {
        self.segment = 0;
        self.finished = false;
    }

    /// Moves on past every segment whose end the robot's projection has
    /// passed (at most one lap per call).
    pub fn advance(&mut self, p: Point) {
        let count = self.segment_count();
        for _ in 0..count {
            let Some((a, b)) = self.segment_points(self.segment) else {
                return;
            };
            if projection(p, a, b) <= 1.0 {
                return;
            }
            if self.segment + 1 < count {
                self.segment += 1;
            } else if self.closed {
                self.segment = 0;
            } else {
                self.finished = true;
                return;
            }
        }
    }

    /// Advances, then the signed error (15) to the current segment.
    ///
    /// A path of fewer than two points gives the distance to its point (or
    /// 0 without points) and is finished.
    pub fn error(&mut self, p: Point) -> PathError {
        self.advance(p);
        let e_mm = match self.segment_points(self.segment) {
            Some((a, b)) => signed_line_error(p, a, b),
            None => {
                self.finished = true;
                self.points
                    .first()
                    .map_or(0.0, |&a| signed_line_error(p, a, a))
            }
        };
        PathError {
            e_mm,
            curvature_per_m: self.curvature_per_m(p),
            segment: self.segment,
            finished: self.finished,
        }
    }

    /// The signed error (15) of `p` to the current segment, without moving
    /// on (the error [`Polyline::error`] would give if `p` had not passed
    /// its end).
    pub fn error_at(&self, p: Point) -> f32 {
        match self.segment_points(self.segment) {
            Some((a, b)) => signed_line_error(p, a, b),
            None => self
                .points
                .first()
                .map_or(0.0, |&a| signed_line_error(p, a, a)),
        }
    }

    /// The path's signed curvature at the projection of `p` on the current
    /// segment, averaged over ±[`CORNER_WINDOW_MM`] of path (see there),
    /// 1/m: the signed turn (left positive) of every corner within the
    /// window, over the window's length. 0 on a segment far from its
    /// corners, past the end of an open path, and at its two ends (which
    /// do not turn).
    pub fn curvature_per_m(&self, p: Point) -> f32 {
        let w = self.window_mm;
        if !(w > 0.0 && w.is_finite()) || self.finished {
            return 0.0;
        }
        let count = self.segment_count();
        let Some((a, b)) = self.segment_points(self.segment) else {
            return 0.0;
        };
        let len = length(a, b);
        let t = projection(p, a, b);
        let along = if t.is_finite() {
            (t * len).max(0.0).min(len)
        } else {
            0.0
        };
        let mut turn = 0.0;
        // Ahead: the corner at the end of this segment, then those after.
        let (mut seg, mut dist) = (self.segment, len - along);
        for _ in 0..count {
            if dist > w {
                break;
            }
            turn += self.turn_after(seg);
            seg = match self.next(seg) {
                Some(s) => s,
                None => break,
            };
            dist += self.segment_length(seg);
        }
        // Behind: the corner at the start of this segment, then those before.
        let (mut seg, mut dist) = (self.segment, along);
        for _ in 0..count {
            if dist > w {
                break;
            }
            seg = match self.previous(seg) {
                Some(s) => s,
                None => break,
            };
            turn += self.turn_after(seg);
            dist += self.segment_length(seg);
        }
        turn / (2.0 * w) * 1000.0
    }

    /// The signed turn from segment `i` to the one after it, radians (left
    /// positive); 0 at the end of an open path or where either has no
    /// length.
    fn turn_after(&self, i: usize) -> f32 {
        let (Some((a, b)), Some((_, c))) = (
            self.segment_points(i),
            self.next(i).and_then(|j| self.segment_points(j)),
        ) else {
            return 0.0;
        };
        let (u, v) = ((b.0 - a.0, b.1 - a.1), (c.0 - b.0, c.1 - b.1));
        let cross = u.0 * v.1 - u.1 * v.0;
        let dot = u.0 * v.0 + u.1 * v.1;
        if cross == 0.0 && dot == 0.0 {
            0.0
        } else {
            libm::atan2f(cross, dot)
        }
    }

    fn next(&self, i: usize) -> Option<usize> {
        let count = self.segment_count();
        if i + 1 < count {
            Some(i + 1)
        } else if self.closed && count > 0 {
            Some(0)
        } else {
            None
        }
    }

    fn previous(&self, i: usize) -> Option<usize> {
        match i {
            0 if self.closed && self.segment_count() > 0 => Some(self.segment_count() - 1),
            0 => None,
            i => Some(i - 1),
        }
    }

    fn segment_length(&self, i: usize) -> f32 {
        self.segment_points(i).map_or(0.0, |(a, b)| length(a, b))
    }
}

fn length(a: Point, b: Point) -> f32 {
    libm::hypotf(b.0 - a.0, b.1 - a.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    // An L: (0, 0) → (1000, 0) → (1000, 1000), counter-clockwise turn.
    const L: [Point; 3] = [(0.0, 0.0), (1000.0, 0.0), (1000.0, 1000.0)];

    fn close(a: f32, b: f32) -> bool {
        (a - b).abs() < 1e-3
    }

    #[test]
    fn error_on_the_first_segment_and_its_sign() {
        let mut p = Polyline::new(&L, false);
        // Right of +x travel is −y: (200, −50) → +50; (200, 50) → −50.
        let e = p.error((200.0, -50.0));
        assert!(close(e.e_mm, 50.0) && e.segment == 0 && !e.finished);
        assert!(close(p.error((200.0, 50.0)).e_mm, -50.0));
    }

    #[test]
    fn switches_segment_when_the_projection_passes_the_end() {
        let mut p = Polyline::new(&L, false);
        // Projection t = 990 / 1000 = 0.99: still segment 0.
        assert_eq!(p.error((990.0, 30.0)).segment, 0);
        // t = 1.01: on to segment 1, (1000, 0) → (1000, 1000), travel +y,
        // right is +x: the point (1010, 30) is 10 mm right → +10.
        let e = p.error((1010.0, 30.0));
        assert_eq!(e.segment, 1);
        assert!(close(e.e_mm, 10.0));
        // The same point seen from inside the corner, (980, 30): −20.
        assert!(close(p.error((980.0, 30.0)).e_mm, -20.0));
        // It never goes back.
        assert_eq!(p.error((10.0, 0.0)).segment, 1);
    }

    #[test]
    fn the_end_of_an_open_path_is_detected() {
        let mut p = Polyline::new(&L, false);
        assert!(!p.error((1001.0, 999.0)).finished);
        assert_eq!(p.segment(), 1);
        let e = p.error((1005.0, 1001.0));
        assert!(e.finished);
        assert_eq!(e.segment, 1);
        assert!(close(e.e_mm, 5.0));
        p.reset();
        assert!(!p.finished() && p.segment() == 0);
    }

    #[test]
    fn closed_paths_wrap() {
        // A square travelled counter-clockwise.
        let sq = [(0.0, 0.0), (100.0, 0.0), (100.0, 100.0), (0.0, 100.0)];
        let mut p = Polyline::new(&sq, true);
        assert_eq!(p.segment_count(), 4);
        p.error((101.0, 50.0));
        p.error((50.0, 101.0));
        let e = p.error((-1.0, 50.0));
        assert_eq!(e.segment, 3);
        // Segment 3 runs (0, 100) → (0, 0), travel −y, right is −x: outside
        // the square at x = −1 → +1.
        assert!(close(e.e_mm, 1.0));
        let e = p.error((50.0, -2.0));
        assert_eq!(e.segment, 0);
        assert!(close(e.e_mm, 2.0) && !e.finished);
    }

    #[test]
    fn curvature_is_the_corners_turn_spread_over_the_window() {
        // The L turns left by 90° at (1000, 0): within ±150 mm of it the
        // curvature reads (π/2) / 300 mm = 5.236 /m, elsewhere 0.
        let want = core::f32::consts::FRAC_PI_2 / 0.3;
        let mut p = Polyline::new(&L, false);
        assert_eq!(p.error((500.0, 20.0)).curvature_per_m, 0.0);
        assert_eq!(p.error((849.0, 20.0)).curvature_per_m, 0.0);
        assert!(close(p.error((851.0, 20.0)).curvature_per_m, want));
        assert!(close(p.error((999.0, -20.0)).curvature_per_m, want));
        // Past the corner, on segment 1, still within the window behind.
        let e = p.error((1010.0, 100.0));
        assert_eq!(e.segment, 1);
        assert!(close(e.curvature_per_m, want));
        assert_eq!(p.error((1010.0, 151.0)).curvature_per_m, 0.0);
        // The ends of an open path do not turn; past the end, nothing.
        assert_eq!(p.error((1000.0, 990.0)).curvature_per_m, 0.0);
        assert_eq!(p.error((1000.0, 1010.0)).curvature_per_m, 0.0);
        // Mirrored, the corner turns right: the same magnitude, negative.
        let r = [(0.0, 0.0), (1000.0, 0.0), (1000.0, -1000.0)];
        let mut p = Polyline::new(&r, false);
        assert!(close(p.error((900.0, 0.0)).curvature_per_m, -want));
        // A wider window spreads it thinner; none reads 0 everywhere.
        let mut p = Polyline::new(&L, false).with_window(500.0);
        let k = p.error((600.0, 0.0)).curvature_per_m;
        assert!(close(k, core::f32::consts::FRAC_PI_2 / 1.0), "{k}");
        let mut p = Polyline::new(&L, false).with_window(0.0);
        assert_eq!(p.error((999.0, 0.0)).curvature_per_m, 0.0);
    }

    #[test]
    fn close_corners_add_up_and_closed_paths_wrap() {
        // Two left turns of 45° 100 mm apart: at the first, the window
        // (±150 mm) holds both.
        let z = [
            (0.0, 0.0),
            (1000.0, 0.0),
            (1070.71, 70.71),
            (1070.71, 1070.71),
        ];
        let mut p = Polyline::new(&z, false);
        let k = p.error((1000.0 - 10.0, 0.0)).curvature_per_m;
        let both = core::f32::consts::FRAC_PI_2 / 0.3;
        assert!((k - both).abs() < 1e-2, "{k}");
        // The square's corners turn left by 90°, the one at the start too
        // (the path is closed).
        let sq = [(0.0, 0.0), (1000.0, 0.0), (1000.0, 1000.0), (0.0, 1000.0)];
        let mut p = Polyline::new(&sq, true);
        let k = p.error((50.0, 0.0)).curvature_per_m;
        assert!(close(k, core::f32::consts::FRAC_PI_2 / 0.3), "{k}");
    }

    #[test]
    fn degenerate_paths() {
        let mut p = Polyline::new(&[], false);
        let e = p.error((1.0, 1.0));
        assert!(e.finished && e.e_mm == 0.0);
        let one = [(3.0, 0.0)];
        let mut p = Polyline::new(&one, false);
        assert!(close(p.error((0.0, 4.0)).e_mm, 5.0));
        // A repeated point is skipped.
        let rep = [(0.0, 0.0), (0.0, 0.0), (100.0, 0.0)];
        let mut p = Polyline::new(&rep, false);
        let e = p.error((50.0, -5.0));
        assert_eq!(e.segment, 1);
        assert!(close(e.e_mm, 5.0));
        assert!(e.curvature_per_m.is_finite());
        let mut p = Polyline::new(&rep, true);
        assert!(p.error((-5.0, 5.0)).curvature_per_m.is_finite());
    }
}

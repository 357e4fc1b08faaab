//! Following a polyline segment by segment, (12)–(15).

use super::PathError;
use super::geometry::{Point, projection, signed_line_error};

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
}

impl<'a> Polyline<'a> {
    /// A follower starting on the first segment.
    pub const fn new(points: &'a [Point], closed: bool) -> Self {
        Self {
            points,
            closed,
            segment: 0,
            finished: false,
        }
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
            curvature_per_m: 0.0,
            segment: self.segment,
            finished: self.finished,
        }
    }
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
    }
}

//! The paper's path errors in floating point: circle (7), ellipse (9),
//! line through a segment (12)–(14) and the signed error (15).

/// A point (x, y) in mm.
pub type Point = (f32, f32);

fn hypot(dx: f32, dy: f32) -> f32 {
    libm::sqrtf(dx * dx + dy * dy)
}

/// Circle error (7): e = √((x − x_C)² + (y − y_C)²) − R, in mm.
///
/// Negative inside, positive outside. For a circle followed
/// counter-clockwise (as the paper's rule table assumes) outside is the
/// right-hand side of the motion.
pub fn circle_error(p: Point, center: Point, radius: f32) -> f32 {
    hypot(p.0 - center.0, p.1 - center.1) - radius
}

/// Ellipse error (9): the sum of the distances to the two foci minus K
/// (the constant sum of the ellipse), in mm. Negative inside, positive
/// outside.
pub fn ellipse_error(p: Point, focus1: Point, focus2: Point, k: f32) -> f32 {
    hypot(p.0 - focus1.0, p.1 - focus1.1) + hypot(p.0 - focus2.0, p.1 - focus2.1) - k
}

/// The ellipse's curvature near `p`, 1/mm, positive (its sense of travel
/// is the caller's): κ = a·b / (a²·sin²t + b²·cos²t)^{3/2} at the point of
/// eccentric anomaly t = atan2(y′/b, x′/a), where (x′, y′) is `p` in the
/// ellipse's own frame (centre between the foci, x′ along them), a = K/2
/// the semi-major axis and b = √(a² − c²) the semi-minor (c half the
/// distance between the foci). That point is the ellipse point on the ray
/// from the centre through `p` scaled to the axes: the projection itself
/// for `p` on the ellipse, near it for `p` near it. A degenerate ellipse
/// (K no more than the focal distance) gives 0.
pub fn ellipse_curvature(p: Point, focus1: Point, focus2: Point, k: f32) -> f32 {
    let (cx, cy) = ((focus1.0 + focus2.0) / 2.0, (focus1.1 + focus2.1) / 2.0);
    let (fx, fy) = ((focus2.0 - focus1.0) / 2.0, (focus2.1 - focus1.1) / 2.0);
    let c = hypot(fx, fy);
    let a = k / 2.0;
    let b2 = a * a - c * c;
    // NaN fails both tests too.
    let proper = b2 > 0.0 && a > 0.0;
    if !proper {
        return 0.0;
    }
    let b = libm::sqrtf(b2);
    // The major axis's unit vector (any, for a circle).
    let (ux, uy) = if c > 0.0 {
        (fx / c, fy / c)
    } else {
        (1.0, 0.0)
    };
    let (dx, dy) = (p.0 - cx, p.1 - cy);
    let (x, y) = (dx * ux + dy * uy, -dx * uy + dy * ux);
    let t = libm::atan2f(y / b, x / a);
    let (s, co) = (libm::sinf(t), libm::cosf(t));
    let q = a * a * s * s + b * b * co * co;
    let kappa = a * b / (q * libm::sqrtf(q));
    if kappa.is_finite() { kappa } else { 0.0 }
}

/// The line through `a` and `b` as A·x + B·y + C = 0 (12), with (13):
/// A = y_{i+1} − y_i, B = x_i − x_{i+1}, C = x_{i+1}·y_i − x_i·y_{i+1}.
///
/// The paper prints B as (−x_{i+1} − x_i); the line through both points
/// needs x_i − x_{i+1} (substitute (x_i, y_i): A·x_i + B·y_i + C = 0 only
/// with this B).
pub fn line_coefficients(a: Point, b: Point) -> (f32, f32, f32) {
    (b.1 - a.1, a.0 - b.0, b.0 * a.1 - a.0 * b.1)
}

/// Distance from `p` to the line through `a` and `b` (14):
/// d = |A·x₀ + B·y₀ + C| / √(A² + B²). For `a == b`, the distance to `a`.
pub fn line_distance(p: Point, a: Point, b: Point) -> f32 {
    libm::fabsf(signed_line_error(p, a, b))
}

/// Signed error to the directed segment `a → b` (15): e = sgn · d.
///
/// The sign chosen: A·x₀ + B·y₀ + C with (13) equals −(d⃗ × (p − a)),
/// minus the cross product of the segment direction d⃗ = b − a and the
/// robot's offset from `a`. So e > 0 when the robot is to the **right** of
/// the direction of travel, e < 0 to the left. For a path travelled
/// counter-clockwise ("in trigonometric direction", the paper's sgn = +1
/// case) right is outside, as for (7) and (9). For `a == b` it is the
/// distance to `a`, positive.
pub fn signed_line_error(p: Point, a: Point, b: Point) -> f32 {
    let (ca, cb, cc) = line_coefficients(a, b);
    let norm = hypot(ca, cb);
    if norm == 0.0 {
        return hypot(p.0 - a.0, p.1 - a.1);
    }
    (ca * p.0 + cb * p.1 + cc) / norm
}

/// Where the projection of `p` falls on `a → b`: 0 at `a`, 1 at `b`,
/// beyond 1 past the end. `+∞` for a segment of length zero.
pub fn projection(p: Point, a: Point, b: Point) -> f32 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    if len2 == 0.0 {
        return f32::INFINITY;
    }
    ((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f32, b: f32) -> bool {
        (a - b).abs() < 1e-3
    }

    #[test]
    fn circle_error_by_hand() {
        // Center (1000, 500), R = 300. At (1400, 800): √(400² + 300²) = 500,
        // e = 500 − 300 = 200 (outside).
        assert!(close(
            circle_error((1400.0, 800.0), (1000.0, 500.0), 300.0),
            200.0
        ));
        // At (1000, 600): d = 100, e = −200 (inside).
        assert!(close(
            circle_error((1000.0, 600.0), (1000.0, 500.0), 300.0),
            -200.0
        ));
        // On the circle: (1000, 200), e = 0.
        assert!(close(
            circle_error((1000.0, 200.0), (1000.0, 500.0), 300.0),
            0.0
        ));
    }

    #[test]
    fn ellipse_error_by_hand() {
        // Foci (−400, 0) and (400, 0), K = 1000 (semi-axes 500 and 300).
        // At the vertex (500, 0): 900 + 100 − 1000 = 0.
        let f1 = (-400.0, 0.0);
        let f2 = (400.0, 0.0);
        assert!(close(ellipse_error((500.0, 0.0), f1, f2, 1000.0), 0.0));
        // At the co-vertex (0, 300): 2·√(400² + 300²) = 1000 → 0.
        assert!(close(ellipse_error((0.0, 300.0), f1, f2, 1000.0), 0.0));
        // At the centre: 400 + 400 − 1000 = −200 (inside).
        assert!(close(ellipse_error((0.0, 0.0), f1, f2, 1000.0), -200.0));
        // At (0, 600): 2·√(400² + 600²) = 2·721.110 = 1442.221 → +442.221.
        assert!(close(ellipse_error((0.0, 600.0), f1, f2, 1000.0), 442.221));
    }

    #[test]
    fn line_coefficients_and_distance_by_hand() {
        // a = (0, 0), b = (300, 400): A = 400, B = −300, C = 300·0 − 0·400 = 0.
        assert_eq!(
            line_coefficients((0.0, 0.0), (300.0, 400.0)),
            (400.0, -300.0, 0.0)
        );
        // Both points lie on the line.
        let (a, b, c) = line_coefficients((10.0, 20.0), (70.0, -5.0));
        assert!(close(a * 10.0 + b * 20.0 + c, 0.0));
        assert!(close(a * 70.0 + b * -5.0 + c, 0.0));
        // p = (500, 0): |400·500 + 0 + 0| / 500 = 400.
        assert!(close(
            line_distance((500.0, 0.0), (0.0, 0.0), (300.0, 400.0)),
            400.0
        ));
    }

    #[test]
    fn sign_is_positive_right_of_travel() {
        // Travelling +x along y = 0: right is −y.
        let (a, b) = ((0.0, 0.0), (1000.0, 0.0));
        // (500, −100): A = 0, B = −1000, C = 0 → (0 + 100000) / 1000 = +100.
        assert!(close(signed_line_error((500.0, -100.0), a, b), 100.0));
        assert!(close(signed_line_error((500.0, 100.0), a, b), -100.0));
        // Travelling −x: the sides swap.
        assert!(close(signed_line_error((500.0, 100.0), b, a), 100.0));
        // Travelling +y along x = 0: right is +x.
        assert!(close(
            signed_line_error((50.0, 10.0), (0.0, 0.0), (0.0, 1.0)),
            50.0
        ));
        // Degenerate segment: distance to the point.
        assert!(close(
            signed_line_error((3.0, 4.0), (0.0, 0.0), (0.0, 0.0)),
            5.0
        ));
    }

    #[test]
    fn projection_by_hand() {
        let (a, b) = ((0.0, 0.0), (200.0, 0.0));
        assert!(close(projection((50.0, 30.0), a, b), 0.25));
        assert!(close(projection((300.0, -10.0), a, b), 1.5));
        assert!(projection((1.0, 1.0), a, a).is_infinite());
    }
}

//! Integer path errors (i32 mm, integer square root) for MCUs without a
//! floating-point unit: circle (7), ellipse (9), segment (14)–(15), and
//! the error rate (8).

/// ⌊√n⌋, bit by bit (no division, no float).
pub const fn isqrt(n: u64) -> u64 {
    let mut rem = n;
    let mut root = 0u64;
    let mut bit = 1u64 << 62;
    while bit > n {
        bit >>= 2;
    }
    while bit != 0 {
        if rem >= root + bit {
            rem -= root + bit;
            root = (root >> 1) + bit;
        } else {
            root >>= 1;
        }
        bit >>= 2;
    }
    root
}

/// √n rounded to the nearest integer.
pub const fn isqrt_round(n: u64) -> u64 {
    let f = isqrt(n);
    // (f + ½)² = f² + f + ¼: round up when n > f² + f.
    if n - f * f > f { f + 1 } else { f }
}

fn dist(x: i32, y: i32, px: i32, py: i32) -> i64 {
    let dx = i64::from(x) - i64::from(px);
    let dy = i64::from(y) - i64::from(py);
    isqrt_round((dx * dx + dy * dy) as u64) as i64
}

fn sat(v: i64) -> i32 {
    v.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32
}

/// Circle error (7) in whole mm: the rounded distance to the centre minus
/// R. Exact to ±0.5 mm.
pub fn circle_error_mm(x: i32, y: i32, xc: i32, yc: i32, radius: i32) -> i32 {
    sat(dist(x, y, xc, yc) - i64::from(radius))
}

/// Ellipse error (9) in whole mm. Exact to ±1 mm.
pub fn ellipse_error_mm(x: i32, y: i32, f1: (i32, i32), f2: (i32, i32), k: i32) -> i32 {
    sat(dist(x, y, f1.0, f1.1) + dist(x, y, f2.0, f2.1) - i64::from(k))
}

/// Signed error (15) to the directed segment `a → b` in whole mm, with the
/// sign of [`signed_line_error`](super::signed_line_error): positive right
/// of the direction of travel.
///
/// A·x₀ + B·y₀ + C (13) is exact in 64 bits; it is divided (rounding to
/// nearest) by the rounded √(A² + B²), so the relative error is at most
/// 1 / (2·|ab|): under 0.05 % for segments of 1 m and more.
pub fn segment_error_mm(x: i32, y: i32, a: (i32, i32), b: (i32, i32)) -> i32 {
    let (ax, ay) = (i64::from(a.0), i64::from(a.1));
    let (bx, by) = (i64::from(b.0), i64::from(b.1));
    let (ca, cb) = (by - ay, ax - bx);
    let cc = bx * ay - ax * by;
    let norm = isqrt_round((ca * ca + cb * cb) as u64) as i64;
    if norm == 0 {
        return sat(dist(x, y, a.0, a.1));
    }
    let num = ca * i64::from(x) + cb * i64::from(y) + cc;
    let half = norm / 2;
    sat(if num >= 0 {
        (num + half) / norm
    } else {
        (num - half) / norm
    })
}

/// Whether the projection of (x, y) on `a → b` lies past `b`: the test a
/// polyline follower uses to move on to the next segment.
pub fn passed_segment_end(x: i32, y: i32, a: (i32, i32), b: (i32, i32)) -> bool {
    let (dx, dy) = (
        i64::from(b.0) - i64::from(a.0),
        i64::from(b.1) - i64::from(a.1),
    );
    let (px, py) = (i64::from(x) - i64::from(a.0), i64::from(y) - i64::from(a.1));
    px * dx + py * dy > dx * dx + dy * dy
}

/// e′ (8) = Δe/Δt in mm/s from two errors (mm) `dt_ms` apart, rounded;
/// 0 when `dt_ms` is 0.
pub fn error_rate_mm_s(e_now: i32, e_before: i32, dt_ms: u32) -> i32 {
    if dt_ms == 0 {
        return 0;
    }
    let num = (i64::from(e_now) - i64::from(e_before)) * 1000;
    let dt = i64::from(dt_ms);
    sat(if num >= 0 {
        (num + dt / 2) / dt
    } else {
        (num - dt / 2) / dt
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isqrt_floor_and_round() {
        assert_eq!(isqrt(0), 0);
        assert_eq!(isqrt(15), 3);
        assert_eq!(isqrt(16), 4);
        assert_eq!(isqrt(u64::MAX), 0xFFFF_FFFF);
        // √12 = 3.46 → 3; √13 = 3.61 → 4; √12.25 would be 3.5: 12 < 12.25.
        assert_eq!(isqrt_round(12), 3);
        assert_eq!(isqrt_round(13), 4);
        for n in 0..5000u64 {
            let f = isqrt(n);
            assert!(f * f <= n && (f + 1) * (f + 1) > n, "{n}");
            let r = isqrt_round(n) as f64;
            assert!((r - (n as f64).sqrt()).abs() <= 0.5, "{n}");
        }
    }

    #[test]
    fn integer_circle_and_ellipse_by_hand() {
        // As the float test: centre (1000, 500), R 300, point (1400, 800) → 200.
        assert_eq!(circle_error_mm(1400, 800, 1000, 500, 300), 200);
        assert_eq!(circle_error_mm(1000, 600, 1000, 500, 300), -200);
        // Foci (±400, 0), K 1000: centre → −200; (0, 600) → 1442 − 1000 = 442.
        assert_eq!(ellipse_error_mm(0, 0, (-400, 0), (400, 0), 1000), -200);
        assert_eq!(ellipse_error_mm(0, 600, (-400, 0), (400, 0), 1000), 442);
    }

    #[test]
    fn integer_segment_by_hand() {
        // a = (0, 0), b = (300, 400), p = (500, 0): 400·500 / 500 = +400
        // (right of travel).
        assert_eq!(segment_error_mm(500, 0, (0, 0), (300, 400)), 400);
        assert_eq!(segment_error_mm(-500, 0, (0, 0), (300, 400)), -400);
        // A point 7 mm left of a long +x segment.
        assert_eq!(segment_error_mm(2500, 7, (0, 0), (10_000, 0)), -7);
        assert_eq!(segment_error_mm(3, 4, (0, 0), (0, 0)), 5);
        // It agrees with the float version to within a millimetre.
        for (x, y) in [(123, -456), (-800, 900), (4000, 4000)] {
            let f = super::super::signed_line_error(
                (x as f32, y as f32),
                (100.0, 200.0),
                (1700.0, -300.0),
            );
            let i = segment_error_mm(x, y, (100, 200), (1700, -300));
            assert!((f - i as f32).abs() <= 1.0, "{x},{y}: {f} vs {i}");
        }
    }

    #[test]
    fn passing_the_end_and_rate() {
        assert!(!passed_segment_end(1000, 50, (0, 0), (1000, 0)));
        assert!(passed_segment_end(1001, 50, (0, 0), (1000, 0)));
        // (30 − 10) mm over 100 ms = 200 mm/s; −5 mm over 30 ms = −166.7 → −167.
        assert_eq!(error_rate_mm_s(30, 10, 100), 200);
        assert_eq!(error_rate_mm_s(0, 5, 30), -167);
        assert_eq!(error_rate_mm_s(1, 0, 0), 0);
    }
}

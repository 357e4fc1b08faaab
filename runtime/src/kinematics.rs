//! The differential-drive model (6) of the paper, in `f32`.
//!
//! The paper measures the heading φ from the **y-axis**:
//! ẋ = −v·sin φ, ẏ = v·cos φ, φ̇ = (v_R − v_L)/b, with v = (v_R + v_L)/2
//! (3) and ω = (v_R − v_L)/b (4). P2OS reports θ from the x-axis. The two
//! meet in exactly one place, [`phi_from_theta`] / [`theta_from_phi`]
//! (φ = θ − π/2); everything in this module is in φ.

use core::f32::consts::{PI, TAU};

/// Wraps an angle into (−π, π].
pub fn wrap_angle(a: f32) -> f32 {
    let w = a - TAU * libm::floorf((a + PI) / TAU);
    // floor puts exactly +π at −π; keep +π.
    if w <= -PI { w + TAU } else { w }
}

/// P2OS θ (rad, from the x-axis) → the paper's φ (rad, from the y-axis):
/// φ = θ − π/2. The one conversion point between the two conventions.
pub fn phi_from_theta(theta: f32) -> f32 {
    wrap_angle(theta - PI / 2.0)
}

/// The paper's φ → P2OS θ: θ = φ + π/2.
pub fn theta_from_phi(phi: f32) -> f32 {
    wrap_angle(phi + PI / 2.0)
}

/// A pose in the paper's convention: mm, and φ in rad from the y-axis.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    /// x, mm.
    pub x: f32,
    /// y, mm.
    pub y: f32,
    /// Heading φ, rad from the y-axis, counter-clockwise positive.
    pub phi: f32,
}

impl Pose {
    /// A pose from P2OS odometry (θ from the x-axis).
    pub fn from_p2os(x_mm: f32, y_mm: f32, theta: f32) -> Self {
        Self {
            x: x_mm,
            y: y_mm,
            phi: phi_from_theta(theta),
        }
    }

    /// The heading as P2OS reports it (θ from the x-axis).
    pub fn theta(&self) -> f32 {
        theta_from_phi(self.phi)
    }

    /// The position.
    pub const fn point(&self) -> (f32, f32) {
        (self.x, self.y)
    }
}

/// A rigid motion of the plane, odometry frame → path frame: a rotation
/// by `dphi` about the origin, then a translation by (`dx`, `dy`). It puts
/// the robot where an operator says it is on the path (`operator`'s
/// SET_START), whatever its odometry reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Rotation, rad (counter-clockwise).
    dphi: f32,
    /// Translation after the rotation, mm.
    dx: f32,
    /// Translation after the rotation, mm.
    dy: f32,
    /// sin `dphi` and cos `dphi`, computed once rather than at every step:
    /// `libm`'s sine and cosine work in `f64`, slow on an MCU without an
    /// FPU.
    sin_cos: (f32, f32),
}

impl Placement {
    /// No change: the path is in the odometry frame.
    pub const IDENTITY: Self = Self {
        dphi: 0.0,
        dx: 0.0,
        dy: 0.0,
        sin_cos: (0.0, 1.0),
    };

    /// The placement that takes `odometry` (the robot's pose as odometry
    /// reads it now) to `at` (where it is in the path's frame).
    pub fn taking(odometry: Pose, at: Pose) -> Self {
        let dphi = at.phi - odometry.phi;
        let (s, c) = (libm::sinf(dphi), libm::cosf(dphi));
        Self {
            dphi,
            dx: at.x - (c * odometry.x - s * odometry.y),
            dy: at.y - (s * odometry.x + c * odometry.y),
            sin_cos: (s, c),
        }
    }

    /// The rotation, rad (counter-clockwise).
    pub const fn rotation(&self) -> f32 {
        self.dphi
    }

    /// The translation after the rotation, mm.
    pub const fn translation(&self) -> (f32, f32) {
        (self.dx, self.dy)
    }

    /// `pose` (odometry frame) in the path's frame.
    pub fn apply(&self, pose: Pose) -> Pose {
        if *self == Self::IDENTITY {
            return pose;
        }
        let (s, c) = self.sin_cos;
        Pose {
            x: c * pose.x - s * pose.y + self.dx,
            y: s * pose.x + c * pose.y + self.dy,
            phi: pose.phi + self.dphi,
        }
    }
}

/// Wheel speeds, mm/s.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wheels {
    /// Left wheel, v_L.
    pub left: f32,
    /// Right wheel, v_R.
    pub right: f32,
}

impl Wheels {
    /// The wheels one step of `dt` s later, driven towards `target`: each
    /// wheel by at most `accel` (speeding up) or `decel` (slowing down or
    /// reversing) mm/s² times `dt`, as the robot's firmware ramps them.
    /// The one ramp model of the simulator and the virtual robot.
    pub fn ramp_toward(self, target: Wheels, accel: f32, decel: f32, dt: f32) -> Wheels {
        Wheels::new(
            ramp(self.left, target.left, accel, decel, dt),
            ramp(self.right, target.right, accel, decel, dt),
        )
    }

    /// Both speeds.
    pub const fn new(left: f32, right: f32) -> Self {
        Self { left, right }
    }

    /// v = (v_R + v_L)/2 (3).
    pub fn linear(&self) -> f32 {
        (self.right + self.left) / 2.0
    }

    /// ω = (v_R − v_L)/b (4), rad/s.
    pub fn angular(&self, b: f32) -> f32 {
        (self.right - self.left) / b
    }
}

/// One wheel's speed `dt` s later: towards `want` by at most `accel`
/// (speeding up) or `decel` (slowing down or reversing) mm/s² times `dt`.
pub fn ramp(now: f32, want: f32, accel: f32, decel: f32, dt: f32) -> f32 {
    let speeding_up = libm::fabsf(want) > libm::fabsf(now) && want * now >= 0.0;
    let limit = if speeding_up { accel } else { decel } * dt;
    now + (want - now).clamp(-limit, limit)
}

/// (ẋ, ẏ, φ̇) from (6): ẋ = −(sin φ)/2·(v_L + v_R), ẏ = (cos φ)/2·(v_L + v_R),
/// φ̇ = (v_R − v_L)/b.
pub fn derivative(phi: f32, wheels: Wheels, b: f32) -> (f32, f32, f32) {
    let v = wheels.linear();
    (-v * libm::sinf(phi), v * libm::cosf(phi), wheels.angular(b))
}

/// One step of (6) integrated exactly for constant wheel speeds over `dt`
/// seconds: a straight line when ω = 0, otherwise an arc of radius v/ω:
/// x(t) = x₀ + (v/ω)(cos(φ₀ + ωt) − cos φ₀), y(t) = y₀ + (v/ω)(sin(φ₀ + ωt) − sin φ₀).
pub fn step_exact(pose: Pose, wheels: Wheels, b: f32, dt: f32) -> Pose {
    let v = wheels.linear();
    let w = wheels.angular(b);
    let phi1 = pose.phi + w * dt;
    if libm::fabsf(w * dt) < 1e-6 {
        // The straight-line limit (midpoint heading keeps it second order).
        let mid = pose.phi + w * dt / 2.0;
        return Pose {
            x: pose.x - v * dt * libm::sinf(mid),
            y: pose.y + v * dt * libm::cosf(mid),
            phi: wrap_angle(phi1),
        };
    }
    let r = v / w;
    Pose {
        x: pose.x + r * (libm::cosf(phi1) - libm::cosf(pose.phi)),
        y: pose.y + r * (libm::sinf(phi1) - libm::sinf(pose.phi)),
        phi: wrap_angle(phi1),
    }
}

/// One classical Runge–Kutta (RK4) step of (6) over `dt` seconds.
pub fn step_rk4(pose: Pose, wheels: Wheels, b: f32, dt: f32) -> Pose {
    let f = |phi: f32| derivative(phi, wheels, b);
    let k1 = f(pose.phi);
    let k2 = f(pose.phi + k1.2 * dt / 2.0);
    let k3 = f(pose.phi + k2.2 * dt / 2.0);
    let k4 = f(pose.phi + k3.2 * dt);
    let avg = |a: f32, b2: f32, c: f32, d: f32| (a + 2.0 * b2 + 2.0 * c + d) / 6.0;
    Pose {
        x: pose.x + dt * avg(k1.0, k2.0, k3.0, k4.0),
        y: pose.y + dt * avg(k1.1, k2.1, k3.1, k4.1),
        phi: wrap_angle(pose.phi + dt * avg(k1.2, k2.2, k3.2, k4.2)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f32, b: f32, tol: f32) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn a_placement_takes_the_odometry_pose_to_the_given_one_and_moves_rigidly() {
        // Odometry: (1000, 0) facing +x. The operator: the robot is at
        // (2000, 1500) facing +y, a quarter turn left of what odometry says.
        let odo = Pose::from_p2os(1000.0, 0.0, 0.0);
        let at = Pose::from_p2os(2000.0, 1500.0, PI / 2.0);
        let p = Placement::taking(odo, at);
        let got = p.apply(odo);
        assert!(
            close(got.x, 2000.0, 1e-3) && close(got.y, 1500.0, 1e-3),
            "{got:?}"
        );
        assert!(close(got.theta(), PI / 2.0, 1e-6));
        // 500 mm further along odometry's +x is 500 mm further along +y.
        let ahead = p.apply(Pose::from_p2os(1500.0, 0.0, 0.0));
        assert!(
            close(ahead.x, 2000.0, 1e-3) && close(ahead.y, 2000.0, 1e-3),
            "{ahead:?}"
        );
        // Distances are kept.
        let (a, b) = (
            Pose::from_p2os(-300.0, 700.0, 1.0),
            Pose::from_p2os(450.0, -20.0, 2.0),
        );
        let (pa, pb) = (p.apply(a), p.apply(b));
        let d = |u: Pose, v: Pose| (u.x - v.x).hypot(u.y - v.y);
        assert!(close(d(pa, pb), d(a, b), 1e-2));
        assert_eq!(Placement::IDENTITY.apply(a), a);
    }

    #[test]
    fn angles_convert_at_the_boundary() {
        // θ = 0 (facing +x) is φ = −π/2; θ = π/2 (facing +y) is φ = 0.
        assert!(close(phi_from_theta(0.0), -PI / 2.0, 1e-6));
        assert!(close(phi_from_theta(PI / 2.0), 0.0, 1e-6));
        assert!(close(theta_from_phi(phi_from_theta(2.5)), 2.5, 1e-5));
        assert!(close(wrap_angle(3.0 * PI), PI, 1e-5));
        assert!(close(wrap_angle(-3.0 * PI / 2.0), PI / 2.0, 1e-5));
        let p = Pose::from_p2os(1.0, 2.0, 0.3);
        assert!(close(p.theta(), 0.3, 1e-6));
    }

    #[test]
    fn straight_line() {
        // φ = 0 faces +y: 200 mm/s for 2 s → y + 400, x unchanged.
        let w = Wheels::new(200.0, 200.0);
        for step in [step_exact, step_rk4] {
            let p = step(Pose::default(), w, 350.0, 2.0);
            assert!(close(p.x, 0.0, 1e-3) && close(p.y, 400.0, 1e-3) && p.phi == 0.0);
        }
        // From P2OS θ = 0 (facing +x), x grows: ẋ = −v·sin(−π/2) = +v.
        let start = Pose::from_p2os(0.0, 0.0, 0.0);
        let p = step_exact(start, Wheels::new(100.0, 100.0), 350.0, 1.0);
        assert!(close(p.x, 100.0, 1e-3) && close(p.y, 0.0, 1e-3));
    }

    #[test]
    fn pure_rotation() {
        // v_L = −50, v_R = 50, b = 400: ω = 100/400 = 0.25 rad/s; in 2 s φ = 0.5.
        let w = Wheels::new(-50.0, 50.0);
        for step in [step_exact, step_rk4] {
            let p = step(Pose::default(), w, 400.0, 2.0);
            assert!(close(p.x, 0.0, 1e-4) && close(p.y, 0.0, 1e-4));
            assert!(close(p.phi, 0.5, 1e-6));
        }
    }

    #[test]
    fn a_full_circle_closes() {
        // v_L = 100, v_R = 200, b = 300: v = 150, ω = 1/3 rad/s, radius
        // v/ω = 450 mm, one lap in 2π·3 = 18.85 s.
        let w = Wheels::new(100.0, 200.0);
        let b = 300.0;
        let lap = TAU * 3.0;
        let n = 1000;
        let dt = lap / n as f32;
        for step in [step_exact, step_rk4] {
            let mut p = Pose::default();
            let mut far = 0.0f32;
            for _ in 0..n {
                p = step(p, w, b, dt);
                far = far.max(libm::hypotf(p.x, p.y));
            }
            assert!(close(p.x, 0.0, 0.5) && close(p.y, 0.0, 0.5), "{p:?}");
            assert!(close(wrap_angle(p.phi), 0.0, 1e-3));
            // The farthest point is the diameter, 900 mm.
            assert!(close(far, 900.0, 1.0), "{far}");
        }
        // Turning left from φ = 0: the centre is at (−450, 0).
        let q = step_exact(Pose::default(), w, b, lap / 2.0);
        assert!(close(q.x, -900.0, 0.1) && close(q.y, 0.0, 0.1), "{q:?}");
    }

    #[test]
    fn exact_arc_and_rk4_agree() {
        let start = Pose {
            x: 100.0,
            y: -50.0,
            phi: 0.7,
        };
        let w = Wheels::new(180.0, 260.0);
        let (mut a, mut r) = (start, start);
        for _ in 0..100 {
            a = step_exact(a, w, 357.0, 0.1);
            r = step_rk4(r, w, 357.0, 0.1);
        }
        assert!(close(a.x, r.x, 0.05) && close(a.y, r.y, 0.05) && close(a.phi, r.phi, 1e-4));
        // And both moved: 10 s at v = 220 mm/s covers 2.2 m of arc.
        assert!(libm::hypotf(a.x - start.x, a.y - start.y) > 500.0);
    }
}

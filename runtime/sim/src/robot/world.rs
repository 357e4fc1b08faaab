//! The simulated room: a rectangle, and the 16 sonars of a P3-DX.

use fuzzy_runtime::kinematics::Pose;

/// A rectangular room, walls at x = 0, x = width, y = 0, y = height (mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Room {
    /// Width along x, mm.
    pub width_mm: f32,
    /// Height along y, mm.
    pub height_mm: f32,
}

impl Default for Room {
    fn default() -> Self {
        Self {
            width_mm: 10_000.0,
            height_mm: 10_000.0,
        }
    }
}

/// The P3-DX sonar directions, degrees from the robot's forward axis,
/// counter-clockwise: sonars 0–7 the front ring (left to right), 8–15 the
/// rear ring (right to left).
pub const SONAR_ANGLES_DEG: [f32; 16] = [
    90.0, 50.0, 30.0, 10.0, -10.0, -30.0, -50.0, -90.0, -90.0, -130.0, -150.0, -170.0, 170.0,
    150.0, 130.0, 90.0,
];

/// Distance of each transducer from the robot's centre, mm (the body is
/// 44 × 38 cm).
pub const SONAR_OFFSET_MM: f32 = 200.0;

/// The farthest a sonar reports, mm.
pub const SONAR_MAX_MM: f32 = 5000.0;

impl Room {
    /// Whether the point is inside the room.
    pub fn contains(&self, x: f32, y: f32) -> bool {
        (0.0..=self.width_mm).contains(&x) && (0.0..=self.height_mm).contains(&y)
    }

    /// Distance from (x, y) along direction `theta` (rad from the x-axis) to
    /// the first wall, capped at [`SONAR_MAX_MM`].
    pub fn ray(&self, x: f32, y: f32, theta: f32) -> f32 {
        let (dx, dy) = (theta.cos(), theta.sin());
        let mut best = SONAR_MAX_MM;
        let mut hit = |t: f32| {
            if t >= 0.0 && t < best {
                best = t;
            }
        };
        if dx > 1e-6 {
            hit((self.width_mm - x) / dx);
        } else if dx < -1e-6 {
            hit(-x / dx);
        }
        if dy > 1e-6 {
            hit((self.height_mm - y) / dy);
        } else if dy < -1e-6 {
            hit(-y / dy);
        }
        best
    }

    /// The range each sonar reads from `pose` (world frame), mm.
    pub fn sonar_ranges(&self, pose: &Pose) -> [f32; 16] {
        let heading = pose.theta();
        SONAR_ANGLES_DEG.map(|deg| {
            let a = heading + deg.to_radians();
            let (sx, sy) = (
                pose.x + SONAR_OFFSET_MM * a.cos(),
                pose.y + SONAR_OFFSET_MM * a.sin(),
            );
            if self.contains(sx, sy) {
                self.ray(sx, sy, a)
            } else {
                0.0
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rays_hit_the_nearest_wall() {
        let room = Room {
            width_mm: 4000.0,
            height_mm: 3000.0,
        };
        // From (1000, 1000): +x hits x = 4000 after 3000; −y hits y = 0 after 1000.
        assert!((room.ray(1000.0, 1000.0, 0.0) - 3000.0).abs() < 1e-2);
        assert!((room.ray(1000.0, 1000.0, -core::f32::consts::FRAC_PI_2) - 1000.0).abs() < 1e-2);
        // 45°: x = 4000 after 3000·√2 = 4243, y = 3000 after 2000·√2 = 2828.
        assert!((room.ray(1000.0, 1000.0, core::f32::consts::FRAC_PI_4) - 2828.4).abs() < 0.5);
        // Beyond 5 m the sonar reports its maximum.
        let big = Room::default();
        assert_eq!(big.ray(100.0, 5000.0, 0.0), SONAR_MAX_MM);
    }

    #[test]
    fn sonars_look_where_the_robot_faces() {
        let room = Room {
            width_mm: 4000.0,
            height_mm: 3000.0,
        };
        // Facing +x (θ = 0) at (1000, 1500): sonar 3 (10° left) sees the
        // far wall at about (3000 − 200·cos 10°) / cos 10° = 2846.
        let pose = Pose::from_p2os(1000.0, 1500.0, 0.0);
        let r = room.sonar_ranges(&pose);
        assert!(
            (r[3] - (3000.0 / 10f32.to_radians().cos() - 200.0)).abs() < 1.0,
            "{}",
            r[3]
        );
        // Sonar 0 looks left (+y): 1500 − 200 = 1300. Sonar 7 right: 1300.
        assert!((r[0] - 1300.0).abs() < 1.0 && (r[7] - 1300.0).abs() < 1.0);
        // Sonar 11 (−170°) looks back: 1000 / cos 10° − 200 = 815.4.
        assert!((r[11] - 815.4).abs() < 1.0, "{}", r[11]);
    }
}

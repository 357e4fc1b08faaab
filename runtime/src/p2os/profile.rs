//! Robot parameters, unit conversion and position unwrapping.

use super::reply::ConfigLimits;
use super::sip::Sip;

/// The conversion factors and limits of one robot model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotProfile {
    /// Angle units → rad (AngleConvFactor).
    pub angle_conv: f32,
    /// Position units → mm (DistConvFactor).
    pub dist_conv: f32,
    /// Velocity units → mm/s (VelConvFactor).
    pub vel_conv: f32,
    /// Sonar range units → mm (RangeConvFactor).
    pub range_conv: f32,
    /// Wheel speed difference (mm/s) → rad/s, times 2 (DiffConvFactor).
    pub diff_conv: f32,
    /// mm/s per VEL2 count (Vel2Divisor).
    pub vel2_divisor: u8,
    /// Wheel separation b, mm (the paper's "bias" in (4) and (6)).
    pub wheel_base_mm: f32,
    /// Maximum wheel / translational velocity, mm/s.
    pub max_vel_mm_s: i32,
    /// Maximum rotational velocity, °/s.
    pub max_rot_vel_deg_s: i32,
    /// Translational acceleration limit, mm/s².
    pub max_accel_mm_s2: i32,
    /// Translational deceleration limit, mm/s² (positive).
    pub max_decel_mm_s2: i32,
    /// Period between SIPs, ms.
    pub sip_period_ms: u32,
    /// Number of sonars.
    pub sonar_count: u8,
}

/// The Pioneer 3-DX.
///
/// Conversion factors from the stock parameter file (DistConvFactor 0.485;
/// use [`RobotProfile::with_dist_conv`] with 1.0 for firmware that already
/// reports mm). The wheel separation is the one DiffConvFactor implies,
/// b = 2 / 0.0056 ≈ 357 mm, so that odometry rotation and the model (6)
/// agree; the ROS model's 316 mm is the other published value. The
/// acceleration limits are conservative defaults of 300 mm/s²; a CONFIG
/// reply replaces them through [`RobotProfile::with_config`].
pub const P3DX: RobotProfile = RobotProfile {
    angle_conv: 0.001534,
    dist_conv: 0.485,
    vel_conv: 1.0,
    range_conv: 1.0,
    diff_conv: 0.0056,
    vel2_divisor: 20,
    wheel_base_mm: 2.0 / 0.0056,
    max_vel_mm_s: 2200,
    max_rot_vel_deg_s: 500,
    max_accel_mm_s2: 300,
    max_decel_mm_s2: 300,
    sip_period_ms: 100,
    sonar_count: 16,
};

impl RobotProfile {
    /// The same profile with another DistConvFactor.
    pub const fn with_dist_conv(mut self, dist_conv: f32) -> Self {
        self.dist_conv = dist_conv;
        self
    }

    /// The same profile with the velocity and acceleration limits a CONFIG
    /// reply reports (fields that are zero are left as they were).
    pub fn with_config(mut self, limits: &ConfigLimits<'_>) -> Self {
        let set = |field: &mut i32, v: u16| {
            if v != 0 {
                *field = i32::from(v);
            }
        };
        set(&mut self.max_vel_mm_s, limits.trans_vel_max);
        set(&mut self.max_rot_vel_deg_s, limits.rot_vel_max);
        set(&mut self.max_accel_mm_s2, limits.trans_accel);
        set(&mut self.max_decel_mm_s2, limits.trans_decel);
        if limits.sip_cycle_ms != 0 {
            self.sip_period_ms = u32::from(limits.sip_cycle_ms);
        }
        self
    }

    /// The CONFIG reply's block ([`ConfigLimits`]) as a robot with this
    /// profile fills it, under the robot name `name`: its velocity and
    /// acceleration limits as both the top and the current values, its
    /// SIP period, and sonar present in front (any sonar) and at the rear
    /// (more than eight). The rotational acceleration and deceleration are
    /// those the wheels' ramp implies when they turn the robot on the spot
    /// (each wheel at the translational limit, 2·a / b rad/s², in °/s²).
    /// Fields the profile does not describe (PWM, baud codes, battery
    /// thresholds, PID gains, joystick, stall) are 0. Values beyond a
    /// field's range are clamped to it.
    ///
    /// [`RobotProfile::with_config`] reads back the limits it set.
    pub fn config_limits<'a>(&self, name: &'a str) -> ConfigLimits<'a> {
        let u16_of = |v: i32| v.clamp(0, i32::from(u16::MAX)) as u16;
        let rot_accel = |a: i32| {
            let deg = (2.0 * a as f32 / self.wheel_base_mm).to_degrees();
            // NaN (b = 0 and a = 0) and infinities clamp like any value.
            if deg.is_nan() {
                0
            } else {
                libm::roundf(deg.clamp(0.0, f32::from(u16::MAX))) as u16
            }
        };
        let rot_vel = u16_of(self.max_rot_vel_deg_s);
        let trans_vel = u16_of(self.max_vel_mm_s);
        let top_accel = self.max_accel_mm_s2.max(self.max_decel_mm_s2);
        ConfigLimits {
            rot_vel_top: rot_vel,
            trans_vel_top: trans_vel,
            rot_accel_top: rot_accel(top_accel),
            trans_accel_top: u16_of(top_accel),
            name,
            sip_cycle_ms: self.sip_period_ms.min(u32::from(u8::MAX)) as u8,
            front_sonar: u16::from(self.sonar_count > 0),
            rear_sonar: u8::from(self.sonar_count > 8),
            rot_vel_max: rot_vel,
            trans_vel_max: trans_vel,
            rot_accel: rot_accel(self.max_accel_mm_s2),
            rot_decel: rot_accel(self.max_decel_mm_s2),
            trans_accel: u16_of(self.max_accel_mm_s2),
            trans_decel: u16_of(self.max_decel_mm_s2),
            ..ConfigLimits::default()
        }
    }

    /// Position units → mm.
    pub fn dist_mm(&self, units: i32) -> f32 {
        units as f32 * self.dist_conv
    }

    /// mm → position units, rounded (the inverse of [`Self::dist_mm`]).
    pub fn dist_units(&self, mm: f32) -> i32 {
        libm::roundf(mm / self.dist_conv) as i32
    }

    /// Angle units → rad (P2OS θ, from the x-axis).
    pub fn angle_rad(&self, units: i16) -> f32 {
        f32::from(units) * self.angle_conv
    }

    /// rad → angle units in `0..4096` for θ (from the x-axis).
    pub fn angle_units(&self, rad: f32) -> i16 {
        let full = libm::roundf(core::f32::consts::TAU / self.angle_conv) as i32;
        let u = libm::roundf(rad / self.angle_conv) as i32;
        u.rem_euclid(full.max(1)) as i16
    }

    /// Velocity units → mm/s.
    pub fn vel_mm_s(&self, units: i16) -> f32 {
        f32::from(units) * self.vel_conv
    }

    /// Sonar range units → mm.
    pub fn range_mm(&self, units: u16) -> f32 {
        f32::from(units) * self.range_conv
    }

    /// Rotational velocity implied by two wheel speeds (mm/s), rad/s.
    pub fn rot_vel_rad_s(&self, left_mm_s: f32, right_mm_s: f32) -> f32 {
        (right_mm_s - left_mm_s) * self.diff_conv / 2.0
    }
}

/// Unwraps the 15-bit XPOS/YPOS counters into continuous positions.
///
/// Each new value is compared with the last: the difference (on 15 bits)
/// over +0x1000 means the counter wrapped downwards (−0x8000), under
/// −0x1000 upwards (+0x8000). The first value is taken as a signed 15-bit
/// number (0x4000 and above are negative), since odometry starts at 0.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PositionUnwrapper {
    last: Option<(u16, u16)>,
    x: i32,
    y: i32,
}

const MASK15: u16 = 0x7FFF;

fn signed15(v: u16) -> i32 {
    let v = i32::from(v & MASK15);
    if v >= 0x4000 { v - 0x8000 } else { v }
}

fn step15(last: u16, new: u16) -> i32 {
    let mut d = i32::from(new & MASK15) - i32::from(last & MASK15);
    if d > 0x1000 {
        d -= 0x8000;
    } else if d < -0x1000 {
        d += 0x8000;
    }
    d
}

impl PositionUnwrapper {
    /// An unwrapper that has seen nothing yet.
    pub const fn new() -> Self {
        Self {
            last: None,
            x: 0,
            y: 0,
        }
    }

    /// Feeds raw XPOS, YPOS; returns the unwrapped position in units.
    pub fn update(&mut self, x_raw: u16, y_raw: u16) -> (i32, i32) {
        match self.last {
            None => {
                self.x = signed15(x_raw);
                self.y = signed15(y_raw);
            }
            Some((lx, ly)) => {
                self.x += step15(lx, x_raw);
                self.y += step15(ly, y_raw);
            }
        }
        self.last = Some((x_raw, y_raw));
        (self.x, self.y)
    }

    /// Forgets the history (after SETO or a reconnect).
    pub fn reset(&mut self) {
        *self = Self::new();
    }
}

/// A robot pose in P2OS's frame: mm, and θ in rad from the x-axis.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OdometryPose {
    /// x, mm.
    pub x_mm: f32,
    /// y, mm.
    pub y_mm: f32,
    /// θ, rad, from the x-axis.
    pub theta: f32,
    /// Left wheel, mm/s.
    pub left_mm_s: f32,
    /// Right wheel, mm/s.
    pub right_mm_s: f32,
}

/// Tracks odometry across SIPs: unwrapping and unit conversion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Odometry {
    profile: RobotProfile,
    unwrap: PositionUnwrapper,
}

impl Odometry {
    /// Odometry for a robot with `profile`.
    pub const fn new(profile: RobotProfile) -> Self {
        Self {
            profile,
            unwrap: PositionUnwrapper::new(),
        }
    }

    /// The profile in use.
    pub const fn profile(&self) -> &RobotProfile {
        &self.profile
    }

    /// The pose a SIP reports.
    pub fn update(&mut self, sip: &Sip<'_>) -> OdometryPose {
        let (x, y) = self.unwrap.update(sip.x, sip.y);
        OdometryPose {
            x_mm: self.profile.dist_mm(x),
            y_mm: self.profile.dist_mm(y),
            theta: self.profile.angle_rad(sip.th),
            left_mm_s: self.profile.vel_mm_s(sip.left_vel),
            right_mm_s: self.profile.vel_mm_s(sip.right_vel),
        }
    }

    /// Forgets the position history.
    pub fn reset(&mut self) {
        self.unwrap.reset();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unwrap_across_both_edges() {
        let mut u = PositionUnwrapper::new();
        assert_eq!(u.update(10, 0x7FF0), (10, -16));
        // 10 → 0x7FFE: difference 0x7FF4 > 0x1000, so −0x8000: −12.
        assert_eq!(u.update(0x7FFE, 0x7FF0), (-2, -16));
        // 0x7FF0 → 0x0010 (y): −0x7FE0 < −0x1000, so +0x8000: +32.
        assert_eq!(u.update(0x7FFE, 0x0010), (-2, 16));
        // The 16th bit is ignored.
        assert_eq!(u.update(0xFFFE, 0x8010), (-2, 16));
        // An ordinary step.
        assert_eq!(u.update(0x0FFE, 0x0010), (0x1000 - 2, 16));
    }

    #[test]
    fn conversions_use_the_profile() {
        let p = P3DX;
        assert!((p.dist_mm(1000) - 485.0).abs() < 1e-3);
        assert_eq!(p.dist_units(485.0), 1000);
        // 1024 units × 0.001534 = 1.5708 rad ≈ π/2.
        assert!((p.angle_rad(1024) - core::f32::consts::FRAC_PI_2).abs() < 1e-3);
        assert_eq!(p.angle_units(core::f32::consts::FRAC_PI_2), 1024);
        assert_eq!(p.angle_units(-core::f32::consts::FRAC_PI_2), 4096 - 1024);
        // b = 2 / 0.0056 = 357.14 mm.
        assert!((p.wheel_base_mm - 357.142_86).abs() < 1e-2);
        // 100 mm/s of difference: 100 × 0.0056 / 2 = 0.28 rad/s.
        assert!((p.rot_vel_rad_s(0.0, 100.0) - 0.28).abs() < 1e-6);
    }

    #[test]
    fn config_limits_replace_nonzero_fields() {
        let l = ConfigLimits {
            trans_vel_max: 1500,
            trans_accel: 0,
            trans_decel: 400,
            ..ConfigLimits::default()
        };
        let p = P3DX.with_config(&l);
        assert_eq!(p.max_vel_mm_s, 1500);
        assert_eq!(p.max_accel_mm_s2, P3DX.max_accel_mm_s2);
        assert_eq!(p.max_decel_mm_s2, 400);
    }

    #[test]
    fn config_limits_carry_the_profile_and_read_back() {
        let l = P3DX.config_limits("robbie");
        assert_eq!(l.name, "robbie");
        assert_eq!((l.trans_vel_top, l.trans_vel_max), (2200, 2200));
        assert_eq!((l.rot_vel_top, l.rot_vel_max), (500, 500));
        assert_eq!(
            (l.trans_accel, l.trans_decel, l.trans_accel_top),
            (300, 300, 300)
        );
        // 2 · 300 / 357.14 = 1.68 rad/s² = 96.3 °/s².
        assert_eq!((l.rot_accel, l.rot_decel, l.rot_accel_top), (96, 96, 96));
        assert_eq!(l.sip_cycle_ms, 100);
        assert_eq!((l.front_sonar, l.rear_sonar), (1, 1));
        assert_eq!(P3DX.with_config(&l), P3DX);
        // Out-of-range values are clamped, not wrapped.
        let odd = RobotProfile {
            max_vel_mm_s: 70_000,
            max_rot_vel_deg_s: -5,
            sip_period_ms: 1000,
            wheel_base_mm: 0.0,
            sonar_count: 0,
            ..P3DX
        };
        let l = odd.config_limits("");
        assert_eq!((l.trans_vel_max, l.rot_vel_max), (u16::MAX, 0));
        assert_eq!((l.sip_cycle_ms, l.rot_accel), (255, u16::MAX));
        assert_eq!((l.front_sonar, l.rear_sonar), (0, 0));
    }
}

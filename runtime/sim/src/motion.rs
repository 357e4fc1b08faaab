//! How a simulated robot's speeds follow its commands: the motion model
//! shared by the closed loop ([`crate::simulate`]) and the virtual robot
//! ([`crate::robot::VirtualRobot`]), so `fuzzyc sim` and `fuzzyc robot`
//! move the robot the same way.
//!
//! [`Motion`] names the model; [`Drive`] holds its state (the speeds now)
//! and its [`Limits`], and [`Drive::step`] moves the speeds one step of
//! `dt` towards a [`Setpoint`]. The pose is then integrated from
//! [`Drive::wheels`] with the model (6) ([`fuzzy_runtime::kinematics`]).

use fuzzy_runtime::kinematics::{Wheels, ramp};
use fuzzy_runtime::p2os::RobotProfile;

/// The motion model: how the commanded speeds are reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Motion {
    /// Each wheel ramps on its own towards its commanded speed, at the
    /// translational acceleration (speeding up) or deceleration (slowing
    /// down) of the profile, 300 mm/s² on a P3-DX, and is limited to the
    /// velocity limit; VEL2's wheel speeds are taken as they are. This
    /// is the model the paper's figures (`docs/paper.md`) were made with,
    /// and the library's default.
    #[default]
    Wheels,
    /// The MobileRobots simulator's model (P2OS.md, "How the MobileRobots
    /// simulator moves the robot"): VEL2's wheel speeds become a
    /// translational velocity v = (v_L + v_R)/2 and a rotational velocity
    /// ω = (v_R − v_L)/b rounded to whole °/s (VEL2 200/300 mm/s → 16 °/s,
    /// not 16.04); VEL and RVEL set them directly. The two are limited to
    /// the velocity limits the simulator's CONFIG reply lists (3000 mm/s,
    /// [`Motion::SIMULATOR_MAX_ROT_VEL_DEG_S`]) and ramped separately:
    /// translation at the translational acceleration and deceleration
    /// (300 mm/s²), rotation at [`Motion::SIMULATOR_ROT_ACCEL_DEG_S2`].
    /// The wheels are then v ∓ ω·b/2.
    Simulator,
}

impl Motion {
    /// The simulator's rotational acceleration and deceleration, °/s².
    pub const SIMULATOR_ROT_ACCEL_DEG_S2: f32 = 100.0;
    /// The simulator's rotational velocity limit (its CONFIG reply's rot
    /// vel max), °/s.
    pub const SIMULATOR_MAX_ROT_VEL_DEG_S: f32 = 150.0;
    /// The simulator's translational velocity limit (its CONFIG reply's
    /// trans vel max), mm/s.
    pub const SIMULATOR_MAX_VEL_MM_S: f32 = 3000.0;

    /// The model's name on the command line: `wheels` or `simulator`.
    pub const fn name(self) -> &'static str {
        match self {
            Motion::Wheels => "wheels",
            Motion::Simulator => "simulator",
        }
    }
}

impl core::fmt::Display for Motion {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

/// What the robot was told to reach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Setpoint {
    /// Wheel speeds, mm/s (VEL2).
    Wheels(Wheels),
    /// Translational mm/s and rotational °/s (VEL, RVEL).
    TransRot {
        /// Translational velocity, mm/s.
        vel_mm_s: f32,
        /// Rotational velocity, °/s, counter-clockwise positive.
        rot_deg_s: f32,
    },
}

impl Setpoint {
    /// Standing still.
    pub const STOP: Setpoint = Setpoint::Wheels(Wheels::new(0.0, 0.0));
}

/// The limits a [`Drive`] keeps to. Every value is positive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Acceleration, mm/s²: of each wheel ([`Motion::Wheels`]) or of the
    /// translation ([`Motion::Simulator`]).
    pub accel_mm_s2: f32,
    /// Deceleration, mm/s², likewise.
    pub decel_mm_s2: f32,
    /// Rotational acceleration, °/s² ([`Motion::Simulator`] only).
    pub rot_accel_deg_s2: f32,
    /// Rotational deceleration, °/s² ([`Motion::Simulator`] only).
    pub rot_decel_deg_s2: f32,
    /// Velocity limit, mm/s: of each wheel ([`Motion::Wheels`]) or of the
    /// translation ([`Motion::Simulator`]).
    pub max_vel_mm_s: f32,
    /// Rotational velocity limit, °/s ([`Motion::Simulator`] only).
    pub max_rot_vel_deg_s: f32,
}

impl Limits {
    /// The limits of `motion` on a robot with `profile`: its translational
    /// acceleration and deceleration, the velocity limit `max_vel_mm_s`,
    /// and for [`Motion::Simulator`] the simulator's rotational limits.
    /// For [`Motion::Wheels`] the rotational fields are the profile's
    /// rotational velocity limit and the rotational acceleration the
    /// wheels' ramp implies on the spot (2·a / b), which that model does
    /// not enforce separately.
    pub fn new(motion: Motion, profile: &RobotProfile, max_vel_mm_s: f32) -> Self {
        let (accel, decel) = (
            profile.max_accel_mm_s2 as f32,
            profile.max_decel_mm_s2 as f32,
        );
        let (rot_accel, rot_decel, rot_vel) = match motion {
            Motion::Wheels => {
                let on_spot = |a: f32| (2.0 * a / profile.wheel_base_mm).to_degrees();
                (
                    on_spot(accel),
                    on_spot(decel),
                    profile.max_rot_vel_deg_s as f32,
                )
            }
            Motion::Simulator => (
                Motion::SIMULATOR_ROT_ACCEL_DEG_S2,
                Motion::SIMULATOR_ROT_ACCEL_DEG_S2,
                Motion::SIMULATOR_MAX_ROT_VEL_DEG_S,
            ),
        };
        Self {
            accel_mm_s2: accel,
            decel_mm_s2: decel,
            rot_accel_deg_s2: rot_accel,
            rot_decel_deg_s2: rot_decel,
            max_vel_mm_s: max_vel_mm_s.abs(),
            max_rot_vel_deg_s: rot_vel,
        }
    }
}

/// The robot's speeds under a [`Motion`] model, stepped towards setpoints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    motion: Motion,
    /// The limits it keeps to (SETA, SETV and the like change them).
    pub limits: Limits,
    wheel_base_mm: f32,
    /// Translational mm/s and rotational °/s now ([`Motion::Simulator`]'s
    /// state; kept for [`Motion::Wheels`] too, from the wheels).
    vel_mm_s: f32,
    rot_deg_s: f32,
    wheels: Wheels,
}

impl Drive {
    /// A drive with wheel base `wheel_base_mm` moving at `wheels` (mm/s).
    pub fn new(motion: Motion, limits: Limits, wheel_base_mm: f32, wheels: Wheels) -> Self {
        let mut d = Self {
            motion,
            limits,
            wheel_base_mm,
            vel_mm_s: 0.0,
            rot_deg_s: 0.0,
            wheels,
        };
        d.set_wheels(wheels);
        d
    }

    /// The model.
    pub const fn motion(&self) -> Motion {
        self.motion
    }

    /// The wheels' speeds now, mm/s.
    pub const fn wheels(&self) -> Wheels {
        self.wheels
    }

    /// Translational velocity now, mm/s.
    pub const fn vel_mm_s(&self) -> f32 {
        self.vel_mm_s
    }

    /// Rotational velocity now, °/s.
    pub const fn rot_deg_s(&self) -> f32 {
        self.rot_deg_s
    }

    /// Stops at once, with no ramp (ESTOP, a dropped connection).
    pub fn halt(&mut self) {
        self.set_wheels(Wheels::default());
    }

    fn set_wheels(&mut self, w: Wheels) {
        self.wheels = w;
        self.vel_mm_s = w.linear();
        let rot = w.angular(self.wheel_base_mm).to_degrees();
        self.rot_deg_s = if rot.is_finite() { rot } else { 0.0 };
    }

    /// The speeds `setpoint` asks for under this model, within the
    /// velocity limits: for [`Motion::Wheels`] the wheel speeds, for
    /// [`Motion::Simulator`] the translational (mm/s) and rotational (whole
    /// °/s for VEL2) velocities, as a [`Setpoint::TransRot`].
    pub fn target(&self, setpoint: Setpoint) -> Setpoint {
        let l = &self.limits;
        let b = self.wheel_base_mm;
        match self.motion {
            Motion::Wheels => {
                let w = match setpoint {
                    Setpoint::Wheels(w) => w,
                    Setpoint::TransRot {
                        vel_mm_s,
                        rot_deg_s,
                    } => {
                        let half = rot_deg_s.to_radians() * b / 2.0;
                        Wheels::new(vel_mm_s - half, vel_mm_s + half)
                    }
                };
                let m = l.max_vel_mm_s;
                Setpoint::Wheels(Wheels::new(w.left.clamp(-m, m), w.right.clamp(-m, m)))
            }
            Motion::Simulator => {
                let (vel, rot) = match setpoint {
                    Setpoint::Wheels(w) => {
                        let rot = w.angular(b).to_degrees().round();
                        (w.linear(), if rot.is_finite() { rot } else { 0.0 })
                    }
                    Setpoint::TransRot {
                        vel_mm_s,
                        rot_deg_s,
                    } => (vel_mm_s, rot_deg_s),
                };
                let (m, r) = (l.max_vel_mm_s, l.max_rot_vel_deg_s);
                Setpoint::TransRot {
                    vel_mm_s: vel.clamp(-m, m),
                    rot_deg_s: rot.clamp(-r, r),
                }
            }
        }
    }

    /// The speeds `dt` s later, driven towards `setpoint` within the
    /// limits; returns the wheels' new speeds.
    pub fn step(&mut self, setpoint: Setpoint, dt: f32) -> Wheels {
        let l = self.limits;
        match self.target(setpoint) {
            Setpoint::Wheels(target) => {
                let w = self
                    .wheels
                    .ramp_toward(target, l.accel_mm_s2, l.decel_mm_s2, dt);
                self.set_wheels(w);
            }
            Setpoint::TransRot {
                vel_mm_s,
                rot_deg_s,
            } => {
                let v = ramp(self.vel_mm_s, vel_mm_s, l.accel_mm_s2, l.decel_mm_s2, dt);
                let rot = ramp(
                    self.rot_deg_s,
                    rot_deg_s,
                    l.rot_accel_deg_s2,
                    l.rot_decel_deg_s2,
                    dt,
                );
                let half = rot.to_radians() * self.wheel_base_mm / 2.0;
                self.vel_mm_s = v;
                self.rot_deg_s = rot;
                self.wheels = Wheels::new(v - half, v + half);
            }
        }
        self.wheels
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fuzzy_runtime::kinematics::{Pose, step_exact};
    use fuzzy_runtime::p2os::P3DX;

    /// 5 s of `setpoint` from rest at the origin facing +x, in 10 ms steps
    /// as the closed loop and the virtual robot take them.
    fn run(motion: Motion, setpoint: Setpoint) -> (Drive, Pose) {
        let b = P3DX.wheel_base_mm;
        let mut d = Drive::new(
            motion,
            Limits::new(motion, &P3DX, 3000.0),
            b,
            Wheels::default(),
        );
        let mut pose = Pose::from_p2os(0.0, 0.0, 0.0);
        for _ in 0..500 {
            let w = d.step(setpoint, 0.01);
            pose = step_exact(pose, w, b, 0.01);
        }
        (d, pose)
    }

    const VEL2_200_300: Setpoint = Setpoint::Wheels(Wheels::new(200.0, 300.0));

    #[test]
    fn vel2_becomes_whole_degrees_per_second() {
        let b = P3DX.wheel_base_mm;
        let d = Drive::new(
            Motion::Simulator,
            Limits::new(Motion::Simulator, &P3DX, 3000.0),
            b,
            Wheels::default(),
        );
        // (300 − 200) / 357.14 = 0.28 rad/s = 16.04 °/s → 16.
        assert_eq!(
            d.target(VEL2_200_300),
            Setpoint::TransRot {
                vel_mm_s: 250.0,
                rot_deg_s: 16.0
            }
        );
        // 16.6 °/s rounds up; backwards and clockwise keep their signs.
        let w = 16.6f32.to_radians() * b;
        assert_eq!(
            d.target(Setpoint::Wheels(Wheels::new(0.0, w))),
            Setpoint::TransRot {
                vel_mm_s: w / 2.0,
                rot_deg_s: 17.0
            }
        );
        assert_eq!(
            d.target(Setpoint::Wheels(Wheels::new(-300.0, -500.0))),
            Setpoint::TransRot {
                vel_mm_s: -400.0,
                rot_deg_s: -32.0
            }
        );
        // The velocity limits the simulator lists: 3000 mm/s, 150 °/s.
        assert_eq!(
            d.target(Setpoint::Wheels(Wheels::new(2540.0, -2560.0))),
            Setpoint::TransRot {
                vel_mm_s: -10.0,
                rot_deg_s: -150.0
            }
        );
        assert_eq!(
            d.target(Setpoint::TransRot {
                vel_mm_s: 5000.0,
                rot_deg_s: 200.0
            }),
            Setpoint::TransRot {
                vel_mm_s: 3000.0,
                rot_deg_s: 150.0
            }
        );
    }

    #[test]
    fn the_simulator_ramps_translation_and_rotation_separately() {
        // VEL2(200, 300) from rest: v → 250 mm/s at 300 mm/s² (0.83 s),
        // ω → 16 °/s at 100 °/s² (0.16 s).
        let b = P3DX.wheel_base_mm;
        let m = Motion::Simulator;
        let mut d = Drive::new(m, Limits::new(m, &P3DX, 3000.0), b, Wheels::default());
        for _ in 0..10 {
            d.step(VEL2_200_300, 0.01);
        }
        // After 0.1 s: v = 30 mm/s, ω = 10 °/s.
        assert!((d.vel_mm_s() - 30.0).abs() < 1e-3, "{}", d.vel_mm_s());
        assert!((d.rot_deg_s() - 10.0).abs() < 1e-4, "{}", d.rot_deg_s());
        for _ in 0..90 {
            d.step(VEL2_200_300, 0.01);
        }
        // After 1 s: both reached; the wheels are 250 ∓ 16°/s · b/2.
        let half = 16f32.to_radians() * b / 2.0;
        assert_eq!((d.vel_mm_s(), d.rot_deg_s()), (250.0, 16.0));
        assert!((d.wheels().left - (250.0 - half)).abs() < 1e-3);
        assert!((d.wheels().right - (250.0 + half)).abs() < 1e-3);
        // The wheels model reaches the commanded wheels themselves.
        let w = Motion::Wheels;
        let mut d = Drive::new(w, Limits::new(w, &P3DX, 3000.0), b, Wheels::default());
        for _ in 0..100 {
            d.step(VEL2_200_300, 0.01);
        }
        assert_eq!(d.wheels(), Wheels::new(200.0, 300.0));
    }

    #[test]
    fn five_seconds_of_vel2_200_300_by_hand() {
        // Simulator: θ = 16 °/s · 5 s − ½ · 16 °/s · 0.16 s = 78.72° in
        // continuous time; the 10 ms steps (speed ramped, then the pose
        // moved) add ½ · 1 °/s · 0.16 s = 0.08°: 78.80°.
        let (d, sim) = run(Motion::Simulator, VEL2_200_300);
        let sim_deg = sim.theta().to_degrees();
        assert!((sim_deg - 78.80).abs() < 0.01, "{sim_deg}");
        assert_eq!((d.vel_mm_s(), d.rot_deg_s()), (250.0, 16.0));
        // Position, in continuous time: until both ramps are done (t = 5/6
        // s) v = 300t and θ = 50t² (t < 0.16 s), then 1.28° + 16°(t − 0.16):
        // the robot is at (103.1, 13.8) mm, θ = 12.05°, and then drives an
        // arc of radius R = 250 mm/s / 16 °/s = 895.25 mm to θ = 78.72°:
        // x = 103.1 + R (sin 78.72° − sin 12.05°) = 794.1,
        // y = 13.8 − R (cos 78.72° − cos 12.05°) = 714.2. The steps' extra
        // 0.08° moves the end by about R · 0.0014 = 1.3 mm.
        assert!(
            (sim.x - 794.1).abs() < 3.0 && (sim.y - 714.2).abs() < 3.0,
            "{sim:?}"
        );
        // Wheels: the left wheel reaches 200 at 2/3 s, the right 300 at 1 s;
        // v_R − v_L grows from 0 to 100 mm/s over [2/3, 1] s, then stays.
        // θ = (½ · 100 · 1/3 + 100 · 4) mm / 357.14 mm = 1.1667 rad =
        // 66.85°; the 10 ms steps (the right wheel half a step ahead while
        // the difference grows) add ½ · 3 mm/s · 1/3 s / 357.14 mm = 0.08°.
        let (_, wheels) = run(Motion::Wheels, VEL2_200_300);
        let wheels_deg = wheels.theta().to_degrees();
        assert!((wheels_deg - 66.93).abs() < 0.01, "{wheels_deg}");
        // The difference: 78.72° − 66.85° = 11.87° (11° whole).
        let diff = sim_deg - wheels_deg;
        assert!((diff - 11.87).abs() < 0.02, "{diff}");
        // Its position, integrating the same speeds in continuous time:
        // (920.9, 542.0) mm, 214 mm from the simulator's.
        assert!(
            (wheels.x - 920.9).abs() < 3.0 && (wheels.y - 542.0).abs() < 3.0,
            "{wheels:?}"
        );
        let apart = (sim.x - wheels.x).hypot(sim.y - wheels.y);
        assert!((apart - 214.0).abs() < 4.0, "{apart}");
    }

    #[test]
    fn limits_follow_the_profile_and_halt_stops_at_once() {
        let l = Limits::new(Motion::Simulator, &P3DX, -2200.0);
        assert_eq!(
            (l.accel_mm_s2, l.decel_mm_s2, l.max_vel_mm_s),
            (300.0, 300.0, 2200.0)
        );
        assert_eq!((l.rot_accel_deg_s2, l.max_rot_vel_deg_s), (100.0, 150.0));
        let w = Limits::new(Motion::Wheels, &P3DX, 3000.0);
        assert!((w.rot_accel_deg_s2 - 96.26).abs() < 0.01);
        let mut d = Drive::new(
            Motion::Simulator,
            l,
            P3DX.wheel_base_mm,
            Wheels::new(100.0, 300.0),
        );
        assert!((d.rot_deg_s() - 32.08).abs() < 0.01);
        d.halt();
        assert_eq!(
            (d.wheels(), d.vel_mm_s(), d.rot_deg_s()),
            (Wheels::default(), 0.0, 0.0)
        );
        // A wheel base of 0 makes no NaN.
        let mut z = Drive::new(Motion::Simulator, l, 0.0, Wheels::new(0.0, 100.0));
        assert_eq!(z.rot_deg_s(), 0.0);
        let w = z.step(VEL2_200_300, 0.01);
        assert!(w.left.is_finite() && w.right.is_finite());
    }
}

//! The closed loop of the paper's Section 6: the runtime's control loop
//! ([`ControlLoop`], entered at the pose) on a simulated P3-DX whose motion
//! is the model (6).
//!
//! Every control period (100 ms, as SIPs arrive) the follower takes the
//! pose (optionally with seeded sensor noise), computes e (7)/(9)/(15),
//! e′ (8), the controller's wheel speeds and the VEL2 packet; the wheels
//! are then driven at what VEL2 carries (multiples of 20 mm/s), reaching
//! it within the acceleration limits of the [`Motion`] model chosen (the
//! one [`Drive`] the virtual robot also uses), and the pose is integrated
//! with exact arcs of (6) every substep (10 ms).

use std::collections::VecDeque;

use crate::motion::{Drive, Limits, Motion, Setpoint};
use crate::rng::Rng;
use crate::spec::OwnedPathSpec;
use fuzzy_runtime::Controller;
use fuzzy_runtime::control::{
    ControlLoop, PAPER_SIGNALS, PathFollower, Signal, StepClock, VEL2_BUFFER,
};
use fuzzy_runtime::kinematics::{Pose, Wheels, step_exact};
use fuzzy_runtime::p2os::{P3DX, RobotProfile};
use fuzzy_runtime::path::PathTracker;

/// Seeded Gaussian noise on the pose the controller sees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorNoise {
    /// Seed of the generator.
    pub seed: u64,
    /// Standard deviation of x and y, mm.
    pub position_mm: f32,
    /// Standard deviation of the heading, rad.
    pub heading_rad: f32,
}

/// How to run the closed loop.
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    /// Start pose (paper convention).
    pub start: Pose,
    /// Wheel speeds at the start, mm/s (the paper's runs start moving).
    pub start_wheels: Wheels,
    /// Length of the run, s.
    pub seconds: f32,
    /// Control period (the SIP period), ms.
    pub period_ms: u32,
    /// Integration substep of (6), ms.
    pub substep_ms: u32,
    /// The robot: wheel base, VEL2 divisor, speed and acceleration limits.
    pub profile: RobotProfile,
    /// Sensor noise, if any.
    pub noise: Option<SensorNoise>,
    /// e′ low-pass time constant, s (0: the plain difference quotient (8)).
    pub rate_tau_s: f32,
    /// How the wheels follow VEL2 ([`Motion::Wheels`] by default, the
    /// model of the paper's figures). The velocity limit is the profile's
    /// for [`Motion::Wheels`] and the simulator's 3000 mm/s for
    /// [`Motion::Simulator`].
    pub motion: Motion,
    /// How long after the pose it was computed from a command takes
    /// effect, ms (0: at once). A robot reports its pose in a SIP and acts
    /// on a command at its own next cycle: the loop sees the world late.
    pub latency_ms: u32,
    /// The fraction of each wheel's speed lost to slip, `[left, right]`,
    /// each in 0..1 (0: none). The robot moves on the wheels' speeds times
    /// `1 − slip`; the controller sees where it went (the closed loop's
    /// pose is the true one, as from a position fix), so a slipping wheel
    /// is a steady disturbance the controller must correct, the harder the
    /// more the two wheels differ.
    pub slip: [f32; 2],
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            start: Pose::default(),
            start_wheels: Wheels::default(),
            seconds: 60.0,
            period_ms: 100,
            substep_ms: 10,
            // Odometry in mm: the simulator has no position units.
            profile: P3DX.with_dist_conv(1.0),
            noise: None,
            rate_tau_s: 0.0,
            motion: Motion::Wheels,
            latency_ms: 0,
            slip: [0.0, 0.0],
        }
    }
}

/// One control step of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub t_s: f32,
    /// The true pose at this step (paper convention).
    pub pose: Pose,
    /// e, mm: the true pose's error to the path. With sensor noise the
    /// controller saw another (the noisy pose's); a run is judged by where
    /// the robot was.
    pub e_mm: f32,
    /// e′, mm/s, as the controller saw it.
    pub de_mm_s: f32,
    /// The controller's output `[v_L, v_R]`, mm/s.
    pub raw: [i32; 2],
    /// What VEL2 commanded, mm/s (quantised).
    pub cmd: [i32; 2],
    /// The wheels' actual speeds at this step, mm/s.
    pub wheels: Wheels,
    /// Polyline segment.
    pub segment: usize,
    /// The end of an open path was passed.
    pub finished: bool,
}

impl Sample {
    /// Whether the pose, e and e′ are all finite.
    pub fn is_finite(&self) -> bool {
        [
            self.pose.x,
            self.pose.y,
            self.pose.phi,
            self.e_mm,
            self.de_mm_s,
        ]
        .iter()
        .all(|v| v.is_finite())
    }

    /// The CSV header matching [`Sample::csv_row`].
    pub const CSV_HEADER: &'static str =
        "t_s,x_mm,y_mm,theta_deg,e_mm,de_mm_s,raw_l,raw_r,cmd_l,cmd_r,v_l,v_r,segment,finished";

    /// One CSV row (θ from the x-axis, degrees, as P2OS reports it).
    pub fn csv_row(&self) -> String {
        format!(
            "{:.2},{:.1},{:.1},{:.2},{:.1},{:.1},{},{},{},{},{:.1},{:.1},{},{}",
            self.t_s,
            self.pose.x,
            self.pose.y,
            self.pose.theta().to_degrees(),
            self.e_mm,
            self.de_mm_s,
            self.raw[0],
            self.raw[1],
            self.cmd[0],
            self.cmd[1],
            self.wheels.left,
            self.wheels.right,
            self.segment,
            u8::from(self.finished)
        )
    }
}

/// A finished run.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// The path followed.
    pub path: OwnedPathSpec,
    /// One sample per control period.
    pub samples: Vec<Sample>,
    /// The control period, s.
    pub period_s: f32,
}

impl Trace {
    /// The whole log as CSV.
    pub fn csv(&self) -> String {
        let mut s = String::with_capacity(self.samples.len() * 80);
        s.push_str(Sample::CSV_HEADER);
        s.push('\n');
        for x in &self.samples {
            s.push_str(&x.csv_row());
            s.push('\n');
        }
        s
    }

    /// The trajectory, mm.
    pub fn points(&self) -> Vec<(f32, f32)> {
        self.samples.iter().map(|s| (s.pose.x, s.pose.y)).collect()
    }

    /// The first sample whose pose, e or e′ is not finite (a path or pose
    /// beyond `f32`'s range), if any: metrics of such a run mean nothing.
    pub fn first_non_finite(&self) -> Option<&Sample> {
        self.samples.iter().find(|s| !s.is_finite())
    }

    /// The largest distance between this trajectory and `other`'s at the
    /// same control steps, mm (over the steps both have).
    pub fn max_distance(&self, other: &Trace) -> f32 {
        self.samples
            .iter()
            .zip(&other.samples)
            .map(|(a, b)| (a.pose.x - b.pose.x).hypot(a.pose.y - b.pose.y))
            .fold(0.0, f32::max)
    }
}

/// Runs the closed loop of `controller` on `path`.
///
/// The run ends after `opts.seconds`, one control period after the end
/// of an open path is passed (the follower commands 0 there), or at the
/// first step whose pose or error is not finite (see
/// [`Trace::first_non_finite`]; the follower commands 0 there too).
pub fn simulate<C: Controller<2, 2>>(
    controller: C,
    path: &OwnedPathSpec,
    opts: &SimOptions,
) -> Trace {
    simulate_with(controller, PAPER_SIGNALS, path, opts)
}

/// [`simulate`] for a controller whose inputs are `signals`, in that
/// order (a generated module's `SIGNALS`; [`PathFollower::with_signals`]).
pub fn simulate_with<C: Controller<N, 2>, const N: usize>(
    controller: C,
    signals: [Signal; N],
    path: &OwnedPathSpec,
    opts: &SimOptions,
) -> Trace {
    let profile = opts.profile;
    let mut follower = PathFollower::with_signals(controller, signals, path.as_slice(), profile);
    if opts.rate_tau_s > 0.0 {
        follower = follower.with_rate_filter(opts.rate_tau_s);
    }
    let period = opts.period_ms.max(1);
    // The runtime's one control loop, entered at the pose (the simulator
    // knows the true pose; it has no SIP bytes to decode).
    let mut control = ControlLoop::new(follower, StepClock::Period(period));
    let mut rng = opts.noise.map(|n| Rng::new(n.seed));
    let sub = opts.substep_ms.clamp(1, period);
    let steps = (opts.seconds.max(0.0) * 1000.0 / period as f32).round() as u64;
    let b = profile.wheel_base_mm;
    let max_vel = match opts.motion {
        Motion::Wheels => profile.max_vel_mm_s as f32,
        Motion::Simulator => Motion::SIMULATOR_MAX_VEL_MM_S,
    };
    let limits = Limits::new(opts.motion, &profile, max_vel);
    let kept = opts.slip.map(|s| 1.0 - s.clamp(0.0, 1.0));
    let mut drive = Drive::new(opts.motion, limits, b, opts.start_wheels);
    let mut pose = opts.start;
    let mut samples = Vec::with_capacity(steps as usize + 1);
    let mut buf = [0u8; VEL2_BUFFER];
    // Commands not yet in effect, by the time they take effect; the one in
    // effect (the wheels' speeds at the start until the first is due).
    let mut pending: VecDeque<(u64, Setpoint)> = VecDeque::new();
    let mut target = Setpoint::Wheels(opts.start_wheels);
    // The true pose's error, for runs where the controller sees another:
    // a tracker of its own, moved along the path by the true pose.
    let mut truth = opts.noise.map(|_| PathTracker::new(path.as_slice()));
    for k in 0..=steps {
        let seen = match (opts.noise, rng.as_mut()) {
            (Some(n), Some(r)) => Pose {
                x: pose.x + r.normal() * n.position_mm,
                y: pose.y + r.normal() * n.position_mm,
                phi: pose.phi + r.normal() * n.heading_rad,
            },
            _ => pose,
        };
        // The buffer always holds a VEL2 packet (9 bytes).
        let Ok(step) = control.step_pose(seen, period, &mut buf) else {
            break;
        };
        let (l, r) = step.vel2.to_mm_s(profile.vel2_divisor);
        samples.push(Sample {
            t_s: (k * u64::from(period)) as f32 / 1000.0,
            pose,
            e_mm: truth
                .as_mut()
                .map_or(step.error.e_mm, |t| t.error(pose.point()).e_mm),
            de_mm_s: step.error_rate_mm_s,
            raw: step.raw_wheels,
            cmd: [l, r],
            wheels: drive.wheels(),
            segment: step.error.segment,
            finished: step.error.finished,
        });
        let finite = samples.last().is_some_and(Sample::is_finite);
        if step.error.finished || k == steps || !finite {
            break;
        }
        let now_ms = k * u64::from(period);
        pending.push_back((
            now_ms + u64::from(opts.latency_ms),
            Setpoint::Wheels(Wheels::new(l as f32, r as f32)),
        ));
        let mut t_ms = now_ms;
        let end_ms = now_ms + u64::from(period);
        while t_ms < end_ms {
            // The latest command due by now; a substep ends where the next
            // one falls due.
            while let Some(&(due, next)) = pending.front() {
                if due > t_ms {
                    break;
                }
                target = next;
                pending.pop_front();
            }
            let due = pending.front().map_or(end_ms, |&(due, _)| due.min(end_ms));
            let dt_ms = u64::from(sub).min(due - t_ms).max(1);
            t_ms += dt_ms;
            let dt = dt_ms as f32 / 1000.0;
            let wheels = drive.step(target, dt);
            let moved = Wheels::new(wheels.left * kept[0], wheels.right * kept[1]);
            pose = step_exact(pose, moved, b, dt);
        }
    }
    Trace {
        path: path.clone(),
        samples,
        period_s: period as f32 / 1000.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fuzzy_runtime::path::PathSpec;

    /// Always the same wheel speeds.
    struct Constant([i32; 2]);

    impl Controller<2, 2> for Constant {
        fn eval(&mut self, _: [i32; 2]) -> [i32; 2] {
            self.0
        }
    }

    #[test]
    fn ramp_by_hand() {
        use fuzzy_runtime::kinematics::ramp;
        // 300 mm/s² over 10 ms: at most 3 mm/s per substep.
        assert_eq!(ramp(0.0, 200.0, 300.0, 300.0, 0.01), 3.0);
        assert_eq!(ramp(199.0, 200.0, 300.0, 300.0, 0.01), 200.0);
        assert_eq!(ramp(100.0, -100.0, 300.0, 600.0, 0.01), 94.0);
    }

    #[test]
    fn constant_wheels_drive_a_circle_of_the_predicted_radius() {
        // v_L = 100, v_R = 300 (multiples of 20, so VEL2 keeps them):
        // v = 200, ω = 200 / 357.14 = 0.56 rad/s, radius v/ω = 357.14 mm.
        let path: OwnedPathSpec = PathSpec::Circle {
            center: (0.0, 0.0),
            radius: 1000.0,
        };
        let opts = SimOptions {
            start_wheels: Wheels::new(100.0, 300.0),
            seconds: 30.0,
            ..SimOptions::default()
        };
        let t = simulate(Constant([100, 300]), &path, &opts);
        assert_eq!(t.samples.len(), 301);
        // Starting at the origin facing +y and turning left, the centre is
        // (−357.14, 0): every point lies on that circle.
        for s in &t.samples {
            let d = (s.pose.x + 357.14).hypot(s.pose.y);
            assert!((d - 357.14).abs() < 0.5, "{s:?}");
        }
        assert_eq!(t.samples[5].cmd, [100, 300]);
    }

    #[test]
    fn with_noise_a_run_is_judged_by_the_true_pose() {
        let path: OwnedPathSpec = PathSpec::Circle {
            center: (0.0, 0.0),
            radius: 1000.0,
        };
        let opts = SimOptions {
            start: Pose::from_p2os(1200.0, 0.0, core::f32::consts::FRAC_PI_2),
            start_wheels: Wheels::new(200.0, 200.0),
            seconds: 5.0,
            noise: Some(SensorNoise {
                seed: 3,
                position_mm: 50.0,
                heading_rad: 0.0,
            }),
            ..SimOptions::default()
        };
        let t = simulate(Constant([200, 200]), &path, &opts);
        for s in &t.samples {
            let truth = s.pose.x.hypot(s.pose.y) - 1000.0;
            assert!((s.e_mm - truth).abs() < 1e-3, "{s:?}");
        }
    }

    #[test]
    fn slip_moves_the_robot_on_what_the_wheels_keep() {
        // Straight ahead at 200 mm/s with the right wheel slipping 10 %:
        // the robot moves on (200, 180), v = 190, ω = −20 / 357.14 rad/s, a
        // circle of radius 190 / 0.056 = 3392.8 mm turning right.
        let path: OwnedPathSpec = PathSpec::Circle {
            center: (0.0, 0.0),
            radius: 1000.0,
        };
        let opts = SimOptions {
            start_wheels: Wheels::new(200.0, 200.0),
            seconds: 20.0,
            slip: [0.0, 0.1],
            ..SimOptions::default()
        };
        let t = simulate(Constant([200, 200]), &path, &opts);
        let r = 190.0 * 357.14 / 20.0;
        for s in &t.samples {
            let d = (s.pose.x - r).hypot(s.pose.y);
            assert!((d - r).abs() < 1.0, "{s:?}");
        }
        // The wheels themselves still turn as commanded.
        assert_eq!(t.samples[100].wheels, Wheels::new(200.0, 200.0));
        // Without slip, the same run goes straight.
        let straight = simulate(
            Constant([200, 200]),
            &path,
            &SimOptions {
                slip: [0.0, 0.0],
                ..opts
            },
        );
        assert!(straight.samples.iter().all(|s| s.pose.x.abs() < 1e-3));
    }

    #[test]
    fn commands_are_quantised_and_acceleration_is_limited() {
        let path: OwnedPathSpec = PathSpec::Circle {
            center: (0.0, 0.0),
            radius: 1000.0,
        };
        let t = simulate(Constant([209, 231]), &path, &SimOptions::default());
        // 209 → 10.45 counts → 10 → 200; 231 → 11.55 → 12 → 240.
        assert_eq!(t.samples[0].cmd, [200, 240]);
        // From rest at 300 mm/s²: after 0.5 s the left wheel is at 150.
        assert!((t.samples[5].wheels.left - 150.0).abs() < 1e-3);
        assert!((t.samples[20].wheels.right - 240.0).abs() < 1e-3);
        let csv = t.csv();
        assert!(csv.starts_with(Sample::CSV_HEADER));
        assert_eq!(csv.lines().count(), t.samples.len() + 1);
    }

    #[test]
    fn the_motion_model_is_the_one_asked_for() {
        // 5 s of VEL2(200, 300) from rest facing +y (θ = 90°): the heading
        // turns 78.80° on the simulator's model, 66.93° on the wheels'
        // (motion.rs works both out by hand).
        let path: OwnedPathSpec = PathSpec::Circle {
            center: (0.0, 0.0),
            radius: 1000.0,
        };
        let turned = |motion| {
            let opts = SimOptions {
                seconds: 5.0,
                motion,
                ..SimOptions::default()
            };
            let t = simulate(Constant([200, 300]), &path, &opts);
            let last = t.samples.last().unwrap();
            assert_eq!(last.t_s, 5.0);
            last.pose.theta().to_degrees() - 90.0
        };
        let sim = turned(Motion::Simulator);
        let wheels = turned(Motion::Wheels);
        assert!((sim - 78.80).abs() < 0.01, "{sim}");
        assert!((wheels - 66.93).abs() < 0.01, "{wheels}");
    }

    #[test]
    fn a_latency_delays_every_command_by_as_long() {
        // From rest, VEL2(200, 200): at once the wheels reach 150 mm/s after
        // 0.5 s; 250 ms late, the robot stands still until 0.25 s and is at
        // 75 mm/s at 0.5 s. A latency that is not a whole period splits the
        // substeps where the command falls due.
        let path: OwnedPathSpec = PathSpec::Circle {
            center: (0.0, 0.0),
            radius: 1000.0,
        };
        let run = |latency_ms| {
            let opts = SimOptions {
                seconds: 2.0,
                latency_ms,
                ..SimOptions::default()
            };
            simulate(Constant([200, 200]), &path, &opts)
        };
        let (now, late) = (run(0), run(250));
        assert!((now.samples[5].wheels.left - 150.0).abs() < 1e-3);
        assert!((late.samples[5].wheels.left - 75.0).abs() < 1e-3);
        assert_eq!(late.samples[2].pose, SimOptions::default().start);
        assert_ne!(late.samples[3].pose, SimOptions::default().start);
        // Once both run at 200 mm/s, the late robot is 250 ms × 200 mm/s
        // = 50 mm behind.
        let (a, b) = (now.samples[20].pose, late.samples[20].pose);
        assert!(((a.y - b.y) - 50.0).abs() < 0.5, "{a:?} {b:?}");
    }

    #[test]
    fn an_open_path_ends_the_run() {
        let path: OwnedPathSpec = PathSpec::Polyline {
            points: vec![(0.0, 0.0), (0.0, 1000.0)],
            closed: false,
        };
        // Facing +y at 200 mm/s: the end (1 m) is passed after about 5 s.
        let opts = SimOptions {
            start_wheels: Wheels::new(200.0, 200.0),
            ..SimOptions::default()
        };
        let t = simulate(Constant([200, 200]), &path, &opts);
        let last = t.samples.last().unwrap();
        assert!(last.finished && last.cmd == [0, 0]);
        assert!((last.t_s - 5.1).abs() < 0.15, "{}", last.t_s);
    }

    #[test]
    fn a_non_finite_error_ends_the_run_at_once() {
        // A path beyond f32's range (spec.rs refuses one; this is built by
        // hand): before, the run went on for all its steps with e = inf.
        let path: OwnedPathSpec = PathSpec::Circle {
            center: (3.0e38, 0.0),
            radius: 1000.0,
        };
        let opts = SimOptions {
            start: Pose::from_p2os(-3.0e38, 0.0, 0.0),
            seconds: 30.0,
            ..SimOptions::default()
        };
        let t = simulate(Constant([200, 300]), &path, &opts);
        assert_eq!(t.samples.len(), 1);
        let bad = t.first_non_finite().expect("e is infinite");
        assert!(bad.e_mm.is_infinite() && bad.cmd == [0, 0], "{bad:?}");
        let fine = simulate(
            Constant([200, 300]),
            &PathSpec::Circle {
                center: (0.0, 0.0),
                radius: 1000.0,
            },
            &SimOptions::default(),
        );
        assert!(fine.first_non_finite().is_none());
    }

    #[test]
    fn noise_is_seeded() {
        let path: OwnedPathSpec = PathSpec::Circle {
            center: (0.0, 0.0),
            radius: 1000.0,
        };
        let noisy = |seed| SimOptions {
            noise: Some(SensorNoise {
                seed,
                position_mm: 10.0,
                heading_rad: 0.01,
            }),
            seconds: 2.0,
            ..SimOptions::default()
        };
        let a = simulate(Constant([200, 200]), &path, &noisy(7));
        let b = simulate(Constant([200, 200]), &path, &noisy(7));
        let c = simulate(Constant([200, 200]), &path, &noisy(8));
        assert_eq!(a, b);
        // Another seed, other noise: the controller's e′ differs (the true
        // e does not: the wheels are the same).
        assert_ne!(a.samples[3].de_mm_s, c.samples[3].de_mm_s);
        assert_eq!(a.samples[3].e_mm, c.samples[3].e_mm);
    }
}

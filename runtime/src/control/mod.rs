//! One path-following step, the same for firmware, simulator and host:
//! SIP (or pose) → e (mm) → e′ (mm/s) → controller → clamped wheel speeds
//! → VEL2 bytes.

mod stream;

pub use stream::{ControlLoop, Counters, Event, StepClock, VEL2_BUFFER};

use crate::controller::Controller;
use crate::kinematics::{Placement, Pose};
use crate::p2os::{Command, EncodeError, Odometry, RobotProfile, Sip, Vel2};
use crate::path::{ErrorRate, PathError, PathSpec, PathTracker, Point};

/// A signal of the path-following step that a controller may take as an
/// input. A `.fz` input names its signal with `from` (`input k: i16
/// mrad/m in … from curvature`); the generated module's `SIGNALS` lists
/// them in the inputs' order, for [`PathFollower::with_signals`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Signal {
    /// The path error e (1), mm: positive to the right of the path.
    Error,
    /// e′ (8), mm/s.
    ErrorRate,
    /// The path's signed curvature at the robot's projection, in mrad/m
    /// (1/km): positive where the path turns left (1000/R on a circle of
    /// R m travelled counter-clockwise). What a curve needs the wheels to do
    /// before any error appears.
    Curvature,
    /// The integral of e over time, mm·s, held within ±[`PathFollower::
    /// integral_limit`] (anti-windup), not accumulated while the robot is
    /// held, and reset whenever the path, the placement or the follower
    /// is (re)started.
    Integral,
}

impl Signal {
    /// The signals in the order of this enum.
    pub const ALL: [Signal; 4] = [
        Signal::Error,
        Signal::ErrorRate,
        Signal::Curvature,
        Signal::Integral,
    ];

    /// The name a `.fz` gives it after `from`.
    pub const fn name(self) -> &'static str {
        match self {
            Signal::Error => "e",
            Signal::ErrorRate => "de",
            Signal::Curvature => "curvature",
            Signal::Integral => "integral",
        }
    }

    /// The signal a `.fz` names, if any.
    pub fn from_name(name: &str) -> Option<Signal> {
        Signal::ALL.into_iter().find(|s| s.name() == name)
    }

    /// Its unit, as a `.fz` input should declare it.
    pub const fn unit(self) -> &'static str {
        match self {
            Signal::Error => "mm",
            Signal::ErrorRate => "mm/s",
            Signal::Curvature => "mrad/m",
            Signal::Integral => "mm*s",
        }
    }
}

/// The signals of the paper's controller: e and e′.
pub const PAPER_SIGNALS: [Signal; 2] = [Signal::Error, Signal::ErrorRate];

/// The most inputs a follower's controller takes: each signal once.
pub const MAX_INPUTS: usize = Signal::ALL.len();

/// The integral's bound when none is set, mm·s: 100 mm of error held for
/// 50 s.
pub const DEFAULT_INTEGRAL_LIMIT_MM_S: f32 = 5000.0;

/// What one step computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// The pose used (paper convention, φ from the y-axis), in the path's
    /// frame ([`PathFollower::place_at`]).
    pub pose: Pose,
    /// The path error.
    pub error: PathError,
    /// e′ (8), mm/s.
    pub error_rate_mm_s: f32,
    /// The integral of e, mm·s ([`Signal::Integral`]).
    pub integral_mm_s: f32,
    /// What the controller was given, rounded, in its inputs' order (the
    /// first [`Step::input_count`]; the rest 0): for the paper's controller
    /// `[e mm, e′ mm/s]`. Zero when the controller was not called (held,
    /// the path finished, e or e′ not finite). [`Step::given`] is the
    /// slice.
    pub inputs: [i32; MAX_INPUTS],
    /// How many inputs the controller takes.
    pub input_count: usize,
    /// The controller's raw output `[v_L, v_R]`, mm/s.
    pub raw_wheels: [i32; 2],
    /// The wheel speeds after the profile's limits, mm/s.
    pub wheels: [i32; 2],
    /// The VEL2 argument sent.
    pub vel2: Vel2,
    /// Bytes of the VEL2 packet written to the caller's buffer.
    pub len: usize,
}

impl Step {
    /// What the controller was given ([`Step::inputs`]).
    pub fn given(&self) -> &[i32] {
        &self.inputs[..self.input_count.min(MAX_INPUTS)]
    }

    /// The command sent, for callers that send through a [`crate::p2os::Link`].
    pub const fn command(&self) -> Command<'static> {
        Command::Vel2(self.vel2)
    }
}

/// Limits wheel speeds to the profile: each wheel to ±`max_vel_mm_s`, and
/// the difference so that |ω| = |v_R − v_L|/b stays within
/// `max_rot_vel_deg_s` (4) (the mean speed is kept, the difference scaled).
pub fn clamp_wheels(profile: &RobotProfile, left: i32, right: i32) -> [i32; 2] {
    let max = profile.max_vel_mm_s.max(0);
    let (mut l, mut r) = (left.clamp(-max, max) as f32, right.clamp(-max, max) as f32);
    let max_diff = profile.max_rot_vel_deg_s.max(0) as f32 * core::f32::consts::PI / 180.0
        * profile.wheel_base_mm;
    let diff = r - l;
    if libm::fabsf(diff) > max_diff {
        let mean = (l + r) / 2.0;
        let half = libm::copysignf(max_diff / 2.0, diff);
        l = mean - half;
        r = mean + half;
    }
    [libm::roundf(l) as i32, libm::roundf(r) as i32]
}

/// The path-following loop's state: controller, path, e′ estimator, the
/// integral of e, odometry. The controller takes `N` inputs, the
/// [`Signal`]s the follower was made with (e and e′ by
/// [`PathFollower::new`]).
#[derive(Debug, Clone)]
pub struct PathFollower<'a, C, const N: usize = 2> {
    controller: C,
    signals: [Signal; N],
    path: PathTracker<'a>,
    rate: ErrorRate,
    integral: f32,
    integral_limit: f32,
    odometry: Odometry,
    stopped: bool,
    speed_permille: u16,
    placement: Placement,
    last_pose: Option<Pose>,
    /// The last point measured (in the path's frame) and its segment.
    last_point: Option<(Point, usize)>,
}

/// The speed scale of a follower that was not given one: full speed, ‰.
pub const FULL_SPEED_PERMILLE: u16 = 1000;

impl<'a, C: Controller<2, 2>> PathFollower<'a, C, 2> {
    /// A follower of `path` for a robot with `profile` whose controller
    /// takes e and e′ ([`PAPER_SIGNALS`]), e′ unfiltered.
    pub fn new(controller: C, path: PathSpec<&'a [Point]>, profile: RobotProfile) -> Self {
        Self::with_signals(controller, PAPER_SIGNALS, path, profile)
    }
}

impl<'a, C: Controller<N, 2>, const N: usize> PathFollower<'a, C, N> {
    /// A follower of `path` for a robot with `profile` whose controller
    /// takes `signals` as its inputs, in that order (a generated module's
    /// `SIGNALS`), e′ unfiltered.
    pub fn with_signals(
        controller: C,
        signals: [Signal; N],
        path: PathSpec<&'a [Point]>,
        profile: RobotProfile,
    ) -> Self {
        Self {
            controller,
            signals,
            path: PathTracker::new(path),
            rate: ErrorRate::new(),
            integral: 0.0,
            integral_limit: DEFAULT_INTEGRAL_LIMIT_MM_S,
            odometry: Odometry::new(profile),
            stopped: false,
            speed_permille: FULL_SPEED_PERMILLE,
            placement: Placement::IDENTITY,
            last_pose: None,
            last_point: None,
        }
    }

    /// The same follower (controller, odometry, hold and speed scale) on
    /// another path, from its start, with e′'s history forgotten. It may
    /// borrow its points from elsewhere: the firmware's way to take a path
    /// an operator uploaded (see `operator::Station`).
    pub fn with_path<'b>(self, path: PathSpec<&'b [Point]>) -> PathFollower<'b, C, N> {
        let mut rate = self.rate;
        rate.reset();
        PathFollower {
            controller: self.controller,
            signals: self.signals,
            path: PathTracker::new(path),
            rate,
            integral: 0.0,
            integral_limit: self.integral_limit,
            odometry: self.odometry,
            stopped: self.stopped,
            speed_permille: self.speed_permille,
            placement: self.placement,
            last_pose: self.last_pose,
            last_point: None,
        }
    }

    /// Holds the robot (`true`): every step still measures e and e′ but
    /// commands VEL2(0, 0) without calling the controller, until released
    /// (`false`). The operator's STOP is applied by this, so it takes
    /// effect at the next step, within one control period.
    pub fn set_stopped(&mut self, stopped: bool) {
        self.stopped = stopped;
    }

    /// Whether the robot is held ([`PathFollower::set_stopped`]).
    pub const fn is_stopped(&self) -> bool {
        self.stopped
    }

    /// Scales both wheel speeds by `permille`/1000 (at most 1000: the
    /// operator may slow the robot, never drive it faster than its
    /// controller), after the profile's limits; the path's curvature is
    /// kept, since both wheels scale alike.
    pub fn set_speed_scale(&mut self, permille: u16) {
        self.speed_permille = permille.min(FULL_SPEED_PERMILLE);
    }

    /// Says where the robot is now in the path's frame (`at`), whatever its
    /// odometry reads: from the next step on, every pose is taken through
    /// the [`Placement`] that moves the last pose stepped from (odometry's
    /// origin, facing +x, before the first step) to `at`. The path is
    /// followed again from its start, with e′'s history forgotten. The
    /// operator's SET_START is applied by this.
    pub fn place_at(&mut self, at: Pose) {
        let now = self
            .last_pose
            .unwrap_or_else(|| Pose::from_p2os(0.0, 0.0, 0.0));
        self.placement = Placement::taking(now, at);
        self.path.reset();
        self.rate.reset();
        self.integral = 0.0;
        self.last_point = None;
    }

    /// The signals the controller takes, in its inputs' order.
    pub const fn signals(&self) -> &[Signal; N] {
        &self.signals
    }

    /// Bounds the integral of e to ±`limit_mm_s` mm·s (anti-windup; the
    /// default is [`DEFAULT_INTEGRAL_LIMIT_MM_S`]). A negative or NaN limit
    /// is taken as 0.
    pub fn with_integral_limit(mut self, limit_mm_s: f32) -> Self {
        self.integral_limit = if limit_mm_s > 0.0 { limit_mm_s } else { 0.0 };
        self.integral = self
            .integral
            .max(-self.integral_limit)
            .min(self.integral_limit);
        self
    }

    /// The integral's bound, mm·s ([`PathFollower::with_integral_limit`]).
    pub const fn integral_limit(&self) -> f32 {
        self.integral_limit
    }

    /// The placement in use ([`PathFollower::place_at`]).
    pub const fn placement(&self) -> Placement {
        self.placement
    }

    /// The speed scale, ‰ ([`PathFollower::set_speed_scale`]).
    pub const fn speed_scale(&self) -> u16 {
        self.speed_permille
    }

    /// The same, with e′ low-pass filtered with time constant `tau_s`.
    pub fn with_rate_filter(mut self, tau_s: f32) -> Self {
        self.rate = ErrorRate::with_low_pass(tau_s);
        self
    }

    /// The robot profile.
    pub fn profile(&self) -> &RobotProfile {
        self.odometry.profile()
    }

    /// The controller.
    pub fn controller(&self) -> &C {
        &self.controller
    }

    /// The controller, mutably.
    pub fn controller_mut(&mut self) -> &mut C {
        &mut self.controller
    }

    /// The path and its follower state.
    pub const fn path(&self) -> &PathTracker<'a> {
        &self.path
    }

    /// Back to the start of the path; odometry, e′ history and placement
    /// forgotten.
    pub fn reset(&mut self) {
        self.path.reset();
        self.rate.reset();
        self.integral = 0.0;
        self.odometry.reset();
        self.placement = Placement::IDENTITY;
        self.last_pose = None;
        self.last_point = None;
    }

    /// One step from a SIP received `dt_ms` after the previous one
    /// (normally the SIP period, 100 ms): odometry (unwrapped, in mm, θ
    /// converted to φ) then [`PathFollower::step_pose`].
    pub fn step_sip(
        &mut self,
        sip: &Sip<'_>,
        dt_ms: u32,
        out: &mut [u8],
    ) -> Result<Step, EncodeError> {
        let odo = self.odometry.update(sip);
        let pose = Pose::from_p2os(odo.x_mm, odo.y_mm, odo.theta);
        self.step_pose(pose, dt_ms, out)
    }

    /// One step from a pose (taken into the path's frame by the
    /// [`PathFollower::place_at`] placement, if any): e from the path, e′ (8) over `dt_ms`
    /// (on a polyline's next segment, from the last point's error to that
    /// segment), the
    /// controller, the profile's limits, the speed scale, and the VEL2
    /// packet into `out`. Past the end of an open path both wheels are
    /// commanded to 0, and so they are while held
    /// ([`PathFollower::set_stopped`]) and when e or e′ is not finite (a
    /// path or pose beyond `f32`'s range): the controller never sees such
    /// an error, and the caller can tell from [`Step::error`] and
    /// [`Step::error_rate_mm_s`].
    pub fn step_pose(
        &mut self,
        pose: Pose,
        dt_ms: u32,
        out: &mut [u8],
    ) -> Result<Step, EncodeError> {
        self.last_pose = Some(pose);
        let pose = self.placement.apply(pose);
        let point = pose.point();
        let error = self.path.error(point);
        // On a polyline's next segment, e′ is the change of the error to
        // that segment: the last point measured against it, not the jump
        // from the old segment's error to the new one's.
        if let Some((before, segment)) = self.last_point
            && segment != error.segment
            && let Some(e) = self.path.error_now(before)
        {
            self.rate.rebase(e);
        }
        self.last_point = Some((point, error.segment));
        let dt_s = dt_ms as f32 / 1000.0;
        let de = self.rate.update(error.e_mm, dt_s);
        let live = !(self.stopped || error.finished || !(error.e_mm.is_finite() && de.is_finite()));
        if live {
            // Rectangle rule, bounded: anti-windup. (`max`/`min`, not
            // `clamp`, which has a panic path.)
            let limit = self.integral_limit;
            self.integral = (self.integral + error.e_mm * dt_s).max(-limit).min(limit);
        }
        let mut inputs = [0; MAX_INPUTS];
        let raw = if live {
            let given: [i32; N] = self.signals.map(|s| {
                round_i32(match s {
                    Signal::Error => error.e_mm,
                    Signal::ErrorRate => de,
                    Signal::Curvature => error.curvature_per_m * 1000.0,
                    Signal::Integral => self.integral,
                })
            });
            inputs[..N.min(MAX_INPUTS)].copy_from_slice(&given[..N.min(MAX_INPUTS)]);
            self.controller.eval(given)
        } else {
            [0, 0]
        };
        let profile = *self.odometry.profile();
        let wheels = clamp_wheels(&profile, raw[0], raw[1]);
        let wheels = if self.speed_permille >= FULL_SPEED_PERMILLE {
            wheels
        } else {
            let k = i32::from(self.speed_permille);
            // Rounded to nearest, away from zero at a half.
            wheels.map(|w| (w * k + w.signum() * 500) / 1000)
        };
        let vel2 = Vel2::from_mm_s(wheels[0], wheels[1], profile.vel2_divisor);
        let len = Command::Vel2(vel2).encode(out)?;
        Ok(Step {
            pose,
            error,
            error_rate_mm_s: de,
            integral_mm_s: self.integral,
            inputs,
            input_count: N.min(MAX_INPUTS),
            raw_wheels: raw,
            wheels,
            vel2,
            len,
        })
    }
}

fn round_i32(v: f32) -> i32 {
    // Saturating float → int conversion; NaN becomes 0.
    libm::roundf(v) as i32
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::{Wheels, step_exact};
    use crate::p2os::{P3DX, Packet};

    /// v_L = base − k·e − kd·e′, v_R = base + k·e + kd·e′ (gains in 1/1000):
    /// right of the path (e > 0) it turns left. It records its inputs.
    struct Proportional {
        base: i32,
        k: i32,
        kd: i32,
        seen: [i32; 2],
        calls: u32,
    }

    impl Proportional {
        fn new(base: i32, k: i32, kd: i32) -> Self {
            Self {
                base,
                k,
                kd,
                seen: [0, 0],
                calls: 0,
            }
        }
    }

    impl Controller<2, 2> for Proportional {
        fn eval(&mut self, [e, de]: [i32; 2]) -> [i32; 2] {
            self.seen = [e, de];
            self.calls += 1;
            let u = (self.k * e + self.kd * de) / 1000;
            [self.base - u, self.base + u]
        }
    }

    /// Returns fixed outputs.
    struct Fixed([i32; 2]);

    impl Controller<2, 2> for Fixed {
        fn eval(&mut self, _: [i32; 2]) -> [i32; 2] {
            self.0
        }
    }

    const MM: RobotProfile = P3DX.with_dist_conv(1.0);

    fn sip_at(x: u16, y: u16, th: i16) -> Sip<'static> {
        Sip {
            x,
            y,
            th,
            ..Sip::default()
        }
    }

    #[test]
    fn sip_to_error_to_vel2_bytes() {
        let circle = PathSpec::Circle {
            center: (0.0, 0.0),
            radius: 1000.0,
        };
        let mut f = PathFollower::new(Proportional::new(200, 1000, 0), circle, MM);
        let mut out = [0u8; 16];
        // At (1200, 0): e = 1200 − 1000 = 200; first step, e′ = 0.
        let s = f.step_sip(&sip_at(1200, 0, 1024), 100, &mut out).unwrap();
        assert_eq!(s.given(), [200, 0]);
        // v_L = 200 − 200 = 0, v_R = 400 → counts 0 and 20.
        assert_eq!(s.wheels, [0, 400]);
        assert_eq!(s.vel2, Vel2 { left: 0, right: 20 });
        // VEL2 0x0014 → 20 3B 14 00: 0x203B + 0x1400 = 0x343B.
        assert_eq!(
            &out[..s.len],
            &[0xFA, 0xFB, 0x06, 0x20, 0x3B, 0x14, 0x00, 0x34, 0x3B]
        );
        assert_eq!(
            s.command(),
            Command::decode(Packet::parse(&out[..s.len]).unwrap()).unwrap()
        );
        // θ = 1024 units ≈ π/2 (facing +y) is φ ≈ 0.
        assert!(s.pose.phi.abs() < 1e-3);
        // 100 ms later at (1210, 0): e = 210, e′ = 10 mm / 0.1 s = 100 mm/s.
        let s = f.step_sip(&sip_at(1210, 0, 1024), 100, &mut out).unwrap();
        assert_eq!(s.given(), [210, 100]);
        assert_eq!(f.controller().seen, [210, 100]);
    }

    /// Records what it is given; drives straight.
    struct Recorder<const N: usize> {
        seen: [i32; N],
    }

    impl<const N: usize> Controller<N, 2> for Recorder<N> {
        fn eval(&mut self, inputs: [i32; N]) -> [i32; 2] {
            self.seen = inputs;
            [100, 100]
        }
    }

    #[test]
    fn e_rate_across_a_corner_is_measured_against_the_new_segment() {
        // The L (0, 0) → (1000, 0) → (1000, 1000). At (990, −20) e = +20
        // (right of +x travel); at (1010, −20) the follower is on segment 1
        // (+y travel, right is +x): e = +10. Against segment 1 the last
        // point was at −10, so e′ = (10 − (−10)) / 0.1 = +200 mm/s, not the
        // jump (10 − 20) / 0.1 = −100 from one segment's error to the next.
        let pts = [(0.0, 0.0), (1000.0, 0.0), (1000.0, 1000.0)];
        let path = PathSpec::Polyline {
            points: &pts[..],
            closed: false,
        };
        let mut f = PathFollower::new(Fixed([100, 100]), path, MM);
        let mut out = [0u8; 16];
        let at = |x, y| Pose::from_p2os(x, y, 0.0);
        f.step_pose(at(980.0, -20.0), 100, &mut out).unwrap();
        let s = f.step_pose(at(990.0, -20.0), 100, &mut out).unwrap();
        assert_eq!((s.error.segment, s.error.e_mm), (0, 20.0));
        let s = f.step_pose(at(1010.0, -20.0), 100, &mut out).unwrap();
        assert_eq!(s.error.segment, 1);
        assert!((s.error.e_mm - 10.0).abs() < 1e-3);
        assert!(
            (s.error_rate_mm_s - 200.0).abs() < 1e-2,
            "{}",
            s.error_rate_mm_s
        );
        // Then on as before: (1010, 0) is still 10 mm right, e′ = 0.
        let s = f.step_pose(at(1010.0, 0.0), 100, &mut out).unwrap();
        assert!(s.error_rate_mm_s.abs() < 1e-2, "{}", s.error_rate_mm_s);
    }

    #[test]
    fn a_follower_gives_the_signals_it_was_made_with_in_their_order() {
        let circle = PathSpec::Circle {
            center: (0.0, 0.0),
            radius: 1000.0,
        };
        let signals = [
            Signal::Integral,
            Signal::Curvature,
            Signal::Error,
            Signal::ErrorRate,
        ];
        let rec = Recorder { seen: [0; 4] };
        let mut f = PathFollower::with_signals(rec, signals, circle, MM).with_integral_limit(50.0);
        let mut out = [0u8; 16];
        // At (1200, 0): e = 200 for 0.1 s: ∫e = 20 mm·s; 1/R = 1/km.
        let s = f.step_sip(&sip_at(1200, 0, 1024), 100, &mut out).unwrap();
        assert_eq!(s.given(), [20, 1000, 200, 0]);
        assert_eq!(f.controller().seen, [20, 1000, 200, 0]);
        // e = 210 for 0.1 s more: 41 mm·s.
        let s = f.step_sip(&sip_at(1210, 0, 1024), 100, &mut out).unwrap();
        assert_eq!(s.given(), [41, 1000, 210, 100]);
        // Held: e and e′ still measured, the integral not accumulated.
        f.set_stopped(true);
        let s = f.step_sip(&sip_at(1210, 0, 1024), 100, &mut out).unwrap();
        assert_eq!((s.given(), s.integral_mm_s), (&[0, 0, 0, 0][..], 41.0));
        f.set_stopped(false);
        // Anti-windup: at most the limit, 50 mm·s.
        let s = f.step_sip(&sip_at(1210, 0, 1024), 100, &mut out).unwrap();
        assert_eq!(s.given()[0], 50);
        let s = f.step_sip(&sip_at(1210, 0, 1024), 100, &mut out).unwrap();
        assert_eq!(s.given()[0], 50);
        // Inside the circle, the error unwinds it at once.
        let s = f.step_sip(&sip_at(800, 0, 1024), 100, &mut out).unwrap();
        assert_eq!(s.given()[0], 30, "{s:?}");
        // A new path starts it again from 0; so does a placement.
        let mut f = f.with_path(circle);
        let s = f.step_sip(&sip_at(1100, 0, 1024), 100, &mut out).unwrap();
        assert_eq!(s.given()[0], 10);
        f.place_at(Pose::from_p2os(1100.0, 0.0, core::f32::consts::FRAC_PI_2));
        let s = f.step_sip(&sip_at(1100, 0, 1024), 100, &mut out).unwrap();
        assert_eq!(s.given()[0], 10);
        f.reset();
        assert_eq!(f.integral_limit(), 50.0);
        // The names a .fz uses.
        assert_eq!(Signal::from_name("curvature"), Some(Signal::Curvature));
        assert_eq!(Signal::from_name("kappa"), None);
        assert!(
            Signal::ALL
                .iter()
                .all(|s| Signal::from_name(s.name()) == Some(*s))
        );
    }

    #[test]
    fn a_non_finite_error_stops_the_wheels_and_skips_the_controller() {
        // Before: e = +inf saturated to i32::MAX, the controller ran on it
        // and the robot was driven on a meaningless error.
        let far = PathSpec::Circle {
            center: (3.0e38, 0.0),
            radius: 1000.0,
        };
        let mut f = PathFollower::new(Proportional::new(200, 1000, 0), far, MM);
        let mut out = [0u8; 16];
        let s = f
            .step_pose(Pose::from_p2os(-3.0e38, 0.0, 0.0), 100, &mut out)
            .unwrap();
        assert!(s.error.e_mm.is_infinite(), "{:?}", s.error);
        assert_eq!(
            (s.given(), s.raw_wheels, s.wheels),
            (&[0, 0][..], [0, 0], [0, 0])
        );
        assert_eq!(f.controller().calls, 0);
        // The next step: e′ = inf − inf is NaN; still stopped.
        let s = f
            .step_pose(Pose::from_p2os(-3.0e38, 0.0, 0.0), 100, &mut out)
            .unwrap();
        assert_eq!(s.wheels, [0, 0]);
        assert_eq!(f.controller().calls, 0);
    }

    #[test]
    fn dist_conv_and_unwrapping_feed_the_error() {
        // DistConvFactor 0.485: raw 2000 is 970 mm; a line along y = 0
        // travelled +x, the robot at y = 100 raw = 48.5 mm is left → e = −48.5.
        let pts = [(0.0, 0.0), (10_000.0, 0.0)];
        let line = PathSpec::Polyline {
            points: &pts[..],
            closed: false,
        };
        let mut f = PathFollower::new(Proportional::new(0, 0, 0), line, P3DX);
        let mut out = [0u8; 16];
        let s = f.step_sip(&sip_at(2000, 100, 0), 100, &mut out).unwrap();
        assert!((s.pose.x - 970.0).abs() < 1e-2);
        assert_eq!(s.inputs[0], -49, "−48.5 rounds away from zero");
        // YPOS wraps below zero: 0x7FFE is −2 raw = −0.97 mm, right → e ≈ +1.
        let s = f.step_sip(&sip_at(2000, 0x7FFE, 0), 100, &mut out).unwrap();
        assert!((s.pose.y + 0.97).abs() < 1e-3);
        assert_eq!(s.inputs[0], 1);
    }

    #[test]
    fn wheel_speeds_are_clamped_to_the_profile() {
        let circle = PathSpec::Circle {
            center: (0.0, 0.0),
            radius: 1000.0,
        };
        let mut out = [0u8; 16];
        // ±5000 → ±2200 per wheel; then |v_R − v_L| = 4400 exceeds
        // 500 °/s · π/180 · 357.14 mm = 3116.6 mm/s, so each side becomes
        // ∓1558.3 around the mean 0 → ∓1558 mm/s, counts ∓78 (77.9).
        let mut f = PathFollower::new(Fixed([5000, -5000]), circle, MM);
        let s = f.step_pose(Pose::default(), 100, &mut out).unwrap();
        assert_eq!(s.raw_wheels, [5000, -5000]);
        assert_eq!(s.wheels, [1558, -1558]);
        assert_eq!(
            s.vel2,
            Vel2 {
                left: 78,
                right: -78
            }
        );
        // Within the limits nothing changes.
        assert_eq!(clamp_wheels(&MM, 300, -250), [300, -250]);
        assert_eq!(clamp_wheels(&MM, 2500, 2400), [2200, 2200]);
    }

    #[test]
    fn the_end_of_an_open_path_stops_the_wheels() {
        let pts = [(0.0, 0.0), (1000.0, 0.0)];
        let line = PathSpec::Polyline {
            points: &pts[..],
            closed: false,
        };
        let mut f = PathFollower::new(Proportional::new(300, 1000, 0), line, MM);
        let mut out = [0u8; 16];
        let s = f
            .step_pose(Pose::from_p2os(500.0, 20.0, 0.0), 100, &mut out)
            .unwrap();
        assert!(!s.error.finished);
        assert_eq!(s.wheels, [320, 280], "e = −20: left of travel, turn right");
        let s = f
            .step_pose(Pose::from_p2os(1001.0, 0.0, 0.0), 100, &mut out)
            .unwrap();
        assert!(s.error.finished);
        assert_eq!((s.wheels, s.vel2), ([0, 0], Vel2::default()));
        assert_eq!(f.controller().calls, 1);
        f.reset();
        assert!(!f.path().clone().error((10.0, 0.0)).finished);
    }

    #[test]
    fn a_held_follower_commands_zero_and_resumes_where_it_is() {
        let circle = PathSpec::Circle {
            center: (0.0, 0.0),
            radius: 1000.0,
        };
        let mut f = PathFollower::new(Proportional::new(200, 1000, 0), circle, MM);
        let mut out = [0u8; 16];
        let at = |x| Pose::from_p2os(x, 0.0, 0.0);
        assert_eq!(
            f.step_pose(at(1100.0), 100, &mut out).unwrap().wheels,
            [100, 300]
        );
        f.set_stopped(true);
        assert!(f.is_stopped());
        let s = f.step_pose(at(1110.0), 100, &mut out).unwrap();
        // Still measured (e and e′), but VEL2(0, 0) and no controller call.
        assert_eq!((s.inputs[0], s.error.e_mm), (0, 110.0));
        assert_eq!((s.wheels, s.vel2), ([0, 0], Vel2::default()));
        assert_eq!(
            &out[..s.len],
            &[0xFA, 0xFB, 0x06, 0x20, 0x3B, 0x00, 0x00, 0x20, 0x3B]
        );
        assert_eq!(f.controller().calls, 1);
        f.set_stopped(false);
        // e′ kept its history while held: (120 − 110) / 0.1 s.
        let s = f.step_pose(at(1120.0), 100, &mut out).unwrap();
        assert_eq!(s.given(), [120, 100]);
    }

    #[test]
    fn place_at_puts_the_robot_on_the_path_where_the_operator_says() {
        // Odometry says (500, 0) facing +x after a step; the operator says
        // the robot is 1100 mm from the circle's centre, on its +y side,
        // facing −x (travelling counter-clockwise): e = +100 mm from then on.
        let circle = PathSpec::Circle {
            center: (0.0, 0.0),
            radius: 1000.0,
        };
        let mut f = PathFollower::new(Proportional::new(200, 1000, 0), circle, MM);
        let mut out = [0u8; 16];
        let odo = |x| Pose::from_p2os(x, 0.0, 0.0);
        let s = f.step_pose(odo(500.0), 100, &mut out).unwrap();
        assert_eq!(s.inputs[0], -500, "odometry's frame: 500 mm inside");
        f.place_at(Pose::from_p2os(0.0, 1100.0, core::f32::consts::PI));
        let s = f.step_pose(odo(500.0), 100, &mut out).unwrap();
        assert!(
            (s.pose.x).abs() < 1e-3 && (s.pose.y - 1100.0).abs() < 1e-3,
            "{:?}",
            s.pose
        );
        // e′'s history was forgotten: no jump from −500 to +100.
        assert_eq!(s.given(), [100, 0]);
        // Driving 100 mm along odometry's +x is driving along −x on the path.
        let s = f.step_pose(odo(600.0), 100, &mut out).unwrap();
        assert!((s.pose.x + 100.0).abs() < 1e-2, "{:?}", s.pose);
        f.reset();
        assert_eq!(f.placement(), Placement::IDENTITY);
    }

    #[test]
    fn the_speed_scale_slows_both_wheels_alike() {
        let circle = PathSpec::Circle {
            center: (0.0, 0.0),
            radius: 1000.0,
        };
        let mut f = PathFollower::new(Fixed([200, 301]), circle, MM);
        let mut out = [0u8; 16];
        f.set_speed_scale(500);
        let s = f.step_pose(Pose::default(), 100, &mut out).unwrap();
        // 150.5 rounds away from zero; VEL2 quantises to 20 mm/s counts.
        assert_eq!((s.raw_wheels, s.wheels), ([200, 301], [100, 151]));
        f.set_speed_scale(5000);
        assert_eq!(f.speed_scale(), FULL_SPEED_PERMILLE, "never faster");
        f.set_speed_scale(0);
        let s = f.step_pose(Pose::default(), 100, &mut out).unwrap();
        assert_eq!(s.wheels, [0, 0]);
    }

    #[test]
    fn with_path_keeps_the_follower_and_starts_the_new_path() {
        let pts = [(0.0, 0.0), (1000.0, 0.0)];
        let line = PathSpec::Polyline {
            points: &pts[..],
            closed: false,
        };
        let mut f = PathFollower::new(Proportional::new(300, 1000, 0), line, MM);
        f.set_stopped(true);
        f.set_speed_scale(700);
        // A path whose points live elsewhere, as an operator's upload does.
        let mut store = [(0.0, 0.0); 4];
        store[..2].copy_from_slice(&[(0.0, 100.0), (1000.0, 100.0)]);
        let f = f.with_path(PathSpec::Polyline {
            points: &store[..2],
            closed: false,
        });
        assert!(f.is_stopped());
        assert_eq!(f.speed_scale(), 700);
        assert_eq!(f.controller().calls, 0);
        assert_eq!(f.path().spec().points(), &store[..2]);
    }

    #[test]
    fn small_output_buffer_is_an_error() {
        let circle = PathSpec::Circle {
            center: (0.0, 0.0),
            radius: 1.0,
        };
        let mut f = PathFollower::new(Fixed([0, 0]), circle, MM);
        assert_eq!(
            f.step_pose(Pose::default(), 100, &mut [0u8; 4]),
            Err(EncodeError::BufferTooSmall { needed: 9 })
        );
    }

    #[test]
    fn closed_loop_converges_onto_a_circle() {
        // Start 300 mm outside a 1 m circle, heading along it
        // counter-clockwise; the model (6) moves the robot by what VEL2
        // commands (the counts' resolution of 20 mm/s included).
        let circle = PathSpec::Circle {
            center: (0.0, 0.0),
            radius: 1000.0,
        };
        let mut f = PathFollower::new(Proportional::new(200, 600, 1200), circle, MM);
        let mut pose = Pose {
            x: 1300.0,
            y: 0.0,
            phi: 0.0,
        };
        let mut out = [0u8; 16];
        let mut first = None;
        let mut last = 0.0f32;
        let (mut lo, mut hi) = (f32::MAX, f32::MIN);
        for i in 0..600 {
            let s = f.step_pose(pose, 100, &mut out).unwrap();
            first.get_or_insert(s.error.e_mm);
            last = s.error.e_mm;
            if i >= 500 {
                lo = lo.min(last);
                hi = hi.max(last);
            }
            let (l, r) = s.vel2.to_mm_s(MM.vel2_divisor);
            pose = step_exact(pose, Wheels::new(l as f32, r as f32), MM.wheel_base_mm, 0.1);
        }
        assert!((first.unwrap() - 300.0).abs() < 1e-3);
        // A proportional law needs a standing error to keep turning: the
        // circle asks ω = v/R = 0.2 rad/s, v_R − v_L = 0.2 · 357 = 71 mm/s,
        // so u = 35.7 = 0.6·e and e ≈ +60 mm, outside (positive) as the
        // sign convention says. It settles there and stays.
        assert!(last > 20.0 && last < 100.0, "{last} mm after 60 s");
        assert!(hi - lo < 30.0, "still moving: {lo}..{hi}");
    }
}

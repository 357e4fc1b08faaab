//! The robot side of P2OS, sans-IO: [`VirtualRobot::feed`] takes the
//! client's bytes, [`VirtualRobot::tick`] advances time and returns the
//! robot's bytes.

use std::collections::VecDeque;
use std::vec::Vec;

use super::SimConfig;
use super::schedule::next_deadline;
use crate::motion::{Drive, Limits, Motion, Setpoint};
use crate::rng::Rng;
use fuzzy_runtime::kinematics::{Pose, Wheels, step_exact};
use fuzzy_runtime::p2os::{
    Command, ConfigLimits, ConfigReply, ConfigTail, Decoder, MAX_PACKET_LEN, Packet, RobotProfile,
    Sip, SipTail, Sonar, SonarReading, Sync2Reply, Vel2,
};

/// The firmware version the CONFIG reply reports.
pub const FIRMWARE_VERSION: &str = concat!("fuzzy-sim ", env!("CARGO_PKG_VERSION"));

/// Where the robot's side of the connection is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RobotLinkState {
    /// Waiting for SYNC0.
    Closed,
    /// SYNC0 echoed, waiting for SYNC1.
    Synced0,
    /// SYNC1 echoed, waiting for SYNC2.
    Synced1,
    /// SYNC2 answered, waiting for OPEN.
    Synced2,
    /// Open: SIPs every period.
    Open,
}

/// The robot's true state as it sent one SIP: what a record of a run
/// ([`VirtualRobot::record_sips`]) holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SipRecord {
    /// The robot's clock, ms.
    pub t_ms: u32,
    /// The true pose in the room (paper convention).
    pub world: Pose,
    /// The wheels' speeds, mm/s.
    pub wheels: Wheels,
    /// What the robot was last told to reach (motors on), else standing still.
    pub setpoint: Setpoint,
}

/// Substep of the physics integration, ms.
const SUBSTEP_MS: u32 = 10;

/// A virtual Pioneer 3-DX.
///
/// Its wheels follow the commanded speeds within the acceleration limits,
/// as the configured [`Motion`] model ([`SimConfig::motion`]) has them;
/// the true pose integrates (6) from the wheels' speeds with optional
/// Gaussian noise and slip, while odometry integrates the encoder speeds
/// (what the wheels turned), so odometry drifts from the truth as it would.
#[derive(Debug, Clone)]
pub struct VirtualRobot {
    config: SimConfig,
    decoder: Decoder,
    state: RobotLinkState,
    now_ms: u32,
    started: bool,
    last_heard_ms: u32,
    next_sip_ms: u32,
    sips_skipped: u32,
    motors: bool,
    setpoint: Setpoint,
    drive: Drive,
    world: Pose,
    odometry: Pose,
    rng: Rng,
    pending: Vec<u8>,
    delayed: VecDeque<(u32, u8)>,
    packets_heard: u32,
    sips_sent: u32,
    vel2_heard: u32,
    record: Option<Vec<SipRecord>>,
}

impl VirtualRobot {
    /// A robot at `config.start` (world frame), closed, motors off.
    pub fn new(config: SimConfig) -> Self {
        let p = config.profile;
        let limits = Limits::new(config.motion, &p, config.max_vel_mm_s);
        Self {
            decoder: Decoder::new(),
            state: RobotLinkState::Closed,
            now_ms: 0,
            started: false,
            last_heard_ms: 0,
            next_sip_ms: 0,
            sips_skipped: 0,
            motors: false,
            setpoint: Setpoint::STOP,
            drive: Drive::new(config.motion, limits, p.wheel_base_mm, Wheels::default()),
            world: config.start,
            odometry: Pose::from_p2os(0.0, 0.0, 0.0),
            rng: Rng::new(config.noise.seed),
            pending: Vec::new(),
            delayed: VecDeque::new(),
            packets_heard: 0,
            sips_sent: 0,
            vel2_heard: 0,
            record: None,
            config,
        }
    }

    /// The connection state.
    pub const fn state(&self) -> RobotLinkState {
        self.state
    }

    /// The true pose in the room (paper convention).
    pub const fn world_pose(&self) -> Pose {
        self.world
    }

    /// The pose odometry reports (paper convention; reset by SETO).
    pub const fn odometry(&self) -> Pose {
        self.odometry
    }

    /// The wheels' current speeds, mm/s.
    pub const fn wheels(&self) -> Wheels {
        self.drive.wheels()
    }

    /// The motion model and the limits it keeps to now (SETA, SETV,
    /// SETRA and SETRV change them).
    pub const fn drive(&self) -> &Drive {
        &self.drive
    }

    /// Whether the motors are enabled.
    pub const fn motors_enabled(&self) -> bool {
        self.motors
    }

    /// Valid packets received so far.
    pub const fn packets_heard(&self) -> u32 {
        self.packets_heard
    }

    /// SIPs sent so far.
    pub const fn sips_sent(&self) -> u32 {
        self.sips_sent
    }

    /// VEL2 commands received so far (in any state, motors on or not).
    pub const fn vel2_heard(&self) -> u32 {
        self.vel2_heard
    }

    /// The counters of the decoder of the client's bytes (bad checksums,
    /// bytes skipped).
    pub fn decoder_stats(&self) -> fuzzy_runtime::p2os::DecoderStats {
        self.decoder.stats()
    }

    /// Starts (`true`) or stops recording the true state at every SIP sent
    /// ([`SipRecord`]); starting discards an earlier record.
    pub fn record_sips(&mut self, on: bool) {
        self.record = on.then(Vec::new);
    }

    /// The record so far, emptied (recording goes on if it was on).
    pub fn take_record(&mut self) -> Vec<SipRecord> {
        self.record
            .as_mut()
            .map(core::mem::take)
            .unwrap_or_default()
    }

    /// The configuration.
    pub const fn config(&self) -> &SimConfig {
        &self.config
    }

    /// SIP deadlines skipped so far because a tick came more than a period
    /// late (one SIP is sent for them, not a burst).
    pub const fn sips_skipped(&self) -> u32 {
        self.sips_skipped
    }

    /// The CONFIG reply this robot sends now.
    ///
    /// Its block is the profile's ([`RobotProfile::config_limits`]) with
    /// the simulator's own settings: the top translational velocity is
    /// [`SimConfig::max_vel_mm_s`] (the limit it enforces), the SIP cycle
    /// and watchdog are the configured ones, and the current maximum
    /// velocity and accelerations are those SETV and SETA left. Of the
    /// tail, only the firmware version ([`FIRMWARE_VERSION`]) is set; the
    /// rest (no bumpers, charger, gyro) is 0.
    pub fn config_reply(&self) -> ConfigReply<'_> {
        let c = &self.config;
        let round = |v: f32| v.round().clamp(0.0, i32::MAX as f32) as i32;
        let configured = RobotProfile {
            max_vel_mm_s: round(c.max_vel_mm_s),
            sip_period_ms: c.sip_period_ms,
            ..c.profile
        };
        let l = self.drive.limits;
        let now = RobotProfile {
            max_vel_mm_s: round(l.max_vel_mm_s),
            max_accel_mm_s2: round(l.accel_mm_s2),
            max_decel_mm_s2: round(l.decel_mm_s2),
            ..configured
        }
        .config_limits(&c.name);
        let mut limits = ConfigLimits {
            watchdog_ms: c.watchdog_ms.min(u32::from(u16::MAX)) as u16,
            rot_vel_max: now.rot_vel_max,
            trans_vel_max: now.trans_vel_max,
            rot_accel: now.rot_accel,
            rot_decel: now.rot_decel,
            trans_accel: now.trans_accel,
            trans_decel: now.trans_decel,
            ..configured.config_limits(&c.name)
        };
        if self.drive.motion() == Motion::Simulator {
            // Rotation has limits of its own: the simulator's at first
            // (150 °/s, 100 °/s²), then what SETRV and SETRA left.
            let u16_of = |v: f32| v.round().clamp(0.0, f32::from(u16::MAX)) as u16;
            let top = Limits::new(Motion::Simulator, &c.profile, c.max_vel_mm_s);
            limits.rot_vel_top = u16_of(top.max_rot_vel_deg_s);
            limits.rot_accel_top = u16_of(top.rot_accel_deg_s2);
            limits.rot_vel_max = u16_of(l.max_rot_vel_deg_s);
            limits.rot_accel = u16_of(l.rot_accel_deg_s2);
            limits.rot_decel = u16_of(l.rot_decel_deg_s2);
        }
        ConfigReply {
            robot_type: &c.class,
            subtype: &c.subclass,
            serial: &c.serial,
            limits: Some(limits),
            tail: ConfigTail {
                trans_kp: Some(0),
                trans_kv: Some(0),
                trans_ki: Some(0),
                front_bumpers: Some(0),
                rear_bumpers: Some(0),
                charger_type: Some(0),
                sonar_cycle_ms: Some(0),
                reset_baud: Some(0),
                gyro_type: Some(0),
                drift_factor: Some(0),
                aux2_baud: Some(0),
                aux3_baud: Some(0),
                ticks_per_mm: Some(0),
                shutdown_voltage: Some(0),
                firmware_version: Some(FIRMWARE_VERSION),
                gyro_cw: Some(0),
                gyro_ccw: Some(0),
                kinematics_delay: Some(0),
            },
            rest: &[],
        }
    }

    /// Drops the connection (the client went away): closed, motors off,
    /// wheels stopped at once, pending output discarded. The pose is kept.
    pub fn disconnect(&mut self) {
        self.state = RobotLinkState::Closed;
        self.motors = false;
        self.setpoint = Setpoint::STOP;
        self.drive.halt();
        self.decoder.reset();
        self.pending.clear();
        self.delayed.clear();
    }

    /// Takes bytes from the client (stamped with the time of the last tick).
    pub fn feed(&mut self, bytes: &[u8]) {
        let mut rest = bytes;
        let now = self.now_ms;
        let mut decoder = core::mem::take(&mut self.decoder);
        while let Some(r) = decoder.decode(&mut rest, now) {
            if let Ok(packet) = r {
                self.handle(packet);
            }
        }
        self.decoder = decoder;
    }

    /// Advances time to `now_ms` and returns the bytes the robot sends.
    pub fn tick(&mut self, now_ms: u32) -> Vec<u8> {
        if !self.started {
            self.started = true;
            self.now_ms = now_ms;
            self.last_heard_ms = now_ms;
        }
        while now_ms.wrapping_sub(self.now_ms) > 0
            && now_ms.wrapping_sub(self.now_ms) < u32::MAX / 2
        {
            let dt = now_ms.wrapping_sub(self.now_ms).min(SUBSTEP_MS);
            self.now_ms = self.now_ms.wrapping_add(dt);
            if self.now_ms.wrapping_sub(self.last_heard_ms) >= self.config.watchdog_ms {
                // Silence: the firmware watchdog stops the wheels.
                self.setpoint = Setpoint::STOP;
            }
            self.physics(dt as f32 / 1000.0);
        }
        let mut out = core::mem::take(&mut self.pending);
        if self.state == RobotLinkState::Open
            && now_ms.wrapping_sub(self.next_sip_ms) < u32::MAX / 2
        {
            self.sip(&mut out);
            // The next deadline on the grid, not a period after this tick.
            let next = next_deadline(self.next_sip_ms, self.config.sip_period_ms, now_ms);
            self.next_sip_ms = next.due_ms;
            self.sips_skipped = self.sips_skipped.wrapping_add(next.missed);
        }
        self.faults(out, now_ms)
    }

    fn faults(&mut self, out: Vec<u8>, now_ms: u32) -> Vec<u8> {
        let f = self.config.faults;
        let release = now_ms.wrapping_add(f.delay_ms);
        let burst = !out.is_empty() && self.rng.chance(f.corrupt_burst);
        for b in out {
            if self.rng.chance(f.drop_byte) {
                continue;
            }
            let b = if burst || self.rng.chance(f.corrupt_byte) {
                b ^ (1 << (self.rng.next_u64() % 8))
            } else {
                b
            };
            self.delayed.push_back((release, b));
        }
        let mut sent = Vec::new();
        while let Some(&(t, b)) = self.delayed.front() {
            if now_ms.wrapping_sub(t) < u32::MAX / 2 {
                sent.push(b);
                self.delayed.pop_front();
            } else {
                break;
            }
        }
        sent
    }

    fn handle(&mut self, packet: Packet<'_>) {
        self.packets_heard += 1;
        self.last_heard_ms = self.now_ms;
        let Ok(cmd) = Command::decode(packet) else {
            return;
        };
        if matches!(cmd, Command::Vel2(_)) {
            self.vel2_heard = self.vel2_heard.wrapping_add(1);
        }
        use RobotLinkState as S;
        match (self.state, cmd) {
            (S::Closed | S::Synced0 | S::Synced1 | S::Synced2, Command::Pulse) => {
                self.echo(0);
                self.state = S::Synced0;
            }
            (S::Synced0, Command::Sync1) => {
                self.echo(1);
                self.state = S::Synced1;
            }
            (S::Synced1, Command::Sync2) => {
                let mut buf = [0u8; 200];
                let reply = Sync2Reply {
                    name: &self.config.name,
                    class: &self.config.class,
                    subclass: &self.config.subclass,
                };
                if let Ok(n) = reply.encode(&mut buf) {
                    self.pending.extend_from_slice(&buf[..n]);
                }
                self.state = S::Synced2;
            }
            (S::Synced2, Command::Open | Command::Sync1) => {
                self.state = S::Open;
                self.next_sip_ms = self.now_ms;
            }
            (S::Open, Command::Close | Command::Sync2) => self.disconnect(),
            (S::Open, Command::Config) => {
                let mut buf = [0u8; MAX_PACKET_LEN];
                if let Ok(n) = self.config_reply().encode(&mut buf) {
                    self.pending.extend_from_slice(&buf[..n]);
                }
            }
            (S::Open, cmd) => self.command(cmd),
            // Anything else out of turn restarts the handshake.
            (_, _) => self.state = S::Closed,
        }
    }

    fn command(&mut self, cmd: Command<'_>) {
        let stopped = Setpoint::STOP;
        // SETV, SETA, SETRV and SETRA change the limits up to the tops
        // CONFIG reports, never beyond (a P2OS robot caps them so).
        let top = Limits::new(
            self.drive.motion(),
            &self.config.profile,
            self.config.max_vel_mm_s,
        );
        let top_accel = top.accel_mm_s2.max(top.decel_mm_s2);
        let top_rot_accel = top.rot_accel_deg_s2.max(top.rot_decel_deg_s2);
        let limits = &mut self.drive.limits;
        match cmd {
            Command::Enable(on) => {
                self.motors = on;
                if !on {
                    self.setpoint = stopped;
                }
            }
            Command::SetO => self.odometry = Pose::from_p2os(0.0, 0.0, 0.0),
            Command::SetV(v) => limits.max_vel_mm_s = f32::from(v).abs().min(top.max_vel_mm_s),
            Command::SetA(a) if a >= 0 => limits.accel_mm_s2 = f32::from(a).min(top_accel),
            Command::SetA(a) => limits.decel_mm_s2 = (-f32::from(a)).min(top_accel),
            // Rotation's own limits (only the simulator model keeps them).
            Command::SetRV(v) => {
                limits.max_rot_vel_deg_s = f32::from(v).abs().min(top.max_rot_vel_deg_s);
            }
            Command::SetRA(a) if a >= 0 => {
                limits.rot_accel_deg_s2 = f32::from(a).min(top_rot_accel);
            }
            Command::SetRA(a) => limits.rot_decel_deg_s2 = (-f32::from(a)).min(top_rot_accel),
            Command::Stop => self.setpoint = stopped,
            Command::EStop => {
                self.setpoint = stopped;
                self.drive.halt();
            }
            _ if !self.motors => {}
            Command::Vel(v) => {
                let rot_deg_s = match self.setpoint {
                    Setpoint::TransRot { rot_deg_s, .. } => rot_deg_s,
                    Setpoint::Wheels(_) => 0.0,
                };
                self.setpoint = Setpoint::TransRot {
                    vel_mm_s: f32::from(v),
                    rot_deg_s,
                };
            }
            Command::RVel(r) => {
                let vel_mm_s = match self.setpoint {
                    Setpoint::TransRot { vel_mm_s, .. } => vel_mm_s,
                    Setpoint::Wheels(_) => 0.0,
                };
                self.setpoint = Setpoint::TransRot {
                    vel_mm_s,
                    rot_deg_s: f32::from(r),
                };
            }
            Command::Vel2(v) => {
                let (l, r) = v.to_mm_s(self.config.profile.vel2_divisor);
                self.setpoint = Setpoint::Wheels(Wheels::new(l as f32, r as f32));
            }
            _ => {}
        }
    }

    fn echo(&mut self, n: u8) {
        let mut buf = [0u8; 8];
        if let Ok(len) = Packet::new(n, &[]).write(&mut buf) {
            self.pending.extend_from_slice(&buf[..len]);
        }
    }

    fn physics(&mut self, dt: f32) {
        let target = if self.motors {
            self.setpoint
        } else {
            Setpoint::STOP
        };
        let wheels = self.drive.step(target, dt);
        let b = self.config.profile.wheel_base_mm;
        self.odometry = step_exact(self.odometry, wheels, b, dt);
        let n = self.config.noise;
        let moving = wheels.left != 0.0 || wheels.right != 0.0;
        let mut true_wheel = |v: f32| {
            let noise = if moving && n.wheel_sigma_mm_s > 0.0 {
                self.rng.normal() * n.wheel_sigma_mm_s
            } else {
                0.0
            };
            v * (1.0 - n.slip) + noise
        };
        let truth = Wheels::new(true_wheel(wheels.left), true_wheel(wheels.right));
        self.world = step_exact(self.world, truth, b, dt);
    }

    fn sip(&mut self, out: &mut Vec<u8>) {
        let p = self.config.profile;
        let ranges = self.config.room.sonar_ranges(&self.world);
        let mut readings = [SonarReading::default(); 16];
        for (i, (r, mm)) in readings.iter_mut().zip(ranges).enumerate() {
            *r = SonarReading {
                number: i as u8,
                range: (mm / p.range_conv).round().clamp(0.0, 65535.0) as u16,
            };
        }
        let mut raw = [0u8; 48];
        let Some(sonar) = Sonar::write(&readings, &mut raw) else {
            return;
        };
        let units = |v: f32| (v / p.vel_conv).round().clamp(-32768.0, 32767.0) as i16;
        let wheels = self.drive.wheels();
        let rot = p.rot_vel_rad_s(wheels.left, wheels.right).to_degrees() * 10.0;
        let moving = wheels.left.abs() > 0.5 || wheels.right.abs() > 0.5;
        let sip = Sip {
            moving,
            x: (p.dist_units(self.odometry.x) & 0x7FFF) as u16,
            y: (p.dist_units(self.odometry.y) & 0x7FFF) as u16,
            th: p.angle_units(self.odometry.theta()),
            left_vel: units(wheels.left),
            right_vel: units(wheels.right),
            battery: self.config.battery_dv,
            stall_bumpers: 0,
            control: 0,
            flags: u16::from(self.motors) | 0x001E,
            compass: 0,
            sonar,
            // BATTERYX10 is in decivolts too (13.0 V is 130), not ×10 again.
            tail: SipTail::full(
                u16::from(self.config.battery_dv),
                rot.round().clamp(-32768.0, 32767.0) as i16,
                self.now_ms.wrapping_mul(1000),
            ),
            extra: &[],
        };
        let mut buf = [0u8; 200];
        if let Ok(n) = sip.encode(&mut buf) {
            out.extend_from_slice(&buf[..n]);
            self.sips_sent = self.sips_sent.wrapping_add(1);
            let setpoint = if self.motors {
                self.setpoint
            } else {
                Setpoint::STOP
            };
            let (t_ms, world) = (self.now_ms, self.world);
            if let Some(r) = self.record.as_mut() {
                r.push(SipRecord {
                    t_ms,
                    world,
                    wheels,
                    setpoint,
                });
            }
        }
    }
}

/// The VEL2 that would make the robot drive `left`/`right` mm/s (helper
/// for callers building commands by hand).
pub fn vel2(left_mm_s: i32, right_mm_s: i32, divisor: u8) -> Command<'static> {
    Command::Vel2(Vel2::from_mm_s(left_mm_s, right_mm_s, divisor))
}

//! A virtual Pioneer 3-DX speaking P2OS (`std`).
//!
//! [`VirtualRobot`] is the sans-IO core: it echoes the handshake, answers
//! SYNC2 and CONFIG, sends a standard SIP every 100 ms once open, on
//! absolute deadlines ([`next_deadline`]) (pose, wheel speeds, battery,
//! 16 sonar ranges in a rectangular [`Room`]), obeys VEL, RVEL, VEL2,
//! STOP, ESTOP, ENABLE, SETO, SETV, SETA, SETRV, SETRA, PULSE and CLOSE,
//! stops its wheels after 2 s without a packet, and integrates the model
//! (6) within the P3-DX's limits as its [`Motion`] model has them
//! ([`crate::motion`], shared with the closed loop). Noise, wheel slip and
//! byte faults are seeded and deterministic. [`serve_tcp`] puts it on a
//! TCP port, as the Pioneer simulators do (8101).

mod machine;
mod schedule;
mod server;
mod world;

#[cfg(test)]
mod tests;

use std::string::String;

pub use crate::rng::Rng;
pub use machine::{FIRMWARE_VERSION, RobotLinkState, SipRecord, VirtualRobot, vel2};
pub use schedule::{NextSip, next_deadline};
pub use server::{
    BUSY_MESSAGE, DEFAULT_SIM_ADDR, ServeOptions, SimServer, idle_message, serve_tcp,
    serve_tcp_with,
};
pub use world::{Room, SONAR_ANGLES_DEG, SONAR_MAX_MM, SONAR_OFFSET_MM};

use crate::motion::Motion;
use fuzzy_runtime::kinematics::Pose;
use fuzzy_runtime::p2os::{P3DX, RobotProfile};

/// Noise in the true motion (odometry does not see it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Noise {
    /// Seed of the generator behind noise and faults.
    pub seed: u64,
    /// Standard deviation added to each wheel's true speed, mm/s.
    pub wheel_sigma_mm_s: f32,
    /// Fraction of each wheel's motion lost to slip, 0..1.
    pub slip: f32,
}

impl Default for Noise {
    fn default() -> Self {
        Self {
            seed: 1,
            wheel_sigma_mm_s: 0.0,
            slip: 0.0,
        }
    }
}

/// Faults injected into the bytes the robot sends.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Faults {
    /// Probability that a byte is dropped.
    pub drop_byte: f32,
    /// Probability that a byte has one bit flipped.
    pub corrupt_byte: f32,
    /// Probability that a whole write (one tick's bytes: usually one
    /// packet) is corrupted, every byte with one bit flipped, as a burst of
    /// line noise: 0.1 corrupts about 10% of the bytes and of the packets.
    pub corrupt_burst: f32,
    /// Latency added to every byte, ms.
    pub delay_ms: u32,
}

/// Everything a [`VirtualRobot`] is made of.
#[derive(Debug, Clone, PartialEq)]
pub struct SimConfig {
    /// Conversion factors, wheel base, acceleration limits, Vel2Divisor.
    pub profile: RobotProfile,
    /// How the wheels follow the commands ([`Motion::Wheels`] by default).
    pub motion: Motion,
    /// Velocity limit, mm/s (the simulators' default is 3000); the CONFIG
    /// reply's top translational velocity, and its current maximum until
    /// SETV.
    pub max_vel_mm_s: f32,
    /// SYNC2 reply: name; also the CONFIG reply's name. A name that makes
    /// a reply longer than a packet (200 bytes) leaves it unanswered.
    pub name: String,
    /// SYNC2 reply: class; also the CONFIG reply's robot type.
    pub class: String,
    /// SYNC2 reply: subclass; also the CONFIG reply's subtype.
    pub subclass: String,
    /// CONFIG reply: serial number.
    pub serial: String,
    /// The room.
    pub room: Room,
    /// Start pose in the room (paper convention).
    pub start: Pose,
    /// SIP period, ms (the CONFIG reply's SIP cycle, at most 255).
    pub sip_period_ms: u32,
    /// Stop the wheels after this long without a packet, ms (the CONFIG
    /// reply's watchdog).
    pub watchdog_ms: u32,
    /// Battery, decivolts (130 is 13.0 V), as the SIP's BATTERY and
    /// BATTERYX10 fields both carry it.
    pub battery_dv: u8,
    /// Motion noise and slip.
    pub noise: Noise,
    /// Output faults.
    pub faults: Faults,
}

impl Default for SimConfig {
    fn default() -> Self {
        let room = Room::default();
        Self {
            profile: P3DX,
            motion: Motion::Wheels,
            max_vel_mm_s: 3000.0,
            name: "fuzzy-robot".into(),
            class: "Pioneer".into(),
            subclass: "p3dx".into(),
            serial: "SIM".into(),
            start: Pose::from_p2os(room.width_mm / 2.0, room.height_mm / 2.0, 0.0),
            room,
            sip_period_ms: 100,
            watchdog_ms: 2000,
            battery_dv: 130,
            noise: Noise::default(),
            faults: Faults::default(),
        }
    }
}

//! Driving a robot (real, or `fuzzyc robot`) with the runtime's loop:
//! [`fuzzy_runtime::host::Driver`] for the link and
//! [`fuzzy_runtime::control::PathFollower`] for each SIP → VEL2 step,
//! with a status line, a log in the simulator's format and a clean stop.
//!
//! The path is given in the robot's odometry frame: a robot starts at
//! (0, 0) facing +x (SETO is sent after connecting, and the SIPs of the
//! next 300 ms are skipped so none from before it reaches the follower).
//! Whatever ends the run — its time, the end of an open path, a stop
//! request (Ctrl-C) or a lost link — the robot is told STOP, then ENABLE 0
//! and CLOSE, before [`drive`] returns.

use std::fmt;
use std::io::{Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use fuzzy_runtime::Controller;
use fuzzy_runtime::control::PathFollower;
use fuzzy_runtime::host::{Driver, HostError};
use fuzzy_runtime::kinematics::Wheels;
use fuzzy_runtime::p2os::{Command, DecoderStats, P3DX, RobotProfile, Sip};

use crate::sim::run::{Sample, Trace};
use crate::sim::spec::OwnedPath;

/// How to drive.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveOptions {
    /// Length of the run, s.
    pub seconds: f32,
    /// The robot (DistConvFactor, wheel base, limits).
    pub profile: RobotProfile,
    /// How long the handshake may take.
    pub connect_timeout: Duration,
    /// The link counts as lost after this long without a SIP.
    pub sip_timeout: Duration,
    /// e′ low-pass time constant, s (0: plain (8)).
    pub rate_tau_s: f32,
}

impl Default for DriveOptions {
    fn default() -> Self {
        Self {
            seconds: 60.0,
            profile: P3DX,
            connect_timeout: Duration::from_secs(10),
            sip_timeout: Duration::from_secs(2),
            rate_tau_s: 0.0,
        }
    }
}

/// Why a run ended normally.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DriveEnd {
    /// The requested time passed.
    TimeUp,
    /// The end of an open path was passed.
    PathEnd,
    /// A stop was requested (Ctrl-C).
    Interrupted,
}

/// Why a run failed.
#[derive(Debug)]
pub enum DriveError {
    /// The robot did not connect.
    Connect(HostError),
    /// The link was lost during the run.
    LinkLost(String),
}

impl fmt::Display for DriveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Connect(e) => write!(f, "could not connect to the robot: {e}"),
            Self::LinkLost(why) => write!(f, "lost the link to the robot: {why}"),
        }
    }
}

impl std::error::Error for DriveError {}

/// What a run did.
#[derive(Debug)]
pub struct DriveReport {
    /// The log, one sample per SIP (pose from odometry).
    pub trace: Trace,
    /// How it ended: normally, or with the error that ended it.
    pub end: Result<DriveEnd, DriveError>,
    /// The decoder's counters (bad checksums and so on).
    pub stats: DecoderStats,
    /// SIPs used.
    pub sips: u32,
    /// Whether STOP, ENABLE 0 and CLOSE were written to the link.
    pub stopped_cleanly: bool,
}

/// What the status line shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Status {
    /// The latest sample.
    pub sample: Sample,
    /// SIPs per second over the last second.
    pub sip_rate_hz: f32,
    /// Packets dropped for a bad checksum so far.
    pub checksum_errors: u32,
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = &self.sample;
        write!(
            f,
            "t {:6.1} s  x {:7.0} y {:7.0} mm  θ {:6.1}°  e {:+6.0} mm  e′ {:+6.0} mm/s  \
             v_L {:4} v_R {:4} mm/s  SIP {:4.1} Hz  checksum errors {}",
            s.t_s,
            s.pose.x,
            s.pose.y,
            s.pose.theta().to_degrees(),
            s.e_mm,
            s.de_mm_s,
            s.cmd[0],
            s.cmd[1],
            self.sip_rate_hz,
            self.checksum_errors
        )
    }
}

/// Connects over `driver`, follows `path` with `controller` until the
/// time is up, the path ends, `stop` is set or the link fails, then stops
/// the robot. `status` hears every SIP's [`Status`].
pub fn drive<T: Read + Write, C: Controller<2, 2>>(
    driver: &mut Driver<T>,
    controller: C,
    path: &OwnedPath,
    opts: &DriveOptions,
    stop: &AtomicBool,
    mut status: impl FnMut(&Status),
) -> DriveReport {
    let mut trace = Trace {
        path: path.clone(),
        samples: Vec::new(),
        period_s: opts.profile.sip_period_ms as f32 / 1000.0,
    };
    let report = |trace, end, driver: &Driver<T>, sips, stopped| DriveReport {
        trace,
        end,
        stats: driver.decoder().stats(),
        sips,
        stopped_cleanly: stopped,
    };
    if let Err(e) = driver.connect(opts.connect_timeout) {
        return report(trace, Err(DriveError::Connect(e)), driver, 0, false);
    }
    let mut follower = PathFollower::new(controller, path.spec(), opts.profile);
    if opts.rate_tau_s > 0.0 {
        follower = follower.with_rate_filter(opts.rate_tau_s);
    }
    let started = Instant::now();
    let deadline = started + Duration::from_secs_f32(opts.seconds.max(0.0));
    // Odometry to zero; SIPs sent before the robot saw SETO are skipped.
    let mut result = driver.send(&Command::SetO).map_err(|e| e.to_string());
    let settle_until = Instant::now() + Duration::from_millis(300);
    let mut last_sip = Instant::now();
    let mut last_step_ms: Option<u32> = None;
    let mut recent: Vec<Instant> = Vec::new();
    let mut sips = 0u32;
    let mut buf = [0u8; 16];
    let end = loop {
        if let Err(e) = result {
            break Err(DriveError::LinkLost(e));
        }
        if stop.load(Ordering::SeqCst) {
            break Ok(DriveEnd::Interrupted);
        }
        let now = Instant::now();
        if now >= deadline {
            break Ok(DriveEnd::TimeUp);
        }
        if now.duration_since(last_sip) > opts.sip_timeout {
            break Err(DriveError::LinkLost(format!(
                "no SIP for {:.1} s",
                opts.sip_timeout.as_secs_f32()
            )));
        }
        // Collect the SIPs of this pump (as owned values: the packet
        // borrows the driver's buffer).
        let mut got: Vec<(i16, i16, u16, u16, i16)> = Vec::new();
        if let Err(e) = driver.pump(|p| {
            if let Ok(s) = Sip::decode(p) {
                got.push((s.left_vel, s.right_vel, s.x, s.y, s.th));
            }
        }) {
            break Err(DriveError::LinkLost(e.to_string()));
        }
        let mut finished = false;
        for (lv, rv, x, y, th) in got {
            last_sip = Instant::now();
            if last_sip < settle_until {
                continue;
            }
            let now_ms = driver.now_ms();
            let dt = last_step_ms.map_or(opts.profile.sip_period_ms, |t| {
                now_ms.wrapping_sub(t).clamp(1, 1000)
            });
            last_step_ms = Some(now_ms);
            let sip = Sip {
                x,
                y,
                th,
                left_vel: lv,
                right_vel: rv,
                ..Sip::default()
            };
            let step = match follower.step_sip(&sip, dt, &mut buf) {
                Ok(s) => s,
                Err(e) => {
                    result = Err(e.to_string());
                    break;
                }
            };
            let (l, r) = step.vel2.to_mm_s(opts.profile.vel2_divisor);
            if let Err(e) = driver.send(&step.command()) {
                result = Err(e.to_string());
                break;
            }
            sips += 1;
            recent.push(last_sip);
            recent.retain(|t| last_sip.duration_since(*t) <= Duration::from_secs(1));
            let sample = Sample {
                t_s: started.elapsed().as_secs_f32(),
                pose: step.pose,
                e_mm: step.error.e_mm,
                de_mm_s: step.error_rate_mm_s,
                raw: step.raw_wheels,
                cmd: [l, r],
                wheels: Wheels::new(opts.profile.vel_mm_s(lv), opts.profile.vel_mm_s(rv)),
                segment: step.error.segment,
                finished: step.error.finished,
            };
            trace.samples.push(sample);
            status(&Status {
                sample,
                sip_rate_hz: recent.len() as f32,
                checksum_errors: driver.decoder().stats().bad_checksum,
            });
            finished |= step.error.finished;
        }
        if finished {
            break Ok(DriveEnd::PathEnd);
        }
    };
    // Stop the robot whatever happened: STOP, then ENABLE 0 and CLOSE.
    let stop_sent = driver.send(&Command::Stop).is_ok();
    let closed = driver.close().is_ok();
    let stopped = stop_sent && closed;
    report(trace, end, driver, sips, stopped)
}

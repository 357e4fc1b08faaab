//! Driving a robot (real, or `fuzzyc robot`) with the runtime's loop:
//! [`fuzzy_runtime::host::Driver`] for the transport and the P2OS link, and
//! the runtime's one control loop body ([`ControlLoop`]) for each
//! SIP → VEL2 step,
//! with a status line, a log in the simulator's format and a clean stop.
//!
//! The path is given in the robot's odometry frame: a robot starts at
//! (0, 0) facing +x (SETO is sent after connecting, and the SIPs of the
//! next 300 ms are skipped so none from before it reaches the follower).
//! Whatever ends the run — its time, the end of an open path, a stop
//! request (Ctrl-C, SIGTERM, SIGHUP), a lost link or a path error that is
//! not finite — the robot is told STOP, then ENABLE 0 and CLOSE, before
//! [`drive`] returns.

use std::fmt;
use std::io::{Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use fuzzy_runtime::Controller;
use fuzzy_runtime::control::{ControlLoop, Event, PAPER_SIGNALS, PathFollower, Signal, StepClock};

use crate::evaluators::Evaluator;
use fuzzy_runtime::host::{Driver, HostError};
use fuzzy_runtime::kinematics::Wheels;
use fuzzy_runtime::p2os::sip::is_sip;
use fuzzy_runtime::p2os::{Command, DecoderStats, P3DX, RobotProfile};

use fuzzy_sim::spec::OwnedPathSpec;
use fuzzy_sim::{Sample, Trace};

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
    /// A stop was requested (Ctrl-C, SIGTERM or SIGHUP).
    Interrupted,
}

/// Why a run failed.
#[derive(Debug)]
pub enum DriveError {
    /// The transport could not be opened.
    Open {
        /// The address or device.
        target: String,
        /// Why.
        error: std::io::Error,
        /// What to check, if anything.
        hint: &'static str,
    },
    /// The robot did not connect.
    Connect(HostError),
    /// The link failed during the run.
    LinkLost(HostError),
    /// No SIP came for this long, s.
    SipTimeout(f32),
    /// The path error stopped being finite (a path or odometry beyond
    /// `f32`'s range); the run was stopped rather than driven on it.
    NotFinite {
        /// When, s from the start.
        t_s: f32,
        /// e, mm.
        e_mm: f32,
        /// e′, mm/s.
        de_mm_s: f32,
    },
}

impl fmt::Display for DriveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Open {
                target,
                error,
                hint,
            } => write!(f, "cannot connect to {target}: {error}{hint}"),
            Self::Connect(e) => write!(f, "could not connect to the robot: {e}"),
            Self::LinkLost(e) => write!(f, "lost the link to the robot: {e}"),
            Self::SipTimeout(s) => write!(f, "lost the link to the robot: no SIP for {s:.1} s"),
            Self::NotFinite { t_s, e_mm, de_mm_s } => write!(
                f,
                "stopped the run at t = {t_s:.1} s: the path error is not finite \
                 (e = {e_mm} mm, e′ = {de_mm_s} mm/s), so there is nothing to follow"
            ),
        }
    }
}

impl std::error::Error for DriveError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Open { error, .. } => Some(error),
            Self::Connect(e) | Self::LinkLost(e) => Some(e),
            Self::SipTimeout(_) | Self::NotFinite { .. } => None,
        }
    }
}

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
///
/// The bytes read go through the runtime's one control loop
/// ([`ControlLoop`]); every packet is also handed to the driver's P2OS
/// link (PULSE, watchdog), and each step's VEL2 is sent through it.
pub fn drive<T: Read + Write, C: Controller<2, 2>>(
    driver: &mut Driver<T>,
    controller: C,
    path: &OwnedPathSpec,
    opts: &DriveOptions,
    stop: &AtomicBool,
    status: impl FnMut(&Status),
) -> DriveReport {
    drive_with(driver, controller, PAPER_SIGNALS, path, opts, stop, status)
}

/// [`drive`] with the compiler's evaluator of a controller whose inputs
/// are `signals` ([`crate::evaluators::signals`]: one to four).
pub fn drive_evaluator<T: Read + Write>(
    driver: &mut Driver<T>,
    ev: Evaluator,
    signals: &[Signal],
    path: &OwnedPathSpec,
    opts: &DriveOptions,
    stop: &AtomicBool,
    status: impl FnMut(&Status),
) -> DriveReport {
    match *signals {
        [a] => drive_with(driver, ev, [a], path, opts, stop, status),
        [a, b] => drive_with(driver, ev, [a, b], path, opts, stop, status),
        [a, b, c] => drive_with(driver, ev, [a, b, c], path, opts, stop, status),
        [a, b, c, d] => drive_with(driver, ev, [a, b, c, d], path, opts, stop, status),
        // `signals` gives 1 to MAX_INPUTS.
        _ => drive_with(driver, ev, PAPER_SIGNALS, path, opts, stop, status),
    }
}

/// [`drive`] for a controller whose inputs are `signals`, in that order
/// ([`PathFollower::with_signals`]).
pub fn drive_with<T: Read + Write, C: Controller<N, 2>, const N: usize>(
    driver: &mut Driver<T>,
    controller: C,
    signals: [Signal; N],
    path: &OwnedPathSpec,
    opts: &DriveOptions,
    stop: &AtomicBool,
    mut status: impl FnMut(&Status),
) -> DriveReport {
    let mut trace = Trace {
        path: path.clone(),
        samples: Vec::new(),
        period_s: opts.profile.sip_period_ms as f32 / 1000.0,
    };
    match driver.connect_while(opts.connect_timeout, || !stop.load(Ordering::SeqCst)) {
        Ok(true) => {}
        Ok(false) => {
            // Stopped during the handshake: leave, in case it got far.
            let closed = driver.close().is_ok();
            return DriveReport {
                trace,
                end: Ok(DriveEnd::Interrupted),
                stats: driver.decoder().stats(),
                sips: 0,
                stopped_cleanly: closed,
            };
        }
        Err(e) => {
            let stats = driver.decoder().stats();
            return DriveReport {
                trace,
                end: Err(DriveError::Connect(e)),
                stats,
                sips: 0,
                stopped_cleanly: false,
            };
        }
    }
    let mut follower =
        PathFollower::with_signals(controller, signals, path.as_slice(), opts.profile);
    if opts.rate_tau_s > 0.0 {
        follower = follower.with_rate_filter(opts.rate_tau_s);
    }
    let mut control = ControlLoop::new(
        follower,
        StepClock::Arrival {
            nominal_ms: opts.profile.sip_period_ms,
        },
    );
    let started = Instant::now();
    let deadline = started + Duration::from_secs_f32(opts.seconds.max(0.0));
    // Odometry to zero; SIPs sent before the robot saw SETO are held.
    let mut result = driver.send(&Command::SetO);
    control.hold_until(driver.now_ms().wrapping_add(300));
    let mut last_sip = Instant::now();
    let mut recent: Vec<Instant> = Vec::new();
    let mut buf = [0u8; 512];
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
            break Err(DriveError::SipTimeout(opts.sip_timeout.as_secs_f32()));
        }
        let n = match driver.read(&mut buf) {
            Ok(n) => n,
            Err(e) => break Err(DriveError::LinkLost(e)),
        };
        let now_ms = driver.now_ms();
        let checksum_errors = control.counters().decoder.bad_checksum;
        let mut finished = false;
        let mut not_finite = None;
        result = control.feed(&buf[..n], now_ms, |event| {
            driver.on_packet(event.packet())?;
            if is_sip(event.packet().kind()) {
                last_sip = Instant::now();
            }
            let Event::Step { sip, step, .. } = event else {
                return Ok(());
            };
            driver.send(&step.command())?;
            let (l, r) = step.vel2.to_mm_s(opts.profile.vel2_divisor);
            recent.push(last_sip);
            recent.retain(|t| last_sip.duration_since(*t) <= Duration::from_secs(1));
            let sample = Sample {
                t_s: started.elapsed().as_secs_f32(),
                pose: step.pose,
                e_mm: step.error.e_mm,
                de_mm_s: step.error_rate_mm_s,
                raw: step.raw_wheels,
                cmd: [l, r],
                wheels: Wheels::new(
                    opts.profile.vel_mm_s(sip.left_vel),
                    opts.profile.vel_mm_s(sip.right_vel),
                ),
                segment: step.error.segment,
                finished: step.error.finished,
            };
            trace.samples.push(sample);
            if !sample.is_finite() && not_finite.is_none() {
                not_finite = Some(DriveError::NotFinite {
                    t_s: sample.t_s,
                    e_mm: sample.e_mm,
                    de_mm_s: sample.de_mm_s,
                });
            }
            status(&Status {
                sample,
                sip_rate_hz: recent.len() as f32,
                checksum_errors,
            });
            finished |= step.error.finished;
            Ok(())
        });
        if result.is_ok() {
            result = driver.poll().map(|_| ());
        }
        if let Some(e) = not_finite {
            break Err(e);
        }
        if finished && result.is_ok() {
            break Ok(DriveEnd::PathEnd);
        }
    };
    // Stop the robot whatever happened: STOP, then ENABLE 0 and CLOSE.
    let stop_sent = driver.send(&Command::Stop).is_ok();
    let closed = driver.close().is_ok();
    let counters = control.counters();
    DriveReport {
        trace,
        end,
        stats: counters.decoder,
        sips: counters.steps,
        stopped_cleanly: stop_sent && closed,
    }
}

//! The paper's embedded controller as a `no_std` library: bytes from the
//! robot's UART in, VEL2 packets out, through the
//! [`embedded_io`](https://docs.rs/embedded-io) traits so that any HAL's
//! UART (or a semihosting file, or a test buffer) plugs in.
//!
//! One control step per SIP: the robot sends a standard SIP every 100 ms,
//! so the SIP's arrival is the controller's 100 ms tick. Each step decodes
//! the odometry (unwrapped, converted to mm and to the paper's heading φ),
//! computes the path error e and its rate e′ (8) over the SIP period, runs
//! the fuzzy controller, limits the wheel speeds to the profile and writes
//! one VEL2 packet. All of that is the runtime's one control loop body,
//! [`fuzzy_runtime::control::ControlLoop`]; this crate only wires it to
//! `embedded_io`. Other packets and garbage between packets are skipped by
//! the stream decoder; packets with a bad checksum are dropped and counted.
//!
//! The connection (SYNC0–2, OPEN, ENABLE) is not this loop's concern: it
//! starts on an open link. [`session::Session`] puts the runtime's P2OS link
//! around it for firmware that connects by itself (the `hil` binary);
//! [`ring`] is the byte ring between its UART interrupt and its main loop,
//! and [`config`] the run it reads at boot.
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod config;
pub mod params;
pub mod ring;
pub mod session;

use embedded_io::{Read, Write};
use fuzzy_runtime::Controller;
use fuzzy_runtime::control::{ControlLoop, Counters, Event, PathFollower, Signal, StepClock};
use fuzzy_runtime::path::{PathSpec, Point};

use params::SIP_PERIOD_MS;

/// Bytes read from the robot per call to `Read::read` in [`Firmware::run`].
pub const READ_CHUNK: usize = 64;

/// Why [`Firmware::run`] stopped early.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Error<R, W> {
    /// Reading from the robot failed.
    Read(R),
    /// Writing to the robot failed.
    Write(W),
}

/// The control loop: the runtime's [`ControlLoop`] over a UART, for a
/// controller of `N` inputs (e and e′ unless made
/// [`Firmware::with_signals`]).
#[derive(Debug, Clone)]
pub struct Firmware<'a, C, const N: usize = 2> {
    control: ControlLoop<'a, C, N>,
}

impl<'a, C: Controller<2, 2>> Firmware<'a, C, 2> {
    /// A loop that follows `path` with `controller`, which takes e and e′,
    /// for the robot of [`params::PROFILE`], e′ taken over the SIP period.
    pub fn new(controller: C, path: PathSpec<&'a [Point]>) -> Self {
        let follower = PathFollower::new(controller, path, params::PROFILE);
        Self {
            control: ControlLoop::new(follower, StepClock::Period(SIP_PERIOD_MS)),
        }
    }
}

impl<'a, C: Controller<N, 2>, const N: usize> Firmware<'a, C, N> {
    /// A loop that follows `path` with `controller`, whose inputs are
    /// `signals` in that order (a generated module's `SIGNALS`), for the
    /// robot of [`params::PROFILE`], e′ taken over the SIP period.
    pub fn with_signals(controller: C, signals: [Signal; N], path: PathSpec<&'a [Point]>) -> Self {
        let follower = PathFollower::with_signals(controller, signals, path, params::PROFILE);
        Self {
            control: ControlLoop::new(follower, StepClock::Period(SIP_PERIOD_MS)),
        }
    }

    /// The control loop, for the operator link's station
    /// ([`fuzzy_runtime::operator::Station::apply`]).
    pub fn control_mut(&mut self) -> &mut ControlLoop<'a, C, N> {
        &mut self.control
    }

    /// The same loop on another path, from its start
    /// ([`ControlLoop::with_path`]).
    pub fn with_path<'b>(self, path: PathSpec<&'b [Point]>) -> Firmware<'b, C, N> {
        Firmware {
            control: self.control.with_path(path),
        }
    }

    /// The counters.
    pub fn summary(&self) -> Counters {
        self.control.counters()
    }

    /// SIPs arriving before `now_ms` are not stepped on (after SETO, until
    /// the robot has seen it).
    pub fn hold_until(&mut self, now_ms: u32) {
        self.control.hold_until(now_ms);
    }

    /// Takes bytes from the robot that arrived at `now_ms` and hands `on`
    /// every packet among them, with the step taken for every SIP
    /// ([`ControlLoop::feed`]); `on` sends what it wants.
    pub fn feed_events<E>(
        &mut self,
        bytes: &[u8],
        now_ms: u32,
        on: impl FnMut(Event<'_, '_>) -> Result<(), E>,
    ) -> Result<(), E> {
        self.control.feed(bytes, now_ms, on)
    }

    /// Takes bytes from the robot that arrived at `now_ms` (the decoder's
    /// clock for its inter-byte timeout); for every SIP among them, one step
    /// and its VEL2 packet written to `tx`.
    pub fn feed<W: Write>(
        &mut self,
        bytes: &[u8],
        now_ms: u32,
        tx: &mut W,
    ) -> Result<(), W::Error> {
        self.control.feed(bytes, now_ms, |event| match event {
            Event::Step { vel2, .. } => tx.write_all(vel2),
            Event::Packet(_) => Ok(()),
        })
    }

    /// Reads from `rx` until it reports the end of the stream (a read of 0
    /// bytes), stepping on every SIP and writing VEL2 to `tx`; then flushes.
    /// For a recorded stream, which carries no clock: the decoder's clock
    /// stands still (no inter-byte timeout), and e′ is taken over the SIP
    /// period.
    pub fn run<R: Read, W: Write>(
        &mut self,
        rx: &mut R,
        tx: &mut W,
    ) -> Result<Counters, Error<R::Error, W::Error>> {
        let mut buf = [0u8; READ_CHUNK];
        loop {
            let n = rx.read(&mut buf).map_err(Error::Read)?;
            if n == 0 {
                break;
            }
            self.feed(&buf[..n], 0, tx).map_err(Error::Write)?;
        }
        tx.flush().map_err(Error::Write)?;
        Ok(self.summary())
    }
}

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
//! one VEL2 packet ([`fuzzy_runtime::control::PathFollower`] does the
//! arithmetic). Other packets and garbage between packets are skipped by the
//! stream decoder; packets with a bad checksum are dropped and counted.
//!
//! The connection (SYNC0–2, OPEN, ENABLE) is not this loop's concern: it
//! starts on an open link.
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod params;

use embedded_io::{Read, Write};
use fuzzy_runtime::Controller;
use fuzzy_runtime::control::PathFollower;
use fuzzy_runtime::p2os::{Decoder, DecoderStats, Sip, sip::is_sip};
use fuzzy_runtime::path::PathSpec;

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

/// What the loop has done so far.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Summary {
    /// Bytes read from the robot.
    pub bytes_in: u32,
    /// SIPs decoded (control steps taken).
    pub sips: u32,
    /// SIPs whose payload did not decode.
    pub bad_sips: u32,
    /// VEL2 bytes written.
    pub bytes_out: u32,
    /// The stream decoder's counters.
    pub decoder: DecoderStats,
}

/// The control loop: decoder, path follower, counters.
#[derive(Debug, Clone)]
pub struct Firmware<'a, C> {
    follower: PathFollower<'a, C>,
    decoder: Decoder,
    summary: Summary,
}

impl<'a, C: Controller<2, 2>> Firmware<'a, C> {
    /// A loop that follows `path` with `controller` for the robot of
    /// [`params::PROFILE`].
    pub fn new(controller: C, path: PathSpec<'a>) -> Self {
        Self {
            follower: PathFollower::new(controller, path, params::PROFILE),
            decoder: Decoder::new(),
            summary: Summary::default(),
        }
    }

    /// The counters.
    pub fn summary(&self) -> Summary {
        Summary {
            decoder: self.decoder.stats(),
            ..self.summary
        }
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
        self.summary.bytes_in += bytes.len() as u32;
        let mut rest = bytes;
        while let Some(r) = self.decoder.decode(&mut rest, now_ms) {
            let Ok(packet) = r else { continue };
            if !is_sip(packet.kind()) {
                continue;
            }
            let Ok(sip) = Sip::decode(packet) else {
                self.summary.bad_sips += 1;
                continue;
            };
            let mut out = [0u8; 16];
            // The buffer is larger than any VEL2 packet (9 bytes).
            let Ok(step) = self.follower.step_sip(&sip, SIP_PERIOD_MS, &mut out) else {
                continue;
            };
            self.summary.sips += 1;
            tx.write_all(&out[..step.len])?;
            self.summary.bytes_out += step.len as u32;
        }
        Ok(())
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
    ) -> Result<Summary, Error<R::Error, W::Error>> {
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

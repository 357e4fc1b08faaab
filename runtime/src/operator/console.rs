//! The operator's side: [`Console`] encodes commands under the key with a
//! rising sequence number and checks what the robot sends back.

use super::decoder::{DecodeError, Decoder, DecoderStats};
use super::frame::{EncodeError, Frame, Key, MAX_PAYLOAD, write_frame};
use super::message::{self, Command, Report};

/// What the console has seen of the robot's frames. Every counter wraps.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ConsoleCounters {
    /// Reports accepted (authenticated, fresh, well-formed).
    pub reports: u32,
    /// Frames with a bad MAC.
    pub bad_mac: u32,
    /// Authenticated frames with a sequence number not above the last.
    pub replayed: u32,
    /// Authenticated frames of an unknown type or malformed payload.
    pub unknown: u32,
    /// The stream decoder's counters (line errors).
    pub decoder: DecoderStats,
}

/// Why a frame from the robot was not taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refused {
    /// A line error.
    Line(DecodeError),
    /// The MAC is not the key's.
    BadMac,
    /// The sequence number is not above the last one accepted.
    Replayed,
    /// Not a report, or a malformed one.
    Unknown,
}

impl core::fmt::Display for Refused {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Line(e) => write!(f, "line error: {e}"),
            Self::BadMac => f.write_str("bad MAC"),
            Self::Replayed => f.write_str("replayed"),
            Self::Unknown => f.write_str("not a report"),
        }
    }
}

/// One frame (or line error) from the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Received<'d> {
    /// The frame's bytes, when it was well-formed.
    pub frame: Option<Frame<'d>>,
    /// The report, or why it was refused.
    pub report: Result<Report, Refused>,
}

/// The operator's end of the link: an encoder with the key and the next
/// sequence number, and a decoder for the robot's reports.
///
/// Every command is sent with a sequence number above the last, starting
/// from `first_seq`; authenticated telemetry carries the last number the
/// robot accepted, and the console moves past it, so a console restarted
/// with a lower start is caught up by the robot's first telemetry.
#[derive(Debug, Clone)]
pub struct Console {
    key: Key,
    next_seq: u32,
    last_robot_seq: u32,
    decoder: Decoder,
    counters: ConsoleCounters,
}

impl Console {
    /// A console for `key` whose first command carries `first_seq` (at
    /// least 1: the robot accepts numbers above the last, initially 0).
    pub fn new(key: Key, first_seq: u32) -> Self {
        Self {
            key,
            next_seq: first_seq.max(1),
            last_robot_seq: 0,
            decoder: Decoder::new(),
            counters: ConsoleCounters::default(),
        }
    }

    /// The sequence number the next command gets.
    pub const fn next_seq(&self) -> u32 {
        self.next_seq
    }

    /// The counters so far.
    pub fn counters(&self) -> ConsoleCounters {
        ConsoleCounters {
            decoder: self.decoder.stats(),
            ..self.counters
        }
    }

    /// Writes `cmd` as a frame into `out` (at least
    /// [`MAX_FRAME`](super::MAX_FRAME) bytes suffices for any) and returns
    /// its length and sequence number.
    pub fn encode(
        &mut self,
        cmd: &Command<'_>,
        out: &mut [u8],
    ) -> Result<(usize, u32), EncodeError> {
        let mut payload = [0u8; MAX_PAYLOAD];
        let n = cmd.write_payload(&mut payload)?;
        let seq = self.next_seq;
        let len = write_frame(&self.key, cmd.kind(), seq, &payload[..n], out)?;
        self.next_seq = seq.wrapping_add(1);
        Ok((len, seq))
    }

    /// Consumes bytes from the front of `input` until one frame or line
    /// error is ready; `None` when `input` is used up.
    pub fn decode<'d>(&'d mut self, input: &mut &[u8], now_ms: u32) -> Option<Received<'d>> {
        let frame = match self.decoder.decode(input, now_ms)? {
            Ok(f) => f,
            Err(e) => {
                return Some(Received {
                    frame: None,
                    report: Err(Refused::Line(e)),
                });
            }
        };
        let c = &mut self.counters;
        let is_report = matches!(
            frame.kind,
            message::TELEMETRY | message::ACK | message::NACK
        );
        let report = if !is_report {
            // An operator's frame heard back (a radio that echoes, a shared
            // channel): never taken, and it must not move the sequence.
            c.unknown = c.unknown.wrapping_add(1);
            Err(Refused::Unknown)
        } else if !frame.authentic(&self.key) {
            c.bad_mac = c.bad_mac.wrapping_add(1);
            Err(Refused::BadMac)
        } else if frame.seq <= self.last_robot_seq {
            c.replayed = c.replayed.wrapping_add(1);
            Err(Refused::Replayed)
        } else {
            self.last_robot_seq = frame.seq;
            match Report::decode(frame.kind, frame.payload) {
                Some(r) => {
                    c.reports = c.reports.wrapping_add(1);
                    if let Report::Telemetry(t) = r {
                        self.next_seq = self.next_seq.max(t.last_seq.saturating_add(1));
                    }
                    Ok(r)
                }
                None => {
                    c.unknown = c.unknown.wrapping_add(1);
                    Err(Refused::Unknown)
                }
            }
        };
        Some(Received {
            frame: Some(frame),
            report,
        })
    }

    /// Checks the decoder's timeout without new bytes.
    pub fn poll(&mut self, now_ms: u32) -> Option<Received<'_>> {
        self.decode(&mut &[][..], now_ms)
    }
}

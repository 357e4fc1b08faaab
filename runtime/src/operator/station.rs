//! The robot's side: [`Station`], fed the radio's bytes and a ms clock,
//! deciding what the control loop does and what goes back.

use super::decoder::{DecodeError, Decoder, DecoderStats};
use super::frame::{EncodeError, Key, OVERHEAD, write_frame};
use super::message::{
    self, BadPayload, Decoded, FixedPath, NackReason, Param, Report, TELEMETRY_LEN, Telemetry,
    decode_command, is_command, state,
};
use crate::control::{ControlLoop, FULL_SPEED_PERMILLE};
use crate::controller::Controller;

/// ACKs and NACKs waiting to be sent; one more is dropped (and counted).
pub const OUTBOX: usize = 4;

/// The telemetry period until SET_PARAM changes it, ms (4 Hz).
pub const DEFAULT_TELEMETRY_MS: u16 = 250;

/// Bytes of a buffer that holds any frame the station sends (a TELEMETRY
/// frame is the longest).
pub const REPORT_BUFFER: usize = OVERHEAD + TELEMETRY_LEN;

/// What the station has seen. Every counter wraps.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counters {
    /// Authenticated commands with a fresh sequence number, carried out
    /// (authenticated STOPs included).
    pub good: u32,
    /// Frames dropped for a bad CRC: line errors.
    pub bad_checksum: u32,
    /// Frames dropped for a length byte out of range.
    pub bad_length: u32,
    /// Frames dropped because they stopped arriving.
    pub truncated: u32,
    /// Well-formed frames whose MAC is not the key's: forgeries, or another
    /// key (STOPs among them are still honoured).
    pub bad_mac: u32,
    /// Authenticated frames whose sequence number is not above the last
    /// accepted: replays (STOPs among them are still honoured).
    pub replayed: u32,
    /// Well-formed frames of a type that is not a command.
    pub unknown: u32,
    /// Authenticated commands with a malformed or out-of-range payload.
    pub bad_payload: u32,
    /// STOPs honoured, authenticated or not.
    pub stops: u32,
    /// ACKs and NACKs dropped because [`OUTBOX`] was full.
    pub outbox_full: u32,
    /// Bytes skipped while hunting for a frame.
    pub skipped_bytes: u32,
}

/// What one frame (or one dropped frame) did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Event {
    /// STOP honoured: the robot is held. `authenticated` is false for a
    /// STOP without a valid MAC or with an old sequence number.
    Stop {
        /// Whether it came with a valid MAC and a fresh sequence number.
        authenticated: bool,
    },
    /// START: the robot is released.
    Start,
    /// A new path: [`Station::take_path`].
    Path,
    /// A parameter set.
    Param(Param),
    /// PING: an ACK is queued.
    Ping,
    /// SET_START: where the robot is, [`Station::take_start`].
    Placed,
    /// Nothing was done.
    Dropped(Dropped),
}

/// Why a frame was dropped without being acted on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dropped {
    /// A line error: CRC, length byte or a frame cut short.
    Line(DecodeError),
    /// A well-formed frame of a type that is not a command.
    UnknownType(u8),
    /// A well-formed frame whose MAC is not the key's.
    BadMac {
        /// Its type.
        kind: u8,
        /// Its sequence number.
        seq: u32,
    },
    /// An authenticated frame with a sequence number not above the last.
    Replayed {
        /// Its type.
        kind: u8,
        /// Its sequence number.
        seq: u32,
    },
    /// An authenticated command whose payload was refused.
    BadPayload {
        /// Its type.
        kind: u8,
        /// Why.
        why: BadPayload,
    },
}

/// A queued ACK (`reason` 0) or NACK.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
struct Reply {
    kind: u8,
    reason: u8,
    seq: u32,
}

/// The robot's end of the operator link, sans-IO and without allocation.
///
/// Feed it what the radio's UART received ([`Station::decode`] or
/// [`Station::feed`]) with a millisecond clock; apply its decisions to the
/// control loop ([`Station::apply`]: the hold and the speed scale;
/// [`Station::take_path`]: a new path); after every control step ask it
/// for the frames to send ([`Station::transmit`]: ACKs and NACKs first,
/// then telemetry when due).
///
/// It starts **stopped**: the robot moves only after an authenticated
/// START. The rules it keeps are the module's ([`crate::operator`]).
#[derive(Debug, Clone)]
pub struct Station {
    key: super::Key,
    decoder: Decoder,
    last_seq: u32,
    tx_seq: u32,
    stopped: bool,
    unauthenticated_stop: bool,
    speed_permille: u16,
    path: Option<FixedPath>,
    new_path: bool,
    start: Option<message::StartPose>,
    telemetry_ms: u16,
    next_telemetry_ms: Option<u32>,
    outbox: [Reply; OUTBOX],
    queued: u8,
    counters: Counters,
}

impl Station {
    /// A station for `key`, stopped, with no path, at full speed.
    pub const fn new(key: Key) -> Self {
        Self {
            key,
            decoder: Decoder::new(),
            last_seq: 0,
            tx_seq: 0,
            stopped: true,
            unauthenticated_stop: false,
            speed_permille: FULL_SPEED_PERMILLE,
            path: None,
            new_path: false,
            start: None,
            telemetry_ms: DEFAULT_TELEMETRY_MS,
            next_telemetry_ms: None,
            outbox: [Reply {
                kind: 0,
                reason: 0,
                seq: 0,
            }; OUTBOX],
            queued: 0,
            counters: Counters {
                good: 0,
                bad_checksum: 0,
                bad_length: 0,
                truncated: 0,
                bad_mac: 0,
                replayed: 0,
                unknown: 0,
                bad_payload: 0,
                stops: 0,
                outbox_full: 0,
                skipped_bytes: 0,
            },
        }
    }

    /// The same, restoring the sequence numbers kept across a restart
    /// (in EEPROM, say): the last command accepted, and the last frame
    /// sent. Without this, a restarted robot accepts recorded frames
    /// again; see the module's rules.
    pub const fn with_sequences(mut self, last_accepted: u32, last_sent: u32) -> Self {
        self.last_seq = last_accepted;
        self.tx_seq = last_sent;
        self
    }

    /// Whether the robot is held: every control step must command
    /// VEL2(0, 0) ([`Station::apply`] sees to it).
    pub const fn stopped(&self) -> bool {
        self.stopped
    }

    /// The speed scale, ‰.
    pub const fn speed_scale(&self) -> u16 {
        self.speed_permille
    }

    /// The telemetry period, ms.
    pub const fn telemetry_period_ms(&self) -> u16 {
        self.telemetry_ms
    }

    /// The last path uploaded, if any.
    pub const fn path(&self) -> Option<&FixedPath> {
        self.path.as_ref()
    }

    /// Where SET_START last said the robot is, once (`None` until the
    /// next SET_START): the firmware hands it to
    /// `PathFollower::place_at`.
    pub fn take_start(&mut self) -> Option<message::StartPose> {
        self.start.take()
    }

    /// The path uploaded since the last call, if any (a copy: the station
    /// keeps its own, so a follower may borrow this one while the station
    /// goes on being fed).
    pub fn take_path(&mut self) -> Option<FixedPath> {
        if core::mem::take(&mut self.new_path) {
            self.path
        } else {
            None
        }
    }

    /// The sequence number of the last authenticated command accepted.
    pub const fn last_seq(&self) -> u32 {
        self.last_seq
    }

    /// The counters so far.
    pub fn counters(&self) -> Counters {
        let d: DecoderStats = self.decoder.stats();
        Counters {
            bad_checksum: d.bad_checksum,
            bad_length: d.bad_length,
            truncated: d.truncated,
            skipped_bytes: d.skipped_bytes,
            ..self.counters
        }
    }

    /// Applies the hold, the speed scale and a SET_START's placement (once,
    /// [`Station::take_start`]) to a control loop: call it after feeding
    /// the station (and after swapping in an uploaded path) and before the
    /// next step, so a STOP takes effect at that step (within one control
    /// period).
    pub fn apply<C: Controller<N, 2>, const N: usize>(&mut self, lp: &mut ControlLoop<'_, C, N>) {
        lp.set_stopped(self.stopped);
        lp.follower_mut().set_speed_scale(self.speed_permille);
        if let Some(p) = self.take_start() {
            lp.follower_mut().place_at(p.pose());
        }
    }

    /// Takes bytes that arrived at `now_ms` and discards the events.
    pub fn feed(&mut self, bytes: &[u8], now_ms: u32) {
        let mut rest = bytes;
        while self.decode(&mut rest, now_ms).is_some() {}
    }

    /// Checks the decoder's timeout without new bytes (a frame cut short
    /// on a silent line); `None` when nothing happened.
    pub fn poll(&mut self, now_ms: u32) -> Option<Event> {
        self.decode(&mut &[][..], now_ms)
    }

    /// Consumes bytes from the front of `input` until one frame is
    /// handled; `None` when `input` is used up. Call it until `None`.
    pub fn decode(&mut self, input: &mut &[u8], now_ms: u32) -> Option<Event> {
        let frame = match self.decoder.decode(input, now_ms)? {
            Ok(f) => f,
            Err(e) => return Some(Event::Dropped(Dropped::Line(e))),
        };
        let (kind, seq) = (frame.kind, frame.seq);
        if !is_command(kind) {
            self.counters.unknown = self.counters.unknown.wrapping_add(1);
            return Some(Event::Dropped(Dropped::UnknownType(kind)));
        }
        let authentic = frame.authentic(&self.key);
        let decoded = decode_command(kind, frame.payload);
        Some(self.handle(kind, seq, authentic, decoded))
    }

    fn handle(
        &mut self,
        kind: u8,
        seq: u32,
        authentic: bool,
        decoded: Result<Decoded, BadPayload>,
    ) -> Event {
        let c = &mut self.counters;
        let fresh = authentic && seq > self.last_seq;
        if kind == message::STOP {
            // Safety before availability: any well-formed STOP holds the
            // robot. Only an authenticated, fresh one moves the sequence.
            c.stops = c.stops.wrapping_add(1);
            if fresh {
                c.good = c.good.wrapping_add(1);
                self.last_seq = seq;
            } else if authentic {
                c.replayed = c.replayed.wrapping_add(1);
            } else {
                c.bad_mac = c.bad_mac.wrapping_add(1);
            }
            self.stopped = true;
            self.unauthenticated_stop = !fresh;
            self.queue(kind, seq, None);
            return Event::Stop {
                authenticated: fresh,
            };
        }
        if !authentic {
            c.bad_mac = c.bad_mac.wrapping_add(1);
            self.queue(kind, seq, Some(NackReason::BadMac));
            return Event::Dropped(Dropped::BadMac { kind, seq });
        }
        if !fresh {
            c.replayed = c.replayed.wrapping_add(1);
            self.queue(kind, seq, Some(NackReason::Replayed));
            return Event::Dropped(Dropped::Replayed { kind, seq });
        }
        // Authenticated and fresh: the sequence moves on even if the
        // payload is refused, so the same frame cannot be tried again.
        self.last_seq = seq;
        let decoded = match decoded {
            Ok(d) => d,
            Err(why) => {
                c.bad_payload = c.bad_payload.wrapping_add(1);
                self.queue(kind, seq, Some(NackReason::BadPayload(why)));
                return Event::Dropped(Dropped::BadPayload { kind, why });
            }
        };
        c.good = c.good.wrapping_add(1);
        let event = match (kind, decoded) {
            (message::START, _) => {
                self.stopped = false;
                self.unauthenticated_stop = false;
                Event::Start
            }
            (_, Decoded::Path(p)) => {
                self.path = Some(p);
                self.new_path = true;
                Event::Path
            }
            (_, Decoded::Start(p)) => {
                self.start = Some(p);
                Event::Placed
            }
            (_, Decoded::Param(p)) => {
                match p {
                    Param::SpeedScale(v) => self.speed_permille = v,
                    Param::TelemetryPeriod(ms) => self.telemetry_ms = ms,
                }
                Event::Param(p)
            }
            _ => Event::Ping,
        };
        self.queue(kind, seq, None);
        event
    }

    fn queue(&mut self, kind: u8, seq: u32, nack: Option<NackReason>) {
        let n = usize::from(self.queued);
        if n >= OUTBOX {
            self.counters.outbox_full = self.counters.outbox_full.wrapping_add(1);
            return;
        }
        self.outbox[n] = Reply {
            kind,
            reason: nack.map_or(0, NackReason::code),
            seq,
        };
        self.queued += 1;
    }

    /// `base` (pose, errors and wheels: [`Telemetry::from_step`]) with the
    /// station's state, speed scale, sequence and counters filled in.
    pub fn telemetry(&self, base: Telemetry) -> Telemetry {
        let c = self.counters();
        let sat = |v: u32| v.min(u32::from(u16::MAX)) as u16;
        let mut s = base.state & state::PATH_DONE;
        if self.stopped {
            s |= state::STOPPED;
        }
        if self.path.is_some() {
            s |= state::HAS_PATH;
        }
        if self.unauthenticated_stop {
            s |= state::UNAUTHENTICATED_STOP;
        }
        Telemetry {
            state: s,
            speed_permille: self.speed_permille,
            last_seq: self.last_seq,
            bad_checksum: sat(c.bad_checksum),
            bad_mac: sat(c.bad_mac),
            replayed: sat(c.replayed),
            stops: sat(c.stops),
            ..base
        }
    }

    /// Whether telemetry is due at `now_ms`.
    pub fn telemetry_due(&self, now_ms: u32) -> bool {
        self.next_telemetry_ms
            .is_none_or(|t| now_ms.wrapping_sub(t) < u32::MAX / 2)
    }

    /// The next frame to send at `now_ms`, written into `out` (at least
    /// [`REPORT_BUFFER`] bytes): a queued ACK or NACK, else a TELEMETRY
    /// frame of `base` ([`Station::telemetry`]) when its period is up;
    /// `Ok(None)` when there is nothing to send. Call it until `Ok(None)`.
    pub fn transmit(
        &mut self,
        now_ms: u32,
        base: &Telemetry,
        out: &mut [u8],
    ) -> Result<Option<usize>, EncodeError> {
        let report = if self.queued > 0 {
            let r = self.outbox[0];
            self.outbox.copy_within(1.., 0);
            self.queued -= 1;
            match NackReason::from_code(r.reason) {
                None => Report::Ack {
                    kind: r.kind,
                    seq: r.seq,
                },
                Some(reason) => Report::Nack {
                    kind: r.kind,
                    seq: r.seq,
                    reason,
                },
            }
        } else if self.telemetry_due(now_ms) {
            // On a grid of periods, not a period after this call; a late
            // call skips what it missed instead of sending a burst.
            let period = u32::from(self.telemetry_ms);
            let mut next = self
                .next_telemetry_ms
                .unwrap_or(now_ms)
                .wrapping_add(period);
            if now_ms.wrapping_sub(next) < u32::MAX / 2 {
                next = now_ms.wrapping_add(period);
            }
            self.next_telemetry_ms = Some(next);
            Report::Telemetry(self.telemetry(*base))
        } else {
            return Ok(None);
        };
        let mut payload = [0u8; TELEMETRY_LEN];
        let n = report.write_payload(&mut payload);
        let seq = self.tx_seq.wrapping_add(1);
        let len = write_frame(&self.key, report.kind(), seq, &payload[..n], out)?;
        self.tx_seq = seq;
        Ok(Some(len))
    }
}

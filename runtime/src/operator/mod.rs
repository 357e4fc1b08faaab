//! The operator link: STOP, START, a path and parameters from an operator
//! over a radio modem, telemetry back; framed, checksummed, authenticated,
//! sans-IO.
//!
//! - [`Station`]: the robot's side, fed the radio UART's bytes and a ms
//!   clock; it holds the robot, keeps the uploaded path and the speed
//!   scale, and writes ACK/NACK and TELEMETRY frames.
//! - [`Console`]: the operator's side, an encoder with the key and a
//!   rising sequence number, and a checker of the robot's reports.
//! - [`Decoder`], [`Frame`], [`write_frame`]: the framing both use.
//!
//! # The frame
//!
//! ```text
//! offset  bytes  field
//!      0      2  sync   A5 5A
//!      2      1  len    bytes from type through MAC: 13 + payload (13 ..= 143)
//!      3      1  type   01 STOP, 02 START, 03 SET_PATH, 04 SET_PARAM, 05 PING,
//!                       06 SET_START (operator → robot)
//!                       81 TELEMETRY, 82 ACK, 83 NACK (robot → operator)
//!      4      4  seq    u32, little-endian, rising per sender
//!      8      n  payload
//!    8+n      8  MAC    SipHash-2-4 under the 16-byte key of bytes 2 .. 8+n (len .. payload),
//!                       u64 little-endian
//!   16+n      2  CRC    CRC-16/CCITT-FALSE of bytes 2 .. 16+n (len .. MAC), little-endian
//! ```
//!
//! A frame is 18 bytes and its payload: 18 for STOP, START and PING, 23
//! for SET_PARAM, 57 for TELEMETRY, up to 148 for a polyline of
//! [`MAX_POINTS`] points. Integers are little-endian, as in P2OS.
//!
//! Payloads (coordinates and lengths in whole mm, i32, at most
//! [`MAX_COORD_MM`] in magnitude, in the path's frame: the odometry frame, unless a SET_START placed the robot):
//!
//! | type | payload |
//! |---|---|
//! | STOP, START, PING | none (a STOP's payload is ignored) |
//! | SET_PATH | shape u8 (0 circle, 1 ellipse, 2 polyline, 3 arcs), closed u8 (0/1), then i32s: circle `xc yc R`; ellipse `x1 y1 x2 y2 K`; polyline/arcs `x y` per point, 2 ..= 16 points |
//! | SET_PARAM | parameter u8, value i32: 1 speed scale ‰ (0 ..= 1000), 2 telemetry period ms (100 ..= 500) |
//! | SET_START | x, y mm i32, heading θ 0.01° i32 (−36000 ..= 36000): where the robot is now in the path's frame; the follower is placed so (`PathFollower::place_at`) at the next [`Station::apply`] and follows the path from its start |
//! | TELEMETRY | [`Telemetry`]: time ms u32, x, y mm i32, heading 0.01° i16, e mm i16, e′ mm/s i16, v_L, v_R mm/s i16, SIPs lost u16, state u8, speed ‰ u16, last accepted seq u32, bad CRC, bad MAC, replayed, STOPs u16 (39 bytes) |
//! | ACK | type u8, seq u32 of the command |
//! | NACK | type u8, seq u32, reason u8 (1 bad MAC, 2 replayed, 3 bad payload; 4, unknown type, is reserved: such frames get no answer) |
//!
//! Example vectors, under the key `00 01 02 … 0F` (the test
//! `operator::tests::vectors` holds them):
//!
//! ```text
//! STOP, seq 1:   A5 5A 0D 01 01 00 00 00 | C6 E6 3D A5 59 FD 21 DE | 58 E0
//! START, seq 2:  A5 5A 0D 02 02 00 00 00 | AB 08 8E 8D FD 5D 29 23 | 00 CE
//!                sync  len type seq        MAC (tag 0xDE21FD59A53DE6C6)   CRC (0xE058)
//! ```
//!
//! # The rules
//!
//! - **A line error is not a forgery.** The CRC is checked first: a frame
//!   whose CRC fails (or whose length byte is out of range, or which stops
//!   arriving for [`DEFAULT_TIMEOUT_MS`]) is counted as a line error and
//!   dropped, never acted on. Only a frame that passes it is *well-formed*,
//!   and only then is its MAC looked at, so the counters tell noise on the
//!   radio from someone without the key.
//! - **Commands need the key and a fresh sequence number.** START,
//!   SET_PATH, SET_PARAM, SET_START and PING are carried out only with a valid MAC and
//!   a sequence number above the last one accepted; forgeries (bad MAC) and
//!   replays (old number) are counted, answered with a NACK and dropped. A
//!   well-formed frame of an unknown type is counted and dropped.
//! - **STOP is honoured from any well-formed frame**, with or without a
//!   valid MAC, fresh or replayed: safety before availability. Whoever
//!   can put a well-formed frame on the channel can stop the robot (and
//!   could jam the radio anyway, which the robot cannot tell from a lost
//!   link); nobody without the key can make it move. A STOP without a
//!   valid MAC does not move the sequence number (a forged number near
//!   `u32::MAX` would otherwise lock the operator out), and telemetry flags
//!   it ([`message::state::UNAUTHENTICATED_STOP`]). After a STOP only an
//!   authenticated START releases the robot.
//! - **The station starts stopped.** After a reset the robot holds until
//!   an authenticated START.
//! - **The key never goes over the radio.** It is built into the firmware
//!   (or set over a wired link) and given to the console from a file or
//!   the command line. One key serves both directions: the type bytes of
//!   the two directions are disjoint, so a robot's frame replayed to the
//!   robot is an unknown type, never a command.
//! - **Sequence numbers across restarts.** The station accepts numbers
//!   above the last one it accepted; a restarted robot starts again from 0
//!   unless the firmware keeps it ([`Station::with_sequences`], from
//!   EEPROM), and until then frames recorded before the restart would be
//!   accepted again. A restarted console starts from the clock (`fuzzyc
//!   operator`: Unix seconds) and moves past the robot's last accepted
//!   number as soon as authenticated telemetry reports it.
//!
//! Why SipHash-2-4 and not HMAC-SHA-256: on an 8-bit MCU, SipHash's state
//! is four 64-bit words (32 bytes of RAM) and a 20-byte message costs 10
//! SipRounds of 64-bit adds, rotates and XORs, with no table; HMAC-SHA-256
//! needs 4 compressions of 64 rounds over 32-bit words for the same
//! message, a 64-byte block and a 256-byte constant table, some ten times
//! the work. A 64-bit tag gives a forger odds of 2⁻⁶⁴ a try, and a 9600-baud
//! radio allows some fifty tries a second.
//!
//! # In a firmware main loop
//!
//! ```
//! use fuzzy_runtime::control::{ControlLoop, PathFollower, StepClock};
//! use fuzzy_runtime::operator::{Key, REPORT_BUFFER, Station, Telemetry};
//! use fuzzy_runtime::p2os::P3DX;
//! use fuzzy_runtime::path::PathSpec;
//! # struct Straight;
//! # impl fuzzy_runtime::Controller<2, 2> for Straight {
//! #     fn eval(&mut self, _: [i32; 2]) -> [i32; 2] { [200, 200] }
//! # }
//! const KEY: Key = Key::new(*b"0123456789abcdef");
//! let mut station = Station::new(KEY);
//! let built_in = PathSpec::Circle { center: (0.0, 1500.0), radius: 1500.0 };
//! let mut lp = ControlLoop::new(PathFollower::new(Straight, built_in, P3DX), StepClock::Period(100));
//! let mut uploaded; // the path in use, borrowed by the loop
//! # let (radio_bytes, now_ms): (&[u8], u32) = (&[], 0);
//! // In the main loop, with the bytes the radio UART's interrupt buffered:
//! station.feed(radio_bytes, now_ms);
//! if let Some(p) = station.take_path() {
//!     let detached = lp.with_path(built_in); // the loop lets go of `uploaded`
//!     uploaded = p;
//!     lp = detached.with_path(uploaded.as_slice());
//! }
//! station.apply(&mut lp); // STOP: the next step sends VEL2(0, 0)
//! // ... lp.feed(robot_bytes, now_ms, |ev| ...) as before; after a step:
//! let mut out = [0u8; REPORT_BUFFER];
//! while let Ok(Some(n)) = station.transmit(now_ms, &Telemetry::default(), &mut out) {
//!     // radio_uart.write(&out[..n]);
//! #   let _ = n;
//! }
//! ```

mod console;
mod decoder;
pub mod frame;
pub mod message;
mod station;

#[cfg(test)]
mod tests;

pub use console::{Console, ConsoleCounters, Received, Refused};
pub use decoder::{DEFAULT_TIMEOUT_MS, DecodeError, Decoder, DecoderStats};
pub use frame::{
    EncodeError, Frame, FrameError, Key, KeyError, MAX_FRAME, MAX_PAYLOAD, OVERHEAD, crc16,
    write_frame, write_frame_with,
};
pub use message::{
    BadPayload, Command, FixedPath, NackReason, Param, Points, Report, Telemetry, kind_name,
};
pub use station::{Counters, DEFAULT_TELEMETRY_MS, Dropped, Event, OUTBOX, REPORT_BUFFER, Station};

/// The most points a SET_PATH polyline carries (and a [`Station`] keeps).
pub const MAX_POINTS: usize = 16;

/// The largest magnitude of a coordinate or length on the link, mm (1 km).
pub const MAX_COORD_MM: u32 = 1_000_000;

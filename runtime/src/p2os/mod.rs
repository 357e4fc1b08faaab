//! The P2OS / ARCOS protocol of Pioneer robots, sans-IO.
//!
//! - [`frame`]: framing and the checksum; [`Packet`] is a verified packet.
//! - [`Decoder`]: fed bytes one at a time or in slices, yields packets,
//!   resynchronises on garbage and counts what it drops.
//! - [`command`]: every client command, encoded into a caller's buffer,
//!   with VEL2's sign rule ([`Vel2`]).
//! - [`sip`], [`reply`]: the robot's packets.
//! - [`profile`]: conversion factors ([`RobotProfile`], [`P3DX`]) and the
//!   15-bit position unwrapping.
//! - [`link`]: the connection state machine.
//!
//! No I/O happens here: adapters sit at the edge (`host` with `std`).

pub mod command;
mod decoder;
#[cfg(feature = "std")]
mod describe;
pub mod frame;
pub mod link;
pub mod profile;
pub mod reply;
pub mod sip;
mod wire;

#[cfg(test)]
mod tests;

use core::fmt;

pub use command::{Arg, Command, CommandError, Vel2};
pub use decoder::{DEFAULT_TIMEOUT_MS, DecodeError, Decoder, DecoderStats};
#[cfg(feature = "std")]
pub use describe::{HexError, describe, parse_hex};
pub use frame::{FrameError, FrameInfo, MAX_PACKET_LEN, OwnedPacket, Packet, checksum};
pub use link::{Link, LinkConfig, LinkError, LinkEvent, LinkState, Output};
pub use profile::{Odometry, OdometryPose, P3DX, PositionUnwrapper, RobotProfile};
pub use reply::{ConfigLimits, ConfigReply, ConfigTail, EncoderReply, ReplyError, Sync2Reply};
pub use sip::{Sip, SipError, SipTail, Sonar, SonarReading};
pub use wire::{Cursor, PacketWriter};

/// Why a packet could not be written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EncodeError {
    /// The caller's buffer is smaller than the packet.
    BufferTooSmall {
        /// Bytes the packet needs.
        needed: usize,
    },
    /// The packet would exceed [`MAX_PACKET_LEN`].
    PacketTooLong {
        /// Its length.
        len: usize,
    },
    /// An integer argument's magnitude exceeds two bytes.
    ArgOutOfRange {
        /// The value.
        value: i32,
    },
}

impl fmt::Display for EncodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BufferTooSmall { needed } => {
                write!(f, "buffer too small: the packet needs {needed} bytes")
            }
            Self::PacketTooLong { len } => {
                write!(f, "packet of {len} bytes exceeds {MAX_PACKET_LEN}")
            }
            Self::ArgOutOfRange { value } => {
                write!(f, "integer argument {value} does not fit two bytes")
            }
        }
    }
}

impl core::error::Error for EncodeError {}

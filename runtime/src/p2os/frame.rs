//! Framing: `FA FB count type args… ck_hi ck_lo`, and the checksum.

use core::fmt;

use super::EncodeError;
use super::wire::PacketWriter;

/// The two header bytes every packet starts with.
pub const HEADER: [u8; 2] = [0xFA, 0xFB];

/// The longest packet the protocol allows, header and checksum included.
pub const MAX_PACKET_LEN: usize = 200;

/// Bytes of a packet that are not the type byte or its payload:
/// header (2), count (1) and checksum (2).
pub const OVERHEAD: usize = 5;

/// The longest payload (the bytes after the type byte, before the checksum).
pub const MAX_PAYLOAD_LEN: usize = MAX_PACKET_LEN - OVERHEAD - 1;

/// The smallest valid `count` byte: the type byte plus the two checksum bytes.
///
/// A count of 2 would describe a packet with no type byte, which no command
/// or reply has; it is rejected together with smaller counts.
pub const MIN_COUNT: u8 = 3;

/// The P2OS checksum of `body`, the bytes from the type byte through the
/// last argument byte.
///
/// The bytes are added as big-endian 16-bit words, keeping 16 bits after
/// each add; an odd last byte is XORed into the low byte. It is sent high
/// byte first.
pub fn checksum(body: &[u8]) -> u16 {
    let mut sum: u16 = 0;
    let mut words = body.chunks_exact(2);
    for w in &mut words {
        sum = sum.wrapping_add(u16::from_be_bytes([w[0], w[1]]));
    }
    if let [last] = words.remainder() {
        sum ^= u16::from(*last);
    }
    sum
}

/// A checksum-verified packet: its type (or command number) and payload.
///
/// The payload is borrowed, from a [`Decoder`](super::Decoder)'s buffer or
/// from a caller's bytes; [`OwnedPacket`] is the copied form.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Packet<'a> {
    kind: u8,
    payload: &'a [u8],
}

impl<'a> Packet<'a> {
    /// A packet to be written with [`Packet::write`].
    pub const fn new(kind: u8, payload: &'a [u8]) -> Self {
        Self { kind, payload }
    }

    /// Parses one complete frame (`FA FB count … ck_hi ck_lo`, nothing more),
    /// verifying header, length and checksum.
    pub fn parse(frame: &'a [u8]) -> Result<Self, FrameError> {
        let info = FrameInfo::inspect(frame)?;
        if info.checksum_ok() {
            Ok(Self::new(info.kind, info.payload))
        } else {
            Err(FrameError::BadChecksum {
                computed: info.computed,
                received: info.received,
            })
        }
    }

    /// The type byte (robot → client) or command number (client → robot).
    pub const fn kind(&self) -> u8 {
        self.kind
    }

    /// The bytes after the type byte, before the checksum.
    pub const fn payload(&self) -> &'a [u8] {
        self.payload
    }

    /// The length of this packet on the wire.
    pub const fn wire_len(&self) -> usize {
        self.payload.len() + OVERHEAD + 1
    }

    /// Writes the framed packet into `buf` and returns its length.
    pub fn write(&self, buf: &mut [u8]) -> Result<usize, EncodeError> {
        let mut w = PacketWriter::new(buf, self.kind);
        w.bytes(self.payload);
        w.finish()
    }

    /// Copies the packet into a fixed buffer.
    pub fn to_owned(&self) -> OwnedPacket {
        let mut payload = [0; MAX_PAYLOAD_LEN];
        let len = self.payload.len().min(MAX_PAYLOAD_LEN);
        payload[..len].copy_from_slice(&self.payload[..len]);
        OwnedPacket {
            kind: self.kind,
            len: len as u8,
            payload,
        }
    }
}

/// A packet copied out of the decoder into a fixed buffer (no allocation).
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct OwnedPacket {
    kind: u8,
    len: u8,
    payload: [u8; MAX_PAYLOAD_LEN],
}

impl OwnedPacket {
    /// The borrowed view.
    pub fn as_packet(&self) -> Packet<'_> {
        Packet::new(self.kind, &self.payload[..usize::from(self.len)])
    }

    /// The type byte or command number.
    pub const fn kind(&self) -> u8 {
        self.kind
    }

    /// The payload bytes.
    pub fn payload(&self) -> &[u8] {
        &self.payload[..usize::from(self.len)]
    }
}

impl fmt::Debug for OwnedPacket {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.as_packet().fmt(f)
    }
}

/// A frame whose header and length were checked, with both checksums
/// (for tools that show a packet even when its checksum is wrong).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameInfo<'a> {
    /// The type byte or command number.
    pub kind: u8,
    /// The payload bytes.
    pub payload: &'a [u8],
    /// The checksum computed over type and payload.
    pub computed: u16,
    /// The checksum carried by the frame.
    pub received: u16,
}

impl<'a> FrameInfo<'a> {
    /// Checks header and length of one complete frame; the checksum is
    /// reported, not enforced.
    pub fn inspect(frame: &'a [u8]) -> Result<Self, FrameError> {
        if frame.len() < 3 {
            return Err(FrameError::TooShort { len: frame.len() });
        }
        if frame[..2] != HEADER {
            return Err(FrameError::BadHeader);
        }
        let count = frame[2];
        let total = usize::from(count) + 3;
        if count < MIN_COUNT || total > MAX_PACKET_LEN {
            return Err(FrameError::BadLength { count });
        }
        if frame.len() != total {
            return Err(FrameError::LengthMismatch {
                expected: total,
                actual: frame.len(),
            });
        }
        let body = &frame[3..total - 2];
        Ok(Self {
            kind: body[0],
            payload: &body[1..],
            computed: checksum(body),
            received: u16::from_be_bytes([frame[total - 2], frame[total - 1]]),
        })
    }

    /// Whether the carried checksum matches.
    pub const fn checksum_ok(&self) -> bool {
        self.computed == self.received
    }
}

/// Why a byte slice is not one valid frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameError {
    /// Fewer than the three header bytes.
    TooShort {
        /// Bytes given.
        len: usize,
    },
    /// The frame does not start with `FA FB`.
    BadHeader,
    /// The count byte is below [`MIN_COUNT`] or the packet would exceed
    /// [`MAX_PACKET_LEN`].
    BadLength {
        /// The count byte.
        count: u8,
    },
    /// The slice is not as long as the count byte says.
    LengthMismatch {
        /// Length the count byte implies.
        expected: usize,
        /// Length given.
        actual: usize,
    },
    /// The checksum does not match.
    BadChecksum {
        /// Computed over the received bytes.
        computed: u16,
        /// Carried by the frame.
        received: u16,
    },
}

impl fmt::Display for FrameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TooShort { len } => write!(f, "frame too short ({len} bytes)"),
            Self::BadHeader => f.write_str("frame does not start with FA FB"),
            Self::BadLength { count } => write!(f, "bad count byte {count}"),
            Self::LengthMismatch { expected, actual } => {
                write!(f, "frame is {actual} bytes, count says {expected}")
            }
            Self::BadChecksum { computed, received } => write!(
                f,
                "bad checksum: computed {computed:04X}, received {received:04X}"
            ),
        }
    }
}

impl core::error::Error for FrameError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checksum_of_even_and_odd_bodies() {
        // 01 3B 01 00: 0x013B + 0x0100 = 0x023B.
        assert_eq!(checksum(&[0x01, 0x3B, 0x01, 0x00]), 0x023B);
        // 05 3B E8 03: 0x053B + 0xE803 = 0xED3E.
        assert_eq!(checksum(&[0x05, 0x3B, 0xE8, 0x03]), 0xED3E);
        // 12 34 56: 0x1234, then 0x56 XORed into the low byte: 0x1262.
        assert_eq!(checksum(&[0x12, 0x34, 0x56]), 0x1262);
        // FF FF + FF FF wraps: 0xFFFF + 0xFFFF = 0x1FFFE → 0xFFFE.
        assert_eq!(checksum(&[0xFF, 0xFF, 0xFF, 0xFF]), 0xFFFE);
    }

    #[test]
    fn parse_rejects_each_kind_of_bad_frame() {
        assert_eq!(Packet::parse(&[0xFA]), Err(FrameError::TooShort { len: 1 }));
        assert_eq!(
            Packet::parse(&[0xFA, 0xFC, 3, 0, 0, 0]),
            Err(FrameError::BadHeader)
        );
        assert_eq!(
            Packet::parse(&[0xFA, 0xFB, 2, 0, 0]),
            Err(FrameError::BadLength { count: 2 })
        );
        assert_eq!(
            Packet::parse(&[0xFA, 0xFB, 3, 0, 0]),
            Err(FrameError::LengthMismatch {
                expected: 6,
                actual: 5
            })
        );
        assert_eq!(
            Packet::parse(&[0xFA, 0xFB, 3, 1, 0, 2]),
            Err(FrameError::BadChecksum {
                computed: 0x0001,
                received: 0x0002
            })
        );
        let p = Packet::parse(&[0xFA, 0xFB, 3, 0x1D, 0, 0x1D]).unwrap();
        assert_eq!((p.kind(), p.payload()), (0x1D, &[][..]));
    }

    #[test]
    fn owned_packet_keeps_kind_and_payload() {
        let p = Packet::new(0x90, &[1, 2, 3]);
        let o = p.to_owned();
        assert_eq!(o.as_packet(), p);
        assert_eq!(o.kind(), 0x90);
        assert_eq!(o.payload(), &[1, 2, 3]);
    }
}

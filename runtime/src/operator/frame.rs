//! The frame: `A5 5A len type seq payload mac crc`, the CRC, the MAC and
//! the pre-shared key.

use core::fmt;

use siphasher::sip::SipHasher24;

/// The two sync bytes every frame starts with (not P2OS's `FA FB`, so a
/// frame sent to the wrong port is never taken for a packet).
pub const SYNC: [u8; 2] = [0xA5, 0x5A];

/// Bytes of the MAC (a 64-bit SipHash-2-4 tag).
pub const MAC_LEN: usize = 8;

/// Bytes of the CRC.
pub const CRC_LEN: usize = 2;

/// Bytes of a frame that are not its payload: sync (2), len (1), type (1),
/// seq (4), MAC (8) and CRC (2).
pub const OVERHEAD: usize = 2 + 1 + 1 + 4 + MAC_LEN + CRC_LEN;

/// The smallest `len` byte: a frame with no payload (type, seq, MAC).
pub const MIN_LEN: u8 = (1 + 4 + MAC_LEN) as u8;

/// The longest payload: a polyline of [`MAX_POINTS`](super::MAX_POINTS)
/// points (shape, flags and 8 bytes a point).
pub const MAX_PAYLOAD: usize = 2 + 8 * super::MAX_POINTS;

/// The largest `len` byte.
pub const MAX_LEN: u8 = MIN_LEN + MAX_PAYLOAD as u8;

/// The longest frame on the wire, and the decoder's buffer.
pub const MAX_FRAME: usize = OVERHEAD + MAX_PAYLOAD;

/// CRC-16/CCITT-FALSE (polynomial 0x1021, initial 0xFFFF, no reflection,
/// no final XOR), bit by bit: no table in flash. Its check value, the
/// CRC of `b"123456789"`, is 0x29B1. It detects every error of one, two
/// or three bits and every burst of up to 16 bits in a frame this short.
pub fn crc16(bytes: &[u8]) -> u16 {
    let mut crc: u16 = 0xFFFF;
    for &b in bytes {
        crc ^= u16::from(b) << 8;
        for _ in 0..8 {
            crc = if crc & 0x8000 != 0 {
                (crc << 1) ^ 0x1021
            } else {
                crc << 1
            };
        }
    }
    crc
}

/// The pre-shared 128-bit key of the MAC.
///
/// It is set when the firmware is built (or over a wired link) and never
/// sent over the radio. Its `Debug` shows no byte of it.
#[derive(Clone, PartialEq, Eq)]
pub struct Key([u8; 16]);

impl Key {
    /// A key from its 16 bytes.
    pub const fn new(bytes: [u8; 16]) -> Self {
        Self(bytes)
    }

    /// A key from 32 hexadecimal digits; ASCII whitespace and `:` or `-`
    /// between digits are ignored (`00112233-…` and a key file with a
    /// trailing newline both read).
    pub fn from_hex(text: &str) -> Result<Self, KeyError> {
        let mut bytes = [0u8; 16];
        let mut n = 0usize;
        for c in text.bytes() {
            if c.is_ascii_whitespace() || c == b':' || c == b'-' {
                continue;
            }
            let d = match c {
                b'0'..=b'9' => c - b'0',
                b'a'..=b'f' => c - b'a' + 10,
                b'A'..=b'F' => c - b'A' + 10,
                _ => return Err(KeyError::NotHex),
            };
            if n >= 32 {
                return Err(KeyError::Length { digits: n + 1 });
            }
            bytes[n / 2] |= if n.is_multiple_of(2) { d << 4 } else { d };
            n += 1;
        }
        if n != 32 {
            return Err(KeyError::Length { digits: n });
        }
        Ok(Self(bytes))
    }

    /// The MAC of `bytes` under this key: SipHash-2-4, 64 bits.
    pub fn mac(&self, bytes: &[u8]) -> u64 {
        SipHasher24::new_with_key(&self.0).hash(bytes)
    }
}

impl fmt::Debug for Key {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Key(..)")
    }
}

/// Why a key's text was refused. Neither variant holds any of the text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeyError {
    /// A character that is not a hex digit, whitespace, `:` or `-`.
    NotHex,
    /// Not 32 hex digits (at least this many were seen).
    Length {
        /// Digits seen.
        digits: usize,
    },
}

impl fmt::Display for KeyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotHex => {
                f.write_str("a key is 32 hexadecimal digits (16 bytes); found another character")
            }
            Self::Length { digits } => write!(
                f,
                "a key is 32 hexadecimal digits (16 bytes); found {digits}"
            ),
        }
    }
}

impl core::error::Error for KeyError {}

/// A frame whose sync, length and CRC were checked; its MAC is checked
/// apart ([`Frame::authentic`]), so a frame without a valid MAC can still
/// be looked at (for STOP, and to count it as a forgery).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Frame<'a> {
    /// The type byte.
    pub kind: u8,
    /// The sequence number.
    pub seq: u32,
    /// The payload.
    pub payload: &'a [u8],
    /// The MAC carried.
    pub mac: u64,
    /// The bytes the MAC covers: `len` through the payload.
    covered: &'a [u8],
    /// The whole frame, sync through CRC.
    raw: &'a [u8],
}

impl<'a> Frame<'a> {
    /// Checks one complete frame (sync through CRC, nothing more): sync,
    /// the length byte against the slice, and the CRC. The MAC is not
    /// checked.
    pub fn parse(frame: &'a [u8]) -> Result<Self, FrameError> {
        if frame.len() < 3 {
            return Err(FrameError::TooShort { len: frame.len() });
        }
        if frame[..2] != SYNC {
            return Err(FrameError::BadSync);
        }
        let len = frame[2];
        if !(MIN_LEN..=MAX_LEN).contains(&len) {
            return Err(FrameError::BadLength { len });
        }
        let total = usize::from(len) + 2 + 1 + CRC_LEN;
        if frame.len() != total {
            return Err(FrameError::LengthMismatch {
                expected: total,
                actual: frame.len(),
            });
        }
        let body = &frame[2..total - CRC_LEN];
        let computed = crc16(body);
        let received = u16::from_le_bytes([frame[total - 2], frame[total - 1]]);
        if computed != received {
            return Err(FrameError::BadChecksum { computed, received });
        }
        Ok(Self::from_checked(frame, total))
    }

    /// The frame in `buf[..total]`, whose sync, length and CRC are known
    /// good.
    pub(super) fn from_checked(buf: &'a [u8], total: usize) -> Self {
        let mac_at = total - CRC_LEN - MAC_LEN;
        let mut mac = [0u8; MAC_LEN];
        mac.copy_from_slice(&buf[mac_at..mac_at + MAC_LEN]);
        Self {
            kind: buf[3],
            seq: u32::from_le_bytes([buf[4], buf[5], buf[6], buf[7]]),
            payload: &buf[8..mac_at],
            mac: u64::from_le_bytes(mac),
            covered: &buf[2..mac_at],
            raw: &buf[..total],
        }
    }

    /// Whether the MAC is this key's for the frame's bytes. (A 64-bit
    /// comparison; its timing tells an attacker on a radio link nothing
    /// useful, as every guess costs a frame's airtime.)
    pub fn authentic(&self, key: &Key) -> bool {
        key.mac(self.covered) == self.mac
    }

    /// The length of the frame on the wire.
    pub const fn wire_len(&self) -> usize {
        self.payload.len() + OVERHEAD
    }

    /// The frame's bytes, sync through CRC (for logs).
    pub const fn bytes(&self) -> &'a [u8] {
        self.raw
    }
}

/// Writes a frame into `out` and returns its length: sync, `len`, type,
/// seq, payload, the MAC under `key` and the CRC.
pub fn write_frame(
    key: &Key,
    kind: u8,
    seq: u32,
    payload: &[u8],
    out: &mut [u8],
) -> Result<usize, EncodeError> {
    write_frame_with(kind, seq, payload, out, |covered| key.mac(covered))
}

/// [`write_frame`] with the MAC computed by `mac` from the bytes it
/// covers: for tests and tools that forge or corrupt frames on purpose.
pub fn write_frame_with(
    kind: u8,
    seq: u32,
    payload: &[u8],
    out: &mut [u8],
    mac: impl FnOnce(&[u8]) -> u64,
) -> Result<usize, EncodeError> {
    if payload.len() > MAX_PAYLOAD {
        return Err(EncodeError::PayloadTooLong { len: payload.len() });
    }
    let total = OVERHEAD + payload.len();
    if out.len() < total {
        return Err(EncodeError::BufferTooSmall { needed: total });
    }
    out[..2].copy_from_slice(&SYNC);
    out[2] = MIN_LEN + payload.len() as u8;
    out[3] = kind;
    out[4..8].copy_from_slice(&seq.to_le_bytes());
    out[8..8 + payload.len()].copy_from_slice(payload);
    let mac_at = 8 + payload.len();
    let tag = mac(&out[2..mac_at]);
    out[mac_at..mac_at + MAC_LEN].copy_from_slice(&tag.to_le_bytes());
    let crc = crc16(&out[2..mac_at + MAC_LEN]);
    out[total - 2..total].copy_from_slice(&crc.to_le_bytes());
    Ok(total)
}

/// Why a frame could not be written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EncodeError {
    /// The caller's buffer is smaller than the frame.
    BufferTooSmall {
        /// Bytes the frame needs.
        needed: usize,
    },
    /// The payload exceeds [`MAX_PAYLOAD`].
    PayloadTooLong {
        /// Its length.
        len: usize,
    },
    /// A polyline with fewer than 2 or more than
    /// [`MAX_POINTS`](super::MAX_POINTS) points.
    PointCount {
        /// Its points.
        points: usize,
    },
    /// A coordinate or length not finite or beyond
    /// [`MAX_COORD_MM`](super::MAX_COORD_MM).
    Coordinate,
}

impl fmt::Display for EncodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BufferTooSmall { needed } => {
                write!(f, "buffer too small: the frame needs {needed} bytes")
            }
            Self::PayloadTooLong { len } => {
                write!(f, "payload of {len} bytes exceeds {MAX_PAYLOAD}")
            }
            Self::PointCount { points } => write!(
                f,
                "a path sent to the robot has 2 to {} points; this one has {points}",
                super::MAX_POINTS
            ),
            Self::Coordinate => write!(
                f,
                "a path's coordinates and lengths must be finite and at most {} mm in magnitude",
                super::MAX_COORD_MM
            ),
        }
    }
}

impl core::error::Error for EncodeError {}

/// Why a byte slice is not one well-formed frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameError {
    /// Fewer than the three first bytes.
    TooShort {
        /// Bytes given.
        len: usize,
    },
    /// It does not start with `A5 5A`.
    BadSync,
    /// The `len` byte is outside [`MIN_LEN`]`..=`[`MAX_LEN`].
    BadLength {
        /// The `len` byte.
        len: u8,
    },
    /// The slice is not as long as the `len` byte says.
    LengthMismatch {
        /// Length the `len` byte implies.
        expected: usize,
        /// Length given.
        actual: usize,
    },
    /// The CRC does not match: a line error.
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
            Self::BadSync => f.write_str("frame does not start with A5 5A"),
            Self::BadLength { len } => write!(f, "bad length byte {len}"),
            Self::LengthMismatch { expected, actual } => {
                write!(
                    f,
                    "frame is {actual} bytes, its length byte says {expected}"
                )
            }
            Self::BadChecksum { computed, received } => write!(
                f,
                "bad CRC: computed {computed:04X}, received {received:04X}"
            ),
        }
    }
}

impl core::error::Error for FrameError {}

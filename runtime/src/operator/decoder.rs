//! The stream decoder for operator frames, both directions: bytes in as a
//! UART interrupt or a socket delivers them, CRC-checked frames out.

use core::fmt;

use super::frame::{CRC_LEN, Frame, MAX_FRAME, MAX_LEN, MIN_LEN, SYNC, crc16};

/// How long the decoder waits for the next byte of a started frame, ms.
///
/// Radio modems deliver a frame in bursts; 200 ms between two bytes is
/// far beyond any healthy gap at 9600 baud (1 ms a byte) and short enough
/// that a frame cut off by a fade does not hold the next one back.
pub const DEFAULT_TIMEOUT_MS: u32 = 200;

/// Counters kept by the [`Decoder`]. Every counter wraps.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DecoderStats {
    /// Well-formed frames yielded (sync, length and CRC good).
    pub frames: u32,
    /// Frames dropped for a wrong CRC: line errors.
    pub bad_checksum: u32,
    /// Headers dropped for a length byte out of range.
    pub bad_length: u32,
    /// Frames dropped because their bytes stopped arriving.
    pub truncated: u32,
    /// Bytes skipped while hunting for `A5 5A` (the bytes of dropped
    /// frames included).
    pub skipped_bytes: u32,
}

/// A frame the decoder dropped, and why.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DecodeError {
    /// The CRC did not match.
    BadChecksum,
    /// The length byte was out of range.
    BadLength {
        /// The length byte.
        len: u8,
    },
    /// No byte arrived for longer than the timeout in the middle of a frame.
    Truncated {
        /// Bytes of the frame received before the gap.
        received: usize,
    },
}

impl fmt::Display for DecodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadChecksum => f.write_str("bad CRC"),
            Self::BadLength { len } => write!(f, "bad length byte {len}"),
            Self::Truncated { received } => write!(f, "frame cut short after {received} bytes"),
        }
    }
}

impl core::error::Error for DecodeError {}

enum Scan {
    NeedMore,
    Frame(usize),
    Error(DecodeError),
}

/// A sans-IO frame decoder with a fixed [`MAX_FRAME`]-byte buffer.
///
/// It hunts for `A5` then `5A`, resynchronising on any other byte; when a
/// frame is dropped (CRC, length, timeout) the bytes after its `A5` are
/// scanned again, so a good frame swallowed by a corrupted length byte is
/// still found. Call [`Decoder::decode`] until it returns `None`: one call
/// yields at most one frame or error. The MAC is the caller's to check
/// ([`Frame::authentic`]).
#[derive(Debug, Clone)]
pub struct Decoder {
    buf: [u8; MAX_FRAME],
    len: usize,
    consumed: usize,
    last_byte_ms: u32,
    timeout_ms: u32,
    flushing: bool,
    stats: DecoderStats,
}

impl Default for Decoder {
    fn default() -> Self {
        Self::new()
    }
}

impl Decoder {
    /// A decoder with the default byte timeout ([`DEFAULT_TIMEOUT_MS`]).
    pub const fn new() -> Self {
        Self::with_timeout(DEFAULT_TIMEOUT_MS)
    }

    /// A decoder that drops a frame after `timeout_ms` without a byte.
    pub const fn with_timeout(timeout_ms: u32) -> Self {
        Self {
            buf: [0; MAX_FRAME],
            len: 0,
            consumed: 0,
            last_byte_ms: 0,
            timeout_ms,
            flushing: false,
            stats: DecoderStats {
                frames: 0,
                bad_checksum: 0,
                bad_length: 0,
                truncated: 0,
                skipped_bytes: 0,
            },
        }
    }

    /// The counters so far.
    pub const fn stats(&self) -> DecoderStats {
        self.stats
    }

    /// Whether part of a frame is waiting for more bytes.
    pub const fn is_mid_frame(&self) -> bool {
        self.len > self.consumed
    }

    /// Consumes bytes from the front of `input` until one frame or error
    /// is ready; `None` when `input` is used up and nothing is ready.
    /// `now_ms` is the caller's clock (wrapping).
    pub fn decode<'d>(
        &'d mut self,
        input: &mut &[u8],
        now_ms: u32,
    ) -> Option<Result<Frame<'d>, DecodeError>> {
        if self.consumed > 0 {
            self.drop_front(self.consumed);
            self.consumed = 0;
        }
        if self.len > 0
            && !self.flushing
            && now_ms.wrapping_sub(self.last_byte_ms) > self.timeout_ms
        {
            let received = self.len;
            self.stats.truncated = self.stats.truncated.wrapping_add(1);
            self.flushing = true;
            self.skip(1);
            return Some(Err(DecodeError::Truncated { received }));
        }
        loop {
            match self.scan() {
                Scan::Frame(total) => {
                    self.consumed = total;
                    self.stats.frames = self.stats.frames.wrapping_add(1);
                    return Some(Ok(Frame::from_checked(&self.buf[..total], total)));
                }
                Scan::Error(e) => {
                    let c = match e {
                        DecodeError::BadChecksum => &mut self.stats.bad_checksum,
                        DecodeError::BadLength { .. } => &mut self.stats.bad_length,
                        DecodeError::Truncated { .. } => &mut self.stats.truncated,
                    };
                    *c = c.wrapping_add(1);
                    self.skip(1);
                    return Some(Err(e));
                }
                Scan::NeedMore => {
                    if self.flushing {
                        let stale = self.len;
                        self.skip(stale);
                        self.flushing = false;
                    }
                    let (&b, rest) = input.split_first()?;
                    *input = rest;
                    self.buf[self.len] = b;
                    self.len += 1;
                    self.last_byte_ms = now_ms;
                }
            }
        }
    }

    /// Checks the timeout and drains frames already buffered, without new
    /// bytes: call it from the main loop so a frame cut short is reported
    /// even when the line stays silent.
    pub fn poll(&mut self, now_ms: u32) -> Option<Result<Frame<'_>, DecodeError>> {
        self.decode(&mut &[][..], now_ms)
    }

    fn skip(&mut self, n: usize) {
        self.stats.skipped_bytes = self.stats.skipped_bytes.wrapping_add(n as u32);
        self.drop_front(n);
    }

    fn drop_front(&mut self, n: usize) {
        let n = n.min(self.len);
        self.buf.copy_within(n..self.len, 0);
        self.len -= n;
    }

    fn scan(&mut self) -> Scan {
        loop {
            if self.len == 0 {
                return Scan::NeedMore;
            }
            if self.buf[0] != SYNC[0] {
                self.skip(1);
                continue;
            }
            if self.len < 2 {
                return Scan::NeedMore;
            }
            if self.buf[1] != SYNC[1] {
                self.skip(1);
                continue;
            }
            if self.len < 3 {
                return Scan::NeedMore;
            }
            let len = self.buf[2];
            if !(MIN_LEN..=MAX_LEN).contains(&len) {
                return Scan::Error(DecodeError::BadLength { len });
            }
            let total = usize::from(len) + 3 + CRC_LEN;
            if self.len < total {
                return Scan::NeedMore;
            }
            let computed = crc16(&self.buf[2..total - CRC_LEN]);
            let received = u16::from_le_bytes([self.buf[total - 2], self.buf[total - 1]]);
            return if computed == received {
                Scan::Frame(total)
            } else {
                Scan::Error(DecodeError::BadChecksum)
            };
        }
    }
}

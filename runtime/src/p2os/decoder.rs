//! The stream decoder: fed bytes as a UART interrupt delivers them, it
//! yields checksum-verified packets and typed errors.

use core::fmt;

use super::frame::{HEADER, MAX_PACKET_LEN, MIN_COUNT, Packet, checksum};

/// How long the decoder waits for the next byte of a started packet, in ms.
///
/// P2OS receivers wait about 100 ms for the rest of a packet. The limit is
/// applied to the gap between two bytes rather than to the whole packet: at
/// 9600 baud a 200-byte packet takes about 208 ms to arrive, so a limit on
/// the whole packet would cut long, healthy packets on slow links.
pub const DEFAULT_TIMEOUT_MS: u32 = 100;

/// Counters kept by the [`Decoder`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DecoderStats {
    /// Packets yielded.
    pub packets: u32,
    /// Packets dropped for a wrong checksum.
    pub bad_checksum: u32,
    /// Headers dropped for a count byte below 3 or a packet over 200 bytes.
    pub bad_length: u32,
    /// Packets dropped because their bytes stopped arriving.
    pub truncated: u32,
    /// Bytes skipped while hunting for `FA FB` (including the bytes of
    /// dropped packets).
    pub skipped_bytes: u32,
}

/// A packet the decoder dropped, and why.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DecodeError {
    /// The checksum did not match.
    BadChecksum {
        /// Computed over the received bytes.
        computed: u16,
        /// Carried by the packet.
        received: u16,
    },
    /// The count byte was below 3 or announced a packet over 200 bytes.
    BadLength {
        /// The count byte.
        count: u8,
    },
    /// No byte arrived for longer than the timeout in the middle of a packet.
    Truncated {
        /// Bytes of the packet received before the gap.
        received: usize,
    },
}

impl fmt::Display for DecodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadChecksum { computed, received } => write!(
                f,
                "bad checksum: computed {computed:04X}, received {received:04X}"
            ),
            Self::BadLength { count } => write!(f, "bad count byte {count}"),
            Self::Truncated { received } => {
                write!(f, "packet truncated after {received} bytes")
            }
        }
    }
}

impl core::error::Error for DecodeError {}

enum Scan {
    NeedMore,
    Packet(usize),
    Error(DecodeError),
}

/// A sans-IO P2OS packet decoder with a fixed 200-byte buffer.
///
/// Bytes are pushed in; packets come out borrowed from the decoder's
/// buffer. The decoder hunts for `FA` then `FB`, resynchronising on any
/// other byte. When a packet is dropped (bad checksum, bad length,
/// timeout), the bytes after its `FA` are scanned again, so a valid packet
/// swallowed by a corrupted count byte is still found.
///
/// Call [`Decoder::decode`] (or [`Decoder::poll`]) until it returns `None`:
/// one call yields at most one packet or error.
///
/// ```
/// use fuzzy_runtime::p2os::Decoder;
/// let mut dec = Decoder::new();
/// let mut bytes: &[u8] = &[0x00, 0xFA, 0xFB, 0x03, 0x1D, 0x00, 0x1D];
/// let packet = dec.decode(&mut bytes, 0).unwrap().unwrap();
/// assert_eq!(packet.kind(), 0x1D); // STOP
/// assert!(dec.decode(&mut bytes, 0).is_none());
/// ```
#[derive(Debug, Clone)]
pub struct Decoder {
    buf: [u8; MAX_PACKET_LEN],
    len: usize,
    /// Length of the packet yielded last, removed at the next call.
    consumed: usize,
    last_byte_ms: u32,
    timeout_ms: u32,
    /// After a timeout: the stale bytes are rescanned for complete packets,
    /// and an unfinished rest is discarded as part of the same truncation.
    flushing: bool,
    stats: DecoderStats,
}

impl Default for Decoder {
    fn default() -> Self {
        Self::new()
    }
}

impl Decoder {
    /// A decoder with the default ~100 ms byte timeout.
    pub const fn new() -> Self {
        Self::with_timeout(DEFAULT_TIMEOUT_MS)
    }

    /// A decoder that drops a packet after `timeout_ms` without a byte.
    pub const fn with_timeout(timeout_ms: u32) -> Self {
        Self {
            buf: [0; MAX_PACKET_LEN],
            len: 0,
            consumed: 0,
            last_byte_ms: 0,
            timeout_ms,
            flushing: false,
            stats: DecoderStats {
                packets: 0,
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

    /// Whether part of a packet is waiting for more bytes.
    pub const fn is_mid_packet(&self) -> bool {
        self.len > self.consumed
    }

    /// Forgets any partial packet (the counters are kept).
    pub fn reset(&mut self) {
        self.len = 0;
        self.consumed = 0;
        self.flushing = false;
    }

    /// Consumes bytes from the front of `input` until one packet or error
    /// is ready; `None` when `input` is used up and nothing is ready.
    ///
    /// `now_ms` is the caller's clock (wrapping); bytes taken in this call
    /// are stamped with it.
    pub fn decode<'d>(
        &'d mut self,
        input: &mut &[u8],
        now_ms: u32,
    ) -> Option<Result<Packet<'d>, DecodeError>> {
        if self.consumed > 0 {
            self.drop_front(self.consumed);
            self.consumed = 0;
        }
        if self.len > 0
            && !self.flushing
            && now_ms.wrapping_sub(self.last_byte_ms) > self.timeout_ms
        {
            let received = self.len;
            self.stats.truncated += 1;
            self.flushing = true;
            self.skip(1);
            return Some(Err(DecodeError::Truncated { received }));
        }
        loop {
            match self.scan() {
                Scan::Packet(total) => {
                    self.consumed = total;
                    self.stats.packets += 1;
                    let body = &self.buf[3..total - 2];
                    return Some(Ok(Packet::new(body[0], &body[1..])));
                }
                Scan::Error(e) => {
                    match e {
                        DecodeError::BadChecksum { .. } => self.stats.bad_checksum += 1,
                        DecodeError::BadLength { .. } => self.stats.bad_length += 1,
                        DecodeError::Truncated { .. } => self.stats.truncated += 1,
                    }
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

    /// Checks the timeout and drains packets already buffered, without new
    /// bytes. Call it from the main loop so a packet cut short is reported
    /// even when the line stays silent.
    pub fn poll(&mut self, now_ms: u32) -> Option<Result<Packet<'_>, DecodeError>> {
        self.decode(&mut &[][..], now_ms)
    }

    /// Pushes one byte (as from a UART interrupt) and returns the first
    /// packet or error it completes; call [`Decoder::poll`] until `None`
    /// for any further ones found when a dropped packet is rescanned.
    pub fn push(&mut self, byte: u8, now_ms: u32) -> Option<Result<Packet<'_>, DecodeError>> {
        let one = [byte];
        self.decode(&mut &one[..], now_ms)
    }

    fn skip(&mut self, n: usize) {
        self.stats.skipped_bytes += n as u32;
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
            if self.buf[0] != HEADER[0] {
                self.skip(1);
                continue;
            }
            if self.len < 2 {
                return Scan::NeedMore;
            }
            if self.buf[1] != HEADER[1] {
                self.skip(1);
                continue;
            }
            if self.len < 3 {
                return Scan::NeedMore;
            }
            let count = self.buf[2];
            let total = usize::from(count) + 3;
            if count < MIN_COUNT || total > MAX_PACKET_LEN {
                return Scan::Error(DecodeError::BadLength { count });
            }
            if self.len < total {
                return Scan::NeedMore;
            }
            let computed = checksum(&self.buf[3..total - 2]);
            let received = u16::from_be_bytes([self.buf[total - 2], self.buf[total - 1]]);
            return if computed == received {
                Scan::Packet(total)
            } else {
                Scan::Error(DecodeError::BadChecksum { computed, received })
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const STOP: [u8; 6] = [0xFA, 0xFB, 0x03, 0x1D, 0x00, 0x1D];
    const SYNC1: [u8; 6] = [0xFA, 0xFB, 0x03, 0x01, 0x00, 0x01];

    fn kinds(dec: &mut Decoder, mut bytes: &[u8], now: u32) -> ([u8; 8], usize, usize) {
        let (mut out, mut n, mut errs) = ([0; 8], 0, 0);
        while let Some(r) = dec.decode(&mut bytes, now) {
            match r {
                Ok(p) => {
                    out[n] = p.kind();
                    n += 1;
                }
                Err(_) => errs += 1,
            }
        }
        (out, n, errs)
    }

    #[test]
    fn byte_at_a_time_yields_on_the_last_byte() {
        let mut dec = Decoder::new();
        for &b in &STOP[..5] {
            assert!(dec.push(b, 0).is_none());
        }
        let p = dec.push(STOP[5], 0).unwrap().unwrap();
        assert_eq!(p.kind(), 0x1D);
        assert!(dec.poll(0).is_none());
        assert_eq!(dec.stats().packets, 1);
    }

    #[test]
    fn garbage_before_and_between_is_skipped() {
        let mut dec = Decoder::new();
        let mut bytes = [0u8; 16];
        bytes[..3].copy_from_slice(&[0x11, 0xFA, 0x22]);
        bytes[3..9].copy_from_slice(&STOP);
        bytes[9] = 0xFB;
        bytes[10..16].copy_from_slice(&SYNC1);
        let (k, n, errs) = kinds(&mut dec, &bytes, 0);
        assert_eq!((&k[..n], errs), (&[0x1D, 0x01][..], 0));
        assert_eq!(dec.stats().skipped_bytes, 4);
    }

    #[test]
    fn bad_checksum_is_reported_and_counted() {
        let mut dec = Decoder::new();
        let mut bad = STOP;
        bad[5] ^= 0x01;
        let r = dec.decode(&mut &bad[..], 0).unwrap();
        assert_eq!(
            r,
            Err(DecodeError::BadChecksum {
                computed: 0x001D,
                received: 0x001C
            })
        );
        assert_eq!(dec.stats().bad_checksum, 1);
    }

    #[test]
    fn bad_lengths_are_reported() {
        for count in [0u8, 1, 2, 198, 255] {
            let mut dec = Decoder::new();
            let r = dec.decode(&mut &[0xFA, 0xFB, count][..], 0).unwrap();
            assert_eq!(r, Err(DecodeError::BadLength { count }));
            assert_eq!(dec.stats().bad_length, 1);
        }
        // 197 is the largest count: a 200-byte packet. It only waits.
        let mut dec = Decoder::new();
        assert!(dec.decode(&mut &[0xFA, 0xFB, 197][..], 0).is_none());
        assert!(dec.is_mid_packet());
    }

    #[test]
    fn corrupted_count_does_not_swallow_the_next_packet() {
        // A header announcing 10 bytes, then a complete STOP: after the
        // checksum fails, the rescan finds the STOP inside.
        let mut bytes = [0u8; 13];
        bytes[..3].copy_from_slice(&[0xFA, 0xFB, 10]);
        bytes[3..9].copy_from_slice(&STOP);
        bytes[9..13].copy_from_slice(&[1, 2, 3, 4]);
        let mut dec = Decoder::new();
        let (k, n, errs) = kinds(&mut dec, &bytes, 0);
        assert_eq!((&k[..n], errs), (&[0x1D][..], 1));
    }

    #[test]
    fn a_gap_longer_than_the_timeout_truncates() {
        let mut dec = Decoder::new();
        assert!(dec.decode(&mut &STOP[..4], 1000).is_none());
        assert!(dec.poll(1100).is_none(), "100 ms is still within the limit");
        assert_eq!(
            dec.poll(1101),
            Some(Err(DecodeError::Truncated { received: 4 }))
        );
        assert!(dec.poll(1102).is_none());
        assert!(!dec.is_mid_packet());
        // The next packet decodes normally.
        let p = dec.decode(&mut &SYNC1[..], 1200).unwrap().unwrap();
        assert_eq!(p.kind(), 1);
        assert_eq!(dec.stats().truncated, 1);
    }

    #[test]
    fn late_bytes_start_afresh_after_a_truncation() {
        let mut dec = Decoder::new();
        assert!(dec.decode(&mut &STOP[..3], 0).is_none());
        let mut rest: &[u8] = &[0x1D, 0x00, 0x1D, 0xFA, 0xFB, 0x03, 0x01, 0x00, 0x01];
        assert_eq!(
            dec.decode(&mut rest, 500),
            Some(Err(DecodeError::Truncated { received: 3 }))
        );
        let p = dec.decode(&mut rest, 500).unwrap().unwrap();
        assert_eq!(p.kind(), 1);
    }
}

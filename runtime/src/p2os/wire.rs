//! Little-endian field reading and packet writing shared by all codecs.

use super::EncodeError;
use super::frame::{HEADER, MAX_PACKET_LEN, checksum};

/// Writes one framed packet into a caller's buffer, field by field.
///
/// Writes past the end of the buffer are counted, not performed, so
/// [`PacketWriter::finish`] can say how large a buffer was needed.
#[derive(Debug)]
pub struct PacketWriter<'b> {
    buf: &'b mut [u8],
    len: usize,
}

impl<'b> PacketWriter<'b> {
    /// Starts a packet of type (or command number) `kind`.
    pub fn new(buf: &'b mut [u8], kind: u8) -> Self {
        let mut w = Self { buf, len: 0 };
        w.bytes(&HEADER);
        w.u8(0); // count, filled in by finish
        w.u8(kind);
        w
    }

    /// Appends one byte.
    pub fn u8(&mut self, v: u8) {
        if let Some(slot) = self.buf.get_mut(self.len) {
            *slot = v;
        }
        self.len += 1;
    }

    /// Appends bytes.
    pub fn bytes(&mut self, v: &[u8]) {
        for &b in v {
            self.u8(b);
        }
    }

    /// Appends a little-endian `u16`.
    pub fn u16(&mut self, v: u16) {
        self.bytes(&v.to_le_bytes());
    }

    /// Appends a little-endian `i16`.
    pub fn i16(&mut self, v: i16) {
        self.bytes(&v.to_le_bytes());
    }

    /// Appends a little-endian `u32`.
    pub fn u32(&mut self, v: u32) {
        self.bytes(&v.to_le_bytes());
    }

    /// Appends a little-endian `i32`.
    pub fn i32(&mut self, v: i32) {
        self.bytes(&v.to_le_bytes());
    }

    /// Appends a NUL-terminated string (robot packets).
    pub fn cstr(&mut self, s: &str) {
        self.bytes(s.as_bytes());
        self.u8(0);
    }

    /// Writes count and checksum; returns the packet's length.
    pub fn finish(mut self) -> Result<usize, EncodeError> {
        let total = self.len + 2;
        if total > MAX_PACKET_LEN {
            return Err(EncodeError::PacketTooLong { len: total });
        }
        if total > self.buf.len() {
            return Err(EncodeError::BufferTooSmall { needed: total });
        }
        self.buf[2] = (total - 3) as u8;
        let ck = checksum(&self.buf[3..self.len]);
        let [hi, lo] = ck.to_be_bytes();
        self.u8(hi);
        self.u8(lo);
        Ok(total)
    }
}

/// Reads little-endian fields from a payload.
#[derive(Debug, Clone)]
pub struct Cursor<'a> {
    data: &'a [u8],
}

impl<'a> Cursor<'a> {
    /// Reads from `data`.
    pub const fn new(data: &'a [u8]) -> Self {
        Self { data }
    }

    /// Bytes not read yet.
    pub const fn rest(&self) -> &'a [u8] {
        self.data
    }

    /// Whether everything was read.
    pub const fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Takes `n` bytes.
    pub fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        if self.data.len() < n {
            return None;
        }
        let (head, tail) = self.data.split_at(n);
        self.data = tail;
        Some(head)
    }

    fn array<const N: usize>(&mut self) -> Option<[u8; N]> {
        self.take(N).and_then(|s| s.try_into().ok())
    }

    /// Reads a `u8`.
    pub fn u8(&mut self) -> Option<u8> {
        self.array::<1>().map(|[b]| b)
    }

    /// Reads an `i8`.
    pub fn i8(&mut self) -> Option<i8> {
        self.array().map(i8::from_le_bytes)
    }

    /// Reads a little-endian `u16`.
    pub fn u16(&mut self) -> Option<u16> {
        self.array().map(u16::from_le_bytes)
    }

    /// Reads a little-endian `i16`.
    pub fn i16(&mut self) -> Option<i16> {
        self.array().map(i16::from_le_bytes)
    }

    /// Reads a little-endian `u32`.
    pub fn u32(&mut self) -> Option<u32> {
        self.array().map(u32::from_le_bytes)
    }

    /// Reads a little-endian `i32`.
    pub fn i32(&mut self) -> Option<i32> {
        self.array().map(i32::from_le_bytes)
    }

    /// Reads a NUL-terminated string; `None` without a NUL or when the
    /// bytes are not UTF-8.
    pub fn cstr(&mut self) -> Option<&'a str> {
        let end = self.data.iter().position(|&b| b == 0)?;
        let s = core::str::from_utf8(&self.data[..end]).ok()?;
        self.data = &self.data[end + 1..];
        Some(s)
    }
}

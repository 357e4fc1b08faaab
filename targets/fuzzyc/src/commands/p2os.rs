//! `fuzzyc p2os decode`: P2OS packets from a serial capture, decoded for a
//! person debugging the line.

use std::io::Read as _;
use std::path::Path;
use std::process::ExitCode;

use fuzzy_runtime::p2os::{FrameInfo, HexError, MAX_PACKET_LEN, describe, parse_hex};

use crate::failure::Failure;
use clap::{Args, Subcommand};
use std::path::PathBuf;

/// `fuzzyc p2os ...`
#[derive(Debug, Subcommand)]
pub enum P2osCommand {
    /// Decode packets from a capture: hex text (`FA FB 03 1D 00 1D`; any
    /// number of packets a line, or a packet across lines), or raw bytes
    /// with `--raw`. Both are read as one byte stream, cut at `FA FB COUNT`
    /// headers; prints each packet's type, fields and checksum, and counts
    /// packets, bad checksums, junk bytes and a packet cut short at the end.
    Decode(P2osDecodeArgs),
}

/// `fuzzyc p2os decode`
#[derive(Debug, Args)]
pub struct P2osDecodeArgs {
    /// The capture; standard input if absent or `-`.
    pub file: Option<PathBuf>,
    /// The input is raw bytes as read from the serial line, not hex text.
    #[arg(long)]
    pub raw: bool,
}

/// What a capture held.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Tally {
    /// Complete packets (with a good or a bad checksum).
    pub packets: usize,
    /// Of them, those with a bad checksum.
    pub bad_checksum: usize,
    /// Bytes that belong to no packet.
    pub junk_bytes: usize,
    /// A packet cut short by the end of the capture (0 or 1).
    pub incomplete: usize,
}

impl Tally {
    /// The summary line.
    pub fn summary(&self) -> String {
        let plural =
            |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
        format!(
            "{}, {} with a bad checksum; {} of junk skipped; {} at the end",
            plural(self.packets, "packet", "packets"),
            self.bad_checksum,
            plural(self.junk_bytes, "byte", "bytes"),
            plural(self.incomplete, "incomplete packet", "incomplete packets"),
        )
    }
}

/// Runs `fuzzyc p2os decode`.
pub fn decode(args: &P2osDecodeArgs) -> Result<ExitCode, Failure> {
    let bytes = read(args.file.as_deref())?;
    // The same stream decoder for both: hex text is only another spelling
    // of the bytes, and remembers the line each byte came from.
    let (stream, lines) = if args.raw {
        (bytes, None)
    } else {
        let text = String::from_utf8(bytes).map_err(|_| {
            Failure::Usage("the input is not text: give --raw for a binary capture".into())
        })?;
        let (stream, lines) = hex_stream(&text)?;
        (stream, Some(lines))
    };
    let place = |at: usize| match &lines {
        Some(lines) => format!(", from line {}", lines[at]),
        None => String::new(),
    };
    let mut tally = Tally::default();
    for f in frames(&stream) {
        match f {
            Frame::Packet { bytes, .. } => {
                let line = describe(bytes);
                let bad = FrameInfo::inspect(bytes).is_ok_and(|i| !i.checksum_ok());
                tally.packets += 1;
                tally.bad_checksum += usize::from(bad);
                println!("{line}");
            }
            Frame::Junk { at, len } => {
                tally.junk_bytes += len;
                println!(
                    "({len} byte{} between packets skipped{})",
                    if len == 1 { "" } else { "s" },
                    place(at)
                );
            }
            Frame::Incomplete { at, len, expected } => {
                tally.incomplete += 1;
                let of =
                    expected.map_or(" (no count byte yet)".to_string(), |n| format!(" of {n}"));
                println!(
                    "(an incomplete packet at the end: {len}{of} bytes{})",
                    place(at)
                );
            }
        }
    }
    eprintln!("{}", tally.summary());
    Ok(ExitCode::SUCCESS)
}

/// Hex text as one byte stream (`#` starts a comment), and the line (from
/// 1) of each byte. A bad line is a usage error naming its line and column.
fn hex_stream(text: &str) -> Result<(Vec<u8>, Vec<usize>), Failure> {
    let (mut stream, mut lines) = (Vec::new(), Vec::new());
    for (k, raw) in text.lines().enumerate() {
        let data = raw.split('#').next().unwrap_or("");
        let bytes = parse_hex(data).map_err(|e| {
            let at = match e {
                HexError::BadDigit { at } => format!(", column {}", data[..at].chars().count() + 1),
                HexError::OddDigits => String::new(),
            };
            Failure::Usage(format!("line {}{at}: {e}", k + 1))
        })?;
        lines.extend(std::iter::repeat_n(k + 1, bytes.len()));
        stream.extend(bytes);
    }
    Ok((stream, lines))
}

fn read(file: Option<&Path>) -> Result<Vec<u8>, Failure> {
    match file {
        Some(p) if p != Path::new("-") => {
            std::fs::read(p).map_err(|e| Failure::Io(p.to_path_buf(), e))
        }
        _ => {
            let mut v = Vec::new();
            std::io::stdin()
                .read_to_end(&mut v)
                .map_err(|e| Failure::Io("standard input".into(), e))?;
            Ok(v)
        }
    }
}

/// A piece of a capture.
#[derive(Debug, PartialEq)]
enum Frame<'a> {
    /// `FA FB count …`, complete, checksum not yet checked.
    Packet {
        /// Offset in the stream.
        at: usize,
        /// The frame.
        bytes: &'a [u8],
    },
    /// Bytes that belong to no packet.
    Junk {
        /// Offset of the first.
        at: usize,
        /// How many.
        len: usize,
    },
    /// A header at the end whose packet the capture does not finish.
    Incomplete {
        /// Offset of its `FA`.
        at: usize,
        /// Bytes present.
        len: usize,
        /// Bytes its count announces (3 + count); `None` when the count
        /// byte itself is missing.
        expected: Option<usize>,
    },
}

/// The complete frame starting at `i`, if a header with a valid count
/// (3 to 197: at most 200 bytes) starts there and the stream holds it all.
fn frame_at(bytes: &[u8], i: usize) -> Option<&[u8]> {
    let rest = bytes.get(i..)?;
    let [0xFA, 0xFB, count, ..] = *rest else {
        return None;
    };
    let total = usize::from(count) + 3;
    (count >= 3 && total <= MAX_PACKET_LEN && total <= rest.len()).then(|| &rest[..total])
}

fn checksum_ok(frame: &[u8]) -> bool {
    FrameInfo::inspect(frame).is_ok_and(|i| i.checksum_ok())
}

/// Cuts a capture into packets by their `FA FB count` headers, keeping
/// packets whose checksum is wrong (the describer reports it), unless a
/// packet with a good checksum starts inside one: then the bad one was a
/// packet cut short (or junk) that swallowed the good one's first bytes,
/// and only the bytes before the good one are skipped. Headers with a count
/// below 3 or over 197 are junk; a header at the end that the capture does
/// not finish is an incomplete packet.
fn frames(bytes: &[u8]) -> Vec<Frame<'_>> {
    let mut out = Vec::new();
    let (mut i, mut junk_from) = (0, None::<usize>);
    let flush = |out: &mut Vec<Frame<'_>>, junk_from: &mut Option<usize>, i: usize| {
        if let Some(at) = junk_from.take() {
            out.push(Frame::Junk { at, len: i - at });
        }
    };
    while i < bytes.len() {
        if let Some(f) = frame_at(bytes, i) {
            let swallowed = !checksum_ok(f)
                && (i + 1..i + f.len()).any(|j| frame_at(bytes, j).is_some_and(checksum_ok));
            if !swallowed {
                flush(&mut out, &mut junk_from, i);
                out.push(Frame::Packet { at: i, bytes: f });
                i += f.len();
                continue;
            }
        } else if let Some(expected) = incomplete_at(bytes, i) {
            flush(&mut out, &mut junk_from, i);
            out.push(Frame::Incomplete {
                at: i,
                len: bytes.len() - i,
                expected,
            });
            return out;
        }
        junk_from.get_or_insert(i);
        i += 1;
    }
    flush(&mut out, &mut junk_from, i);
    out
}

/// When the bytes from `i` to the end are the start of a packet the
/// capture cuts short (`FA`, `FA FB`, or `FA FB count` with a valid count
/// and too few bytes after it): the length that packet would have, if its
/// count byte is there.
fn incomplete_at(bytes: &[u8], i: usize) -> Option<Option<usize>> {
    match bytes[i..] {
        [0xFA] | [0xFA, 0xFB] => Some(None),
        [0xFA, 0xFB, count, ..] => {
            let total = usize::from(count) + 3;
            (count >= 3 && total <= MAX_PACKET_LEN && total > bytes.len() - i)
                .then_some(Some(total))
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const STOP: [u8; 6] = [0xFA, 0xFB, 0x03, 0x1D, 0x00, 0x1D];

    #[test]
    fn frames_split_packets_and_garbage() {
        let bytes = [
            0x00, 0xFA, 0xFB, 0x03, 0x1D, 0x00, 0x1D, 0x55, 0xFA, 0xFB, 0x03, 0x00, 0x00, 0x00,
        ];
        assert_eq!(
            frames(&bytes),
            vec![
                Frame::Junk { at: 0, len: 1 },
                Frame::Packet {
                    at: 1,
                    bytes: &bytes[1..7]
                },
                Frame::Junk { at: 7, len: 1 },
                Frame::Packet {
                    at: 8,
                    bytes: &bytes[8..14]
                },
            ]
        );
    }

    #[test]
    fn headers_alone_are_junk_not_packets() {
        // Before: `FA FB FA` read as a 253-byte "packet" with a bad checksum.
        let bytes: Vec<u8> = [0xFA, 0xFB].repeat(1000);
        let f = frames(&bytes);
        assert_eq!(
            f,
            vec![
                Frame::Junk { at: 0, len: 1998 },
                Frame::Incomplete {
                    at: 1998,
                    len: 2,
                    expected: None
                }
            ]
        );
    }

    #[test]
    fn a_packet_cut_short_does_not_swallow_the_next() {
        // STOP without its last checksum byte, then a whole STOP.
        let mut bytes = STOP[..5].to_vec();
        bytes.extend(STOP);
        assert_eq!(
            frames(&bytes),
            vec![
                Frame::Junk { at: 0, len: 5 },
                Frame::Packet {
                    at: 5,
                    bytes: &STOP[..]
                }
            ]
        );
        // A bad checksum with no good packet inside stays a packet.
        let bad = [0xFA, 0xFB, 0x03, 0x1D, 0x00, 0x1E];
        assert_eq!(
            frames(&bad),
            vec![Frame::Packet {
                at: 0,
                bytes: &bad[..]
            }]
        );
        // The end of the capture in the middle of a packet.
        assert_eq!(
            frames(&STOP[..4]),
            vec![Frame::Incomplete {
                at: 0,
                len: 4,
                expected: Some(6)
            }]
        );
    }

    #[test]
    fn hex_lines_are_one_stream() {
        // Two packets on one line, and one split over two lines.
        let (s, lines) =
            hex_stream("FA FB 03 1D 00 1D FA FB 03 1D 00 1D\nFA FB 03  # half\n1D 00 1D\n")
                .unwrap();
        assert_eq!(s, STOP.repeat(3));
        assert_eq!(lines[12], 2);
        assert_eq!(lines[17], 3);
        assert_eq!(frames(&s).len(), 3);
        let e = hex_stream("FA FB\n  ZZ\n").unwrap_err().to_string();
        assert!(e.contains("line 2, column 3: not a hex digit"), "{e}");
    }

    #[test]
    fn the_summary_counts_each_kind() {
        let t = Tally {
            packets: 2,
            bad_checksum: 1,
            junk_bytes: 1,
            incomplete: 0,
        };
        assert_eq!(
            t.summary(),
            "2 packets, 1 with a bad checksum; 1 byte of junk skipped; 0 incomplete packets at the end"
        );
    }
}

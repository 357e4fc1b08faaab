//! `fuzzyc p2os decode`: P2OS packets from a serial capture, decoded for a
//! person debugging the line.

use std::io::Read as _;
use std::path::Path;
use std::process::ExitCode;

use fuzzy_runtime::p2os::{describe, parse_hex};

use crate::failure::Failure;
use clap::{Args, Subcommand};
use std::path::PathBuf;

/// `fuzzyc p2os ...`
#[derive(Debug, Subcommand)]
pub enum P2osCommand {
    /// Decode packets: hex, one packet a line (`FA FB 03 1D 00 1D`), or a raw
    /// capture with `--raw`; prints each packet's type, fields and checksum.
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

/// Runs `fuzzyc p2os decode`.
pub fn decode(args: &P2osDecodeArgs) -> Result<ExitCode, Failure> {
    let bytes = read(args.file.as_deref())?;
    let mut bad = 0usize;
    let mut count = 0usize;
    if args.raw {
        let frames = frames(&bytes);

        for f in &frames {
            match f {
                Frame::Packet(p) => {
                    let line = describe(p);
                    bad +=
                        usize::from(line.contains("checksum BAD") || line.contains("checksum bad"));
                    println!("{line}");
                    count += 1;
                }
                Frame::Garbage(n) => println!(
                    "({n} byte{} between packets skipped)",
                    if *n == 1 { "" } else { "s" }
                ),
            }
        }
    } else {
        let text = String::from_utf8(bytes).map_err(|_| {
            Failure::Usage("the input is not text: give --raw for a binary capture".into())
        })?;
        for (k, line) in text.lines().enumerate() {
            let line = line.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let packet =
                parse_hex(line).map_err(|e| Failure::Usage(format!("line {}: {e}", k + 1)))?;
            let described = describe(&packet);
            bad += usize::from(
                described.contains("checksum BAD") || described.contains("checksum bad"),
            );
            println!("{described}");
            count += 1;
        }
    }
    eprintln!(
        "{count} packet{}, {bad} with a bad checksum",
        if count == 1 { "" } else { "s" }
    );
    Ok(ExitCode::SUCCESS)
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

/// A piece of a raw capture.
#[derive(Debug, PartialEq)]
enum Frame<'a> {
    /// `FA FB count …`, complete, checksum not yet checked.
    Packet(&'a [u8]),
    /// Bytes that belong to no packet.
    Garbage(usize),
}

/// Cuts a raw capture into packets by their `FA FB count` headers, keeping
/// packets whose checksum is wrong (the describer reports it).
fn frames(bytes: &[u8]) -> Vec<Frame<'_>> {
    let mut out = Vec::new();
    let (mut i, mut skipped) = (0, 0);
    while i < bytes.len() {
        let count = bytes.get(i + 2).copied().unwrap_or(0);
        let end = i + 3 + count as usize;
        if bytes[i] == 0xFA && bytes.get(i + 1) == Some(&0xFB) && count >= 3 && end <= bytes.len() {
            if skipped > 0 {
                out.push(Frame::Garbage(skipped));
                skipped = 0;
            }
            out.push(Frame::Packet(&bytes[i..end]));
            i = end;
            continue;
        }
        skipped += 1;
        i += 1;
    }
    if skipped > 0 {
        out.push(Frame::Garbage(skipped));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_split_packets_and_garbage() {
        let bytes = [
            0x00, 0xFA, 0xFB, 0x03, 0x1D, 0x00, 0x1D, 0x55, 0xFA, 0xFB, 0x03, 0x00, 0x00, 0x00,
        ];
        assert_eq!(
            frames(&bytes),
            vec![
                Frame::Garbage(1),
                Frame::Packet(&bytes[1..7]),
                Frame::Garbage(1),
                Frame::Packet(&bytes[8..14]),
            ]
        );
    }
}

//! Human-readable lines for single packets (`std`).

use std::fmt::Write as _;
use std::string::String;
use std::vec::Vec;

use super::command::Command;
use super::frame::{FrameInfo, Packet};
use super::reply::{
    CONFIG_REPLY, ConfigReply, ENCODER_REPLY, EncoderReply, SYNC2_REPLY, Sync2Reply,
};
use super::sip::{Sip, is_sip};

/// Describes one framed packet on one line: its type name, its fields with
/// units, and whether the checksum is right.
///
/// Direction is guessed from the bytes: an empty payload or a single,
/// well-formed argument (`0x3B`/`0x1B`/`0x2B`) reads as a command;
/// anything else as a robot packet (SIP, SYNC2/CONFIG/ENCODER reply).
/// Values are raw units (the robot's profile is not known here), except
/// where the protocol fixes the unit.
pub fn describe(frame: &[u8]) -> String {
    let info = match FrameInfo::inspect(frame) {
        Ok(info) => info,
        Err(e) => return format!("not a packet: {e}"),
    };
    let packet = Packet::new(info.kind, info.payload);
    let mut line = String::new();
    let command = (!robot_packet(&packet))
        .then(|| Command::decode(packet).ok())
        .flatten();
    if let Some(cmd) = command {
        describe_command(&mut line, &cmd);
    }
    if line.is_empty() {
        describe_robot(&mut line, &packet);
    }
    let ck = if info.checksum_ok() {
        "checksum ok".to_string()
    } else {
        format!(
            "checksum BAD (computed {:04X}, received {:04X})",
            info.computed, info.received
        )
    };
    format!("{line}; {} bytes; {ck}", frame.len())
}

fn robot_packet(p: &Packet<'_>) -> bool {
    let payload = p.payload();
    let single_arg = match payload {
        [] => true,
        [0x3B | 0x1B, _, _] => true,
        [0x2B, len, rest @ ..] => usize::from(*len) == rest.len(),
        _ => false,
    };
    !single_arg || (is_sip(p.kind()) && !payload.is_empty())
}

fn describe_command(line: &mut String, cmd: &Command<'_>) {
    let name = cmd.name();
    let _ = match *cmd {
        Command::Enable(on) | Command::Sonar(on) => {
            write!(line, "{name} {}", if on { "on" } else { "off" })
        }
        Command::SetA(v) | Command::Move(v) | Command::Vel(v) => {
            let unit = match cmd {
                Command::SetA(_) => "mm/s²",
                Command::Move(_) => "mm",
                _ => "mm/s",
            };
            write!(line, "{name} {v} {unit}")
        }
        Command::SetV(v) => write!(line, "{name} max {v} mm/s"),
        Command::Rotate(v) | Command::RVel(v) => write!(line, "{name} {v} °/s"),
        Command::SetRV(v) => write!(line, "{name} max {v} °/s"),
        Command::SetRA(v) => write!(line, "{name} {v} °/s²"),
        Command::Head(v) | Command::DHead(v) => write!(line, "{name} {v}°"),
        Command::Encoder(v) => write!(line, "{name} {v}"),
        Command::Vel2(v) => write!(
            line,
            "VEL2 left {} right {} counts (×20 = {} / {} mm/s on a P3-DX)",
            v.left,
            v.right,
            i32::from(v.left) * 20,
            i32::from(v.right) * 20
        ),
        Command::Other { number, arg } => write!(line, "command {number} {arg:?}"),
        _ => write!(line, "{name}"),
    };
}

fn describe_robot(line: &mut String, p: &Packet<'_>) {
    let kind = p.kind();
    let _ = if is_sip(kind) {
        match Sip::decode(*p) {
            Ok(s) => {
                let _ = write!(
                    line,
                    "SIP {} x {} y {} th {} (angle units) vel L {} R {} (vel units) \
                     battery {:.1} V stall/bumpers {:04X} control {} flags {:04X} \
                     compass {}° sonar {}",
                    if s.moving { "moving" } else { "stopped" },
                    s.x & 0x7FFF,
                    s.y & 0x7FFF,
                    s.th,
                    s.left_vel,
                    s.right_vel,
                    s.battery_volts(),
                    s.stall_bumpers,
                    s.control,
                    s.flags,
                    s.compass_deg(),
                    s.sonar.len(),
                );
                for r in s.sonar.iter() {
                    let _ = write!(line, " #{}={}", r.number, r.range);
                }
                write!(line, " tail fields {}", s.tail.present())
            }
            Err(e) => write!(line, "SIP (malformed: {e})"),
        }
    } else if kind == SYNC2_REPLY {
        match Sync2Reply::decode(*p) {
            Ok(r) => write!(
                line,
                "SYNC2 reply name {:?} class {:?} subclass {:?}",
                r.name, r.class, r.subclass
            ),
            Err(e) => write!(line, "SYNC2 reply (malformed: {e})"),
        }
    } else if kind == CONFIG_REPLY {
        match ConfigReply::decode(*p) {
            Ok(r) => {
                let _ = write!(
                    line,
                    "CONFIG reply type {:?} subtype {:?} serial {:?}",
                    r.robot_type, r.subtype, r.serial
                );
                let _ = match r.limits {
                    Some(l) => write!(
                        line,
                        " name {:?} max vel {} mm/s max rot vel {} °/s accel {} decel {} mm/s² \
                         SIP cycle {} ms watchdog {} ms",
                        l.name,
                        l.trans_vel_max,
                        l.rot_vel_max,
                        l.trans_accel,
                        l.trans_decel,
                        l.sip_cycle_ms,
                        l.watchdog_ms
                    ),
                    None => Ok(()),
                };
                if r.tail.present() > 0 {
                    line.push(';');
                    let _ = r.tail.describe(line);
                }
                if r.rest.is_empty() {
                    Ok(())
                } else {
                    write!(line, "; {} more bytes", r.rest.len())
                }
            }
            Err(e) => write!(line, "CONFIG reply (malformed: {e})"),
        }
    } else if kind == ENCODER_REPLY {
        match EncoderReply::decode(*p) {
            Ok(r) => write!(
                line,
                "ENCODER reply left {} right {} ticks",
                r.left, r.right
            ),
            Err(e) => write!(line, "ENCODER reply (malformed: {e})"),
        }
    } else {
        write!(line, "packet type {kind:#04X} payload {:02X?}", p.payload())
    };
}

/// Why a hex line could not be parsed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum HexError {
    /// A character that is not a hex digit, separator or `0x` prefix.
    BadDigit {
        /// Its byte offset in the line.
        at: usize,
    },
    /// An odd number of digits in a run.
    OddDigits,
}

impl std::fmt::Display for HexError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::BadDigit { at } => write!(f, "not a hex digit at offset {at}"),
            Self::OddDigits => f.write_str("odd number of hex digits"),
        }
    }
}

impl std::error::Error for HexError {}

/// Parses a line of hex bytes: `FA FB 03 1D 00 1D`, `fafb031d001d`,
/// `0xFA,0xFB …`; spaces, commas, colons and dashes separate bytes.
pub fn parse_hex(line: &str) -> Result<Vec<u8>, HexError> {
    let mut out = Vec::new();
    let bytes = line.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        if c.is_ascii_whitespace() || matches!(c, b',' | b':' | b'-') {
            i += 1;
            continue;
        }
        if c == b'0' && matches!(bytes.get(i + 1), Some(b'x' | b'X')) {
            i += 2;
        }
        let start = i;
        while i < bytes.len() && bytes[i].is_ascii_hexdigit() {
            i += 1;
        }
        if i == start {
            return Err(HexError::BadDigit { at: i });
        }
        let run = &line[start..i];
        if run.len() & 1 == 1 {
            return Err(HexError::OddDigits);
        }
        for pair in run.as_bytes().chunks(2) {
            let s = std::str::from_utf8(pair).map_err(|_| HexError::BadDigit { at: start })?;
            out.push(u8::from_str_radix(s, 16).map_err(|_| HexError::BadDigit { at: start })?);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_lines_in_several_spellings() {
        let want = vec![0xFA, 0xFB, 0x03, 0x1D, 0x00, 0x1D];
        assert_eq!(parse_hex("FA FB 03 1D 00 1D"), Ok(want.clone()));
        assert_eq!(parse_hex("fafb031d001d"), Ok(want.clone()));
        assert_eq!(parse_hex("0xFA, 0xFB, 0x03,0x1D:00-1D\n"), Ok(want));
        assert_eq!(parse_hex("FA G0"), Err(HexError::BadDigit { at: 3 }));
        assert_eq!(parse_hex("FAF"), Err(HexError::OddDigits));
    }

    #[test]
    fn commands_are_named_with_units() {
        let d = describe(&parse_hex("FA FB 06 05 1B E8 03 ED 1E").unwrap());
        assert_eq!(d, "SETA -1000 mm/s²; 9 bytes; checksum ok");
        let d = describe(&parse_hex("FA FB 06 20 1B F1 09 11 24").unwrap());
        assert!(d.starts_with("VEL2 left -10 right 15 counts"), "{d}");
        let d = describe(&parse_hex("FA FB 03 1D 00 1C").unwrap());
        assert_eq!(
            d,
            "STOP; 6 bytes; checksum BAD (computed 001D, received 001C)"
        );
        assert!(describe(&[0xFA]).starts_with("not a packet"));
    }

    #[test]
    fn robot_packets_are_named() {
        let mut buf = [0u8; 64];
        let n = Sync2Reply {
            name: "fuzzy-robot",
            class: "Pioneer",
            subclass: "p3dx",
        }
        .encode(&mut buf)
        .unwrap();
        let d = describe(&buf[..n]);
        assert!(
            d.starts_with("SYNC2 reply name \"fuzzy-robot\" class \"Pioneer\""),
            "{d}"
        );
        assert!(d.ends_with("checksum ok"));
        let n = EncoderReply { left: 5, right: -7 }
            .encode(&mut buf)
            .unwrap();
        assert!(describe(&buf[..n]).starts_with("ENCODER reply left 5 right -7 ticks"));
        let mut sip = Sip {
            x: 100,
            battery: 125,
            ..Sip::default()
        };
        sip.moving = true;
        let n = sip.encode(&mut buf).unwrap();
        let d = describe(&buf[..n]);
        assert!(d.starts_with("SIP moving x 100 y 0"), "{d}");
        assert!(d.contains("battery 12.5 V"), "{d}");
    }
}

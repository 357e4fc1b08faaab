//! Client → robot commands: numbers, argument encoding, VEL2.

use core::fmt;

use super::EncodeError;
use super::frame::Packet;
use super::wire::PacketWriter;

/// Command numbers (byte 3 of a client → robot packet).
pub mod number {
    /// SYNC0, the first handshake step.
    pub const SYNC0: u8 = 0;
    /// PULSE keeps the link alive; the same bytes as SYNC0.
    pub const PULSE: u8 = 0;
    /// SYNC1, the second handshake step.
    pub const SYNC1: u8 = 1;
    /// OPEN starts the robot's servers and SIPs (same number as SYNC1).
    pub const OPEN: u8 = 1;
    /// SYNC2, the third handshake step.
    pub const SYNC2: u8 = 2;
    /// CLOSE ends the session (same number as SYNC2).
    pub const CLOSE: u8 = 2;
    /// ENABLE: int 1 motors on, 0 off.
    pub const ENABLE: u8 = 4;
    /// SETA: translational acceleration (positive) or deceleration (negative), mm/s².
    pub const SETA: u8 = 5;
    /// SETV: maximum translational velocity, mm/s.
    pub const SETV: u8 = 6;
    /// SETO: odometry to (0, 0, 0).
    pub const SETO: u8 = 7;
    /// MOVE: relative distance, mm.
    pub const MOVE: u8 = 8;
    /// ROTATE: rotational velocity, °/s.
    pub const ROTATE: u8 = 9;
    /// SETRV: maximum rotational velocity, °/s.
    pub const SETRV: u8 = 10;
    /// VEL: translational velocity, mm/s.
    pub const VEL: u8 = 11;
    /// HEAD: absolute heading, 0–359°.
    pub const HEAD: u8 = 12;
    /// DHEAD: relative heading, °.
    pub const DHEAD: u8 = 13;
    /// CONFIG: int 1; the robot answers with a type 0x20 packet.
    pub const CONFIG: u8 = 18;
    /// ENCODER: int 2 continuous, 0 stop; replies of type 0x90.
    pub const ENCODER: u8 = 19;
    /// RVEL: rotational velocity, °/s.
    pub const RVEL: u8 = 21;
    /// SETRA: as SETA, for rotation, °/s².
    pub const SETRA: u8 = 23;
    /// SONAR: int 1 on, 0 off.
    pub const SONAR: u8 = 28;
    /// STOP: stop both wheels.
    pub const STOP: u8 = 29;
    /// VEL2: both wheel speeds in one int (see [`super::Vel2`]).
    pub const VEL2: u8 = 32;
    /// ESTOP: emergency stop.
    pub const ESTOP: u8 = 55;
}

/// Argument type byte: positive integer.
pub const ARG_INT_POS: u8 = 0x3B;
/// Argument type byte: negative integer (the magnitude follows).
pub const ARG_INT_NEG: u8 = 0x1B;
/// Argument type byte: string (a length byte, then the characters).
pub const ARG_STR: u8 = 0x2B;

/// The largest integer magnitude an argument can carry (two bytes).
pub const MAX_INT_MAGNITUDE: u32 = 0xFFFF;

/// A command argument as it travels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arg<'a> {
    /// No argument.
    None,
    /// An integer: sign byte (`0x3B`/`0x1B`), then the magnitude,
    /// little-endian; `-0xFFFF..=0xFFFF`.
    Int(i32),
    /// A string: `0x2B`, a length byte, then the bytes (no NUL).
    Str(&'a [u8]),
}

impl<'a> Arg<'a> {
    /// Writes the argument's bytes.
    fn write(&self, w: &mut PacketWriter<'_>) -> Result<(), EncodeError> {
        match *self {
            Arg::None => {}
            Arg::Int(v) => {
                let mag = v.unsigned_abs();
                if mag > MAX_INT_MAGNITUDE {
                    return Err(EncodeError::ArgOutOfRange { value: v });
                }
                w.u8(if v < 0 { ARG_INT_NEG } else { ARG_INT_POS });
                w.u16(mag as u16);
            }
            Arg::Str(s) => {
                let len = u8::try_from(s.len())
                    .map_err(|_| EncodeError::PacketTooLong { len: s.len() + 8 })?;
                w.u8(ARG_STR);
                w.u8(len);
                w.bytes(s);
            }
        }
        Ok(())
    }

    /// Parses the argument of a command packet's payload.
    pub fn parse(payload: &'a [u8]) -> Result<Self, CommandError> {
        match payload {
            [] => Ok(Arg::None),
            [ARG_INT_POS, lo, hi, ..] => Ok(Arg::Int(i32::from(u16::from_le_bytes([*lo, *hi])))),
            [ARG_INT_NEG, lo, hi, ..] => Ok(Arg::Int(-i32::from(u16::from_le_bytes([*lo, *hi])))),
            [ARG_STR, len, rest @ ..] => rest
                .get(..usize::from(*len))
                .map(Arg::Str)
                .ok_or(CommandError::BadArg),
            _ => Err(CommandError::BadArg),
        }
    }
}

/// VEL2's argument: both wheel speeds as signed 8-bit counts of
/// `Vel2Divisor` mm/s.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Vel2 {
    /// Left wheel, counts (high byte).
    pub left: i8,
    /// Right wheel, counts (low byte).
    pub right: i8,
}

impl Vel2 {
    /// Counts from wheel speeds in mm/s: each speed divided by `divisor`,
    /// rounded to nearest (halves away from zero), saturated to −128..127.
    ///
    /// A `divisor` of 0 is treated as 1.
    pub fn from_mm_s(left_mm_s: i32, right_mm_s: i32, divisor: u8) -> Self {
        let d = i32::from(divisor.max(1));
        let count = |v: i32| {
            let half = d / 2;
            let q = if v >= 0 {
                v.saturating_add(half) / d
            } else {
                v.saturating_sub(half) / d
            };
            q.clamp(i32::from(i8::MIN), i32::from(i8::MAX)) as i8
        };
        Self {
            left: count(left_mm_s),
            right: count(right_mm_s),
        }
    }

    /// The wheel speeds in mm/s, `(left, right)`.
    pub fn to_mm_s(self, divisor: u8) -> (i32, i32) {
        let d = i32::from(divisor.max(1));
        (i32::from(self.left) * d, i32::from(self.right) * d)
    }

    /// The 16-bit value sent: the bit pattern `left_byte << 8 | right_byte`
    /// read as a signed 16-bit integer (so a backwards left wheel makes it
    /// negative). Never `left * 256 + right`, which borrows a count from
    /// the left wheel when the right one is negative.
    pub fn to_arg(self) -> i16 {
        i16::from_be_bytes([self.left as u8, self.right as u8])
    }

    /// The robot's reading of an int argument: apply the sign, then split
    /// the low 16 bits into the right (low) and left (high) bytes.
    pub fn from_arg(value: i32) -> Self {
        let [_, _, hi, lo] = value.to_be_bytes();
        Self {
            left: hi as i8,
            right: lo as i8,
        }
    }
}

/// A client → robot command.
///
/// SYNC0 and PULSE are the same bytes ([`Command::Pulse`]); SYNC1/OPEN and
/// SYNC2/CLOSE share numbers and differ by the int argument the client
/// library sends with OPEN and CLOSE.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command<'a> {
    /// PULSE, also SYNC0 (number 0, no argument).
    Pulse,
    /// SYNC1 (number 1, no argument).
    Sync1,
    /// SYNC2 (number 2, no argument).
    Sync2,
    /// OPEN (number 1 with int 1).
    Open,
    /// CLOSE (number 2 with int 1).
    Close,
    /// ENABLE: motors on (`true`) or off.
    Enable(bool),
    /// SETA: acceleration (positive) or deceleration (negative), mm/s².
    SetA(i16),
    /// SETV: maximum velocity, mm/s.
    SetV(i16),
    /// SETO: odometry to (0, 0, 0).
    SetO,
    /// MOVE: relative distance, mm.
    Move(i16),
    /// ROTATE: rotational velocity, °/s.
    Rotate(i16),
    /// SETRV: maximum rotational velocity, °/s.
    SetRV(i16),
    /// VEL: translational velocity, mm/s.
    Vel(i16),
    /// HEAD: absolute heading, 0–359°.
    Head(i16),
    /// DHEAD: relative heading, °.
    DHead(i16),
    /// CONFIG (int 1): ask for the type 0x20 reply.
    Config,
    /// ENCODER: 2 continuous, 0 stop.
    Encoder(i16),
    /// RVEL: rotational velocity, °/s.
    RVel(i16),
    /// SETRA: rotational acceleration (positive) or deceleration (negative), °/s².
    SetRA(i16),
    /// SONAR: on (`true`) or off.
    Sonar(bool),
    /// STOP both wheels.
    Stop,
    /// VEL2: both wheel speeds.
    Vel2(Vel2),
    /// ESTOP: emergency stop.
    EStop,
    /// Any other command number with its argument.
    Other {
        /// The command number.
        number: u8,
        /// Its argument.
        arg: Arg<'a>,
    },
}

impl Command<'static> {
    /// SYNC0: the same bytes as PULSE.
    pub const SYNC0: Self = Command::Pulse;
}

impl<'a> Command<'a> {
    /// The command number and argument this command travels as.
    pub fn wire(&self) -> (u8, Arg<'a>) {
        use number as n;
        let int = |v: i16| Arg::Int(i32::from(v));
        let flag = |b: bool| Arg::Int(i32::from(b));
        match *self {
            Command::Pulse => (n::PULSE, Arg::None),
            Command::Sync1 => (n::SYNC1, Arg::None),
            Command::Sync2 => (n::SYNC2, Arg::None),
            Command::Open => (n::OPEN, Arg::Int(1)),
            Command::Close => (n::CLOSE, Arg::Int(1)),
            Command::Enable(on) => (n::ENABLE, flag(on)),
            Command::SetA(v) => (n::SETA, int(v)),
            Command::SetV(v) => (n::SETV, int(v)),
            Command::SetO => (n::SETO, Arg::None),
            Command::Move(v) => (n::MOVE, int(v)),
            Command::Rotate(v) => (n::ROTATE, int(v)),
            Command::SetRV(v) => (n::SETRV, int(v)),
            Command::Vel(v) => (n::VEL, int(v)),
            Command::Head(v) => (n::HEAD, int(v)),
            Command::DHead(v) => (n::DHEAD, int(v)),
            Command::Config => (n::CONFIG, Arg::Int(1)),
            Command::Encoder(v) => (n::ENCODER, int(v)),
            Command::RVel(v) => (n::RVEL, int(v)),
            Command::SetRA(v) => (n::SETRA, int(v)),
            Command::Sonar(on) => (n::SONAR, flag(on)),
            Command::Stop => (n::STOP, Arg::None),
            Command::Vel2(v) => (n::VEL2, int(v.to_arg())),
            Command::EStop => (n::ESTOP, Arg::None),
            Command::Other { number, arg } => (number, arg),
        }
    }

    /// Writes the framed command into `buf`; returns its length.
    pub fn encode(&self, buf: &mut [u8]) -> Result<usize, EncodeError> {
        let (number, arg) = self.wire();
        let mut w = PacketWriter::new(buf, number);
        arg.write(&mut w)?;
        w.finish()
    }

    /// Reads a command from a packet (the robot's side).
    ///
    /// Number 1 without an argument is SYNC1, with one OPEN; number 2
    /// likewise SYNC2 and CLOSE. Commands that take no argument ignore one.
    pub fn decode(packet: Packet<'a>) -> Result<Self, CommandError> {
        use number as n;
        let arg = Arg::parse(packet.payload())?;
        let int = || match arg {
            Arg::Int(v) => Ok(v),
            Arg::None => Err(CommandError::MissingArg),
            Arg::Str(_) => Err(CommandError::BadArg),
        };
        let small = || {
            int().and_then(|v| {
                i16::try_from(v).map_err(|_| CommandError::ArgOutOfRange { value: v })
            })
        };
        Ok(match packet.kind() {
            n::PULSE => Command::Pulse,
            n::SYNC1 if arg == Arg::None => Command::Sync1,
            n::OPEN => Command::Open,
            n::SYNC2 if arg == Arg::None => Command::Sync2,
            n::CLOSE => Command::Close,
            n::ENABLE => Command::Enable(int()? != 0),
            n::SETA => Command::SetA(small()?),
            n::SETV => Command::SetV(small()?),
            n::SETO => Command::SetO,
            n::MOVE => Command::Move(small()?),
            n::ROTATE => Command::Rotate(small()?),
            n::SETRV => Command::SetRV(small()?),
            n::VEL => Command::Vel(small()?),
            n::HEAD => Command::Head(small()?),
            n::DHEAD => Command::DHead(small()?),
            n::CONFIG => Command::Config,
            n::ENCODER => Command::Encoder(small()?),
            n::RVEL => Command::RVel(small()?),
            n::SETRA => Command::SetRA(small()?),
            n::SONAR => Command::Sonar(int()? != 0),
            n::STOP => Command::Stop,
            n::VEL2 => Command::Vel2(Vel2::from_arg(int()?)),
            n::ESTOP => Command::EStop,
            number => Command::Other { number, arg },
        })
    }

    /// The command's name as the protocol documents it.
    pub fn name(&self) -> &'static str {
        match self {
            Command::Pulse => "PULSE/SYNC0",
            Command::Sync1 => "SYNC1",
            Command::Sync2 => "SYNC2",
            Command::Open => "OPEN",
            Command::Close => "CLOSE",
            Command::Enable(_) => "ENABLE",
            Command::SetA(_) => "SETA",
            Command::SetV(_) => "SETV",
            Command::SetO => "SETO",
            Command::Move(_) => "MOVE",
            Command::Rotate(_) => "ROTATE",
            Command::SetRV(_) => "SETRV",
            Command::Vel(_) => "VEL",
            Command::Head(_) => "HEAD",
            Command::DHead(_) => "DHEAD",
            Command::Config => "CONFIG",
            Command::Encoder(_) => "ENCODER",
            Command::RVel(_) => "RVEL",
            Command::SetRA(_) => "SETRA",
            Command::Sonar(_) => "SONAR",
            Command::Stop => "STOP",
            Command::Vel2(_) => "VEL2",
            Command::EStop => "ESTOP",
            Command::Other { .. } => "command",
        }
    }

    /// Whether the command sets the wheels in motion (and so must not be
    /// sent while the robot's status is stale).
    pub fn is_motion(&self) -> bool {
        matches!(
            self,
            Command::Move(_)
                | Command::Rotate(_)
                | Command::Vel(_)
                | Command::Head(_)
                | Command::DHead(_)
                | Command::RVel(_)
                | Command::Vel2(_)
        )
    }
}

/// Why a packet is not a well-formed command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CommandError {
    /// The argument's type byte is unknown or its bytes are cut short.
    BadArg,
    /// The command needs an integer argument and has none.
    MissingArg,
    /// The integer does not fit the command's 16-bit signed field.
    ArgOutOfRange {
        /// The value received.
        value: i32,
    },
}

impl fmt::Display for CommandError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadArg => f.write_str("malformed command argument"),
            Self::MissingArg => f.write_str("missing integer argument"),
            Self::ArgOutOfRange { value } => write!(f, "argument {value} out of range"),
        }
    }
}

impl core::error::Error for CommandError {}

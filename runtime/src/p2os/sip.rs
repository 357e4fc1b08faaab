//! The standard SIP (server information packet), types 0x32 and 0x33.

use core::fmt;

use super::EncodeError;
use super::frame::Packet;
use super::wire::{Cursor, PacketWriter};

/// SIP type sent while the robot is stopped.
pub const SIP_STOPPED: u8 = 0x32;
/// SIP type sent while the robot is moving.
pub const SIP_MOVING: u8 = 0x33;

/// Whether `kind` is a standard SIP type.
pub const fn is_sip(kind: u8) -> bool {
    matches!(kind, SIP_STOPPED | SIP_MOVING)
}

/// One sonar reading: the sonar's number and its range in range units.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SonarReading {
    /// Sonar number (0-based).
    pub number: u8,
    /// Range, × RangeConvFactor → mm.
    pub range: u16,
}

/// The sonar readings of a SIP, borrowed as their raw 3-byte records.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Sonar<'a> {
    raw: &'a [u8],
}

impl<'a> Sonar<'a> {
    /// Size of one record on the wire: number (u8) and range (u16).
    pub const RECORD_LEN: usize = 3;

    /// Readings over raw records; `None` if `raw` is not a whole number of
    /// records or holds more than 255.
    pub fn from_raw(raw: &'a [u8]) -> Option<Self> {
        (raw.chunks_exact(Self::RECORD_LEN).remainder().is_empty()
            && raw.len() / Self::RECORD_LEN <= 255)
            .then_some(Self { raw })
    }

    /// Writes `readings` as raw records into `out`; returns the readings
    /// over the written bytes, or `None` if `out` is too small.
    pub fn write(readings: &[SonarReading], out: &'a mut [u8]) -> Option<Self> {
        let n = readings.len() * Self::RECORD_LEN;
        if n > out.len() || readings.len() > 255 {
            return None;
        }
        for (r, chunk) in readings.iter().zip(out.chunks_exact_mut(Self::RECORD_LEN)) {
            let [lo, hi] = r.range.to_le_bytes();
            chunk.copy_from_slice(&[r.number, lo, hi]);
        }
        Some(Self { raw: &out[..n] })
    }

    /// Number of readings.
    pub const fn len(&self) -> usize {
        self.raw.len() / Self::RECORD_LEN
    }

    /// Whether there are no readings.
    pub const fn is_empty(&self) -> bool {
        self.raw.is_empty()
    }

    /// The raw records.
    pub const fn raw(&self) -> &'a [u8] {
        self.raw
    }

    /// The `i`-th reading.
    pub fn get(&self, i: usize) -> Option<SonarReading> {
        let c = self
            .raw
            .get(i * Self::RECORD_LEN..(i + 1) * Self::RECORD_LEN)?;
        Some(SonarReading {
            number: c[0],
            range: u16::from_le_bytes([c[1], c[2]]),
        })
    }

    /// The readings in order.
    pub fn iter(&self) -> impl Iterator<Item = SonarReading> + 'a {
        self.raw
            .chunks_exact(Self::RECORD_LEN)
            .map(|c| SonarReading {
                number: c[0],
                range: u16::from_le_bytes([c[1], c[2]]),
            })
    }
}

/// The optional fields after the sonar readings, each present only if the
/// packet is long enough. They form a prefix: a field is `Some` only if all
/// before it are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SipTail {
    /// Gripper state.
    pub grip_state: Option<u8>,
    /// Selected analog port.
    pub anport: Option<u8>,
    /// Analog reading of that port.
    pub analog: Option<u8>,
    /// Digital inputs.
    pub digin: Option<u8>,
    /// Digital outputs.
    pub digout: Option<u8>,
    /// Battery, decivolts, as BATTERY (13.0 V is 130) but on 16 bits: the
    /// "×10" of its name is volts × 10, not BATTERY × 10.
    pub battery_x10: Option<u16>,
    /// Charge state.
    pub charge_state: Option<u8>,
    /// Rotational velocity, 0.1 °/s.
    pub rot_vel: Option<i16>,
    /// Fault flags.
    pub fault_flags: Option<u16>,
    /// Lateral velocity.
    pub lat_vel: Option<i16>,
    /// Temperature, °C.
    pub temperature: Option<i8>,
    /// State of charge, %.
    pub state_of_charge: Option<u8>,
    /// Firmware clock, µs (newer firmware).
    pub time_us: Option<u32>,
    /// More flags (newer firmware).
    pub extra_flags: Option<u32>,
}

/// Number of optional fields a SIP may carry.
pub const TAIL_FIELDS: usize = 14;

impl SipTail {
    /// Every field present, with the given values (for tests and the
    /// simulator): `battery_x10` in decivolts, `rot_vel` in 0.1 °/s,
    /// `time_us` in µs.
    pub const fn full(battery_x10: u16, rot_vel: i16, time_us: u32) -> Self {
        Self {
            grip_state: Some(0),
            anport: Some(0),
            analog: Some(0),
            digin: Some(0),
            digout: Some(0),
            battery_x10: Some(battery_x10),
            charge_state: Some(0),
            rot_vel: Some(rot_vel),
            fault_flags: Some(0),
            lat_vel: Some(0),
            temperature: Some(25),
            state_of_charge: Some(100),
            time_us: Some(time_us),
            extra_flags: Some(0),
        }
    }

    /// How many leading fields are present.
    pub fn present(&self) -> usize {
        let f = [
            self.grip_state.is_some(),
            self.anport.is_some(),
            self.analog.is_some(),
            self.digin.is_some(),
            self.digout.is_some(),
            self.battery_x10.is_some(),
            self.charge_state.is_some(),
            self.rot_vel.is_some(),
            self.fault_flags.is_some(),
            self.lat_vel.is_some(),
            self.temperature.is_some(),
            self.state_of_charge.is_some(),
            self.time_us.is_some(),
            self.extra_flags.is_some(),
        ];
        f.iter().take_while(|&&p| p).count()
    }

    /// Keeps the first `n` fields and drops the rest (a packet cut after
    /// its `n`-th optional field).
    pub fn cut(mut self, n: usize) -> Self {
        let keep = |i: usize| i < n;
        macro_rules! cut {
            ($($i:expr => $f:ident),*) => { $( if !keep($i) { self.$f = None; } )* };
        }
        cut!(0 => grip_state, 1 => anport, 2 => analog, 3 => digin, 4 => digout,
             5 => battery_x10, 6 => charge_state, 7 => rot_vel, 8 => fault_flags,
             9 => lat_vel, 10 => temperature, 11 => state_of_charge, 12 => time_us,
             13 => extra_flags);
        self
    }

    fn decode(c: &mut Cursor<'_>) -> Result<Self, SipError> {
        let mut t = Self::default();
        macro_rules! field {
            ($f:ident, $read:ident) => {
                if c.is_empty() {
                    return Ok(t);
                }
                t.$f = Some(c.$read().ok_or(SipError::Truncated {
                    field: stringify!($f),
                })?);
            };
        }
        field!(grip_state, u8);
        field!(anport, u8);
        field!(analog, u8);
        field!(digin, u8);
        field!(digout, u8);
        field!(battery_x10, u16);
        field!(charge_state, u8);
        field!(rot_vel, i16);
        field!(fault_flags, u16);
        field!(lat_vel, i16);
        field!(temperature, i8);
        field!(state_of_charge, u8);
        field!(time_us, u32);
        field!(extra_flags, u32);
        Ok(t)
    }

    fn write(&self, w: &mut PacketWriter<'_>) {
        macro_rules! field {
            ($f:ident, $write:ident) => {
                match self.$f {
                    Some(v) => w.$write(v),
                    None => return,
                }
            };
        }
        field!(grip_state, u8);
        field!(anport, u8);
        field!(analog, u8);
        field!(digin, u8);
        field!(digout, u8);
        field!(battery_x10, u16);
        field!(charge_state, u8);
        field!(rot_vel, i16);
        field!(fault_flags, u16);
        field!(lat_vel, i16);
        match self.temperature {
            Some(v) => w.u8(v as u8),
            None => return,
        }
        field!(state_of_charge, u8);
        field!(time_us, u32);
        field!(extra_flags, u32);
    }
}

/// A decoded standard SIP. Positions and angles are in the robot's raw
/// units; [`RobotProfile`](super::RobotProfile) converts them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Sip<'a> {
    /// Type 0x33 (moving) rather than 0x32 (stopped).
    pub moving: bool,
    /// XPOS as received; 15 significant bits.
    pub x: u16,
    /// YPOS as received; 15 significant bits.
    pub y: u16,
    /// THPOS, angle units, from the x-axis.
    pub th: i16,
    /// Left wheel velocity, × VelConvFactor → mm/s.
    pub left_vel: i16,
    /// Right wheel velocity, × VelConvFactor → mm/s.
    pub right_vel: i16,
    /// Battery, decivolts.
    pub battery: u8,
    /// Stall and bumper bits.
    pub stall_bumpers: u16,
    /// Heading set-point, angle units.
    pub control: i16,
    /// Flags: bit 0 motors on, bits 1–4 sonar arrays, bit 5 e-stop.
    pub flags: u16,
    /// Compass, 2° units.
    pub compass: u8,
    /// Sonar readings.
    pub sonar: Sonar<'a>,
    /// Optional fields.
    pub tail: SipTail,
    /// Bytes after the last known optional field.
    pub extra: &'a [u8],
}

impl<'a> Sip<'a> {
    /// Decodes a SIP packet (type 0x32 or 0x33).
    pub fn decode(packet: Packet<'a>) -> Result<Self, SipError> {
        if !is_sip(packet.kind()) {
            return Err(SipError::NotASip {
                kind: packet.kind(),
            });
        }
        Self::decode_payload(packet.kind() == SIP_MOVING, packet.payload())
    }

    /// Decodes a SIP's payload (the bytes after the type byte).
    pub fn decode_payload(moving: bool, payload: &'a [u8]) -> Result<Self, SipError> {
        let mut c = Cursor::new(payload);
        macro_rules! req {
            ($read:ident, $name:literal) => {
                c.$read().ok_or(SipError::Truncated { field: $name })?
            };
        }
        let x = req!(u16, "XPOS");
        let y = req!(u16, "YPOS");
        let th = req!(i16, "THPOS");
        let left_vel = req!(i16, "L VEL");
        let right_vel = req!(i16, "R VEL");
        let battery = req!(u8, "BATTERY");
        let stall_bumpers = req!(u16, "STALL & BUMPERS");
        let control = req!(i16, "CONTROL");
        let flags = req!(u16, "FLAGS");
        let compass = req!(u8, "COMPASS");
        let count = req!(u8, "SONAR COUNT");
        let raw = c
            .take(usize::from(count) * Sonar::RECORD_LEN)
            .ok_or(SipError::Truncated {
                field: "sonar readings",
            })?;
        let tail = SipTail::decode(&mut c)?;
        Ok(Self {
            moving,
            x,
            y,
            th,
            left_vel,
            right_vel,
            battery,
            stall_bumpers,
            control,
            flags,
            compass,
            sonar: Sonar { raw },
            tail,
            extra: c.rest(),
        })
    }

    /// Writes the SIP as a framed packet; returns its length.
    pub fn encode(&self, buf: &mut [u8]) -> Result<usize, EncodeError> {
        let kind = if self.moving { SIP_MOVING } else { SIP_STOPPED };
        let mut w = PacketWriter::new(buf, kind);
        w.u16(self.x);
        w.u16(self.y);
        w.i16(self.th);
        w.i16(self.left_vel);
        w.i16(self.right_vel);
        w.u8(self.battery);
        w.u16(self.stall_bumpers);
        w.i16(self.control);
        w.u16(self.flags);
        w.u8(self.compass);
        w.u8(self.sonar.len() as u8);
        w.bytes(self.sonar.raw);
        self.tail.write(&mut w);
        if self.tail.present() == TAIL_FIELDS {
            w.bytes(self.extra);
        }
        w.finish()
    }

    /// Left wheel stalled (STALL low byte, bit 0).
    pub const fn left_stalled(&self) -> bool {
        self.stall_bumpers & 0x0001 != 0
    }

    /// Right wheel stalled (STALL high byte, bit 0).
    pub const fn right_stalled(&self) -> bool {
        self.stall_bumpers & 0x0100 != 0
    }

    /// Rear bumper bits (low byte, bits 1–7), shifted down to bits 0–6.
    pub const fn rear_bumpers(&self) -> u8 {
        ((self.stall_bumpers & 0x00FF) >> 1) as u8
    }

    /// Front bumper bits (high byte, bits 1–7), shifted down to bits 0–6.
    pub const fn front_bumpers(&self) -> u8 {
        (self.stall_bumpers >> 9) as u8
    }

    /// Motors enabled (FLAGS bit 0).
    pub const fn motors_enabled(&self) -> bool {
        self.flags & 0x0001 != 0
    }

    /// E-stop engaged (FLAGS bit 5).
    pub const fn estop(&self) -> bool {
        self.flags & 0x0020 != 0
    }

    /// Battery voltage in volts, from BATTERY.
    pub fn battery_volts(&self) -> f32 {
        f32::from(self.battery) / 10.0
    }

    /// Battery voltage in volts from the optional BATTERYX10 field, when
    /// the SIP carries it.
    pub fn battery_x10_volts(&self) -> Option<f32> {
        self.tail.battery_x10.map(|dv| f32::from(dv) / 10.0)
    }

    /// Compass heading in degrees.
    pub const fn compass_deg(&self) -> u16 {
        self.compass as u16 * 2
    }
}

/// Why a packet is not a well-formed SIP.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SipError {
    /// The packet's type is not 0x32 or 0x33.
    NotASip {
        /// The type received.
        kind: u8,
    },
    /// The packet ends inside a field.
    Truncated {
        /// The field cut short.
        field: &'static str,
    },
}

impl fmt::Display for SipError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotASip { kind } => write!(f, "packet type {kind:#04X} is not a SIP"),
            Self::Truncated { field } => write!(f, "SIP ends inside {field}"),
        }
    }
}

impl core::error::Error for SipError {}

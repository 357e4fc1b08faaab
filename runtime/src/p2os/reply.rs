//! Robot → client replies other than the SIP: SYNC2, CONFIG, ENCODER.

use core::fmt;

use super::EncodeError;
use super::frame::Packet;
use super::wire::{Cursor, PacketWriter};

/// Type of the SYNC2 reply.
pub const SYNC2_REPLY: u8 = 0x02;
/// Type of the CONFIG reply.
pub const CONFIG_REPLY: u8 = 0x20;
/// Type of the ENCODER reply.
pub const ENCODER_REPLY: u8 = 0x90;

/// Why a packet is not the reply asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReplyError {
    /// The packet's type is another one.
    WrongType {
        /// The type expected.
        expected: u8,
        /// The type received.
        found: u8,
    },
    /// A field is missing, cut short, or a string has no NUL or is not UTF-8.
    Malformed {
        /// The field.
        field: &'static str,
    },
}

impl fmt::Display for ReplyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::WrongType { expected, found } => {
                write!(f, "expected packet type {expected:#04X}, got {found:#04X}")
            }
            Self::Malformed { field } => write!(f, "malformed field {field}"),
        }
    }
}

impl core::error::Error for ReplyError {}

fn expect(packet: &Packet<'_>, expected: u8) -> Result<(), ReplyError> {
    if packet.kind() == expected {
        Ok(())
    } else {
        Err(ReplyError::WrongType {
            expected,
            found: packet.kind(),
        })
    }
}

/// The reply to SYNC2: three NUL-terminated strings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sync2Reply<'a> {
    /// Robot name, e.g. `"AMRISim"`.
    pub name: &'a str,
    /// Robot class, e.g. `"Pioneer"`.
    pub class: &'a str,
    /// Robot subclass, e.g. `"p3dx"`.
    pub subclass: &'a str,
}

impl<'a> Sync2Reply<'a> {
    /// Decodes a type 2 packet carrying three strings.
    pub fn decode(packet: Packet<'a>) -> Result<Self, ReplyError> {
        expect(&packet, SYNC2_REPLY)?;
        let mut c = Cursor::new(packet.payload());
        let mut s = |field| c.cstr().ok_or(ReplyError::Malformed { field });
        Ok(Self {
            name: s("name")?,
            class: s("class")?,
            subclass: s("subclass")?,
        })
    }

    /// Writes the reply as a framed packet.
    pub fn encode(&self, buf: &mut [u8]) -> Result<usize, EncodeError> {
        let mut w = PacketWriter::new(buf, SYNC2_REPLY);
        w.cstr(self.name);
        w.cstr(self.class);
        w.cstr(self.subclass);
        w.finish()
    }
}

/// The reply to ENCODER: raw encoder counts of both wheels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EncoderReply {
    /// Left wheel ticks.
    pub left: i32,
    /// Right wheel ticks.
    pub right: i32,
}

impl EncoderReply {
    /// Decodes a type 0x90 packet.
    pub fn decode(packet: Packet<'_>) -> Result<Self, ReplyError> {
        expect(&packet, ENCODER_REPLY)?;
        let mut c = Cursor::new(packet.payload());
        Ok(Self {
            left: c.i32().ok_or(ReplyError::Malformed { field: "left" })?,
            right: c.i32().ok_or(ReplyError::Malformed { field: "right" })?,
        })
    }

    /// Writes the reply as a framed packet.
    pub fn encode(&self, buf: &mut [u8]) -> Result<usize, EncodeError> {
        let mut w = PacketWriter::new(buf, ENCODER_REPLY);
        w.i32(self.left);
        w.i32(self.right);
        w.finish()
    }
}

/// The reply to CONFIG (type 0x20), laid out as P2OS.md's table "The
/// CONFIG reply (type 0x20), in order" gives it.
///
/// Three strings, then a block of fixed fields with the robot's name in
/// the middle ([`ConfigLimits`], through the translational deceleration),
/// then the fields newer firmware adds ([`ConfigTail`], through the
/// kinematics delay). Older firmware stops earlier, so a reader stops where
/// the packet ends: a reply that ends after the strings, or anywhere inside
/// the block, decodes with `limits: None` (its bytes after the strings kept
/// in [`ConfigReply::rest`]); after the block, every whole field present is
/// decoded into the tail and a field cut short is left in `rest`, as are
/// the bytes after the kinematics delay (lateral and power fields of other
/// robots). Only the three strings are required.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ConfigReply<'a> {
    /// Robot type, e.g. `"Pioneer"`.
    pub robot_type: &'a str,
    /// Subtype, e.g. `"p3dx"`.
    pub subtype: &'a str,
    /// Serial number.
    pub serial: &'a str,
    /// The fields after the strings, when present.
    pub limits: Option<ConfigLimits<'a>>,
    /// The fields after the block (all `None` without `limits`).
    pub tail: ConfigTail<'a>,
    /// Bytes after the decoded fields.
    pub rest: &'a [u8],
}

/// The CONFIG reply's fixed fields, in wire order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ConfigLimits<'a> {
    /// The byte after the serial number, reserved (P2OS.md); the robot
    /// operations manual calls it the four-motor flag.
    pub four_motors: u8,
    /// Top rotational velocity, °/s.
    pub rot_vel_top: u16,
    /// Top translational velocity, mm/s.
    pub trans_vel_top: u16,
    /// Top rotational acceleration, °/s².
    pub rot_accel_top: u16,
    /// Top translational acceleration, mm/s².
    pub trans_accel_top: u16,
    /// Maximum motor PWM.
    pub pwm_max: u16,
    /// Robot name (a string in the middle of the block).
    pub name: &'a str,
    /// SIP period, ms.
    pub sip_cycle_ms: u8,
    /// Host serial port baud code.
    pub host_baud: u8,
    /// Auxiliary serial port baud code.
    pub aux_baud: u8,
    /// Gripper present.
    pub gripper: u16,
    /// Front sonar present.
    pub front_sonar: u16,
    /// Rear sonar present.
    pub rear_sonar: u8,
    /// Low-battery alarm, decivolts.
    pub low_battery: u16,
    /// Encoder ticks per wheel revolution.
    pub rev_count: u16,
    /// Communication watchdog, ms.
    pub watchdog_ms: u16,
    /// Normal motion packets.
    pub normal_mpacs: u8,
    /// Stall PWM threshold.
    pub stall_val: u16,
    /// Stall recovery count.
    pub stall_count: u16,
    /// Joystick translational velocity, mm/s.
    pub joy_vel: u16,
    /// Joystick rotational velocity, °/s.
    pub joy_rot_vel: u16,
    /// Current maximum rotational velocity, °/s.
    pub rot_vel_max: u16,
    /// Current maximum translational velocity, mm/s.
    pub trans_vel_max: u16,
    /// Rotational acceleration, °/s².
    pub rot_accel: u16,
    /// Rotational deceleration, °/s².
    pub rot_decel: u16,
    /// Rotational PID proportional gain.
    pub rot_kp: u16,
    /// Rotational PID derivative gain.
    pub rot_kv: u16,
    /// Rotational PID integral gain.
    pub rot_ki: u16,
    /// Translational acceleration, mm/s².
    pub trans_accel: u16,
    /// Translational deceleration, mm/s².
    pub trans_decel: u16,
}

impl<'a> ConfigLimits<'a> {
    fn decode(c: &mut Cursor<'a>) -> Option<Self> {
        Some(Self {
            four_motors: c.u8()?,
            rot_vel_top: c.u16()?,
            trans_vel_top: c.u16()?,
            rot_accel_top: c.u16()?,
            trans_accel_top: c.u16()?,
            pwm_max: c.u16()?,
            name: c.cstr()?,
            sip_cycle_ms: c.u8()?,
            host_baud: c.u8()?,
            aux_baud: c.u8()?,
            gripper: c.u16()?,
            front_sonar: c.u16()?,
            rear_sonar: c.u8()?,
            low_battery: c.u16()?,
            rev_count: c.u16()?,
            watchdog_ms: c.u16()?,
            normal_mpacs: c.u8()?,
            stall_val: c.u16()?,
            stall_count: c.u16()?,
            joy_vel: c.u16()?,
            joy_rot_vel: c.u16()?,
            rot_vel_max: c.u16()?,
            trans_vel_max: c.u16()?,
            rot_accel: c.u16()?,
            rot_decel: c.u16()?,
            rot_kp: c.u16()?,
            rot_kv: c.u16()?,
            rot_ki: c.u16()?,
            trans_accel: c.u16()?,
            trans_decel: c.u16()?,
        })
    }

    fn write(&self, w: &mut PacketWriter<'_>) {
        w.u8(self.four_motors);
        for v in [
            self.rot_vel_top,
            self.trans_vel_top,
            self.rot_accel_top,
            self.trans_accel_top,
            self.pwm_max,
        ] {
            w.u16(v);
        }
        w.cstr(self.name);
        w.u8(self.sip_cycle_ms);
        w.u8(self.host_baud);
        w.u8(self.aux_baud);
        w.u16(self.gripper);
        w.u16(self.front_sonar);
        w.u8(self.rear_sonar);
        w.u16(self.low_battery);
        w.u16(self.rev_count);
        w.u16(self.watchdog_ms);
        w.u8(self.normal_mpacs);
        for v in [
            self.stall_val,
            self.stall_count,
            self.joy_vel,
            self.joy_rot_vel,
            self.rot_vel_max,
            self.trans_vel_max,
            self.rot_accel,
            self.rot_decel,
            self.rot_kp,
            self.rot_kv,
            self.rot_ki,
            self.trans_accel,
            self.trans_decel,
        ] {
            w.u16(v);
        }
    }
}

/// The CONFIG reply's fields after [`ConfigLimits`], in wire order, each
/// present only if the packet holds it whole. They form a prefix: a field
/// is `Some` only if all before it are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ConfigTail<'a> {
    /// Translational PID proportional gain.
    pub trans_kp: Option<u16>,
    /// Translational PID derivative gain.
    pub trans_kv: Option<u16>,
    /// Translational PID integral gain.
    pub trans_ki: Option<u16>,
    /// Number of front bumpers.
    pub front_bumpers: Option<u8>,
    /// Number of rear bumpers.
    pub rear_bumpers: Option<u8>,
    /// Charger type (0: none).
    pub charger_type: Option<u8>,
    /// Sonar cycle, ms.
    pub sonar_cycle_ms: Option<u8>,
    /// Baud rate reset on disconnect (2 = yes).
    pub reset_baud: Option<u8>,
    /// Gyro type (0: none).
    pub gyro_type: Option<u8>,
    /// Drift factor.
    pub drift_factor: Option<i16>,
    /// Second auxiliary serial port baud code.
    pub aux2_baud: Option<u8>,
    /// Third auxiliary serial port baud code.
    pub aux3_baud: Option<u8>,
    /// Encoder ticks per mm.
    pub ticks_per_mm: Option<u16>,
    /// Shutdown voltage, decivolts.
    pub shutdown_voltage: Option<u16>,
    /// Firmware version string.
    pub firmware_version: Option<&'a str>,
    /// Gyro clockwise calibration.
    pub gyro_cw: Option<u16>,
    /// Gyro counter-clockwise calibration.
    pub gyro_ccw: Option<u16>,
    /// Kinematics delay.
    pub kinematics_delay: Option<u8>,
}

/// Calls `$m!(field, wire type)` on each field of a [`ConfigTail`], in
/// the order of the wire (one list for reading, writing and counting).
macro_rules! tail_fields {
    ($m:ident) => {
        $m!(trans_kp, u16);
        $m!(trans_kv, u16);
        $m!(trans_ki, u16);
        $m!(front_bumpers, u8);
        $m!(rear_bumpers, u8);
        $m!(charger_type, u8);
        $m!(sonar_cycle_ms, u8);
        $m!(reset_baud, u8);
        $m!(gyro_type, u8);
        $m!(drift_factor, i16);
        $m!(aux2_baud, u8);
        $m!(aux3_baud, u8);
        $m!(ticks_per_mm, u16);
        $m!(shutdown_voltage, u16);
        $m!(firmware_version, cstr);
        $m!(gyro_cw, u16);
        $m!(gyro_ccw, u16);
        $m!(kinematics_delay, u8);
    };
}

/// Number of fields a [`ConfigTail`] holds.
pub const CONFIG_TAIL_FIELDS: usize = 18;

impl<'a> ConfigTail<'a> {
    /// How many leading fields are present.
    pub fn present(&self) -> usize {
        let mut n = 0;
        macro_rules! field {
            ($f:ident, $wire:ident) => {
                if self.$f.is_none() {
                    return n;
                }
                n += 1;
            };
        }
        tail_fields!(field);
        n
    }

    /// Writes each present field as ` name value`, in wire order (the
    /// firmware version quoted), for a packet's description.
    pub fn describe(&self, out: &mut impl fmt::Write) -> fmt::Result {
        macro_rules! field {
            ($f:ident, $wire:ident) => {
                match &self.$f {
                    Some(v) => write!(out, " {} {:?}", stringify!($f), v)?,
                    None => return Ok(()),
                }
            };
        }
        tail_fields!(field);
        Ok(())
    }

    /// Reads every whole field the cursor holds; stops before the first
    /// one cut short (the cursor is left there).
    fn decode(c: &mut Cursor<'a>) -> Self {
        let mut t = Self::default();
        macro_rules! field {
            ($f:ident, $read:ident) => {
                let mut probe = c.clone();
                match probe.$read() {
                    Some(v) => {
                        t.$f = Some(v);
                        *c = probe;
                    }
                    None => return t,
                }
            };
        }
        tail_fields!(field);
        t
    }

    /// Writes the leading present fields.
    fn write(&self, w: &mut PacketWriter<'_>) {
        macro_rules! field {
            ($f:ident, $write:ident) => {
                match self.$f {
                    Some(v) => w.$write(v),
                    None => return,
                }
            };
        }
        tail_fields!(field);
    }
}

impl<'a> ConfigReply<'a> {
    /// Decodes a type 0x20 packet. Only the three strings are required: a
    /// reply that stops after them, or inside the fixed block, decodes with
    /// `limits: None`; after the block, what is there is decoded (see
    /// [`ConfigReply`]).
    pub fn decode(packet: Packet<'a>) -> Result<Self, ReplyError> {
        expect(&packet, CONFIG_REPLY)?;
        let mut c = Cursor::new(packet.payload());
        let mut s = |field| c.cstr().ok_or(ReplyError::Malformed { field });
        let robot_type = s("robot type")?;
        let subtype = s("subtype")?;
        let serial = s("serial")?;
        let after_strings = c.clone();
        let limits = ConfigLimits::decode(&mut c);
        let (tail, rest) = if limits.is_some() {
            (ConfigTail::decode(&mut c), c.rest())
        } else {
            (ConfigTail::default(), after_strings.rest())
        };
        Ok(Self {
            robot_type,
            subtype,
            serial,
            limits,
            tail,
            rest,
        })
    }

    /// Writes the reply as a framed packet: the strings, the block if
    /// present and then the tail's leading present fields, then `rest`.
    /// A tail without the block is not written (on the wire it would read
    /// as the block).
    pub fn encode(&self, buf: &mut [u8]) -> Result<usize, EncodeError> {
        let mut w = PacketWriter::new(buf, CONFIG_REPLY);
        w.cstr(self.robot_type);
        w.cstr(self.subtype);
        w.cstr(self.serial);
        if let Some(l) = &self.limits {
            l.write(&mut w);
            self.tail.write(&mut w);
        }
        w.bytes(self.rest);
        w.finish()
    }
}

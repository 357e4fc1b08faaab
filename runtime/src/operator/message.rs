//! The messages: their type bytes and payloads, both directions.

use core::fmt;

use super::frame::{EncodeError, MAX_PAYLOAD};
use super::{MAX_COORD_MM, MAX_POINTS};
use crate::path::{PathSpec, Point};

/// Operator → robot: stop the wheels now (honoured without a valid MAC).
pub const STOP: u8 = 0x01;
/// Operator → robot: follow the path.
pub const START: u8 = 0x02;
/// Operator → robot: a new path.
pub const SET_PATH: u8 = 0x03;
/// Operator → robot: set one parameter.
pub const SET_PARAM: u8 = 0x04;
/// Operator → robot: answer with an ACK.
pub const PING: u8 = 0x05;
/// Operator → robot: where the robot is now, in the path's frame.
pub const SET_START: u8 = 0x06;
/// Robot → operator: pose, errors, wheels, state, counters.
pub const TELEMETRY: u8 = 0x81;
/// Robot → operator: a command was carried out.
pub const ACK: u8 = 0x82;
/// Robot → operator: a command was refused, and why.
pub const NACK: u8 = 0x83;

/// SET_PARAM's parameter: the speed scale, ‰ (0 ..= 1000).
pub const PARAM_SPEED_SCALE: u8 = 0x01;
/// SET_PARAM's parameter: the telemetry period, ms
/// ([`MIN_TELEMETRY_MS`] ..= [`MAX_TELEMETRY_MS`]).
pub const PARAM_TELEMETRY_MS: u8 = 0x02;

/// The shortest telemetry period, ms (10 Hz).
pub const MIN_TELEMETRY_MS: u16 = 100;
/// The longest telemetry period, ms: telemetry comes at 2 Hz at least.
pub const MAX_TELEMETRY_MS: u16 = 500;

/// SET_PATH's shape byte: circle `xc yc R`.
const SHAPE_CIRCLE: u8 = 0;
/// SET_PATH's shape byte: ellipse `x1 y1 x2 y2 K`.
const SHAPE_ELLIPSE: u8 = 1;
/// SET_PATH's shape byte: polyline followed segment by segment.
const SHAPE_POLYLINE: u8 = 2;
/// SET_PATH's shape byte: polyline followed by arcs.
const SHAPE_ARCS: u8 = 3;

/// Bytes of a TELEMETRY payload.
pub const TELEMETRY_LEN: usize = 39;

/// A command from the operator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command<'a> {
    /// Stop the wheels (VEL2(0, 0)) until an authenticated START.
    Stop,
    /// Follow the path (again).
    Start,
    /// Follow this path from now on, from its start, in the odometry frame.
    SetPath(PathSpec<&'a [Point]>),
    /// Set a parameter.
    SetParam(Param),
    /// Answer with an ACK.
    Ping,
    /// The robot is here now, in the path's frame: follow the path from
    /// its start, placed so (`PathFollower::place_at`).
    SetStart(StartPose),
}

/// Where SET_START says the robot is: whole mm and hundredths of a degree
/// (θ from the x-axis, counter-clockwise, as P2OS reports headings).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StartPose {
    /// x, mm.
    pub x_mm: i32,
    /// y, mm.
    pub y_mm: i32,
    /// Heading θ, 0.01° (−36000 ..= 36000).
    pub heading_centideg: i32,
}

impl StartPose {
    /// The pose, paper convention.
    pub fn pose(&self) -> crate::kinematics::Pose {
        crate::kinematics::Pose::from_p2os(
            self.x_mm as f32,
            self.y_mm as f32,
            (self.heading_centideg as f32 / 100.0).to_radians(),
        )
    }
}

/// A parameter SET_PARAM sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Param {
    /// Both wheel speeds scaled by this, ‰ (0 ..= 1000: never faster).
    SpeedScale(u16),
    /// Telemetry every this many ms ([`MIN_TELEMETRY_MS`] ..= [`MAX_TELEMETRY_MS`]).
    TelemetryPeriod(u16),
}

impl Command<'_> {
    /// The type byte.
    pub const fn kind(&self) -> u8 {
        match self {
            Self::Stop => STOP,
            Self::Start => START,
            Self::SetPath(_) => SET_PATH,
            Self::SetParam(_) => SET_PARAM,
            Self::Ping => PING,
            Self::SetStart(_) => SET_START,
        }
    }

    /// Writes the payload into `out` and returns its length. Coordinates
    /// are rounded to whole mm.
    pub fn write_payload(&self, out: &mut [u8; MAX_PAYLOAD]) -> Result<usize, EncodeError> {
        match self {
            Self::Stop | Self::Start | Self::Ping => Ok(0),
            Self::SetStart(p) => {
                for (i, v) in [p.x_mm, p.y_mm, p.heading_centideg].into_iter().enumerate() {
                    out[4 * i..4 * i + 4].copy_from_slice(&v.to_le_bytes());
                }
                Ok(12)
            }
            Self::SetParam(p) => {
                let (id, v) = match p {
                    Param::SpeedScale(v) => (PARAM_SPEED_SCALE, *v),
                    Param::TelemetryPeriod(v) => (PARAM_TELEMETRY_MS, *v),
                };
                out[0] = id;
                out[1..5].copy_from_slice(&i32::from(v).to_le_bytes());
                Ok(5)
            }
            Self::SetPath(spec) => {
                let mut w = Ints { out, len: 2 };
                let (shape, closed) = match *spec {
                    PathSpec::Circle { center, radius } => {
                        w.put(&[center.0, center.1, radius])?;
                        (SHAPE_CIRCLE, false)
                    }
                    PathSpec::Ellipse { focus1, focus2, k } => {
                        w.put(&[focus1.0, focus1.1, focus2.0, focus2.1, k])?;
                        (SHAPE_ELLIPSE, false)
                    }
                    PathSpec::Polyline { points, closed } | PathSpec::Arcs { points, closed } => {
                        if !(2..=MAX_POINTS).contains(&points.len()) {
                            return Err(EncodeError::PointCount {
                                points: points.len(),
                            });
                        }
                        for p in points {
                            w.put(&[p.0, p.1])?;
                        }
                        let arcs = matches!(spec, PathSpec::Arcs { .. });
                        (if arcs { SHAPE_ARCS } else { SHAPE_POLYLINE }, closed)
                    }
                };
                let len = w.len;
                out[0] = shape;
                out[1] = u8::from(closed);
                Ok(len)
            }
        }
    }
}

struct Ints<'o> {
    out: &'o mut [u8; MAX_PAYLOAD],
    len: usize,
}

impl Ints<'_> {
    fn put(&mut self, values: &[f32]) -> Result<(), EncodeError> {
        for &v in values {
            if !(v.is_finite() && libm::fabsf(v) <= MAX_COORD_MM as f32) {
                return Err(EncodeError::Coordinate);
            }
            let mm = libm::roundf(v) as i32;
            self.out[self.len..self.len + 4].copy_from_slice(&mm.to_le_bytes());
            self.len += 4;
        }
        Ok(())
    }
}

/// A polyline's points held in place: at most [`MAX_POINTS`], no
/// allocation. [`FixedPath`] is a path made of them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Points {
    buf: [Point; MAX_POINTS],
    len: u8,
}

impl Points {
    /// No points.
    pub const fn new() -> Self {
        Self {
            buf: [(0.0, 0.0); MAX_POINTS],
            len: 0,
        }
    }

    /// Adds a point; gives it back when full.
    pub fn push(&mut self, p: Point) -> Result<(), Point> {
        let i = usize::from(self.len);
        if i >= MAX_POINTS {
            return Err(p);
        }
        self.buf[i] = p;
        self.len += 1;
        Ok(())
    }
}

impl Default for Points {
    fn default() -> Self {
        Self::new()
    }
}

impl AsRef<[Point]> for Points {
    fn as_ref(&self) -> &[Point] {
        &self.buf[..usize::from(self.len)]
    }
}

/// A path uploaded by SET_PATH, its points held in place
/// ([`PathSpec::as_slice`] lends it to a follower).
pub type FixedPath = PathSpec<Points>;

/// Why a well-formed, authenticated command was not carried out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BadPayload {
    /// The payload is not as long as the type needs.
    Length,
    /// SET_PATH's shape byte is unknown.
    Shape,
    /// A polyline of fewer than 2 points.
    TooFewPoints,
    /// A coordinate or length beyond [`MAX_COORD_MM`], a radius not above
    /// 0, or an ellipse whose K is not above the distance of its foci.
    Geometry,
    /// SET_PARAM's parameter is unknown.
    Param,
    /// SET_PARAM's value is outside its parameter's range.
    Value,
}

impl fmt::Display for BadPayload {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Length => "payload of the wrong length",
            Self::Shape => "unknown path shape",
            Self::TooFewPoints => "a polyline needs 2 points at least",
            Self::Geometry => "path out of range or degenerate",
            Self::Param => "unknown parameter",
            Self::Value => "parameter value out of range",
        })
    }
}

/// A command's payload decoded: the path (into its fixed form) or the
/// parameter. STOP, START and PING take no payload (STOP's is ignored).
pub(super) enum Decoded {
    Empty,
    Path(FixedPath),
    Param(Param),
    Start(StartPose),
}

fn int_at(p: &[u8], i: usize) -> i32 {
    i32::from_le_bytes([p[4 * i], p[4 * i + 1], p[4 * i + 2], p[4 * i + 3]])
}

fn mm(v: i32) -> Result<f32, BadPayload> {
    if v.unsigned_abs() > MAX_COORD_MM {
        return Err(BadPayload::Geometry);
    }
    Ok(v as f32)
}

pub(super) fn decode_command(kind: u8, p: &[u8]) -> Result<Decoded, BadPayload> {
    match kind {
        STOP => Ok(Decoded::Empty),
        START | PING if p.is_empty() => Ok(Decoded::Empty),
        START | PING => Err(BadPayload::Length),
        SET_START => {
            if p.len() != 12 {
                return Err(BadPayload::Length);
            }
            let (x, y, h) = (int_at(p, 0), int_at(p, 1), int_at(p, 2));
            mm(x)?;
            mm(y)?;
            if h.unsigned_abs() > 36_000 {
                return Err(BadPayload::Geometry);
            }
            Ok(Decoded::Start(StartPose {
                x_mm: x,
                y_mm: y,
                heading_centideg: h,
            }))
        }
        SET_PARAM => {
            let [id, a, b, c, d] = *p else {
                return Err(BadPayload::Length);
            };
            let v = i32::from_le_bytes([a, b, c, d]);
            match id {
                PARAM_SPEED_SCALE => match u16::try_from(v) {
                    Ok(v @ 0..=1000) => Ok(Decoded::Param(Param::SpeedScale(v))),
                    _ => Err(BadPayload::Value),
                },
                PARAM_TELEMETRY_MS => match u16::try_from(v) {
                    Ok(v @ MIN_TELEMETRY_MS..=MAX_TELEMETRY_MS) => {
                        Ok(Decoded::Param(Param::TelemetryPeriod(v)))
                    }
                    _ => Err(BadPayload::Value),
                },
                _ => Err(BadPayload::Param),
            }
        }
        SET_PATH => {
            let [shape, closed, ref ints @ ..] = *p else {
                return Err(BadPayload::Length);
            };
            if ints.len() % 4 != 0 || closed > 1 {
                return Err(BadPayload::Length);
            }
            let n = ints.len() / 4;
            let closed = closed == 1;
            let path = match shape {
                SHAPE_CIRCLE if n == 3 => {
                    let radius = mm(int_at(ints, 2))?;
                    if radius <= 0.0 {
                        return Err(BadPayload::Geometry);
                    }
                    PathSpec::Circle {
                        center: (mm(int_at(ints, 0))?, mm(int_at(ints, 1))?),
                        radius,
                    }
                }
                SHAPE_ELLIPSE if n == 5 => {
                    let f1 = (mm(int_at(ints, 0))?, mm(int_at(ints, 1))?);
                    let f2 = (mm(int_at(ints, 2))?, mm(int_at(ints, 3))?);
                    let k = mm(int_at(ints, 4))?;
                    let d = libm::hypotf(f2.0 - f1.0, f2.1 - f1.1);
                    if k <= d {
                        return Err(BadPayload::Geometry);
                    }
                    PathSpec::Ellipse {
                        focus1: f1,
                        focus2: f2,
                        k,
                    }
                }
                SHAPE_CIRCLE | SHAPE_ELLIPSE => return Err(BadPayload::Length),
                SHAPE_POLYLINE | SHAPE_ARCS => {
                    if n % 2 != 0 {
                        return Err(BadPayload::Length);
                    }
                    if n < 4 {
                        return Err(BadPayload::TooFewPoints);
                    }
                    let mut points = Points::new();
                    for i in 0..n / 2 {
                        let pt = (mm(int_at(ints, 2 * i))?, mm(int_at(ints, 2 * i + 1))?);
                        // The frame's length limit keeps n / 2 ≤ MAX_POINTS.
                        points.push(pt).map_err(|_| BadPayload::Length)?;
                    }
                    if shape == SHAPE_ARCS {
                        PathSpec::Arcs { points, closed }
                    } else {
                        PathSpec::Polyline { points, closed }
                    }
                }
                _ => return Err(BadPayload::Shape),
            };
            Ok(Decoded::Path(path))
        }
        _ => Err(BadPayload::Length),
    }
}

/// Whether `kind` is an operator → robot type.
pub const fn is_command(kind: u8) -> bool {
    matches!(kind, STOP | START | SET_PATH | SET_PARAM | PING | SET_START)
}

/// The station's state, in TELEMETRY's state byte.
pub mod state {
    /// Held by a STOP (or not yet started).
    pub const STOPPED: u8 = 1 << 0;
    /// A path was uploaded.
    pub const HAS_PATH: u8 = 1 << 1;
    /// The end of an open path was passed.
    pub const PATH_DONE: u8 = 1 << 2;
    /// The last STOP honoured came without a valid MAC (or was replayed).
    pub const UNAUTHENTICATED_STOP: u8 = 1 << 3;
}

/// What the robot reports, every telemetry period.
///
/// Positions in mm in the odometry frame, the heading in hundredths of a
/// degree from the x-axis (P2OS's convention), speeds in mm/s; values
/// beyond their field saturate.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Telemetry {
    /// The robot's clock, ms.
    pub time_ms: u32,
    /// x, mm.
    pub x_mm: i32,
    /// y, mm.
    pub y_mm: i32,
    /// Heading θ from the x-axis, 0.01°.
    pub heading_cdeg: i16,
    /// Path error e, mm.
    pub e_mm: i16,
    /// e′, mm/s.
    pub de_mm_s: i16,
    /// Commanded left wheel, mm/s.
    pub v_left: i16,
    /// Commanded right wheel, mm/s.
    pub v_right: i16,
    /// SIPs lost so far (the P2OS decoder's drops).
    pub sips_lost: u16,
    /// [`state`] bits.
    pub state: u8,
    /// Speed scale, ‰.
    pub speed_permille: u16,
    /// The sequence number of the last authenticated command accepted.
    pub last_seq: u32,
    /// Operator frames with a bad CRC.
    pub bad_checksum: u16,
    /// Operator frames with a bad MAC.
    pub bad_mac: u16,
    /// Operator frames replayed (authenticated, old sequence number).
    pub replayed: u16,
    /// STOPs honoured.
    pub stops: u16,
}

fn sat16(v: i32) -> i16 {
    v.clamp(i32::from(i16::MIN), i32::from(i16::MAX)) as i16
}

impl Telemetry {
    /// The pose, errors and wheels of a control step, at `time_ms`; the
    /// state and counters are the station's to fill
    /// ([`Station::telemetry`](super::Station::telemetry)).
    pub fn from_step(step: &crate::control::Step, time_ms: u32) -> Self {
        let round = |v: f32| libm::roundf(v) as i32;
        let deg = crate::kinematics::wrap_angle(step.pose.theta()) * 180.0 / core::f32::consts::PI;
        Self {
            time_ms,
            x_mm: round(step.pose.x),
            y_mm: round(step.pose.y),
            heading_cdeg: sat16(round(deg * 100.0)),
            e_mm: sat16(round(step.error.e_mm)),
            de_mm_s: sat16(round(step.error_rate_mm_s)),
            v_left: sat16(step.wheels[0]),
            v_right: sat16(step.wheels[1]),
            state: if step.error.finished {
                state::PATH_DONE
            } else {
                0
            },
            ..Self::default()
        }
    }

    /// The payload, [`TELEMETRY_LEN`] bytes, little-endian.
    pub fn to_bytes(&self) -> [u8; TELEMETRY_LEN] {
        let mut b = [0u8; TELEMETRY_LEN];
        let mut i = 0;
        let mut put = |bytes: &[u8]| {
            b[i..i + bytes.len()].copy_from_slice(bytes);
            i += bytes.len();
        };
        put(&self.time_ms.to_le_bytes());
        put(&self.x_mm.to_le_bytes());
        put(&self.y_mm.to_le_bytes());
        put(&self.heading_cdeg.to_le_bytes());
        put(&self.e_mm.to_le_bytes());
        put(&self.de_mm_s.to_le_bytes());
        put(&self.v_left.to_le_bytes());
        put(&self.v_right.to_le_bytes());
        put(&self.sips_lost.to_le_bytes());
        put(&[self.state]);
        put(&self.speed_permille.to_le_bytes());
        put(&self.last_seq.to_le_bytes());
        put(&self.bad_checksum.to_le_bytes());
        put(&self.bad_mac.to_le_bytes());
        put(&self.replayed.to_le_bytes());
        put(&self.stops.to_le_bytes());
        b
    }

    /// Reads a payload; `None` unless it is [`TELEMETRY_LEN`] bytes.
    pub fn from_bytes(p: &[u8]) -> Option<Self> {
        if p.len() != TELEMETRY_LEN {
            return None;
        }
        let mut i = 0;
        let mut take = |n: usize| {
            let s = &p[i..i + n];
            i += n;
            s
        };
        let u32_ = |s: &[u8]| u32::from_le_bytes([s[0], s[1], s[2], s[3]]);
        let u16_ = |s: &[u8]| u16::from_le_bytes([s[0], s[1]]);
        Some(Self {
            time_ms: u32_(take(4)),
            x_mm: u32_(take(4)) as i32,
            y_mm: u32_(take(4)) as i32,
            heading_cdeg: u16_(take(2)) as i16,
            e_mm: u16_(take(2)) as i16,
            de_mm_s: u16_(take(2)) as i16,
            v_left: u16_(take(2)) as i16,
            v_right: u16_(take(2)) as i16,
            sips_lost: u16_(take(2)),
            state: take(1)[0],
            speed_permille: u16_(take(2)),
            last_seq: u32_(take(4)),
            bad_checksum: u16_(take(2)),
            bad_mac: u16_(take(2)),
            replayed: u16_(take(2)),
            stops: u16_(take(2)),
        })
    }

    /// Whether the robot is held.
    pub const fn stopped(&self) -> bool {
        self.state & state::STOPPED != 0
    }
}

/// Why the robot refused a command (NACK's reason byte).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NackReason {
    /// The MAC is not the key's (a forgery, or the wrong key).
    BadMac,
    /// The sequence number is not above the last one accepted.
    Replayed,
    /// The payload is malformed or out of range.
    BadPayload(BadPayload),
    /// The type is not a command (reserved: the station drops such frames
    /// without an answer, since their MAC is not checked).
    UnknownType,
}

impl NackReason {
    /// The reason byte.
    pub const fn code(self) -> u8 {
        match self {
            Self::BadMac => 1,
            Self::Replayed => 2,
            Self::BadPayload(_) => 3,
            Self::UnknownType => 4,
        }
    }

    /// The reason from its byte (a bad payload's detail is not sent).
    pub const fn from_code(code: u8) -> Option<Self> {
        Some(match code {
            1 => Self::BadMac,
            2 => Self::Replayed,
            3 => Self::BadPayload(BadPayload::Length),
            4 => Self::UnknownType,
            _ => return None,
        })
    }
}

impl fmt::Display for NackReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadMac => f.write_str("bad MAC (forged, or another key)"),
            Self::Replayed => f.write_str("replayed (sequence number not above the last)"),
            Self::BadPayload(_) => f.write_str("bad payload"),
            Self::UnknownType => f.write_str("unknown type"),
        }
    }
}

/// A report from the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Report {
    /// The robot's state.
    Telemetry(Telemetry),
    /// A command carried out: its type and sequence number.
    Ack {
        /// The command's type.
        kind: u8,
        /// Its sequence number.
        seq: u32,
    },
    /// A command refused.
    Nack {
        /// The command's type.
        kind: u8,
        /// Its sequence number.
        seq: u32,
        /// Why.
        reason: NackReason,
    },
}

impl Report {
    /// The type byte.
    pub const fn kind(&self) -> u8 {
        match self {
            Self::Telemetry(_) => TELEMETRY,
            Self::Ack { .. } => ACK,
            Self::Nack { .. } => NACK,
        }
    }

    /// Writes the payload into `out` (a TELEMETRY payload is the longest)
    /// and returns its length.
    pub fn write_payload(&self, out: &mut [u8; TELEMETRY_LEN]) -> usize {
        match self {
            Self::Telemetry(t) => {
                *out = t.to_bytes();
                TELEMETRY_LEN
            }
            Self::Ack { kind, seq } => {
                out[0] = *kind;
                out[1..5].copy_from_slice(&seq.to_le_bytes());
                5
            }
            Self::Nack { kind, seq, reason } => {
                out[0] = *kind;
                out[1..5].copy_from_slice(&seq.to_le_bytes());
                out[5] = reason.code();
                6
            }
        }
    }

    /// Reads a report from its type and payload.
    pub fn decode(kind: u8, p: &[u8]) -> Option<Self> {
        match (kind, p) {
            (TELEMETRY, _) => Telemetry::from_bytes(p).map(Self::Telemetry),
            (ACK, &[k, a, b, c, d]) => Some(Self::Ack {
                kind: k,
                seq: u32::from_le_bytes([a, b, c, d]),
            }),
            (NACK, &[k, a, b, c, d, r]) => Some(Self::Nack {
                kind: k,
                seq: u32::from_le_bytes([a, b, c, d]),
                reason: NackReason::from_code(r)?,
            }),
            _ => None,
        }
    }
}

/// A type byte's name, for logs.
pub const fn kind_name(kind: u8) -> &'static str {
    match kind {
        STOP => "STOP",
        START => "START",
        SET_PATH => "SET_PATH",
        SET_PARAM => "SET_PARAM",
        PING => "PING",
        SET_START => "SET_START",
        TELEMETRY => "TELEMETRY",
        ACK => "ACK",
        NACK => "NACK",
        _ => "unknown",
    }
}

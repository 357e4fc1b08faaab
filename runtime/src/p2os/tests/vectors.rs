//! Published byte vectors, hand-derived VEL2 and command vectors, and SIPs
//! laid out by hand.

use crate::p2os::*;

/// The public vectors of P2OS.md, with the command each one is.
const PUBLISHED: &[(&[u8], Command<'static>)] = &[
    (&[0xFA, 0xFB, 0x03, 0x00, 0x00, 0x00], Command::SYNC0),
    (&[0xFA, 0xFB, 0x03, 0x00, 0x00, 0x00], Command::Pulse),
    (&[0xFA, 0xFB, 0x03, 0x01, 0x00, 0x01], Command::Sync1),
    (&[0xFA, 0xFB, 0x03, 0x02, 0x00, 0x02], Command::Sync2),
    (
        &[0xFA, 0xFB, 0x06, 0x01, 0x3B, 0x01, 0x00, 0x02, 0x3B],
        Command::Open,
    ),
    (
        &[0xFA, 0xFB, 0x06, 0x02, 0x3B, 0x01, 0x00, 0x03, 0x3B],
        Command::Close,
    ),
    (
        &[0xFA, 0xFB, 0x06, 0x04, 0x3B, 0x00, 0x00, 0x04, 0x3B],
        Command::Enable(false),
    ),
    (&[0xFA, 0xFB, 0x03, 0x1D, 0x00, 0x1D], Command::Stop),
    (&[0xFA, 0xFB, 0x03, 0x37, 0x00, 0x37], Command::EStop),
    (
        &[0xFA, 0xFB, 0x06, 0x05, 0x3B, 0xE8, 0x03, 0xED, 0x3E],
        Command::SetA(1000),
    ),
    (
        &[0xFA, 0xFB, 0x06, 0x05, 0x1B, 0xE8, 0x03, 0xED, 0x1E],
        Command::SetA(-1000),
    ),
];

/// Vectors derived by hand for the rest of the command table. Each
/// checksum is the sum of big-endian words over number and argument:
const DERIVED: &[(&[u8], Command<'static>)] = &[
    // ENABLE 1: 04 3B | 01 00 → 0x043B + 0x0100 = 0x053B.
    (
        &[0xFA, 0xFB, 0x06, 0x04, 0x3B, 0x01, 0x00, 0x05, 0x3B],
        Command::Enable(true),
    ),
    // SETV 2200 = 0x0898: 06 3B | 98 08 → 0x063B + 0x9808 = 0x9E43.
    (
        &[0xFA, 0xFB, 0x06, 0x06, 0x3B, 0x98, 0x08, 0x9E, 0x43],
        Command::SetV(2200),
    ),
    // SETO: single byte 07 → 0x0007.
    (&[0xFA, 0xFB, 0x03, 0x07, 0x00, 0x07], Command::SetO),
    // MOVE −500 = magnitude 0x01F4: 08 1B | F4 01 → 0x081B + 0xF401 = 0xFC1C.
    (
        &[0xFA, 0xFB, 0x06, 0x08, 0x1B, 0xF4, 0x01, 0xFC, 0x1C],
        Command::Move(-500),
    ),
    // ROTATE 45 = 0x2D: 09 3B | 2D 00 → 0x093B + 0x2D00 = 0x363B.
    (
        &[0xFA, 0xFB, 0x06, 0x09, 0x3B, 0x2D, 0x00, 0x36, 0x3B],
        Command::Rotate(45),
    ),
    // SETRV 500 = 0x01F4: 0A 3B | F4 01 → 0x0A3B + 0xF401 = 0xFE3C.
    (
        &[0xFA, 0xFB, 0x06, 0x0A, 0x3B, 0xF4, 0x01, 0xFE, 0x3C],
        Command::SetRV(500),
    ),
    // VEL 300 = 0x012C: 0B 3B | 2C 01 → 0x0B3B + 0x2C01 = 0x373C.
    (
        &[0xFA, 0xFB, 0x06, 0x0B, 0x3B, 0x2C, 0x01, 0x37, 0x3C],
        Command::Vel(300),
    ),
    // HEAD 90 = 0x5A: 0C 3B | 5A 00 → 0x0C3B + 0x5A00 = 0x663B.
    (
        &[0xFA, 0xFB, 0x06, 0x0C, 0x3B, 0x5A, 0x00, 0x66, 0x3B],
        Command::Head(90),
    ),
    // DHEAD −10: 0D 1B | 0A 00 → 0x0D1B + 0x0A00 = 0x171B.
    (
        &[0xFA, 0xFB, 0x06, 0x0D, 0x1B, 0x0A, 0x00, 0x17, 0x1B],
        Command::DHead(-10),
    ),
    // CONFIG 1: 12 3B | 01 00 → 0x123B + 0x0100 = 0x133B.
    (
        &[0xFA, 0xFB, 0x06, 0x12, 0x3B, 0x01, 0x00, 0x13, 0x3B],
        Command::Config,
    ),
    // ENCODER 2: 13 3B | 02 00 → 0x133B + 0x0200 = 0x153B.
    (
        &[0xFA, 0xFB, 0x06, 0x13, 0x3B, 0x02, 0x00, 0x15, 0x3B],
        Command::Encoder(2),
    ),
    // RVEL −30 = magnitude 0x1E: 15 1B | 1E 00 → 0x151B + 0x1E00 = 0x331B.
    (
        &[0xFA, 0xFB, 0x06, 0x15, 0x1B, 0x1E, 0x00, 0x33, 0x1B],
        Command::RVel(-30),
    ),
    // SETRA 100 = 0x64: 17 3B | 64 00 → 0x173B + 0x6400 = 0x7B3B.
    (
        &[0xFA, 0xFB, 0x06, 0x17, 0x3B, 0x64, 0x00, 0x7B, 0x3B],
        Command::SetRA(100),
    ),
    // SONAR 0: 1C 3B | 00 00 → 0x1C3B.
    (
        &[0xFA, 0xFB, 0x06, 0x1C, 0x3B, 0x00, 0x00, 0x1C, 0x3B],
        Command::Sonar(false),
    ),
];

fn check_vector(bytes: &[u8], cmd: Command<'_>) {
    let mut buf = [0u8; 16];
    let n = cmd.encode(&mut buf).unwrap();
    assert_eq!(&buf[..n], bytes, "encoding {cmd:?}");
    let packet = Packet::parse(bytes).unwrap();
    let decoded = Command::decode(packet).unwrap();
    assert_eq!(decoded.wire(), cmd.wire(), "decoding {bytes:02X?}");
    // The stream decoder yields the same packet.
    let mut dec = Decoder::new();
    let mut input = bytes;
    assert_eq!(dec.decode(&mut input, 0), Some(Ok(packet)));
    assert!(input.is_empty());
}

#[test]
fn published_vectors_encode_and_decode_byte_for_byte() {
    for &(bytes, cmd) in PUBLISHED {
        check_vector(bytes, cmd);
    }
}

#[test]
fn derived_vectors_encode_and_decode_byte_for_byte() {
    for &(bytes, cmd) in DERIVED {
        check_vector(bytes, cmd);
    }
}

#[test]
fn decode_distinguishes_sync_from_open_and_close() {
    let p = |b: &'static [u8]| Command::decode(Packet::parse(b).unwrap()).unwrap();
    assert_eq!(p(PUBLISHED[2].0), Command::Sync1);
    assert_eq!(p(PUBLISHED[4].0), Command::Open);
    assert_eq!(p(PUBLISHED[3].0), Command::Sync2);
    assert_eq!(p(PUBLISHED[5].0), Command::Close);
}

#[test]
fn vel2_200_300() {
    // 200 / 20 = 10 = 0x0A left, 300 / 20 = 15 = 0x0F right.
    // 0x0A0F = 2575 ≥ 0 → 3B 0F 0A. Checksum: 0x203B + 0x0F0A = 0x2F45.
    let v = Vel2::from_mm_s(200, 300, 20);
    assert_eq!(
        v,
        Vel2 {
            left: 10,
            right: 15
        }
    );
    assert_eq!(v.to_arg(), 0x0A0F);
    let mut buf = [0; 9];
    let n = Command::Vel2(v).encode(&mut buf).unwrap();
    assert_eq!(
        &buf[..n],
        &[0xFA, 0xFB, 0x06, 0x20, 0x3B, 0x0F, 0x0A, 0x2F, 0x45]
    );
    assert_eq!(
        Command::decode(Packet::parse(&buf[..n]).unwrap()),
        Ok(Command::Vel2(v))
    );
}

#[test]
fn vel2_minus_200_300() {
    // −200 / 20 = −10 → byte 0xF6 left; 15 → 0x0F right. Bit pattern
    // 0xF60F read as i16 = 0xF60F − 0x10000 = −2545: negative, so 1B and
    // the magnitude 2545 = 0x09F1 → 1B F1 09.
    // Checksum: 0x201B + 0xF109 = 0x11124 → 0x1124.
    let v = Vel2::from_mm_s(-200, 300, 20);
    assert_eq!(
        v,
        Vel2 {
            left: -10,
            right: 15
        }
    );
    assert_eq!(v.to_arg(), -2545);
    let mut buf = [0; 9];
    let n = Command::Vel2(v).encode(&mut buf).unwrap();
    assert_eq!(
        &buf[..n],
        &[0xFA, 0xFB, 0x06, 0x20, 0x1B, 0xF1, 0x09, 0x11, 0x24]
    );
    assert_eq!(
        Command::decode(Packet::parse(&buf[..n]).unwrap()),
        Ok(Command::Vel2(v))
    );
}

#[test]
fn vel2_3000_minus_3000_saturates() {
    // 3000 / 20 = 150 → saturates to 127 = 0x7F; −150 → −128 = 0x80.
    // 0x7F80 = 32640 ≥ 0 → 3B 80 7F. Checksum: 0x203B + 0x807F = 0xA0BA.
    let v = Vel2::from_mm_s(3000, -3000, 20);
    assert_eq!(
        v,
        Vel2 {
            left: 127,
            right: -128
        }
    );
    let mut buf = [0; 9];
    let n = Command::Vel2(v).encode(&mut buf).unwrap();
    assert_eq!(
        &buf[..n],
        &[0xFA, 0xFB, 0x06, 0x20, 0x3B, 0x80, 0x7F, 0xA0, 0xBA]
    );
}

#[test]
fn vel2_rounds_to_nearest_and_avoids_the_borrow() {
    // 29 / 20 = 1.45 → 1; 30 / 20 = 1.5 → 2; −30 → −2; −29 → −1.
    assert_eq!(Vel2::from_mm_s(29, 30, 20), Vel2 { left: 1, right: 2 });
    assert_eq!(
        Vel2::from_mm_s(-30, -29, 20),
        Vel2 {
            left: -2,
            right: -1
        }
    );
    // Left +1, right −1: pattern 0x01FF = 511, not 1·256 − 1 = 255.
    assert_eq!(Vel2 { left: 1, right: -1 }.to_arg(), 0x01FF);
    assert_eq!(Vel2::from_arg(0x01FF), Vel2 { left: 1, right: -1 });
    // Both backwards: −1, −1 → 0xFFFF = −1 → sent as 1B 01 00.
    assert_eq!(
        Vel2 {
            left: -1,
            right: -1
        }
        .to_arg(),
        -1
    );
    assert_eq!(
        Vel2::from_arg(-1),
        Vel2 {
            left: -1,
            right: -1
        }
    );
    assert_eq!(
        Vel2 {
            left: -10,
            right: 15
        }
        .to_mm_s(20),
        (-200, 300)
    );
}

#[test]
fn string_argument() {
    // 50 2B 02 'h' 'i': 0x502B + 0x0268 = 0x5293, then 0x69 XORed into the
    // low byte: 0x52FA. count = 5 + 2 = 7.
    let cmd = Command::Other {
        number: 0x50,
        arg: Arg::Str(b"hi"),
    };
    let mut buf = [0; 16];
    let n = cmd.encode(&mut buf).unwrap();
    assert_eq!(
        &buf[..n],
        &[0xFA, 0xFB, 0x07, 0x50, 0x2B, 0x02, 0x68, 0x69, 0x52, 0xFA]
    );
    assert_eq!(Command::decode(Packet::parse(&buf[..n]).unwrap()), Ok(cmd));
}

#[test]
fn encoders_report_small_buffers_and_bad_args() {
    let mut buf = [0; 8];
    assert_eq!(
        Command::Vel(1).encode(&mut buf),
        Err(EncodeError::BufferTooSmall { needed: 9 })
    );
    assert_eq!(Command::Stop.encode(&mut buf), Ok(6));
    let mut big = [0; 16];
    let too_big = Command::Other {
        number: 99,
        arg: Arg::Int(70_000),
    };
    assert_eq!(
        too_big.encode(&mut big),
        Err(EncodeError::ArgOutOfRange { value: 70_000 })
    );
    let long = [b'x'; 200];
    let cmd = Command::Other {
        number: 99,
        arg: Arg::Str(&long[..195]),
    };
    assert!(matches!(
        cmd.encode(&mut [0; 256]),
        Err(EncodeError::PacketTooLong { .. })
    ));
}

#[test]
fn command_decode_errors() {
    // ENABLE without its argument.
    let p = Packet::new(4, &[]);
    assert_eq!(Command::decode(p), Err(CommandError::MissingArg));
    // An unknown argument type byte.
    assert_eq!(
        Command::decode(Packet::new(11, &[0x44, 0, 0])),
        Err(CommandError::BadArg)
    );
    // VEL 40000 does not fit i16.
    assert_eq!(
        Command::decode(Packet::new(11, &[0x3B, 0x40, 0x9C])),
        Err(CommandError::ArgOutOfRange { value: 40000 })
    );
}

/// A SIP laid out byte by byte.
const SIP_BASE: [u8; 26] = [
    0x64, 0x00, // XPOS 100
    0xFF, 0x7F, // YPOS 0x7FFF
    0x00, 0x04, // THPOS 1024
    0xC8, 0x00, // L VEL 200
    0x38, 0xFF, // R VEL −200
    0x7D, // BATTERY 12.5 V
    0x01, 0x03, // STALL: left stalled; high byte 0x03: right stalled, front bumper 0
    0xFB, 0xFF, // CONTROL −5
    0x21, 0x00, // FLAGS: motors on, e-stop
    0x2D, // COMPASS 45 → 90°
    0x02, // two readings
    0x03, 0xDC, 0x05, // sonar 3: 1500
    0x0F, 0x88, 0x13, // sonar 15: 5000
    0x01, // GRIP_STATE (first optional field)
];

#[test]
fn sip_laid_out_by_hand() {
    let sip = Sip::decode(Packet::new(0x33, &SIP_BASE)).unwrap();
    assert!(sip.moving);
    assert_eq!((sip.x, sip.y, sip.th), (100, 0x7FFF, 1024));
    assert_eq!((sip.left_vel, sip.right_vel), (200, -200));
    assert_eq!(sip.battery_volts(), 12.5);
    assert!(sip.left_stalled() && sip.right_stalled());
    assert_eq!((sip.front_bumpers(), sip.rear_bumpers()), (0b1, 0));
    assert_eq!(sip.control, -5);
    assert!(sip.motors_enabled() && sip.estop());
    assert_eq!(sip.compass_deg(), 90);
    assert_eq!(sip.sonar.len(), 2);
    let r: [SonarReading; 2] = [sip.sonar.get(0).unwrap(), sip.sonar.get(1).unwrap()];
    assert_eq!(
        r,
        [
            SonarReading {
                number: 3,
                range: 1500
            },
            SonarReading {
                number: 15,
                range: 5000
            }
        ]
    );
    assert_eq!(sip.tail.grip_state, Some(1));
    assert_eq!(sip.tail.anport, None);
    assert_eq!(sip.tail.present(), 1);
}

#[test]
fn sip_without_tail_and_with_cut_tails() {
    // Ends right after the readings.
    let sip = Sip::decode(Packet::new(0x32, &SIP_BASE[..25])).unwrap();
    assert!(!sip.moving);
    assert_eq!(sip.tail, SipTail::default());
    // The tail through BATTERYX10 126 = 0x007E (12.6 V: decivolts, as
    // BATTERY), then CHARGESTATE 2.
    let mut p = [0u8; 40];
    p[..26].copy_from_slice(&SIP_BASE);
    p[26..34].copy_from_slice(&[0x02, 0x80, 0x0F, 0xF0, 0x7E, 0x00, 0x02, 0x10]);
    let sip = Sip::decode(Packet::new(0x32, &p[..32])).unwrap();
    assert_eq!(sip.tail.battery_x10, Some(126));
    assert_eq!(sip.battery_x10_volts(), Some(12.6));
    assert_eq!(sip.tail.digout, Some(0xF0));
    assert_eq!(sip.tail.charge_state, None);
    assert_eq!(sip.tail.present(), 6);
    let sip = Sip::decode(Packet::new(0x32, &p[..33])).unwrap();
    assert_eq!(sip.tail.charge_state, Some(2));
    // One byte of ROTVEL: cut inside a field.
    assert_eq!(
        Sip::decode(Packet::new(0x32, &p[..34])),
        Err(SipError::Truncated { field: "rot_vel" })
    );
}

#[test]
fn sip_errors() {
    assert_eq!(
        Sip::decode(Packet::new(0x90, &SIP_BASE)),
        Err(SipError::NotASip { kind: 0x90 })
    );
    assert_eq!(
        Sip::decode(Packet::new(0x32, &SIP_BASE[..10])),
        Err(SipError::Truncated { field: "BATTERY" })
    );
    // Count says two readings, only one and a third are there.
    assert_eq!(
        Sip::decode(Packet::new(0x32, &SIP_BASE[..23])),
        Err(SipError::Truncated {
            field: "sonar readings"
        })
    );
}

#[test]
fn sync2_reply_by_hand() {
    let payload = b"AMRISim\0Pioneer\0p3dx\0";
    let r = Sync2Reply::decode(Packet::new(2, payload)).unwrap();
    assert_eq!(
        (r.name, r.class, r.subclass),
        ("AMRISim", "Pioneer", "p3dx")
    );
    assert_eq!(
        Sync2Reply::decode(Packet::new(2, b"AMRISim\0Pioneer\0p3dx")),
        Err(ReplyError::Malformed { field: "subclass" })
    );
    let mut buf = [0; 64];
    let n = r.encode(&mut buf).unwrap();
    assert_eq!(&buf[4..n - 2], payload);
}

#[test]
fn encoder_reply_by_hand() {
    // left = −2 (FE FF FF FF), right = 0x01020304 (04 03 02 01).
    let payload = [0xFE, 0xFF, 0xFF, 0xFF, 0x04, 0x03, 0x02, 0x01];
    let r = EncoderReply::decode(Packet::new(0x90, &payload)).unwrap();
    assert_eq!(
        r,
        EncoderReply {
            left: -2,
            right: 0x0102_0304
        }
    );
    assert_eq!(
        EncoderReply::decode(Packet::new(0x90, &payload[..7])),
        Err(ReplyError::Malformed { field: "right" })
    );
}

#[test]
fn config_reply_strings_only_and_full() {
    let r = ConfigReply::decode(Packet::new(0x20, b"Pioneer\0p3dx\0SN123\0\x01\x02")).unwrap();
    assert_eq!(
        (r.robot_type, r.subtype, r.serial),
        ("Pioneer", "p3dx", "SN123")
    );
    assert_eq!(r.limits, None);
    assert_eq!(r.rest, &[1, 2]);

    let limits = ConfigLimits {
        rot_vel_top: 500,
        trans_vel_top: 2200,
        name: "robbie",
        sip_cycle_ms: 100,
        watchdog_ms: 2000,
        rot_vel_max: 300,
        trans_vel_max: 1800,
        trans_accel: 250,
        trans_decel: 350,
        ..ConfigLimits::default()
    };
    let full = ConfigReply {
        robot_type: "Pioneer",
        subtype: "p3dx",
        serial: "SN1",
        limits: Some(limits),
        tail: ConfigTail::default(),
        rest: &[9, 9],
    };
    let mut buf = [0; 200];
    let n = full.encode(&mut buf).unwrap();
    let packet = Packet::parse(&buf[..n]).unwrap();
    // Hand check of the layout: after "Pioneer\0p3dx\0SN1\0" (17 bytes)
    // come FourMots (1) and RotVelTop 500 = F4 01.
    assert_eq!(&packet.payload()[17..20], &[0x00, 0xF4, 0x01]);
    // then TransVelTop 2200 = 98 08.
    assert_eq!(&packet.payload()[20..22], &[0x98, 0x08]);
    // The two bytes after the block are the first tail field, trans KP.
    let read_back = ConfigReply {
        tail: ConfigTail {
            trans_kp: Some(0x0909),
            ..ConfigTail::default()
        },
        rest: &[],
        ..full
    };
    assert_eq!(ConfigReply::decode(packet), Ok(read_back));
}

/// A full CONFIG reply laid out by hand from P2OS.md's table, every field
/// with its own value so that a field out of place shows; the checksum was
/// computed by hand over type and payload (big-endian words, the odd last
/// byte XORed into the low byte).
const CONFIG_FULL: [u8; 112] = [
    0xFA, 0xFB, 0x6D, 0x20, // header, count 109 (payload 106 + type + checksum), type
    0x50, 0x69, 0x6F, 0x6E, 0x65, 0x65, 0x72, 0x00, // robot type: "Pioneer\0"
    0x70, 0x33, 0x64, 0x78, 0x00, // subtype: "p3dx\0"
    0x53, 0x49, 0x4D, 0x00, // serial number: "SIM\0"
    0x00, // (reserved): 0
    0x96, 0x00, // rot vel top: 150 = 0x0096
    0xB8, 0x0B, // trans vel top: 3000 = 0x0BB8
    0x64, 0x00, // rot accel top: 100 = 0x0064
    0x2C, 0x01, // trans accel top: 300 = 0x012C
    0xE8, 0x03, // PWM max: 1000 = 0x03E8
    0x41, 0x4D, 0x52, 0x49, 0x53, 0x69, 0x6D, 0x00, // name: "AMRISim\0"
    0x64, // SIP cycle: 100
    0x01, // host baud: 1
    0x02, // aux1 baud: 2
    0x01, 0x00, // has gripper: 1 = 0x0001
    0x01, 0x00, // front sonar: 1 = 0x0001
    0x01, // rear sonar: 1
    0x73, 0x00, // low battery: 115 = 0x0073
    0xBA, 0x40, // rev count: 16570 = 0x40BA
    0xD0, 0x07, // watchdog: 2000 = 0x07D0
    0x03, // normal motion packets: 3
    0xC8, 0x00, // stall value: 200 = 0x00C8
    0x32, 0x00, // stall count: 50 = 0x0032
    0x90, 0x01, // joystick vel: 400 = 0x0190
    0x3C, 0x00, // joystick rot vel: 60 = 0x003C
    0x8C, 0x00, // rot vel max: 140 = 0x008C
    0xC4, 0x09, // trans vel max: 2500 = 0x09C4
    0x5A, 0x00, // rot accel: 90 = 0x005A
    0x50, 0x00, // rot decel: 80 = 0x0050
    0x28, 0x00, // rot KP: 40 = 0x0028
    0x14, 0x00, // rot KV: 20 = 0x0014
    0x05, 0x00, // rot KI: 5 = 0x0005
    0xFA, 0x00, // trans accel: 250 = 0x00FA
    0x5E, 0x01, // trans decel: 350 = 0x015E
    0x1E, 0x00, // trans KP: 30 = 0x001E
    0x1A, 0x00, // trans KV: 26 = 0x001A
    0x04, 0x00, // trans KI: 4 = 0x0004
    0x05, // front bumpers: 5
    0x07, // rear bumpers: 7
    0x01, // charger type: 1
    0x28, // sonar cycle: 40
    0x02, // reset baud: 2
    0x01, // gyro type: 1
    0xFD, 0xFF, // drift factor: -3 = 0xFFFD
    0x03, // aux2 baud: 3
    0x04, // aux3 baud: 4
    0x80, 0x00, // ticks per mm: 128 = 0x0080
    0x6E, 0x00, // shutdown voltage: 110 = 0x006E
    0x31, 0x2E, 0x32, 0x00, // firmware version: "1.2\0"
    0xF2, 0x03, // gyro CW: 1010 = 0x03F2
    0xDE, 0x03, // gyro CCW: 990 = 0x03DE
    0x09, // kinematics delay: 9
    0xC8, 0xAD, // checksum 0xC8AD, high byte first
];

/// What [`CONFIG_FULL`] says, field by field.
fn config_full() -> ConfigReply<'static> {
    ConfigReply {
        robot_type: "Pioneer",
        subtype: "p3dx",
        serial: "SIM",
        limits: Some(ConfigLimits {
            four_motors: 0,
            rot_vel_top: 150,
            trans_vel_top: 3000,
            rot_accel_top: 100,
            trans_accel_top: 300,
            pwm_max: 1000,
            name: "AMRISim",
            sip_cycle_ms: 100,
            host_baud: 1,
            aux_baud: 2,
            gripper: 1,
            front_sonar: 1,
            rear_sonar: 1,
            low_battery: 115,
            rev_count: 16570,
            watchdog_ms: 2000,
            normal_mpacs: 3,
            stall_val: 200,
            stall_count: 50,
            joy_vel: 400,
            joy_rot_vel: 60,
            rot_vel_max: 140,
            trans_vel_max: 2500,
            rot_accel: 90,
            rot_decel: 80,
            rot_kp: 40,
            rot_kv: 20,
            rot_ki: 5,
            trans_accel: 250,
            trans_decel: 350,
        }),
        tail: ConfigTail {
            trans_kp: Some(30),
            trans_kv: Some(26),
            trans_ki: Some(4),
            front_bumpers: Some(5),
            rear_bumpers: Some(7),
            charger_type: Some(1),
            sonar_cycle_ms: Some(40),
            reset_baud: Some(2),
            gyro_type: Some(1),
            drift_factor: Some(-3),
            aux2_baud: Some(3),
            aux3_baud: Some(4),
            ticks_per_mm: Some(128),
            shutdown_voltage: Some(110),
            firmware_version: Some("1.2"),
            gyro_cw: Some(1010),
            gyro_ccw: Some(990),
            kinematics_delay: Some(9),
        },
        rest: &[],
    }
}

/// `fuzzyc p2os decode` shows every field of the CONFIG reply, the tail's
/// too, by name.
#[cfg(feature = "std")]
#[test]
fn config_reply_description_names_the_tail() {
    let d = describe(&CONFIG_FULL);
    assert!(
        d.starts_with("CONFIG reply type \"Pioneer\" subtype \"p3dx\""),
        "{d}"
    );
    for field in [
        "; trans_kp 30 trans_kv 26 trans_ki 4 front_bumpers 5 rear_bumpers 7",
        " drift_factor -3 ",
        " firmware_version \"1.2\" gyro_cw 1010 gyro_ccw 990 kinematics_delay 9",
    ] {
        assert!(d.contains(field), "{field:?} not in {d}");
    }
    assert!(!d.contains("more bytes"), "{d}");
    // A reply cut inside the tail shows the fields it has and no more.
    let packet = Packet::parse(&CONFIG_FULL).unwrap();
    let mut buf = [0u8; MAX_PACKET_LEN];
    let n = Packet::new(0x20, &packet.payload()[..90])
        .write(&mut buf)
        .unwrap();
    let d = describe(&buf[..n]);
    assert!(d.contains(" charger_type 1"), "{d}");
    assert!(!d.contains("firmware_version"), "{d}");
}

#[test]
fn config_reply_full_layout_byte_for_byte() {
    let want = config_full();
    assert_eq!(want.tail.present(), reply::CONFIG_TAIL_FIELDS);
    let mut buf = [0u8; MAX_PACKET_LEN];
    let n = want.encode(&mut buf).unwrap();
    assert_eq!(&buf[..n], &CONFIG_FULL[..], "encoding");
    // The checksum is the frame's, and the stream decoder takes the bytes.
    let packet = Packet::parse(&CONFIG_FULL).unwrap();
    assert_eq!(checksum(&CONFIG_FULL[3..110]), 0xC8AD);
    let mut dec = Decoder::new();
    let mut input = &CONFIG_FULL[..];
    assert_eq!(dec.decode(&mut input, 0), Some(Ok(packet)));
    assert_eq!(ConfigReply::decode(packet), Ok(want));
    // Bytes after the kinematics delay (other robots' fields) are kept.
    let mut longer = [0u8; 110];
    longer[..106].copy_from_slice(packet.payload());
    longer[106..].copy_from_slice(&[1, 2, 3, 4]);
    let r = ConfigReply::decode(Packet::new(0x20, &longer)).unwrap();
    assert_eq!((r.tail, r.rest), (want.tail, &[1, 2, 3, 4][..]));
}

#[test]
fn config_reply_cut_short_stops_where_the_packet_ends() {
    let full = config_full();
    let payload = Packet::parse(&CONFIG_FULL).unwrap().payload();
    let at = |len: usize| ConfigReply::decode(Packet::new(0x20, &payload[..len]));
    // Through trans decel (offset 77): the block, no tail.
    let r = at(77).unwrap();
    assert_eq!(r.limits, full.limits);
    assert_eq!((r.tail, r.rest), (ConfigTail::default(), &[][..]));
    // Inside the block: no limits, the bytes after the strings kept.
    let r = at(60).unwrap();
    assert_eq!(r.limits, None);
    assert_eq!(r.rest, &payload[17..60]);
    // Through the gyro type (offset 89), then one byte of the drift factor:
    // nine tail fields, the cut byte left in rest.
    let r = at(90).unwrap();
    assert_eq!(r.tail.present(), 9);
    assert_eq!((r.tail.gyro_type, r.tail.drift_factor), (Some(1), None));
    assert_eq!(r.rest, &[0xFD]);
    // The firmware version without its NUL: stops before it.
    let r = at(100).unwrap();
    assert_eq!(r.tail.shutdown_voltage, Some(110));
    assert_eq!(r.tail.firmware_version, None);
    assert_eq!(r.rest, b"1.2");
    // Every cut decodes (only the strings are required) and re-encodes to
    // the same bytes.
    for len in 17..=payload.len() {
        let r = at(len).unwrap();
        let mut buf = [0u8; MAX_PACKET_LEN];
        let n = r.encode(&mut buf).unwrap();
        assert_eq!(Packet::parse(&buf[..n]).unwrap().payload(), &payload[..len]);
    }
    assert_eq!(at(16), Err(ReplyError::Malformed { field: "serial" }));
}

use std::vec::Vec;

use proptest::prelude::*;

use super::message::{PARAM_SPEED_SCALE, SET_PARAM, START, STOP, TELEMETRY, state};
use super::*;
use crate::control::{ControlLoop, PathFollower, StepClock};
use crate::kinematics::Pose;
use crate::p2os::P3DX;
use crate::path::{PathSpec, Point};

fn key() -> Key {
    Key::new(core::array::from_fn(|i| i as u8))
}

fn other_key() -> Key {
    Key::new([0xEE; 16])
}

const STOP_1: [u8; 18] = [
    0xA5, 0x5A, 0x0D, 0x01, 0x01, 0x00, 0x00, 0x00, 0xC6, 0xE6, 0x3D, 0xA5, 0x59, 0xFD, 0x21, 0xDE,
    0x58, 0xE0,
];
const START_2: [u8; 18] = [
    0xA5, 0x5A, 0x0D, 0x02, 0x02, 0x00, 0x00, 0x00, 0xAB, 0x08, 0x8E, 0x8D, 0xFD, 0x5D, 0x29, 0x23,
    0x00, 0xCE,
];

fn frame(key: &Key, cmd: &Command<'_>, seq: u32) -> Vec<u8> {
    let mut c = Console::new(key.clone(), seq);
    let mut out = [0u8; MAX_FRAME];
    let (n, s) = c.encode(cmd, &mut out).unwrap();
    assert_eq!(s, seq);
    out[..n].to_vec()
}

fn events(st: &mut Station, bytes: &[u8], now: u32) -> Vec<Event> {
    let mut rest = bytes;
    let mut v = Vec::new();
    while let Some(e) = st.decode(&mut rest, now) {
        v.push(e);
    }
    v
}

fn started() -> Station {
    let mut st = Station::new(key());
    let ev = events(&mut st, &frame(&key(), &Command::Start, 1), 0);
    assert_eq!(ev, [Event::Start]);
    assert!(!st.stopped());
    st
}

#[test]
fn vectors() {
    // The published check values of the two primitives.
    assert_eq!(crc16(b"123456789"), 0x29B1);
    let msg: [u8; 15] = core::array::from_fn(|i| i as u8);
    assert_eq!(key().mac(&msg), 0xA129_CA61_49BE_45E5, "SipHash-2-4 paper");
    // The module docs' frames.
    assert_eq!(frame(&key(), &Command::Stop, 1), STOP_1);
    assert_eq!(frame(&key(), &Command::Start, 2), START_2);
    let f = Frame::parse(&STOP_1).unwrap();
    assert_eq!(
        (f.kind, f.seq, f.payload, f.mac),
        (STOP, 1, &[][..], 0xDE21_FD59_A53D_E6C6)
    );
    assert!(f.authentic(&key()) && !f.authentic(&other_key()));
    assert_eq!(crc16(&STOP_1[2..16]), 0xE058);
    assert_eq!(f.bytes(), &STOP_1);
    assert_eq!(f.wire_len(), 18);
    // SET_PARAM speed 500 ‰: 01 F4 01 00 00, 23 bytes.
    let p = frame(&key(), &Command::SetParam(Param::SpeedScale(500)), 3);
    assert_eq!(
        &p[2..13],
        &[18, SET_PARAM, 3, 0, 0, 0, PARAM_SPEED_SCALE, 0xF4, 1, 0, 0]
    );
    assert_eq!(p.len(), 23);
    // A circle: shape 0, open, then xc yc R as i32.
    let c = frame(
        &key(),
        &Command::SetPath(PathSpec::Circle {
            center: (0.0, 1500.0),
            radius: 1500.0,
        }),
        4,
    );
    assert_eq!(
        &c[8..22],
        &[0, 0, 0, 0, 0, 0, 0xDC, 0x05, 0, 0, 0xDC, 0x05, 0, 0]
    );
    assert_eq!(c.len(), OVERHEAD + 14);
    // The longest frame: a polyline of MAX_POINTS points.
    let pts = [(1.0, 2.0); MAX_POINTS];
    let l = frame(
        &key(),
        &Command::SetPath(PathSpec::Polyline {
            points: &pts[..],
            closed: true,
        }),
        5,
    );
    assert_eq!(l.len(), MAX_FRAME);
    assert_eq!(MAX_FRAME, 148);
}

#[test]
fn parse_rejects_each_kind_of_bad_frame() {
    assert_eq!(Frame::parse(&[0xA5]), Err(FrameError::TooShort { len: 1 }));
    assert_eq!(Frame::parse(&[0xFA, 0xFB, 13]), Err(FrameError::BadSync));
    assert_eq!(
        Frame::parse(&[0xA5, 0x5A, 12]),
        Err(FrameError::BadLength { len: 12 })
    );
    assert_eq!(
        Frame::parse(&STOP_1[..17]),
        Err(FrameError::LengthMismatch {
            expected: 18,
            actual: 17
        })
    );
    let mut bad = STOP_1;
    bad[9] ^= 1;
    assert!(matches!(
        Frame::parse(&bad),
        Err(FrameError::BadChecksum { .. })
    ));
}

#[test]
fn keys_read_from_hex_and_never_show() {
    let k = Key::from_hex("00010203 04050607-08090a0b:0C0D0E0F\n").unwrap();
    assert_eq!(k, key());
    assert_eq!(std::format!("{k:?}"), "Key(..)");
    assert_eq!(Key::from_hex("0011"), Err(KeyError::Length { digits: 4 }));
    assert_eq!(
        Key::from_hex(&"00".repeat(17)),
        Err(KeyError::Length { digits: 33 })
    );
    assert_eq!(Key::from_hex("zz"), Err(KeyError::NotHex));
    let shown = std::format!("{}", Key::from_hex("00112233zz").unwrap_err());
    assert!(!shown.contains("0011"), "{shown}");
}

#[test]
fn the_station_starts_stopped_and_obeys_the_operator() {
    let mut st = Station::new(key());
    assert!(st.stopped());
    let mut c = Console::new(key(), 10);
    let mut out = [0u8; MAX_FRAME];
    let mut send = |st: &mut Station, cmd: Command<'_>| {
        let (n, _) = c.encode(&cmd, &mut out).unwrap();
        events(st, &out[..n], 0)
    };
    assert_eq!(send(&mut st, Command::Start), [Event::Start]);
    assert!(!st.stopped());
    assert_eq!(
        send(&mut st, Command::SetParam(Param::SpeedScale(400))),
        [Event::Param(Param::SpeedScale(400))]
    );
    assert_eq!(st.speed_scale(), 400);
    let pts = [(0.0, 0.0), (1000.0, 0.0), (1000.0, 1000.4)];
    let path = PathSpec::Arcs {
        points: &pts[..],
        closed: false,
    };
    assert_eq!(send(&mut st, Command::SetPath(path)), [Event::Path]);
    let got = st.take_path().unwrap();
    assert_eq!(got.points(), &[(0.0, 0.0), (1000.0, 0.0), (1000.0, 1000.0)]);
    assert!(matches!(got, PathSpec::Arcs { closed: false, .. }));
    assert!(st.take_path().is_none(), "taken once");
    assert!(st.path().is_some(), "but kept");
    assert_eq!(send(&mut st, Command::Ping), [Event::Ping]);
    assert_eq!(
        send(&mut st, Command::Stop),
        [Event::Stop {
            authenticated: true
        }]
    );
    assert!(st.stopped());
    assert_eq!(st.last_seq(), 14);
    let k = st.counters();
    assert_eq!((k.good, k.stops, k.bad_mac, k.replayed), (5, 1, 0, 0));
    // Every command was acknowledged, in order; the fifth did not fit.
    let mut out = [0u8; REPORT_BUFFER];
    let mut acks = Vec::new();
    let mut rx = Console::new(key(), 1);
    while let Ok(Some(n)) = st.transmit(0, &Telemetry::default(), &mut out) {
        let mut rest = &out[..n];
        while let Some(r) = rx.decode(&mut rest, 0) {
            acks.push(r.report.unwrap());
        }
    }
    let seqs: Vec<_> = acks
        .iter()
        .filter_map(|r| match r {
            Report::Ack { seq, .. } => Some(*seq),
            _ => None,
        })
        .collect();
    assert_eq!(seqs, [10, 11, 12, 13]);
    assert_eq!(st.counters().outbox_full, 1);
    assert!(matches!(acks.last(), Some(Report::Telemetry(_))));
}

#[test]
fn a_replayed_frame_is_refused_and_a_replayed_stop_still_stops() {
    let mut st = started();
    let start = frame(&key(), &Command::Start, 1);
    let stop = frame(&key(), &Command::Stop, 2);
    assert_eq!(
        events(&mut st, &stop, 0),
        [Event::Stop {
            authenticated: true
        }]
    );
    assert_eq!(
        events(&mut st, &start, 0),
        [Event::Dropped(Dropped::Replayed {
            kind: START,
            seq: 1
        })]
    );
    assert!(st.stopped());
    // The same STOP again: not fresh, honoured all the same.
    let mut st = started();
    events(&mut st, &stop, 0);
    events(&mut st, &frame(&key(), &Command::Start, 3), 0);
    assert!(!st.stopped());
    assert_eq!(
        events(&mut st, &stop, 0),
        [Event::Stop {
            authenticated: false
        }]
    );
    assert!(st.stopped());
    let c = st.counters();
    assert_eq!((c.replayed, c.stops, c.good), (1, 2, 3));
    assert_ne!(
        st.telemetry(Telemetry::default()).state & state::UNAUTHENTICATED_STOP,
        0
    );
}

#[test]
fn a_forged_start_is_refused_and_a_forged_stop_honoured() {
    let mut st = Station::new(key());
    let forged = frame(&other_key(), &Command::Start, 100);
    assert_eq!(
        events(&mut st, &forged, 0),
        [Event::Dropped(Dropped::BadMac {
            kind: START,
            seq: 100
        })]
    );
    assert!(st.stopped());
    let mut st = started();
    // A forged STOP with a huge sequence number stops the robot but does
    // not move the sequence: the operator is not locked out.
    let forged = frame(&other_key(), &Command::Stop, u32::MAX);
    assert_eq!(
        events(&mut st, &forged, 0),
        [Event::Stop {
            authenticated: false
        }]
    );
    assert!(st.stopped());
    assert_eq!(st.last_seq(), 1);
    assert_eq!(
        events(&mut st, &frame(&key(), &Command::Start, 2), 0),
        [Event::Start]
    );
    let c = st.counters();
    assert_eq!((c.bad_mac, c.stops, c.good), (1, 1, 2));
    // The NACK says why.
    let mut st = Station::new(key());
    events(&mut st, &frame(&other_key(), &Command::Ping, 7), 0);
    let mut out = [0u8; REPORT_BUFFER];
    let n = st
        .transmit(0, &Telemetry::default(), &mut out)
        .unwrap()
        .unwrap();
    let mut rx = Console::new(key(), 1);
    let r = rx.decode(&mut &out[..n], 0).unwrap().report;
    assert_eq!(
        r,
        Ok(Report::Nack {
            kind: message::PING,
            seq: 7,
            reason: NackReason::BadMac
        })
    );
}

#[test]
fn every_truncation_is_dropped_and_counted() {
    let start = frame(&key(), &Command::Start, 1);
    for cut in 1..start.len() {
        let mut st = Station::new(key());
        let ev = events(&mut st, &start[..cut], 0);
        assert!(ev.is_empty(), "cut {cut}: {ev:?}");
        assert_eq!(
            st.poll(1000),
            Some(Event::Dropped(Dropped::Line(DecodeError::Truncated {
                received: cut
            })))
        );
        while st.poll(1000).is_some() {}
        assert!(st.stopped());
        assert_eq!(st.counters().truncated, 1, "cut {cut}");
        // The next whole frame is taken.
        assert_eq!(
            events(&mut st, &frame(&key(), &Command::Start, 2), 1001),
            [Event::Start]
        );
    }
}

#[test]
fn every_bit_flip_is_refused_or_only_stops() {
    let pts = [(0.0, 0.0), (1000.0, 0.0), (1000.0, 1000.0)];
    let cmds = [
        Command::Start,
        Command::Stop,
        Command::Ping,
        Command::SetParam(Param::SpeedScale(700)),
        Command::SetPath(PathSpec::Polyline {
            points: &pts[..],
            closed: false,
        }),
    ];
    for cmd in cmds {
        let good = frame(&key(), &cmd, 5);
        for bit in 0..good.len() * 8 {
            let mut bad = good.clone();
            bad[bit / 8] ^= 1 << (bit % 8);
            let mut st = Station::new(key());
            let ev = events(&mut st, &bad, 0);
            while st.poll(10_000).is_some() {}
            for e in &ev {
                assert!(
                    matches!(e, Event::Dropped(_) | Event::Stop { .. }),
                    "{cmd:?} bit {bit}: {e:?}"
                );
            }
            assert!(st.stopped() && st.path().is_none() && st.speed_scale() == 1000);
            let c = st.counters();
            assert_eq!(c.good, 0, "{cmd:?} bit {bit}");
            if ev.iter().any(|e| matches!(e, Event::Stop { .. })) {
                assert!(matches!(cmd, Command::Stop), "{cmd:?} bit {bit}");
            }
        }
    }
}

#[test]
fn unknown_types_and_bad_payloads_are_dropped() {
    let mut st = started();
    let mut out = [0u8; MAX_FRAME];
    let n = write_frame(&key(), 0x42, 9, &[], &mut out).unwrap();
    assert_eq!(
        events(&mut st, &out[..n], 0),
        [Event::Dropped(Dropped::UnknownType(0x42))]
    );
    // A robot's own frame sent back to it is not a command.
    let n = write_frame(&key(), TELEMETRY, 10, &[0; 39], &mut out).unwrap();
    assert_eq!(
        events(&mut st, &out[..n], 0),
        [Event::Dropped(Dropped::UnknownType(TELEMETRY))]
    );
    for (payload, why) in [
        (&[PARAM_SPEED_SCALE, 0xE9, 3, 0, 0][..], BadPayload::Value),
        (&[9, 0, 0, 0, 0][..], BadPayload::Param),
        (&[PARAM_SPEED_SCALE, 0][..], BadPayload::Length),
    ] {
        let n = write_frame(&key(), SET_PARAM, st.last_seq() + 1, payload, &mut out).unwrap();
        assert_eq!(
            events(&mut st, &out[..n], 0),
            [Event::Dropped(Dropped::BadPayload {
                kind: SET_PARAM,
                why
            })]
        );
    }
    for payload in [
        &[0u8, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0][..], // R = 0
        &[7u8, 0][..],                                     // no such shape
        &[2u8, 0, 1, 0, 0, 0, 1, 0, 0, 0][..],             // one point
        &[0u8, 2][..],                                     // closed = 2
    ] {
        let n = write_frame(
            &key(),
            message::SET_PATH,
            st.last_seq() + 1,
            payload,
            &mut out,
        )
        .unwrap();
        let ev = events(&mut st, &out[..n], 0);
        assert!(
            matches!(ev[..], [Event::Dropped(Dropped::BadPayload { .. })]),
            "{payload:?}: {ev:?}"
        );
    }
    assert!(st.path().is_none());
    let c = st.counters();
    assert_eq!((c.unknown, c.bad_payload, c.good), (2, 7, 1));
    // An ellipse whose K does not exceed the foci's distance is refused.
    let e = Command::SetPath(PathSpec::Ellipse {
        focus1: (0.0, 0.0),
        focus2: (1000.0, 0.0),
        k: 1000.0,
    });
    let ev = events(&mut st, &frame(&key(), &e, 100), 0);
    assert!(matches!(
        ev[..],
        [Event::Dropped(Dropped::BadPayload { .. })]
    ));
    // The encoder refuses what it cannot send.
    let mut c = Console::new(key(), 1);
    let one = [(0.0, 0.0)];
    let far = [(0.0, 0.0), (2.0e6, 0.0)];
    assert_eq!(
        c.encode(
            &Command::SetPath(PathSpec::Polyline {
                points: &one[..],
                closed: false
            }),
            &mut out
        ),
        Err(EncodeError::PointCount { points: 1 })
    );
    assert_eq!(
        c.encode(
            &Command::SetPath(PathSpec::Polyline {
                points: &far[..],
                closed: false
            }),
            &mut out
        ),
        Err(EncodeError::Coordinate)
    );
    assert_eq!(
        c.encode(&Command::Stop, &mut out[..10]),
        Err(EncodeError::BufferTooSmall { needed: 18 })
    );
}

#[test]
fn telemetry_comes_on_its_period_and_syncs_the_console() {
    let mut st = started();
    let mut out = [0u8; REPORT_BUFFER];
    // The ACK of START first, then telemetry at once, then every 250 ms.
    let mut sent = Vec::new();
    for t in (0..=1000).step_by(10) {
        while let Some(n) = st.transmit(t, &Telemetry::default(), &mut out).unwrap() {
            sent.push((t, out[..n].to_vec()));
        }
    }
    let times: Vec<_> = sent.iter().map(|(t, _)| *t).collect();
    assert_eq!(times, [0, 0, 250, 500, 750, 1000]);
    assert_eq!(sent[1].1.len(), 57);
    // A console started from a lower number catches up with the robot.
    let mut c = Console::new(key(), 1);
    for (t, f) in &sent {
        let mut rest = &f[..];
        while let Some(r) = c.decode(&mut rest, *t) {
            r.report.unwrap();
        }
    }
    assert_eq!(c.next_seq(), 2);
    assert_eq!(c.counters().reports, 6);
    // The console's own frame heard back is not a report and does not
    // move its idea of the robot's sequence.
    let echo = frame(&key(), &Command::Stop, 4_000_000_000);
    assert_eq!(
        c.decode(&mut &echo[..], 0).unwrap().report,
        Err(Refused::Unknown)
    );
    // Old frames again are refused as replays.
    let mut rest = &sent[2].1[..];
    assert_eq!(
        c.decode(&mut rest, 0).unwrap().report,
        Err(Refused::Replayed)
    );
    // SET_PARAM changes the period.
    events(
        &mut st,
        &frame(&key(), &Command::SetParam(Param::TelemetryPeriod(100)), 2),
        1000,
    );
    assert_eq!(st.telemetry_period_ms(), 100);
    // A period outside 100..=500 ms is refused: telemetry stays ≥ 2 Hz.
    let ev = events(
        &mut st,
        &frame(&key(), &Command::SetParam(Param::TelemetryPeriod(501)), 3),
        1000,
    );
    assert!(matches!(
        ev[..],
        [Event::Dropped(Dropped::BadPayload { .. })]
    ));
}

#[test]
fn telemetry_carries_the_step_and_the_state() {
    let circle = PathSpec::Circle {
        center: (0.0, 0.0),
        radius: 1000.0,
    };
    struct Fixed;
    impl crate::Controller<2, 2> for Fixed {
        fn eval(&mut self, _: [i32; 2]) -> [i32; 2] {
            [200, 300]
        }
    }
    let mut f = PathFollower::new(Fixed, circle, P3DX);
    let mut out = [0u8; 16];
    let s = f
        .step_pose(Pose::from_p2os(1100.4, -20.0, 1.0), 100, &mut out)
        .unwrap();
    let st = started();
    let t = st.telemetry(Telemetry::from_step(&s, 1234));
    assert_eq!((t.time_ms, t.x_mm, t.y_mm), (1234, 1100, -20));
    assert_eq!(t.heading_cdeg, 5730, "1 rad = 57.30°");
    // e = |(1100.4, −20)| − 1000 = 100.58 mm.
    assert_eq!((t.e_mm, t.v_left, t.v_right), (101, 200, 300));
    assert_eq!((t.state, t.last_seq, t.speed_permille), (0, 1, 1000));
    assert_eq!(Telemetry::from_bytes(&t.to_bytes()), Some(t));
    let st = Station::new(key());
    assert_eq!(st.telemetry(t).state, state::STOPPED);
}

#[test]
fn stop_takes_effect_at_the_next_control_step() {
    struct Cruise;
    impl crate::Controller<2, 2> for Cruise {
        fn eval(&mut self, _: [i32; 2]) -> [i32; 2] {
            [300, 300]
        }
    }
    let line = PathSpec::Circle {
        center: (0.0, 1500.0),
        radius: 1500.0,
    };
    let mut lp = ControlLoop::new(
        PathFollower::new(Cruise, line, P3DX),
        StepClock::Period(100),
    );
    let mut st = Station::new(key());
    let mut out = [0u8; 16];
    let pose = Pose::default();
    st.apply(&mut lp);
    assert_eq!(
        lp.step_pose(pose, 100, &mut out).unwrap().wheels,
        [0, 0],
        "starts held"
    );
    st.feed(&frame(&key(), &Command::Start, 1), 0);
    st.feed(
        &frame(&key(), &Command::SetParam(Param::SpeedScale(500)), 2),
        0,
    );
    st.apply(&mut lp);
    assert_eq!(
        lp.step_pose(pose, 100, &mut out).unwrap().wheels,
        [150, 150]
    );
    st.feed(&frame(&other_key(), &Command::Stop, 3), 0);
    st.apply(&mut lp);
    assert_eq!(lp.step_pose(pose, 100, &mut out).unwrap().wheels, [0, 0]);
    st.feed(&frame(&other_key(), &Command::Start, 4), 0);
    st.apply(&mut lp);
    assert_eq!(
        lp.step_pose(pose, 100, &mut out).unwrap().wheels,
        [0, 0],
        "forged START"
    );
}

/// The firmware's main loop: a path uploaded while the loop runs replaces
/// the one in use, the station fed all along (this compiles: the loop
/// lets go of the old path's buffer before it is overwritten).
#[test]
fn set_start_places_the_robot_on_the_path_once_and_only_with_the_key() {
    struct Cruise;
    impl crate::Controller<2, 2> for Cruise {
        fn eval(&mut self, _: [i32; 2]) -> [i32; 2] {
            [300, 300]
        }
    }
    // The circle of radius 1500 about the origin; odometry reads (0, 0)
    // facing +x, and the operator says the robot is at (1600, 0) facing
    // +y: 100 mm outside, travelling counter-clockwise.
    let circle = PathSpec::Circle {
        center: (0.0, 0.0),
        radius: 1500.0,
    };
    let mut lp = ControlLoop::new(
        PathFollower::new(Cruise, circle, P3DX),
        StepClock::Period(100),
    );
    let mut out = [0u8; 16];
    let odo = Pose::from_p2os(0.0, 0.0, 0.0);
    let here = message::StartPose {
        x_mm: 1600,
        y_mm: 0,
        heading_centideg: 9000,
    };
    let mut st = Station::new(key());
    // Without the key: refused (NACK, bad MAC), nothing placed.
    let forged = events(
        &mut st,
        &frame(&other_key(), &Command::SetStart(here), 1),
        0,
    );
    assert!(
        matches!(forged[..], [Event::Dropped(Dropped::BadMac { .. })]),
        "{forged:?}"
    );
    st.apply(&mut lp);
    let s = lp.step_pose(odo, 100, &mut out).unwrap();
    assert!(
        (s.error.e_mm + 1500.0).abs() < 1e-3,
        "unplaced: at the centre"
    );
    // With it: placed at the next apply, once.
    let ev = events(&mut st, &frame(&key(), &Command::SetStart(here), 2), 0);
    assert_eq!(ev, [Event::Placed]);
    st.apply(&mut lp);
    assert_eq!(st.take_start(), None, "applied once");
    let s = lp.step_pose(odo, 100, &mut out).unwrap();
    assert!((s.error.e_mm - 100.0).abs() < 1e-2, "{}", s.error.e_mm);
    assert!((s.pose.theta() - core::f32::consts::FRAC_PI_2).abs() < 1e-5);
    // A heading beyond a full turn, or a coordinate beyond the limit, is a
    // bad payload: NACK, nothing placed.
    for bad in [
        message::StartPose {
            heading_centideg: 36_001,
            ..here
        },
        message::StartPose {
            x_mm: MAX_COORD_MM as i32 + 1,
            ..here
        },
    ] {
        let seq = st.last_seq() + 1;
        let ev = events(&mut st, &frame(&key(), &Command::SetStart(bad), seq), 0);
        assert!(
            matches!(ev[..], [Event::Dropped(Dropped::BadPayload { .. })]),
            "{ev:?}"
        );
        assert_eq!(st.take_start(), None);
    }
}

#[test]
fn the_firmware_pattern_swaps_uploaded_paths() {
    struct Cruise;
    impl crate::Controller<2, 2> for Cruise {
        fn eval(&mut self, _: [i32; 2]) -> [i32; 2] {
            [200, 200]
        }
    }
    let built_in: PathSpec<&[Point]> = PathSpec::Circle {
        center: (0.0, 1500.0),
        radius: 1500.0,
    };
    let mut st = Station::new(key());
    let mut lp = ControlLoop::new(
        PathFollower::new(Cruise, built_in, P3DX),
        StepClock::Period(100),
    );
    let mut uploaded: FixedPath;
    let mut c = Console::new(key(), 1);
    let mut buf = [0u8; MAX_FRAME];
    let mut out = [0u8; 16];
    for i in 0..4 {
        let x = 1000.0 * (i + 1) as f32;
        let pts = [(0.0, 0.0), (x, 0.0)];
        let (n, _) = c
            .encode(
                &Command::SetPath(PathSpec::Polyline {
                    points: &pts[..],
                    closed: false,
                }),
                &mut buf,
            )
            .unwrap();
        st.feed(&buf[..n], i * 100);
        if let Some(p) = st.take_path() {
            let detached = lp.with_path(built_in);
            uploaded = p;
            lp = detached.with_path(uploaded.as_slice());
        }
        st.apply(&mut lp);
        lp.step_pose(Pose::default(), 100, &mut out).unwrap();
        assert_eq!(lp.follower().path().spec().points()[1], (x, 0.0));
    }
}

#[test]
fn the_station_fits_an_8_bit_mcu() {
    let station = core::mem::size_of::<Station>();
    let console = core::mem::size_of::<Console>();
    std::println!(
        "Station {station} B (decoder {} B, path {} B), Console {console} B, max frame {MAX_FRAME} B",
        core::mem::size_of::<Decoder>(),
        core::mem::size_of::<Option<FixedPath>>()
    );
    assert!(station <= 512, "{station} bytes");
}

fn arb_command() -> impl Strategy<Value = (u8, Vec<(f32, f32)>, bool, u16)> {
    (
        0u8..9,
        prop::collection::vec((-1.0e6f32..1.0e6, -1.0e6f32..1.0e6), 2..=MAX_POINTS),
        any::<bool>(),
        0u16..=1000,
    )
}

proptest! {
    #[test]
    fn any_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..600),
                             chunks in prop::collection::vec(1usize..40, 1..20),
                             gap in 0u32..400) {
        let mut st = Station::new(key());
        let mut c = Console::new(key(), 1);
        let (mut rest, mut t, mut i) = (&bytes[..], 0u32, 0);
        let mut out = [0u8; REPORT_BUFFER];
        while !rest.is_empty() {
            let n = chunks[i % chunks.len()].min(rest.len());
            let (now, later) = rest.split_at(n);
            st.feed(now, t);
            let mut r = now;
            while c.decode(&mut r, t).is_some() {}
            while st.transmit(t, &Telemetry::default(), &mut out).unwrap().is_some() {}
            rest = later;
            t = t.wrapping_add(gap);
            i += 1;
        }
        while st.poll(t.wrapping_add(1000)).is_some() {}
        // Random bytes almost never carry a valid MAC: nothing but STOP acted on.
        prop_assert_eq!(st.counters().good, 0);
        prop_assert!(st.stopped());
    }

    #[test]
    fn encode_then_decode_round_trips((shape, pts, closed, v) in arb_command(), seq in 1u32..u32::MAX) {
        let rounded: Vec<(f32, f32)> = pts.iter().map(|p| (p.0.round(), p.1.round())).collect();
        let (a, b) = (rounded[0], rounded[1]);
        let r = (v as f32).max(1.0);
        let cmd = match shape {
            0 => Command::Stop,
            1 => Command::Start,
            2 => Command::Ping,
            3 => Command::SetParam(Param::SpeedScale(v)),
            4 => Command::SetParam(Param::TelemetryPeriod(v.clamp(100, 500))),
            5 => Command::SetPath(PathSpec::Circle { center: a, radius: r }),
            6 => Command::SetPath(PathSpec::Ellipse {
                focus1: (0.0, 0.0),
                focus2: (v as f32, 0.0),
                k: v as f32 + r,
            }),
            7 => Command::SetPath(PathSpec::Arcs { points: &rounded[..], closed }),
            _ => Command::SetStart(message::StartPose {
                x_mm: a.0 as i32,
                y_mm: a.1 as i32,
                heading_centideg: i32::from(v) * 36 - 18_000,
            }),
        };
        let f = frame(&key(), &cmd, seq);
        let parsed = Frame::parse(&f).unwrap();
        prop_assert_eq!((parsed.kind, parsed.seq), (cmd.kind(), seq));
        prop_assert!(parsed.authentic(&key()));
        let mut st = Station::new(key());
        let ev = events(&mut st, &f, 0);
        let want = match cmd {
            Command::Stop => Event::Stop { authenticated: true },
            Command::Start => Event::Start,
            Command::Ping => Event::Ping,
            Command::SetParam(p) => Event::Param(p),
            Command::SetPath(_) => Event::Path,
            Command::SetStart(_) => Event::Placed,
        };
        prop_assert_eq!(&ev[..], &[want][..]);
        if let Command::SetPath(p) = cmd {
            prop_assert_eq!(st.path().unwrap().as_slice(), p);
        }
        if let Command::SetStart(p) = cmd {
            prop_assert_eq!(st.take_start(), Some(p));
        }
        let _ = b;
        // Telemetry round-trips too.
        let t = Telemetry { time_ms: seq, x_mm: a.0 as i32, y_mm: a.1 as i32, state: shape, ..Telemetry::default() };
        prop_assert_eq!(Telemetry::from_bytes(&t.to_bytes()), Some(t));
    }
}

//! Property tests: round trips of every command and of SIPs, and the
//! decoder against random, split and corrupted streams.

use proptest::prelude::*;

use crate::p2os::*;

fn small() -> impl Strategy<Value = i16> {
    any::<i16>()
}

/// Numbers that are not one of the named commands.
fn other_number() -> impl Strategy<Value = u8> {
    any::<u8>().prop_filter("named", |n| {
        !matches!(
            n,
            0 | 1
                | 2
                | 4
                | 5
                | 6
                | 7
                | 8
                | 9
                | 10
                | 11
                | 12
                | 13
                | 18
                | 19
                | 21
                | 23
                | 28
                | 29
                | 32
                | 55
        )
    })
}

#[derive(Debug, Clone)]
enum Gen {
    Cmd(Command<'static>),
    OtherInt(u8, i32),
    OtherStr(u8, Vec<u8>),
}

fn command() -> impl Strategy<Value = Gen> {
    let fixed = prop_oneof![
        Just(Command::Pulse),
        Just(Command::Sync1),
        Just(Command::Sync2),
        Just(Command::Open),
        Just(Command::Close),
        any::<bool>().prop_map(Command::Enable),
        small().prop_map(Command::SetA),
        small().prop_map(Command::SetV),
        Just(Command::SetO),
        small().prop_map(Command::Move),
        small().prop_map(Command::Rotate),
        small().prop_map(Command::SetRV),
        small().prop_map(Command::Vel),
        small().prop_map(Command::Head),
        small().prop_map(Command::DHead),
        Just(Command::Config),
        small().prop_map(Command::Encoder),
        small().prop_map(Command::RVel),
        small().prop_map(Command::SetRA),
        any::<bool>().prop_map(Command::Sonar),
        Just(Command::Stop),
        (any::<i8>(), any::<i8>()).prop_map(|(left, right)| Command::Vel2(Vel2 { left, right })),
        Just(Command::EStop),
    ];
    prop_oneof![
        4 => fixed.prop_map(Gen::Cmd),
        1 => (other_number(), -0xFFFF..=0xFFFFi32).prop_map(|(n, v)| Gen::OtherInt(n, v)),
        1 => (other_number(), proptest::collection::vec(any::<u8>(), 0..=180))
            .prop_map(|(n, s)| Gen::OtherStr(n, s)),
    ]
}

fn tail() -> impl Strategy<Value = SipTail> {
    (
        any::<[u8; 5]>(),
        any::<u16>(),
        any::<u8>(),
        any::<i16>(),
        any::<u16>(),
        any::<i16>(),
        any::<i8>(),
        any::<u8>(),
        any::<u32>(),
        any::<u32>(),
        0..=sip::TAIL_FIELDS,
    )
        .prop_map(|(b, bx, cs, rv, ff, lv, t, soc, tm, fl, cut)| {
            SipTail {
                grip_state: Some(b[0]),
                anport: Some(b[1]),
                analog: Some(b[2]),
                digin: Some(b[3]),
                digout: Some(b[4]),
                battery_x10: Some(bx),
                charge_state: Some(cs),
                rot_vel: Some(rv),
                fault_flags: Some(ff),
                lat_vel: Some(lv),
                temperature: Some(t),
                state_of_charge: Some(soc),
                time_us: Some(tm),
                extra_flags: Some(fl),
            }
            .cut(cut)
        })
}

#[derive(Debug, Clone)]
struct SipGen {
    moving: bool,
    fixed: ([u16; 2], [i16; 4], u8, u16, u16, u8),
    sonar: Vec<SonarReading>,
    tail: SipTail,
    extra: Vec<u8>,
}

fn sip_gen() -> impl Strategy<Value = SipGen> {
    (
        any::<bool>(),
        any::<([u16; 2], [i16; 4], u8, u16, u16, u8)>(),
        proptest::collection::vec(
            (any::<u8>(), any::<u16>()).prop_map(|(number, range)| SonarReading { number, range }),
            0..=32,
        ),
        tail(),
        proptest::collection::vec(any::<u8>(), 0..4),
    )
        .prop_map(|(moving, fixed, sonar, tail, extra)| SipGen {
            moving,
            fixed,
            sonar,
            tail,
            extra,
        })
}

/// Frames a random packet whose type and payload are arbitrary.
fn frame() -> impl Strategy<Value = Vec<u8>> {
    (any::<u8>(), proptest::collection::vec(any::<u8>(), 0..60)).prop_map(|(kind, payload)| {
        let mut buf = [0u8; MAX_PACKET_LEN];
        let n = Packet::new(kind, &payload).write(&mut buf).unwrap();
        buf[..n].to_vec()
    })
}

fn reframe(p: Packet<'_>) -> Vec<u8> {
    let mut buf = [0u8; MAX_PACKET_LEN];
    let n = p.write(&mut buf).unwrap();
    buf[..n].to_vec()
}

/// Runs the decoder over `chunks` (all at time 0), then lets the byte
/// timeout pass so a packet still waiting for bytes is dropped; returns
/// each yielded packet re-framed.
fn run(dec: &mut Decoder, chunks: &[&[u8]]) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    for chunk in chunks {
        let mut rest = *chunk;
        while let Some(r) = dec.decode(&mut rest, 0) {
            out.extend(r.ok().map(reframe));
        }
    }
    while let Some(r) = dec.poll(DEFAULT_TIMEOUT_MS + 1) {
        out.extend(r.ok().map(reframe));
    }
    assert!(!dec.is_mid_packet());
    out
}

/// Whether `frame` occurs in `stream` as a contiguous run of bytes.
fn occurs(stream: &[u8], frame: &[u8]) -> bool {
    stream.windows(frame.len()).any(|w| w == frame)
}

fn split_at_points(stream: &[u8], mut cuts: Vec<usize>) -> Vec<&[u8]> {
    cuts.iter_mut().for_each(|c| *c %= stream.len() + 1);
    cuts.sort_unstable();
    let mut parts = Vec::new();
    let mut last = 0;
    for c in cuts {
        parts.push(&stream[last..c]);
        last = c;
    }
    parts.push(&stream[last..]);
    parts
}

proptest! {
    #[test]
    fn every_command_round_trips(g in command()) {
        let owned;
        let cmd = match &g {
            Gen::Cmd(c) => *c,
            Gen::OtherInt(n, v) => Command::Other { number: *n, arg: Arg::Int(*v) },
            Gen::OtherStr(n, s) => {
                owned = s.clone();
                Command::Other { number: *n, arg: Arg::Str(&owned) }
            }
        };
        let mut buf = [0u8; MAX_PACKET_LEN];
        let n = cmd.encode(&mut buf).unwrap();
        let packet = Packet::parse(&buf[..n]).unwrap();
        prop_assert_eq!(Command::decode(packet).unwrap(), cmd);
        // Through the stream decoder too.
        let mut dec = Decoder::new();
        let got = dec.decode(&mut &buf[..n], 0).unwrap().unwrap();
        prop_assert_eq!(got, packet);
    }

    #[test]
    fn vel2_counts_round_and_saturate(l in -4000i32..4000, r in -4000i32..4000) {
        let v = Vel2::from_mm_s(l, r, 20);
        let expect = |x: i32| (f64::from(x) / 20.0).round().clamp(-128.0, 127.0) as i8;
        prop_assert_eq!((v.left, v.right), (expect(l), expect(r)));
        let mut buf = [0u8; 9];
        Command::Vel2(v).encode(&mut buf).unwrap();
        // The sign byte follows the left wheel's sign.
        prop_assert_eq!(buf[4] == 0x1B, v.left < 0);
        let back = Command::decode(Packet::parse(&buf).unwrap()).unwrap();
        prop_assert_eq!(back, Command::Vel2(v));
    }

    #[test]
    fn sips_round_trip_with_any_tail_cut(g in sip_gen()) {
        let mut raw = [0u8; 96];
        let sonar = Sonar::write(&g.sonar, &mut raw).unwrap();
        let ([x, y], [th, lv, rv, control], battery, stall_bumpers, flags, compass) = g.fixed;
        let sip = Sip {
            moving: g.moving, x, y, th, left_vel: lv, right_vel: rv, battery,
            stall_bumpers, control, flags, compass, sonar, tail: g.tail,
            extra: if g.tail.present() == sip::TAIL_FIELDS { &g.extra } else { &[] },
        };
        let mut buf = [0u8; MAX_PACKET_LEN];
        let n = sip.encode(&mut buf).unwrap();
        let packet = Packet::parse(&buf[..n]).unwrap();
        let back = Sip::decode(packet).unwrap();
        prop_assert_eq!(back, sip);
        prop_assert_eq!(back.sonar.iter().collect::<Vec<_>>(), g.sonar);
    }

    #[test]
    fn config_replies_of_any_bytes_decode_and_re_encode(
        body in proptest::collection::vec(any::<u8>(), 0..180),
    ) {
        // Any payload: either refused (a string without its NUL) or
        // decoded, and then written back byte for byte.
        if let Ok(r) = ConfigReply::decode(Packet::new(0x20, &body)) {
            let mut buf = [0u8; 256];
            let n = r.encode(&mut buf).unwrap();
            prop_assert_eq!(Packet::parse(&buf[..n]).unwrap().payload(), &body[..]);
        }
        // Behind three valid strings it is always decoded.
        let mut framed = b"Pioneer\0p3dx\0SN\0".to_vec();
        framed.extend_from_slice(&body);
        prop_assert!(ConfigReply::decode(Packet::new(0x20, &framed)).is_ok());
    }

    #[test]
    fn random_bytes_never_panic_nor_invent_packets(
        bytes in proptest::collection::vec(any::<u8>(), 0..600),
        cuts in proptest::collection::vec(any::<usize>(), 0..8),
    ) {
        let mut dec = Decoder::new();
        let parts = split_at_points(&bytes, cuts);
        for p in run(&mut dec, &parts) {
            prop_assert!(occurs(&bytes, &p));
            prop_assert!(Packet::parse(&p).is_ok());
        }
        let s = dec.stats();
        prop_assert!(s.skipped_bytes as usize <= bytes.len());
    }

    #[test]
    fn valid_packets_split_anywhere_come_out_exactly(
        frames in proptest::collection::vec(frame(), 1..10),
        garbage in proptest::collection::vec(
            proptest::collection::vec(any::<u8>().prop_filter("no FA", |b| *b != 0xFA), 0..8),
            10,
        ),
        cuts in proptest::collection::vec(any::<usize>(), 0..12),
    ) {
        let mut stream = Vec::new();
        for (f, g) in frames.iter().zip(&garbage) {
            stream.extend_from_slice(g);
            stream.extend_from_slice(f);
        }
        let parts = split_at_points(&stream, cuts);
        let mut dec = Decoder::new();
        prop_assert_eq!(run(&mut dec, &parts), frames.clone());
        prop_assert_eq!(dec.stats().packets as usize, frames.len());
        // Byte at a time gives the same.
        let mut dec = Decoder::new();
        let singles: Vec<&[u8]> = stream.chunks(1).collect();
        prop_assert_eq!(run(&mut dec, &singles), frames);
    }

    #[test]
    fn one_flipped_bit_loses_at_most_that_packet(
        frames in proptest::collection::vec(frame(), 3..8),
        which in any::<prop::sample::Index>(),
        bit in any::<prop::sample::Index>(),
        cuts in proptest::collection::vec(any::<usize>(), 0..6),
    ) {
        let k = which.index(frames.len());
        let start: usize = frames[..k].iter().map(Vec::len).sum();
        let mut stream = frames.concat();
        let b = bit.index(frames[k].len() * 8);
        stream[start + b / 8] ^= 1 << (b % 8);
        let parts = split_at_points(&stream, cuts);
        let mut dec = Decoder::new();
        let got = run(&mut dec, &parts);
        // Everything before is intact, in order.
        prop_assert!(got.len() >= frames.len() - 1);
        prop_assert_eq!(&got[..k], &frames[..k]);
        // The decoder recovers: every later packet comes out, in order.
        let after = &frames[k + 1..];
        prop_assert_eq!(&got[got.len() - after.len()..], after);
        // What is in between (at most one packet cut short by a flipped
        // count byte) really is a valid frame in the stream.
        let middle = &got[k..got.len() - after.len()];
        prop_assert!(middle.len() <= 1);
        for p in middle {
            prop_assert!(occurs(&stream, p));
        }
    }
}

//! The virtual robot against the client's own state machine, in memory and
//! over loopback TCP.

use std::time::Duration;
use std::vec::Vec;

use super::*;
use fuzzy_runtime::host::{Driver, connect_tcp};
use fuzzy_runtime::p2os::{
    Command, ConfigReply, Decoder, Link, LinkConfig, LinkEvent, LinkState, Odometry, P3DX, Packet,
    RobotProfile, Sip, Vel2,
};

/// A client (decoder + link) wired to a robot in memory, stepping 10 ms.
struct Bench {
    robot: VirtualRobot,
    link: Link,
    decoder: Decoder,
    now: u32,
    events: Vec<LinkEvent>,
    sips: u32,
    last_sip_x_mm: f32,
    odometry: Odometry,
    /// Sent on every SIP once open.
    drive: Option<Vel2>,
}

impl Bench {
    fn new(robot: VirtualRobot) -> Self {
        Self {
            robot,
            link: Link::new(LinkConfig::default()),
            decoder: Decoder::new(),
            now: 0,
            events: Vec::new(),
            sips: 0,
            last_sip_x_mm: 0.0,
            odometry: Odometry::new(P3DX),
            drive: None,
        }
    }

    fn start(&mut self) {
        let mut out = [0u8; 32];
        let o = self.link.start(self.now, &mut out).unwrap();
        self.robot.feed(&out[..o.len]);
    }

    fn run_for(&mut self, ms: u32) {
        let end = self.now + ms;
        let mut out = [0u8; 32];
        while self.now < end {
            self.now += 10;
            let bytes = self.robot.tick(self.now);
            let mut rest = &bytes[..];
            while let Some(r) = self.decoder.decode(&mut rest, self.now) {
                let Ok(p) = r else { continue };
                let o = self.link.on_packet(&p, self.now, &mut out).unwrap();
                self.robot.feed(&out[..o.len]);
                self.events.extend(o.event);
                if let Ok(sip) = Sip::decode(p) {
                    self.sips += 1;
                    self.last_sip_x_mm = self.odometry.update(&sip).x_mm;
                    if let (Some(v), true) = (self.drive, self.link.is_open()) {
                        let n = self
                            .link
                            .command(&Command::Vel2(v), self.now, &mut out)
                            .unwrap();
                        self.robot.feed(&out[..n]);
                    }
                }
            }
            let o = self.link.poll(self.now, &mut out).unwrap();
            self.robot.feed(&out[..o.len]);
            self.events.extend(o.event);
        }
    }
}

#[test]
fn handshake_sips_and_vel2_move_the_robot() {
    let mut b = Bench::new(VirtualRobot::new(SimConfig::default()));
    let start = b.robot.world_pose();
    b.start();
    b.run_for(500);
    assert_eq!(b.link.state(), LinkState::Open);
    assert_eq!(b.robot.state(), RobotLinkState::Open);
    assert!(b.robot.motors_enabled(), "ENABLE 1 arrived");
    assert!(b.events.contains(&LinkEvent::Synced) && b.events.contains(&LinkEvent::Opened));
    let sips_before = b.sips;
    assert!(sips_before >= 3);
    // Drive straight at 300 mm/s (15 counts) for 4 s.
    b.drive = Some(Vel2::from_mm_s(300, 300, 20));
    b.run_for(4000);
    // About 40 SIPs in 4 s.
    assert!(
        (38..=42).contains(&(b.sips - sips_before)),
        "{}",
        b.sips - sips_before
    );
    // Accelerating at 300 mm/s² takes 1 s (150 mm), then 3 s at 300 mm/s
    // (900 mm): about 1050 mm along +x (θ = 0 at the start).
    let odo = b.robot.odometry();
    assert!((odo.x - 1050.0).abs() < 40.0, "{odo:?}");
    assert!(odo.y.abs() < 1.0);
    let world = b.robot.world_pose();
    assert!((world.x - start.x - odo.x).abs() < 1.0 && (world.y - start.y).abs() < 1.0);
    // The SIPs carried that position (to a DistConvFactor unit, 0.485 mm,
    // and one SIP period of motion).
    assert!(
        (b.last_sip_x_mm - odo.x).abs() < 35.0,
        "{} vs {}",
        b.last_sip_x_mm,
        odo.x
    );
    assert!(b.robot.wheels().left > 299.0);
    assert_eq!(b.decoder.stats().bad_checksum, 0);
    // Leaving stops everything.
    let mut out = [0u8; 32];
    let o = b.link.leave(b.now, &mut out).unwrap();
    b.robot.feed(&out[..o.len]);
    assert_eq!(b.robot.state(), RobotLinkState::Closed);
    assert!(!b.robot.motors_enabled());
}

#[test]
fn the_record_holds_the_true_state_at_every_sip_and_the_counters_count() {
    let mut b = Bench::new(VirtualRobot::new(SimConfig::default()));
    b.robot.record_sips(true);
    b.start();
    b.run_for(500);
    let before = b.sips;
    b.drive = Some(Vel2::from_mm_s(200, 300, 20));
    b.run_for(2000);
    let record = b.robot.take_record();
    assert_eq!(record.len() as u32, b.robot.sips_sent());
    assert_eq!(b.robot.sips_sent(), b.sips);
    // One VEL2 for every SIP since driving began.
    assert_eq!(b.robot.vel2_heard(), b.sips - before);
    assert_eq!(b.robot.decoder_stats().bad_checksum, 0);
    // On the 100 ms grid (the first SIP leaves at the first tick after
    // OPEN, the grid's origin), the last one where the robot is now (to a
    // SIP period of motion).
    let gaps: Vec<u32> = record.windows(2).map(|w| w[1].t_ms - w[0].t_ms).collect();
    assert!(gaps[1..].iter().all(|&g| g == 100), "{gaps:?}");
    let last = record.last().unwrap();
    let now = b.robot.world_pose();
    assert!((last.world.x - now.x).abs() < 40.0 && (last.world.y - now.y).abs() < 40.0);
    assert_eq!(
        last.setpoint,
        crate::motion::Setpoint::Wheels(fuzzy_runtime::kinematics::Wheels::new(200.0, 300.0))
    );
    // Taken: the record starts over; stopped: nothing more is kept.
    assert!(b.robot.take_record().is_empty());
    b.robot.record_sips(false);
    b.run_for(300);
    assert!(b.robot.take_record().is_empty());
}

#[test]
fn a_second_client_finds_the_robot_open_closes_it_and_connects() {
    let mut b = Bench::new(VirtualRobot::new(SimConfig::default()));
    b.start();
    b.run_for(500);
    assert!(b.link.is_open());
    // A new client, the robot still open and sending SIPs.
    b.link = Link::new(LinkConfig::default());
    b.decoder = Decoder::new();
    b.events.clear();
    b.start();
    b.run_for(2000);
    assert!(b.events.contains(&LinkEvent::AlreadyOpen), "{:?}", b.events);
    assert_eq!(b.link.state(), LinkState::Open, "{:?}", b.events);
    assert_eq!(b.robot.state(), RobotLinkState::Open);
}

/// Feeds one command's bytes to the robot.
fn send(robot: &mut VirtualRobot, cmd: Command<'_>) {
    let mut buf = [0u8; 16];
    let n = cmd.encode(&mut buf).unwrap();
    robot.feed(&buf[..n]);
}

fn opened(config: SimConfig) -> VirtualRobot {
    let mut r = VirtualRobot::new(config);
    r.tick(0);
    for c in [
        Command::SYNC0,
        Command::Sync1,
        Command::Sync2,
        Command::Open,
        Command::Enable(true),
    ] {
        send(&mut r, c);
    }
    assert_eq!(r.state(), RobotLinkState::Open);
    r
}

/// Ticks every 10 ms up to `end`, sending PULSE every 400 ms if `pulse`.
fn run(r: &mut VirtualRobot, from: u32, end: u32, pulse: bool) {
    let mut t = from;
    let mut last_pulse = from;
    while t < end {
        t += 10;
        r.tick(t);
        if pulse && t - last_pulse >= 400 {
            send(r, Command::Pulse);
            last_pulse = t;
        }
    }
}

#[test]
fn silence_stops_the_wheels_after_two_seconds() {
    let mut r = opened(SimConfig::default());
    send(&mut r, vel2(400, 400, 20));
    run(&mut r, 0, 1900, false);
    assert!(r.wheels().left > 390.0, "still driving at 1.9 s");
    run(&mut r, 1900, 2100, false);
    assert!(r.wheels().left < 400.0, "slowing after 2 s of silence");
    run(&mut r, 2100, 4000, false);
    assert_eq!(r.wheels(), fuzzy_runtime::kinematics::Wheels::default());
    // With pulses it keeps going.
    let mut r = opened(SimConfig::default());
    send(&mut r, vel2(400, 400, 20));
    run(&mut r, 0, 4000, true);
    assert!(r.wheels().left > 390.0);
}

#[test]
fn vel_rvel_stop_estop_seto_and_enable() {
    let b = P3DX.wheel_base_mm;
    let mut r = opened(SimConfig::default());
    // VEL 200 with RVEL 20 °/s: wheels 200 ∓ 20·π/180·b/2 = 200 ∓ 62.3.
    send(&mut r, Command::Vel(200));
    send(&mut r, Command::RVel(20));
    run(&mut r, 0, 3000, true);
    let half = 20f32.to_radians() * b / 2.0;
    assert!(
        (r.wheels().left - (200.0 - half)).abs() < 0.5,
        "{:?}",
        r.wheels()
    );
    assert!((r.wheels().right - (200.0 + half)).abs() < 0.5);
    // STOP decelerates (300 mm/s²); after 0.1 s it is still moving.
    send(&mut r, Command::Stop);
    run(&mut r, 3000, 3100, true);
    assert!(r.wheels().right > 100.0);
    run(&mut r, 3100, 5000, true);
    assert_eq!(r.wheels().right, 0.0);
    // ESTOP stops at once.
    send(&mut r, vel2(500, 500, 20));
    run(&mut r, 5000, 8000, true);
    send(&mut r, Command::EStop);
    assert_eq!(r.wheels().left, 0.0);
    // SETO: odometry back to the origin, the world pose unchanged.
    let world = r.world_pose();
    assert!(r.odometry().x.abs() > 100.0);
    send(&mut r, Command::SetO);
    assert_eq!(r.odometry().point(), (0.0, 0.0));
    assert_eq!(r.world_pose(), world);
    // With the motors off, motion commands are ignored.
    send(&mut r, Command::Enable(false));
    send(&mut r, vel2(500, 500, 20));
    run(&mut r, 8000, 9000, true);
    assert_eq!(r.wheels().left, 0.0);
    // CLOSE closes.
    send(&mut r, Command::Close);
    assert_eq!(r.state(), RobotLinkState::Closed);
}

#[test]
fn sips_report_sonar_battery_and_velocities() {
    let config = SimConfig {
        room: Room {
            width_mm: 4000.0,
            height_mm: 3000.0,
        },
        start: fuzzy_runtime::kinematics::Pose::from_p2os(1000.0, 1500.0, 0.0),
        ..SimConfig::default()
    };
    let mut r = opened(config);
    let bytes = r.tick(10);
    let mut dec = Decoder::new();
    let mut rest = &bytes[..];
    let mut found = false;
    while let Some(p) = dec.decode(&mut rest, 10) {
        let Ok(sip) = Sip::decode(p.unwrap()) else {
            continue;
        };
        found = true;
        assert_eq!(sip.battery, 130);
        assert!(sip.motors_enabled());
        assert_eq!(sip.sonar.len(), 16);
        // Sonar 0 looks left, 1500 − 200 = 1300 mm to the wall.
        assert_eq!(sip.sonar.get(0).unwrap().range, 1300);
        // BATTERYX10 in decivolts too: 130, not 1300 (130.0 V).
        assert_eq!(sip.tail.battery_x10, Some(130));
        assert_eq!((sip.left_vel, sip.right_vel), (0, 0));
        assert!(!sip.moving);
    }
    assert!(found);
}

#[test]
fn noise_and_slip_are_seeded_and_invisible_to_odometry() {
    let noisy = |seed| SimConfig {
        noise: Noise {
            seed,
            wheel_sigma_mm_s: 20.0,
            slip: 0.1,
        },
        ..SimConfig::default()
    };
    let drive = |config: SimConfig| {
        let mut r = opened(config);
        send(&mut r, vel2(300, 200, 20));
        run(&mut r, 0, 5000, true);
        (r.world_pose(), r.odometry())
    };
    let (w1, o1) = drive(noisy(5));
    let (w2, o2) = drive(noisy(5));
    let (w3, o3) = drive(noisy(6));
    assert_eq!(w1, w2, "same seed, same run");
    assert_ne!(w1, w3, "another seed, another run");
    assert_eq!(o1, o3, "odometry sees only the encoders");
    assert_eq!(o1, o2);
    // 10 % slip: the true path is shorter than odometry says.
    let start = SimConfig::default().start;
    let true_len = ((w1.x - start.x).powi(2) + (w1.y - start.y).powi(2)).sqrt();
    let odo_len = (o1.x.powi(2) + o1.y.powi(2)).sqrt();
    assert!(true_len < odo_len * 0.97, "{true_len} vs {odo_len}");
}

#[test]
fn corrupted_and_dropped_bytes_are_survived() {
    let config = SimConfig {
        faults: Faults {
            drop_byte: 0.002,
            corrupt_byte: 0.002,
            corrupt_burst: 0.0,
            delay_ms: 30,
        },
        ..SimConfig::default()
    };
    let mut b = Bench::new(VirtualRobot::new(config));
    b.start();
    b.run_for(3000);
    assert!(b.link.is_open(), "{:?}", b.events);
    b.drive = Some(Vel2::from_mm_s(200, 200, 20));
    b.run_for(20_000);
    let s = b.decoder.stats();
    assert!(s.bad_checksum + s.bad_length + s.truncated > 0, "{s:?}");
    assert!(b.sips > 150, "{}", b.sips);
    assert!(b.robot.odometry().x > 2000.0);
}

#[test]
fn over_loopback_tcp() {
    let server = serve_tcp("127.0.0.1:0", SimConfig::default()).unwrap();
    let start = server.world_pose();
    {
        let stream = connect_tcp(server.local_addr()).unwrap();
        let mut d = Driver::new(stream, LinkConfig::default());
        d.connect(Duration::from_secs(5)).unwrap();
        let mut sips = 0;
        let t0 = d.now_ms();
        while d.now_ms().wrapping_sub(t0) < 1500 {
            let mut got = false;
            d.pump(|p| got |= Sip::decode(p).is_ok()).unwrap();
            if got {
                sips += 1;
                d.send(&vel2(400, 400, 20)).unwrap();
            }
        }
        assert!(sips >= 10, "{sips} SIPs in 1.5 s");
        d.close().unwrap();
    }
    let moved = server.world_pose();
    assert!(moved.x - start.x > 100.0, "{start:?} → {moved:?}");
    // The next client finds the server ready and the robot stopped.
    let stream = connect_tcp(server.local_addr()).unwrap();
    let mut d = Driver::new(stream, LinkConfig::default());
    d.connect(Duration::from_secs(5)).unwrap();
    let mut first = None;
    while first.is_none() {
        d.pump(|p| {
            if let Ok(s) = Sip::decode(p) {
                first.get_or_insert((s.left_vel, s.right_vel));
            }
        })
        .unwrap();
    }
    assert_eq!(first, Some((0, 0)));
    assert_eq!(server.clients(), 2);
    d.close().unwrap();
    server.shutdown();
}

#[test]
fn a_silent_client_does_not_block_the_next_and_is_dropped_when_idle() {
    use std::io::Read;
    use std::net::TcpStream;
    use std::time::Instant;
    // Before: a client that connected and said nothing held the server;
    // every later client connected and got no byte, for ever.
    let idle = Duration::from_secs(1);
    let options = ServeOptions {
        idle_timeout: idle,
        ..ServeOptions::default()
    };
    let server = serve_tcp_with("127.0.0.1:0", SimConfig::default(), options).unwrap();
    let connected = Instant::now();
    let mut silent = TcpStream::connect(server.local_addr()).unwrap();
    let deadline = Instant::now() + Duration::from_secs(5);
    while server.clients() == 0 {
        assert!(Instant::now() < deadline, "the first client was not taken");
        std::thread::sleep(Duration::from_millis(5));
    }
    // A second client: told at once, and closed.
    let asked = Instant::now();
    let mut second = TcpStream::connect(server.local_addr()).unwrap();
    second
        .set_read_timeout(Some(Duration::from_secs(3)))
        .unwrap();
    let mut answer = String::new();
    second
        .read_to_string(&mut answer)
        .expect("an answer and a closed connection, not a wait");
    let waited = asked.elapsed();
    assert_eq!(answer, BUSY_MESSAGE);
    assert!(waited < Duration::from_millis(500), "{waited:?}");
    assert_eq!(server.refused(), 1);
    // The silent one is dropped after the idle timeout, told why.
    silent
        .set_read_timeout(Some(Duration::from_secs(5)))
        .unwrap();
    let mut told = String::new();
    silent.read_to_string(&mut told).unwrap();
    let after = connected.elapsed();
    assert_eq!(told, idle_message(idle));
    assert!(
        told.contains("no packet from this client for 1 s"),
        "{told}"
    );
    assert!(after >= idle && after < idle * 3, "{after:?}");
    assert_eq!(server.dropped_idle(), 1);
    // And the next client is served: the handshake completes.
    let stream = connect_tcp(server.local_addr()).unwrap();
    let mut d = Driver::new(stream, LinkConfig::default());
    d.connect(Duration::from_secs(5)).unwrap();
    assert_eq!(server.clients(), 2);
    d.close().unwrap();
    server.shutdown();
}

#[test]
fn a_live_client_is_not_dropped_as_idle() {
    // The link's PULSE (every 500 ms when nothing else is sent) keeps a
    // client that only listens to SIPs connected past the idle timeout.
    let options = ServeOptions {
        idle_timeout: Duration::from_secs(1),
        ..ServeOptions::default()
    };
    let server = serve_tcp_with("127.0.0.1:0", SimConfig::default(), options).unwrap();
    let stream = connect_tcp(server.local_addr()).unwrap();
    let mut d = Driver::new(stream, LinkConfig::default());
    d.connect(Duration::from_secs(5)).unwrap();
    let t0 = d.now_ms();
    let mut sips = 0;
    while d.now_ms().wrapping_sub(t0) < 2500 {
        d.pump(|p| sips += u32::from(Sip::decode(p).is_ok()))
            .unwrap();
    }
    assert!(sips >= 20, "{sips} SIPs in 2.5 s");
    assert_eq!(server.dropped_idle(), 0);
    d.close().unwrap();
    server.shutdown();
}

/// The packets in `bytes`, as owned (kind, payload) pairs.
fn packets(bytes: &[u8]) -> Vec<(u8, Vec<u8>)> {
    let mut dec = Decoder::new();
    let mut rest = bytes;
    let mut out = Vec::new();
    while let Some(r) = dec.decode(&mut rest, 0) {
        if let Ok(p) = r {
            out.push((p.kind(), p.payload().to_vec()));
        }
    }
    out
}

/// The SIPs of one tick's bytes, decoded.
fn sips_in(bytes: &[u8]) -> Vec<(bool, Vec<u8>)> {
    packets(bytes)
        .into_iter()
        .filter(|(kind, _)| fuzzy_runtime::p2os::sip::is_sip(*kind))
        .map(|(kind, payload)| (kind == 0x33, payload))
        .collect()
}

#[test]
fn sip_battery_fields_are_decivolts() {
    // Before: BATTERYX10 carried battery_dv × 10, and a client reading it
    // (the Pioneer library does) saw 130.0 V for a 13.0 V battery.
    for (dv, volts) in [(130u8, 13.0f32), (122, 12.2), (255, 25.5)] {
        let mut r = opened(SimConfig {
            battery_dv: dv,
            ..SimConfig::default()
        });
        let bytes = r.tick(10);
        let sips = sips_in(&bytes);
        assert_eq!(sips.len(), 1);
        let (moving, payload) = &sips[0];
        let sip = Sip::decode_payload(*moving, payload).unwrap();
        assert_eq!(sip.battery, dv);
        assert_eq!(sip.tail.battery_x10, Some(u16::from(dv)));
        assert!((sip.battery_volts() - volts).abs() < 1e-4);
        let fine = sip.battery_x10_volts().unwrap();
        assert!((fine - volts).abs() < 1e-4, "{fine} V for {volts} V");
    }
}

/// Sends SYNC0, SYNC1, SYNC2 and OPEN (no ENABLE), then `before_config`,
/// then CONFIG; returns the payloads of the CONFIG replies the robot sent.
fn config_after_open(config: SimConfig, before_config: &[Command<'_>]) -> Vec<Vec<u8>> {
    let mut r = VirtualRobot::new(config);
    r.tick(0);
    for c in [
        Command::SYNC0,
        Command::Sync1,
        Command::Sync2,
        Command::Open,
    ] {
        send(&mut r, c);
        r.tick(0);
    }
    assert_eq!(r.state(), RobotLinkState::Open);
    for &c in before_config {
        send(&mut r, c);
    }
    send(&mut r, Command::Config);
    let bytes = r.tick(10);
    packets(&bytes)
        .into_iter()
        .filter(|(kind, _)| *kind == 0x20)
        .map(|(_, payload)| payload)
        .collect()
}

#[test]
fn config_is_answered_with_the_profile() {
    // Before: CONFIG went unanswered; the Pioneer library asks six times
    // over about a second, then falls back to its parameter file.
    let config = SimConfig::default();
    let replies = config_after_open(config.clone(), &[]);
    assert_eq!(replies.len(), 1, "one CONFIG reply");
    let r = ConfigReply::decode(Packet::new(0x20, &replies[0])).unwrap();
    assert_eq!(
        (r.robot_type, r.subtype, r.serial),
        ("Pioneer", "p3dx", "SIM")
    );
    let l = r.limits.expect("the whole block");
    let p = config.profile;
    assert_eq!(l.name, config.name);
    // The simulator's velocity limit (3000 mm/s, as the simulators).
    assert_eq!((l.trans_vel_top, l.trans_vel_max), (3000, 3000));
    // The profile's rotational velocity limit and accelerations.
    let deg_s = u16::try_from(p.max_rot_vel_deg_s).unwrap();
    assert_eq!((l.rot_vel_top, l.rot_vel_max), (deg_s, deg_s));
    let a = u16::try_from(p.max_accel_mm_s2).unwrap();
    let d = u16::try_from(p.max_decel_mm_s2).unwrap();
    assert_eq!(
        (l.trans_accel, l.trans_decel, l.trans_accel_top),
        (a, d, a.max(d))
    );
    // 2 · 300 / 357 rad/s² ≈ 96 °/s² when the wheels turn it on the spot.
    assert_eq!((l.rot_accel, l.rot_decel), (96, 96));
    assert_eq!(l.sip_cycle_ms, 100);
    assert_eq!(l.watchdog_ms, 2000);
    assert_eq!((l.front_sonar, l.rear_sonar), (1, 1));
    assert_eq!(r.tail.firmware_version, Some(FIRMWARE_VERSION));
    assert_eq!(r.tail.kinematics_delay, Some(0));
    assert!(r.rest.is_empty());
    // A client reading it back gets the limits it reports.
    let read = P3DX.with_config(&l);
    assert_eq!((read.max_vel_mm_s, read.max_rot_vel_deg_s), (3000, 500));
    assert_eq!((read.max_accel_mm_s2, read.max_decel_mm_s2), (300, 300));
}

#[test]
fn config_reports_another_profile_and_what_setv_seta_changed() {
    let profile = RobotProfile {
        max_rot_vel_deg_s: 250,
        max_accel_mm_s2: 400,
        max_decel_mm_s2: 600,
        ..P3DX
    };
    let config = SimConfig {
        profile,
        max_vel_mm_s: 1500.0,
        name: "robbie".into(),
        serial: "A12".into(),
        sip_period_ms: 50,
        watchdog_ms: 1000,
        ..SimConfig::default()
    };
    let replies = config_after_open(
        config,
        &[Command::SetV(1200), Command::SetA(500), Command::SetA(-700)],
    );
    let r = ConfigReply::decode(Packet::new(0x20, &replies[0])).unwrap();
    assert_eq!(r.serial, "A12");
    let l = r.limits.unwrap();
    assert_eq!(l.name, "robbie");
    // Tops as configured, current values as SETV and SETA left them.
    assert_eq!((l.trans_vel_top, l.trans_vel_max), (1500, 1200));
    assert_eq!((l.rot_vel_top, l.rot_vel_max), (250, 250));
    assert_eq!(l.trans_accel_top, 600);
    // SETA −700 is beyond the top, 600: capped there.
    assert_eq!((l.trans_accel, l.trans_decel), (500, 600));
    assert_eq!((l.sip_cycle_ms, l.watchdog_ms), (50, 1000));
}

#[test]
fn setv_seta_setrv_setra_beyond_the_tops_are_capped_at_them() {
    // The simulator's model, whose rotation has limits of its own.
    let config = SimConfig {
        max_vel_mm_s: 1500.0,
        motion: Motion::Simulator,
        ..SimConfig::default()
    };
    let replies = config_after_open(
        config,
        &[
            Command::SetV(9000),
            Command::SetA(5000),
            Command::SetA(-6000),
            Command::SetRV(-900),
            Command::SetRA(800),
            Command::SetRA(-700),
        ],
    );
    let l = ConfigReply::decode(Packet::new(0x20, &replies[0]))
        .unwrap()
        .limits
        .unwrap();
    assert_eq!((l.trans_vel_top, l.trans_vel_max), (1500, 1500));
    assert_eq!(
        (l.trans_accel, l.trans_decel),
        (l.trans_accel_top, l.trans_accel_top)
    );
    assert_eq!((l.rot_vel_top, l.rot_vel_max), (150, 150));
    assert_eq!((l.rot_accel, l.rot_decel), (100, 100));
    // And the robot keeps to them: VEL 9000 reaches the top and no more.
    let mut r = opened(SimConfig {
        max_vel_mm_s: 1500.0,
        ..SimConfig::default()
    });
    send(&mut r, Command::SetV(9000));
    send(&mut r, Command::Vel(9000));
    run(&mut r, 0, 10_000, true);
    assert_eq!(r.drive().vel_mm_s(), 1500.0);
}

#[test]
fn the_client_link_asking_for_config_opens_on_the_reply() {
    let mut b = Bench::new(VirtualRobot::new(SimConfig::default()));
    b.link = Link::new(LinkConfig {
        request_config: true,
        ..LinkConfig::default()
    });
    b.start();
    // Without a reply the link waits config_timeout_ms (1 s) in
    // Configuring; with one it is open well before.
    b.run_for(400);
    assert_eq!(b.link.state(), LinkState::Open, "{:?}", b.events);
    assert!(b.events.contains(&LinkEvent::Opened));
    assert!(b.robot.motors_enabled());
}

#[test]
fn config_over_loopback_tcp() {
    use std::io::{Read, Write};
    use std::net::TcpStream;
    use std::time::Instant;
    let server = serve_tcp("127.0.0.1:0", SimConfig::default()).unwrap();
    let mut s = TcpStream::connect(server.local_addr()).unwrap();
    s.set_read_timeout(Some(Duration::from_millis(100)))
        .unwrap();
    let mut dec = Decoder::new();
    let mut buf = [0u8; 512];
    let t0 = Instant::now();
    // Sends `cmd`, then reads until a packet of `kind` comes (or 5 s pass).
    let mut ask = |cmd: Command<'_>, kind: u8| -> Vec<u8> {
        let mut out = [0u8; 16];
        let n = cmd.encode(&mut out).unwrap();
        s.write_all(&out[..n]).unwrap();
        while t0.elapsed() < Duration::from_secs(5) {
            let n = match s.read(&mut buf) {
                Ok(n) => n,
                Err(_) => continue,
            };
            let mut rest = &buf[..n];
            while let Some(r) = dec.decode(&mut rest, 0) {
                if let Ok(p) = r
                    && p.kind() == kind
                {
                    return p.payload().to_vec();
                }
            }
        }
        panic!("no packet of type {kind:#04X} after {cmd:?}");
    };
    ask(Command::SYNC0, 0);
    ask(Command::Sync1, 1);
    ask(Command::Sync2, 2);
    ask(Command::Open, 0x32);
    let payload = ask(Command::Config, 0x20);
    let r = ConfigReply::decode(Packet::new(0x20, &payload)).unwrap();
    assert_eq!((r.robot_type, r.subtype), ("Pioneer", "p3dx"));
    let l = r.limits.unwrap();
    assert_eq!(l.name, SimConfig::default().name);
    assert_eq!(
        (l.trans_vel_max, l.rot_vel_max, l.sip_cycle_ms),
        (3000, 500, 100)
    );
    drop(s);
    server.shutdown();
}

/// Ticks an open robot at 0 and then at the times `ticks` gives, up to
/// `end_ms`; returns the times at which SIPs were sent.
fn sip_times(r: &mut VirtualRobot, mut ticks: impl FnMut(u32) -> u32, end_ms: u32) -> Vec<u32> {
    let mut t = 0;
    let mut times = Vec::new();
    loop {
        let n = sips_in(&r.tick(t)).len();
        assert!(n <= 1, "{n} SIPs at {t} ms: a burst");
        if n == 1 {
            times.push(t);
        }
        if t % 400 < 13 {
            send(r, Command::Pulse);
        }
        t = ticks(t);
        if t > end_ms {
            return times;
        }
    }
}

#[test]
fn sips_keep_the_grid_when_ticks_come_late() {
    // Ticks every 7 ms (simulated time, not a clock): each SIP goes out at
    // the first tick at or after k·100 ms. Before, each SIP was scheduled a
    // period after the late tick that sent it: 105, 105, 105… ms apart.
    let mut r = opened(SimConfig::default());
    let times = sip_times(&mut r, |t| t + 7, 10_000);
    assert_eq!(times.len(), 100, "{} SIPs in 10 s", times.len());
    for (k, &t) in times.iter().enumerate() {
        let due = k as u32 * 100;
        assert!((due..due + 7).contains(&t), "SIP {k} at {t} ms");
    }
    assert_eq!(r.sips_skipped(), 0);
}

#[test]
fn a_tick_late_by_more_than_a_period_sends_one_sip_and_skips_ahead() {
    let mut r = opened(SimConfig::default());
    // Ticks at 0, 10, 20 …, except a gap from 200 to 560 ms.
    let times = sip_times(&mut r, |t| if t == 200 { 560 } else { t + 10 }, 1000);
    // 0, 100, 200; one SIP at 560 for 300, 400 and 500; then 600 on.
    assert_eq!(times, [0, 100, 200, 560, 600, 700, 800, 900, 1000]);
    assert_eq!(r.sips_skipped(), 2);
}

#[test]
fn the_simulator_model_turns_vel2_into_whole_degrees_and_reports_its_limits() {
    use crate::motion::Motion;
    let config = SimConfig {
        motion: Motion::Simulator,
        ..SimConfig::default()
    };
    let mut r = opened(config.clone());
    // VEL2(200, 300) for 5 s from rest, facing +x: 16 °/s (not 16.04),
    // ramped at 100 °/s²: θ = 80° − 1.28° = 78.72° (+0.08° for the steps).
    send(&mut r, vel2(200, 300, 20));
    run(&mut r, 0, 5000, true);
    assert_eq!(r.drive().rot_deg_s(), 16.0);
    assert_eq!(r.drive().vel_mm_s(), 250.0);
    let theta = r.odometry().theta().to_degrees();
    assert!((theta - 78.80).abs() < 0.01, "{theta}");
    // SETRA slows the rotation's ramp: from 16 to −16 °/s at 10 °/s².
    send(&mut r, Command::SetRA(-10));
    send(&mut r, vel2(300, 200, 20));
    run(&mut r, 5000, 6000, true);
    assert!(
        (r.drive().rot_deg_s() - 6.0).abs() < 1e-3,
        "{:?}",
        r.drive()
    );
    // CONFIG: the simulator's rotational limits, and what SETRA left.
    let replies = config_after_open(config, &[Command::SetRA(-40), Command::SetRV(90)]);
    let reply = ConfigReply::decode(Packet::new(0x20, &replies[0])).unwrap();
    let l = reply.limits.expect("the whole block");
    assert_eq!((l.rot_vel_top, l.rot_accel_top), (150, 100));
    assert_eq!((l.rot_vel_max, l.rot_accel, l.rot_decel), (90, 100, 40));
    assert_eq!((l.trans_vel_max, l.trans_accel), (3000, 300));
}

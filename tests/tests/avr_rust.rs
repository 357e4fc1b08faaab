//! The path follower in Rust on an 8-bit AVR, closed loop: the firmware of
//! `examples/firmware-avr` (ATmega1284P, built by nightly Rust for
//! `avr-none`) runs in simavr under `tests/avr/hil_harness.c`, in real
//! time, its USART0 bridged over TCP to the virtual Pioneer 3-DX served in
//! this process. The robot starts where `fuzzyc sim` starts a run on
//! `circle:0,1500,1500` (500 mm outside, heading along it); the run's
//! metrics must agree with `fuzzy_sim`'s simulation of the same controller,
//! path and start within [`Tolerance`], at least 95 % of the SIPs must be
//! answered by a VEL2, and no packet may have a bad checksum either way.
//!
//! Every VEL2 the AVR sends must also be the one the runtime's control
//! loop computes on the host for the same SIP bytes (held at VEL2(0, 0)
//! before the operator's START and after its STOP).
//!
//! The same run drives the operator link on USART1, bridged by the
//! harness to a second TCP connection: `fuzzyc operator`'s session (the
//! runtime's `Console`) sends a frame hit by line noise and a START forged
//! without the key while the robot waits stopped, then SET_PATH (the
//! firmware's circle), START, and STOP after the compared 24 s. The STOP
//! must give VEL2(0, 0) within one control period of its last byte reaching
//! USART1, and the robot must stay stopped; the noisy frame must be counted
//! as a bad CRC, the forgery as a bad MAC and refused; telemetry must come
//! at 2 Hz at least. The session's log is printed.
//!
//! Prints flash, RAM, the stack's high-water mark and the cycles of each
//! part of a control step (`cargo test -p fuzzy-tests --test avr_rust --
//! --nocapture`; the numbers of `docs/benchmarks.md`).

mod emu;

use std::io::{ErrorKind, Read, Write};
use std::net::TcpListener;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use fuzzy_runtime::control::{ControlLoop, Event, PathFollower, StepClock};
use fuzzy_runtime::kinematics::Pose;
use fuzzy_runtime::operator::message::StartPose;
use fuzzy_runtime::operator::{self, Command as OpCommand, Key, Telemetry, write_frame_with};
use fuzzy_runtime::p2os::{Decoder, P3DX, Packet};
use fuzzy_runtime::path::{PathSpec, PathTracker};
use fuzzy_sim::closed_loop::{Sample, SimOptions, Trace, simulate_with};
use fuzzy_sim::robot::{ServeOptions, SimConfig, serve_tcp_with};
use fuzzy_sim::{Metrics, Motion, parse_path};
use fuzzyc::commands::operator::{Action, Session};

// The firmware's controller: the tuned follower (e, e′, curvature; inline).
fuzzy_macros::fuzzy!(
    file = "../examples/p3dx-tuned.fz",
    strategy = inline,
    module = p3dx
);

/// The firmware's path, profile and SIP period (in the odometry frame).
#[path = "../../examples/firmware/follower/src/params.rs"]
mod params;

/// The path in the room, as `fuzzyc sim --path` takes it.
const PATH: &str = "circle:0,1500,1500";

/// Robot time compared with the simulation, s.
const SECONDS: f32 = 24.0;

/// How long the harness runs the AVR, s: the handshake, the first SIP and
/// the operator's START come before the robot moves; its STOP after the
/// compared seconds, and the robot must then stay stopped.
const RUN_SECONDS: f32 = 29.0;

/// The firmware's operator key when built without `FUZZY_OPERATOR_KEY`:
/// the test key `00 01 … 0F` (`follower/build.rs`).
const KEY: Key = Key::new([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15]);

/// The operator's script, ms after the harness connected: the noisy frame,
/// the forgery, SET_PATH (the circle in the room's frame, [`PATH`]),
/// SET_START (where the robot stands in that frame: the firmware's odometry
/// reads (0, 0) there) and START while the robot waits, STOP after the
/// compared seconds. Unplaced, the uploaded circle would be 500 mm off in
/// the firmware's odometry frame.
const NOISY_MS: u32 = 300;
const FORGED_MS: u32 = 500;
const PATH_MS: u32 = 800;
const PLACE_MS: u32 = 1000;
const START_MS: u32 = 1200;
const STOP_MS: u32 = 26_500;

/// The SIP period: one control step, and the longest a STOP may take.
const PERIOD_S: f64 = 0.1;

/// The AVR's clock, Hz.
const F_CPU: f64 = 16e6;

/// How far the closed loop on the AVR may be from the simulation. The two
/// differ by what the simulation leaves out: VEL2 reaches the robot some
/// milliseconds after the SIP (the step's cycles and the bytes' time on
/// the line), the odometry is quantised (0.485 mm, 2π/4096 rad) and the
/// virtual robot ticks every 5 ms on the host's clock.
struct Tolerance;

impl Tolerance {
    /// RMS |e| and max |e| after settling, and the standing error, mm.
    const ERROR_MM: f32 = 15.0;
    /// Overshoot, mm.
    const OVERSHOOT_MM: f32 = 30.0;
    /// Progress along the path, as a fraction of the simulation's.
    const PROGRESS: f32 = 0.05;
}

/// Builds the AVR firmware (release) with the nightly toolchain; its ELF.
fn build_firmware() -> PathBuf {
    let elf = emu::build_avr_rust("avr51/crtatmega1284p.o", &[], "examples/firmware-avr")
        .join("follower-avr.elf");
    assert!(elf.exists(), "{} was not built", elf.display());
    elf
}

/// The harness process, killed when dropped (on every exit path).
struct Running(Child);

impl Drop for Running {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// What the harness printed.
#[derive(Debug, Default)]
struct Report {
    /// Each step's marker stamps, cycles from the SIP's last byte: marker
    /// number and cycles.
    steps: Vec<Vec<(u32, u64)>>,
    /// `name value` pairs of the summary lines, keyed `line.field`.
    fields: Vec<(String, f64)>,
    /// Each VEL2 the AVR sent: AVR time, s, and its argument (0: stopped).
    vel2: Vec<(f64, i32)>,
    /// Each operator frame handed to USART1: AVR time, s, and its type.
    op: Vec<(f64, u8)>,
}

impl Report {
    fn parse(text: &str) -> Self {
        let mut r = Report::default();
        for line in text.lines() {
            let mut words = line.split_whitespace();
            let Some(head) = words.next() else { continue };
            if head == "step" {
                r.steps.push(
                    words
                        .map(|w| {
                            let (k, v) = w.split_once(':').unwrap();
                            (k.parse().unwrap(), v.parse().unwrap())
                        })
                        .collect(),
                );
                continue;
            }
            if head == "vel2" || head == "op" {
                let v: Vec<i64> = words.map(|w| w.parse().unwrap()).collect();
                let t = v[0] as f64 / F_CPU;
                if head == "vel2" {
                    r.vel2.push((t, v[1] as i32));
                } else {
                    r.op.push((t, v[1] as u8));
                }
                continue;
            }
            // "usart0 rx 1 tx 2": a name followed by a number is a field.
            let rest: Vec<&str> = words.collect();
            for (i, w) in rest.iter().enumerate() {
                if let Ok(v) = w.parse::<f64>() {
                    let name = if i == 0 { head } else { rest[i - 1] };
                    r.fields.push((format!("{head}.{name}"), v));
                }
            }
        }
        r
    }

    fn get(&self, key: &str) -> f64 {
        self.fields
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| *v)
            .unwrap_or_else(|| panic!("the harness printed no `{key}`"))
    }

    /// The cycles between markers `from` and `to` over the steps (the
    /// first step, which also opens the link, left out): min, median, max.
    fn interval(&self, from: u32, to: u32) -> (u64, u64, u64) {
        let at = |s: &[(u32, u64)], k: u32| {
            if k == 1 {
                Some(0)
            } else {
                s.iter().find(|(m, _)| *m == k).map(|(_, c)| *c)
            }
        };
        let mut v: Vec<u64> = self.steps[1..]
            .iter()
            .filter_map(|s| Some(at(s, to)? - at(s, from)?))
            .collect();
        assert!(!v.is_empty(), "no step has markers {from} and {to}");
        v.sort_unstable();
        (v[0], v[v.len() / 2], v[v.len() - 1])
    }
}

/// The VEL2 payloads of the host run of the runtime's control loop, as
/// the firmware runs it, on the robot's bytes `rx`: held (VEL2(0, 0))
/// at the steps `held` says, as the operator's station holds the AVR's.
fn host_steps(rx: &[u8], held: impl Fn(usize) -> bool) -> Vec<Vec<u8>> {
    let room = parse_path(PATH).unwrap();
    let mut follower =
        PathFollower::with_signals(p3dx::Fixed, p3dx::SIGNALS, room.as_slice(), params::PROFILE);
    // The operator's SET_START, while the robot stood at odometry (0, 0).
    follower.place_at(room.default_start());
    let mut control = ControlLoop::new(follower, StepClock::Period(params::SIP_PERIOD_MS));
    let mut vel2s = Vec::new();
    for b in rx {
        control.set_stopped(held(vel2s.len()));
        control
            .feed(std::slice::from_ref(b), 0, |event| {
                if let Event::Step { vel2, .. } = event {
                    vel2s.push(Packet::parse(vel2).unwrap().payload().to_vec());
                }
                Ok::<(), ()>(())
            })
            .unwrap();
    }
    vel2s
}

/// The payloads of the VEL2 packets (command 32) among the bytes `tx`.
fn sent_vel2(tx: &[u8]) -> Vec<Vec<u8>> {
    let mut decoder = Decoder::new();
    let mut rest = tx;
    let mut out = Vec::new();
    while let Some(r) = decoder.decode(&mut rest, 0) {
        let p = r.unwrap();
        if p.kind() == 32 {
            out.push(p.payload().to_vec());
        }
    }
    out
}

/// What the operator's side saw.
struct Operated {
    /// The session's log, with lines for the frames injected beside it.
    log: Vec<String>,
    session: Session,
}

/// The operator's side over the harness's USART1 connection, on the wall
/// clock from the moment the harness connects: the script of
/// [`NOISY_MS`] … [`STOP_MS`], then reading until the harness hangs up (or
/// `limit` passes).
fn operate(listener: TcpListener, limit: Duration) -> Operated {
    let begun = Instant::now();
    listener.set_nonblocking(true).unwrap();
    let mut sock = loop {
        match listener.accept() {
            Ok((s, _)) => break s,
            Err(e) if e.kind() == ErrorKind::WouldBlock => {
                assert!(
                    begun.elapsed() < limit,
                    "the harness never connected to USART1's port"
                );
                std::thread::sleep(Duration::from_millis(5));
            }
            Err(e) => panic!("accepting the harness's USART1 connection: {e}"),
        }
    };
    sock.set_nonblocking(false).unwrap();
    sock.set_nodelay(true).unwrap();
    sock.set_read_timeout(Some(Duration::from_millis(5)))
        .unwrap();
    let t0 = Instant::now();
    let mut session = Session::new(KEY, 1000, None);
    let mut log = Vec::new();
    let circle = parse_path(PATH).unwrap();
    let start = circle.default_start();
    let mut next = 0;
    let mut buf = [0u8; 512];
    loop {
        let t = t0.elapsed().as_millis() as u32;
        let due = [NOISY_MS, FORGED_MS, PATH_MS, PLACE_MS, START_MS, STOP_MS];
        while next < due.len() && t >= due[next] {
            let frame = match next {
                0 => {
                    // A START hit by line noise: one bit of its MAC.
                    let mut f = session.frame_of(&OpCommand::Start, t).unwrap();
                    f[9] ^= 0x10;
                    log.extend(session.take_log());
                    log.push(format!(
                        "{:>9.3} -- the frame above goes out with bit 4 of byte 9 flipped (line noise)",
                        f64::from(t) / 1000.0
                    ));
                    f
                }
                1 => {
                    // A START from someone without the key.
                    let mut f = vec![0u8; 32];
                    let n =
                        write_frame_with(operator::message::START, u32::MAX, &[], &mut f, |_| {
                            0x0123_4567_89AB_CDEF
                        })
                        .unwrap();
                    f.truncate(n);
                    log.extend(session.take_log());
                    log.push(format!(
                        "{:>9.3} -- injected: a START forged without the key, seq {} | {:02X?}",
                        f64::from(t) / 1000.0,
                        u32::MAX,
                        f
                    ));
                    f
                }
                2 => session
                    .frame(&Action::Path(Some(circle.clone())), t)
                    .unwrap()
                    .unwrap(),
                3 => session
                    .frame(
                        &Action::Place(StartPose {
                            x_mm: start.x.round() as i32,
                            y_mm: start.y.round() as i32,
                            heading_centideg: (start.theta().to_degrees() * 100.0).round() as i32,
                        }),
                        t,
                    )
                    .unwrap()
                    .unwrap(),
                4 => session.frame(&Action::Start, t).unwrap().unwrap(),
                _ => session.frame(&Action::Stop, t).unwrap().unwrap(),
            };
            sock.write_all(&frame).unwrap();
            next += 1;
        }
        match sock.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => session.receive(&buf[..n], t),
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {
                session.poll(t)
            }
            Err(_) => break,
        }
        log.extend(session.take_log());
        if begun.elapsed() > limit {
            break;
        }
    }
    log.extend(session.take_log());
    Operated { log, session }
}

/// The robot's true poses, sampled every 10 ms while the harness runs,
/// resampled every SIP period from the moment the robot first moved: the
/// samples of a trace as the simulation's (e from the true pose).
fn trace_of(poses: &[(Duration, Pose)], start: Pose, path: &fuzzy_sim::OwnedPathSpec) -> Trace {
    let moved = poses
        .iter()
        .position(|(_, p)| (p.x - start.x).hypot(p.y - start.y) > 0.01 || p.phi != start.phi)
        .expect("the robot never moved");
    let t0 = poses[moved.saturating_sub(1)].0;
    let period = Duration::from_millis(u64::from(params::SIP_PERIOD_MS));
    let mut tracker = PathTracker::new(path.as_slice());
    let mut samples = Vec::new();
    let mut j = moved.saturating_sub(1);
    for k in 0..=(SECONDS * 10.0).round() as u32 {
        let t = t0 + period * k;
        while j + 1 < poses.len() && poses[j + 1].0 <= t {
            j += 1;
        }
        assert!(
            j + 1 < poses.len(),
            "the run ended {:.1} s after the robot first moved, before {SECONDS} s",
            (poses[poses.len() - 1].0 - t0).as_secs_f32()
        );
        let pose = poses[j].1;
        let error = tracker.error(pose.point());
        samples.push(Sample {
            t_s: k as f32 * 0.1,
            pose,
            e_mm: error.e_mm,
            de_mm_s: 0.0,
            raw: [0, 0],
            cmd: [0, 0],
            wheels: Default::default(),
            segment: error.segment,
            finished: error.finished,
        });
    }
    Trace {
        path: path.clone(),
        samples,
        period_s: 0.1,
    }
}

#[test]
fn follower_on_an_atmega1284p_in_simavr_follows_the_circle_as_simulated() {
    let path = parse_path(PATH).unwrap();
    let start = path.default_start();
    // The firmware's path is this one seen from the start pose: odometry
    // starts at (0, 0) heading along +x.
    let PathSpec::Circle { center, radius } = params::PATH else {
        panic!("the firmware's path is not a circle");
    };
    let PathSpec::Circle {
        center: world_center,
        radius: world_radius,
    } = path
    else {
        unreachable!()
    };
    let (c, s) = (start.theta().cos(), start.theta().sin());
    let (dx, dy) = (world_center.0 - start.x, world_center.1 - start.y);
    let seen = (c * dx + s * dy, -s * dx + c * dy);
    assert!(
        radius == world_radius && (seen.0 - center.0).hypot(seen.1 - center.1) < 1e-3,
        "the firmware's path {:?} is not {PATH} seen from {start:?} ({seen:?})",
        params::PATH
    );

    let elf = build_firmware();
    let size = emu::avr::size(&elf);
    let dir = std::env::temp_dir().join(format!("fuzzy-avr-rust-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let harness = emu::avr::hil_harness(&dir);

    let config = SimConfig {
        profile: P3DX,
        motion: Motion::Wheels,
        start,
        ..SimConfig::default()
    };
    let server = serve_tcp_with("127.0.0.1:0", config, ServeOptions::default()).unwrap();
    let radio = TcpListener::bind("127.0.0.1:0").unwrap();
    let radio_addr = radio.local_addr().unwrap().to_string();
    let deadline = Duration::from_secs_f32(RUN_SECONDS + 30.0);
    let operator = std::thread::spawn(move || operate(radio, deadline));
    let mut child = Running(
        Command::new(&harness)
            .args(["-m", "atmega1284p", "-o", &radio_addr, "-r"])
            .arg(dir.join("line"))
            .arg(&elf)
            .arg(server.local_addr().to_string())
            .arg(RUN_SECONDS.to_string())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let mut stdout = child.0.stdout.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        stdout.read_to_string(&mut s).map(|_| s)
    });
    let begun = Instant::now();
    let mut poses = Vec::new();
    let status = loop {
        poses.push((begun.elapsed(), server.world_pose()));
        if let Some(st) = child.0.try_wait().unwrap() {
            break st;
        }
        assert!(
            begun.elapsed() < deadline,
            "the harness ran over {} s",
            deadline.as_secs()
        );
        std::thread::sleep(Duration::from_millis(10));
    };
    let mut stderr = String::new();
    child
        .0
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut stderr)
        .unwrap();
    let text = reader.join().unwrap().unwrap();
    drop(server);
    drop(child);
    let Operated { log, session } = operator.join().expect("the operator's side failed");
    println!("operator session log ({} lines):", log.len());
    for l in &log {
        println!("{l}");
    }
    println!("{}", session.summary());
    assert!(
        status.success(),
        "the harness exited with {:?}:\n{stderr}\n{text}",
        status.code()
    );
    let report = Report::parse(&text);

    // The line: SIPs answered, no bad checksum anywhere, nothing dropped.
    let sips = report.get("robot.sips");
    let vel2 = report.get("avr.vel2");
    println!(
        "SIPs {sips}, VEL2 {vel2} ({:.1} %), PULSE {}",
        100.0 * vel2 / sips,
        report.get("avr.pulse")
    );
    assert!(sips >= f64::from(RUN_SECONDS * 9.0), "only {sips} SIPs");
    assert!(vel2 >= 0.95 * sips, "{vel2} VEL2 for {sips} SIPs");
    for key in [
        "robot.bad_checksum",
        "avr.bad_checksum",
        "usart1.dropped",
        "usart0.dropped",
    ] {
        assert_eq!(report.get(key), 0.0, "{key}:\n{text}");
    }
    // The operator's link: the noisy frame and the forgery arrived while
    // the robot waited, the START released it, and the STOP held it again
    // within one control period, for good.
    let arrived = |kind: u8| -> Vec<f64> {
        report
            .op
            .iter()
            .filter(|(_, k)| *k == kind)
            .map(|(t, _)| *t)
            .collect()
    };
    let starts = arrived(operator::message::START);
    let stops = arrived(operator::message::STOP);
    assert_eq!(report.get("usart1.operator_frames"), 6.0, "{:?}", report.op);
    assert_eq!((starts.len(), stops.len()), (3, 1), "{:?}", report.op);
    let (start_at, stop_at) = (starts[2], stops[0]);
    let moving_before = report
        .vel2
        .iter()
        .filter(|(t, v)| *t < start_at && *v != 0)
        .count();
    assert_eq!(
        moving_before, 0,
        "VEL2 other than (0, 0) before the authenticated START"
    );
    let first_moving = report
        .vel2
        .iter()
        .find(|(_, v)| *v != 0)
        .expect("the robot never moved");
    let first_zero = report
        .vel2
        .iter()
        .find(|(t, v)| *t >= stop_at && *v == 0)
        .expect("no VEL2(0, 0) after the STOP");
    let latency = first_zero.0 - stop_at;
    let after: Vec<_> = report
        .vel2
        .iter()
        .filter(|(t, _)| *t >= first_zero.0)
        .collect();
    assert!(
        after.iter().all(|(_, v)| *v == 0),
        "the robot moved again after the STOP"
    );
    println!(
        "START reached USART1 at {start_at:.3} s, first VEL2 moving at {:.3} s; STOP at {stop_at:.3} s, \
         VEL2(0, 0) {:.1} ms later, then {} VEL2, all (0, 0), to the end at {:.3} s",
        first_moving.0,
        latency * 1e3,
        after.len(),
        report.vel2.last().unwrap().0
    );
    assert!(
        latency <= PERIOD_S,
        "VEL2(0, 0) {latency:.3} s after the STOP"
    );
    assert!(
        after.len() >= 20,
        "only {} VEL2 after the STOP",
        after.len()
    );
    let (t_end, rest) = poses.last().copied().unwrap();
    let drift = poses
        .iter()
        .filter(|(t, _)| *t + Duration::from_secs(1) >= t_end)
        .map(|(_, p)| (p.x - rest.x).hypot(p.y - rest.y))
        .fold(0.0f32, f32::max);
    assert!(drift < 1.0, "the robot moved {drift} mm in its last second");
    // The station's counters, as its last telemetry reports them.
    let (_, last) = session.telemetry().expect("no telemetry");
    let Telemetry {
        bad_checksum,
        bad_mac,
        stops: stops_seen,
        sips_lost,
        state,
        ..
    } = last;
    assert_eq!(
        (bad_checksum, bad_mac, stops_seen, sips_lost),
        (1, 1, 1, 0),
        "{last:?}"
    );
    assert!(state & operator::message::state::STOPPED != 0, "{last:?}");
    assert!(state & operator::message::state::HAS_PATH != 0, "{last:?}");
    // The placement: at rest, the AVR's pose (in the uploaded path's frame)
    // is where the robot truly is in the room.
    let off = (last.x_mm as f32 - rest.x).hypot(last.y_mm as f32 - rest.y);
    let turn = (f32::from(last.heading_cdeg) / 100.0 - rest.theta().to_degrees() + 540.0)
        .rem_euclid(360.0)
        - 180.0;
    println!(
        "placed: the AVR says ({}, {}) mm at {:.2}°; the robot is at ({:.1}, {:.1}) mm at {:.2}°",
        last.x_mm,
        last.y_mm,
        f32::from(last.heading_cdeg) / 100.0,
        rest.x,
        rest.y,
        rest.theta().to_degrees()
    );
    assert!(
        off < 10.0 && turn.abs() < 1.0,
        "the placement did not take: {off:.1} mm, {turn:.2}° off"
    );
    assert!(
        log.iter()
            .any(|l| l.contains("rx NACK") && l.contains("bad MAC")),
        "the forged START got no NACK"
    );
    assert!(
        log.iter().filter(|l| l.contains("rx ACK")).count() >= 4,
        "SET_PATH, SET_START, START and STOP were not all acknowledged"
    );
    let c = session.console().counters();
    assert_eq!((c.bad_mac, c.decoder.bad_checksum), (0, 0), "{c:?}");
    let times = session.telemetry_times();
    let span = f64::from(times[times.len() - 1] - times[0]) / 1000.0;
    let rate = (times.len() - 1) as f64 / span;
    let gap = times.windows(2).map(|w| w[1] - w[0]).max().unwrap();
    println!(
        "telemetry: {} frames at {rate:.2} Hz, largest gap {gap} ms",
        times.len()
    );
    assert!(
        rate >= 2.0 && gap <= 500,
        "telemetry at {rate:.2} Hz, gap {gap} ms"
    );

    // Every VEL2 the AVR sent is the one the host run of the control loop
    // computes for the same SIPs, held where the AVR's station held it (a
    // SIP that came as the run ended may be left unanswered).
    let rx = std::fs::read(dir.join("line.rx")).unwrap();
    let tx = std::fs::read(dir.join("line.tx")).unwrap();
    let got = sent_vel2(&tx);
    assert_eq!(got.len(), report.vel2.len());
    let k_start = report.vel2.iter().position(|(_, v)| *v != 0).unwrap();
    let k_stop = k_start
        + report.vel2[k_start..]
            .iter()
            .position(|(_, v)| *v == 0)
            .unwrap();
    let want = host_steps(&rx, |k| k < k_start || k >= k_stop);
    assert!(
        got.len() <= want.len() && want.len() - got.len() <= 1,
        "{} VEL2 sent, {} computed on the host",
        got.len(),
        want.len()
    );
    if let Some(k) = (0..got.len()).find(|&k| got[k] != want[k]) {
        panic!(
            "VEL2 #{k} differs: AVR {:02X?}, host {:02X?} ({} of {} differ)",
            got[k],
            want[k],
            (0..got.len()).filter(|&k| got[k] != want[k]).count(),
            got.len()
        );
    }
    println!("all {} VEL2 equal the host's", got.len());
    let lag = report.get("lag.max");
    println!("simavr behind the wall clock at most {lag:.1} ms");
    // A hiccup of the host (two cores, shared) is caught up at once: a
    // loaded machine has been seen 1 s behind for a moment, and the loop
    // still compared with the simulation above. Seconds behind would mean
    // simavr cannot run the AVR at 16 MHz at all.
    assert!(lag < 2000.0, "simavr fell {lag} ms behind real time");

    // Sizes and the step's cycles.
    let stack = report.get("stack.high_water");
    println!(
        "flash {} B (text {} + data {}), static RAM {} B (data {} + bss {}), stack high-water {stack} B",
        size.flash(),
        size.text,
        size.data,
        size.ram(),
        size.data,
        size.bss
    );
    let parts = [
        (
            1,
            2,
            "SIP's last byte -> controller (frame, SIP decode, odometry, e, e')",
        ),
        (2, 3, "controller"),
        (3, 4, "wheel limits and VEL2 encode"),
        (4, 5, "the link's VEL2 (encoded again, keep-alive noted)"),
        (5, 6, "VEL2 sent (9 bytes on the line, polled)"),
        (6, 7, "SIP decode alone"),
        (7, 8, "path error alone"),
        (1, 4, "step: SIP's last byte -> VEL2 encoded"),
    ];
    for (from, to, what) in parts {
        let (lo, med, hi) = report.interval(from, to);
        println!("cycles {from}->{to} min {lo} median {med} max {hi}: {what}");
    }
    let (_, ctrl, _) = report.interval(2, 3);
    let (_, step, _) = report.interval(1, 4);
    println!(
        "controller share of the step {:.1} %",
        100.0 * ctrl as f64 / step as f64
    );

    // The closed loop against the simulation.
    let hil = trace_of(&poses, start, &path);
    let sim = simulate_with(
        p3dx::Fixed,
        p3dx::SIGNALS,
        &path,
        &SimOptions {
            start,
            seconds: SECONDS,
            profile: P3DX,
            motion: Motion::Wheels,
            ..SimOptions::default()
        },
    );
    let (a, b) = (Metrics::of(&hil), Metrics::of(&sim));
    println!("AVR in simavr:\n{}", a.summary());
    println!("fuzzy_sim:\n{}", b.summary());
    println!(
        "largest distance between the trajectories {:.1} mm",
        hil.max_distance(&sim)
    );
    let close = |what: &str, x: f32, y: f32, tol: f32| {
        assert!(
            (x - y).abs() <= tol,
            "{what}: AVR {x:.1}, simulation {y:.1}, tolerance {tol}"
        );
    };
    close("RMS |e|", a.rms_mm, b.rms_mm, Tolerance::ERROR_MM);
    close("max |e|", a.max_mm, b.max_mm, Tolerance::ERROR_MM);
    close(
        "standing error",
        a.final_mm,
        b.final_mm,
        Tolerance::ERROR_MM,
    );
    close(
        "overshoot",
        a.overshoot_mm,
        b.overshoot_mm,
        Tolerance::OVERSHOOT_MM,
    );
    close(
        "progress",
        a.progress_m,
        b.progress_m,
        Tolerance::PROGRESS * b.progress_m,
    );
    let _ = std::fs::remove_dir_all(&dir);
}

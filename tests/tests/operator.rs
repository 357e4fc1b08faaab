//! The operator link end to end, in memory, on robot time: `fuzzyc
//! operator`'s session and script on one side; on the other the runtime's
//! control loop with the operator station, as a firmware main loop runs
//! them, driving the virtual Pioneer 3-DX (`fuzzy_sim::robot`) over P2OS.
//!
//! The script starts the robot, uploads a circle, stops it mid-path;
//! meanwhile a corrupted frame and a forged START arrive; an authenticated
//! START resumes the run. The session's log is printed (`--nocapture`).

use std::collections::VecDeque;

use fuzzy_runtime::control::{ControlLoop, Event, PathFollower, StepClock};
use fuzzy_runtime::operator::{
    self, Command, FixedPath, Key, REPORT_BUFFER, Station, Telemetry, write_frame_with,
};
use fuzzy_runtime::p2os::{Command as P2os, P3DX};
use fuzzy_runtime::path::{PathSpec, Point};
use fuzzy_sim::robot::{SimConfig, VirtualRobot};
use fuzzyc::commands::operator::{Script, Session, parse_script};

fuzzy_macros::fuzzy!(
    file = "../examples/p3dx-corrected.fz",
    strategy = table,
    module = p3dx
);

const KEY: Key = Key::new(*b"operator-e2e-key");
/// The radio's latency, one way, ms.
const RADIO_MS: u32 = 30;
/// The simulation's step, ms.
const TICK_MS: u32 = 10;

/// Bytes on their way over the radio: delivered `RADIO_MS` after sending.
#[derive(Default)]
struct Radio(VecDeque<(u32, Vec<u8>)>);

impl Radio {
    fn send(&mut self, now: u32, bytes: Vec<u8>) {
        self.0.push_back((now + RADIO_MS, bytes));
    }

    fn arrived(&mut self, now: u32) -> Vec<u8> {
        let mut out = Vec::new();
        while self.0.front().is_some_and(|(t, _)| *t <= now) {
            out.extend(self.0.pop_front().unwrap().1);
        }
        out
    }
}

/// One control step as the robot side saw it.
#[derive(Debug, Clone, Copy)]
struct Commanded {
    t: u32,
    wheels: [i32; 2],
}

#[test]
fn stop_mid_path_forgeries_and_telemetry() {
    // The robot, connected the way the firmware connects.
    let mut robot = VirtualRobot::new(SimConfig::default());
    let mut now = 0u32;
    let mut buf = [0u8; 32];
    for cmd in [
        P2os::Pulse,
        P2os::Sync1,
        P2os::Sync2,
        P2os::Open,
        P2os::Enable(true),
    ] {
        robot.tick(now);
        let n = cmd.encode(&mut buf).unwrap();
        robot.feed(&buf[..n]);
        now += TICK_MS;
    }

    // The robot's side: station and control loop. Until a path is
    // uploaded the built-in one is followed; the station starts stopped.
    let built_in: PathSpec<&[Point]> = PathSpec::Circle {
        center: (0.0, 1000.0),
        radius: 1000.0,
    };
    let mut station = Station::new(KEY);
    let mut lp = ControlLoop::new(
        PathFollower::new(p3dx::Fixed, built_in, P3DX),
        StepClock::Period(100),
    );
    let mut uploaded: FixedPath;

    // The operator's side: `fuzzyc operator`'s session and script.
    let t0 = now;
    let script = "path circle:0,1500,1500; start; wait 6; stop; wait 3; start; wait 2";
    let mut script = Script::new(parse_script(script, "--script").unwrap());
    let mut session = Session::new(KEY, 1000, None);
    let mut up = Radio::default();
    let mut down = Radio::default();

    let mut steps: Vec<Commanded> = Vec::new();
    let mut last_telemetry = Telemetry::default();
    let mut stop_sent_at = None;
    let mut stop_arrived_at = None;
    let mut restart_arrived_at = None;
    let mut wheels_after_stop: Vec<(u32, f32, f32)> = Vec::new();
    let mut injected = false;
    let mut out = [0u8; REPORT_BUFFER];

    while !script.is_done() || !up.0.is_empty() {
        let t = now - t0;
        // The operator: the script's next commands.
        while let Some(a) = script.poll(t) {
            let bytes = session.frame(&a, t).unwrap().unwrap();
            if bytes[3] == operator::message::STOP {
                stop_sent_at = Some(t);
            }
            up.send(t, bytes);
        }
        // Halfway through the stop: a frame hit by line noise and a START
        // from someone without the key.
        if stop_sent_at.is_some_and(|s| t >= s + 1000) && !injected {
            injected = true;
            let mut noisy = session.frame_of(&Command::Start, t).unwrap();
            noisy[9] ^= 0x10;
            up.send(t, noisy);
            let mut forged = vec![0u8; 32];
            let n = write_frame_with(operator::message::START, u32::MAX, &[], &mut forged, |_| {
                0x0123_4567_89AB_CDEF
            })
            .unwrap();
            forged.truncate(n);
            up.send(t, forged);
        }
        // The robot's main loop: the radio's bytes, then the station's
        // decisions, then the P2OS bytes and the step.
        let radio = up.arrived(t);
        let mut rest = &radio[..];
        while let Some(ev) = station.decode(&mut rest, now) {
            match ev {
                operator::Event::Stop { .. } => stop_arrived_at = Some(t),
                operator::Event::Start if stop_arrived_at.is_some() => restart_arrived_at = Some(t),
                _ => {}
            }
        }
        if let Some(p) = station.take_path() {
            let detached = lp.with_path(built_in);
            uploaded = p;
            lp = detached.with_path(uploaded.as_slice());
        }
        station.apply(&mut lp);
        let bytes = robot.tick(now);
        let mut vel2 = Vec::new();
        lp.feed(&bytes, now, |ev| {
            if let Event::Step { step, vel2: v, .. } = ev {
                vel2.extend_from_slice(v);
                steps.push(Commanded {
                    t,
                    wheels: step.wheels,
                });
                last_telemetry = Telemetry::from_step(step, now);
            }
            Ok::<(), ()>(())
        })
        .unwrap();
        robot.feed(&vel2);
        let mut base = last_telemetry;
        base.sips_lost = lp.counters().decoder.bad_checksum as u16;
        while let Some(n) = station.transmit(now, &base, &mut out).unwrap() {
            down.send(t, out[..n].to_vec());
        }
        // The operator hears back.
        let heard = down.arrived(t);
        if heard.is_empty() {
            session.poll(t);
        } else {
            session.receive(&heard, t);
        }
        if stop_arrived_at.is_some() && restart_arrived_at.is_none() {
            let w = robot.wheels();
            wheels_after_stop.push((t, w.left, w.right));
        }
        now += TICK_MS;
    }

    let log = session.take_log();
    println!("operator session log ({} lines):", log.len());
    for l in &log {
        println!("{l}");
    }
    println!("{}", session.summary());

    // The path was followed, then the STOP took effect within one
    // control period (100 ms) of reaching the station.
    let stop_at = stop_arrived_at.expect("STOP reached the station");
    let restart_at = restart_arrived_at.expect("the authenticated START arrived");
    let before: Vec<_> = steps.iter().filter(|s| s.t < stop_at).collect();
    let moving = before.iter().filter(|s| s.wheels != [0, 0]).count();
    assert!(moving > 40, "{moving} moving steps before STOP");
    let first_zero = steps
        .iter()
        .find(|s| s.t >= stop_at && s.wheels == [0, 0])
        .unwrap();
    assert!(
        first_zero.t - stop_at <= 100,
        "VEL2(0, 0) {} ms after STOP arrived",
        first_zero.t - stop_at
    );
    // Every step until the authenticated START commanded zero: the noisy
    // frame and the forged START changed nothing.
    for s in steps
        .iter()
        .filter(|s| s.t >= first_zero.t && s.t < restart_at)
    {
        assert_eq!(s.wheels, [0, 0], "at {} ms", s.t);
    }
    // The robot's wheels ramp down at its deceleration and stay stopped.
    let still = wheels_after_stop
        .iter()
        .position(|(_, l, r)| *l == 0.0 && *r == 0.0)
        .expect("the wheels stopped");
    let (t_still, ..) = wheels_after_stop[still];
    assert!(
        t_still - stop_at <= 1500,
        "wheels still after {} ms",
        t_still - stop_at
    );
    assert!(
        wheels_after_stop[still..]
            .iter()
            .all(|(_, l, r)| *l == 0.0 && *r == 0.0)
    );
    println!(
        "STOP reached the station at {:.3} s; VEL2(0, 0) at {:.3} s; wheels at rest at {:.3} s",
        f64::from(stop_at) / 1000.0,
        f64::from(first_zero.t) / 1000.0,
        f64::from(t_still) / 1000.0
    );
    // After the authenticated START the robot moves again.
    assert!(
        steps
            .iter()
            .any(|s| s.t > restart_at + 100 && s.wheels != [0, 0])
    );
    // The counters tell the line error from the forgery.
    let c = station.counters();
    assert_eq!(
        (c.bad_checksum, c.bad_mac, c.stops, c.good),
        (1, 1, 1, 4),
        "{c:?}"
    );
    // The uploaded path was the one followed.
    assert!(matches!(
        lp.follower().path().spec(),
        PathSpec::Circle { radius, .. } if *radius == 1500.0
    ));
    // Telemetry came at 2 Hz at least, with no gap over 500 ms.
    let times = session.telemetry_times();
    assert!(times.len() >= 2 * 11, "{} telemetry frames", times.len());
    let gap = times.windows(2).map(|w| w[1] - w[0]).max().unwrap();
    assert!(gap <= 500, "telemetry gap {gap} ms");
    assert!(
        log.iter()
            .any(|l| l.contains("rx NACK") && l.contains("bad MAC"))
    );
    assert_eq!(session.console().counters().bad_mac, 0);
}

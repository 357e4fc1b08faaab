//! The operator link end to end on the emulated LM3S6965: `fuzzyc hil
//! --operator`'s run ([`fuzzyc::commands::hil_run::run`], the firmware's
//! station on UART1, qemu's second `-serial` on a loopback TCP server
//! socket) with `fuzzyc operator`'s session and script on the other end of
//! the socket, on the wall clock, as `fuzzyc operator --tcp` drives them.
//!
//! 20 s of robot time on the circle of `hil_qemu` (from (0, −500) facing
//! +x). The firmware boots with that circle in its odometry frame
//! (`circle:0,2000,1500`, from `hil.cfg`) and waits, stopped, for the
//! script: the circle in the room's frame (`circle:0,1500,1500`), where the
//! robot stands in that frame (SET_START), a speed scale of 0.9
//! (SET_PARAM), START, 7 s of following, STOP.
//! Followed without the placement, the uploaded circle would be 500 mm off;
//! placed, the firmware's pose is the room's: its telemetry at rest must
//! give the robot's true pose, and its e the true e. In
//! between, a STOP hit by line noise (one bit of its MAC) while running,
//! which must be counted as a bad CRC and not stop the robot, and a START
//! forged without the key while stopped, which must be refused (NACK, bad
//! MAC) and leave the robot stopped. The firmware measures the time from
//! the STOP reaching its station to the first VEL2(0, 0); the robot's
//! record of the VEL2 it heard must be 0 from then on. The session's log
//! is printed (`--nocapture`).

mod emu;

use std::io::{ErrorKind, Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::thread;
use std::time::{Duration, Instant};

use emu::Machine;
use fuzzy_runtime::kinematics::Pose;
use fuzzy_runtime::operator::{self, Command, Key, write_frame_with};
use fuzzy_sim::Motion;
use fuzzyc::commands::hil_chip::Chip;
use fuzzyc::commands::hil_run::{self, HilOptions};
use fuzzyc::commands::operator::{Script, Session, parse_script};

/// The firmware's built-in test key (without `FUZZY_OPERATOR_KEY`).
const KEY: Key = Key::new([
    0x00, 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08, 0x09, 0x0a, 0x0b, 0x0c, 0x0d, 0x0e, 0x0f,
]);

/// Robot time of the run, s.
const SECONDS: f32 = 20.0;

/// The operator's script, from the first telemetry on.
const SCRIPT: &str =
    "path circle:0,1500,1500; place 0,-500,0; speed 0.9; start; wait 7; stop; wait 8";

/// A loopback port free a moment ago, for qemu to listen on.
fn free_port() -> SocketAddr {
    let l = TcpListener::bind("127.0.0.1:0").expect("bind a loopback port");
    l.local_addr().unwrap()
}

/// The value of `key=` in the firmware's operator summary line.
fn operator_value(output: &str, key: &str) -> u32 {
    let line = output
        .lines()
        .rev()
        .find(|l| l.contains(" operator: good="))
        .unwrap_or_else(|| panic!("no operator summary line in:\n{output}"));
    line.split_whitespace()
        .find_map(|w| w.strip_prefix(key)?.strip_prefix('='))
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no {key}= in {line}"))
}

/// What the operator's side saw.
#[derive(Default)]
struct Seen {
    connected: bool,
    /// Session time of the STOP, ms.
    stop_sent: Option<u32>,
    /// Session time of the corrupted STOP, ms.
    noisy_sent: Option<u32>,
    /// Session time of the forged START, ms.
    forged_sent: Option<u32>,
}

/// The operator: connects to the emulator's second UART, runs the script
/// with the two injected frames until the emulator hangs up or `limit`
/// passes. Never panics, so that the run's thread is always joined and
/// the emulator reaped.
fn operate(addr: SocketAddr, session: &mut Session, limit: Duration) -> Seen {
    let mut seen = Seen::default();
    let started = Instant::now();
    let mut stream = loop {
        match TcpStream::connect(addr) {
            Ok(s) => break s,
            Err(_) if started.elapsed() < Duration::from_secs(10) => {
                thread::sleep(Duration::from_millis(50));
            }
            Err(e) => {
                eprintln!("cannot connect to the operator UART at {addr}: {e}");
                return seen;
            }
        }
    };
    seen.connected = true;
    let _ = stream.set_nodelay(true);
    let _ = stream.set_read_timeout(Some(Duration::from_millis(10)));
    let t0 = Instant::now();
    let now = || t0.elapsed().as_millis() as u32;
    let mut script: Option<Script> = None;
    let mut start_at = None;
    let mut buf = [0u8; 512];
    while t0.elapsed() < limit {
        match stream.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => session.receive(&buf[..n], now()),
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {}
            Err(_) => break,
        }
        let t = now();
        session.poll(t);
        if script.is_none() && session.telemetry().is_some() {
            // The firmware is up: the script's clock starts.
            let actions = parse_script(SCRIPT, "the test's script").expect("a script");
            script = Some(Script::new(actions));
            start_at = Some(t);
        }
        let mut out: Vec<Vec<u8>> = Vec::new();
        if let (Some(s), Some(t_start)) = (script.as_mut(), start_at) {
            while let Some(a) = s.poll(t - t_start) {
                if let Ok(Some(bytes)) = session.frame(&a, t) {
                    if bytes[3] == operator::message::STOP {
                        seen.stop_sent = Some(t);
                    }
                    out.push(bytes);
                }
            }
            // 4 s into the run: a STOP hit by line noise.
            if t >= t_start + 4000 && seen.noisy_sent.is_none() {
                if let Ok(mut noisy) = session.frame_of(&Command::Stop, t) {
                    noisy[9] ^= 0x10;
                    out.push(noisy);
                }
                seen.noisy_sent = Some(t);
            }
            // 2 s into the stop: a START from someone without the key.
            if seen.stop_sent.is_some_and(|s| t >= s + 2000) && seen.forged_sent.is_none() {
                let mut forged = vec![0u8; 32];
                if let Ok(n) =
                    write_frame_with(operator::message::START, u32::MAX, &[], &mut forged, |_| {
                        0x0123_4567_89AB_CDEF
                    })
                {
                    forged.truncate(n);
                    out.push(forged);
                }
                seen.forged_sent = Some(t);
            }
        }
        for bytes in out {
            if stream.write_all(&bytes).is_err() {
                return seen;
            }
        }
    }
    seen
}

#[test]
fn the_operator_starts_stops_and_is_not_fooled_on_the_lm3s6965() {
    emu::tool("qemu-system-arm", "qemu-system-arm");
    let firmware = emu::firmware_elf(Machine::Lm3s6965, "hil");
    let addr = free_port();
    let opts = HilOptions {
        chip: Chip::Lm3s6965,
        firmware,
        path: fuzzy_sim::parse_path("circle:0,1500,1500").unwrap(),
        start: Pose::from_p2os(0.0, -500.0, 0.0),
        motion: Motion::Simulator,
        seconds: SECONDS,
        operator: Some(addr),
    };
    // The run (its emulator under hil_run's timeout, killed on every way
    // out) on a thread of its own; the operator here.
    let run = thread::spawn(move || hil_run::run(&opts, &mut |line| eprintln!("  {line}")));
    let mut session = Session::new(KEY, 1000, None);
    let limit = Duration::from_secs_f32(SECONDS + hil_run::SLACK_S);
    let seen = operate(addr, &mut session, limit);
    let report = run
        .join()
        .expect("the run's thread")
        .unwrap_or_else(|e| panic!("the run failed: {e}"));

    let log = session.take_log();
    println!("operator session log ({} lines):", log.len());
    for l in &log {
        println!("{l}");
    }
    println!("{}", session.summary());
    for l in report.output.lines() {
        println!("firmware: {l}");
    }
    assert!(seen.connected, "the operator never connected");
    let stop_sent = seen.stop_sent.expect("the script sent STOP");
    assert!(seen.noisy_sent.is_some() && seen.forged_sent.is_some());

    // The firmware's account.
    let out = &report.output;
    let latency = operator_value(out, "stop_latency_ms");
    println!(
        "STOP reached the station and VEL2(0, 0) followed {latency} ms later (firmware's clock)"
    );
    assert!(
        latency <= 100,
        "VEL2(0, 0) {latency} ms after the STOP: more than one control period"
    );
    assert_eq!(operator_value(out, "moved_while_stopped"), 0);
    assert_eq!(
        operator_value(out, "stopped"),
        1,
        "the robot did not stay stopped"
    );
    assert_eq!(
        operator_value(out, "stops"),
        1,
        "only the clean STOP was acted on"
    );
    assert_eq!(operator_value(out, "bad_crc"), 1, "the noisy STOP");
    assert_eq!(operator_value(out, "bad_mac"), 1, "the forged START");
    // SET_PATH, SET_START, SET_PARAM, START, STOP.
    assert_eq!(operator_value(out, "good"), 5);

    // The operator's account: the forged START refused, telemetry ≥ 2 Hz,
    // running after the noisy STOP, stopped at the end.
    assert!(
        log.iter()
            .any(|l| l.contains("rx NACK") && l.contains("bad MAC")),
        "no NACK for the forged START"
    );
    let times = session.telemetry_times();
    let span_s = (times.last().unwrap() - times.first().unwrap()) as f32 / 1000.0;
    let rate = (times.len() - 1) as f32 / span_s;
    println!(
        "telemetry: {} frames over {span_s:.1} s, {rate:.2} Hz",
        times.len()
    );
    assert!(rate >= 2.0, "telemetry at {rate:.2} Hz");
    let running_after_noise = log
        .iter()
        .any(|l| l.contains("rx TELEMETRY") && l.contains(" running ") && l.contains("bad CRC 1"));
    assert!(running_after_noise, "the noisy STOP stopped the robot");
    let (_, last) = session.telemetry().unwrap();
    assert_ne!(last.state & operator::message::state::STOPPED, 0);
    assert_eq!((last.v_left, last.v_right), (0, 0));
    assert_eq!(last.speed_permille, 900, "the speed scale was not taken");

    // The placement: at rest, the firmware's pose (in the uploaded path's
    // frame) is where the robot truly is in the room, and its e the e of
    // the room's circle. Unplaced, both would be some 500 mm off.
    let truth = report.trace.samples.last().expect("no SIP recorded");
    let room = fuzzy_sim::parse_path("circle:0,1500,1500").unwrap();
    let true_e = fuzzy_runtime::path::PathTracker::new(room.as_slice())
        .error(truth.pose.point())
        .e_mm;
    let off = (last.x_mm as f32 - truth.pose.x).hypot(last.y_mm as f32 - truth.pose.y);
    let turn = (f32::from(last.heading_cdeg) / 100.0 - truth.pose.theta().to_degrees() + 540.0)
        .rem_euclid(360.0)
        - 180.0;
    println!(
        "placed: the firmware says ({}, {}) mm at {:.2}°, e {} mm; the robot is at ({:.1}, {:.1}) mm at {:.2}°, e {true_e:.1} mm: {off:.1} mm and {turn:.2}° apart",
        last.x_mm,
        last.y_mm,
        f32::from(last.heading_cdeg) / 100.0,
        last.e_mm,
        truth.pose.x,
        truth.pose.y,
        truth.pose.theta().to_degrees(),
    );
    assert!(off < 10.0 && turn.abs() < 1.0, "the placement did not take");
    assert!(
        (f32::from(last.e_mm) - true_e).abs() < 10.0,
        "the firmware's e is not the room's"
    );

    // The robot's account: it moved, then every VEL2 heard is (0, 0).
    let cmds: Vec<[i32; 2]> = report.trace.samples.iter().map(|s| s.cmd).collect();
    let last_moving = cmds
        .iter()
        .rposition(|c| *c != [0, 0])
        .expect("the robot never moved");
    let still = cmds.len() - 1 - last_moving;
    // From the STOP to the run's end, less a period for the STOP's step.
    let stopped_s = (report.trace.samples.len() as f32 * 0.1) - stop_sent as f32 / 1000.0;
    println!(
        "robot: {} SIPs recorded, the last with motion at {:.1} s, {still} at VEL2(0, 0) after it",
        cmds.len(),
        report.trace.samples[last_moving].t_s
    );
    assert!(
        still as f32 * 0.1 >= stopped_s - 1.5,
        "{still} SIPs at rest after the STOP, {stopped_s:.1} s before the end"
    );
}

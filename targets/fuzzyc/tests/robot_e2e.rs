//! End to end on loopback: `fuzzyc robot` and a client built from the
//! runtime's link state machine connect, read SIPs, drive a VEL2 square and
//! close; with 10% of the robot's bytes corrupted (in bursts, a packet at a
//! time, as line noise does) they still do, and the decoder counts what it
//! dropped; when SIPs stop, the client's watchdog
//! stops the robot within 0.6 s.

mod support;

use std::process::{Child, Command};
use std::time::{Duration, Instant};

use fuzzy_runtime::host::{Driver, connect_tcp};
use fuzzy_runtime::p2os::{Command as P2os, LinkConfig, LinkEvent, Odometry, P3DX, Sip, Vel2};

struct Robot {
    child: Child,
    addr: String,
}

impl Drop for Robot {
    fn drop(&mut self) {
        let _ = Command::new("kill")
            .args(["-CONT", &self.child.id().to_string()])
            .status();
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn robot(extra: &[&str]) -> Robot {
    let (child, addr) = support::spawn_robot(extra);
    Robot { child, addr }
}

fn connect(r: &Robot) -> Driver<std::net::TcpStream> {
    let deadline = Instant::now() + Duration::from_secs(10);
    let stream = loop {
        match connect_tcp(&r.addr) {
            Ok(s) => break s,
            Err(_) if Instant::now() < deadline => std::thread::sleep(Duration::from_millis(50)),
            Err(e) => panic!("no robot at {}: {e}", r.addr),
        }
    };
    let mut d = Driver::new(stream, LinkConfig::default());
    d.connect(Duration::from_secs(15)).expect("the link opens");
    d
}

/// Drives for `ms` at the given wheel speeds, sending VEL2 every 100 ms;
/// returns the poses the SIPs reported.
fn drive(
    d: &mut Driver<std::net::TcpStream>,
    odo: &mut Odometry,
    l: i16,
    r: i16,
    ms: u64,
) -> Vec<(f32, f32, f32)> {
    let mut poses = Vec::new();
    let end = Instant::now() + Duration::from_millis(ms);
    let mut next = Instant::now();
    while Instant::now() < end {
        if Instant::now() >= next {
            d.send(&P2os::Vel2(Vel2::from_mm_s(
                l.into(),
                r.into(),
                P3DX.vel2_divisor,
            )))
            .unwrap();
            next += Duration::from_millis(100);
        }
        d.pump(|p| {
            if let Ok(sip) = Sip::decode(p) {
                let pose = odo.update(&sip);
                poses.push((pose.x_mm, pose.y_mm, pose.theta));
            }
        })
        .unwrap();
    }
    poses
}

/// A square of four 2 s sides at 200 mm/s, each followed by a left turn.
fn square(d: &mut Driver<std::net::TcpStream>) -> Vec<(f32, f32, f32)> {
    let mut odo = Odometry::new(P3DX);
    let mut poses = drive(d, &mut odo, 0, 0, 500);
    // 90° at ±100 mm/s: (v_R − v_L)/b = 200/357 rad/s by (6), about 2.8 s.
    let turn_ms = (std::f32::consts::FRAC_PI_2 / (200.0 / P3DX.wheel_base_mm) * 1000.0) as u64;
    for _ in 0..4 {
        poses.extend(drive(d, &mut odo, 200, 200, 2000));
        poses.extend(drive(d, &mut odo, -100, 100, turn_ms));
    }
    poses.extend(drive(d, &mut odo, 0, 0, 1000));
    poses
}

fn extent(poses: &[(f32, f32, f32)]) -> (f32, f32) {
    let (mut x0, mut x1, mut y0, mut y1) = (f32::MAX, f32::MIN, f32::MAX, f32::MIN);
    for &(x, y, _) in poses {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    (x1 - x0, y1 - y0)
}

fn check_square(poses: &[(f32, f32, f32)]) {
    assert!(poses.len() > 150, "only {} SIPs in about 20 s", poses.len());
    let (w, h) = extent(poses);
    // Each side is up to 400 mm (200 mm/s for 2 s, less the acceleration ramps).
    assert!(
        w > 250.0 && h > 250.0 && w < 600.0 && h < 600.0,
        "not a square: {w} × {h} mm"
    );
    let (x0, y0, _) = poses[0];
    let (x1, y1, _) = *poses.last().unwrap();
    let gap = ((x1 - x0).powi(2) + (y1 - y0).powi(2)).sqrt();
    assert!(
        gap < 0.4 * w.max(h),
        "the square does not close: {gap} mm from the start"
    );
}

#[test]
fn connect_drive_a_vel2_square_and_close() {
    let r = robot(&[]);
    let mut d = connect(&r);
    let poses = square(&mut d);
    check_square(&poses);
    assert_eq!(d.decoder().stats().bad_checksum, 0);
    d.close().unwrap();
}

#[test]
fn with_10_percent_of_bytes_corrupted_it_still_connects_and_drives() {
    let r = robot(&["--corrupt-packets", "0.1"]);
    let mut d = connect(&r);
    let start = Instant::now();
    let poses = square(&mut d);
    let s = d.decoder().stats();
    // SIPs come every 100 ms: those that did not arrive intact were dropped,
    // by the decoder (bad checksum, length or truncation) or, when the burst
    // hit their header, while it hunted for the next `FA FB`.
    let expected = (start.elapsed().as_millis() / 100) as usize;
    let dropped = expected.saturating_sub(poses.len());
    println!(
        "{} of about {expected} SIPs used, {dropped} dropped; decoder: {s:?}",
        poses.len()
    );
    assert!(
        (expected / 20..=expected / 4).contains(&dropped),
        "{dropped} of {expected} dropped, not about 10%"
    );
    assert!(s.skipped_bytes > 0, "{s:?}");
    check_square(&poses);
    d.close().unwrap();
}

#[test]
fn when_sips_stop_the_watchdog_stops_the_robot_within_600_ms() {
    let r = robot(&[]);
    let mut d = connect(&r);
    let mut odo = Odometry::new(P3DX);
    drive(&mut d, &mut odo, 200, 200, 1000);
    // Wait for a SIP, note when it came, and freeze the robot right after it.
    let mut last_sip = None;
    while last_sip.is_none() {
        d.pump(|p| {
            if Sip::decode(p).is_ok() {
                last_sip = Some(Instant::now());
            }
        })
        .unwrap();
    }
    assert!(
        Command::new("kill")
            .args(["-STOP", &r.child.id().to_string()])
            .status()
            .unwrap()
            .success()
    );
    let frozen = Instant::now();
    let mut last_sip = last_sip.unwrap();
    let deadline = frozen + Duration::from_secs(3);
    let stopped_at = loop {
        assert!(Instant::now() < deadline, "no watchdog stop within 3 s");
        let events = d
            .pump(|p| {
                if Sip::decode(p).is_ok() {
                    last_sip = Instant::now();
                }
            })
            .unwrap();
        if events.contains(&LinkEvent::WatchdogStop) {
            break Instant::now();
        }
    };
    let silent = stopped_at.duration_since(last_sip);
    println!("STOP sent {} ms after the last SIP", silent.as_millis());
    assert!(silent <= Duration::from_millis(600), "{silent:?}");
}

#[test]
fn a_silent_client_neither_blocks_the_next_nor_holds_the_robot() {
    use std::io::Read;
    use std::net::TcpStream;
    // Before: a client that connected and said nothing blocked every later
    // one; they connected and got no byte, for ever.
    let r = robot(&["--idle-timeout", "1"]);
    let deadline = Instant::now() + Duration::from_secs(10);
    let mut silent = loop {
        match TcpStream::connect(&r.addr) {
            Ok(s) => break s,
            Err(_) if Instant::now() < deadline => std::thread::sleep(Duration::from_millis(50)),
            Err(e) => panic!("no robot at {}: {e}", r.addr),
        }
    };
    let connected = Instant::now();
    std::thread::sleep(Duration::from_millis(200));
    let asked = Instant::now();
    let mut second = TcpStream::connect(&r.addr).unwrap();
    second
        .set_read_timeout(Some(Duration::from_secs(3)))
        .unwrap();
    let mut answer = String::new();
    second
        .read_to_string(&mut answer)
        .expect("a clear answer and a closed connection");
    assert!(
        asked.elapsed() < Duration::from_millis(500),
        "{:?}",
        asked.elapsed()
    );
    assert!(
        answer.contains("busy: another client is connected"),
        "{answer}"
    );
    silent
        .set_read_timeout(Some(Duration::from_secs(5)))
        .unwrap();
    let mut told = String::new();
    silent.read_to_string(&mut told).unwrap();
    assert!(
        told.contains("no packet from this client for 1 s"),
        "{told}"
    );
    assert!(
        connected.elapsed() < Duration::from_secs(3),
        "{:?}",
        connected.elapsed()
    );
    // The robot is free again: a P2OS client connects and drives.
    let mut d = connect(&r);
    d.send(&P2os::Stop).unwrap();
    d.close().unwrap();
}

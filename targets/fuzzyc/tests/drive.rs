//! `fuzzyc drive` against `fuzzyc robot` on loopback: it follows the
//! circle as the pure simulation does, and a robot that dies mid-run ends
//! it with a clear message and a non-zero exit code. Every wait is bounded.

mod support;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use fuzzy_runtime::kinematics::Pose;
use fuzzy_sim::{Metrics, Motion, SimOptions, simulate};
use fuzzyc::evaluators::{Backend, Evaluator};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A `fuzzyc robot` on an ephemeral loopback port, killed on drop.
struct Robot {
    child: Child,
    addr: String,
}

impl Robot {
    fn start() -> Robot {
        let (child, addr) = support::spawn_robot(&[]);
        Robot { child, addr }
    }

    fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Drop for Robot {
    fn drop(&mut self) {
        self.kill();
    }
}

fn wait(child: &mut Child, limit: Duration) -> ExitStatus {
    let deadline = Instant::now() + limit;
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("fuzzyc drive did not stop within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn drive(addr: &str, seconds: &str, out: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_fuzzyc"))
        .args(["drive", "examples/p3dx-corrected.fz", "--tcp", addr])
        .args([
            "--path",
            "circle:0,2000,1500",
            "--seconds",
            seconds,
            "--out",
        ])
        .arg(out)
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start fuzzyc drive")
}

fn rms_from(stdout: &str) -> f32 {
    stdout
        .lines()
        .find(|l| l.starts_with("RMS |e| settled"))
        .and_then(|l| l.split_whitespace().nth(3))
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no RMS line in {stdout}"))
}

#[test]
fn drive_follows_the_circle_like_the_simulation() {
    let robot = Robot::start();
    let out = std::env::temp_dir().join(format!("fuzzy-drive-{}", std::process::id()));
    let mut child = drive(&robot.addr, "25", &out);
    let status = wait(&mut child, Duration::from_secs(60));
    let o = child.wait_with_output().unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(status.success(), "{stderr}");
    assert!(
        stderr.contains("time up after 25 s: STOP, ENABLE 0 and CLOSE sent to the robot"),
        "{stderr}"
    );
    assert!(
        stderr.contains("SIP 10.0 Hz") || stderr.contains("SIP  9."),
        "{stderr}"
    );
    let csv = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    assert!(csv.lines().count() > 200, "about 10 SIPs a second for 25 s");
    assert!(out.join("trajectory.svg").exists());
    let _ = std::fs::remove_dir_all(&out);
    // The same run in the simulator: the robot at the odometry origin
    // facing +x, 0.5 m outside the circle, on `fuzzyc robot`'s default
    // motion model.
    let src = std::fs::read_to_string(root().join("examples/p3dx-corrected.fz")).unwrap();
    let c = fuzzy_dsl::compile(&src).controller.unwrap();
    let path: fuzzy_sim::spec::OwnedPathSpec = fuzzy_runtime::path::PathSpec::Circle {
        center: (0.0, 2000.0),
        radius: 1500.0,
    };
    let opts = SimOptions {
        start: Pose::from_p2os(0.0, 0.0, 0.0),
        seconds: 25.0,
        motion: Motion::Simulator,
        ..SimOptions::default()
    };
    let sim = Metrics::of(&simulate(
        Evaluator::new(&c, Backend::Interp).unwrap(),
        &path,
        &opts,
    ));
    let rms = rms_from(&stdout);
    assert!(
        rms <= 1.5 * sim.rms_mm && rms > 0.5 * sim.rms_mm,
        "drive RMS {rms} mm, simulation {} mm",
        sim.rms_mm
    );
}

#[test]
fn killing_the_robot_stops_drive_with_a_clear_error() {
    let mut robot = Robot::start();
    let out = std::env::temp_dir().join(format!("fuzzy-drive-kill-{}", std::process::id()));
    let mut child = drive(&robot.addr, "60", &out);
    std::thread::sleep(Duration::from_secs(3));
    let killed = Instant::now();
    robot.kill();
    let status = wait(&mut child, Duration::from_secs(15));
    assert!(
        killed.elapsed() < Duration::from_secs(5),
        "stopped promptly"
    );
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(status.code(), Some(3), "{stderr}");
    assert!(
        stderr.contains("error: lost the link to the robot"),
        "{stderr}"
    );
    // What was logged before the loss is kept.
    assert!(out.join("trace.csv").exists(), "{stderr}");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_frozen_robot_is_told_what_was_sent_not_that_it_stopped() {
    // SIGSTOP: the socket stays open, so STOP, ENABLE 0 and CLOSE reach its
    // buffer, but the robot never reads them.
    let robot = Robot::start();
    let out = std::env::temp_dir().join(format!("fuzzy-drive-frozen-{}", std::process::id()));
    let mut child = drive(&robot.addr, "60", &out);
    let mut err = wait_for_status(&mut child);
    let frozen = Command::new("kill")
        .args(["-STOP", &robot.child.id().to_string()])
        .status()
        .unwrap();
    assert!(frozen.success());
    let status = wait(&mut child, Duration::from_secs(15));
    let mut rest = String::new();
    let _ = std::io::Read::read_to_string(&mut err, &mut rest);
    let _ = Command::new("kill")
        .args(["-CONT", &robot.child.id().to_string()])
        .status();
    assert_eq!(status.code(), Some(3), "{rest}");
    assert!(
        rest.contains(
            "STOP, ENABLE 0 and CLOSE sent to the robot; the robot had stopped answering"
        ),
        "{rest}"
    );
    assert!(rest.contains("whether it read them is not known"), "{rest}");
    assert!(!rest.contains("robot stopped"), "{rest}");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn drive_without_a_robot_fails_clearly() {
    // Bind and drop a listener: nothing listens on that port now.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let out = std::env::temp_dir().join(format!("fuzzy-drive-none-{}", std::process::id()));
    let mut child = drive(&format!("127.0.0.1:{port}"), "5", &out);
    let status = wait(&mut child, Duration::from_secs(15));
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("cannot connect to 127.0.0.1:"), "{stderr}");
}

fn drive_to(addr: &str, out: &Path) -> Child {
    drive(addr, "60", out)
}

/// Waits until `drive`'s log shows the run under way for a second: two
/// status lines (one a second when stderr is not a terminal).
fn wait_for_status(child: &mut Child) -> std::process::ChildStderr {
    use std::io::Read;
    let mut err = child.stderr.take().unwrap();
    let mut seen = Vec::new();
    let mut b = [0u8; 256];
    let deadline = Instant::now() + Duration::from_secs(20);
    while String::from_utf8_lossy(&seen).matches("SIP ").count() < 2 {
        assert!(Instant::now() < deadline, "no status line");
        let n = err.read(&mut b).unwrap();
        assert!(
            n > 0,
            "drive ended early: {}",
            String::from_utf8_lossy(&seen)
        );
        seen.extend_from_slice(&b[..n]);
    }
    err
}

#[test]
fn signals_stop_the_robot_and_keep_the_log() {
    use std::io::Read;
    // Before: SIGTERM and SIGHUP killed drive (143, 129) with no STOP sent
    // and no trace written; SIGINT came back about half the time as "lost
    // the link … Interrupted system call" (EINTR in a socket read), exit 3.
    // SIGINT is sent three times to catch that race.
    let signals = ["INT", "INT", "INT", "TERM", "HUP"];
    let runs: Vec<(Robot, Child, PathBuf, &str)> = signals
        .iter()
        .enumerate()
        .map(|(k, sig)| {
            let robot = Robot::start();
            let out =
                std::env::temp_dir().join(format!("fuzzy-drive-sig{k}-{}", std::process::id()));
            let child = drive_to(&robot.addr, &out);
            (robot, child, out, *sig)
        })
        .collect();
    for (robot, mut child, out, sig) in runs {
        let mut err = wait_for_status(&mut child);
        let ok = Command::new("kill")
            .args([&format!("-{sig}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(ok.success());
        let status = wait(&mut child, Duration::from_secs(10));
        let mut rest = String::new();
        let _ = err.read_to_string(&mut rest);
        assert_eq!(status.code(), Some(130), "SIG{sig}: {rest}");
        assert!(
            rest.contains("interrupted: STOP, ENABLE 0 and CLOSE sent to the robot"),
            "SIG{sig}: {rest}"
        );
        let csv = std::fs::read_to_string(out.join("trace.csv"))
            .unwrap_or_else(|e| panic!("SIG{sig}: no trace ({e}): {rest}"));
        assert!(csv.lines().count() > 5, "SIG{sig}: {csv}");
        let _ = std::fs::remove_dir_all(&out);
        drop(robot);
    }
}

#[test]
fn an_unusable_out_is_refused_before_connecting() {
    // Before: --out was first looked at after the whole run ("File exists"),
    // and the log was lost. Here nothing listens: a connection attempt
    // would end in exit 3, the check ends in exit 2 first.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let file = std::env::temp_dir().join(format!("fuzzy-drive-out-file-{}", std::process::id()));
    std::fs::write(&file, "a file, not a directory").unwrap();
    let mut child = drive(&format!("127.0.0.1:{port}"), "5", &file);
    let status = wait(&mut child, Duration::from_secs(15));
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("exists and is not a directory"), "{stderr}");
    assert!(!stderr.contains("connecting"), "{stderr}");
    let _ = std::fs::remove_file(&file);
}

#[test]
fn a_path_error_that_is_not_finite_stops_the_run() {
    use fuzzy_runtime::host::{Driver, connect_tcp};
    use fuzzy_runtime::p2os::LinkConfig;
    use fuzzyc::drive::{DriveError, DriveOptions, drive};
    // A path spec.rs would refuse, built by hand: e = +inf at once. Before:
    // the loop drove on it for the whole run and ended "time up".
    let server = fuzzy_sim::robot::serve_tcp("127.0.0.1:0", Default::default()).unwrap();
    let src = std::fs::read_to_string(root().join("examples/p3dx-corrected.fz")).unwrap();
    let c = fuzzy_dsl::compile(&src).controller.unwrap();
    let path: fuzzy_sim::spec::OwnedPathSpec = fuzzy_runtime::path::PathSpec::Circle {
        center: (3.0e38, 0.0),
        radius: 1500.0,
    };
    let mut d = Driver::new(
        connect_tcp(server.local_addr()).unwrap(),
        LinkConfig::default(),
    );
    let started = Instant::now();
    let stop = std::sync::atomic::AtomicBool::new(false);
    let opts = DriveOptions {
        seconds: 20.0,
        ..DriveOptions::default()
    };
    let report = drive(
        &mut d,
        Evaluator::new(&c, Backend::Interp).unwrap(),
        &path,
        &opts,
        &stop,
        |_| {},
    );
    assert!(
        started.elapsed() < Duration::from_secs(8),
        "{:?}",
        started.elapsed()
    );
    let Err(e @ DriveError::NotFinite { .. }) = &report.end else {
        panic!("{:?}", report.end);
    };
    assert!(
        e.to_string().contains("the path error is not finite"),
        "{e}"
    );
    assert!(report.stopped_cleanly);
    assert_eq!(report.trace.samples.len(), 1);
    assert_eq!(report.trace.samples[0].cmd, [0, 0]);
    server.shutdown();
}

#[test]
fn a_signal_during_the_handshake_stops_at_once() {
    // A "robot" that accepts and never answers: drive waits in the
    // handshake (10 s at most). Before: a signal there was not looked at
    // until the handshake gave up.
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap().to_string();
    let holder = std::thread::spawn(move || listener.accept().map(|(s, _)| s));
    let out = std::env::temp_dir().join(format!("fuzzy-drive-hs-{}", std::process::id()));
    let mut child = drive(&addr, "30", &out);
    let _held = holder.join().unwrap().unwrap();
    std::thread::sleep(Duration::from_millis(500));
    let sent = Instant::now();
    Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    let status = wait(&mut child, Duration::from_secs(15));
    assert!(
        sent.elapsed() < Duration::from_secs(2),
        "{:?}",
        sent.elapsed()
    );
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(status.code(), Some(130), "{stderr}");
    assert!(
        stderr.contains("interrupted before the run started"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

/// The tuned follower, three inputs (e, e′ and the path's curvature), over
/// TCP against `fuzzyc robot` on its default (the simulator's) motion
/// model: 0.5 m outside the 1.5 m circle, it settles and stays within
/// 10 mm RMS, as in `fuzzyc sim`.
#[test]
fn the_tuned_follower_stays_on_the_circle_over_tcp() {
    let robot = Robot::start();
    let out = std::env::temp_dir().join(format!("fuzzy-drive-tuned-{}", std::process::id()));
    let mut child = Command::new(env!("CARGO_BIN_EXE_fuzzyc"))
        .args(["drive", "examples/p3dx-tuned.fz", "--tcp", &robot.addr])
        .args(["--path", "circle:0,2000,1500", "--seconds", "40", "--out"])
        .arg(&out)
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start fuzzyc drive");
    let status = wait(&mut child, Duration::from_secs(80));
    let o = child.wait_with_output().unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(status.success(), "{stderr}");
    let _ = std::fs::remove_dir_all(&out);
    println!("{stdout}");
    let settling = stdout
        .lines()
        .find(|l| l.starts_with("settling time"))
        .unwrap_or_else(|| panic!("no settling line in {stdout}"));
    assert!(!settling.contains("not settled"), "{stdout}");
    let rms = rms_from(&stdout);
    assert!(rms <= 10.0, "RMS {rms} mm over TCP: {stdout}");
}

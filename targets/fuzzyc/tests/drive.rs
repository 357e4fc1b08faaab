//! `fuzzyc drive` against `fuzzyc robot` on loopback: it follows the
//! circle as the pure simulation does, and a robot that dies mid-run ends
//! it with a clear message and a non-zero exit code. Every wait is bounded.

mod support;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use fuzzy_runtime::kinematics::Pose;
use fuzzy_sim::{Metrics, SimOptions, simulate};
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
        stderr.contains("time up after 25 s: robot stopped"),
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
    // facing +x, 0.5 m outside the circle.
    let src = std::fs::read_to_string(root().join("examples/p3dx-corrected.fz")).unwrap();
    let c = fuzzy_dsl::compile(&src).controller.unwrap();
    let path: fuzzy_sim::spec::OwnedPathSpec = fuzzy_runtime::path::PathSpec::Circle {
        center: (0.0, 2000.0),
        radius: 1500.0,
    };
    let opts = SimOptions {
        start: Pose::from_p2os(0.0, 0.0, 0.0),
        seconds: 25.0,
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

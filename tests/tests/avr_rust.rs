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
//! loop computes on the host for the same SIP bytes, and the controller's
//! inputs and outputs the AVR reports on USART1 the host's.
//!
//! Prints flash, RAM, the stack's high-water mark and the cycles of each
//! part of a control step (`cargo test -p fuzzy-tests --test avr_rust --
//! --nocapture`; the numbers of `docs/benchmarks.md`).

mod emu;

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use fuzzy_runtime::control::{ControlLoop, Event, PathFollower, StepClock};
use fuzzy_runtime::kinematics::Pose;
use fuzzy_runtime::p2os::{Decoder, P3DX, Packet};
use fuzzy_runtime::path::{PathSpec, PathTracker};
use fuzzy_sim::closed_loop::{Sample, SimOptions, Trace, simulate};
use fuzzy_sim::robot::{ServeOptions, SimConfig, serve_tcp_with};
use fuzzy_sim::{Metrics, Motion, parse_path};

// The firmware's controller: Table 1 with its cell (Z, N) corrected.
fuzzy_macros::fuzzy!(
    file = "../examples/p3dx-corrected.fz",
    strategy = table,
    module = p3dx
);

/// The firmware's path, profile and SIP period (in the odometry frame).
#[path = "../../examples/firmware/follower/src/params.rs"]
mod params;

/// The path in the room, as `fuzzyc sim --path` takes it.
const PATH: &str = "circle:0,1500,1500";

/// Robot time compared with the simulation, s.
const SECONDS: f32 = 24.0;

/// How long the harness runs the AVR, s: the handshake and the first SIP
/// come before the robot moves.
const RUN_SECONDS: f32 = 27.0;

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

/// The firmware workspace.
fn avr_dir() -> PathBuf {
    emu::root().join("examples/firmware-avr")
}

/// Fails naming how to install `what` unless `ok`.
fn require(ok: bool, what: &str, install: &str) {
    assert!(
        ok,
        "{what} is missing: {install} (scripts/test.sh does this before the tests)"
    );
}

/// Builds the AVR firmware (release) with the nightly toolchain; its ELF.
fn build_firmware() -> PathBuf {
    let rustup = Command::new("rustup").args(["toolchain", "list"]).output();
    require(
        rustup.as_ref().is_ok_and(|o| {
            String::from_utf8_lossy(&o.stdout)
                .lines()
                .any(|l| l.starts_with("nightly"))
        }),
        "the nightly Rust toolchain",
        "rustup toolchain install nightly --component rust-src",
    );
    let components = Command::new("rustup")
        .args(["component", "list", "--toolchain", "nightly", "--installed"])
        .output()
        .unwrap();
    require(
        String::from_utf8_lossy(&components.stdout)
            .lines()
            .any(|l| l.trim() == "rust-src"),
        "nightly's rust-src component (core is built from source for avr-none)",
        "rustup component add rust-src --toolchain nightly",
    );
    emu::tool("avr-gcc", "gcc-avr");
    require(
        Path::new("/usr/lib/avr/lib/avr51/crtatmega1284p.o").exists(),
        "avr-libc's start-up code for the ATmega1284P",
        "apt-get install avr-libc",
    );
    let mut cmd = Command::new("timeout");
    cmd.args([
        "1200",
        "rustup",
        "run",
        "nightly",
        "cargo",
        "build",
        "--release",
    ])
    .current_dir(avr_dir());
    // The outer build's settings are not the firmware's.
    for v in [
        "CARGO",
        "CARGO_TARGET_DIR",
        "CARGO_BUILD_TARGET",
        "RUSTC",
        "RUSTDOC",
        "RUSTC_WRAPPER",
        "RUSTFLAGS",
        "CARGO_ENCODED_RUSTFLAGS",
        "CARGO_BUILD_RUSTFLAGS",
        "RUSTUP_TOOLCHAIN",
    ] {
        cmd.env_remove(v);
    }
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "building examples/firmware-avr failed (exit {:?}; 124 is the 20 min timeout):\n{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    let elf = avr_dir().join("target/avr-none/release/follower-avr.elf");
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

/// One step as the host computes it, or as the firmware reports it on
/// USART1: the controller's inputs `[e, e′]` and outputs `[v_L, v_R]`.
type Io = ([i32; 2], [i32; 2]);

/// The VEL2 payloads and the controller's inputs and outputs of the host
/// run of the runtime's control loop, as the firmware runs it, on the
/// robot's bytes `rx`.
fn host_steps(rx: &[u8]) -> (Vec<Vec<u8>>, Vec<Io>) {
    let follower = PathFollower::new(p3dx::Fixed, params::PATH, params::PROFILE);
    let mut control = ControlLoop::new(follower, StepClock::Period(params::SIP_PERIOD_MS));
    let (mut vel2s, mut io) = (Vec::new(), Vec::new());
    control
        .feed(rx, 0, |event| {
            if let Event::Step { vel2, step, .. } = event {
                vel2s.push(Packet::parse(vel2).unwrap().payload().to_vec());
                io.push((step.inputs, step.raw_wheels));
            }
            Ok::<(), ()>(())
        })
        .unwrap();
    (vel2s, io)
}

/// The firmware's status frames on USART1 (`A5 0A`, bad checksums, dropped
/// bytes, then e, e′, v_L, v_R as `i16`): each step's inputs and outputs.
fn reported_steps(op: &[u8]) -> Vec<Io> {
    op.chunks_exact(12)
        .map(|f| {
            assert_eq!(&f[..2], &[0xA5, 10], "a status frame out of step: {f:02X?}");
            let v = |k: usize| i32::from(i16::from_le_bytes([f[4 + 2 * k], f[5 + 2 * k]]));
            ([v(0), v(1)], [v(2), v(3)])
        })
        .collect()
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
    let mut child = Running(
        Command::new(&harness)
            .args(["-m", "atmega1284p", "-r"])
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
    let deadline = Duration::from_secs_f32(RUN_SECONDS + 30.0);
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
        "usart1.bad_checksum",
        "usart1.dropped",
        "usart0.dropped",
    ] {
        assert_eq!(report.get(key), 0.0, "{key}:\n{text}");
    }
    // Every VEL2 the AVR sent is the one the host runs of the control loop
    // computes for the same SIPs (a SIP that came as the run ended may be
    // left unanswered).
    let rx = std::fs::read(dir.join("line.rx")).unwrap();
    let tx = std::fs::read(dir.join("line.tx")).unwrap();
    let op = std::fs::read(dir.join("line.op")).unwrap();
    let ((want, host_io), got, avr_io) = (host_steps(&rx), sent_vel2(&tx), reported_steps(&op));
    assert!(
        got.len() <= want.len() && want.len() - got.len() <= 1,
        "{} VEL2 sent, {} computed on the host",
        got.len(),
        want.len()
    );
    let inputs_differ = (0..avr_io.len().min(host_io.len()))
        .filter(|&k| avr_io[k].0 != host_io[k].0)
        .count();
    let outputs_differ: Vec<usize> = (0..avr_io.len().min(host_io.len()))
        .filter(|&k| avr_io[k].0 == host_io[k].0 && avr_io[k].1 != host_io[k].1)
        .collect();
    println!(
        "{} steps reported; controller inputs differ from the host's at {inputs_differ}; \
         outputs differ for equal inputs at {}",
        avr_io.len(),
        outputs_differ.len()
    );
    for &k in outputs_differ.iter().take(5) {
        println!(
            "  step {k}: inputs {:?}, AVR {:?}, host {:?}",
            avr_io[k].0, avr_io[k].1, host_io[k].1
        );
    }
    if let Some(k) = (0..avr_io.len().min(host_io.len())).find(|&k| avr_io[k] != host_io[k]) {
        println!(
            "  first difference, step {k}: AVR {:?}, host {:?}",
            avr_io[k], host_io[k]
        );
    }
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
    // A hiccup of the host (two cores, shared) is caught up at once; a lag
    // near the SIP period would mean simavr cannot keep up with 16 MHz.
    assert!(lag < 100.0, "simavr fell {lag} ms behind real time");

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
    let sim = simulate(
        p3dx::Fixed,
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

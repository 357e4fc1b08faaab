//! The paper's embedded controller (`examples/firmware/follower`) against
//! the host loop, on a recorded SIP byte stream.
//!
//! The recording `examples/firmware/data/sips.bin` is what the virtual
//! Pioneer 3-DX (`fuzzy_sim::robot::VirtualRobot`) sent over 60 s while
//! the host loop below drove it along the circle of
//! `examples/firmware/follower/src/params.rs`, with one byte in a thousand
//! corrupted on the wire. Regenerate it with `scripts/record-sips.sh`
//! (`BLESS_SIPS=1` on `recorded_stream_is_current`; the variable blesses
//! this recording only).
//!
//! The firmware runs under qemu on the LM3S6965 (Cortex-M3) and the micro:bit
//! (Cortex-M0), reads the recording through `embedded_io::Read`, writes VEL2
//! through `embedded_io::Write`; its bytes must equal the host loop's.

mod emu;

use emu::Machine;
use fuzzy_runtime::control::{ControlLoop, Event, PathFollower, StepClock};
use fuzzy_runtime::p2os::Command;
use fuzzy_sim::robot::{Faults, SimConfig, VirtualRobot};

#[path = "../../examples/firmware/follower/src/params.rs"]
mod params;

// The firmware's controller: Table 1 with its cell (Z, N) corrected.
fuzzy_macros::fuzzy!(
    file = "../examples/p3dx-corrected.fz",
    strategy = table,
    module = p3dx
);

/// Seconds of recording.
const SECONDS: u32 = 60;

fn recording_path() -> std::path::PathBuf {
    emu::firmware_dir().join("data/sips.bin")
}

/// The host loop: the runtime's one control loop body, as the firmware
/// runs it, over bytes from the robot; VEL2 packets appended to `out`.
struct HostLoop {
    control: ControlLoop<'static, p3dx::Fixed>,
    last_e: f32,
}

impl HostLoop {
    fn new() -> Self {
        let follower = PathFollower::new(p3dx::Fixed, params::PATH, params::PROFILE);
        Self {
            control: ControlLoop::new(follower, StepClock::Period(params::SIP_PERIOD_MS)),
            last_e: f32::NAN,
        }
    }

    fn feed(&mut self, bytes: &[u8], out: &mut Vec<u8>) {
        let last_e = &mut self.last_e;
        self.control
            .feed(bytes, 0, |event| {
                if let Event::Step { step, vel2, .. } = event {
                    out.extend_from_slice(vel2);
                    *last_e = step.error.e_mm;
                }
                Ok::<(), ()>(())
            })
            .unwrap();
    }

    fn steps(&self) -> u32 {
        self.control.counters().steps
    }
}

/// Drives the virtual robot with the host loop for `SECONDS`: returns what
/// the robot sent (handshake replies and SIPs), the VEL2 bytes sent back,
/// and the final e.
fn record() -> (Vec<u8>, Vec<u8>, f32) {
    let mut robot = VirtualRobot::new(SimConfig {
        faults: Faults {
            corrupt_byte: 0.001,
            ..Faults::default()
        },
        ..SimConfig::default()
    });
    let mut sent = Vec::new();
    let mut buf = [0u8; 32];
    let mut now = 0;
    for cmd in [
        Command::Pulse,
        Command::Sync1,
        Command::Sync2,
        Command::Open,
        Command::Enable(true),
    ] {
        sent.extend(robot.tick(now));
        let n = cmd.encode(&mut buf).unwrap();
        robot.feed(&buf[..n]);
        now += 10;
    }
    let mut host = HostLoop::new();
    let mut vel2 = Vec::new();
    let end = now + SECONDS * 1000;
    while now < end {
        let bytes = robot.tick(now);
        sent.extend_from_slice(&bytes);
        let mut reply = Vec::new();
        host.feed(&bytes, &mut reply);
        robot.feed(&reply);
        vel2.extend(reply);
        now += params::SIP_PERIOD_MS;
    }
    (sent, vel2, host.last_e)
}

fn host_vel2(stream: &[u8]) -> (Vec<u8>, u32) {
    let mut host = HostLoop::new();
    let mut out = Vec::new();
    host.feed(stream, &mut out);
    let steps = host.steps();
    (out, steps)
}

#[test]
fn recorded_stream_is_current() {
    let (stream, vel2, last_e) = record();
    // The recording is a run worth replaying: the robot converged.
    assert!(last_e.abs() < 100.0, "e = {last_e} mm after {SECONDS} s");
    let (replayed, steps) = host_vel2(&stream);
    assert_eq!(replayed, vel2, "the host loop is not deterministic");
    assert!(steps > SECONDS * 9, "{steps} steps");
    let path = recording_path();
    if std::env::var_os("BLESS_SIPS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &stream).unwrap();
    }
    let committed = std::fs::read(&path).unwrap_or_default();
    assert!(
        committed == stream,
        "{} is out of date ({} bytes, now {}): run scripts/record-sips.sh",
        path.display(),
        committed.len(),
        stream.len()
    );
    println!(
        "{} bytes, {steps} SIPs, final e = {last_e:.1} mm",
        stream.len()
    );
}

fn firmware_equals_host(machine: Machine) {
    let stream = std::fs::read(recording_path()).expect("examples/firmware/data/sips.bin");
    let (want, steps) = host_vel2(&stream);
    let elf = emu::firmware_elf(machine, "follower");
    let dir =
        std::env::temp_dir().join(format!("fuzzy-follower-{}-{machine:?}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("sips.bin"), &stream).unwrap();
    let out = emu::run_qemu(machine, &elf, &[], &dir);
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let got = std::fs::read(dir.join("vel2.bin")).expect("the firmware wrote no vel2.bin");
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        text.contains(&format!("bytes in {} sips {steps} ", stream.len())),
        "{machine:?}: {text}"
    );
    assert_eq!(got.len(), want.len(), "{machine:?}: VEL2 byte count");
    if let Some(k) = got.iter().zip(&want).position(|(a, b)| a != b) {
        panic!(
            "{machine:?}: VEL2 bytes differ from the host loop's at byte {k} (packet {})",
            k / 9
        );
    }
    println!("{machine:?}: {}", text.trim());
}

#[test]
fn cortex_m3_firmware_vel2_equals_the_host_loop() {
    firmware_equals_host(Machine::Lm3s6965);
}

#[test]
fn cortex_m0_firmware_vel2_equals_the_host_loop() {
    firmware_equals_host(Machine::Microbit);
}

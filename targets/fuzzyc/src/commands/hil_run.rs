//! One closed-loop run of firmware on an emulated chip against the virtual
//! robot, as a library: [`run`] serves the robot on a free loopback port,
//! writes the firmware's `hil.cfg`, starts the chip's emulator (killed on
//! every way out), waits for the firmware to answer its SIPs and leave, and
//! turns the robot's record of its true states into the simulator's
//! [`Trace`], so that [`fuzzy_sim::Metrics`] mean the same as for
//! `fuzzyc sim`.

use std::fmt;
use std::io::Read;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread;
use std::time::{Duration, Instant};

use fuzzy_runtime::kinematics::{Pose, Wheels};
use fuzzy_runtime::p2os::P3DX;
use fuzzy_runtime::path::{ErrorRate, PathSpec, PathTracker, Point};
use fuzzy_sim::robot::{RobotLinkState, SimConfig, SipRecord, serve_tcp};
use fuzzy_sim::spec::OwnedPathSpec;
use fuzzy_sim::{Motion, Sample, Setpoint, Trace};

use super::hil_chip::Chip;

/// The SIP period of the virtual robot, ms: one control step each.
pub const SIP_PERIOD_MS: u32 = 100;

/// Wall time allowed beyond the run's length for the emulator to start,
/// the handshake (up to 10 tries of 1 s) and leaving, s.
pub const SLACK_S: f32 = 25.0;

/// The most points of a polyline the firmware holds.
pub const MAX_POINTS: usize = 64;

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct HilOptions {
    /// The chip and its emulator.
    pub chip: Chip,
    /// The firmware's ELF.
    pub firmware: PathBuf,
    /// The path, in the room's frame (as `fuzzyc sim` takes it).
    pub path: OwnedPathSpec,
    /// The robot's start pose in the room.
    pub start: Pose,
    /// How the virtual robot's wheels follow VEL2.
    pub motion: Motion,
    /// Robot time to run, s: the firmware answers this many seconds' SIPs.
    pub seconds: f32,
    /// The operator link on the chip's second UART, served by the emulator
    /// on this TCP address for `fuzzyc operator --tcp` (or a
    /// [`fuzzy_runtime::operator::Console`]) to connect to; the robot
    /// then waits for an authenticated START. `None`: no operator, the
    /// firmware follows the path at once.
    pub operator: Option<SocketAddr>,
}

/// The firmware's summary line (`hil: CHIP done: key=value …`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FirmwareSummary {
    /// Control steps taken (SIPs used).
    pub sips: u32,
    /// VEL2 packets sent.
    pub vel2: u32,
    /// VEL2 the link refused (its SIP watchdog had tripped).
    pub refused: u32,
    /// SIPs held after SETO.
    pub held: u32,
    /// SIPs that did not decode.
    pub bad_sips: u32,
    /// Packets dropped for a bad checksum.
    pub bad_checksums: u32,
    /// Bytes skipped between packets.
    pub skipped_bytes: u32,
    /// Bytes lost because the receive ring was full.
    pub rx_overruns: u32,
    /// The firmware's clock at the end, ms.
    pub ms: u32,
}

impl FirmwareSummary {
    /// The summary in the firmware's output, if it printed one.
    pub fn find(output: &str) -> Option<Self> {
        let line = output
            .lines()
            .rev()
            .find(|l| l.starts_with("hil: ") && l.contains(" done: "))?;
        let mut s = Self::default();
        for word in line.split_whitespace() {
            let Some((key, value)) = word.split_once('=') else {
                continue;
            };
            let Ok(v) = value.parse() else { continue };
            match key {
                "sips" => s.sips = v,
                "vel2" => s.vel2 = v,
                "refused" => s.refused = v,
                "held" => s.held = v,
                "bad_sips" => s.bad_sips = v,
                "bad_checksums" => s.bad_checksums = v,
                "skipped_bytes" => s.skipped_bytes = v,
                "rx_overruns" => s.rx_overruns = v,
                "ms" => s.ms = v,
                _ => {}
            }
        }
        Some(s)
    }
}

/// What a run did.
#[derive(Debug, Clone)]
pub struct HilReport {
    /// The robot's true trajectory, one sample per SIP from the first SIP
    /// after OPEN, at most [`HilOptions::seconds`] long; e from the true
    /// pose, as `fuzzyc sim` has it.
    pub trace: Trace,
    /// SIPs the robot sent.
    pub sips_sent: u32,
    /// VEL2 commands the robot received.
    pub vel2_heard: u32,
    /// Packets from the firmware the robot dropped for a bad checksum.
    pub robot_bad_checksums: u32,
    /// The firmware's own counters.
    pub firmware: FirmwareSummary,
    /// What the firmware printed over semihosting.
    pub output: String,
    /// Wall time of the run, s.
    pub wall_s: f32,
}

/// Why a run could not be made.
#[derive(Debug)]
pub enum HilError {
    /// The emulator is not on `PATH`.
    NoEmulator {
        /// The program.
        program: &'static str,
        /// Its Debian package.
        package: &'static str,
    },
    /// The firmware's ELF is not there.
    NoFirmware {
        /// Where it was looked for.
        path: PathBuf,
        /// The command that builds it.
        build: String,
    },
    /// A polyline has more points than the firmware holds.
    TooManyPoints(usize),
    /// An operator link asked of a chip with a single UART.
    NoOperatorUart(Chip),
    /// The virtual robot could not listen.
    Serve(std::io::Error),
    /// The run's directory or `hil.cfg` could not be written.
    Io(PathBuf, std::io::Error),
    /// The emulator could not be started.
    Launch(&'static str, std::io::Error),
    /// The emulator ran past the run's length and its slack.
    Timeout {
        /// The limit, s.
        seconds: f32,
        /// What the firmware printed.
        output: String,
    },
    /// The emulator exited with an error.
    Failed {
        /// Its status.
        status: ExitStatus,
        /// What the firmware printed.
        output: String,
        /// What the emulator printed on stderr.
        stderr: String,
    },
    /// The firmware never opened the robot.
    NoRun {
        /// What the firmware printed.
        output: String,
    },
}

impl fmt::Display for HilError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let printed = |o: &str| {
            if o.trim().is_empty() {
                "; the firmware printed nothing".to_string()
            } else {
                format!("; the firmware printed:\n{}", o.trim_end())
            }
        };
        match self {
            Self::NoEmulator { program, package } => write!(
                f,
                "`{program}` is not on PATH: install the Debian package `{package}` \
                 (apt-get install {package})"
            ),
            Self::NoFirmware { path, build } => write!(
                f,
                "no firmware at {}: build it with `{build}` (from the repository's root), \
                 or give --firmware ELF",
                path.display()
            ),
            Self::TooManyPoints(n) => write!(
                f,
                "the path has {n} points; the firmware holds at most {MAX_POINTS}"
            ),
            Self::NoOperatorUart(chip) => write!(
                f,
                "the {} has a single UART (the robot's): no operator link; use --chip lm3s6965",
                chip.name()
            ),
            Self::Serve(e) => write!(f, "cannot serve the virtual robot on loopback: {e}"),
            Self::Io(p, e) => write!(f, "{}: {e}", p.display()),
            Self::Launch(p, e) => write!(f, "cannot start `{p}`: {e}"),
            Self::Timeout { seconds, output } => write!(
                f,
                "the emulator ran for {seconds:.0} s without finishing: killed{}",
                printed(output)
            ),
            Self::Failed {
                status,
                output,
                stderr,
            } => {
                write!(f, "the emulator exited with {status}{}", printed(output))?;
                if !stderr.trim().is_empty() {
                    write!(f, "\nits stderr:\n{}", stderr.trim_end())?;
                }
                Ok(())
            }
            Self::NoRun { output } => write!(
                f,
                "the firmware never opened the robot (no SIP was sent){}",
                printed(output)
            ),
        }
    }
}

impl std::error::Error for HilError {}

/// The path in the robot's odometry frame: the robot starts at `start` in
/// the room and its odometry at (0, 0) facing +x, so a room point p is
/// R(−θ₀)(p − start) there.
pub fn odometry_path(path: &OwnedPathSpec, start: Pose) -> OwnedPathSpec {
    let (s, c) = start.theta().sin_cos();
    let to = |(x, y): Point| {
        let (dx, dy) = (x - start.x, y - start.y);
        (c * dx + s * dy, -s * dx + c * dy)
    };
    match path {
        PathSpec::Circle { center, radius } => PathSpec::Circle {
            center: to(*center),
            radius: *radius,
        },
        PathSpec::Ellipse { focus1, focus2, k } => PathSpec::Ellipse {
            focus1: to(*focus1),
            focus2: to(*focus2),
            k: *k,
        },
        PathSpec::Polyline { points, closed } => PathSpec::Polyline {
            points: points.iter().copied().map(to).collect(),
            closed: *closed,
        },
        PathSpec::Arcs { points, closed } => PathSpec::Arcs {
            points: points.iter().copied().map(to).collect(),
            closed: *closed,
        },
    }
}

/// The firmware's `hil.cfg` (examples/firmware/follower/src/config.rs):
/// `path` in the odometry frame, `steps`, and `operator on` with an
/// operator link.
pub fn config_text(
    odometry_path: &OwnedPathSpec,
    steps: u32,
    operator: bool,
) -> Result<String, HilError> {
    let pts = |points: &[Point], closed: bool| {
        let mut s = String::from(if closed { "closed" } else { "open" });
        for (x, y) in points {
            s.push_str(&format!(" {x} {y}"));
        }
        s
    };
    if odometry_path.points().len() > MAX_POINTS {
        return Err(HilError::TooManyPoints(odometry_path.points().len()));
    }
    let path = match odometry_path {
        PathSpec::Circle {
            center: (x, y),
            radius,
        } => format!("circle {x} {y} {radius}"),
        PathSpec::Ellipse {
            focus1: (x1, y1),
            focus2: (x2, y2),
            k,
        } => format!("ellipse {x1} {y1} {x2} {y2} {k}"),
        PathSpec::Polyline { points, closed } => format!("polyline {}", pts(points, *closed)),
        PathSpec::Arcs { points, closed } => format!("arcs {}", pts(points, *closed)),
    };
    Ok(format!(
        "# written by fuzzyc hil: the path in the odometry frame (mm), the SIPs to answer\n\
         path {path}\nsteps {steps}\noperator {}\n",
        if operator { "on" } else { "off" }
    ))
}

/// The simulator's trace of a robot's record: time from the first record,
/// e from the true pose on `path` (room frame), e′ (8) over the records'
/// spacing, the commanded and actual wheel speeds; at most `seconds` long,
/// and ending at the first sample past the end of an open path, as a run of
/// the simulator does.
pub fn trace_of(records: &[SipRecord], path: &OwnedPathSpec, seconds: f32) -> Trace {
    let mut tracker = PathTracker::new(path.as_slice());
    let mut rate = ErrorRate::new();
    let b = P3DX.wheel_base_mm;
    let t0 = records.first().map_or(0, |r| r.t_ms);
    let mut last_ms = t0;
    let mut samples = Vec::with_capacity(records.len());
    for r in records {
        let t_s = r.t_ms.wrapping_sub(t0) as f32 / 1000.0;
        if t_s > seconds + 1e-3 {
            break;
        }
        let error = tracker.error(r.world.point());
        let dt = r.t_ms.wrapping_sub(last_ms);
        let de = rate.update(error.e_mm, dt as f32 / 1000.0);
        last_ms = r.t_ms;
        let w = match r.setpoint {
            Setpoint::Wheels(w) => w,
            Setpoint::TransRot {
                vel_mm_s,
                rot_deg_s,
            } => {
                let half = rot_deg_s.to_radians() * b / 2.0;
                Wheels::new(vel_mm_s - half, vel_mm_s + half)
            }
        };
        let cmd = [w.left.round() as i32, w.right.round() as i32];
        samples.push(Sample {
            t_s,
            pose: r.world,
            e_mm: error.e_mm,
            de_mm_s: de,
            raw: cmd,
            cmd,
            wheels: r.wheels,
            segment: error.segment,
            finished: error.finished,
        });
        if error.finished {
            // As the simulator's run, the trace ends where an open path does.
            break;
        }
    }
    Trace {
        path: path.clone(),
        samples,
        period_s: SIP_PERIOD_MS as f32 / 1000.0,
    }
}

/// `program` on `PATH`, if it is there.
pub fn find_on_path(program: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(program))
        .find(|p| p.is_file())
}

/// The emulator, killed and reaped when dropped, whatever ended the run.
struct Emulator(Child);

impl Drop for Emulator {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// The run's directory (`hil.cfg`), removed when dropped.
struct RunDir(PathBuf);

impl RunDir {
    fn new() -> Result<Self, HilError> {
        static NEXT: AtomicU32 = AtomicU32::new(0);
        let dir = std::env::temp_dir().join(format!(
            "fuzzyc-hil-{}-{}",
            std::process::id(),
            NEXT.fetch_add(1, Ordering::SeqCst)
        ));
        std::fs::create_dir_all(&dir).map_err(|e| HilError::Io(dir.clone(), e))?;
        Ok(Self(dir))
    }
}

impl Drop for RunDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Collects a pipe's text on a thread of its own.
fn collect(mut pipe: impl Read + Send + 'static) -> Arc<Mutex<String>> {
    let text = Arc::new(Mutex::new(String::new()));
    let sink = text.clone();
    thread::spawn(move || {
        let mut buf = [0u8; 1024];
        while let Ok(n) = pipe.read(&mut buf) {
            if n == 0 {
                break;
            }
            sink.lock()
                .unwrap_or_else(PoisonError::into_inner)
                .push_str(&String::from_utf8_lossy(&buf[..n]));
        }
    });
    text
}

fn text_of(t: &Mutex<String>) -> String {
    t.lock().unwrap_or_else(PoisonError::into_inner).clone()
}

/// Runs `opts`: `progress` hears a line now and then (the firmware's
/// lines, and one per 5 s of robot time).
pub fn run(opts: &HilOptions, progress: &mut dyn FnMut(&str)) -> Result<HilReport, HilError> {
    let launch_probe = opts.chip.launch(&opts.firmware, ([127, 0, 0, 1], 0).into());
    if find_on_path(launch_probe.program).is_none() {
        return Err(HilError::NoEmulator {
            program: launch_probe.program,
            package: launch_probe.package,
        });
    }
    let firmware = std::fs::canonicalize(&opts.firmware).map_err(|_| HilError::NoFirmware {
        path: opts.firmware.clone(),
        build: opts.chip.build_command(),
    })?;
    let steps = (opts.seconds * 1000.0 / SIP_PERIOD_MS as f32)
        .round()
        .max(1.0) as u32;
    if opts.operator.is_some() && !opts.chip.has_operator_uart() {
        return Err(HilError::NoOperatorUart(opts.chip));
    }
    let config = config_text(
        &odometry_path(&opts.path, opts.start),
        steps,
        opts.operator.is_some(),
    )?;
    let dir = RunDir::new()?;
    let cfg = dir.0.join("hil.cfg");
    std::fs::write(&cfg, config).map_err(|e| HilError::Io(cfg.clone(), e))?;

    let robot = SimConfig {
        motion: opts.motion,
        start: opts.start,
        sip_period_ms: SIP_PERIOD_MS,
        ..SimConfig::default()
    };
    let server = serve_tcp("127.0.0.1:0", robot).map_err(HilError::Serve)?;
    server.with_robot(|r| r.record_sips(true));
    let launch = opts
        .chip
        .launch_with_operator(&firmware, server.local_addr(), opts.operator);
    let started = Instant::now();
    let child = Command::new(launch.program)
        .args(&launch.args)
        .current_dir(&dir.0)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| HilError::Launch(launch.program, e))?;
    let mut emulator = Emulator(child);
    let stdout = emulator.0.stdout.take().map(collect).unwrap_or_default();
    let stderr = emulator.0.stderr.take().map(collect).unwrap_or_default();

    let limit_s = opts.seconds + SLACK_S;
    let mut records: Vec<SipRecord> = Vec::new();
    let (mut lines_told, mut next_report_s) = (0, 5.0f32);
    // e for the progress lines, along the records as they come (a
    // polyline's segment advances with them).
    let (mut tracker, mut tracked) = (PathTracker::new(opts.path.as_slice()), 0);
    let mut e_now = f32::NAN;
    let status = loop {
        let exited = emulator.0.try_wait().ok().flatten();
        let (more, state) = server.with_robot(|r| (r.take_record(), r.state()));
        records.extend(more);
        for r in &records[tracked..] {
            e_now = tracker.error(r.world.point()).e_mm;
        }
        tracked = records.len();
        let out = text_of(&stdout);
        for line in out.lines().skip(lines_told) {
            progress(&format!("firmware: {line}"));
            lines_told += 1;
        }
        if let (Some(first), Some(last)) = (records.first(), records.last()) {
            let t = last.t_ms.wrapping_sub(first.t_ms) as f32 / 1000.0;
            if t + 1e-3 >= next_report_s && state == RobotLinkState::Open {
                progress(&format!(
                    "t {t:5.1} s of {:.0}: {} SIPs sent, {} VEL2 received, e {e_now:+.0} mm",
                    opts.seconds,
                    server.with_robot(|r| r.sips_sent()),
                    server.with_robot(|r| r.vel2_heard()),
                ));
                next_report_s += 5.0;
            }
        }
        if let Some(status) = exited {
            break status;
        }
        if started.elapsed().as_secs_f32() > limit_s {
            return Err(HilError::Timeout {
                seconds: limit_s,
                output: text_of(&stdout),
            });
        }
        thread::sleep(Duration::from_millis(50));
    };
    // The pipes close with the emulator; give the readers a moment.
    let wall_s = started.elapsed().as_secs_f32();
    thread::sleep(Duration::from_millis(50));
    records.extend(server.with_robot(|r| r.take_record()));
    let (sips_sent, vel2_heard, robot_bad_checksums) = server.with_robot(|r| {
        (
            r.sips_sent(),
            r.vel2_heard(),
            r.decoder_stats().bad_checksum,
        )
    });
    drop(server);
    let output = text_of(&stdout);
    if !status.success() {
        return Err(HilError::Failed {
            status,
            output,
            stderr: text_of(&stderr),
        });
    }
    if records.is_empty() {
        return Err(HilError::NoRun { output });
    }
    let firmware = FirmwareSummary::find(&output).unwrap_or_default();
    Ok(HilReport {
        trace: trace_of(&records, &opts.path, opts.seconds),
        sips_sent,
        vel2_heard,
        robot_bad_checksums,
        firmware,
        output,
        wall_s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_path_goes_into_the_odometry_frame_of_the_start() {
        // Start at (0, −500) facing +x: the circle centred (0, 1500) is
        // centred (0, 2000) in odometry.
        let c = PathSpec::Circle {
            center: (0.0, 1500.0),
            radius: 1500.0,
        };
        let o = odometry_path(&c, Pose::from_p2os(0.0, -500.0, 0.0));
        let PathSpec::Circle { center, radius } = o else {
            panic!("{o:?}")
        };
        assert!((center.0).abs() < 1e-3 && (center.1 - 2000.0).abs() < 1e-3);
        assert_eq!(radius, 1500.0);
        // Facing +y at (100, 0): the room point (100, 50) is 50 mm ahead.
        let p = PathSpec::Polyline {
            points: vec![(100.0, 50.0), (0.0, 0.0)],
            closed: false,
        };
        let o = odometry_path(&p, Pose::from_p2os(100.0, 0.0, std::f32::consts::FRAC_PI_2));
        let q = o.points();
        assert!((q[0].0 - 50.0).abs() < 1e-3 && q[0].1.abs() < 1e-3, "{q:?}");
        assert!(
            (q[1].0).abs() < 1e-3 && (q[1].1 - 100.0).abs() < 1e-3,
            "{q:?}"
        );
    }

    #[test]
    fn the_config_text_names_the_path_and_the_steps() {
        let p = PathSpec::Polyline {
            points: vec![(0.0, 0.0), (2000.0, -0.5)],
            closed: true,
        };
        let t = config_text(&p, 300, false).unwrap();
        assert!(t.contains("\npath polyline closed 0 0 2000 -0.5\n"), "{t}");
        assert!(t.ends_with("steps 300\noperator off\n"), "{t}");
        let t = config_text(&p, 300, true).unwrap();
        assert!(t.ends_with("operator on\n"), "{t}");
        let many = PathSpec::Polyline {
            points: vec![(0.0, 0.0); MAX_POINTS + 1],
            closed: false,
        };
        assert!(matches!(
            config_text(&many, 1, false),
            Err(HilError::TooManyPoints(65))
        ));
    }

    #[test]
    fn the_summary_line_is_read_by_its_keys() {
        let out = "hil: LM3S6965 open at 144 ms\n\
                   hil: LM3S6965 done: sips=50 vel2=49 refused=1 held=2 bad_sips=0 \
                   bad_checksums=3 skipped_bytes=7 rx_overruns=0 ms=5331\n";
        let s = FirmwareSummary::find(out).unwrap();
        assert_eq!((s.sips, s.vel2, s.refused, s.held), (50, 49, 1, 2));
        assert_eq!((s.bad_checksums, s.skipped_bytes, s.ms), (3, 7, 5331));
        assert_eq!(FirmwareSummary::find("hil: open\n"), None);
    }
}

//! `fuzzyc robot`: a virtual Pioneer 3-DX speaking P2OS, for `fuzzyc drive`
//! and any other P2OS client.

use std::process::ExitCode;

use fuzzy_runtime::kinematics::Pose;
use fuzzy_sim::robot::{ServeOptions, SimConfig, VirtualRobot, serve_tcp_with};

use clap::Args;

use crate::failure::Failure;
use crate::values;

/// `fuzzyc robot`
#[derive(Debug, Args)]
pub struct RobotArgs {
    /// Address to listen on (loopback by default, port 8101 as the Pioneer simulators).
    #[arg(long, default_value = "127.0.0.1:8101", value_name = "HOST:PORT")]
    pub tcp: String,
    /// Serve on a new pseudo-terminal instead of TCP; its device path is printed.
    #[arg(long, conflicts_with = "tcp")]
    pub pty: bool,
    /// The rectangular room, `WIDTH,HEIGHT` in mm (the sonars see its walls).
    #[arg(long, value_name = "W,H", allow_hyphen_values = true, value_parser = values::room)]
    pub room: Option<(f32, f32)>,
    /// Start pose `x,y,theta`: mm, mm, degrees from the x-axis (P2OS convention).
    #[arg(long, value_name = "X,Y,THETA", allow_hyphen_values = true, value_parser = values::start)]
    pub start: Option<Pose>,
    /// How the wheels follow VEL2 (`--motion`).
    #[command(flatten)]
    pub motion: values::MotionOpt,
    /// Add seeded wheel-speed noise.
    #[arg(long, value_name = "SEED")]
    pub noise_seed: Option<u64>,
    /// Standard deviation of that noise, mm/s (0 to 3000).
    #[arg(long, default_value_t = 5.0, value_name = "MM_S", value_parser = values::noise_mm_s, allow_hyphen_values = true)]
    pub noise_mm_s: f32,
    /// Fault injection: the probability that each byte sent is dropped.
    #[arg(long, default_value_t = 0.0, value_name = "P", allow_hyphen_values = true, value_parser = values::probability)]
    pub drop: f32,
    /// Fault injection: the probability that each byte sent has a bit flipped.
    #[arg(long, default_value_t = 0.0, value_name = "P", allow_hyphen_values = true, value_parser = values::probability)]
    pub corrupt: f32,
    /// Fault injection: the probability that a whole packet sent is corrupted
    /// (every byte with a bit flipped), as a burst of line noise.
    #[arg(long, default_value_t = 0.0, value_name = "P", allow_hyphen_values = true, value_parser = values::probability)]
    pub corrupt_packets: f32,
    /// Drop a TCP client that sends no packet for this long, s (the robot's
    /// watchdog has stopped its wheels after 2 s; a live client sends at
    /// least a PULSE a second).
    #[arg(long, default_value_t = 5.0, value_name = "S", value_parser = values::seconds, allow_hyphen_values = true)]
    pub idle_timeout: f32,
    /// Fault injection: latency added to every byte sent, ms (at most 10000).
    #[arg(long, default_value_t = 0, value_name = "MS", value_parser = clap::value_parser!(u32).range(0..=10_000))]
    pub delay_ms: u32,
}

/// Runs `fuzzyc robot`.
pub fn run(args: &RobotArgs) -> Result<ExitCode, Failure> {
    let mut config = SimConfig {
        motion: args.motion.model(),
        ..SimConfig::default()
    };
    if let Some((width, height)) = args.room {
        config.room.width_mm = width;
        config.room.height_mm = height;
    }
    config.start = args.start.unwrap_or_else(|| {
        Pose::from_p2os(config.room.width_mm / 2.0, config.room.height_mm / 2.0, 0.0)
    });
    if let Some(seed) = args.noise_seed {
        config.noise.seed = seed;
        config.noise.wheel_sigma_mm_s = args.noise_mm_s;
    }
    config.faults.drop_byte = args.drop;
    config.faults.corrupt_byte = args.corrupt;
    config.faults.corrupt_burst = args.corrupt_packets;
    config.faults.delay_ms = args.delay_ms;
    if args.pty {
        return serve_pty(config);
    }
    let options = ServeOptions {
        idle_timeout: std::time::Duration::from_secs_f32(args.idle_timeout),
        ..ServeOptions::default()
    };
    let server = serve_tcp_with(args.tcp.as_str(), config.clone(), options)
        .map_err(|e| Failure::Serve(format!("cannot listen on {}: {e}", args.tcp)))?;
    eprintln!(
        "virtual Pioneer 3-DX listening on {} ({} motion, room {} × {} mm, start x = {} mm, y = {} mm); Ctrl-C stops it",
        server.local_addr(),
        config.motion,
        config.room.width_mm,
        config.room.height_mm,
        config.start.x,
        config.start.y,
    );
    server.wait();
    Ok(ExitCode::SUCCESS)
}

/// Serves the robot on a new pseudo-terminal: a serial client opens the
/// printed device as it would the robot's RS-232 port.
fn serve_pty(config: SimConfig) -> Result<ExitCode, Failure> {
    use std::io::{Read, Write};
    use std::sync::mpsc;
    use std::time::{Duration, Instant};

    use nix::pty::openpty;
    use nix::sys::termios::{SetArg, cfmakeraw, tcgetattr, tcsetattr};

    let fail = |what: &str, e: nix::Error| Failure::Serve(format!("cannot {what}: {e}"));
    let pty = openpty(None, None).map_err(|e| fail("open a pseudo-terminal", e))?;
    // Raw mode on the client's side: no echo, no line editing, 8-bit bytes.
    let mut t = tcgetattr(&pty.slave).map_err(|e| fail("read the terminal settings", e))?;
    cfmakeraw(&mut t);
    tcsetattr(&pty.slave, SetArg::TCSANOW, &t).map_err(|e| fail("set raw mode", e))?;
    let path = nix::unistd::ttyname(&pty.slave).map_err(|e| fail("name the pseudo-terminal", e))?;
    eprintln!(
        "virtual Pioneer 3-DX on {} (open it as a serial port, any baud rate); Ctrl-C stops it",
        path.display()
    );
    // Keep the client side open ourselves, so the master never sees a hang-up
    // between clients.
    let _slave = pty.slave;
    let mut master = std::fs::File::from(pty.master);
    let mut reader = master
        .try_clone()
        .map_err(|e| Failure::Io(path.clone(), e))?;
    let (tx, rx) = mpsc::channel::<Vec<u8>>();
    std::thread::spawn(move || {
        let mut buf = [0u8; 256];
        while let Ok(n) = reader.read(&mut buf) {
            if n == 0 || tx.send(buf[..n].to_vec()).is_err() {
                break;
            }
        }
    });
    let mut robot = VirtualRobot::new(config);
    let start = Instant::now();
    loop {
        match rx.recv_timeout(Duration::from_millis(10)) {
            Ok(bytes) => robot.feed(&bytes),
            Err(mpsc::RecvTimeoutError::Timeout) => {}
            Err(mpsc::RecvTimeoutError::Disconnected) => break,
        }
        let out = robot.tick(start.elapsed().as_millis() as u32);
        if !out.is_empty() {
            master
                .write_all(&out)
                .map_err(|e| Failure::Io(path.clone(), e))?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

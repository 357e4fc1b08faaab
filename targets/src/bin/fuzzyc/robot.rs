//! `fuzzyc robot`: a virtual Pioneer 3-DX speaking P2OS, for `fuzzyc drive`
//! and any other P2OS client.

use std::process::ExitCode;

use fuzzy_runtime::kinematics::Pose;
use fuzzy_runtime::sim::{SimConfig, VirtualRobot, serve_tcp};

use crate::cli::RobotArgs;
use crate::load::Failure;

fn numbers(s: &str, n: usize, what: &str) -> Result<Vec<f32>, Failure> {
    let v: Vec<f32> = s
        .split(',')
        .map(|x| x.trim().parse::<f32>().ok().filter(|v| v.is_finite()))
        .collect::<Option<_>>()
        .ok_or_else(|| {
            Failure::Usage(format!(
                "{what}: `{s}` is not {n} numbers separated by commas"
            ))
        })?;
    if v.len() != n {
        return Err(Failure::Usage(format!(
            "{what}: expected {n} numbers, got {}",
            v.len()
        )));
    }
    Ok(v)
}

/// Runs `fuzzyc robot`.
pub fn run(args: &RobotArgs) -> Result<ExitCode, Failure> {
    let mut config = SimConfig::default();
    if let Some(room) = &args.room {
        let v = numbers(room, 2, "--room")?;
        if v[0] <= 0.0 || v[1] <= 0.0 {
            return Err(Failure::Usage(
                "--room: width and height must be above zero".into(),
            ));
        }
        config.room.width_mm = v[0];
        config.room.height_mm = v[1];
    }
    if let Some(start) = &args.start {
        let v = numbers(start, 3, "--start")?;
        config.start = Pose::from_p2os(v[0], v[1], v[2].to_radians());
    } else {
        config.start =
            Pose::from_p2os(config.room.width_mm / 2.0, config.room.height_mm / 2.0, 0.0);
    }
    if let Some(seed) = args.noise_seed {
        config.noise.seed = seed;
        config.noise.wheel_sigma_mm_s = args.noise_mm_s;
    }
    for (p, what) in [
        (args.drop, "--drop"),
        (args.corrupt, "--corrupt"),
        (args.corrupt_packets, "--corrupt-packets"),
    ] {
        if !(0.0..=1.0).contains(&p) {
            return Err(Failure::Usage(format!(
                "{what}: {p} is not a probability (0 to 1)"
            )));
        }
    }
    config.faults.drop_byte = args.drop;
    config.faults.corrupt_byte = args.corrupt;
    config.faults.corrupt_burst = args.corrupt_packets;
    config.faults.delay_ms = args.delay_ms;
    if args.pty {
        return serve_pty(config);
    }
    let server = serve_tcp(args.tcp.as_str(), config.clone())
        .map_err(|e| Failure::Usage(format!("cannot listen on {}: {e}", args.tcp)))?;
    eprintln!(
        "virtual Pioneer 3-DX listening on {} (room {} × {} mm, start x = {} mm, y = {} mm); Ctrl-C stops it",
        server.local_addr(),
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

    let fail = |what: &str, e: nix::Error| Failure::Usage(format!("cannot {what}: {e}"));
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

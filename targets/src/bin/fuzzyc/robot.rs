//! `fuzzyc robot`: a virtual Pioneer 3-DX speaking P2OS, for `fuzzyc drive`
//! and any other P2OS client.

use std::process::ExitCode;

use fuzzy_runtime::kinematics::Pose;
use fuzzy_runtime::sim::{SimConfig, serve_tcp};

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

//! Shared by the emulator tests: finding tools (a missing one fails the test
//! and names the Debian package), building the firmware workspace under
//! `examples/firmware/` for the Cortex-M targets, running a binary under
//! `qemu-system-arm`, and the paper's controller and its plans.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::OnceLock;
use std::time::Duration;

use fuzzy_targets::lower::{self, LowerOptions, Plan, Strategy};

/// The golden input list, the same file the firmware compiles.
#[path = "../../../examples/firmware/golden/src/inputs.rs"]
pub mod inputs;

/// The repository root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// The firmware workspace.
pub fn firmware_dir() -> PathBuf {
    root().join("examples/firmware")
}

/// The path of `name` on `PATH`; panics naming `package` when it is missing.
pub fn tool(name: &str, package: &str) -> PathBuf {
    let found = Command::new("sh")
        .arg("-c")
        .arg(format!("command -v {name}"))
        .output()
        .unwrap();
    assert!(
        found.status.success(),
        "`{name}` is missing: install the Debian package `{package}` \
         (scripts/test.sh does: apt-get install {package})"
    );
    PathBuf::from(String::from_utf8(found.stdout).unwrap().trim())
}

/// The paper's controller.
pub fn paper() -> fuzzy_dsl::ir::Controller {
    fuzzy_dsl::compile(&std::fs::read_to_string(root().join("examples/p3dx.fz")).unwrap())
        .controller
        .expect("examples/p3dx.fz has errors")
}

/// The paper's controller lowered with `strategy`.
pub fn plan(strategy: Strategy) -> Plan {
    lower::lower(
        &paper(),
        &LowerOptions {
            strategy: Some(strategy),
            ..LowerOptions::default()
        },
    )
    .unwrap()
}

/// A Cortex-M machine qemu emulates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Machine {
    /// LM3S6965 evaluation board, Cortex-M3, `thumbv7m-none-eabi`.
    Lm3s6965,
    /// BBC micro:bit, nRF51822, Cortex-M0, `thumbv6m-none-eabi`.
    Microbit,
}

impl Machine {
    /// Both machines.
    pub const ALL: [Machine; 2] = [Machine::Lm3s6965, Machine::Microbit];

    /// The Rust target.
    pub fn target(self) -> &'static str {
        match self {
            Machine::Lm3s6965 => "thumbv7m-none-eabi",
            Machine::Microbit => "thumbv6m-none-eabi",
        }
    }

    /// qemu's `-cpu` and `-machine`.
    pub fn qemu_args(self) -> [&'static str; 4] {
        match self {
            Machine::Lm3s6965 => ["-cpu", "cortex-m3", "-machine", "lm3s6965evb"],
            Machine::Microbit => ["-cpu", "cortex-m0", "-machine", "microbit"],
        }
    }
}

/// Where the firmware workspace builds (its own target directory).
pub fn firmware_target_dir() -> PathBuf {
    firmware_dir().join("target")
}

/// Builds every firmware binary, release, for both Cortex-M targets, once
/// per test process. Panics with cargo's output on failure.
pub fn build_firmware() {
    static BUILT: OnceLock<Result<(), String>> = OnceLock::new();
    let r = BUILT.get_or_init(|| {
        let rustup = Command::new("rustup")
            .args(["target", "list", "--installed"])
            .output();
        if let Ok(o) = rustup {
            let have = String::from_utf8_lossy(&o.stdout).into_owned();
            for m in Machine::ALL {
                if !have.lines().any(|l| l.trim() == m.target()) {
                    return Err(format!(
                        "the Rust target `{0}` is missing: rustup target add {0} \
                         (scripts/test.sh does)",
                        m.target()
                    ));
                }
            }
        }
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let mut cmd = Command::new(cargo);
        cmd.current_dir(firmware_dir())
            .args(["build", "--release", "--bins"]);
        for m in Machine::ALL {
            cmd.args(["--target", m.target()]);
        }
        // The outer build's settings are not the firmware's.
        for v in [
            "CARGO_TARGET_DIR",
            "CARGO_BUILD_TARGET",
            "RUSTFLAGS",
            "CARGO_ENCODED_RUSTFLAGS",
            "CARGO_BUILD_RUSTFLAGS",
        ] {
            cmd.env_remove(v);
        }
        cmd.env("CARGO_TARGET_DIR", firmware_target_dir());
        let out = cmd.output().map_err(|e| format!("cannot run cargo: {e}"))?;
        if out.status.success() {
            Ok(())
        } else {
            Err(format!(
                "building examples/firmware failed:\n{}",
                String::from_utf8_lossy(&out.stderr)
            ))
        }
    });
    if let Err(e) = r {
        panic!("{e}");
    }
}

/// The ELF of firmware binary `bin` for `machine` (built first).
pub fn firmware_elf(machine: Machine, bin: &str) -> PathBuf {
    build_firmware();
    let p = firmware_target_dir()
        .join(machine.target())
        .join("release")
        .join(bin);
    assert!(p.exists(), "{} was not built", p.display());
    p
}

/// Runs `elf` on `machine` with semihosting (host files readable), at most
/// 60 s; `extra` goes before `-kernel`. Returns qemu's output; panics if
/// it timed out or failed.
pub fn run_qemu(machine: Machine, elf: &Path, extra: &[&str], cwd: &Path) -> Output {
    let qemu = tool("qemu-system-arm", "qemu-system-arm");
    let out = Command::new("timeout")
        .arg(Duration::from_secs(60).as_secs().to_string())
        .arg(qemu)
        .args(machine.qemu_args())
        .args([
            "-nographic",
            "-monitor",
            "none",
            "-serial",
            "none",
            "-semihosting-config",
            "enable=on,target=native",
        ])
        .args(extra)
        .arg("-kernel")
        .arg(elf)
        .current_dir(cwd)
        .stdin(Stdio::null())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "qemu {machine:?} {} exited with {:?} (124 is the 60 s timeout)\nstdout:\n{}\nstderr:\n{}",
        elf.display(),
        out.status.code(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

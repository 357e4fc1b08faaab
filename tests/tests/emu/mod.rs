//! Shared by the emulator tests: finding tools (a missing one fails the test
//! and names the Debian package), building the firmware workspace under
//! `examples/firmware/` for the Cortex-M targets, running a binary under
//! `qemu-system-arm`, the paper's controller and its plans, and (in
//! [`avr`]) the ATmega328P under simavr.

#![allow(dead_code)]

pub mod avr;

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

/// Fails naming how to install `what` unless `ok`.
pub fn require(ok: bool, what: &str, install: &str) {
    assert!(
        ok,
        "{what} is missing: {install} (scripts/test.sh does this before the tests)"
    );
}

/// Builds `examples/firmware-avr` (release) with the nightly toolchain and
/// `args` after `cargo build --release`, for a part whose avr-libc
/// start-up code is `crt` (under `/usr/lib/avr/lib/`); `what` names the
/// build in a failure. Fails naming what to install when nightly, its
/// `rust-src` or avr-gcc and the start-up code are missing. Returns the
/// directory of the ELFs.
pub fn build_avr_rust(crt: &str, args: &[&str], what: &str) -> PathBuf {
    let toolchains = Command::new("rustup").args(["toolchain", "list"]).output();
    require(
        toolchains.as_ref().is_ok_and(|o| {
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
    tool("avr-gcc", "gcc-avr");
    require(
        Path::new("/usr/lib/avr/lib").join(crt).exists(),
        &format!("avr-libc's start-up code {crt}"),
        "apt-get install avr-libc",
    );
    let dir = root().join("examples/firmware-avr");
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
    .args(args)
    .current_dir(&dir);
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
        "building {what} failed (exit {:?}; 124 is the 20 min timeout):\n{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    dir.join("target/avr-none/release")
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

/// How a per-input count (cycles, instructions) spreads over the golden
/// input list.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Spread {
    /// The smallest count.
    pub min: u64,
    /// The largest count.
    pub max: u64,
    /// The index in the input list of the first input with the smallest count.
    pub min_at: usize,
    /// The index in the input list of the first input with the largest count.
    pub max_at: usize,
    /// How many different counts there are.
    pub distinct: usize,
    /// How many counts there are.
    pub n: usize,
}

impl Spread {
    /// The spread of `counts`, one per input of the list (in its order).
    pub fn of(counts: &[u64]) -> Self {
        assert!(!counts.is_empty(), "no counts");
        let min = *counts.iter().min().unwrap();
        let max = *counts.iter().max().unwrap();
        let distinct: std::collections::BTreeSet<_> = counts.iter().collect();
        Spread {
            min,
            max,
            min_at: counts.iter().position(|&c| c == min).unwrap(),
            max_at: counts.iter().position(|&c| c == max).unwrap(),
            distinct: distinct.len(),
            n: counts.len(),
        }
    }

    /// Every count is the same.
    pub fn is_constant(&self) -> bool {
        self.min == self.max
    }

    /// The one count, or a panic naming `what` and the inputs at both ends.
    pub fn assert_constant(&self, what: &str) -> u64 {
        if !self.is_constant() {
            let at = |k: usize| inputs::Golden::new().nth(k).unwrap();
            panic!(
                "{what} are not constant: {self}; {} at input #{} {:?}, {} at input #{} {:?} \
                 (e, de)",
                self.min,
                self.min_at,
                at(self.min_at),
                self.max,
                self.max_at,
                at(self.max_at)
            );
        }
        self.min
    }
}

impl std::fmt::Display for Spread {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.is_constant() {
            write!(f, "{} on all {} inputs", self.min, self.n)
        } else {
            write!(
                f,
                "{}..={} ({} distinct values over {} inputs)",
                self.min, self.max, self.distinct, self.n
            )
        }
    }
}

/// The qemu TCG plugin of `scripts/bench/insn_count.c`, built once per test
/// process by the host `cc` into the test's temporary directory.
pub fn insn_count_plugin() -> PathBuf {
    static BUILT: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    let r = BUILT.get_or_init(|| {
        let cc = tool("cc", "gcc");
        let dir = std::env::temp_dir().join(format!("fuzzy-insn-count-{}", std::process::id()));
        std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
        let so = dir.join("insn_count.so");
        let out = Command::new(cc)
            .args([
                "-shared", "-fPIC", "-O2", "-Wall", "-Wextra", "-Werror", "-o",
            ])
            .arg(&so)
            .arg(root().join("scripts/bench/insn_count.c"))
            .output()
            .map_err(|e| format!("cannot run cc: {e}"))?;
        if out.status.success() {
            Ok(so)
        } else {
            Err(format!(
                "building the qemu plugin scripts/bench/insn_count.c failed:\n{}",
                String::from_utf8_lossy(&out.stderr)
            ))
        }
    });
    match r {
        Ok(p) => p.clone(),
        Err(e) => panic!("{e}"),
    }
}

/// The address of the symbol `name` in `elf` (`nm`).
pub fn symbol(elf: &Path, name: &str) -> u64 {
    let nm = tool("nm", "binutils");
    let out = Command::new(nm).arg(elf).output().unwrap();
    assert!(out.status.success(), "nm {} failed", elf.display());
    let text = String::from_utf8(out.stdout).unwrap();
    let addr = text
        .lines()
        .find_map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            (f.len() == 3 && f[2] == name).then(|| f[0].to_string())
        })
        .unwrap_or_else(|| panic!("no symbol {name} in {}", elf.display()));
    u64::from_str_radix(&addr, 16).unwrap()
}

/// Runs `elf` on `machine` under the instruction-counting plugin, which
/// counts the instructions executed from each call of the symbol `start` to
/// the next call of `end`; returns every interval's count, in order.
pub fn count_instructions(machine: Machine, elf: &Path, start: &str, end: &str) -> Vec<u64> {
    let plugin = insn_count_plugin();
    let log = plugin.with_file_name(format!("{machine:?}.plugin"));
    let _ = std::fs::remove_file(&log);
    let arg = format!(
        "{},start={:#x},end={:#x}",
        plugin.display(),
        symbol(elf, start),
        symbol(elf, end)
    );
    let log_arg = log.display().to_string();
    run_qemu(
        machine,
        elf,
        &["-plugin", &arg, "-d", "plugin", "-D", &log_arg],
        &firmware_dir(),
    );
    let text = std::fs::read_to_string(&log)
        .unwrap_or_else(|e| panic!("the plugin wrote no {}: {e}", log.display()));
    let counts: Vec<u64> = text
        .lines()
        .filter_map(|l| l.strip_prefix("interval "))
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(
        text.lines().any(|l| l.starts_with("total ")),
        "the plugin's log {} has no total: did qemu load it?\n{text}",
        log.display()
    );
    counts
}

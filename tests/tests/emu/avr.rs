//! The AVR under simavr: building the libsimavr harnesses with the host
//! `cc` (`tests/avr/harness.c`, an ATmega328P run to its end;
//! `tests/avr/hil_harness.c`, an AVR with two USARTs bridged to TCP in real
//! time),
//! running an ELF in the first, and measuring an object file with
//! `avr-size`.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Builds the harness into `dir`.
pub fn harness(dir: &Path) -> PathBuf {
    build_c("tests/avr/harness.c", &dir.join("harness"))
}

/// Builds the hardware-in-the-loop harness `tests/avr/hil_harness.c` (an
/// ATmega1284P or ATmega2560 whose USART0, and with `-o` its USART1, are
/// bridged to TCP, run in real time) into `dir`.
pub fn hil_harness(dir: &Path) -> PathBuf {
    build_c("tests/avr/hil_harness.c", &dir.join("hil_harness"))
}

/// Compiles the libsimavr program `src` (relative to the repository root)
/// with the host `cc` into `exe`.
fn build_c(src: &str, exe: &Path) -> PathBuf {
    let cc = super::tool("cc", "gcc");
    assert!(
        Path::new("/usr/include/simavr/sim_avr.h").exists(),
        "the simavr headers are missing: install the Debian package `libsimavr-dev` \
         (scripts/test.sh does: apt-get install libsimavr-dev)"
    );
    let out = Command::new(cc)
        .args([
            "-std=c99",
            "-D_DEFAULT_SOURCE",
            "-O2",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-o",
        ])
        .arg(exe)
        .arg(super::root().join(src))
        .arg("-lsimavr")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "building {src} failed (libsimavr-dev):\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    exe.to_path_buf()
}

/// Runs `elf` in the harness (at most 120 s): its exit code and stdout.
pub fn run(harness: &Path, elf: &Path) -> (i32, String) {
    let out = Command::new("timeout")
        .arg("120")
        .arg(harness)
        .arg(elf)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).unwrap(),
    )
}

/// What `avr-size` says of an object file or ELF, in bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Size {
    /// Code and read-only data (PROGMEM tables included).
    pub text: u64,
    /// Initialised data (in flash and copied to RAM).
    pub data: u64,
    /// Zeroed data.
    pub bss: u64,
}

impl Size {
    /// Flash: text + data.
    pub fn flash(&self) -> u64 {
        self.text + self.data
    }

    /// RAM: data + bss.
    pub fn ram(&self) -> u64 {
        self.data + self.bss
    }
}

/// `avr-size` (Berkeley format) of `file`.
pub fn size(file: &Path) -> Size {
    let avr_size = super::tool("avr-size", "binutils-avr");
    let out = Command::new(avr_size).arg(file).output().unwrap();
    assert!(
        out.status.success(),
        "avr-size {} failed:\n{}",
        file.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let row: Vec<u64> = text
        .lines()
        .nth(1)
        .unwrap_or_else(|| panic!("avr-size printed no sizes for {}:\n{text}", file.display()))
        .split_whitespace()
        .take(3)
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(row.len(), 3, "avr-size of {}:\n{text}", file.display());
    Size {
        text: row[0],
        data: row[1],
        bss: row[2],
    }
}

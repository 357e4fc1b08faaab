//! The chips `fuzzyc hil` runs firmware on. Each says how to start its
//! emulator, given the firmware's ELF and the robot's TCP address: the
//! chip's robot UART goes to that address, and the firmware's semihosting
//! (its `hil.cfg`, its summary line, its exit) to the host.
//!
//! A chip with another emulator (an AVR under simavr, say) is one more
//! variant here and a module of its own that builds its [`Launch`].

use std::ffi::OsString;
use std::net::SocketAddr;
use std::path::{Path, PathBuf};

use clap::ValueEnum;

/// A chip and its emulator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Chip {
    /// TI LM3S6965, Cortex-M3 (qemu's lm3s6965evb; UART0, thumbv7m-none-eabi).
    Lm3s6965,
    /// The BBC micro:bit's nRF51822, Cortex-M0 (qemu's microbit; UART0, thumbv6m-none-eabi).
    Microbit,
}

/// How to start an emulator: a program on `PATH` and its arguments, run in
/// the directory that holds `hil.cfg`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Launch {
    /// The program.
    pub program: &'static str,
    /// The Debian package that has it, for the error when it is missing.
    pub package: &'static str,
    /// Its arguments.
    pub args: Vec<OsString>,
}

impl Chip {
    /// Every chip.
    pub const ALL: [Chip; 2] = [Chip::Lm3s6965, Chip::Microbit];

    /// The chip's name as `--chip` takes it.
    pub fn name(self) -> &'static str {
        match self {
            Chip::Lm3s6965 => "lm3s6965",
            Chip::Microbit => "microbit",
        }
    }

    /// The chip, its core and its emulator, for messages.
    pub fn about(self) -> &'static str {
        match self {
            Chip::Lm3s6965 => "LM3S6965 (Cortex-M3) under qemu-system-arm -machine lm3s6965evb",
            Chip::Microbit => "nRF51822 (Cortex-M0) under qemu-system-arm -machine microbit",
        }
    }

    /// The Rust target the firmware is built for.
    pub fn rust_target(self) -> &'static str {
        match self {
            Chip::Lm3s6965 => "thumbv7m-none-eabi",
            Chip::Microbit => "thumbv6m-none-eabi",
        }
    }

    /// Where `cargo build --release` in `examples/firmware` puts the
    /// closed-loop firmware, relative to the repository's root.
    pub fn default_firmware(self) -> PathBuf {
        Path::new("examples/firmware/target")
            .join(self.rust_target())
            .join("release/hil")
    }

    /// The command that builds [`Chip::default_firmware`].
    pub fn build_command(self) -> String {
        format!(
            "(cd examples/firmware && cargo build --release --bin hil --target {})",
            self.rust_target()
        )
    }

    /// How to run `elf` with the robot's UART connected to `robot`.
    pub fn launch(self, elf: &Path, robot: SocketAddr) -> Launch {
        self.launch_with_operator(elf, robot, None)
    }

    /// Whether the chip has a second UART for the operator's radio (the
    /// LM3S6965's UART1; the micro:bit's nRF51 has one UART).
    pub fn has_operator_uart(self) -> bool {
        self == Chip::Lm3s6965
    }

    /// As [`Chip::launch`], and with `operator`, the second UART on a TCP
    /// server socket there (qemu listens and does not wait for a client)
    /// for `fuzzyc operator --tcp` to connect to.
    pub fn launch_with_operator(
        self,
        elf: &Path,
        robot: SocketAddr,
        operator: Option<SocketAddr>,
    ) -> Launch {
        match self {
            Chip::Lm3s6965 => qemu_arm("cortex-m3", "lm3s6965evb", elf, robot, operator),
            Chip::Microbit => qemu_arm("cortex-m0", "microbit", elf, robot, operator),
        }
    }
}

/// qemu-system-arm for a Cortex-M machine: its first UART on a TCP client
/// socket to the robot, no monitor, semihosting on (with the host's files
/// and stdout), the ELF as the kernel; with `operator`, its second UART on
/// a TCP server socket.
fn qemu_arm(
    cpu: &str,
    machine: &str,
    elf: &Path,
    robot: SocketAddr,
    operator: Option<SocketAddr>,
) -> Launch {
    let mut args: Vec<OsString> = [
        "-cpu",
        cpu,
        "-machine",
        machine,
        "-nographic",
        "-monitor",
        "none",
        "-serial",
    ]
    .into_iter()
    .map(OsString::from)
    .collect();
    args.push(format!("tcp:{robot},nodelay=on").into());
    if let Some(op) = operator {
        args.push("-serial".into());
        args.push(format!("tcp:{op},server=on,wait=off,nodelay=on").into());
    }
    args.extend(
        ["-semihosting-config", "enable=on,target=native", "-kernel"]
            .into_iter()
            .map(OsString::from),
    );
    args.push(elf.as_os_str().to_owned());
    Launch {
        program: "qemu-system-arm",
        package: "qemu-system-arm",
        args,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_chip_launches_qemu_with_its_machine_and_the_robot_on_its_uart() {
        let robot: SocketAddr = "127.0.0.1:4242".parse().unwrap();
        for chip in Chip::ALL {
            let l = chip.launch(Path::new("/fw/hil"), robot);
            assert_eq!(l.program, "qemu-system-arm");
            let args: Vec<String> = l
                .args
                .iter()
                .map(|a| a.to_string_lossy().into_owned())
                .collect();
            let machine = &args[args.iter().position(|a| a == "-machine").unwrap() + 1];
            assert_eq!(
                machine,
                if chip == Chip::Lm3s6965 {
                    "lm3s6965evb"
                } else {
                    "microbit"
                }
            );
            assert!(args.contains(&"tcp:127.0.0.1:4242,nodelay=on".to_string()));
            assert_eq!(args.last().unwrap(), "/fw/hil");
            assert!(chip.default_firmware().ends_with("release/hil"));
            assert_eq!(args.iter().filter(|a| *a == "-serial").count(), 1);
        }
        let op: SocketAddr = "127.0.0.1:9000".parse().unwrap();
        let l = Chip::Lm3s6965.launch_with_operator(Path::new("/fw/hil"), robot, Some(op));
        let args: Vec<String> = l
            .args
            .iter()
            .map(|a| a.to_string_lossy().into_owned())
            .collect();
        assert!(args.contains(&"tcp:127.0.0.1:9000,server=on,wait=off,nodelay=on".to_string()));
        assert!(Chip::Lm3s6965.has_operator_uart() && !Chip::Microbit.has_operator_uart());
    }
}

//! The paper's embedded controller on a Cortex-M, run under qemu: the UART
//! is stood in for by two host files opened over semihosting, `sips.bin`
//! (the robot's bytes, read through `embedded_io::Read`) and `vel2.bin`
//! (the VEL2 packets, written through `embedded_io::Write`), both in qemu's
//! working directory. On a board, pass the HAL's UART halves to
//! [`fuzzy_follower::Firmware::run`] instead.
//!
//! Prints a summary line and exits with code 0 (1 on an I/O error).
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln, nr, syscall};
use fuzzy_follower::{Firmware, params};
use panic_semihosting as _;

// Table 1 with its cell (e = Z, e′ = N) corrected: the printed table
// oscillates around the path (docs/paper.md).
fuzzy_macros::fuzzy!(
    file = "../../p3dx-corrected.fz",
    strategy = table,
    module = p3dx
);

/// A semihosting I/O failure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct HostIoError;

impl embedded_io::Error for HostIoError {
    fn kind(&self) -> embedded_io::ErrorKind {
        embedded_io::ErrorKind::Other
    }
}

/// A host file over semihosting, as a byte stream.
struct HostFile(usize);

impl HostFile {
    /// Opens `name` (NUL-terminated) with a semihosting `mode`.
    fn open(name: &str, mode: usize) -> Result<Self, HostIoError> {
        debug_assert!(name.ends_with('\0'));
        // SAFETY: SYS_OPEN reads `name.len() - 1` bytes and the NUL from a valid string.
        let fd = unsafe { syscall!(OPEN, name.as_ptr(), mode, name.len() - 1) } as isize;
        if fd < 0 {
            Err(HostIoError)
        } else {
            Ok(Self(fd as usize))
        }
    }
}

impl embedded_io::ErrorType for HostFile {
    type Error = HostIoError;
}

impl embedded_io::Read for HostFile {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, HostIoError> {
        // SAFETY: SYS_READ writes at most `buf.len()` bytes into `buf`.
        let left = unsafe { syscall!(READ, self.0, buf.as_mut_ptr(), buf.len()) };
        if left > buf.len() {
            return Err(HostIoError);
        }
        Ok(buf.len() - left)
    }
}

impl embedded_io::Write for HostFile {
    fn write(&mut self, buf: &[u8]) -> Result<usize, HostIoError> {
        // SAFETY: SYS_WRITE reads `buf.len()` bytes from `buf`.
        let left = unsafe { syscall!(WRITE, self.0, buf.as_ptr(), buf.len()) };
        if left > buf.len() {
            return Err(HostIoError);
        }
        Ok(buf.len() - left)
    }

    fn flush(&mut self) -> Result<(), HostIoError> {
        Ok(())
    }
}

impl Drop for HostFile {
    fn drop(&mut self) {
        // SAFETY: closes a handle this value owns.
        unsafe { syscall!(CLOSE, self.0) };
    }
}

fn run() -> Result<(), HostIoError> {
    let mut rx = HostFile::open("sips.bin\0", nr::open::R_BINARY)?;
    let mut tx = HostFile::open("vel2.bin\0", nr::open::W_TRUNC_BINARY)?;
    let mut fw = Firmware::new(p3dx::Fixed, params::PATH);
    let s = fw.run(&mut rx, &mut tx).map_err(|_| HostIoError)?;
    hprintln!(
        "bytes in {} sips {} bad sips {} bad checksums {} bytes out {}",
        s.bytes_in,
        s.steps,
        s.bad_sips,
        s.decoder.bad_checksum,
        s.bytes_out
    );
    Ok(())
}

#[entry]
fn main() -> ! {
    match run() {
        Ok(()) => debug::exit(debug::EXIT_SUCCESS),
        Err(_) => {
            hprintln!("semihosting I/O failed");
            debug::exit(debug::EXIT_FAILURE)
        }
    }
    loop {
        cortex_m::asm::nop();
    }
}

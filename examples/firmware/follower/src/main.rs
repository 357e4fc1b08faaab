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
use cortex_m_semihosting::{debug, hprintln, nr};
use fuzzy_follower::{Firmware, params};
use panic_semihosting as _;

mod host_file;

use host_file::{HostFile, HostIoError};

// Table 1 with its cell (e = Z, e′ = N) corrected: the printed table
// oscillates around the path (docs/paper.md).
fuzzy_macros::fuzzy!(
    file = "../../p3dx-corrected.fz",
    strategy = table,
    module = p3dx
);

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

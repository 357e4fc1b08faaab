//! The run both binaries share: the protocol of `tests/avr/golden.c`, the
//! C program the same harness (`tests/avr/harness.c`) times.
//!
//! GPIOR1 gets 1 before and 2 after each evaluation (the harness prints
//! the cycles between), GPIOR0 each output's two bytes, little-endian, and
//! GPIOR2 the exit code. The first interval has the same data movement and
//! no evaluation: the markers' and the copies' own cost, which the test
//! subtracts.

use core::ptr::{addr_of, addr_of_mut, read_volatile, write_volatile};

#[path = "../../../firmware/golden/src/inputs.rs"]
mod inputs;

/// GPIOR0: output bytes.
const GPIOR0: *mut u8 = 0x3E as *mut u8;
/// GPIOR1: interval markers.
const GPIOR1: *mut u8 = 0x4A as *mut u8;
/// GPIOR2: the exit code.
const GPIOR2: *mut u8 = 0x4B as *mut u8;

/// The inputs of the evaluation, read inside the interval (as the C's
/// `volatile int16_t vin[2]`).
static mut VIN: [i16; 2] = [0; 2];
/// Its outputs, written inside the interval.
static mut VOUT: [i16; 2] = [0; 2];

fn write(reg: *mut u8, v: u8) {
    // SAFETY: a general-purpose I/O register of the ATmega328P.
    unsafe { write_volatile(reg, v) }
}

fn get(k: usize) -> i16 {
    // SAFETY: one thread, no interrupts; a volatile read of a plain static.
    unsafe { read_volatile(addr_of!(VIN[k])) }
}

fn set_in(k: usize, v: i16) {
    // SAFETY: as in `get`.
    unsafe { write_volatile(addr_of_mut!(VIN[k]), v) }
}

fn out(k: usize) -> i16 {
    // SAFETY: as in `get`.
    unsafe { read_volatile(addr_of!(VOUT[k])) }
}

fn set_out(k: usize, v: i16) {
    // SAFETY: as in `get`.
    unsafe { write_volatile(addr_of_mut!(VOUT[k]), v) }
}

fn put16(v: i16) {
    for b in v.to_le_bytes() {
        write(GPIOR0, b);
    }
}

/// Times `eval` (called, not inlined) on every input of the list, then
/// exits with code 0.
pub fn run(eval: fn(i16, i16) -> (i16, i16)) -> ! {
    set_in(0, 0);
    set_in(1, 0);
    write(GPIOR1, 1);
    set_out(0, get(0));
    set_out(1, get(1));
    write(GPIOR1, 2);
    for (e, de) in inputs::Golden::new() {
        set_in(0, e);
        set_in(1, de);
        write(GPIOR1, 1);
        let (v_l, v_r) = eval(get(0), get(1));
        set_out(0, v_l);
        set_out(1, v_r);
        write(GPIOR1, 2);
        put16(out(0));
        put16(out(1));
    }
    write(GPIOR2, 0);
    loop {
        core::hint::spin_loop();
    }
}

/// A panic (none is reachable in the evaluator) ends the run with code
/// 0xEE.
#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    write(GPIOR2, 0xEE);
    loop {
        core::hint::spin_loop();
    }
}

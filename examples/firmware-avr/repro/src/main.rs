//! The defect that keeps the follower off the ATmega2560: on a device with
//! a 3-byte program counter (avr6: ATmega2560/2561), LLVM's AVR back end
//! reads arguments passed on the stack one byte too low, as if CALL pushed
//! a 2-byte return address. The caller stores them right; the callee reads
//! each one shifted by a byte.
//!
//! `last` takes five `f32`: the first four fill r25..r10, the fifth goes on
//! the stack. It writes the fifth's bits, little-endian, to GPIOR0 (printed
//! by `tests/avr/hil_harness.c` as `out N`), then 0 to GPIOR2 (the end).
//! 1500.0 is `00 80 BB 44`; built for the ATmega2560 it comes out as
//! `xx 00 80 BB` (the byte below, then three of its four bytes); for the
//! ATmega1284P (2-byte PC) it is right. README.md has the commands.
#![no_std]
#![no_main]

use core::hint::black_box;
use core::ptr::write_volatile;

/// Called through a pointer, so that no pass drops the unused arguments
/// and `e` stays on the stack.
#[inline(never)]
extern "C" fn last(_a: f32, _b: f32, _c: f32, _d: f32, e: f32) -> f32 {
    e
}

#[unsafe(no_mangle)]
extern "C" fn main() -> ! {
    let f: extern "C" fn(f32, f32, f32, f32, f32) -> f32 = black_box(last);
    let e = f(
        black_box(1.0),
        black_box(2.0),
        black_box(3.0),
        black_box(4.0),
        black_box(1500.0),
    );
    for b in e.to_bits().to_le_bytes() {
        // SAFETY: GPIOR0, a general-purpose I/O register.
        unsafe { write_volatile(0x3E as *mut u8, b) };
    }
    // SAFETY: GPIOR2: the end of the run.
    unsafe { write_volatile(0x4B as *mut u8, 0) };
    loop {
        core::hint::spin_loop();
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    loop {
        core::hint::spin_loop();
    }
}

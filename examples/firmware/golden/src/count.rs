//! Instruction counting on Cortex-M: the same controller and input list as
//! the golden run, each evaluation bracketed by calls to two marker
//! functions, `fuzzy_mark_start` and `fuzzy_mark_end`, that an emulator
//! plugin watches (`scripts/bench/insn_count.c`).
//!
//! Order of the intervals: one empty interval (the markers' own cost), then
//! every input with the inline strategy, then every input with the table
//! strategy, then every input with a deliberately data-dependent function
//! (the check that the emulator test's constancy assertion can fail).
//! Prints `count N` and exits with code 0.
#![no_std]
#![no_main]

use core::hint::black_box;

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use panic_semihosting as _;

mod inputs;

fuzzy_macros::fuzzy!(file = "../../p3dx.fz", strategy = inline, module = inline);
fuzzy_macros::fuzzy!(file = "../../p3dx.fz", strategy = table, module = table);

/// Marks the start of a measured interval.
#[unsafe(no_mangle)]
#[inline(never)]
pub extern "C" fn fuzzy_mark_start() {
    cortex_m::asm::nop();
}

/// Marks the end of a measured interval (two nops: a body unlike the
/// start marker's, so the linker keeps two functions).
#[unsafe(no_mangle)]
#[inline(never)]
pub extern "C" fn fuzzy_mark_end() {
    cortex_m::asm::nop();
    cortex_m::asm::nop();
}

/// The inline evaluator, kept out of line so its code size can be read.
#[unsafe(no_mangle)]
#[inline(never)]
pub extern "C" fn fuzzy_eval_inline(e: i16, de: i16) -> u32 {
    let o = inline::eval(inline::Inputs { e, de });
    (o.v_l as u16 as u32) << 16 | o.v_r as u16 as u32
}

/// The table evaluator, kept out of line so its code size can be read.
#[unsafe(no_mangle)]
#[inline(never)]
pub extern "C" fn fuzzy_eval_table(e: i16, de: i16) -> u32 {
    let o = table::eval(table::Inputs { e, de });
    (o.v_l as u16 as u32) << 16 | o.v_r as u16 as u32
}

/// Not a controller: a loop that runs `e & 15` times, so its instruction
/// count depends on the input. `tests/tests/firmware_qemu.rs` expects it not
/// to be constant.
#[unsafe(no_mangle)]
#[inline(never)]
pub extern "C" fn fuzzy_eval_data_dependent(e: i16, de: i16) -> u32 {
    let mut acc = 0u32;
    for _ in 0..(e & 15) {
        acc = black_box(acc.wrapping_add(de as u16 as u32));
    }
    acc
}

#[entry]
fn main() -> ! {
    let mut n = 0usize;
    fuzzy_mark_start();
    fuzzy_mark_end();
    for f in [
        fuzzy_eval_inline,
        fuzzy_eval_table,
        fuzzy_eval_data_dependent,
    ] {
        for (e, de) in inputs::Golden::new() {
            let (e, de) = (black_box(e), black_box(de));
            fuzzy_mark_start();
            let r = f(e, de);
            fuzzy_mark_end();
            black_box(r);
            n += 1;
        }
    }
    hprintln!("count {}", n);
    debug::exit(debug::EXIT_SUCCESS);
    loop {
        cortex_m::asm::nop();
    }
}

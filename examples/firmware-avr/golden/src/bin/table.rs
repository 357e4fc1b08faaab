//! The paper's controller, `fuzzy!` with the table strategy, timed on the
//! ATmega328P in simavr (`golden.rs`).
#![no_std]
#![no_main]

#[path = "../golden.rs"]
mod golden;

fuzzy_macros::fuzzy!(file = "../../p3dx.fz", strategy = table, module = p3dx);

/// One evaluation, never inlined: the call the harness times, and the
/// symbol whose size is the evaluator's code.
#[inline(never)]
#[unsafe(no_mangle)]
extern "C" fn p3dx_eval(e: i16, de: i16) -> u32 {
    let y = p3dx::eval(p3dx::Inputs { e, de });
    u32::from(y.v_l as u16) | u32::from(y.v_r as u16) << 16
}

#[unsafe(no_mangle)]
extern "C" fn main() -> ! {
    golden::run(|e, de| {
        let y = p3dx_eval(e, de);
        (y as i16, (y >> 16) as i16)
    })
}

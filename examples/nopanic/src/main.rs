//! The paper's controller in firmware, built so that a panic path fails the
//! link: the panic handler calls a symbol nothing defines, so the linker
//! accepts the program only if the optimiser removed every call to it, that
//! is, if no reachable code can panic.
//!
//! `cargo build --release --target thumbv6m-none-eabi` (and
//! `thumbv7em-none-eabihf`) must succeed; with `--features deliberate-panic`
//! it must fail with `undefined reference to fuzzy_generated_code_can_panic`.
#![no_std]
#![no_main]

use core::hint::black_box;

fuzzy_macros::fuzzy!(file = "../../examples/p3dx.fz", strategy = inline, module = inline);
fuzzy_macros::fuzzy!(file = "../../examples/p3dx.fz", strategy = table, module = table);

unsafe extern "C" {
    /// Defined nowhere: a reachable call to it cannot link.
    fn fuzzy_generated_code_can_panic() -> !;
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    // SAFETY: never runs; the call exists only to fail the link.
    unsafe { fuzzy_generated_code_can_panic() }
}

#[cortex_m_rt::entry]
fn main() -> ! {
    use fuzzy_runtime::Controller as _;
    let mut acc = 0i32;
    loop {
        // Inputs the optimiser cannot see through.
        let (e, de) = (black_box(i16::MIN), black_box(i16::MAX));
        let a = inline::eval(inline::Inputs { e, de });
        let b = table::eval(table::Inputs { e, de });
        let c = table::Fixed.eval([black_box(i32::MIN), black_box(i32::MAX)]);
        acc = acc.wrapping_add(i32::from(a.v_l) + i32::from(b.v_r) + c[0]);
        #[cfg(feature = "deliberate-panic")]
        {
            let v = [1i32, 2, 3];
            acc = acc.wrapping_add(v[black_box(7usize)]);
        }
        black_box(acc);
    }
}

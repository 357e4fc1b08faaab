//! Every controller under `examples/` through `fuzzy!`, each strategy that
//! applies, for the ATmega328P: the 16-bit targets' evaluation of each must
//! compile, warning-free. Checked, not run (`required-features =
//! ["examples"]`; `scripts/test.sh` runs clippy on it): together they do
//! not fit the part (their tables alone, in `.data`, overflow its 2 KiB of
//! RAM). Each is evaluated on the golden list's inputs (`avoid.fz`'s
//! `front` as their bits, the third input of `p3dx-tuned.fz` and
//! `p3dx-integral.fz` their xor),
//! the xor of the outputs sent as `golden.rs` sends them.
#![no_std]
#![no_main]

#[path = "../golden.rs"]
mod golden;

use core::hint::black_box;

fuzzy_macros::fuzzy!(
    file = "../../avoid.fz",
    strategy = inline,
    module = avoid_inline
);
fuzzy_macros::fuzzy!(
    file = "../../avoid.fz",
    strategy = table,
    module = avoid_table
);
fuzzy_macros::fuzzy!(
    file = "../../p3dx-5x5.fz",
    strategy = inline,
    module = fine_inline
);
fuzzy_macros::fuzzy!(
    file = "../../p3dx-5x5.fz",
    strategy = table,
    module = fine_table
);
fuzzy_macros::fuzzy!(
    file = "../../p3dx-corrected.fz",
    strategy = inline,
    module = fixed_inline
);
fuzzy_macros::fuzzy!(
    file = "../../p3dx-corrected.fz",
    strategy = table,
    module = fixed_table
);
fuzzy_macros::fuzzy!(
    file = "../../p3dx-bias.fz",
    strategy = inline,
    module = bias_inline
);
fuzzy_macros::fuzzy!(
    file = "../../p3dx-bias.fz",
    strategy = table,
    module = bias_table
);
fuzzy_macros::fuzzy!(
    file = "../../p3dx-tuned.fz",
    strategy = inline,
    module = tuned_inline
);
fuzzy_macros::fuzzy!(
    file = "../../p3dx-integral.fz",
    strategy = inline,
    module = integral_inline
);
fuzzy_macros::fuzzy!(
    file = "../../p3dx-export.fll",
    strategy = inline,
    module = from_fll
);

/// One evaluation of each module, on inputs the compiler cannot see.
fn each(e: i16, de: i16) -> (i16, i16) {
    let mut acc = (0i16, 0i16);
    let mut add = |a: i16, b: i16| acc = (acc.0 ^ black_box(a), acc.1 ^ black_box(b));
    macro_rules! two {
        ($($m:ident),*) => {$(
            let y = $m::eval(black_box($m::Inputs { e, de }));
            add(y.v_l, y.v_r);
        )*};
    }
    two!(
        fine_inline,
        fine_table,
        fixed_inline,
        fixed_table,
        bias_inline,
        bias_table,
        from_fll
    );
    let y = avoid_inline::eval(black_box(avoid_inline::Inputs {
        front: e as u16,
        side: de,
    }));
    add(y.speed, y.turn);
    let y = avoid_table::eval(black_box(avoid_table::Inputs {
        front: e as u16,
        side: de,
    }));
    add(y.speed, y.turn);
    let k = e ^ de;
    let y = tuned_inline::eval(black_box(tuned_inline::Inputs { e, de, k }));
    add(y.v_l, y.v_r);
    let y = integral_inline::eval(black_box(integral_inline::Inputs { e, de, i: k }));
    add(y.v_l, y.v_r);
    acc
}

#[unsafe(no_mangle)]
extern "C" fn main() -> ! {
    golden::run(each)
}

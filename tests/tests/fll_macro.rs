//! `fuzzy!(file = "x.fll")`: fuzzylite's FLL of the paper's controller
//! (examples/p3dx-export.fll, written by `fuzzyc convert`) compiles to the
//! same fixed-point and float code as its `.fz`, value for value, over
//! every integer input pair on a grid spanning beyond both ranges.

fuzzy_macros::fuzzy!(
    file = "../examples/p3dx.fz",
    strategy = inline,
    module = from_fz
);
fuzzy_macros::fuzzy!(
    file = "../examples/p3dx-export.fll",
    strategy = inline,
    module = from_fll
);

#[test]
fn the_fll_compiles_to_the_fzs_code() {
    let mut n = 0;
    for e in (-1200..=1200).step_by(7) {
        for de in (-600..=600).step_by(5) {
            let a = from_fz::eval(from_fz::Inputs { e, de });
            let b = from_fll::eval(from_fll::Inputs { e, de });
            assert_eq!((a.v_l, a.v_r), (b.v_l, b.v_r), "at e = {e}, de = {de}");
            let (ef, def) = (f32::from(e), f32::from(de));
            let a = from_fz::float::eval(from_fz::float::Inputs { e: ef, de: def });
            let b = from_fll::float::eval(from_fll::float::Inputs { e: ef, de: def });
            assert_eq!(
                (a.v_l.to_bits(), a.v_r.to_bits()),
                (b.v_l.to_bits(), b.v_r.to_bits()),
                "float at e = {e}, de = {de}"
            );
            n += 1;
        }
    }
    assert!(n > 80_000);
}

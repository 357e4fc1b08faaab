// The paper's controller written inline, used through both evaluators.
fuzzy_macros::fuzzy! {
    controller p3dx {
        // Tunable: `fuzzyc tune` may move it; the macro takes the value.
        const ME = 150.0 tune 20.0 ..= 400.0;
        const MD = 100.0;
        input e: i16 mm in -1000.0 ..= 1000.0 { N = ramp(0.0, -ME) Z = tri(-ME, 0.0, ME) P = ramp(0.0, ME) }
        input de: i16 mm/s in -500.0 ..= 500.0 { N = ramp(0.0, -MD) Z = tri(-MD, 0.0, MD) P = ramp(0.0, MD) }
        output v_l: i16 mm/s in 0.0 ..= 400.0 { L = 100.0 M = 200.0 H = 300.0 }
        output v_r: i16 mm/s in 0.0 ..= 400.0 { L = 100.0 M = 200.0 H = 300.0 }
        default (v_l, v_r) = (0.0, 0.0);
        and = min;
        rules (v_l, v_r) by de, e {
                 N    Z    P
            N:   HL   LH   LM
            Z:   HL   MM   MH
            P:   ML   MH   LH
        }
    }
}

fn main() {
    let out = p3dx::eval(p3dx::Inputs { e: 0, de: 0 });
    assert_eq!((out.v_l, out.v_r), (200, 200));
    let f = p3dx::float::eval(p3dx::float::Inputs { e: 0.0, de: 0.0 });
    assert!((f.v_l - 200.0).abs() < 1e-3);
    let mut c = p3dx::Fixed;
    let [l, r] = fuzzy_runtime::Controller::eval(&mut c, [-150, -100]);
    assert_eq!((l, r), (300, 100));
}

// A singleton above its output's range.
fuzzy_macros::fuzzy! {
    controller c {
        input e: i16 mm in -1000.0 ..= 1000.0 { N = ramp(0.0, -150.0) Z = tri(-150.0, 0.0, 150.0) P = ramp(0.0, 150.0) }
        input de: i16 mm/s in -500.0 ..= 500.0 { N = ramp(0.0, -100.0) Z = tri(-100.0, 0.0, 100.0) P = ramp(0.0, 100.0) }
        output v_l: i16 mm/s in 0.0 ..= 400.0 { L = 100.0 M = 200.0 H = 3000.0 }
        output v_r: i16 mm/s in 0.0 ..= 400.0 { L = 100.0 M = 200.0 H = 300.0 }
        default (v_l, v_r) = (0.0, 0.0);
        rules (v_l, v_r) by de, e {
                 N    Z    P
            N:   HL   LH   LM
            Z:   HL   MM   MH
            P:   ML   MH   LH
        }
    }
}

fn main() {}

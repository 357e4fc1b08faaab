// Breakpoints out of order.
fuzzy_macros::fuzzy! {
    controller c {
        input e: i16 in -100.0 ..= 100.0 { N = ramp(50.0, -100.0) P = trap(-50.0, 10.0, 0.0, 100.0) }
        output v: i16 { L = 0.0 H = 1.0 }
        default v = 0.0;
        rules v by e { N: L  P: H }
    }
}

fn main() {}

// i8 cannot hold -1000 ..= 1000.
fuzzy_macros::fuzzy! {
    controller c {
        input e: i8 in -1000.0 ..= 1000.0 { N = ramp(50.0, -100.0) P = ramp(-50.0, 100.0) }
        output v: i16 { L = 0.0 H = 1.0 }
        default v = 0.0;
        rules v by e { N: L  P: H }
    }
}

fn main() {}

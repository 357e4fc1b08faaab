// An `if` rule over an input that does not exist.
fuzzy_macros::fuzzy! {
    controller c {
        input e: i16 in -100.0 ..= 100.0 { N = ramp(50.0, -100.0) P = ramp(-50.0, 100.0) }
        output v: i16 { L = 0.0 H = 1.0 }
        default v = 0.0;
        if e is N then v is L;
        if speed is P then v is H;
    }
}

fn main() {}

// `file` with an inline controller: one or the other.
fuzzy_macros::fuzzy! {
    file = "../examples/p3dx.fz";
    controller steer {
        input x: i8 in -100 ..= 100 { Left = ramp(0, -100) Right = ramp(0, 100) }
        output turn: i16 { Hard = -60 Soft = 60 }
        default turn = 0;
        rules turn by x { Left: Soft  Right: Hard }
    }
}

fn main() {}

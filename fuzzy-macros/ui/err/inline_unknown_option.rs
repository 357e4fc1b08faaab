// An unknown option before an inline controller: the error is under its name.
fuzzy_macros::fuzzy! {
    strategy = table, speed = fast;
    controller steer {
        input x: i8 in -100 ..= 100 { Left = ramp(0, -100) Right = ramp(0, 100) }
        output turn: i16 { Hard = -60 Soft = 60 }
        default turn = 0;
        rules turn by x { Left: Soft  Right: Hard }
    }
}

fn main() {}

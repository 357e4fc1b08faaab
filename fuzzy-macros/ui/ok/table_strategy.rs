// A one-input controller with the table strategy chosen in the text.
fuzzy_macros::fuzzy! {
    controller steer {
        input x: i8 in -100 ..= 100 { Left = ramp(0, -100) Mid = tri(-100, 0, 100) Right = ramp(0, 100) }
        output turn: i16 deg/s { Hard = -60 Zero = 0 Soft = 60 }
        default turn = 0;
        strategy = table;
        tolerance = 2.0;
        rules turn by x { Left: Soft  Mid: Zero  Right: Hard }
    }
}

fn main() {
    assert_eq!(steer::eval(steer::Inputs { x: 0 }).turn, 0);
    assert_eq!(steer::eval(steer::Inputs { x: -100 }).turn, 60);
}

// Options before an inline controller, ending with `;`: the same as in file mode.
fuzzy_macros::fuzzy! {
    strategy = table, module = steer_table;
    controller steer {
        input x: i8 in -100 ..= 100 { Left = ramp(0, -100) Mid = tri(-100, 0, 100) Right = ramp(0, 100) }
        output turn: i16 deg/s { Hard = -60 Zero = 0 Soft = 60 }
        default turn = 0;
        tolerance = 2.0;
        rules turn by x { Left: Soft  Mid: Zero  Right: Hard }
    }
}

fn main() {
    use fuzzy_runtime::Controller;
    assert_eq!(steer_table::eval(steer_table::Inputs { x: 0 }).turn, 0);
    assert_eq!(steer_table::Fixed.eval([-100]), [60]);
}

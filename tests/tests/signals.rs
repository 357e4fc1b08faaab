//! A controller that takes the follower's curvature besides e and e′: its
//! `.fz` names each input's signal (`from e`, `from de`, `from curvature`),
//! `fuzzy!` emits `SIGNALS`, and the runtime's follower feeds the inputs in
//! that order, with either strategy.

use fuzzy_runtime::Controller;
use fuzzy_runtime::control::{PathFollower, Signal};
use fuzzy_runtime::kinematics::Pose;
use fuzzy_runtime::p2os::P3DX;
use fuzzy_runtime::path::PathSpec;

fuzzy_macros::fuzzy! {
    controller curving {
        strategy = inline;
        input e: i16 mm in -1000.0 ..= 1000.0 from e {
            N = ramp(0.0, -150.0) Z = tri(-150.0, 0.0, 150.0) P = ramp(0.0, 150.0)
        }
        input de: i16 mm/s in -500.0 ..= 500.0 from de {
            N = ramp(0.0, -100.0) Z = tri(-100.0, 0.0, 100.0) P = ramp(0.0, 100.0)
        }
        // The path's curvature, 1/km: 667 on the 1.5 m circle.
        input k: i16 mrad/m in -2000.0 ..= 2000.0 from curvature {
            R = ramp(0.0, -1000.0) S = tri(-1000.0, 0.0, 1000.0) L = ramp(0.0, 1000.0)
        }
        output v_l: i16 mm/s in 0.0 ..= 400.0 { L = 100.0 M = 200.0 H = 300.0 }
        output v_r: i16 mm/s in 0.0 ..= 400.0 { L = 100.0 M = 200.0 H = 300.0 }
        default (v_l, v_r) = (0.0, 0.0);
        and = min;
        tolerance = 6.0;
        rules (v_l, v_r) by de, e {
                 N    Z    P
            N:   HL   HM   LM
            Z:   HL   MM   MH
            P:   ML   MH   LH
        }
        // Ahead of any error: a left curve turns left, a right one right.
        if k is L then v_l is L, v_r is H;
        if k is R then v_l is H, v_r is L;
    }
}

// Two inputs, e and the curvature (no e′), with the table strategy: the
// table takes at most two inputs (`the_table_strategy_refuses_three`).
fuzzy_macros::fuzzy! {
    controller bend {
        strategy = table;
        input e: i16 mm in -1000.0 ..= 1000.0 from e {
            N = ramp(0.0, -150.0) Z = tri(-150.0, 0.0, 150.0) P = ramp(0.0, 150.0)
        }
        input k: i16 mrad/m in -2000.0 ..= 2000.0 from curvature {
            R = ramp(0.0, -1000.0) S = tri(-1000.0, 0.0, 1000.0) L = ramp(0.0, 1000.0)
        }
        output v_l: i16 mm/s in 0.0 ..= 400.0 { L = 100.0 M = 200.0 H = 300.0 }
        output v_r: i16 mm/s in 0.0 ..= 400.0 { L = 100.0 M = 200.0 H = 300.0 }
        default (v_l, v_r) = (0.0, 0.0);
        and = min;
        tolerance = 6.0;
        rules (v_l, v_r) by k, e {
                 N    Z    P
            R:   HL   HL   MM
            S:   HL   MM   LH
            L:   MM   LH   LH
        }
    }
}

#[test]
fn the_generated_module_lists_its_inputs_signals_in_order() {
    assert_eq!(
        curving::SIGNALS,
        [Signal::Error, Signal::ErrorRate, Signal::Curvature]
    );
    assert_eq!(bend::SIGNALS, [Signal::Error, Signal::Curvature]);
}

#[test]
fn the_follower_feeds_the_curvature_to_both_strategies() {
    let circle = PathSpec::Circle {
        center: (0.0, 1500.0),
        radius: 1500.0,
    };
    // On the circle, travelling counter-clockwise: e = 0, e′ = 0,
    // curvature 1000/1.5 = 667 mrad/m.
    let at = Pose::from_p2os(0.0, 0.0, 0.0);
    let mut out = [0u8; 16];
    let mut f = PathFollower::with_signals(curving::Fixed, curving::SIGNALS, circle, P3DX);
    let s = f.step_pose(at, 100, &mut out).unwrap();
    assert_eq!(s.given(), [0, 0, 667], "inline");
    assert_eq!(s.raw_wheels, curving::Fixed.eval([0, 0, 667]));
    // The curvature turns it left on the path: v_R > v_L.
    assert!(s.raw_wheels[1] > s.raw_wheels[0], "{:?}", s.raw_wheels);

    let mut f = PathFollower::with_signals(bend::Fixed, bend::SIGNALS, circle, P3DX);
    let s = f.step_pose(at, 100, &mut out).unwrap();
    assert_eq!(s.given(), [0, 667], "table");
    assert_eq!(s.raw_wheels, bend::Fixed.eval([0, 667]));
    assert!(s.raw_wheels[1] > s.raw_wheels[0], "{:?}", s.raw_wheels);
}

#[test]
fn the_table_strategy_refuses_three_inputs_and_says_so() {
    let src = include_str!("signals.rs");
    let a = src.find("controller curving {").unwrap();
    let b = a + src[a..].find("\n}\n").unwrap();
    let text = src[a..b].replace("strategy = inline;", "strategy = table;");
    let c = fuzzy_dsl::compile(&text)
        .controller
        .expect("curving checks");
    let opts = fuzzy_targets::lower::LowerOptions {
        strategy: Some(fuzzy_targets::lower::Strategy::Table),
        ..Default::default()
    };
    let e = fuzzy_targets::lower::lower(&c, &opts)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("the table strategy takes 1 or 2 inputs, not 3"),
        "{e}"
    );
    let opts = fuzzy_targets::lower::LowerOptions {
        strategy: Some(fuzzy_targets::lower::Strategy::Inline),
        ..Default::default()
    };
    assert!(fuzzy_targets::lower::lower(&c, &opts).is_ok());
}

#[test]
fn the_front_end_and_the_runtime_name_the_same_signals_in_the_same_units() {
    let runtime: Vec<(&str, &str)> = Signal::ALL.iter().map(|s| (s.name(), s.unit())).collect();
    assert_eq!(runtime, fuzzy_dsl::ir::SIGNALS);
}

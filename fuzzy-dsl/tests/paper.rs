//! The paper's controller (`examples/p3dx.fz`) against values worked out by
//! hand from (10) and (11).
//!
//! The sets (Fig. 6, with ME = 150 mm, MD = 100 mm/s):
//!   N(x) = clamp(-x / M, 0, 1),  Z(x) = max(0, 1 - |x| / M),  P(x) = clamp(x / M, 0, 1).
//! Table 1, rows e′ (de), columns e; cell = (v_l, v_r); L = 100, M = 200, H = 300:
//!           e=N      e=Z      e=P
//!   de=N    H L      L H      L M
//!   de=Z    H L      M M      M H
//!   de=P    M L      M H      L H

use fuzzy_dsl::ir::Controller;

fn paper() -> Controller {
    let src = include_str!("../../examples/p3dx.fz");
    let checked = fuzzy_dsl::compile(src);
    assert!(
        checked.diagnostics.is_empty(),
        "{}",
        checked.diagnostics.render("p3dx.fz", src, false)
    );
    checked.controller.expect("the paper's controller checks")
}

fn assert_at(e: f64, de: f64, v_l: f64, v_r: f64) {
    let got = paper().eval(&[e, de]);
    assert!(
        (got[0] - v_l).abs() < 1e-9 && (got[1] - v_r).abs() < 1e-9,
        "at e={e}, de={de}: expected ({v_l}, {v_r}), got ({}, {})",
        got[0],
        got[1]
    );
}

#[test]
fn on_the_path_both_wheels_cruise() {
    // e = 0, de = 0: Z(e) = Z(de) = 1, every other degree 0.
    // Only (de=Z, e=Z) = MM fires, z = 1: v_l = v_r = 200.
    assert_at(0.0, 0.0, 200.0, 200.0);
}

#[test]
fn single_rule_at_the_corner_breakpoints() {
    // e = -150 (N = 1), de = -100 (N = 1): only (N, N) = HL fires.
    assert_at(-150.0, -100.0, 300.0, 100.0);
    // e = 150 (P = 1), de = 100 (P = 1): only (P, P) = LH fires.
    assert_at(150.0, 100.0, 100.0, 300.0);
    // e = 0 (Z = 1), de = -100 (N = 1): only (de=N, e=Z) = LH fires.
    assert_at(0.0, -100.0, 100.0, 300.0);
}

#[test]
fn beyond_the_range_inputs_are_clamped() {
    // e = 5000 clamps to 1000: P(e) = 1; de = -9000 clamps to -500: N(de) = 1.
    // Only (de=N, e=P) = LM fires: (100, 200).
    assert_at(5000.0, -9000.0, 100.0, 200.0);
    // e = -1e6 → -1000, de = 1e6 → 500: only (de=P, e=N) = ML: (200, 100).
    assert_at(-1e6, 1e6, 200.0, 100.0);
}

#[test]
fn between_breakpoints_two_rules_blend() {
    // e = 75: Z = 1 - 75/150 = 0.5, P = 0.5. de = 0: Z = 1.
    // Rules: (Z, Z) = MM with z = min(0.5, 1) = 0.5; (Z, P) = MH with z = 0.5.
    // v_l = (0.5·200 + 0.5·200) / 1 = 200; v_r = (0.5·200 + 0.5·300) / 1 = 250.
    assert_at(75.0, 0.0, 200.0, 250.0);
    // e = -30: N = 0.2, Z = 0.8. de = 0: Z = 1.
    // (Z, N) = HL, z = 0.2; (Z, Z) = MM, z = 0.8. Σz = 1.
    // v_l = 0.2·300 + 0.8·200 = 220; v_r = 0.2·100 + 0.8·200 = 180.
    assert_at(-30.0, 0.0, 220.0, 180.0);
}

#[test]
fn four_rules_with_min_and_a_sum_below_one() {
    // e = 50: Z = 1 - 50/150 = 2/3, P = 1/3. de = 25: Z = 0.75, P = 0.25.
    // (de=Z, e=Z) MM: z = min(0.75, 2/3) = 2/3
    // (de=Z, e=P) MH: z = min(0.75, 1/3) = 1/3
    // (de=P, e=Z) MH: z = min(0.25, 2/3) = 1/4
    // (de=P, e=P) LH: z = min(0.25, 1/3) = 1/4
    // Σz = 2/3 + 1/3 + 1/4 + 1/4 = 1.5
    // v_l = (2/3·200 + 1/3·200 + 1/4·200 + 1/4·100) / 1.5 = 275 / 1.5 = 183.333…
    // v_r = (2/3·200 + 1/3·300 + 1/4·300 + 1/4·300) / 1.5
    //     = (133.333… + 100 + 75 + 75) / 1.5 = 383.333… / 1.5 = 255.555…
    assert_at(50.0, 25.0, 275.0 / 1.5, (1150.0 / 3.0) / 1.5);
}

#[test]
fn the_cell_the_printed_table_gets_wrong() {
    // e = 0 (Z = 1), de = -50: N = 0.5, Z = 0.5.
    // (de=N, e=Z) LH: z = 0.5; (de=Z, e=Z) MM: z = 0.5.
    // v_l = (0.5·100 + 0.5·200) = 150; v_r = (0.5·300 + 0.5·200) = 250:
    // the robot is already closing on the path (e′ < 0), yet Table 1 turns
    // it further towards the centre.
    assert_at(0.0, -50.0, 150.0, 250.0);
}

#[test]
fn explain_lists_degrees_and_strengths() {
    let c = paper();
    let ex = c.explain(&[75.0, 0.0]);
    // e = 75: N = 0, Z = 0.5, P = 0.5; de = 0: N = 0, Z = 1, P = 0.
    assert_eq!(ex.degrees, vec![vec![0.0, 0.5, 0.5], vec![0.0, 1.0, 0.0]]);
    let fired: Vec<String> = (0..c.rules.len())
        .filter(|&r| ex.strengths[r] > 0.0)
        .map(|r| format!("{} {}", ex.strengths[r], c.describe_rule(r)))
        .collect();
    assert_eq!(
        fired,
        vec![
            "0.5 if de is Z and e is Z then v_l is M, v_r is M",
            "0.5 if de is Z and e is P then v_l is M, v_r is H",
        ]
    );
    assert_eq!(ex.sums, vec![1.0, 1.0]);
}

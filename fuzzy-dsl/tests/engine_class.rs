//! A controller in the fixed-point class and its engine: `Controller::eval`
//! (the definition the generated code is measured against) and
//! `Engine::eval` (fuzzylite 6's) differ only through rules of strength
//! 10⁻⁶ or less, which fuzzylite does not count.

use fuzzy_dsl::engine::Engine;

#[test]
fn the_examples_evaluate_alike_as_controllers_and_engines() {
    for file in ["p3dx.fz", "p3dx-5x5.fz", "p3dx-corrected.fz", "avoid.fz"] {
        let path = format!("{}/../examples/{file}", env!("CARGO_MANIFEST_DIR"));
        let src = std::fs::read_to_string(&path).unwrap();
        let checked = fuzzy_dsl::compile(&src);
        let c = checked.controller.expect("in the class");
        let e = checked.engine.expect("an engine");
        assert_eq!(e, Engine::from_controller(&c), "{file}");
        let n = 101;
        let (mut compared, mut weak) = (0, 0);
        for i in 0..n {
            for j in 0..n {
                let x: Vec<f64> = c
                    .inputs
                    .iter()
                    .zip([i, j])
                    .map(|(v, k)| v.lo - 10.0 + (v.hi - v.lo + 20.0) * k as f64 / (n - 1) as f64)
                    .collect();
                let a = c.eval(&x);
                let b = e.eval(&mut e.state(), &x);
                let ex = c.explain(&x);
                // Rules fuzzylite leaves out here.
                let faint = ex.strengths.iter().any(|&z| z > 0.0 && z <= 1e-6);
                for (o, (a, b)) in a.iter().zip(&b).enumerate() {
                    if faint {
                        weak += 1;
                        continue;
                    }
                    assert!(
                        (a - b).abs() <= 1e-9 * a.abs().max(1.0),
                        "{file}: output {o} at {x:?}: {a} vs {b}"
                    );
                    compared += 1;
                }
            }
        }
        assert!(
            compared > weak * 100,
            "{file}: {compared} compared, {weak} left out"
        );
    }
}

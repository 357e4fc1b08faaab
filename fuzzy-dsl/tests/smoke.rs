#[test]
fn p3dx_compiles() {
    let src = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/p3dx.fz"))
        .unwrap();
    let c = fuzzy_dsl::compile(&src);
    println!("{}", c.diagnostics.render("p3dx.fz", &src, false));
    let c = c.controller.unwrap();
    println!("{:?}", c.eval(&[0.0, 0.0]));
}

// The paper's controller from its file, through the runtime trait.
// trybuild builds this in target/tests/trybuild/fuzzy-macros-ui, so the path climbs
// back to the workspace.
fuzzy_macros::fuzzy!(file = "../../../../examples/p3dx.fz", strategy = table);

fn main() {
    use fuzzy_runtime::Controller;
    let mut c = p3dx::Fixed;
    assert_eq!(c.eval([0, 0]), [200, 200]);
    assert!(p3dx::ERROR_BOUND_MILLIS[0] <= 6000);
}

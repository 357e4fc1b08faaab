// A damaged plan file beside the .fz: a clear error under the path, not a panic.
// trybuild builds this in target/tests/trybuild/fuzzy-macros-ui, so the path climbs
// back to the workspace.
fuzzy_macros::fuzzy!(file = "../../../../fuzzy-macros/ui/err/bad_plan.fz");

fn main() {}

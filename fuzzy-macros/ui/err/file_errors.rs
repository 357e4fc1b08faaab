// Errors in a file point at the macro call, with file:line:col and the snippet.
// trybuild builds this in target/tests/trybuild/fuzzy-macros-ui, so the path climbs
// back to the workspace.
fuzzy_macros::fuzzy!(file = "../../../../fuzzy-macros/ui/err/broken.fz");

fn main() {}

// An option the macro does not know.
fuzzy_macros::fuzzy!(file = "../examples/p3dx.fz", speed = fast);

fn main() {}

// An option without its value.
fuzzy_macros::fuzzy!(file = "../examples/p3dx.fz", module);

fn main() {}

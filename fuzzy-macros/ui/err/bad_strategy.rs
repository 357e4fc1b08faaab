// A strategy the compiler does not have: the error is under the value.
fuzzy_macros::fuzzy!(file = "../examples/p3dx.fz", strategy = fast);

fn main() {}

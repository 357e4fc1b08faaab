// An option given twice: the error is under the second.
fuzzy_macros::fuzzy!(file = "../examples/p3dx.fz", strategy = table, strategy = inline);

fn main() {}

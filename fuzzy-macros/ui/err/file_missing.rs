// A file that does not exist: the error is under the path.
fuzzy_macros::fuzzy!(file = "no/such/controller.fz");

fn main() {}

// Options without a controller: neither inline text nor `file`.
fuzzy_macros::fuzzy!(strategy = table);

fn main() {}

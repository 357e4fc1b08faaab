//! One namer for every back end: names from the `.fz` made into identifiers
//! of each target language, with that language's keywords avoided. The
//! mapping lives in the front end ([`fuzzy_dsl::names`]), whose check pass
//! refuses names that collide or have no form under it.

pub use fuzzy_dsl::names::{c_snake, rust_snake, rust_type, shouty, usable};

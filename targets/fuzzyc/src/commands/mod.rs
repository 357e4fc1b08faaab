//! One module per subcommand, each with its arguments (`…Args`) beside
//! the function that runs it.

pub mod build;
pub mod check;
pub mod drive;
pub mod eval;
pub mod p2os;
pub mod paper;
pub mod plot;
pub mod report;
pub mod robot;
pub mod sim;

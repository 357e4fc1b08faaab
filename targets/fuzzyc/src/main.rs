//! `fuzzyc`: check, evaluate and compile `.fz` fuzzy controllers; simulate
//! them and drive a robot with them. See `fuzzyc --help`.

fn main() -> std::process::ExitCode {
    fuzzyc::cli::main()
}

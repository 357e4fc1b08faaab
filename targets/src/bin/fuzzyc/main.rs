//! `fuzzyc`: check, evaluate and compile `.fz` fuzzy controllers.

mod cli;
mod eval;
mod load;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    let result = match cli.command {
        cli::Command::Check(args) => load::check(&args),
        cli::Command::Eval(args) => eval::run(&args),
        cli::Command::Build(args) => build(&args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

fn build(args: &cli::BuildArgs) -> Result<ExitCode, load::Failure> {
    let loaded = load::load(&args.file)?;
    let text = match args.target {
        cli::Target::Fll => fuzzy_targets::fll::emit(&loaded.controller),
    };
    let name = loaded.controller.name.clone();
    load::write_output(
        args.output.as_deref(),
        &format!("{name}.{}", args.target.extension()),
        &text,
    )?;
    Ok(ExitCode::SUCCESS)
}

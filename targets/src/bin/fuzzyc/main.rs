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
    use fuzzy_targets::lower::{self, LowerOptions, Strategy};
    let c = load::load(&args.file)?.controller;
    let name = fuzzy_targets::names::c_snake(&c.name);
    let out = args.output.as_deref();
    match args.target {
        cli::Target::Fll => {
            load::write_output(out, &format!("{name}.fll"), &fuzzy_targets::fll::emit(&c))?
        }
        cli::Target::RustFloat => {
            let text = fuzzy_targets::rust_float::emit(&c, &Default::default());
            load::write_output(out, &format!("{name}_float.rs"), &text)?
        }
        cli::Target::C => {
            let strategy = args.strategy.map(|s| match s {
                cli::StrategyArg::Inline => Strategy::Inline,
                cli::StrategyArg::Table => Strategy::Table,
            });
            eprintln!(
                "lowering `{}` to fixed point and measuring its error ...",
                c.name
            );
            let plan = lower::lower(
                &c,
                &LowerOptions {
                    strategy,
                    ..LowerOptions::default()
                },
            )
            .map_err(|e| load::Failure::Usage(format!("{}: {e}", args.file.display())))?;
            for (o, e) in plan.outputs.iter().zip(&plan.bound.errors) {
                eprintln!(
                    "  {}: worst-case error {:.3} ({})",
                    o.name, e.max, plan.bound.method
                );
            }
            let files = fuzzy_targets::c::emit(&plan, &args.file.display().to_string());
            load::write_output(out, &files.header_name, &files.header)?;
            load::write_output(out, &files.source_name, &files.source)?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

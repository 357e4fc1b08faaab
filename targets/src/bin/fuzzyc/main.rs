//! `fuzzyc`: check, evaluate and compile `.fz` fuzzy controllers.

mod cli;
mod drive;
mod eval;
mod load;
mod p2os;
mod paper;
mod plot;
mod report;
mod robot;
mod sim;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    let result = match cli.command {
        cli::Command::Check(args) => load::check(&args),
        cli::Command::Eval(args) => eval::run(&args),
        cli::Command::Build(args) => build(&args),
        cli::Command::Report(args) => report::run(&args),
        cli::Command::P2os(cli::P2osCommand::Decode(args)) => p2os::decode(&args),
        cli::Command::Robot(args) => robot::run(&args),
        cli::Command::Sim(args) => sim::run(&args),
        cli::Command::Paper(args) => paper::run(&args),
        cli::Command::Drive(args) => drive::run(&args),
        cli::Command::Plot(args) => plot::run(&args),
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
        cli::Target::C | cli::Target::RustFixed => {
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
            if args.target == cli::Target::RustFixed {
                let text = fuzzy_targets::rust_fixed::emit(&plan, &Default::default())
                    .map_err(|e| load::Failure::Usage(e.to_string()))?;
                load::write_output(out, &format!("{name}_fixed.rs"), &text)?;
            } else {
                let files = fuzzy_targets::c::emit(&plan, &args.file.display().to_string());
                load::write_output(out, &files.header_name, &files.header)?;
                load::write_output(out, &files.source_name, &files.source)?;
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

//! `fuzzyc report`: what each fixed-point strategy costs and how close it is.

use std::process::ExitCode;

use fuzzy_targets::lower::{self, Method, Strategy};

use crate::failure::{self, Failure};
use clap::Args;
use std::path::PathBuf;

/// `fuzzyc report`
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// The controller: `.fz`, fuzzylite's `.fll` or MATLAB's `.fis`.
    pub file: PathBuf,
    /// Table densities (sub-cells per breakpoint cell) for the trade-off
    /// table: at most 32 of them, each 1 to 65535 (a table has at most 2^16
    /// nodes, and one breakpoint cell at density d already has d + 1).
    #[arg(
        long,
        value_delimiter = ',',
        default_values_t = [2u32, 4, 6, 8, 16],
        value_parser = clap::value_parser!(u32).range(1..=MAX_DENSITY)
    )]
    pub densities: Vec<u32>,
}

/// The largest density `--densities` takes: a table holds at most 2^16
/// nodes, and one breakpoint cell at density d has d + 1 of them.
pub const MAX_DENSITY: i64 = (1 << 16) - 1;

/// The most densities one `--densities` list may hold.
pub const MAX_DENSITIES: usize = 32;

/// Runs `fuzzyc report`.
pub fn run(args: &ReportArgs) -> Result<ExitCode, Failure> {
    if args.densities.len() > MAX_DENSITIES {
        return Err(Failure::Usage(format!(
            "--densities: at most {MAX_DENSITIES} densities, got {}",
            args.densities.len()
        )));
    }
    let c = failure::load(&args.file)?.into_controller()?;
    let names: Vec<&str> = c.outputs.iter().map(|o| o.name.as_str()).collect();
    println!("# {} — fixed-point strategies\n", c.name);
    println!(
        "| strategy | worst-case error ({}) | tolerance | table bytes | operations per evaluation | method |",
        names.join(", ")
    );
    println!("|---|---|---|---|---|---|");
    for strategy in [Strategy::Inline, Strategy::Table] {
        eprintln!("lowering with the {strategy:?} strategy and measuring its error ...");
        // The table strategy picks the smallest grid within the declared tolerance.
        let opts = super::lower_options(Some(strategy));
        let name = format!("{strategy:?}").to_lowercase();
        match lower::lower(&c, &opts) {
            Ok(plan) => {
                let errs: Vec<String> = plan
                    .bound
                    .errors
                    .iter()
                    .map(|e| format!("{:.3}", e.max))
                    .collect();
                let tols: Vec<String> = c
                    .outputs
                    .iter()
                    .map(|o| format!("{}", o.tolerance))
                    .collect();
                println!(
                    "| {name} | {} | {} | {} | {} | {} |",
                    errs.join(", "),
                    tols.join(", "),
                    plan.table_bytes(),
                    plan.ops(),
                    plan.bound.method
                );
            }
            Err(e) => println!("| {name} | — | — | — | — | not available: {e} |"),
        }
    }
    if c.inputs.len() <= 2 && !args.densities.is_empty() {
        eprintln!(
            "measuring the table strategy at densities {:?} ...",
            args.densities
        );
        match lower::table_tradeoff(&c, &args.densities) {
            Ok(rows) => {
                println!("\n## Table strategy: error against table size\n");
                println!("| sub-cells per breakpoint cell | table bytes | worst-case error |");
                println!("|---|---|---|");
                for (d, bytes, err, _) in &rows {
                    println!("| {d} | {bytes} | {err:.3} |");
                }
                if let Some((.., method)) = rows.iter().find(|r| r.3 != Method::Exhaustive) {
                    println!("\nErrors measured by the method: {method}.");
                }
            }
            Err(e) => println!("\n(no table trade-off: {e})"),
        }
    }
    Ok(ExitCode::SUCCESS)
}

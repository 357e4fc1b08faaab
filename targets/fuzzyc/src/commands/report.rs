//! `fuzzyc report`: what each fixed-point strategy costs and how close it is.

use std::process::ExitCode;

use fuzzy_targets::lower::{self, Encoding, Method, Plan, Rounding, Strategy};
use serde_json::{Value, json};

use crate::failure::{self, Failure, Loaded};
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
    /// Print one JSON document instead of Markdown: per strategy and
    /// output, the bound and how it was found (`exhaustive`, `proven`, `sampled`),
    /// the table bytes and operation counts; per input and output, its
    /// encoding (`value = offset + scale · code`). No trade-off table.
    #[arg(long)]
    pub json: bool,
    /// How to lower (the strategy given is reported alone).
    #[command(flatten)]
    pub fixed: crate::fixed::FixedArgs,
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
    let loaded = failure::load(&args.file)?;
    let strategies: Vec<Strategy> = match crate::values::strategy(args.fixed.strategy) {
        Some(s) => vec![s],
        None => Strategy::ALL.to_vec(),
    };
    let mut plans: Vec<(Strategy, Result<Plan, Failure>)> = vec![];
    for s in strategies {
        eprintln!("lowering with the {s} strategy and measuring its error ...");
        let fixed = crate::fixed::FixedArgs {
            strategy: Some(crate::values::StrategyArg(s)),
            ..args.fixed.clone()
        };
        plans.push((s, crate::fixed::plan(&loaded, &fixed)));
    }
    if args.json {
        println!("{:#}", json(&loaded, &plans));
        return Ok(ExitCode::SUCCESS);
    }
    markdown(args, &loaded, &plans);
    Ok(ExitCode::SUCCESS)
}

fn markdown(args: &ReportArgs, loaded: &Loaded, plans: &[(Strategy, Result<Plan, Failure>)]) {
    let e = &loaded.engine;
    let names: Vec<&str> = e.outputs.iter().map(|o| o.name.as_str()).collect();
    println!("# {} — fixed-point strategies\n", e.name);
    println!(
        "| strategy | worst-case error ({}) | tolerance | table bytes | operations per evaluation | method |",
        names.join(", ")
    );
    println!("|---|---|---|---|---|---|");
    for (strategy, plan) in plans {
        match plan {
            Ok(plan) => {
                let errs: Vec<String> = plan
                    .bound
                    .errors
                    .iter()
                    .map(|e| format!("{:.3}", e.max))
                    .collect();
                let tols: Vec<String> = plan
                    .outputs
                    .iter()
                    .map(|o| fuzzy_dsl::Num(o.tolerance).to_string())
                    .collect();
                println!(
                    "| {strategy} | {} | {} | {} | {} | {} |",
                    errs.join(", "),
                    tols.join(", "),
                    plan.table_bytes(),
                    plan.ops(),
                    plan.bound.method
                );
            }
            Err(e) => println!("| {strategy} | — | — | — | — | not available: {e} |"),
        }
    }
    let Ok(c) = &loaded.controller else {
        return;
    };
    if c.inputs.len() <= 2 && !args.densities.is_empty() {
        eprintln!(
            "measuring the table strategy at densities {:?} ...",
            args.densities
        );
        match lower::table_tradeoff(c, &args.densities) {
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
}

/// `value = offset + scale · code`, with the codes and the values they span.
fn encoding(carrier: &str, lo: i64, hi: i64, enc: &Encoding, unit: &Option<String>) -> Value {
    json!({
        "carrier": carrier,
        "codes": [lo, hi],
        "range": [enc.decode(lo as f64), enc.decode(hi as f64)],
        "scale": enc.scale,
        "offset": enc.offset,
        "unit": unit,
    })
}

fn method(m: &Method) -> Value {
    match m {
        Method::None => json!({"kind": "none"}),
        Method::Exhaustive => json!({"kind": "exhaustive"}),
        Method::Proven {
            boxes,
            seen,
            complete,
        } => json!({"kind": "proven", "boxes": boxes, "seen": seen, "complete": complete}),
        Method::Sampled {
            special,
            random,
            seed,
        } => json!({"kind": "sampled", "special": special, "random": random, "seed": seed}),
    }
}

/// The JSON report of `plans`, one per strategy (see `--json`).
pub(crate) fn json(loaded: &Loaded, plans: &[(Strategy, Result<Plan, Failure>)]) -> Value {
    let e = &loaded.engine;
    // The encodings are the same in every plan: from the first that lowered.
    let first = plans.iter().find_map(|(_, p)| p.as_ref().ok());
    let inputs: Vec<Value> = match first {
        Some(p) => p
            .inputs
            .iter()
            .map(|i| {
                let mut v = encoding(i.carrier.name(), i.lo, i.hi, &i.encoding, &i.unit);
                v["name"] = json!(i.name);
                v
            })
            .collect(),
        None => vec![],
    };
    let outputs: Vec<Value> = match first {
        Some(p) => p
            .outputs
            .iter()
            .map(|o| {
                let (lo, hi) = (o.carrier.min(), o.carrier.max());
                let mut v = json!({
                    "name": o.name,
                    "carrier": o.carrier.name(),
                    "scale": o.encoding.scale,
                    "offset": o.encoding.offset,
                    "unit": o.unit,
                    "tolerance": o.tolerance,
                });
                v["carrier_range"] = json!([lo, hi]);
                v
            })
            .collect(),
        None => vec![],
    };
    let strategies: Vec<Value> = plans
        .iter()
        .map(|(s, p)| match p {
            Ok(p) => {
                let ops = p.ops();
                json!({
                    "strategy": p.strategy.name(),
                    "asked": s.name(),
                    "available": true,
                    "summary": p.summary,
                    "table_bytes": p.table_bytes(),
                    "ops": {
                        "adds": ops.adds, "muls": ops.muls, "shifts": ops.shifts,
                        "divs": ops.divs, "compares": ops.compares, "reads": ops.reads,
                    },
                    "method": method(&p.bound.method),
                    "points": p.bound.points,
                    "outputs": p.outputs.iter().zip(&p.bound.errors).enumerate().map(|(k, (o, b))| {
                        let r = p.bound.rounding.as_ref();
                        json!({
                            "name": o.name,
                            // At the codes plus the rounding of an input, where proven.
                            "bound": b.max + r.and_then(|r| r.of(k)).unwrap_or(0.0),
                            "at_codes": {"bound": b.max, "at": b.at, "method": method(&p.bound.method)},
                            "rounding": match r {
                                None => json!({"bound": 0.0, "method": "none: the inputs are integers in their units"}),
                                Some(Rounding::Proven { max, cells, boxes }) => json!({"bound": max[k], "method": "proven", "cells": cells, "enclosures": boxes}),
                                Some(Rounding::Unproven(why)) => json!({"bound": null, "method": format!("not proven: {why}")}),
                            },
                            "tolerance": o.tolerance,
                            "default": o.default,
                        })
                    }).collect::<Vec<_>>(),
                })
            }
            Err(err) => json!({
                "strategy": s.name(),
                "available": false,
                "reason": err.to_string(),
            }),
        })
        .collect();
    json!({
        "controller": e.name,
        "file": loaded.path.display().to_string(),
        "inputs": inputs,
        "outputs": outputs,
        "strategies": strategies,
    })
}

//! `fuzzyc tune`: a genetic algorithm over a `.fz`'s tunable constants on
//! closed-loop scenarios ([`crate::tune`]).

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use crate::failure::{self, Failure};
use crate::plot;
use crate::tune::{GaOptions, Generation, Judged, Scenario, judge, training_scenarios, tune};
use crate::values;

/// `fuzzyc tune`
#[derive(Debug, Args)]
#[command(after_help = "What is tuned: every constant declared with a range,
  const ME = 150.0 tune 20.0 ..= 400.0;   // M of e, mm
and every breakpoint, singleton or constant written with it; and every cell
(but `_`) of a rule table marked `tune`, which may take any of its outputs'
terms:
  rules (v_l, v_r) by de, e tune { ... }
The file's own values are the first individual, so the result is never worse than the
start on the training cost.

The training scenarios: the 1.5 m circle from 1 m outside and 0.5 m
inside (Figs. 7, 8), a 1 m circle from 0.5 m outside and inside, the
Fig. 9 ellipse, the Fig. 10 polyline, and the 1.5 m circle from outside
with seeded pose noise (5 mm, 0.5°) and with 5 % slip on the right wheel. A run's cost, mm: RMS |e| after
settling + 4 per mm of it beyond 10 mm + max |e|/4 + 4 per mm of overshoot beyond 150 mm + 2 per second of
settling + 500 if it never settles (or an open path's end is not reached).

Writes the tuned file (comments and layout kept, the new values in place),
cost.svg (the best and the median cost by generation) and generations.csv
in --out, and prints each scenario's metrics before and after.

Examples:
  fuzzyc tune examples/p3dx-tunable.fz
  fuzzyc tune examples/p3dx-tunable.fz --generations 60 --population 32 --seed 3 -o tuned.fz")]
pub struct TuneArgs {
    /// The controller (`.fz`) with tunable constants: inputs (e mm, e′ mm/s), outputs (v_L, v_R mm/s).
    pub file: PathBuf,
    /// Where to write the tuned controller (default: `NAME-tuned.fz` in --out).
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Directory for the tuned file, `cost.svg` and `generations.csv`.
    #[arg(long, default_value = "out/tune", value_name = "DIR")]
    pub out: PathBuf,
    /// Generations after the first (1 to 10000).
    #[arg(long, default_value_t = 30, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub generations: u32,
    /// Controllers per generation (4 to 10000).
    #[arg(long, default_value_t = 24, value_name = "N", value_parser = clap::value_parser!(u32).range(4..=10_000))]
    pub population: u32,
    /// The seed of the search: the same seed, file and options give the
    /// same result.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Length of each run, s.
    #[arg(long, default_value_t = 90.0, value_name = "T", allow_hyphen_values = true, value_parser = values::seconds)]
    pub seconds: f32,
    /// Threads to run scenarios on (default: the machine's cores).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// How the wheels follow VEL2 (`--motion`).
    #[command(flatten)]
    pub motion: values::MotionOpt,
}

/// Runs `fuzzyc tune`.
pub fn run(args: &TuneArgs) -> Result<ExitCode, Failure> {
    failure::prepare_dir(&args.out, "--out")?;
    // Loading checks the file and prints its diagnostics as every command does.
    let loaded = failure::load(&args.file)?;
    let source = loaded.source.clone();
    let name = loaded.engine.name.clone();
    loaded.into_controller()?;
    let tunables = fuzzy_dsl::tune::tunables(&source).map_err(|d| {
        Failure::Usage(format!(
            "{}: {}",
            args.file.display(),
            d.0.first().map_or("cannot be read", |d| d.message.as_str())
        ))
    })?;
    if tunables.is_empty() {
        return Err(Failure::Usage(format!(
            "{}: no tunable constant or table: declare a constant with a range, \
             e.g. `const ME = 150.0 tune 20.0 ..= 400.0;`, or mark a rule table \
             `rules (v_l, v_r) by de, e tune {{ ... }}`",
            args.file.display()
        )));
    }
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| args.out.join(format!("{}-tuned.fz", stem(&args.file))));
    let threads = args.threads.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        |n| n as usize,
    );
    let scenarios = training_scenarios(args.motion.model(), args.seconds);
    let opts = GaOptions {
        population: args.population as usize,
        generations: args.generations as usize,
        seed: args.seed,
        threads,
    };
    eprintln!(
        "tuning {} of `{name}` ({}) on {} scenarios of {} s ({} motion): {} generations of {}, seed {}, {threads} threads ...",
        tunables
            .iter()
            .map(|t| t.name.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        args.file.display(),
        scenarios.len(),
        args.seconds,
        args.motion.model(),
        opts.generations,
        opts.population,
        opts.seed
    );
    let start_values: Vec<f64> = tunables.iter().map(|t| t.value).collect();
    let before = judge(&source, &tunables, &start_values, &scenarios, threads)
        .map_err(|e| Failure::Usage(format!("{}: {e}", args.file.display())))?;
    let bar = progress_bar(opts.generations as u64 + 1);
    let started = Instant::now();
    let tuned = tune(&source, &tunables, &scenarios, &opts, |g: &Generation| {
        let line = format!(
            "generation {:>3}: best {:.1} mm, median {}",
            g.index,
            g.best,
            cost_text(g.median)
        );
        match &bar {
            Some(b) => {
                b.set_message(line);
                b.inc(1);
            }
            None => eprintln!("{line} ({:.0} s)", started.elapsed().as_secs_f32()),
        }
    })
    .map_err(|e| Failure::Usage(format!("{}: {e}", args.file.display())))?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let after = judge(&source, &tunables, &tuned.values, &scenarios, threads)
        .map_err(|e| Failure::Usage(format!("tuned values: {e}")))?;
    let text = fuzzy_dsl::tune::with_values(&source, &tunables, &tuned.values);
    std::fs::write(&output, &text).map_err(|e| Failure::Io(output.clone(), e))?;
    let out = Some(args.out.as_path());
    failure::write_output(
        out,
        "generations.csv",
        &history_csv(&tunables, &tuned.history),
    )?;
    failure::write_output(out, "cost.svg", &cost_svg(&name, &tuned.history)?)?;
    print!(
        "{}",
        report(&tunables, &tuned.values, &scenarios, &before, &after)
    );
    eprintln!(
        "wrote {} (cost {:.1} → {:.1} mm) and cost.svg, generations.csv in {} ({:.0} s)",
        output.display(),
        before.cost,
        after.cost,
        args.out.display(),
        started.elapsed().as_secs_f32()
    );
    Ok(ExitCode::SUCCESS)
}

fn stem(p: &Path) -> String {
    p.file_stem()
        .map_or_else(|| "controller".into(), |s| s.to_string_lossy().into_owned())
}

fn cost_text(c: f64) -> String {
    if c == f64::MAX {
        "(invalid)".into()
    } else {
        format!("{c:.1} mm")
    }
}

/// A bar on a terminal; `None` elsewhere (a line a generation instead).
fn progress_bar(len: u64) -> Option<ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = ProgressBar::new(len);
    let style = ProgressStyle::with_template("{bar:30} {pos}/{len} generations, {elapsed} {msg}")
        .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    Some(bar)
}

fn history_csv(tunables: &[fuzzy_dsl::tune::Tunable], history: &[Generation]) -> String {
    let mut s = String::from("generation,best_mm,median_mm");
    for t in tunables {
        let _ = write!(s, ",{}", t.name);
    }
    s.push('\n');
    for g in history {
        let median = if g.median == f64::MAX {
            String::new()
        } else {
            format!("{:.3}", g.median)
        };
        let _ = write!(s, "{},{:.3},{median}", g.index, g.best);
        for v in &g.values {
            let _ = write!(s, ",{v}");
        }
        s.push('\n');
    }
    s
}

fn cost_svg(name: &str, history: &[Generation]) -> Result<String, Failure> {
    let best: Vec<(f32, f32)> = history
        .iter()
        .map(|g| (g.index as f32, g.best as f32))
        .collect();
    let median: Vec<(f32, f32)> = history
        .iter()
        .filter(|g| g.median < f64::MAX)
        .map(|g| (g.index as f32, g.median as f32))
        .collect();
    Ok(plot::time_series(
        &format!("Tuning `{name}`: cost by generation"),
        "cost, mm",
        &[
            ("best so far".to_string(), best),
            ("median of the generation".to_string(), median),
        ],
    )?)
}

/// The tuned values and each scenario's metrics before and after, as a
/// markdown table.
fn report(
    tunables: &[fuzzy_dsl::tune::Tunable],
    values: &[f64],
    scenarios: &[Scenario],
    before: &Judged,
    after: &Judged,
) -> String {
    let mut s = String::from("| constant | before | after | range |\n|---|---:|---:|---|\n");
    for (t, v) in tunables.iter().zip(values) {
        if t.is_cell() {
            let text = |i: f64| t.choices[(i.max(0.0) as usize).min(t.choices.len() - 1)].clone();
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} choices |",
                t.name,
                text(t.value),
                text(*v),
                t.choices.len()
            );
        } else {
            let _ = writeln!(
                s,
                "| {} | {} | {v} | {} ..= {} |",
                t.name, t.value, t.lo, t.hi
            );
        }
    }
    s.push_str(
        "\n| scenario | settling s | RMS mm | max mm | overshoot mm | cost |\n\
         |---|---:|---:|---:|---:|---:|\n",
    );
    for (sc, ((m0, c0), (m1, c1))) in scenarios.iter().zip(before.runs.iter().zip(&after.runs)) {
        let settle =
            |m: &fuzzy_sim::Metrics| m.settling_s.map_or("—".to_string(), |t| format!("{t:.1}"));
        let _ = writeln!(
            s,
            "| {} | {} → {} | {:.1} → {:.1} | {:.1} → {:.1} | {:.0} → {:.0} | {:.1} → {:.1} |",
            sc.name,
            settle(m0),
            settle(m1),
            m0.rms_mm,
            m1.rms_mm,
            m0.max_mm,
            m1.max_mm,
            m0.overshoot_mm,
            m1.overshoot_mm,
            c0,
            c1
        );
    }
    let _ = writeln!(
        s,
        "| **mean** | | | | | {:.1} → {:.1} |",
        before.cost, after.cost
    );
    s
}

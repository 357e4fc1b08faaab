//! Tuning a `.fz` controller's tunable constants (`const M = 150.0 tune
//! 20.0 ..= 400.0;`, see [`fuzzy_dsl::tune`]) by a genetic algorithm, the
//! paper's future work, on closed-loop scenarios.
//!
//! - A **scenario** is a path, a start and the simulator's options
//!   ([`Scenario`]); [`training_scenarios`] is the default set: the paper's
//!   circle of 1.5 m from outside and inside (Figs. 7, 8), a 1 m circle
//!   from both sides, the Fig. 9 ellipse, the Fig. 10 polyline and the
//!   1.5 m circle again with seeded pose noise and with wheel slip.
//! - The **cost** of a run ([`run_cost`]) is RMS |e| after settling plus
//!   penalties: 4 mm per mm of RMS beyond 10 mm and per mm of overshoot
//!   beyond 150 mm (the goal), a quarter of max |e| after settling, 2 mm
//!   per second of settling time, and 500 mm for a run that
//!   never settles (or an open path whose end is not reached). A
//!   controller's cost is the mean over the scenarios.
//! - The **algorithm** ([`tune`]) is a real-coded genetic algorithm over
//!   each constant's range scaled to [0, 1]: tournament selection of 3,
//!   blend crossover (BLX-0.3), Gaussian mutation, the two best kept
//!   unchanged. The first individual is the file's own values, so the
//!   result is never worse than the start on the training cost. Each value
//!   is rounded to a thousandth of its range before it is evaluated, so
//!   the file written is exactly the controller measured. Everything
//!   random comes from one seed: the same seed, file and scenarios give
//!   the same result on any number of threads.
//! - Runs are spread over threads (`threads`), one controller and
//!   scenario at a time.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use fuzzy_dsl::tune::{Tunable, with_values};
use fuzzy_runtime::control::Signal;
use fuzzy_runtime::kinematics::Pose;
use fuzzy_sim::{Metrics, Motion, OwnedPathSpec, Rng, SensorNoise, SimOptions};

use crate::evaluators::{self, Backend, Evaluator};
use crate::paper::{FIG10_POINTS, figures};

/// One closed-loop run the controller is judged on.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// A short name for tables.
    pub name: String,
    /// The path.
    pub path: OwnedPathSpec,
    /// Start, length, motion model, noise.
    pub opts: SimOptions,
}

impl Scenario {
    /// A run called `name` on `path` from `start` (x, y mm and the heading
    /// in degrees from the x-axis), `seconds` long on `motion`, with the
    /// rest of `more` (noise, slip).
    pub fn new(
        name: &str,
        path: OwnedPathSpec,
        start: (f32, f32, f32),
        seconds: f32,
        motion: Motion,
        more: SimOptions,
    ) -> Self {
        Scenario {
            name: name.to_string(),
            path,
            opts: SimOptions {
                start: Pose::from_p2os(start.0, start.1, start.2.to_radians()),
                seconds,
                motion,
                ..more
            },
        }
    }
}

/// The default training set on `motion`, each run `seconds` long: the
/// paper's 1.5 m circle from 1 m outside and 0.5 m inside (Figs. 7, 8),
/// a 1 m circle from 0.5 m outside and inside, the Fig. 9 ellipse and the
/// Fig. 10 polyline from their figures' starts, and the 1.5 m circle from
/// outside twice more: with the pose noise of `--noise-seed 1` (5 mm,
/// 0.5°), and with the right wheel slipping ([`TRAINING_SLIP`]).
pub fn training_scenarios(motion: Motion, seconds: f32) -> Vec<Scenario> {
    let figs = figures();
    let fig = |id: &str| figs.iter().find(|f| f.id == id).cloned();
    let mut out = Vec::new();
    let mut push = |name: &str, path: OwnedPathSpec, start: (f32, f32, f32), noise| {
        let more = SimOptions {
            noise,
            ..SimOptions::default()
        };
        out.push(Scenario::new(name, path, start, seconds, motion, more));
    };
    for (id, name) in [
        ("fig7-circle-outside", "circle 1.5 m, 1 m outside"),
        ("fig8-circle-inside", "circle 1.5 m, 0.5 m inside"),
    ] {
        if let Some(f) = fig(id) {
            push(name, f.path, f.start, None);
        }
    }
    let small = OwnedPathSpec::Circle {
        center: (0.0, 0.0),
        radius: 1000.0,
    };
    push(
        "circle 1 m, 0.5 m outside",
        small.clone(),
        (1500.0, 0.0, 90.0),
        None,
    );
    push("circle 1 m, 0.5 m inside", small, (500.0, 0.0, 90.0), None);
    if let Some(f) = fig("fig9-ellipse") {
        push("ellipse (Fig. 9)", f.path, f.start, None);
    }
    push(
        "polyline (Fig. 10)",
        OwnedPathSpec::Polyline {
            points: FIG10_POINTS.to_vec(),
            closed: false,
        },
        (-500.0, -400.0, 0.0),
        None,
    );
    if let Some(f) = fig("fig7-circle-outside") {
        let noise = Some(SensorNoise {
            seed: 1,
            position_mm: 5.0,
            heading_rad: 0.5f32.to_radians(),
        });
        push(
            "circle 1.5 m, outside, noise",
            f.path.clone(),
            f.start,
            noise,
        );
        let slip = SimOptions {
            slip: TRAINING_SLIP,
            ..SimOptions::default()
        };
        out.push(Scenario::new(
            "circle 1.5 m, outside, slip",
            f.path,
            f.start,
            seconds,
            motion,
            slip,
        ));
    }
    out
}

/// The wheel slip of the training set's slipping run, `[left, right]`: the
/// right wheel, the outer one on a counter-clockwise circle, loses 5 %.
pub const TRAINING_SLIP: [f32; 2] = [0.0, 0.05];

/// The penalty for a run that never settles (or an open path whose end is
/// not reached), mm.
pub const UNSETTLED_MM: f64 = 500.0;

/// The RMS |e| after settling allowed without its extra penalty, mm: the
/// goal a tuned follower is held to.
pub const RMS_FREE_MM: f64 = 10.0;

/// The extra cost per mm of RMS beyond [`RMS_FREE_MM`] and per mm of
/// overshoot beyond [`OVERSHOOT_FREE_MM`].
pub const GOAL_PENALTY: f64 = 20.0;

/// The overshoot allowed without penalty, mm.
pub const OVERSHOOT_FREE_MM: f64 = 150.0;

/// The cost of one run, mm (see the module's documentation).
pub fn run_cost(m: &Metrics, scenario: &Scenario) -> f64 {
    let open = scenario.path.is_open();
    let settled = m.settling_s.is_some() && (!open || m.finished);
    let settling = f64::from(m.settling_s.unwrap_or(scenario.opts.seconds));
    let cost = f64::from(m.rms_mm)
        + GOAL_PENALTY * (f64::from(m.rms_mm) - RMS_FREE_MM).max(0.0)
        + 0.25 * f64::from(m.max_mm)
        + GOAL_PENALTY * (f64::from(m.overshoot_mm) - OVERSHOOT_FREE_MM).max(0.0)
        + 2.0 * settling
        + if settled { 0.0 } else { UNSETTLED_MM };
    if cost.is_finite() { cost } else { f64::MAX }
}

/// A controller's runs on every scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Judged {
    /// The mean of the runs' costs (`f64::MAX` when the values do not make
    /// a valid controller).
    pub cost: f64,
    /// Each scenario's metrics and cost, in the scenarios' order (empty
    /// when the values do not make a valid controller).
    pub runs: Vec<(Metrics, f64)>,
}

/// Why the values given do not make a controller.
fn controller_of(source: &str) -> Result<(Evaluator, Vec<Signal>), String> {
    let checked = fuzzy_dsl::compile(source);
    let Some(c) = checked.controller else {
        let first = checked
            .diagnostics
            .0
            .iter()
            .find(|d| d.is_error())
            .map_or_else(
                || "not in the fixed-point class".to_string(),
                |d| d.message.clone(),
            );
        return Err(first);
    };
    let signals = evaluators::signals(&c).map_err(|e| e.to_string())?;
    let ev = Evaluator::new(&c, Backend::Interp).map_err(|e| e.to_string())?;
    Ok((ev, signals))
}

/// `source` with `values` for `tunables`, run on every scenario, on up to
/// `threads` threads.
pub fn judge(
    source: &str,
    tunables: &[Tunable],
    values: &[f64],
    scenarios: &[Scenario],
    threads: usize,
) -> Result<Judged, String> {
    let text = with_values(source, tunables, values);
    controller_of(&text)?;
    let jobs: Vec<(usize, usize)> = (0..scenarios.len()).map(|s| (0, s)).collect();
    let runs: Vec<(Metrics, f64)> = run_jobs(&[text], scenarios, &jobs, threads)
        .into_iter()
        .collect::<Option<_>>()
        .ok_or("the controller could not be run")?;
    Ok(Judged {
        cost: mean_cost(&runs),
        runs,
    })
}

fn mean_cost(runs: &[(Metrics, f64)]) -> f64 {
    if runs.is_empty() || runs.iter().any(|(_, c)| *c == f64::MAX) {
        return f64::MAX;
    }
    runs.iter().map(|(_, c)| c).sum::<f64>() / runs.len() as f64
}

/// Runs `(text, scenario)` jobs on up to `threads` threads; `None` where
/// the text is not a valid controller.
fn run_jobs(
    texts: &[String],
    scenarios: &[Scenario],
    jobs: &[(usize, usize)],
    threads: usize,
) -> Vec<Option<(Metrics, f64)>> {
    let next = AtomicUsize::new(0);
    let out: Mutex<Vec<Option<(Metrics, f64)>>> = Mutex::new(vec![None; jobs.len()]);
    let work = || {
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            let Some(&(t, s)) = jobs.get(i) else { break };
            let result = controller_of(&texts[t]).ok().map(|(ev, signals)| {
                let sc = &scenarios[s];
                let m = Metrics::of(&evaluators::simulate(ev, &signals, &sc.path, &sc.opts));
                let c = run_cost(&m, sc);
                (m, c)
            });
            out.lock().unwrap_or_else(|e| e.into_inner())[i] = result;
        }
    };
    std::thread::scope(|scope| {
        for _ in 1..threads.max(1) {
            scope.spawn(work);
        }
        work();
    });
    out.into_inner().unwrap_or_else(|e| e.into_inner())
}

/// The genetic algorithm's settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GaOptions {
    /// Individuals per generation (at least 4).
    pub population: usize,
    /// Generations after the first.
    pub generations: usize,
    /// The seed of everything random.
    pub seed: u64,
    /// Threads to run scenarios on.
    pub threads: usize,
}

impl Default for GaOptions {
    fn default() -> Self {
        Self {
            population: 24,
            generations: 30,
            seed: 1,
            threads: 1,
        }
    }
}

/// One generation's summary.
#[derive(Debug, Clone, PartialEq)]
pub struct Generation {
    /// 0 for the first (random) population.
    pub index: usize,
    /// The best cost so far, mm.
    pub best: f64,
    /// The median cost of this generation, mm (`f64::MAX` if over half
    /// its individuals are not valid controllers).
    pub median: f64,
    /// The best values so far.
    pub values: Vec<f64>,
}

/// What [`tune`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct Tuned {
    /// The best values, in the tunables' order.
    pub values: Vec<f64>,
    /// Their cost, mm.
    pub cost: f64,
    /// Every generation, the first included.
    pub history: Vec<Generation>,
}

/// The genes' resolution: a value is rounded to this fraction of its range.
const STEPS: f64 = 1000.0;

fn decode(tunables: &[Tunable], genes: &[f64]) -> Vec<f64> {
    tunables
        .iter()
        .zip(genes)
        .map(|(t, &g)| {
            if t.is_cell() {
                // One of the cell's choices, each an equal share of [0, 1].
                let n = t.choices.len();
                return ((g.clamp(0.0, 1.0) * n as f64).floor() as usize).min(n - 1) as f64;
            }
            let g = (g.clamp(0.0, 1.0) * STEPS).round() / STEPS;
            let v = t.lo + g * (t.hi - t.lo);
            // Rounded to the grid's own decimals, so the file reads well.
            let step = (t.hi - t.lo) / STEPS;
            let digits = (1.0 - step.log10().floor()).clamp(0.0, 12.0) as i32;
            let p = 10f64.powi(digits);
            ((v * p).round() / p).clamp(t.lo, t.hi)
        })
        .collect()
}

fn encode(t: &Tunable) -> f64 {
    if t.is_cell() {
        // The middle of the choice's share.
        return ((t.value + 0.5) / t.choices.len() as f64).clamp(0.0, 1.0);
    }
    ((t.value - t.lo) / (t.hi - t.lo)).clamp(0.0, 1.0)
}

/// Folds `g` back into [0, 1] (a step past an end comes back from it).
fn reflect(g: f64) -> f64 {
    let g = g.rem_euclid(2.0);
    if g > 1.0 { 2.0 - g } else { g }
}

/// Tunes `tunables` of `source` on `scenarios`; `progress` hears every
/// generation. An error if the file's own values are not a valid
/// controller.
pub fn tune(
    source: &str,
    tunables: &[Tunable],
    scenarios: &[Scenario],
    opts: &GaOptions,
    mut progress: impl FnMut(&Generation),
) -> Result<Tuned, String> {
    controller_of(source)?;
    let n = tunables.len();
    let pop = opts.population.max(4);
    let mut rng = Rng::new(opts.seed);
    let mut uniform = move || f64::from(rng.uniform());
    let mut genes: Vec<Vec<f64>> = Vec::with_capacity(pop);
    genes.push(tunables.iter().map(encode).collect());
    while genes.len() < pop {
        genes.push((0..n).map(|_| uniform()).collect());
    }
    let mut costs = evaluate(source, tunables, &genes, scenarios, opts.threads);
    let mut best = (costs[0], genes[0].clone());
    let mut history = Vec::new();
    let mut note = |index: usize, costs: &[f64], genes: &[Vec<f64>], best: &mut (f64, Vec<f64>)| {
        for (c, g) in costs.iter().zip(genes) {
            if *c < best.0 {
                *best = (*c, g.clone());
            }
        }
        let mut sorted = costs.to_vec();
        sorted.sort_by(f64::total_cmp);
        let g = Generation {
            index,
            best: best.0,
            median: sorted[sorted.len() / 2],
            values: decode(tunables, &best.1),
        };
        progress(&g);
        history.push(g);
    };
    note(0, &costs, &genes, &mut best);
    for index in 1..=opts.generations {
        let mut order: Vec<usize> = (0..pop).collect();
        order.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]));
        // The two best go on unchanged.
        let mut next: Vec<Vec<f64>> = order.iter().take(2).map(|&i| genes[i].clone()).collect();
        let pick = |uniform: &mut dyn FnMut() -> f64| {
            let mut winner = (uniform() * pop as f64) as usize % pop;
            for _ in 1..3 {
                let other = (uniform() * pop as f64) as usize % pop;
                if costs[other] < costs[winner] {
                    winner = other;
                }
            }
            winner
        };
        while next.len() < pop {
            let (a, b) = (pick(&mut uniform), pick(&mut uniform));
            let child: Vec<f64> = (0..n)
                .map(|k| {
                    let (x, y) = (genes[a][k], genes[b][k]);
                    let (lo, hi) = (x.min(y), x.max(y));
                    let span = hi - lo;
                    // BLX-0.3: anywhere in the parents' interval widened by
                    // 30 % of it on each side.
                    let mut g = lo - 0.3 * span + uniform() * 1.6 * span;
                    if uniform() < 1.0 / n as f64 {
                        g += 0.1 * normal(&mut uniform);
                    }
                    reflect(g)
                })
                .collect();
            next.push(child);
        }
        genes = next;
        costs = evaluate(source, tunables, &genes, scenarios, opts.threads);
        note(index, &costs, &genes, &mut best);
    }
    Ok(Tuned {
        values: decode(tunables, &best.1),
        cost: best.0,
        history,
    })
}

/// A standard normal deviate from two uniforms (Box–Muller).
fn normal(uniform: &mut dyn FnMut() -> f64) -> f64 {
    let u1 = uniform().max(1e-12);
    let u2 = uniform();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Each individual's mean cost over the scenarios.
fn evaluate(
    source: &str,
    tunables: &[Tunable],
    genes: &[Vec<f64>],
    scenarios: &[Scenario],
    threads: usize,
) -> Vec<f64> {
    let texts: Vec<String> = genes
        .iter()
        .map(|g| with_values(source, tunables, &decode(tunables, g)))
        .collect();
    let jobs: Vec<(usize, usize)> = (0..texts.len())
        .flat_map(|t| (0..scenarios.len()).map(move |s| (t, s)))
        .collect();
    let results = run_jobs(&texts, scenarios, &jobs, threads);
    results
        .chunks(scenarios.len().max(1))
        .map(|runs| {
            let runs: Option<Vec<(Metrics, f64)>> = runs.iter().cloned().collect();
            runs.map_or(f64::MAX, |r| mean_cost(&r))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn source() -> String {
        std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../examples/p3dx-corrected.fz"
        ))
        .unwrap()
        .replace("const ME = 150.0;", "const ME = 150.0 tune 20.0 ..= 400.0;")
        .replace("const MD = 100.0;", "const MD = 100.0 tune 20.0 ..= 400.0;")
    }

    fn two_circles() -> Vec<Scenario> {
        training_scenarios(Motion::Simulator, 40.0)
            .into_iter()
            .filter(|s| {
                s.name.starts_with("circle 1.5 m, 1 m")
                    || s.name.starts_with("circle 1 m, 0.5 m out")
            })
            .collect()
    }

    /// Table 1 as printed, every cell tunable: the tuner's table settles
    /// on both circles, where the printed one never does.
    #[test]
    fn tuning_the_printed_tables_cells_makes_it_settle() {
        let src = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../examples/p3dx.fz"
        ))
        .unwrap()
        .replace(
            "rules (v_l, v_r) by de, e {",
            "rules (v_l, v_r) by de, e tune {",
        );
        let t = fuzzy_dsl::tune::tunables(&src).unwrap();
        assert_eq!(t.len(), 9);
        assert!(t.iter().all(|t| t.choices.len() == 9));
        let scenarios = two_circles();
        let opts = GaOptions {
            population: 16,
            generations: 12,
            seed: 1,
            threads: 2,
        };
        let start = judge(
            &src,
            &t,
            &t.iter().map(|t| t.value).collect::<Vec<_>>(),
            &scenarios,
            2,
        )
        .unwrap();
        assert!(start.runs.iter().all(|(m, _)| m.settling_s.is_none()));
        let r = tune(&src, &t, &scenarios, &opts, |_| {}).unwrap();
        let tuned = with_values(&src, &t, &r.values);
        // The file written reads back as the cells measured.
        let back: Vec<f64> = fuzzy_dsl::tune::tunables(&tuned)
            .unwrap()
            .iter()
            .map(|t| t.value)
            .collect();
        assert_eq!(back, r.values, "{tuned}");
        let again = judge(&src, &t, &r.values, &scenarios, 2).unwrap();
        assert_eq!(again.cost, r.cost);
        assert!(
            again.runs.iter().all(|(m, _)| m.settling_s.is_some()),
            "{tuned}\n{:?}",
            again.runs
        );
        assert!(r.cost < start.cost / 10.0, "{} vs {}", r.cost, start.cost);
    }

    #[test]
    fn the_default_scenarios_are_the_papers_and_more() {
        let s = training_scenarios(Motion::Simulator, 90.0);
        assert_eq!(s.len(), 8);
        assert!(s.iter().all(|s| s.opts.seconds == 90.0));
        assert_eq!(s.iter().filter(|s| s.opts.noise.is_some()).count(), 1);
        let slipping: Vec<_> = s.iter().filter(|s| s.opts.slip != [0.0, 0.0]).collect();
        assert_eq!(slipping.len(), 1);
        assert_eq!(slipping[0].opts.slip, TRAINING_SLIP);
        assert_eq!(s.iter().filter(|s| s.path.is_open()).count(), 1);
    }

    #[test]
    fn tuning_is_reproducible_never_worse_and_writes_what_it_measured() {
        let src = source();
        let t = fuzzy_dsl::tune::tunables(&src).unwrap();
        let scenarios = two_circles();
        let opts = GaOptions {
            population: 8,
            generations: 3,
            seed: 7,
            threads: 2,
        };
        let start = judge(&src, &t, &[150.0, 100.0], &scenarios, 1).unwrap();
        let a = tune(&src, &t, &scenarios, &opts, |_| {}).unwrap();
        let b = tune(
            &src,
            &t,
            &scenarios,
            &GaOptions { threads: 1, ..opts },
            |_| {},
        )
        .unwrap();
        assert_eq!(a, b, "same seed, same result on 1 or 2 threads");
        assert!(a.cost <= start.cost, "{} > {}", a.cost, start.cost);
        assert_eq!(a.history.len(), 4);
        assert!(a.history.windows(2).all(|w| w[1].best <= w[0].best));
        // The values written are the ones measured.
        let again = judge(&src, &t, &a.values, &scenarios, 2).unwrap();
        assert_eq!(again.cost, a.cost);
        for (v, t) in a.values.iter().zip(&t) {
            assert!((t.lo..=t.hi).contains(v));
        }
        let other = tune(&src, &t, &scenarios, &GaOptions { seed: 8, ..opts }, |_| {}).unwrap();
        assert_ne!(other.history, a.history, "another seed searches elsewhere");
    }

    #[test]
    fn values_that_break_the_controller_cost_the_most_and_do_not_stop_the_run() {
        // Z's breakpoints cross N's when ME is negative: the range allows it,
        // the checker does not.
        let src = source().replace(
            "tune 20.0 ..= 400.0;   // M",
            "tune -400.0 ..= 400.0;   // M",
        );
        let t = fuzzy_dsl::tune::tunables(&src).unwrap();
        let scenarios = two_circles();
        assert!(judge(&src, &t, &[-100.0, 100.0], &scenarios, 1).is_err());
        let genes = vec![vec![0.0, 0.5], vec![encode(&t[0]), encode(&t[1])]];
        let costs = evaluate(&src, &t, &genes, &scenarios, 2);
        assert_eq!(costs[0], f64::MAX);
        assert!(costs[1] < f64::MAX);
    }

    #[test]
    fn decoding_rounds_to_the_grid_and_stays_in_range() {
        let t = Tunable {
            name: "M".into(),
            value: 150.0,
            lo: 20.0,
            hi: 400.0,
            value_span: fuzzy_dsl::Span::new(0, 0),
            choices: Vec::new(),
        };
        assert_eq!(decode(std::slice::from_ref(&t), &[0.5]), vec![210.0]);
        assert_eq!(decode(std::slice::from_ref(&t), &[0.12345]), vec![66.74]);
        assert_eq!(decode(std::slice::from_ref(&t), &[2.0]), vec![400.0]);
        // A cell of four choices: a quarter of [0, 1] each, and back to the
        // middle of its quarter.
        let cell = Tunable {
            name: "cell N/Z".into(),
            value: 2.0,
            lo: 0.0,
            hi: 3.0,
            value_span: fuzzy_dsl::Span::new(0, 0),
            choices: ["A", "B", "C", "D"].map(String::from).to_vec(),
        };
        let one = std::slice::from_ref(&cell);
        assert_eq!(decode(one, &[0.0]), vec![0.0]);
        assert_eq!(decode(one, &[0.26]), vec![1.0]);
        assert_eq!(decode(one, &[1.0]), vec![3.0]);
        assert_eq!(decode(one, &[encode(&cell)]), vec![2.0]);
        assert_eq!(reflect(1.25), 0.75);
        assert_eq!(reflect(-0.25), 0.25);
    }
}

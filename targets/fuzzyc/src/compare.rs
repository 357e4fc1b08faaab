//! Path followers side by side (`fuzzyc compare`, `docs/control.md`): each
//! controller on the tuner's training scenarios and on held-out ones it was
//! never tuned on, every tuned controller (one with tunable constants)
//! every way it runs (fixed point with each strategy it takes, the
//! per-wheel motion model), and the last controller's trajectories on the
//! paper's four figures.
//!
//! Every run is [`crate::evaluators::simulate`], the closed loop `fuzzyc
//! sim` runs, so any row can be rerun by hand with the options the
//! scenario table lists.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use fuzzy_dsl::ir::Controller as Ir;
use fuzzy_runtime::control::Signal;
use fuzzy_sim::spec::{OwnedPathSpec, outline};
use fuzzy_sim::{Metrics, Motion, SensorNoise, SimOptions};
use fuzzy_targets::lower::{LowerOptions, Strategy};
use fuzzy_targets::plan_file::{self, PlanFile};

use crate::evaluators::{self, Backend, Evaluator};
use crate::paper::{PaperError, figures};
use crate::plot::{self, Run};
use crate::tune::{Scenario, training_scenarios};

/// The length of every run, s (an open path ends it earlier).
pub const SECONDS: f32 = 90.0;

/// One controller to compare.
#[derive(Debug, Clone)]
pub struct Entry {
    /// The file, as the report names it (`examples/p3dx-tuned.fz`).
    pub file: String,
    /// Its text (for its plan file's key).
    pub source: String,
    /// The checked controller.
    pub controller: Ir,
    /// Its plan file, if there is one beside it: the fixed-point runs take
    /// their lowering from it instead of searching again.
    pub plan: Option<PlanFile>,
}

impl Entry {
    /// The names of the signals it takes, `e, de, curvature`.
    fn inputs(&self) -> String {
        evaluators::signals(&self.controller)
            .map(|s| s.iter().map(|s| s.name()).collect::<Vec<_>>().join(", "))
            .unwrap_or_default()
    }
}

/// A scenario and the set it belongs to.
#[derive(Debug, Clone)]
pub struct Case {
    /// `training` or `held out`.
    pub set: &'static str,
    /// The run.
    pub scenario: Scenario,
}

/// The held-out scenarios on `motion`, each `seconds` long: other radii,
/// a start at the centre, a tighter ellipse, polylines with sharper bends
/// (open with 60°, a closed square with 90°), more noise and another slip.
/// None of them is in [`training_scenarios`].
pub fn held_out_scenarios(motion: Motion, seconds: f32) -> Vec<Scenario> {
    let mut out = Vec::new();
    let mut push = |name: &str, path: OwnedPathSpec, start: (f32, f32, f32), more: SimOptions| {
        out.push(Scenario::new(name, path, start, seconds, motion, more));
    };
    let circle = |r: f32| OwnedPathSpec::Circle {
        center: (0.0, 0.0),
        radius: r,
    };
    let plain = SimOptions::default();
    push(
        "circle 2 m, 0.5 m outside",
        circle(2000.0),
        (2500.0, 0.0, 90.0),
        plain.clone(),
    );
    push(
        "circle 0.75 m, 0.35 m inside",
        circle(750.0),
        (400.0, 0.0, 90.0),
        plain.clone(),
    );
    push(
        "circle 1.2 m, from the centre",
        circle(1200.0),
        (0.0, 0.0, 0.0),
        plain.clone(),
    );
    push(
        "ellipse, semi-axes 1.8 m and 1.0 m",
        OwnedPathSpec::Ellipse {
            focus1: (-1500.0, 0.0),
            focus2: (1500.0, 0.0),
            k: 3600.0,
        },
        (2300.0, 0.0, 90.0),
        plain.clone(),
    );
    push(
        "polyline, 60° bends",
        OwnedPathSpec::Polyline {
            points: vec![
                (0.0, 0.0),
                (2000.0, 0.0),
                (3000.0, 1732.0),
                (5000.0, 1732.0),
                (6000.0, 0.0),
                (8000.0, 0.0),
            ],
            closed: false,
        },
        (-500.0, -300.0, 0.0),
        plain.clone(),
    );
    push(
        "square 3 m, closed, 90° corners",
        OwnedPathSpec::Polyline {
            points: vec![(0.0, 0.0), (3000.0, 0.0), (3000.0, 3000.0), (0.0, 3000.0)],
            closed: true,
        },
        (500.0, -300.0, 0.0),
        plain.clone(),
    );
    push(
        "circle 1.5 m, outside, noise 10 mm, 1°",
        circle(1500.0),
        (2500.0, 0.0, 90.0),
        SimOptions {
            noise: Some(SensorNoise {
                seed: 7,
                position_mm: 10.0,
                heading_rad: 1.0f32.to_radians(),
            }),
            ..plain.clone()
        },
    );
    push(
        "circle 1 m, outside, left wheel slip 8 %",
        circle(1000.0),
        (1500.0, 0.0, 90.0),
        SimOptions {
            slip: [0.08, 0.0],
            ..plain.clone()
        },
    );
    out
}

/// The scenarios of the report: training, then held out.
pub fn scenarios(motion: Motion) -> Vec<Case> {
    let train = training_scenarios(motion, SECONDS)
        .into_iter()
        .map(|scenario| Case {
            set: "training",
            scenario,
        });
    let held = held_out_scenarios(motion, SECONDS)
        .into_iter()
        .map(|scenario| Case {
            set: "held out",
            scenario,
        });
    train.chain(held).collect()
}

/// One way of running a controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variant {
    /// The evaluator.
    pub backend: Backend,
    /// The motion model.
    pub motion: Motion,
}

impl Variant {
    /// The main runs: the interpreter on the simulator's model (`fuzzyc
    /// sim`'s and `fuzzyc tune`'s defaults).
    pub const MAIN: Variant = Variant {
        backend: Backend::Interp,
        motion: Motion::Simulator,
    };

    fn label(&self) -> String {
        format!("{}, {} motion", self.backend, self.motion)
    }
}

/// An evaluator of `entry` with `backend`; fixed point from its plan file
/// when the file has an entry for it.
fn evaluator(entry: &Entry, backend: Backend) -> Result<Evaluator, PaperError> {
    let Backend::Fixed(strategy) = backend else {
        return Evaluator::new(&entry.controller, backend).map_err(PaperError::Evaluator);
    };
    let opts = LowerOptions {
        strategy: Some(strategy),
        ..LowerOptions::default()
    };
    let (plan, _) = plan_file::lower(&entry.source, &entry.controller, &opts, entry.plan.as_ref())
        .map_err(|e| PaperError::Evaluator(evaluators::EvaluatorError::Lower(e)))?;
    // The shape check `Evaluator::new` makes.
    evaluators::signals(&entry.controller).map_err(PaperError::Evaluator)?;
    Ok(Evaluator::Fixed(Box::new(plan)))
}

fn run(ev: &Evaluator, signals: &[Signal], s: &Scenario, motion: Motion) -> Metrics {
    let opts = SimOptions {
        motion,
        ..s.opts.clone()
    };
    Metrics::of(&evaluators::simulate(ev.clone(), signals, &s.path, &opts))
}

/// One variant's runs, one per scenario.
pub type VariantRuns = (Variant, Vec<Metrics>);

/// What was measured.
#[derive(Debug, Clone)]
pub struct Report {
    /// The controllers, in order.
    pub files: Vec<(String, String)>,
    /// The scenarios, in order.
    pub scenarios: Vec<Case>,
    /// `main[c][s]`: controller `c` on scenario `s`, [`Variant::MAIN`].
    pub main: Vec<Vec<Metrics>>,
    /// The tuned controllers' other variants (those with tunable
    /// constants, by their index in `files`): each with one run per
    /// scenario.
    pub variants: Vec<(usize, Vec<VariantRuns>)>,
    /// Files written.
    pub written: Vec<PathBuf>,
}

/// The variants a tuned controller is also run with: fixed point with
/// each strategy it takes, and the per-wheel model.
fn variants_of(c: &Ir) -> Vec<Variant> {
    let mut v = vec![Variant {
        backend: Backend::Fixed(Strategy::Inline),
        motion: Motion::Simulator,
    }];
    if c.inputs.len() <= 2 {
        v.push(Variant {
            backend: Backend::Fixed(Strategy::Table),
            motion: Motion::Simulator,
        });
    }
    v.push(Variant {
        backend: Backend::Interp,
        motion: Motion::Wheels,
    });
    v
}

/// Runs every controller on every scenario, writes `control.md` and the
/// last controller's trajectories on Figs. 7–10 (`control-figN-*.svg`)
/// into `dir`. `progress` hears a line per stage.
pub fn write_control(
    entries: &[Entry],
    dir: &Path,
    mut progress: impl FnMut(&str),
) -> Result<Report, PaperError> {
    std::fs::create_dir_all(dir).map_err(|e| PaperError::Io(dir.to_path_buf(), e))?;
    let scenarios = scenarios(Motion::Simulator);
    let mut main = Vec::new();
    let mut evs = Vec::new();
    for e in entries {
        progress(&format!(
            "running {} on {} scenarios",
            e.file,
            scenarios.len()
        ));
        let ev = evaluator(e, Backend::Interp)?;
        let signals = evaluators::signals(&e.controller).map_err(PaperError::Evaluator)?;
        main.push(
            scenarios
                .iter()
                .map(|j| run(&ev, &signals, &j.scenario, Variant::MAIN.motion))
                .collect::<Vec<_>>(),
        );
        evs.push((ev, signals));
    }
    let mut variants = Vec::new();
    for (i, (e, (_, signals))) in entries.iter().zip(&evs).enumerate() {
        if fuzzy_dsl::tune::tunables(&e.source).map_or(true, |t| t.is_empty()) {
            continue;
        }
        let mut runs_of = Vec::new();
        for v in variants_of(&e.controller) {
            progress(&format!("running {} with {}", e.file, v.label()));
            let vev = evaluator(e, v.backend)?;
            let runs = scenarios
                .iter()
                .map(|j| run(&vev, signals, &j.scenario, v.motion))
                .collect();
            runs_of.push((v, runs));
        }
        variants.push((i, runs_of));
    }
    let mut written = Vec::new();
    if let Some(last) = entries.last() {
        // The last controller, and the corrected table for scale.
        let shown: Vec<usize> = entries
            .iter()
            .position(|e| e.file.ends_with("p3dx-corrected.fz"))
            .into_iter()
            .chain([entries.len() - 1])
            .collect();
        progress(&format!("drawing {} on Figs. 7-10", last.file));
        for fig in figures() {
            let opts = SimOptions {
                seconds: SECONDS,
                ..fig.options_with(Motion::Simulator)
            };
            let mut drawn = Vec::new();
            for &i in &shown {
                let (ev, signals) = &evs[i];
                let t = evaluators::simulate(ev.clone(), signals, &fig.path, &opts);
                drawn.push(Run {
                    label: entries[i].file.clone(),
                    points: t.points(),
                });
            }
            let title = format!("{}: {}", fig.title, last.file);
            let svg = plot::trajectory(&title, &outline(&fig.path, 360), &drawn)
                .map_err(PaperError::Plot)?;
            let name = format!("control-{}.svg", fig.id);
            let path = dir.join(&name);
            std::fs::write(&path, svg).map_err(|e| PaperError::Io(path.clone(), e))?;
            written.push(path);
        }
    }
    let mut report = Report {
        files: entries
            .iter()
            .map(|e| (e.file.clone(), e.inputs()))
            .collect(),
        scenarios,
        main,
        variants,
        written,
    };
    let md = markdown(&report);
    let path = dir.join("control.md");
    std::fs::write(&path, md).map_err(|e| PaperError::Io(path.clone(), e))?;
    report.written.push(path);
    Ok(report)
}

/// The item 3 goal on one run: RMS |e| ≤ 10 mm after settling, overshoot
/// ≤ 150 mm, settled within 20 s.
pub fn meets_goal(m: &Metrics) -> bool {
    m.settling_s.is_some_and(|s| s <= 20.0) && m.rms_mm <= 10.0 && m.overshoot_mm <= 150.0
}

fn settling(m: &Metrics) -> String {
    m.settling_s
        .map_or_else(|| "never".to_string(), |s| format!("{s:.1}"))
}

fn describe(s: &Scenario) -> String {
    let p = match &s.path {
        OwnedPathSpec::Polyline { points, closed } => {
            let pts: Vec<String> = points.iter().map(|(x, y)| format!("({x}, {y})")).collect();
            format!(
                "{} polyline {}",
                if *closed { "closed" } else { "open" },
                pts.join(" ")
            )
        }
        other => other.to_string(),
    };
    let mut extra = Vec::new();
    if let Some(n) = s.opts.noise {
        extra.push(format!(
            "pose noise σ {} mm, {:.1}° (seed {})",
            n.position_mm,
            n.heading_rad.to_degrees(),
            n.seed
        ));
    }
    if s.opts.slip != [0.0, 0.0] {
        extra.push(format!(
            "slip {} % left, {} % right",
            s.opts.slip[0] * 100.0,
            s.opts.slip[1] * 100.0
        ));
    }
    let st = s.opts.start;
    format!(
        "{p} | ({:.0}, {:.0}, {:.0}°) | {}",
        st.x,
        st.y,
        st.theta().to_degrees(),
        if extra.is_empty() {
            "–".to_string()
        } else {
            extra.join("; ")
        }
    )
}

/// The report as Markdown (the text of `docs/control.md`).
pub fn markdown(r: &Report) -> String {
    let mut s = String::new();
    let last = r.files.last().map_or("", |(f, _)| f.as_str());
    let _ = writeln!(
        s,
        "# Following the path: printed, corrected, tuned\n\n\
         Generated by `fuzzyc compare --out docs`; every number below is measured \
         by that command, and a test fails when this page is not what it writes. \
         Do not edit by hand.\n\n\
         Every run is `fuzzyc sim`'s closed loop: every 100 ms the runtime's path \
         follower computes the signals a controller takes, VEL2 quantises its wheel \
         speeds to 20 mm/s, and the robot follows them as the MobileRobots \
         simulator does (translation ramped at 300 mm/s², rotation in whole °/s \
         ramped at 100 °/s²), {SECONDS} s from rest or to the end of an open path. \
         The interpreter evaluates the controllers unless a table says otherwise.\n"
    );
    let _ = writeln!(s, "## The controllers\n");
    let _ = writeln!(s, "| controller | inputs |\n|---|---|");
    for (f, i) in &r.files {
        let _ = writeln!(s, "| `{f}` | {i} |");
    }
    let _ = writeln!(
        s,
        "\n## The scenarios\n\n\
         The training set is `fuzzyc tune`'s; the held-out runs were never seen \
         by the tuner. Paths are followed counter-clockwise (a polyline in the \
         order of its points); the start is x, y (mm) and the heading from the \
         x-axis.\n"
    );
    let _ = writeln!(
        s,
        "| # | set | scenario | path | start | disturbance |\n|---|---|---|---|---|---|"
    );
    for (k, j) in r.scenarios.iter().enumerate() {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            k + 1,
            j.set,
            j.scenario.name,
            describe(&j.scenario)
        );
    }
    let _ = writeln!(
        s,
        "\n## Goal: RMS |e| ≤ 10 mm after settling, overshoot ≤ 150 mm, settled within 20 s\n\n\
         Settling: the time after which e stays within ±{band} mm of its final value \
         ē (the mean over the last quarter of the run); *never* when the last \
         quarter itself is wider. RMS and max |e| are over the settled part (the \
         last quarter when not settled) and include ē. Overshoot: how far the robot \
         crossed to the other side of the path from its starting side. The number \
         of runs that meet the goal:\n",
        band = Metrics::BAND_MM
    );
    let _ = writeln!(
        s,
        "| controller | training (of {}) | held out (of {}) | settled |\n|---|---:|---:|---:|",
        r.scenarios.iter().filter(|j| j.set == "training").count(),
        r.scenarios.iter().filter(|j| j.set != "training").count()
    );
    for (c, (f, _)) in r.files.iter().enumerate() {
        let count = |set: &str| {
            r.scenarios
                .iter()
                .zip(&r.main[c])
                .filter(|(j, m)| (j.set == "training") == (set == "training") && meets_goal(m))
                .count()
        };
        let settled = r.main[c].iter().filter(|m| m.settling_s.is_some()).count();
        let _ = writeln!(
            s,
            "| `{f}` | {} | {} | {settled} of {} |",
            count("training"),
            count("held out"),
            r.main[c].len()
        );
    }
    let _ = writeln!(
        s,
        "\n## Every run\n\n\
         Each cell: settling time (s) / RMS |e| / max |e| / standing error ē / \
         overshoot, mm; **bold** where the run meets the goal.\n"
    );
    let _ = write!(s, "| # | scenario |");
    for (f, _) in &r.files {
        let _ = write!(s, " `{}` |", short(f));
    }
    let _ = writeln!(s, "\n|---|---|{}", "---|".repeat(r.files.len()));
    for (k, j) in r.scenarios.iter().enumerate() {
        let _ = write!(s, "| {} | {} ({}) |", k + 1, j.scenario.name, j.set);
        for runs in &r.main {
            let _ = write!(s, " {} |", cell(&runs[k]));
        }
        s.push('\n');
    }
    for (i, runs_of) in &r.variants {
        let file = r.files[*i].0.as_str();
        let _ = writeln!(
            s,
            "\n## `{file}`, every way it runs\n\n\
             fixed-inline and fixed-table are the fixed-point plans, bit-exact with \
             the generated C and Rust (the table strategy takes one or two inputs, \
             so it is shown only for a controller of two). `wheels motion` ramps \
             each wheel on its own at 300 mm/s², the model of the paper's figures in \
             docs/paper.md. Each cell as above.\n"
        );
        let _ = write!(s, "| # | scenario | {} |", Variant::MAIN.label());
        for (v, _) in runs_of {
            let _ = write!(s, " {} |", v.label());
        }
        let _ = writeln!(s, "\n|---|---|---|{}", "---|".repeat(runs_of.len()));
        for (k, j) in r.scenarios.iter().enumerate() {
            let _ = write!(
                s,
                "| {} | {} ({}) | {} |",
                k + 1,
                j.scenario.name,
                j.set,
                cell(&r.main[*i][k])
            );
            for (_, runs) in runs_of {
                let _ = write!(s, " {} |", cell(&runs[k]));
            }
            s.push('\n');
        }
    }
    if !r.files.is_empty() {
        let _ = writeln!(
            s,
            "\n## `{last}` on the paper's figures\n\n\
             The paper's four runs ({SECONDS} s each), with the corrected table for \
             scale:\n"
        );
        for fig in figures() {
            let _ = writeln!(s, "- [{}](control-{}.svg)", fig.title, fig.id);
        }
    }
    s
}

fn short(file: &str) -> &str {
    file.rsplit('/').next().unwrap_or(file)
}

fn cell(m: &Metrics) -> String {
    let text = format!(
        "{} / {:.1} / {:.1} / {:+.1} / {:.0}",
        settling(m),
        m.rms_mm,
        m.max_mm,
        m.final_mm,
        m.overshoot_mm
    );
    if meets_goal(m) {
        format!("**{text}**")
    } else {
        text
    }
}

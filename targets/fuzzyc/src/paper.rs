//! The paper's experiments (Section 6, Figs. 7–10) as closed-loop runs:
//! each figure an SVG, every run a row of the metrics table, all written
//! by [`write_paper`] into `docs/` (the `fuzzyc paper` command).
//!
//! Table 1 runs exactly as printed, beside a corrected table (one cell,
//! e = Z, e′ = N; see `examples/p3dx-corrected.fz`). The circle runs are
//! repeated with every backend, and the fixed-point trajectories are
//! compared point by point with the `f32` one.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use fuzzy_dsl::ir::Controller as Ir;
use fuzzy_runtime::kinematics::Pose;

use fuzzy_sim::spec::{OwnedPathSpec, outline};
use fuzzy_sim::{Metrics, Motion, SimOptions, Trace, simulate};

use crate::evaluators::{Backend, Evaluator, EvaluatorError};
use crate::plot::{self, Run};

/// One of the paper's experiments.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File stem: `fig7-circle-outside`.
    pub id: &'static str,
    /// The paper's figure number.
    pub number: u32,
    /// Caption.
    pub title: &'static str,
    /// The path.
    pub path: OwnedPathSpec,
    /// Start: x, y (mm) and heading (degrees from the x-axis).
    pub start: (f32, f32, f32),
    /// Length of the run, s.
    pub seconds: f32,
    /// Why this path and start.
    pub why: &'static str,
}

impl Figure {
    /// The start pose (paper convention).
    pub fn start_pose(&self) -> Pose {
        Pose::from_p2os(self.start.0, self.start.1, self.start.2.to_radians())
    }

    /// The simulator's options for this figure, on the [`Motion::Wheels`]
    /// model of the published figures.
    pub fn options(&self) -> SimOptions {
        self.options_with(Motion::Wheels)
    }

    /// The simulator's options for this figure on `motion`.
    pub fn options_with(&self, motion: Motion) -> SimOptions {
        SimOptions {
            start: self.start_pose(),
            seconds: self.seconds,
            motion,
            ..SimOptions::default()
        }
    }
}

/// The open path of Fig. 10, mm: straight runs joined by 34° bends, left
/// then right then left, as a corridor-to-corridor route would be.
pub const FIG10_POINTS: [(f32, f32); 6] = [
    (0.0, 0.0),
    (2000.0, 0.0),
    (3500.0, 1000.0),
    (5000.0, 1000.0),
    (6500.0, 0.0),
    (8500.0, 0.0),
];

/// Figs. 7–10 as runs.
pub fn figures() -> Vec<Figure> {
    let circle = OwnedPathSpec::Circle {
        center: (0.0, 0.0),
        radius: 1500.0,
    };
    vec![
        Figure {
            id: "fig7-circle-outside",
            number: 7,
            title: "Fig. 7: circle, starting outside",
            path: circle.clone(),
            start: (2500.0, 0.0, 90.0),
            seconds: 90.0,
            why: "A 1.5 m radius fits a lab floor and is well inside the P3-DX's \
                  turning ability at these speeds (the tightest turn the table \
                  commands, HL or LH, has a 0.36 m radius). The robot starts at \
                  rest 1 m outside, parallel to the tangent, so e saturates P \
                  (beyond M = 150 mm) and the run shows the whole approach.",
        },
        Figure {
            id: "fig8-circle-inside",
            number: 8,
            title: "Fig. 8: circle, starting inside",
            path: circle,
            start: (1000.0, 0.0, 90.0),
            seconds: 90.0,
            why: "The same circle from 0.5 m inside, again parallel to the \
                  tangent and at rest: e starts saturated N and the approach \
                  turns the robot outwards, the mirror image of Fig. 7.",
        },
        Figure {
            id: "fig9-ellipse",
            number: 9,
            title: "Fig. 9: ellipse",
            path: OwnedPathSpec::Ellipse {
                focus1: (-1200.0, 0.0),
                focus2: (1200.0, 0.0),
                k: 4000.0,
            },
            start: (2500.0, 0.0, 90.0),
            seconds: 90.0,
            why: "Foci 2.4 m apart and K = 4 m give semi-axes 2.0 m and 1.6 m: \
                  the curvature changes by a factor of about two around the \
                  ellipse, so the standing error the table leaves changes too. \
                  The start is 0.5 m outside the vertex (2.0, 0).",
        },
        Figure {
            id: "fig10-polyline",
            number: 10,
            title: "Fig. 10: open polyline",
            path: OwnedPathSpec::Polyline {
                points: FIG10_POINTS.to_vec(),
                closed: false,
            },
            start: (-500.0, -400.0, 0.0),
            seconds: 90.0,
            why: "An open path of five segments (9.1 m) with bends of 34° left, \
                  right, right and left, followed segment by segment with \
                  (12)-(15). The robot starts 0.5 m behind and 0.4 m right of \
                  the first point, facing along the first segment; the run \
                  ends when its projection passes the last point.",
        },
    ]
}

/// One run of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Figure id.
    pub figure: &'static str,
    /// Which rule table: `printed` or `corrected`.
    pub table: &'static str,
    /// The backend.
    pub backend: Backend,
    /// What it achieved.
    pub metrics: Metrics,
}

/// Everything the experiments measured.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperReport {
    /// Every run.
    pub rows: Vec<Row>,
    /// Per table and fixed-point strategy: the largest distance between the
    /// fixed-point and the `f32` trajectory over the Fig. 7 run, mm.
    pub fixed_vs_float_mm: Vec<(&'static str, Backend, f32)>,
    /// Files written.
    pub files: Vec<PathBuf>,
    /// The motion model the runs used.
    pub motion: Motion,
}

impl PaperReport {
    /// The row of one run.
    pub fn row(&self, figure: &str, table: &str, backend: Backend) -> Option<&Metrics> {
        self.rows
            .iter()
            .find(|r| r.figure == figure && r.table == table && r.backend == backend)
            .map(|r| &r.metrics)
    }
}

/// Why the experiments could not be written.
#[derive(Debug)]
pub enum PaperError {
    /// A controller cannot drive the loop.
    Evaluator(EvaluatorError),
    /// A figure could not be drawn.
    Plot(plot::PlotError),
    /// A file could not be written.
    Io(PathBuf, std::io::Error),
}

impl std::fmt::Display for PaperError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Evaluator(e) => e.fmt(f),
            Self::Plot(e) => e.fmt(f),
            Self::Io(p, e) => write!(f, "{}: {e}", p.display()),
        }
    }
}

impl std::error::Error for PaperError {}

/// The controllers the experiments compare.
#[derive(Debug, Clone)]
pub struct Tables<'a> {
    /// Table 1 as printed.
    pub printed: &'a Ir,
    /// The corrected table.
    pub corrected: &'a Ir,
}

fn write(dir: &Path, name: &str, text: &str, files: &mut Vec<PathBuf>) -> Result<(), PaperError> {
    let path = dir.join(name);
    std::fs::write(&path, text).map_err(|e| PaperError::Io(path.clone(), e))?;
    files.push(path);
    Ok(())
}

/// Runs every experiment, writes `figN-*.svg`, `fig7-error.svg`,
/// `fig10-path.csv` and `paper.md` into `dir`, and returns what was
/// measured. `progress` hears one line per stage. The runs use the
/// [`Motion::Wheels`] model, as the committed `docs/` does.
pub fn write_paper(
    tables: &Tables<'_>,
    dir: &Path,
    progress: impl FnMut(&str),
) -> Result<PaperReport, PaperError> {
    write_paper_with(tables, dir, Motion::Wheels, progress)
}

/// [`write_paper`] on the motion model `motion`.
pub fn write_paper_with(
    tables: &Tables<'_>,
    dir: &Path,
    motion: Motion,
    mut progress: impl FnMut(&str),
) -> Result<PaperReport, PaperError> {
    std::fs::create_dir_all(dir).map_err(|e| PaperError::Io(dir.to_path_buf(), e))?;
    let named = [("printed", tables.printed), ("corrected", tables.corrected)];
    // Lowering measures the error bound over the whole input domain: do it
    // once per table and strategy.
    let mut evaluators = Vec::new();
    for (name, c) in named {
        for b in Backend::ALL {
            progress(&format!("preparing the {name} table with the {b} backend"));
            evaluators.push((
                name,
                b,
                Evaluator::new(c, b).map_err(PaperError::Evaluator)?,
            ));
        }
    }
    let get = |name: &str, b: Backend| {
        evaluators
            .iter()
            .find(|(n, bb, _)| *n == name && *bb == b)
            .map(|(_, _, e)| e.clone())
    };
    let mut rows = Vec::new();
    let mut files = Vec::new();
    let mut fixed_vs_float = Vec::new();
    let mut fig7_error = Vec::new();
    for fig in figures() {
        progress(&format!("running {}", fig.title));
        let opts = fig.options_with(motion);
        let circle = matches!(fig.path, OwnedPathSpec::Circle { .. });
        let mut drawn = Vec::new();
        for (name, _) in named {
            let backends: &[Backend] = if circle {
                &Backend::ALL
            } else {
                &[Backend::Interp]
            };
            let mut traces: Vec<(Backend, Trace)> = Vec::new();
            for &b in backends {
                let Some(ev) = get(name, b) else { continue };
                let trace = simulate(ev, &fig.path, &opts);
                rows.push(Row {
                    figure: fig.id,
                    table: name,
                    backend: b,
                    metrics: Metrics::of(&trace),
                });
                traces.push((b, trace));
            }
            if fig.number == 7 {
                let float = traces.iter().find(|(b, _)| *b == Backend::Float);
                for (b, t) in &traces {
                    if let (Backend::Fixed(_), Some((_, f))) = (b, float) {
                        fixed_vs_float.push((name, *b, t.max_distance(f)));
                    }
                }
            }
            if let Some((_, t)) = traces.into_iter().find(|(b, _)| *b == Backend::Interp) {
                if fig.number == 7 {
                    fig7_error.push((
                        format!("Table 1 {name}"),
                        t.samples.iter().map(|s| (s.t_s, s.e_mm)).collect(),
                    ));
                }
                drawn.push(Run {
                    label: format!("Table 1 {name}"),
                    points: t.points(),
                });
            }
        }
        let svg = plot::trajectory(fig.title, &outline(&fig.path, 360), &drawn)
            .map_err(PaperError::Plot)?;
        write(dir, &format!("{}.svg", fig.id), &svg, &mut files)?;
    }
    let svg = plot::time_series(
        "Fig. 7 run: e(t), Table 1 as printed and corrected",
        "e (mm)",
        &fig7_error,
    )
    .map_err(PaperError::Plot)?;
    write(dir, "fig7-error.svg", &svg, &mut files)?;
    let csv: String = std::iter::once("x_mm,y_mm".to_string())
        .chain(FIG10_POINTS.iter().map(|(x, y)| format!("{x},{y}")))
        .map(|l| l + "\n")
        .collect();
    write(dir, "fig10-path.csv", &csv, &mut files)?;
    let mut report = PaperReport {
        rows,
        fixed_vs_float_mm: fixed_vs_float,
        files,
        motion,
    };
    let md = markdown(&report);
    write(dir, "paper.md", &md, &mut report.files)?;
    Ok(report)
}

fn metrics_cells(m: &Metrics) -> String {
    format!(
        "{} | {:.1} | {:.1} | {:+.1} | {:.1} | {:.1} | {:.2} m{}",
        m.settling_text(),
        m.rms_mm,
        m.max_mm,
        m.final_mm,
        m.final_spread_mm,
        m.overshoot_mm,
        m.progress_m,
        if m.finished { ", end reached" } else { "" }
    )
}

/// The report as Markdown (the text of `docs/paper.md`).
pub fn markdown(r: &PaperReport) -> String {
    let figs = figures();
    let mut s = String::new();
    let (command, ramp) = match r.motion {
        Motion::Wheels => (
            "`fuzzyc paper --out docs` (also the last step of `scripts/demo.sh`, \
             and run by the test suite)",
            "wheels reach them within the P3-DX's 300 mm/s² acceleration limit",
        ),
        Motion::Simulator => (
            "`fuzzyc paper --motion simulator`",
            "robot reaches them as the MobileRobots simulator does (translation \
             ramped at 300 mm/s², rotation rounded to whole °/s and ramped at \
             100 °/s²)",
        ),
    };
    let _ = writeln!(
        s,
        "# The paper's experiments, reproduced\n\n\
         Generated by {command}; every number below is \
         measured by that command. Do not edit by hand.\n\n\
         Each run is the closed loop of Section 6: the runtime's path follower \
         every 100 ms (SIP period) computes e by (7), (9) or (15), e′ by (8) \
         and the controller's wheel speeds; VEL2 quantises them to 20 mm/s; the \
         {ramp}; \
         the pose follows the model (6), integrated in 10 ms exact-arc steps \
         with b = 357 mm. The robot starts at rest. No sensor noise. \
         `fuzzyc sim` runs any one of these with a CSV log and more options.\n"
    );
    let _ = writeln!(s, "## Paths and starting points\n");
    let _ = writeln!(
        s,
        "| figure | path | start (mm, mm, heading from x) | run | why |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|");
    for f in &figs {
        let _ = writeln!(
            s,
            "| [{}]({}.svg) | {} | ({}, {}, {}°) | {} s | {} |",
            f.number,
            f.id,
            f.path,
            f.start.0,
            f.start.1,
            f.start.2,
            f.seconds,
            f.why.split_whitespace().collect::<Vec<_>>().join(" ")
        );
    }
    let _ = writeln!(
        s,
        "\nThe Fig. 10 path is also in [fig10-path.csv](fig10-path.csv) \
         (`fuzzyc sim examples/p3dx.fz --path polyline:docs/fig10-path.csv`).\n"
    );
    let _ = writeln!(
        s,
        "## Table 1 as printed, and one corrected cell\n\n\
         Read each cell as a turn u = v_R − v_L (u > 0 turns left, into a \
         path travelled counter-clockwise, where e > 0 is outside). Near the \
         path e″ ≈ −(v/b)·u by (6), so the table stabilises the robot only if \
         u grows with e and with e′. With H, M, L = 300, 200, 100 mm/s the \
         printed table gives, rows e′ and columns e:\n\n\
         | e′ \\ e | N | Z | P |\n|---|---|---|---|\n\
         | N | HL −200 | **LH +200** | LM +100 |\n\
         | Z | HL −200 | MM 0 | MH +100 |\n\
         | P | ML −100 | MH +100 | LH +200 |\n\n\
         Only the cell e = Z, e′ = N breaks the order: on the path and already \
         closing on it from outside, it turns the robot further in, harder \
         than any other cell. The robot crosses to the inside, the N column \
         turns it back out, it crosses again with e′ = P, and the loop never \
         settles. `examples/p3dx-corrected.fz` replaces LH by HM (u = −100, \
         the mirror of the MH cell for e′ = P): turn gently out while closing \
         in. Nothing else changes.\n\n\
         [fig7-error.svg](fig7-error.svg) shows e(t) of the Fig. 7 run with \
         both tables; the figures draw both trajectories.\n"
    );
    let _ = writeln!(
        s,
        "## Metrics (interpreter backend)\n\n\
         Settling: the time after which e stays within ±{band} mm of its \
         final value ē (the mean over the last quarter of the run) to the end; \
         *not settled* when the last quarter itself is wider than that. RMS \
         and max |e| are over the settled part (the last quarter when not \
         settled) and include the standing error ē. Spread: peak-to-peak e \
         over the last quarter. Overshoot: how far the robot crossed to the \
         other side of the path from its starting side. Progress: distance \
         along the path.\n",
        band = Metrics::BAND_MM
    );
    let _ = writeln!(
        s,
        "| figure | table | settling | RMS e (mm) | max e (mm) | ē (mm) | spread (mm) | overshoot (mm) | progress |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for f in &figs {
        for t in ["printed", "corrected"] {
            if let Some(m) = r.row(f.id, t, Backend::Interp) {
                let _ = writeln!(s, "| {} | {t} | {} |", f.number, metrics_cells(m));
            }
        }
    }
    let _ = writeln!(
        s,
        "\n## Backends side by side (circles)\n\n\
         interp: the reference interpreter (f64). float: the `rust_float` \
         back end's program in f32, bit-exact with the generated f32 code. \
         fixed-inline and fixed-table: the \
         fixed-point plans, bit-exact with the generated C and Rust code. All \
         outputs rounded to whole mm/s before VEL2. Each cell: settling time / \
         RMS |e| after settling.\n"
    );
    let _ = write!(s, "| figure | table |");
    for b in Backend::ALL {
        let _ = write!(s, " {b} |");
    }
    let _ = writeln!(s, "\n|---|---|---|---|---|---|");
    for f in figs
        .iter()
        .filter(|f| matches!(f.path, OwnedPathSpec::Circle { .. }))
    {
        for t in ["printed", "corrected"] {
            let _ = write!(s, "| {} | {t} |", f.number);
            for b in Backend::ALL {
                match r.row(f.id, t, b) {
                    Some(m) => {
                        let _ = write!(s, " {} / {:.1} mm |", m.settling_text(), m.rms_mm);
                    }
                    None => s.push_str(" – |"),
                }
            }
            s.push('\n');
        }
    }
    let _ = writeln!(
        s,
        "\n## Fixed point against float on the Fig. 7 run\n\n\
         The largest distance between the fixed-point trajectory and the f32 \
         one at the same control step, over the whole run (a test holds the \
         inline strategy under 10 mm, the table strategy with the corrected \
         table under 20 mm):\n"
    );
    let _ = writeln!(s, "| table | backend | max distance (mm) |\n|---|---|---|");
    for (t, b, d) in &r.fixed_vs_float_mm {
        let _ = writeln!(s, "| {t} | {b} | {d:.2} |");
    }
    s
}

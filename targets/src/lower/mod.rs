//! Lowering to fixed point: from a checked controller to a [`Plan`], pure
//! data that fully describes an integer computation, with its measured error.
//!
//! A plan is a straight-line [`ops::Program`] (no branch, no loop) over
//! integers whose every intermediate is proven to fit its type, plus the
//! tables it reads. [`Plan::eval`] is the bit-exact model of what the emitted
//! code computes; the emitters print the program.
//!
//! Inputs are integers in their declared units and carrier types, clamped to
//! the declared range; outputs are integers in the output's carrier type.
//! Two strategies ([`Strategy`]): *inline* (membership, strengths, one
//! rounded division per output) and *table* (an interpolated control surface).
//!
//! The worst-case error against the interpreter is measured over the whole
//! integer input domain when it has at most [`LowerOptions::max_exhaustive`]
//! points, otherwise by the sampling method of [`bound`] followed, for an
//! engine, by a proof by interval evaluation over boxes of codes
//! ([`prove`]); a plan whose error
//! exceeds an output's tolerance is refused with [`LowerError::Tolerance`].
//!
//! The work of each stage (the table search's surfaces, the reference
//! values, each measurement) is estimated before it starts, in evaluation
//! steps, against [`LowerOptions::max_work`]: an exhaustive measurement that
//! would exceed it is sampled instead, anything else is refused with
//! [`LowerError::Cost`], which names the estimate, the limit and what to
//! change.

use std::fmt;

pub use fuzzy_dsl::ir::Strategy;
use fuzzy_dsl::ir::{Carrier, Controller};

pub mod bound;
pub mod engine_inline;
mod inline;
pub mod model;
pub mod ops;
pub mod prove;
pub mod table;

pub use bound::{Bound, Method, OutputError, Rounding};
pub use model::{Encoding, Model, ModelError, ModelInput, ModelOutput};
pub use ops::{Failed, Op, OpCounts, Program, Table, Ty, Unprovable};
pub use table::{EntryFormat, Grid, table_tradeoff};

/// How to lower.
#[derive(Debug, Clone, PartialEq)]
pub struct LowerOptions {
    /// The strategy; `None` takes the controller's, else inline.
    pub strategy: Option<Strategy>,
    /// Table strategy: sub-cells per breakpoint cell on every axis; `None`
    /// chooses the fewest bytes that meet the tolerance.
    pub density: Option<u32>,
    /// Table strategy: the entry format of each output's table; `None`
    /// chooses the narrowest that meet the tolerance.
    pub entries: Option<Vec<EntryFormat>>,
    /// Table strategy: the grid's shape besides its density; `None`
    /// chooses the fewest bytes that meet the tolerance.
    pub grid: Option<table::GridChoice>,
    /// Overrides every output's declared tolerance, in output units.
    pub tolerance: Option<f64>,
    /// Largest domain (points) measured exhaustively.
    pub max_exhaustive: u64,
    /// Random points of the sampled method.
    pub samples: u64,
    /// Seed of the sampled method.
    pub seed: u64,
    /// The most work lowering may do, in evaluation steps (one membership
    /// term, one rule's antecedent or consequent, or one program operation
    /// evaluated at one point; see [`Cost`]). Estimated before each stage:
    /// an exhaustive bound that would exceed it is measured by sampling
    /// instead, and a table search or a sampled bound that would exceed it
    /// is refused with [`LowerError::Cost`].
    pub max_work: u64,
    /// Whether to measure the error. Without, the plan's bound is empty
    /// ([`Method::None`], so no tolerance is checked) and the table strategy
    /// takes the given [`LowerOptions::density`] (else its smallest
    /// candidate) without searching: for callers that hold a bound measured
    /// for the very same program (a plan file, [`crate::plan_file`]).
    pub measure: bool,
    /// With `measure`, whether to bound the effect of rounding a real input
    /// to its code too ([`Rounding`]; engines with codes only): a caller
    /// that only evaluates the plan does without.
    pub rounding: bool,
    /// With `measure`, whether a bound beyond the exhaustive limit is
    /// proven by interval evaluation over boxes of codes ([`prove`]) after
    /// the sampled points; without, it stays sampled (a lower bound, and
    /// said so).
    pub prove: bool,
    /// Called before each stage is started, with its estimate: for a
    /// caller that shows progress on long work (`fuzzyc` prints the stages
    /// estimated at more than a few seconds).
    pub progress: Option<Progress>,
}

/// A caller's progress report ([`LowerOptions::progress`]). Two are always
/// equal: reporting changes nothing lowering computes.
#[derive(Debug, Clone, Copy)]
pub struct Progress(pub fn(&Stage));

impl PartialEq for Progress {
    fn eq(&self, _: &Progress) -> bool {
        true
    }
}

/// A stage of lowering about to start, with its estimated work.
#[derive(Debug, Clone, Copy)]
pub struct Stage<'a> {
    /// What it does.
    pub task: &'a Task,
    /// Its estimated steps.
    pub steps: u64,
    /// The steps of the stages before it.
    pub spent: u64,
    /// The limit ([`LowerOptions::max_work`]).
    pub limit: u64,
}

impl Stage<'_> {
    /// The stage's estimated time, in seconds at `opt-level = 1`
    /// ([`STEPS_PER_SECOND`]).
    pub fn seconds(&self) -> f64 {
        self.steps as f64 / STEPS_PER_SECOND as f64
    }
}

impl Default for LowerOptions {
    fn default() -> Self {
        LowerOptions {
            strategy: None,
            density: None,
            entries: None,
            grid: None,
            tolerance: None,
            max_exhaustive: 1 << 24,
            samples: 1 << 20,
            seed: 0x5eed_f00d,
            max_work: DEFAULT_MAX_WORK,
            measure: true,
            rounding: true,
            prove: true,
            progress: None,
        }
    }
}

/// The default [`LowerOptions::max_work`]: a little above what the largest
/// example needs (`examples/avoid.fz`: its table search, exhaustive over
/// 9·10⁶ points for each of 4 candidates, takes 6.5·10⁹ steps).
pub const DEFAULT_MAX_WORK: u64 = 8_000_000_000;

/// Evaluation steps per second, for the estimates in messages: measured on
/// the table search of `examples/avoid.fz` (6.5·10⁹ steps in 30 s with
/// this crate at `opt-level = 1`; `opt-level = 0` is some 10 times slower).
pub const STEPS_PER_SECOND: u64 = 200_000_000;

/// What would cost more than [`LowerOptions::max_work`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Task {
    /// Measuring the error of a plan by the sampled method.
    SampledBound {
        /// Points it would evaluate.
        points: u64,
        /// Steps per point (interpreter and plan).
        per_point: u64,
    },
    /// Sampling the control surface at every density the table search tries
    /// (with the reference values over the domain, when exhaustive).
    TableSearch {
        /// The densities.
        densities: Vec<u32>,
    },
    /// Measuring the table candidates one after another.
    TableCandidates {
        /// Candidates measured within the limit.
        measured: usize,
    },
    /// Proving a bound by interval evaluation over boxes of codes, with
    /// what is left of the limit ([`prove`]).
    ProvenBound {
        /// Boxes the limit takes at most.
        boxes: u64,
        /// Steps per box.
        per_box: u64,
    },
    /// Bounding the effect of rounding a real input to its code over
    /// blocks of cells, beyond [`LowerOptions::max_exhaustive`] codes
    /// ([`Model::rounding_in_boxes`]).
    RoundingBound {
        /// Enclosures the limit takes at most.
        boxes: u64,
        /// Steps per enclosure.
        per_box: u64,
    },
}

impl fmt::Display for Task {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Task::SampledBound { points, per_point } => {
                write!(
                    f,
                    "measuring the error at {points} points ({per_point} steps each)"
                )
            }
            Task::TableSearch { densities } => {
                write!(
                    f,
                    "sampling the control surface at the densities {densities:?}"
                )
            }
            Task::TableCandidates { measured } => write!(
                f,
                "measuring the table candidates ({measured} measured so far)"
            ),
            Task::ProvenBound { boxes, per_box } => write!(
                f,
                "proving the error bound over at most {boxes} boxes of codes ({per_box} steps each)"
            ),
            Task::RoundingBound { boxes, per_box } => write!(
                f,
                "bounding the rounding of inputs to codes over at most {boxes} blocks of cells \
                 ({per_box} steps each)"
            ),
        }
    }
}

/// A refusal for work: what, how much, and the limit.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Cost {
    /// The task.
    pub task: Task,
    /// The steps it would take, with what was done before it.
    pub steps: u64,
    /// The limit ([`LowerOptions::max_work`]).
    pub limit: u64,
}

impl fmt::Display for Cost {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let secs = |s: u64| s as f64 / STEPS_PER_SECOND as f64;
        let what = match self.task {
            Task::TableCandidates { .. } => format!("{}, none within the tolerance", self.task),
            _ => self.task.to_string(),
        };
        let hint = match &self.task {
            Task::SampledBound { .. } => "use fewer rules or terms, or fewer random samples",
            Task::TableSearch { densities } if densities.len() > 1 => {
                "give one small density (e.g. `--density 4`), or use `strategy = inline`"
            }
            Task::TableSearch { .. } => "give a smaller density, or use `strategy = inline`",
            Task::TableCandidates { .. } => {
                "give one density (e.g. `--density 4`), or use `strategy = inline`"
            }
            Task::ProvenBound { .. } | Task::RoundingBound { .. } => {
                "declare fewer codes, or raise the work limit"
            }
        };
        write!(
            f,
            "{what} would take about {:.1e} evaluation steps (~{:.0} s at opt-level 1), \
             above the limit of {:.1e} (~{:.0} s): {hint}",
            self.steps as f64,
            secs(self.steps),
            self.limit as f64,
            secs(self.limit),
        )
    }
}

/// Work done so far against [`LowerOptions::max_work`].
#[derive(Debug, Clone)]
pub(crate) struct Budget {
    limit: u64,
    spent: u64,
    progress: Option<Progress>,
}

impl Budget {
    pub(crate) fn new(opts: &LowerOptions) -> Budget {
        Budget {
            limit: opts.max_work,
            spent: 0,
            progress: opts.progress,
        }
    }

    /// Whether `steps` more fit.
    pub(crate) fn fits(&self, steps: u128) -> bool {
        self.spent as u128 + steps <= self.limit as u128
    }

    /// The refusal of `steps` more for `task`.
    pub(crate) fn refusal(&self, task: Task, steps: u128) -> LowerError {
        let total = self.spent as u128 + steps;
        LowerError::Cost(Cost {
            task,
            steps: u64::try_from(total).unwrap_or(u64::MAX),
            limit: self.limit,
        })
    }

    /// Counts `steps` for `task`, or refuses it.
    pub(crate) fn charge(&mut self, task: Task, steps: u128) -> Result<(), LowerError> {
        if !self.fits(steps) {
            return Err(self.refusal(task, steps));
        }
        if let Some(progress) = self.progress.filter(|_| steps > 0) {
            (progress.0)(&Stage {
                task: &task,
                steps: steps as u64,
                spent: self.spent,
                limit: self.limit,
            });
        }
        self.spent += steps as u64;
        Ok(())
    }
}

/// Steps of one evaluation of the interpreter on `c`.
pub(crate) fn interpreter_steps(c: &Controller) -> u64 {
    let terms: usize = c.inputs.iter().map(|i| i.terms.len()).sum();
    let rules: usize = c
        .rules
        .iter()
        .map(|r| r.antecedent.len() + r.consequent.len())
        .sum();
    (terms + rules + c.inputs.len() + c.outputs.len()).max(1) as u64
}

/// An input of a plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanInput {
    /// Its name.
    pub name: String,
    /// Its carrier type.
    pub carrier: Carrier,
    /// Smallest integer of the declared range (smaller inputs are clamped).
    pub lo: i64,
    /// Largest integer of the declared range.
    pub hi: i64,
    /// What a code stands for.
    pub encoding: Encoding,
    /// Its unit, if declared.
    pub unit: Option<String>,
}

/// An output of a plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOutput {
    /// Its name.
    pub name: String,
    /// Its carrier type.
    pub carrier: Carrier,
    /// The largest error allowed, in output units.
    pub tolerance: f64,
    /// What a code stands for.
    pub encoding: Encoding,
    /// Its unit, if declared.
    pub unit: Option<String>,
    /// Its value where no rule fires, in output units.
    pub default: f64,
}

/// A fixed-point plan: what the generated code computes, and how well.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The controller's name.
    pub name: String,
    /// The strategy.
    pub strategy: Strategy,
    /// The inputs, in declaration order.
    pub inputs: Vec<PlanInput>,
    /// The outputs, in declaration order.
    pub outputs: Vec<PlanOutput>,
    /// The integer computation.
    pub program: Program,
    /// The table grid, for the table strategy.
    pub grid: Option<Grid>,
    /// The measured worst-case error.
    pub bound: Bound,
    /// One line on the scales and structure chosen.
    pub summary: String,
}

impl Plan {
    /// Evaluates at `inputs` (one per input, in carrier units; missing ones
    /// count as 0): exactly what the generated code returns.
    pub fn eval(&self, inputs: &[i64]) -> Vec<i64> {
        let mut out = vec![0; self.outputs.len()];
        let mut scratch = Vec::new();
        self.eval_into(inputs, &mut scratch, &mut out);
        out
    }

    /// As [`Plan::eval`], into `out` with `scratch` reused between calls.
    pub fn eval_into(&self, inputs: &[i64], scratch: &mut Vec<i64>, out: &mut [i64]) {
        let mut x = [0i64; fuzzy_dsl::limits::MAX_INPUTS];
        for (k, i) in self.inputs.iter().enumerate() {
            let v = inputs.get(k).copied().unwrap_or(0);
            x[k] = v.clamp(i.carrier.min(), i.carrier.max());
        }
        self.program
            .eval_into(&x[..self.inputs.len()], scratch, out);
    }

    /// The code of value `x` of input `k`: `round((x − offset) / scale)`
    /// (halves away from zero), clamped to the input's codes. `None` for
    /// NaN or a missing input.
    pub fn encode(&self, k: usize, x: f64) -> Option<i64> {
        let i = self.inputs.get(k)?;
        if x.is_nan() {
            return None;
        }
        let c = i.encoding.encode(x).round();
        Some(c.clamp(i.lo as f64, i.hi as f64) as i64)
    }

    /// The value output code `code` of output `o` stands for.
    pub fn decode(&self, o: usize, code: i64) -> f64 {
        self.outputs
            .get(o)
            .map_or(f64::NAN, |out| out.encoding.decode(code as f64))
    }

    /// The outputs, decoded, at input values `x` (encoded first): what
    /// deployed code computes for them. `None` if an input is NaN.
    pub fn eval_values(&self, x: &[f64]) -> Option<Vec<f64>> {
        let codes: Vec<i64> = (0..self.inputs.len())
            .map(|k| self.encode(k, x.get(k).copied().unwrap_or(f64::NAN)))
            .collect::<Option<_>>()?;
        let y = self.eval(&codes);
        Some(
            y.iter()
                .enumerate()
                .map(|(o, &c)| self.decode(o, c))
                .collect(),
        )
    }

    /// Bytes of tables.
    pub fn table_bytes(&self) -> usize {
        self.program.table_bytes()
    }

    /// Operations per evaluation.
    pub fn ops(&self) -> OpCounts {
        self.program.counts()
    }
}

/// Why a controller could not be lowered.
#[derive(Debug, Clone, PartialEq)]
pub enum LowerError {
    /// The controller needs something this lowering does not do.
    Unsupported(Unsupported),
    /// A value does not fit its carrier type.
    Range(RangeError),
    /// An intermediate could not be proven to fit 64 bits, or an operation
    /// to be safe.
    Overflow {
        /// What failed (values numbered as in the builder).
        why: Box<Unprovable>,
        /// What was being computed, in the controller's words: the input,
        /// term, rule or output, with its interval.
        during: Option<String>,
    },
    /// Lowering would take more work than [`LowerOptions::max_work`]
    /// (estimated before the work starts).
    Cost(Cost),
    /// The measured error exceeds an output's tolerance.
    Tolerance {
        /// The strategy.
        strategy: Strategy,
        /// The output.
        output: String,
        /// The worst error found (with [`Method::Proven`], the proven
        /// upper bound).
        error: f64,
        /// The tolerance.
        tolerance: f64,
        /// The input where it occurs.
        at: Vec<i64>,
        /// How the error was measured.
        method: Method,
    },
}

/// What the lowering does not do.
#[derive(Debug, Clone, PartialEq)]
pub enum Unsupported {
    /// The table strategy takes one or two inputs.
    TableInputs {
        /// The controller's inputs.
        inputs: usize,
    },
    /// A table would have more nodes than its index can address.
    TableNodes {
        /// Nodes per table.
        nodes: usize,
        /// The most there may be.
        max: usize,
    },
    /// The density is neither a power of two nor one the search tries.
    Density {
        /// The density asked for.
        density: u32,
    },
    /// The density is 0 or above the most a table can take.
    DensityRange {
        /// The density asked for.
        density: u32,
        /// The largest density taken ([`table::MAX_DENSITY`]).
        max: u32,
    },
    /// An output's table values span more than the widest entry type.
    TableEntries {
        /// The output.
        output: String,
        /// Its smallest value at a node.
        lo: f64,
        /// Its largest value at a node.
        hi: f64,
    },
    /// An input's terms span no interval to lay a grid axis on.
    EmptyAxis {
        /// The input.
        input: String,
    },
    /// No density gives a table.
    NoGrid {
        /// The densities tried.
        densities: Vec<u32>,
    },
    /// The inline strategy of an engine outside the fixed-point class
    /// ([`engine_inline`]) does not take this.
    EngineInline {
        /// What it does not take, in the engine's words.
        feature: String,
    },
}

impl fmt::Display for Unsupported {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Unsupported::TableInputs { inputs } => {
                write!(f, "the table strategy takes 1 or 2 inputs, not {inputs}")
            }
            Unsupported::TableNodes { nodes, max } => {
                write!(f, "{nodes} nodes per table, more than {max}")
            }
            Unsupported::Density { density } => {
                write!(
                    f,
                    "density {density} is neither a power of two nor one of {:?}",
                    table::DENSITIES
                )
            }
            Unsupported::DensityRange { density, max } => write!(
                f,
                "density {density} is outside 1..={max} (sub-cells per breakpoint cell; \
                 a table has at most {} nodes)",
                table::MAX_NODES
            ),
            Unsupported::TableEntries { output, lo, hi } => write!(
                f,
                "the table of `{output}` spans {lo}..={hi}, wider than an i32 entry holds"
            ),
            Unsupported::EmptyAxis { input } => {
                write!(f, "input `{input}` has an empty range")
            }
            Unsupported::NoGrid { densities } => {
                write!(f, "no table grid fits at the densities {densities:?}")
            }
            Unsupported::EngineInline { feature } => write!(
                f,
                "the inline strategy takes Takagi–Sugeno and Tsukamoto engines, not {feature}; \
                 the table strategy takes any engine of one or two inputs (`--strategy table`)"
            ),
        }
    }
}

/// A value outside its carrier type.
#[derive(Debug, Clone, PartialEq)]
pub enum RangeError {
    /// No integer of the input's carrier lies in its declared range.
    Input {
        /// The input.
        input: String,
        /// Its carrier type.
        carrier: Carrier,
        /// The declared range's start.
        lo: f64,
        /// The declared range's end.
        hi: f64,
    },
    /// An output's proven interval exceeds its carrier type.
    Output {
        /// The output.
        output: String,
        /// Its carrier type.
        carrier: Ty,
        /// The proven interval.
        range: (i64, i64),
    },
}

impl fmt::Display for RangeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RangeError::Input {
                input,
                carrier,
                lo,
                hi,
            } => write!(
                f,
                "input `{input}`: no {} value in {lo}..={hi}",
                carrier.name()
            ),
            RangeError::Output {
                output,
                carrier,
                range,
            } => write!(
                f,
                "output `{output}` lies in {}..={}, beyond {}",
                range.0,
                range.1,
                carrier.name()
            ),
        }
    }
}

impl LowerError {
    /// The error for what the builder of a program could not prove, with
    /// the names of its outputs.
    pub(crate) fn unprovable(outputs: &[&str], failed: ops::Failed) -> LowerError {
        let ops::Failed { why: u, during } = failed;
        match u {
            Unprovable::Output { output, range, ty } => LowerError::Range(RangeError::Output {
                output: outputs
                    .get(output)
                    .map_or_else(|| output.to_string(), |o| o.to_string()),
                carrier: ty,
                range,
            }),
            why => LowerError::Overflow {
                why: Box::new(why),
                during,
            },
        }
    }
}

impl fmt::Display for LowerError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LowerError::Unsupported(u) => write!(f, "unsupported: {u}"),
            LowerError::Range(r) => write!(f, "out of range: {r}"),
            LowerError::Overflow { why, during } => match during {
                Some(d) => write!(f, "cannot prove overflow-free: in {d}, {why}"),
                None => write!(f, "cannot prove overflow-free: {why}"),
            },
            LowerError::Cost(c) => write!(f, "too much work: {c}"),
            LowerError::Tolerance {
                strategy,
                output,
                error,
                tolerance,
                at,
                method,
            } => match method {
                // An upper bound: the largest error seen may be within.
                Method::Proven { .. } => write!(
                    f,
                    "{strategy:?} code's error on `{output}` is proven at most {error:.4}, not \
                     within its tolerance {} (the largest error seen is at {at:?}; {method})",
                    fuzzy_dsl::Num(*tolerance)
                ),
                _ => write!(
                    f,
                    "{strategy:?} code is off by {error:.4} on `{output}` at {at:?}, \
                     above its tolerance {} ({method})",
                    fuzzy_dsl::Num(*tolerance)
                ),
            },
        }
    }
}

impl std::error::Error for LowerError {}

/// Slack for the interpreter's own `f64` rounding when comparing with a
/// tolerance.
pub const TOLERANCE_SLACK: f64 = 1e-9;

/// The slack for an output of `carrier`: [`TOLERANCE_SLACK`], or a few
/// units in the last place of the carrier's largest magnitude where that is
/// more (a full-range `i32` output: the interpreter's values near 2³¹ are
/// rounded to some 10⁻⁷).
pub fn tolerance_slack(carrier: Carrier) -> f64 {
    let m = carrier
        .min()
        .unsigned_abs()
        .max(carrier.max().unsigned_abs()) as f64;
    TOLERANCE_SLACK.max(8.0 * f64::EPSILON * m)
}

/// Whether the terms of `i` sum to 1 over its whole range (checked at every
/// breakpoint and between: the sum is piecewise linear).
pub fn strong_partition(i: &fuzzy_dsl::ir::Input) -> bool {
    if i.terms.iter().any(|t| t.shape.is_discontinuous()) {
        return false;
    }
    let mut xs: Vec<f64> = i.breakpoints();
    for t in &i.terms {
        xs.extend(t.shape.breakpoints());
    }
    xs.retain(|x| *x >= i.lo && *x <= i.hi);
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    let mids: Vec<f64> = xs.windows(2).map(|w| (w[0] + w[1]) / 2.0).collect();
    xs.iter().chain(&mids).all(|&x| {
        let s: f64 = i.terms.iter().map(|t| t.shape.degree(x)).sum();
        (s - 1.0).abs() < 1e-9
    })
}

/// Whether the rules naming output `o` each test every input and together
/// cover every combination of terms (`unique`: each exactly once).
pub(crate) fn full_grid(c: &Controller, o: usize, unique: bool) -> bool {
    let n = c.inputs.len();
    let mut seen = std::collections::HashMap::new();
    for r in &c.rules {
        if !r.consequent.iter().any(|&(oo, _)| oo == o) {
            continue;
        }
        if r.antecedent.len() != n {
            return false;
        }
        let mut key = vec![0; n];
        for &(i, t) in &r.antecedent {
            key[i] = t;
        }
        *seen.entry(key).or_insert(0usize) += 1;
    }
    let cells: usize = c.inputs.iter().map(|i| i.terms.len()).product();
    seen.len() == cells && (!unique || seen.values().all(|&k| k == 1))
}

/// The integer input domain: each input's declared range within its carrier.
pub(crate) fn domain(c: &Controller) -> Result<Vec<(i64, i64)>, LowerError> {
    c.inputs
        .iter()
        .map(|i| {
            let lo = (i.lo.ceil() as i64).max(i.carrier.min());
            let hi = (i.hi.floor() as i64).min(i.carrier.max());
            if lo > hi {
                Err(LowerError::Range(RangeError::Input {
                    input: i.name.clone(),
                    carrier: i.carrier,
                    lo: i.lo,
                    hi: i.hi,
                }))
            } else {
                Ok((lo, hi))
            }
        })
        .collect()
}

/// Lowers `c` to a fixed-point plan and measures its error; fails if the
/// error exceeds an output's tolerance. With `measure: false` it only
/// lowers (see [`LowerOptions::measure`]).
pub fn lower(c: &Controller, opts: &LowerOptions) -> Result<Plan, LowerError> {
    let strategy = opts.strategy.or(c.strategy).unwrap_or(Strategy::Inline);
    if strategy == Strategy::Auto {
        return auto(|s| {
            lower(
                c,
                &LowerOptions {
                    strategy: Some(s),
                    ..opts.clone()
                },
            )
        });
    }
    // Not measuring: no reference values over the domain either.
    let unmeasured;
    let opts = if opts.measure {
        opts
    } else {
        unmeasured = LowerOptions {
            max_exhaustive: 0,
            samples: 0,
            ..opts.clone()
        };
        &unmeasured
    };
    let model = Model::classic(c)?;
    let plan = match strategy {
        Strategy::Inline => {
            let dom = domain(c)?;
            let (program, summary) = inline::lower(c, &dom)?;
            let mut plan = skeleton(&model, opts, strategy, program, None, summary);
            let mut budget = Budget::new(opts);
            plan.bound =
                bound::measure_within(&model, &plan, &[], opts, &mut budget, bound::SPECIAL, true)?;
            plan
        }
        Strategy::Table | Strategy::Auto => table::lower(&model, opts)?,
    };
    check_tolerance(&plan)?;
    Ok(plan)
}

/// Lowers a model (an engine with its codes, [`Model::engine`]) by its
/// strategy (the options', else the source's, else table for one or two
/// inputs and inline for more): table takes
/// any engine of one or two inputs, inline ([`engine_inline`]) a
/// Takagi–Sugeno or Tsukamoto engine of any number, auto the cheaper of
/// those that lower; fails as [`lower`] does.
pub fn lower_model(m: &Model, opts: &LowerOptions) -> Result<Plan, LowerError> {
    let opts = if opts.measure {
        opts.clone()
    } else {
        LowerOptions {
            max_exhaustive: 0,
            samples: 0,
            ..opts.clone()
        }
    };
    let by = |s: Strategy| -> Result<Plan, LowerError> {
        let plan = match s {
            Strategy::Inline => engine_inline::lower(m, &opts)?,
            _ => table::lower(m, &opts)?,
        };
        check_tolerance(&plan)?;
        Ok(plan)
    };
    let applies = if m.inputs.len() <= 2 {
        Strategy::Table
    } else {
        Strategy::Inline
    };
    let mut plan = match opts.strategy.or(m.strategy).unwrap_or(applies) {
        Strategy::Auto => match m.source_engine().map(engine_inline::supports) {
            Some(Err(LowerError::Unsupported(u))) => {
                let mut p = by(Strategy::Table)?;
                p.summary = format!(
                    "auto took table, the one strategy for an engine outside the fixed-point \
                     class and outside what the inline strategy takes ({u}); {}",
                    p.summary
                );
                p
            }
            _ => auto(by)?,
        },
        s => by(s)?,
    };
    if opts.measure && opts.rounding {
        let codes: u128 = m.domain().iter().map(|d| (d.1 - d.0) as u128 + 1).product();
        if let (Some(progress), true, true) = (
            opts.progress,
            m.is_engine(),
            codes > opts.max_exhaustive as u128,
        ) {
            let per_box = 9 * m.steps.max(1);
            (progress.0)(&Stage {
                task: &Task::RoundingBound {
                    boxes: opts.max_work / per_box,
                    per_box,
                },
                steps: opts.max_work,
                spent: 0,
                limit: opts.max_work,
            });
        }
        plan.bound.rounding = m.rounding(opts.max_exhaustive, opts.max_work);
    }
    Ok(plan)
}

/// `strategy = auto`: the plan of each strategy ([`Strategy::ALL`]) by
/// `lower_with`, the one of least [`Program::cost`] among those that lower
/// within the tolerance, its summary saying which it took and why; the
/// first strategy's refusal if none lowers.
pub fn auto(
    mut lower_with: impl FnMut(Strategy) -> Result<Plan, LowerError>,
) -> Result<Plan, LowerError> {
    let mut tried = vec![];
    let mut best: Option<Plan> = None;
    let mut first_err = None;
    for s in Strategy::ALL {
        match lower_with(s) {
            Ok(p) => {
                let cost = p.program.cost();
                tried.push(format!(
                    "{s}: ~{cost} cycles, {} table bytes",
                    p.table_bytes()
                ));
                if best.as_ref().is_none_or(|b| cost < b.program.cost()) {
                    best = Some(p);
                }
            }
            Err(e) => {
                tried.push(format!("{s}: not available ({e})"));
                first_err.get_or_insert(e);
            }
        }
    }
    match (best, first_err) {
        (Some(mut p), _) => {
            p.summary = format!(
                "auto took {} as the cheapest by the cost model (estimated AVR cycles; {}); {}",
                p.strategy,
                tried.join("; "),
                p.summary
            );
            Ok(p)
        }
        (None, Some(e)) => Err(e),
        (None, None) => Err(LowerError::Unsupported(Unsupported::NoGrid {
            densities: vec![],
        })),
    }
}

/// Fails with [`LowerError::Tolerance`] if any output's error exceeds its
/// tolerance.
pub fn check_tolerance(plan: &Plan) -> Result<(), LowerError> {
    for (o, e) in plan.outputs.iter().zip(&plan.bound.errors) {
        if e.max > o.tolerance + tolerance_slack(o.carrier) {
            return Err(LowerError::Tolerance {
                strategy: plan.strategy,
                output: o.name.clone(),
                error: e.max,
                tolerance: o.tolerance,
                at: e.at.clone(),
                method: plan.bound.method.clone(),
            });
        }
    }
    Ok(())
}

/// A plan with `program` and an empty bound.
pub(crate) fn skeleton(
    c: &Model,
    opts: &LowerOptions,
    strategy: Strategy,
    program: Program,
    grid: Option<Grid>,
    summary: String,
) -> Plan {
    Plan {
        name: c.name.clone(),
        strategy,
        inputs: c
            .inputs
            .iter()
            .map(|i| PlanInput {
                name: i.name.clone(),
                carrier: i.carrier,
                lo: i.lo,
                hi: i.hi,
                encoding: i.encoding,
                unit: i.unit.clone(),
            })
            .collect(),
        outputs: c
            .outputs
            .iter()
            .map(|o| PlanOutput {
                name: o.name.clone(),
                carrier: o.carrier,
                tolerance: opts.tolerance.unwrap_or(o.tolerance),
                encoding: o.encoding,
                unit: o.unit.clone(),
                default: o.default,
            })
            .collect(),
        program,
        grid,
        bound: Bound::default(),
        summary,
    }
}

#[cfg(test)]
mod tests;

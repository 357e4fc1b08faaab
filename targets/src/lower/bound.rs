//! The worst-case error of a plan against the reference interpreter.
//!
//! - **Exhaustive** when the integer input domain has at most
//!   [`super::LowerOptions::max_exhaustive`] points and evaluating them all
//!   fits [`super::LowerOptions::max_work`]: every point is evaluated.
//! - **Sampled** otherwise: on each axis a set of *special* values — the
//!   domain's ends, every breakpoint of every term rounded down and up and
//!   ±2 units around it, and (table strategy) every grid node and sub-cell
//!   centre likewise — combined as a Cartesian product (or, if that has more
//!   than 2²⁰ points, 2²⁰ seeded random picks from it), plus
//!   [`super::LowerOptions::samples`] seeded uniform random points. It is a
//!   lower bound on the true maximum; the seed and counts are recorded.
//! - **Proven** beyond that: the sampled points first, then
//!   interval evaluation over boxes of codes ([`super::prove`]), an upper
//!   bound on the true maximum that holds wherever the search stopped.
//!   Where the sampled points already err beyond an output's tolerance
//!   (a witness: the plan is refused either way), the reference cannot be
//!   enclosed (a term the interval evaluation does not take), or the work
//!   limit stops the proof above a tolerance the sampled points are
//!   within, the bound stays sampled (and says so). A proof of the
//!   fixed-point class takes at most a sixteenth of the work limit.

use std::fmt;

use super::model::Model;
use super::{Budget, LowerError, LowerOptions, Plan, Task};

/// The worst error on one output.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct OutputError {
    /// Largest |plan − interpreter|, in output units.
    pub max: f64,
    /// An input where it occurs.
    pub at: Vec<i64>,
}

/// How the error was measured.
#[derive(Debug, Clone, Default, PartialEq)]
pub enum Method {
    /// Not measured.
    #[default]
    None,
    /// Every point of the integer input domain.
    Exhaustive,
    /// Special points and random points, see the module docs.
    Sampled {
        /// Points of the special set evaluated.
        special: u64,
        /// Uniform random points evaluated.
        random: u64,
        /// The random generator's seed.
        seed: u64,
    },
    /// Interval evaluation over boxes of codes ([`super::prove`]): each
    /// output's error is at most the bound, for every input code.
    Proven {
        /// Boxes evaluated.
        boxes: u64,
        /// Per output, the largest error seen at a point (sampled points
        /// and box centres): a lower bound on the true maximum.
        seen: Vec<f64>,
        /// Whether every box was within its target (the largest error seen,
        /// or a quarter of the tolerance) before the work limit: if not,
        /// the bound still holds but is looser.
        complete: bool,
    },
}

impl Method {
    /// Its name in reports: `none`, `exhaustive`, `proven` or `sampled`.
    pub fn name(&self) -> &'static str {
        match self {
            Method::None => "none",
            Method::Exhaustive => "exhaustive",
            Method::Proven { .. } => "proven",
            Method::Sampled { .. } => "sampled",
        }
    }

    /// Whether the bound holds for every input code (exhaustive or proven).
    pub fn is_proof(&self) -> bool {
        matches!(self, Method::Exhaustive | Method::Proven { .. })
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Method::None => write!(f, "not measured"),
            Method::Exhaustive => write!(f, "exhaustive over every integer input"),
            Method::Sampled {
                special,
                random,
                seed,
            } => write!(
                f,
                "sampled: {special} points at the domain ends, breakpoints (±2) and grid \
                 nodes and centres, and {random} uniform random points (xorshift seed {seed:#x}); \
                 a lower bound on the true maximum"
            ),
            Method::Proven {
                boxes,
                seen,
                complete,
            } => {
                let seen: Vec<String> = seen.iter().map(|e| format!("{e:.4}")).collect();
                write!(
                    f,
                    "proven by interval evaluation over {boxes} boxes of codes, an upper bound \
                     for every integer input; the largest error seen at a point is {}",
                    seen.join(", ")
                )?;
                if !*complete {
                    write!(f, " (the work limit stopped the refinement)")?;
                }
                Ok(())
            }
        }
    }
}

/// The measured error of a plan.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Bound {
    /// Per output, in order.
    pub errors: Vec<OutputError>,
    /// How it was measured.
    pub method: Method,
    /// Points evaluated.
    pub points: u64,
    /// The part of the end-to-end bound for rounding a real input to its
    /// code, per output in its units (see [`Rounding`]); `None` where the
    /// inputs are integers in their units (the fixed-point class).
    pub rounding: Option<Rounding>,
}

/// How far the reference moves within one code's cell: for every code `c`
/// and every real input `x` that rounds to it (within the input box),
/// `|f(x) − f(decode(c))|` is at most `max[o]` on output `o`. With the
/// error at the codes, `|decode(code(encode(x))) − f(x)|` is at most their
/// sum.
#[derive(Debug, Clone, PartialEq)]
pub enum Rounding {
    /// Proven by interval evaluation of the reference over every cell
    /// (alone, or within a block whose whole enclosure is no wider).
    Proven {
        /// Per output, in its units.
        max: Vec<f64>,
        /// Cells enclosed alone.
        cells: u64,
        /// Enclosures computed, cells and blocks.
        boxes: u64,
    },
    /// Not proven: why.
    Unproven(String),
}

impl Rounding {
    /// The bound on output `o`, if proven.
    pub fn of(&self, o: usize) -> Option<f64> {
        match self {
            Rounding::Proven { max, .. } => max.get(o).copied(),
            Rounding::Unproven(_) => None,
        }
    }
}

impl Bound {
    /// The largest error over all outputs.
    pub fn max(&self) -> f64 {
        self.errors.iter().map(|e| e.max).fold(0.0, f64::max)
    }
}

/// A seeded xorshift64* generator.
pub(crate) struct Rng(u64);

impl Rng {
    pub(crate) fn new(seed: u64) -> Rng {
        Rng(seed | 1)
    }
    pub(crate) fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    pub(crate) fn range(&mut self, lo: i64, hi: i64) -> i64 {
        let n = (hi - lo) as u64 + 1;
        lo + (self.next() % n) as i64
    }
}

/// Evaluates points and keeps the worst per output, without allocating.
pub(crate) struct Tracker<'a> {
    c: &'a Model,
    plan: &'a Plan,
    xf: Vec<f64>,
    reference: Vec<f64>,
    got: Vec<i64>,
    scratch: Vec<i64>,
    pub(crate) errors: Vec<OutputError>,
    pub(crate) points: u64,
}

impl<'a> Tracker<'a> {
    pub(crate) fn new(c: &'a Model, plan: &'a Plan) -> Tracker<'a> {
        let n = plan.outputs.len();
        Tracker {
            c,
            plan,
            xf: vec![0.0; plan.inputs.len()],
            reference: vec![0.0; n],
            got: vec![0; n],
            scratch: Vec::with_capacity(plan.program.ops.len()),
            errors: vec![OutputError::default(); n],
            points: 0,
        }
    }

    /// Evaluates at `x`; with `cached`, takes the interpreter's values from it.
    #[inline]
    pub(crate) fn point(&mut self, x: &[i64], cached: Option<&[f64]>) {
        self.plan.eval_into(x, &mut self.scratch, &mut self.got);
        let r = match cached {
            Some(r) => r,
            None => {
                for (f, &v) in self.xf.iter_mut().zip(x) {
                    *f = v as f64;
                }
                self.c.eval_into(&self.xf, &mut self.reference);
                &self.reference
            }
        };
        for (((g, r), err), o) in self
            .got
            .iter()
            .zip(r)
            .zip(&mut self.errors)
            .zip(&self.c.outputs)
        {
            // In the output's units.
            let e = (*g as f64 - r).abs() * o.encoding.scale.abs();
            if e > err.max || err.at.is_empty() {
                err.max = e;
                err.at = x.to_vec();
            }
        }
        self.points += 1;
    }
}

/// Calls `f` at every point of `dom` (odometer order, first input fastest).
pub(crate) fn for_each_point(dom: &[(i64, i64)], mut f: impl FnMut(&[i64])) {
    let mut x: Vec<i64> = dom.iter().map(|d| d.0).collect();
    loop {
        f(&x);
        let mut k = 0;
        loop {
            if k == x.len() {
                return;
            }
            if x[k] < dom[k].1 {
                x[k] += 1;
                break;
            }
            x[k] = dom[k].0;
            k += 1;
        }
    }
}

/// Points of the domain.
pub(crate) fn domain_points(plan: &Plan) -> u128 {
    plan.inputs
        .iter()
        .map(|i| (i.hi - i.lo) as u128 + 1)
        .product()
}

/// Measures `plan` against `c`: exhaustively if the domain is small enough,
/// else by the sampled method with `extra` special values per axis, followed
/// by a proof within `opts.max_work` where one is possible (see the module
/// docs).
/// With `opts.measure` false, measures nothing ([`Method::None`]).
pub fn measure(c: &Model, plan: &Plan, extra: &[Vec<f64>], opts: &LowerOptions) -> Bound {
    let unlimited = LowerOptions {
        max_work: u64::MAX,
        ..opts.clone()
    };
    let mut budget = Budget::new(&unlimited);
    measure_within(c, plan, extra, opts, &mut budget, SPECIAL, true).unwrap_or_default()
}

/// Steps of one point of a measurement: the interpreter and the plan.
pub(crate) fn point_steps(c: &Model, plan: &Plan) -> u64 {
    c.steps + plan.program.ops.len() as u64
}

/// Combinations of special values the sampled method evaluates at most.
pub(crate) const SPECIAL: u128 = 1 << 20;

/// As [`measure`], within `budget`: exhaustively only if that fits it too,
/// and refused with [`LowerError::Cost`] if even the sampled method does not;
/// at most `special` combinations of special values ([`SPECIAL`], or fewer
/// for a quick screening). Beyond the exhaustive method, with `prove`, the
/// sampled bound is followed by a proof where one is possible (see the
/// module docs) with what is left of the budget.
pub(crate) fn measure_within(
    c: &Model,
    plan: &Plan,
    extra: &[Vec<f64>],
    opts: &LowerOptions,
    budget: &mut Budget,
    special: u128,
    prove: bool,
) -> Result<Bound, LowerError> {
    if !opts.measure {
        return Ok(Bound::default());
    }
    let dom: Vec<(i64, i64)> = plan.inputs.iter().map(|i| (i.lo, i.hi)).collect();
    let per_point = point_steps(c, plan);
    let points = domain_points(plan);
    let axes = if points <= opts.max_exhaustive as u128 && budget.fits(points * per_point as u128) {
        budget.charge(
            Task::SampledBound {
                points: points as u64,
                per_point,
            },
            points * per_point as u128,
        )?;
        None
    } else {
        let axes = special_values(c, &dom, extra);
        let combos: u128 = axes.iter().map(|a| a.len() as u128).product();
        let n = combos.min(special) + opts.samples as u128;
        budget.charge(
            Task::SampledBound {
                points: u64::try_from(n).unwrap_or(u64::MAX),
                per_point,
            },
            n * per_point as u128,
        )?;
        Some(axes)
    };
    let mut t = Tracker::new(c, plan);
    let Some(axes) = axes else {
        for_each_point(&dom, |x| t.point(x, None));
        return Ok(Bound {
            errors: t.errors,
            method: Method::Exhaustive,
            points: t.points,
            rounding: None,
        });
    };
    let mut rng = Rng::new(opts.seed);
    let combos: u128 = axes.iter().map(|a| a.len() as u128).product();
    let mut x = vec![0i64; dom.len()];
    if combos <= special {
        let idx: Vec<(i64, i64)> = axes.iter().map(|a| (0, a.len() as i64 - 1)).collect();
        for_each_point(&idx, |i| {
            for k in 0..i.len() {
                x[k] = axes[k][i[k] as usize];
            }
            t.point(&x, None);
        });
    } else {
        for _ in 0..special {
            for k in 0..x.len() {
                x[k] = axes[k][rng.range(0, axes[k].len() as i64 - 1) as usize];
            }
            t.point(&x, None);
        }
    }
    let special = t.points;
    for _ in 0..opts.samples {
        for k in 0..x.len() {
            x[k] = rng.range(dom[k].0, dom[k].1);
        }
        t.point(&x, None);
    }
    let sampled = Bound {
        errors: t.errors,
        method: Method::Sampled {
            special,
            random: opts.samples,
            seed: opts.seed,
        },
        points: t.points,
        rounding: None,
    };
    // A point over the tolerance is a witness: no proof changes the verdict.
    if !prove || !opts.prove || over_tolerance(plan, &sampled, opts) {
        return Ok(sampled);
    }
    match super::prove::prove(c, plan, &sampled, opts, budget) {
        // A proof the work limit stopped above a tolerance the sampled
        // points are within decides nothing: the bound stays sampled.
        Some(p) if !over_tolerance(plan, &p, opts) => Ok(p),
        _ => Ok(sampled),
    }
}

/// Whether an output's error in `b` exceeds its tolerance (NaN does).
fn over_tolerance(plan: &Plan, b: &Bound, opts: &LowerOptions) -> bool {
    plan.outputs.iter().zip(&b.errors).any(|(o, e)| {
        let limit = opts.tolerance.unwrap_or(o.tolerance) + super::tolerance_slack(o.carrier);
        e.max.is_nan() || e.max > limit
    })
}

/// The special values of each axis, sorted and within the domain.
fn special_values(c: &Model, dom: &[(i64, i64)], extra: &[Vec<f64>]) -> Vec<Vec<i64>> {
    dom.iter()
        .enumerate()
        .map(|(k, &(lo, hi))| {
            let mut v = vec![lo, hi];
            let mut centres: Vec<f64> = c.inputs[k].special.clone();
            if let Some(e) = extra.get(k) {
                centres.extend(e);
            }
            for b in centres {
                if !b.is_finite() {
                    continue;
                }
                let f = b.floor().clamp(lo as f64, hi as f64) as i64;
                for d in -2..=3 {
                    v.push((f + d).clamp(lo, hi));
                }
            }
            v.sort_unstable();
            v.dedup();
            v
        })
        .collect()
}

//! A proven bound on a plan's error over a domain too large to evaluate
//! point by point: interval evaluation over boxes of codes.
//!
//! For a box `B` of input codes, [`Program::eval_box`] gives an interval
//! holding every value the plan's program takes on `B`, and the
//! reference's interval evaluation ([`Model::enclose`]: the engine's over
//! the real box `decode(B)`, or the fixed-point class's interpreter's) one
//! holding every value the reference takes there, so no point of `B` errs
//! by more than `max(P.hi − R.lo, R.hi − P.lo)`. The domain is tiled in
//! boxes aligned to the plan's table grid (or the inputs' breakpoints); the
//! box of largest bound is halved on its widest axis while its bound
//! exceeds `max(largest error seen at a point, a quarter of the
//! tolerance)` and half of what is left of the work budget allows (a later
//! table candidate may need a proof too); every box's centre is evaluated
//! as a point. The proven bound is the largest over the boxes left, so it
//! holds wherever the search stops. A box of one code is evaluated
//! exactly. Two threads share the boxes.

use std::cmp::Ordering as CmpOrdering;
use std::collections::BinaryHeap;
use std::sync::atomic::{AtomicU64, Ordering};

use super::bound::{Bound, Method, OutputError};
use super::model::Model;
use super::ops::{Op, Program};
use super::{Budget, LowerOptions, Plan, Task};

impl Program {
    /// An interval of each value of the program (in [`Program::ops`] order)
    /// holding every value it takes for inputs `x` with `lo[k] <= x[k] <=
    /// hi[k]`, into `vals` (resized once). Sound for every operation: a
    /// table read over an index interval takes the least and greatest of
    /// those entries; [`Op::Tri`], linear in its weights for fixed entries,
    /// takes its extremes at the corners of the weights' region.
    pub fn eval_box_into(&self, lo: &[i64], hi: &[i64], vals: &mut Vec<(i64, i64)>) {
        vals.clear();
        vals.reserve(self.ops.len());
        for (k, op) in self.ops.iter().enumerate() {
            let r = |v: usize| (vals[v].0 as i128, vals[v].1 as i128);
            let (a, b): (i128, i128) = match *op {
                Op::Input(i) => {
                    let (l, h) = (lo.get(i).copied(), hi.get(i).copied());
                    match (l, h) {
                        (Some(l), Some(h)) if l <= h => (l as i128, h as i128),
                        _ => (self.ranges[k].0 as i128, self.ranges[k].1 as i128),
                    }
                }
                Op::Const(c) => (c as i128, c as i128),
                Op::Add(x, y) => {
                    let (x, y) = (r(x), r(y));
                    (x.0 + y.0, x.1 + y.1)
                }
                Op::Sub(x, y) => {
                    let (x, y) = (r(x), r(y));
                    (x.0 - y.1, x.1 - y.0)
                }
                Op::Mul(x, y) => {
                    let (x, y) = (r(x), r(y));
                    let c = [x.0 * y.0, x.0 * y.1, x.1 * y.0, x.1 * y.1];
                    (min4(c), max4(c))
                }
                Op::Shr(x, s) => {
                    let x = vals[x];
                    ((x.0 >> s) as i128, (x.1 >> s) as i128)
                }
                Op::ShrV(x, s) => {
                    // Monotone in the value for a fixed amount, and in the
                    // amount (either way) for a fixed value.
                    let x = vals[x];
                    let (s0, s1) = (vals[s].0.clamp(0, 63), vals[s].1.clamp(0, 63));
                    (
                        (x.0 >> s0).min(x.0 >> s1) as i128,
                        (x.1 >> s0).max(x.1 >> s1) as i128,
                    )
                }
                Op::AndC(x, m) => {
                    let x = vals[x];
                    if x.0 == x.1 {
                        ((x.0 & m) as i128, (x.0 & m) as i128)
                    } else if m >= 0 && (m as u64).wrapping_add(1).is_power_of_two() {
                        // The low bits: monotone within one block of 2^bits.
                        let bits = 64 - (m as u64).leading_zeros();
                        let same = bits >= 63 || (x.0 >> bits) == (x.1 >> bits);
                        if same {
                            ((x.0 & m) as i128, (x.1 & m) as i128)
                        } else {
                            (0, m as i128)
                        }
                    } else if x.0 >= 0 {
                        (0, x.1.min(m).max(0) as i128)
                    } else {
                        (0, m.max(0) as i128)
                    }
                }
                Op::Div(x, y) => {
                    // Truncation is monotone in each operand for a positive
                    // divisor: the extremes are at the corners.
                    let (x, y) = (vals[x], vals[y]);
                    let (y0, y1) = (y.0.max(1), y.1.max(1));
                    let c = [x.0 / y0, x.0 / y1, x.1 / y0, x.1 / y1].map(|v| v as i128);
                    (min4(c), max4(c))
                }
                Op::DivSteps(x, y, _) => {
                    // As a division, within the quotient's proven interval.
                    let (x, y) = (vals[x], vals[y]);
                    let (y0, y1) = (y.0.max(1), y.1.max(1));
                    let c = [x.0 / y0, x.0 / y1, x.1 / y0, x.1 / y1].map(|v| v as i128);
                    let whole = (self.ranges[k].0 as i128, self.ranges[k].1 as i128);
                    (min4(c).max(whole.0), max4(c).min(whole.1))
                }
                Op::Min(x, y) => {
                    let (x, y) = (r(x), r(y));
                    (x.0.min(y.0), x.1.min(y.1))
                }
                Op::Max(x, y) => {
                    let (x, y) = (r(x), r(y));
                    (x.0.max(y.0), x.1.max(y.1))
                }
                Op::Clamp(x, l, h) => {
                    let x = r(x);
                    (
                        x.0.clamp(l as i128, h as i128),
                        x.1.clamp(l as i128, h as i128),
                    )
                }
                Op::Ge(x, y) => {
                    let (x, y) = (r(x), r(y));
                    if x.0 >= y.1 {
                        (1, 1)
                    } else if x.1 < y.0 {
                        (0, 0)
                    } else {
                        (0, 1)
                    }
                }
                Op::Select(c, x, y) => {
                    let (c, x, y) = (vals[c], r(x), r(y));
                    match c {
                        (1, 1) => x,
                        (0, 0) => y,
                        _ => (x.0.min(y.0), x.1.max(y.1)),
                    }
                }
                Op::Load(t, i) => {
                    let d = &self.tables[t].data;
                    let whole = (self.ranges[k].0 as i128, self.ranges[k].1 as i128);
                    match self.ops[i] {
                        // An index that is one of two: either entry range
                        // (the triangle's middle corner), not all between.
                        Op::Select(c, x, y) if vals[c] == (0, 1) => {
                            let (a, b) = (entries(d, vals[x]), entries(d, vals[y]));
                            match (a, b) {
                                (Some(a), Some(b)) => (a.0.min(b.0), a.1.max(b.1)),
                                _ => whole,
                            }
                        }
                        _ => entries(d, vals[i]).unwrap_or(whole),
                    }
                }
                Op::Xor(x, y) => {
                    let (x, y) = (vals[x], vals[y]);
                    // A constant mask of low bits over a value within them
                    // is `mask − value`; 0 changes nothing.
                    let flip = |v: (i64, i64), m: (i64, i64)| {
                        let c = m.0;
                        if m == (0, 0) {
                            return Some((v.0 as i128, v.1 as i128));
                        }
                        (m.0 == m.1
                            && c >= 0
                            && (c as u64).wrapping_add(1).is_power_of_two()
                            && v.0 >= 0
                            && v.1 <= c)
                            .then(|| ((c - v.1) as i128, (c - v.0) as i128))
                    };
                    if x.0 == x.1 && y.0 == y.1 {
                        ((x.0 ^ y.0) as i128, (x.0 ^ y.0) as i128)
                    } else if let Some(r) = flip(x, y).or_else(|| flip(y, x)) {
                        r
                    } else {
                        let top = x.1.max(y.1).max(0) as u64;
                        let bits = 64 - top.leading_zeros();
                        (0, ((1u128 << bits) - 1) as i128)
                    }
                }
                Op::Tri(n, h, l, one) => {
                    tri_box([r(n[0]), r(n[1]), r(n[2])], r(h), r(l), one as i128)
                }
            };
            // Within what the builder proved (both hold every value).
            let (p0, p1) = self.ranges[k];
            let (a, b) = (a.max(p0 as i128), b.min(p1 as i128));
            vals.push(if a <= b {
                (a as i64, b as i64)
            } else {
                (p0, p1)
            });
        }
    }

    /// The interval of each output over the box `lo ..= hi` of inputs
    /// ([`Program::eval_box_into`]).
    pub fn eval_box(&self, lo: &[i64], hi: &[i64]) -> Vec<(i64, i64)> {
        let mut vals = Vec::new();
        self.eval_box_into(lo, hi, &mut vals);
        self.outputs.iter().map(|&v| vals[v]).collect()
    }
}

/// The least and greatest entries of `d` at indices `i.0 ..= i.1` (within
/// the table).
fn entries(d: &[i64], i: (i64, i64)) -> Option<(i128, i128)> {
    let n = d.len() as i64;
    let (i0, i1) = (i.0.clamp(0, n - 1), i.1.clamp(0, n - 1));
    let s = d.get(i0 as usize..=i1 as usize)?;
    Some((*s.iter().min()? as i128, *s.iter().max()? as i128))
}

fn min4(c: [i128; 4]) -> i128 {
    c[0].min(c[1]).min(c[2]).min(c[3])
}

fn max4(c: [i128; 4]) -> i128 {
    c[0].max(c[1]).max(c[2]).max(c[3])
}

/// `n0·(one − h) + n1·(h − l) + n2·l` over entries in `n`, `h` in `hr`, `l`
/// in `lr`, where `0 <= l <= h <= one` at every point: for fixed weights
/// the weights are non-negative, so the value lies between the sums with
/// every entry at its least and at its greatest; each sum is linear in
/// `(h, l)`, so its extremes over the region `hr × lr ∩ {l <= h}` are at
/// the region's corners.
fn tri_box(n: [(i128, i128); 3], hr: (i128, i128), lr: (i128, i128), one: i128) -> (i128, i128) {
    let hr = (hr.0.clamp(0, one), hr.1.clamp(0, one));
    let lr = (lr.0.clamp(0, one), lr.1.clamp(0, one));
    let mut corners: Vec<(i128, i128)> = [(hr.0, lr.0), (hr.0, lr.1), (hr.1, lr.0), (hr.1, lr.1)]
        .into_iter()
        .filter(|&(h, l)| l <= h)
        .collect();
    let (t0, t1) = (hr.0.max(lr.0), hr.1.min(lr.1));
    if t0 <= t1 {
        corners.push((t0, t0));
        corners.push((t1, t1));
    }
    if corners.is_empty() {
        let lo = n.iter().map(|v| v.0).min().unwrap_or(0);
        let hi = n.iter().map(|v| v.1).max().unwrap_or(0);
        return ((lo * one).min(hi * one), (lo * one).max(hi * one));
    }
    let f = |e: [i128; 3], (h, l): (i128, i128)| e[0] * (one - h) + e[1] * (h - l) + e[2] * l;
    let lows = [n[0].0, n[1].0, n[2].0];
    let highs = [n[0].1, n[1].1, n[2].1];
    let lo = corners.iter().map(|&c| f(lows, c)).min().unwrap_or(0);
    let hi = corners.iter().map(|&c| f(highs, c)).max().unwrap_or(0);
    (lo, hi)
}

/// A box of codes with its bound per output (output units).
#[derive(Debug, Clone)]
struct Cell {
    lo: Vec<i64>,
    hi: Vec<i64>,
    bound: Vec<f64>,
    /// `max_o bound[o] / tolerance[o]`: the order of the search.
    key: f64,
}

impl PartialEq for Cell {
    fn eq(&self, o: &Cell) -> bool {
        self.key.total_cmp(&o.key) == CmpOrdering::Equal
    }
}
impl Eq for Cell {}
impl PartialOrd for Cell {
    fn partial_cmp(&self, o: &Cell) -> Option<CmpOrdering> {
        Some(self.cmp(o))
    }
}
impl Ord for Cell {
    fn cmp(&self, o: &Cell) -> CmpOrdering {
        self.key.total_cmp(&o.key)
    }
}

/// Work shared by the threads of a proof.
struct Shared {
    /// Steps spent.
    spent: AtomicU64,
    /// The allowance.
    limit: u64,
    /// The largest error seen at a point per output (`f64` bits: for
    /// non-negative values their order is the integers').
    seen: Vec<AtomicU64>,
}

/// One thread's evaluator.
struct Prover<'a> {
    model: &'a Model,
    /// Per input, the codes where the plan's table cell changes.
    edges: &'a [Vec<i64>],
    plan: &'a Plan,
    shared: &'a Shared,
    per_box: u64,
    tol: Vec<f64>,
    vals: Vec<(i64, i64)>,
    scratch: Vec<i64>,
    got: Vec<i64>,
    xf: Vec<f64>,
    reference: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
    errors: Vec<OutputError>,
    points: u64,
    boxes: u64,
}

/// A quarter of the tolerance: boxes bounded below it are not split.
const TOLERANCE_FRACTION: f64 = 1.0 / 4.0;

impl<'a> Prover<'a> {
    fn new(model: &'a Model, plan: &'a Plan, shared: &'a Shared, edges: &'a [Vec<i64>]) -> Self {
        let n = plan.outputs.len();
        Prover {
            model,
            edges,
            plan,
            shared,
            per_box: box_steps(model, plan),
            tol: plan
                .outputs
                .iter()
                .map(|o| o.tolerance.max(f64::MIN_POSITIVE))
                .collect(),
            vals: Vec::new(),
            scratch: Vec::new(),
            got: vec![0; n],
            xf: vec![0.0; plan.inputs.len()],
            reference: vec![0.0; n],
            a: vec![0.0; plan.inputs.len()],
            b: vec![0.0; plan.inputs.len()],
            errors: vec![OutputError::default(); n],
            points: 0,
            boxes: 0,
        }
    }

    /// The error at `x` per output, recorded as seen.
    fn point(&mut self, x: &[i64]) -> Vec<f64> {
        self.plan.eval_into(x, &mut self.scratch, &mut self.got);
        for (f, &v) in self.xf.iter_mut().zip(x) {
            *f = v as f64;
        }
        self.model.eval_into(&self.xf, &mut self.reference);
        self.points += 1;
        let mut out = Vec::with_capacity(self.got.len());
        for (o, ((g, r), out_o)) in self
            .got
            .iter()
            .zip(&self.reference)
            .zip(&self.model.outputs)
            .enumerate()
        {
            let e = (*g as f64 - r).abs() * out_o.encoding.scale.abs();
            // NaN: no bound.
            let e = if e.is_nan() { f64::INFINITY } else { e };
            let err = &mut self.errors[o];
            if e > err.max || err.at.is_empty() {
                err.max = e;
                err.at = x.to_vec();
            }
            self.shared.seen[o].fetch_max(e.to_bits(), Ordering::Relaxed);
            out.push(e);
        }
        out
    }

    /// Counts one box's work; false when the allowance is spent.
    fn take(&self) -> bool {
        let before = self.shared.spent.fetch_add(self.per_box, Ordering::Relaxed);
        before + self.per_box <= self.shared.limit
    }

    /// The box `lo ..= hi` with its bound, its centre evaluated.
    fn cell(&mut self, lo: Vec<i64>, hi: Vec<i64>) -> Cell {
        self.boxes += 1;
        let bound = if lo == hi {
            self.point(&lo)
        } else {
            let centre: Vec<i64> = lo.iter().zip(&hi).map(|(&l, &h)| l + (h - l) / 2).collect();
            self.point(&centre);
            self.bound(&lo, &hi)
        };
        let key = bound
            .iter()
            .zip(&self.tol)
            .map(|(b, t)| b / t)
            .fold(0.0, f64::max);
        Cell { lo, hi, bound, key }
    }

    /// `max(P.hi − R.lo, R.hi − P.lo)` per output, in its units.
    fn bound(&mut self, lo: &[i64], hi: &[i64]) -> Vec<f64> {
        self.plan.program.eval_box_into(lo, hi, &mut self.vals);
        for (k, (&l, &h)) in lo.iter().zip(hi).enumerate() {
            self.a[k] = l as f64;
            self.b[k] = h as f64;
        }
        let n = self.plan.outputs.len();
        let Ok(encl) = self.model.enclose(&self.a, &self.b) else {
            return vec![f64::INFINITY; n];
        };
        let mut out = Vec::with_capacity(n);
        for (o, (en, mo)) in encl.iter().zip(&self.model.outputs).enumerate() {
            let p = self.vals[self.plan.program.outputs[o]];
            let b = match *en {
                Some((c0, c1)) => {
                    let e = (p.1 as f64 - c0).max(c1 - p.0 as f64);
                    e.max(0.0) * mo.encoding.scale.abs()
                }
                None => f64::INFINITY,
            };
            out.push(b);
        }
        out
    }

    /// Whether every output of `c` is within its target.
    fn done(&self, c: &Cell) -> bool {
        c.bound.iter().enumerate().all(|(o, &b)| {
            let seen = f64::from_bits(self.shared.seen[o].load(Ordering::Relaxed));
            b <= seen.max(TOLERANCE_FRACTION * self.tol[o])
        })
    }

    /// Searches from `cells`; the largest bound per output over the boxes
    /// left, and whether the allowance ran out first.
    fn search(&mut self, start: Vec<(Vec<i64>, Vec<i64>)>) -> (Vec<f64>, bool) {
        let n = self.plan.outputs.len();
        let mut max = vec![0.0f64; n];
        let mut heap = BinaryHeap::with_capacity(start.len());
        for (lo, hi) in start {
            let c = self.cell(lo, hi);
            heap.push(c);
        }
        let mut stopped = false;
        while let Some(c) = heap.pop() {
            let single = c.lo == c.hi;
            if single || self.done(&c) {
                for (m, &b) in max.iter_mut().zip(&c.bound) {
                    *m = m.max(b);
                }
                continue;
            }
            if !self.take() || !self.take() {
                heap.push(c);
                stopped = true;
                break;
            }
            let k = (0..c.lo.len())
                .max_by_key(|&k| c.hi[k] - c.lo[k])
                .unwrap_or(0);
            let m = split_at(self.edges.get(k).map_or(&[][..], |e| e), c.lo[k], c.hi[k]);
            let (mut h1, mut l2) = (c.hi.clone(), c.lo.clone());
            h1[k] = m;
            l2[k] = m + 1;
            let a = self.cell(c.lo, h1);
            let b = self.cell(l2, c.hi);
            heap.push(a);
            heap.push(b);
        }
        for c in heap {
            for (m, &b) in max.iter_mut().zip(&c.bound) {
                *m = m.max(b);
            }
        }
        (max, stopped)
    }
}

/// Estimated steps of one box: the engine's interval evaluation (some
/// 8 point evaluations), a point at its centre, and the program twice.
pub(crate) fn box_steps(c: &Model, plan: &Plan) -> u64 {
    9 * c.steps + 3 * plan.program.ops.len() as u64
}

/// The last code of the lower half when `lo ..= hi` (`lo < hi`) is halved:
/// at the edge (the first code of a cell) nearest the middle if one lies
/// within, so that fewer boxes straddle a cell; else the middle.
fn split_at(edges: &[i64], lo: i64, hi: i64) -> i64 {
    let mid = lo + (hi - lo) / 2;
    let a = edges.partition_point(|&e| e <= lo);
    let b = edges.partition_point(|&e| e <= hi);
    edges[a..b]
        .iter()
        .min_by_key(|&&e| (e - 1 - mid).abs())
        .map_or(mid, |&e| e - 1)
}

/// Per input, the codes where a table index of the plan changes along the
/// line through the other inputs' smallest codes (at most
/// [`MAX_EDGE_SCAN`] codes scanned per input; none beyond).
fn edges(plan: &Plan) -> Vec<Vec<i64>> {
    let p = &plan.program;
    let loads: Vec<usize> = p
        .ops
        .iter()
        .filter_map(|op| match *op {
            Op::Load(_, i) => Some(i),
            _ => None,
        })
        .collect();
    let base: Vec<i64> = plan.inputs.iter().map(|i| i.lo).collect();
    let mut out = vec![];
    let mut vals = Vec::new();
    let mut o = vec![0; p.outputs.len()];
    for (k, i) in plan.inputs.iter().enumerate() {
        let mut e = vec![];
        if loads.is_empty() || (i.hi - i.lo) as u64 >= MAX_EDGE_SCAN {
            out.push(e);
            continue;
        }
        let mut x = base.clone();
        let mut prev: Option<Vec<i64>> = None;
        for c in i.lo..=i.hi {
            x[k] = c;
            p.eval_into(&x, &mut vals, &mut o);
            let idx: Vec<i64> = loads.iter().map(|&v| vals[v]).collect();
            if prev.as_ref().is_some_and(|q| *q != idx) {
                e.push(c);
            }
            prev = Some(idx);
        }
        out.push(e);
    }
    out
}

/// Codes of an input scanned at most for its edges.
const MAX_EDGE_SCAN: u64 = 1 << 20;

/// The smallest and the largest corner of a box of codes.
type Corners = (Vec<i64>, Vec<i64>);

/// The share of [`LowerOptions::max_work`] a proof of the fixed-point class
/// takes at most (an engine's takes half of what is left).
const CLASS_SHARE: u64 = 16;

/// Boxes at most of the starting tiling.
const MAX_START: usize = 1 << 16;

/// The starting boxes: the domain cut where the plan's table grid (or the
/// inputs' breakpoints) has its nodes, coarsened to at most `max` boxes.
fn tiling(c: &Model, plan: &Plan, edges: &[Vec<i64>], max: usize) -> Vec<(Vec<i64>, Vec<i64>)> {
    let dom: Vec<(i64, i64)> = plan.inputs.iter().map(|i| (i.lo, i.hi)).collect();
    let mut cuts: Vec<Vec<i64>> = dom
        .iter()
        .enumerate()
        .map(|(k, &(lo, hi))| {
            let nodes: Vec<f64> = match &plan.grid {
                Some(g) => g.axes.get(k).map(|a| a.nodes.clone()).unwrap_or_default(),
                None => c.inputs.get(k).map(|i| i.axis.clone()).unwrap_or_default(),
            };
            // Each segment starts at a cut: an edge, else a node.
            let mut v: Vec<i64> = match edges.get(k) {
                Some(e) if !e.is_empty() => e.clone(),
                _ => nodes
                    .iter()
                    .filter(|t| t.is_finite())
                    .map(|t| t.ceil())
                    .filter(|&t| t > lo as f64 && t <= hi as f64)
                    .map(|t| t as i64)
                    .collect(),
            };
            v.push(lo);
            v.sort_unstable();
            v.dedup();
            v
        })
        .collect();
    let count = |cuts: &[Vec<i64>]| cuts.iter().map(Vec::len).product::<usize>();
    while count(&cuts) > max.max(1) {
        let k = (0..cuts.len()).max_by_key(|&k| cuts[k].len()).unwrap_or(0);
        cuts[k] = cuts[k].iter().copied().step_by(2).collect();
    }
    let idx: Vec<(i64, i64)> = cuts.iter().map(|v| (0, v.len() as i64 - 1)).collect();
    let mut out = Vec::with_capacity(count(&cuts));
    super::bound::for_each_point(&idx, |p| {
        let mut lo = Vec::with_capacity(p.len());
        let mut hi = Vec::with_capacity(p.len());
        for (k, &j) in p.iter().enumerate() {
            let j = j as usize;
            lo.push(cuts[k][j]);
            hi.push(cuts[k].get(j + 1).map_or(dom[k].1, |&n| n - 1));
        }
        out.push((lo, hi));
    });
    out
}

/// A proven bound of `plan` against its model, within half of what
/// is left of `budget` and at most `opts.max_work` (charged what it spends), with `sampled` (a measurement of the same
/// plan at points) as the errors seen so far. `None` when the reference
/// cannot be enclosed, or the budget does not take the starting boxes.
pub(crate) fn prove(
    c: &Model,
    plan: &Plan,
    sampled: &Bound,
    opts: &LowerOptions,
    budget: &mut Budget,
) -> Option<Bound> {
    if !opts.measure || plan.inputs.len() != c.inputs.len() {
        return None;
    }
    // The reference must be enclosed at all (its terms and norms supported).
    let lo: Vec<f64> = c.inputs.iter().map(|i| i.lo as f64).collect();
    let hi: Vec<f64> = c.inputs.iter().map(|i| i.hi as f64).collect();
    c.enclose(&lo, &hi).ok()?;
    let per_box = box_steps(c, plan);
    // Half of what is left (a later table candidate may need a proof too),
    // and never more than the options' limit.
    let mut left = (budget.limit.saturating_sub(budget.spent) / 2).min(opts.max_work);
    if !c.is_engine() {
        // The class's enclosures are looser (every rule's strength is
        // taken apart from the others'), and its outputs' tolerances are
        // often their rounding: a proof that cannot reach them should not
        // cost more than the sampled bound it would replace.
        left = left.min(opts.max_work / CLASS_SHARE);
    }
    let fits = (left / per_box.max(1)) as usize;
    let edges = edges(plan);
    let start = tiling(c, plan, &edges, (fits / 4).min(MAX_START));
    if start.len() > fits {
        return None;
    }
    let task = Task::ProvenBound {
        boxes: left / per_box.max(1),
        per_box,
    };
    if let Some(progress) = budget.progress {
        (progress.0)(&super::Stage {
            task: &task,
            steps: left,
            spent: budget.spent,
            limit: budget.limit,
        });
    }
    let n = plan.outputs.len();
    let shared = Shared {
        spent: AtomicU64::new(start.len() as u64 * per_box),
        limit: left,
        seen: (0..n)
            .map(|o| {
                let e = sampled.errors.get(o).map_or(0.0, |e| e.max);
                AtomicU64::new(if e.is_nan() { f64::INFINITY } else { e }.to_bits())
            })
            .collect(),
    };
    let (a, b): (Vec<_>, Vec<_>) = start.into_iter().enumerate().partition(|(k, _)| k % 2 == 0);
    let strip = |v: Vec<(usize, Corners)>| v.into_iter().map(|(_, c)| c).collect();
    let (a, b): (Vec<Corners>, Vec<Corners>) = (strip(a), strip(b));
    let run = |part: Vec<(Vec<i64>, Vec<i64>)>| {
        let mut p = Prover::new(c, plan, &shared, &edges);
        let (max, stopped) = p.search(part);
        (max, stopped, p.errors, p.points, p.boxes)
    };
    let (ra, rb) = std::thread::scope(|s| {
        let h = s.spawn(|| run(a));
        let rb = run(b);
        (h.join(), rb)
    });
    let ra = ra.ok()?;
    let spent = shared.spent.load(Ordering::Relaxed).min(left);
    budget.spent = budget.spent.saturating_add(spent);
    let mut errors: Vec<OutputError> = sampled.errors.clone();
    errors.resize(n, OutputError::default());
    let mut seen: Vec<f64> = errors.iter().map(|e| e.max).collect();
    for part in [&ra.2, &rb.2] {
        for ((e, s), p) in errors.iter_mut().zip(&mut seen).zip(part) {
            if p.max > *s || e.at.is_empty() {
                *s = p.max;
                e.at.clone_from(&p.at);
            }
        }
    }
    for (o, e) in errors.iter_mut().enumerate() {
        // The bound holds every point seen too (a box of one code is exact).
        e.max = ra.0[o].max(rb.0[o]).max(seen[o]);
    }
    Some(Bound {
        errors,
        method: Method::Proven {
            boxes: ra.4 + rb.4,
            seen,
            complete: !(ra.1 || rb.1),
        },
        points: sampled.points + ra.3 + rb.3,
        rounding: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lower::bound::Rng;

    /// Every point of random boxes of `plan` within the box's intervals.
    fn check_boxes(plan: &Plan, boxes: usize, seed: u64) {
        let mut rng = Rng::new(seed);
        let dom: Vec<(i64, i64)> = plan.inputs.iter().map(|i| (i.lo, i.hi)).collect();
        let mut vals = Vec::new();
        let mut scratch = Vec::new();
        let mut checked = 0u64;
        for _ in 0..boxes {
            let mut lo = vec![];
            let mut hi = vec![];
            for &(a, b) in &dom {
                let w = [0, 1, 3, 17, 200][rng.range(0, 4) as usize].min(b - a);
                let l = rng.range(a, b - w);
                lo.push(l);
                hi.push(l + rng.range(0, w));
            }
            plan.program.eval_box_into(&lo, &hi, &mut vals);
            let range: Vec<(i64, i64)> = lo.iter().zip(&hi).map(|(&l, &h)| (l, h)).collect();
            // At most some 4,000 points of each box.
            let mut n = 0;
            super::super::bound::for_each_point(&range, |x| {
                n += 1;
                if n > 4096 {
                    return;
                }
                let mut out = vec![0; plan.outputs.len()];
                plan.program.eval_into(x, &mut scratch, &mut out);
                for (k, &v) in scratch.iter().enumerate() {
                    let (a, b) = vals[k];
                    assert!(
                        a <= v && v <= b,
                        "value {k} ({:?}) = {v} outside {a}..={b} at {x:?} in {lo:?}..={hi:?}",
                        plan.program.ops[k]
                    );
                }
                checked += 1;
            });
        }
        assert!(checked > 0);
    }

    fn engine_plan(src: &str, density: Option<u32>) -> (Model, Plan) {
        let checked = fuzzy_dsl::Format::Fz.read(src);
        let e = checked.engine.expect("test engine reads");
        let m = Model::engine(&e, &[]).expect("a model");
        let plan = super::super::lower_model(
            &m,
            &LowerOptions {
                density,
                rounding: false,
                ..Default::default()
            },
        )
        .expect("lowers");
        (m, plan)
    }

    #[test]
    fn box_intervals_hold_every_point_of_the_examples() {
        for (name, c) in super::super::tests::examples() {
            for s in [
                super::super::Strategy::Inline,
                super::super::Strategy::Table,
            ] {
                let opts = LowerOptions {
                    strategy: Some(s),
                    measure: false,
                    ..Default::default()
                };
                let Ok(plan) = super::super::lower(&c, &opts) else {
                    continue;
                };
                println!("{name} {s}: {} ops", plan.program.ops.len());
                check_boxes(&plan, 300, 0x1234);
            }
        }
    }

    /// Two inputs outside the fixed-point class, 101 codes each.
    pub(crate) const TWO: &str = "\
controller two {
    input light: u8 in 0.0 ..= 1.0 as 0 ..= 100 {
        DARK = gaussian(0.0, 0.25)
        BRIGHT = gaussian(1.0, 0.25)
    }
    input heat: u8 in -1.0 ..= 1.0 as 0 ..= 100 {
        COLD = tri(-1.0, -1.0, 0.5)
        HOT = tri(-0.5, 1.0, 1.0)
    }
    output power: u16 in 0.0 ..= 1.0 as 0 ..= 1000 {
        LOW = tri(0.0, 0.25, 0.5)
        HIGH = tri(0.5, 0.75, 1.0)
    }
    defuzzifier power = centroid(100);
    default power = 0.5;
    tolerance power = 0.1;
    or = max;
    implication = min;
    aggregation power = max;
    if light is DARK and heat is COLD then power is HIGH;
    if light is BRIGHT or heat is HOT then power is LOW;
}
";

    #[test]
    fn box_intervals_hold_for_an_engine_table() {
        let (_, plan) = engine_plan(TWO, Some(4));
        check_boxes(&plan, 400, 0x99);
    }

    #[test]
    fn tri_box_is_exact_at_a_fixed_weight_and_holds_a_grid() {
        let n = [(3, 3), (10, 10), (-4, -4)];
        assert_eq!(tri_box(n, (5, 5), (2, 2), 16), {
            let v = 3 * (16 - 5) + 10 * (5 - 2) - 4 * 2;
            (v, v)
        });
        let (lo, hi) = tri_box(n, (0, 16), (0, 16), 16);
        for h in 0..=16i128 {
            for l in 0..=h {
                let v = 3 * (16 - h) + 10 * (h - l) - 4 * l;
                assert!(lo <= v && v <= hi);
            }
        }
        assert_eq!((lo, hi), (-4 * 16, 10 * 16));
    }

    #[test]
    fn a_proven_bound_holds_the_exhaustive_one() {
        let (m, plan) = engine_plan(TWO, Some(4));
        assert_eq!(plan.bound.method, Method::Exhaustive);
        let opts = LowerOptions {
            max_exhaustive: 0,
            samples: 1000,
            ..Default::default()
        };
        let mut budget = Budget::new(&opts);
        let b =
            super::super::bound::measure_within(&m, &plan, &[], &opts, &mut budget, 1 << 12, true)
                .unwrap();
        let Method::Proven {
            boxes,
            seen,
            complete,
        } = &b.method
        else {
            panic!("not proven: {b:?}");
        };
        println!("{b:?}");
        assert!(*complete && *boxes > 0);
        for ((p, x), (s, o)) in b
            .errors
            .iter()
            .zip(&plan.bound.errors)
            .zip(seen.iter().zip(&plan.outputs))
        {
            // Sound: at least the true maximum, which is at least any point's.
            assert!(p.max >= x.max && x.max >= *s, "{p:?} {x:?} {s}");
            // And tight: within its target of the largest error seen.
            assert!(
                p.max <= s.max(TOLERANCE_FRACTION * o.tolerance) + 1e-12,
                "{p:?} {x:?} {s}"
            );
        }
    }

    /// The fixed-point class is proven too beyond the exhaustive limit
    /// (its interpreter's own interval evaluation, `Controller::eval_box`):
    /// on the paper's controller the proof (within the class's share of
    /// the default work) holds the exhaustive bound and is within the
    /// tolerance. On avoid.fz (9·10⁶ points, each
    /// output's tolerance its rounding) the work stops it above the
    /// tolerance, and the bound stays sampled.
    #[test]
    fn a_proven_bound_of_the_class_holds_the_exhaustive_one() {
        let examples = super::super::tests::examples();
        for name in ["p3dx.fz", "avoid.fz"] {
            let c = &examples.iter().find(|e| e.0 == name).expect("an example").1;
            let m = Model::classic(c).expect("a model");
            let plan = super::super::lower(c, &LowerOptions::default()).expect("lowers");
            assert_eq!(plan.bound.method, Method::Exhaustive, "{name}");
            let opts = LowerOptions {
                max_exhaustive: 0,
                samples: 1000,
                ..Default::default()
            };
            let mut budget = Budget::new(&opts);
            let b = super::super::bound::measure_within(
                &m,
                &plan,
                &[],
                &opts,
                &mut budget,
                1 << 12,
                true,
            )
            .unwrap();
            println!("{name}: {:?} vs exhaustive {:?}", b, plan.bound.errors);
            if name == "avoid.fz" {
                assert!(matches!(b.method, Method::Sampled { .. }), "{b:?}");
                continue;
            }
            let Method::Proven {
                boxes,
                seen,
                complete,
            } = &b.method
            else {
                panic!("{name}: not proven: {b:?}");
            };
            assert!(*boxes > 1000, "{b:?}");
            for ((p, x), (s, o)) in b
                .errors
                .iter()
                .zip(&plan.bound.errors)
                .zip(seen.iter().zip(&plan.outputs))
            {
                assert!(p.max >= x.max && x.max >= *s, "{name}: {p:?} {x:?} {s}");
                // Within the tolerance; within the target if not stopped.
                assert!(p.max <= o.tolerance, "{name}: {p:?} {o:?}");
                if *complete {
                    assert!(
                        p.max <= s.max(TOLERANCE_FRACTION * o.tolerance) + 1e-9,
                        "{name}: {p:?} {x:?} {s}"
                    );
                }
            }
        }
    }

    /// The rounding term in boxes (beyond 2^24 codes) holds the term of
    /// every cell (computed cell by cell on a small domain), is within its
    /// target of it with enough work, and stays proven (wider) with little.
    #[test]
    fn rounding_in_boxes_holds_every_cell() {
        let checked = fuzzy_dsl::Format::Fz.read(TWO);
        let e = checked.engine.expect("reads");
        let m = Model::engine(&e, &[]).expect("a model");
        let Some(super::super::bound::Rounding::Proven { max: exact, .. }) =
            m.rounding(1 << 24, u64::MAX)
        else {
            panic!("the cells are enclosed");
        };
        for (limit, tight) in [(1u64 << 20, true), (300, false)] {
            let super::super::bound::Rounding::Proven { max, boxes, .. } =
                m.rounding_in_boxes(&e, limit)
            else {
                panic!("proven");
            };
            println!("{limit}: {max:?} in {boxes} boxes; cell by cell {exact:?}");
            assert!(boxes <= limit + 8192, "{boxes}");
            for ((b, x), o) in max.iter().zip(&exact).zip(&m.outputs) {
                assert!(b >= x, "{b} < {x}");
                if tight {
                    assert!(*b <= x.max(o.tolerance / 16.0) + 1e-12, "{b} vs {x}");
                }
            }
        }
    }

    /// With 2^32 codes the rounding term is proven within the work limit.
    #[test]
    fn rounding_beyond_2_24_codes_is_proven() {
        let wide = TWO
            .replace("as 0 ..= 100 {", "as 0 ..= 65535 {")
            .replace("u8 in", "u16 in");
        let checked = fuzzy_dsl::Format::Fz.read(&wide);
        let e = checked
            .engine
            .unwrap_or_else(|| panic!("{wide}\n{:?}", checked.diagnostics));
        let m = Model::engine(&e, &[]).expect("a model");
        assert_eq!(m.domain(), vec![(0, 65535), (0, 65535)]);
        let Some(super::super::bound::Rounding::Proven { max, boxes, .. }) =
            m.rounding(1 << 24, 40_000 * 9 * m.steps)
        else {
            panic!("proven");
        };
        println!("{max:?} in {boxes} boxes");
        // At least the term of a cell where the reference is steepest, and
        // at most what the tolerance allows.
        let r = m.cell_terms(&[vec![32768, 20000], vec![100, 50000], vec![65535, 0]]);
        for ((b, x), o) in max.iter().zip(&r).zip(&m.outputs) {
            assert!(b.is_finite() && b >= x && *b < o.tolerance, "{b} {x}");
        }
    }

    #[test]
    fn a_proven_plan_says_upper_bound_in_its_code() {
        let checked = fuzzy_dsl::Format::Fz.read(TWO);
        let m = Model::engine(&checked.engine.expect("reads"), &[]).expect("a model");
        let plan = super::super::lower_model(
            &m,
            &LowerOptions {
                density: Some(4),
                max_exhaustive: 0,
                samples: 1000,
                rounding: false,
                ..Default::default()
            },
        )
        .expect("lowers");
        assert!(
            matches!(plan.bound.method, Method::Proven { .. }),
            "{:?}",
            plan.bound
        );
        let code = crate::rust_fixed::emit(&plan, &Default::default()).expect("emits");
        assert!(
            code.contains("an upper bound for every integer input"),
            "{code}"
        );
        assert!(code.contains("the largest seen"), "{code}");
        assert!(!code.contains("sampled"), "{code}");
    }

    /// The proof on fuzzylite's two-input example with 2^16 codes per
    /// input (2^32 points): `cargo test -p fuzzy-targets --lib --release
    /// -- --ignored --nocapture proof_of_tipper`; `PROVE_WORK` sets the
    /// work limit. It prints the README's figures and asserts that each
    /// proven bound is at least the sampled one. Ignored because its debug
    /// build takes minutes of the CI's budget for a measurement: the proof
    /// itself is held by `a_proven_bound_of_the_class_holds_the_exhaustive_one`
    /// and the other tests here (this one takes 30 s in a release build).
    #[test]
    #[ignore = "minutes of work at the default limit: a measurement for the README, run by hand"]
    fn proof_of_tipper_at_u16_codes() {
        let path = "/usr/share/doc/fuzzylite/examples/hybrid/tipper.fll";
        let src = std::fs::read_to_string(path).expect("fuzzylite's examples are installed");
        let mut e = fuzzy_dsl::Format::Fll
            .read(&src)
            .engine
            .expect("tipper reads");
        for i in &mut e.inputs {
            i.carrier = Some(fuzzy_dsl::ir::Carrier::U16);
            i.codes = Some((0, 65535));
        }
        let m = Model::engine(&e, &[Some(0.0), Some(0.0)]).expect("a model");
        let work: u64 = std::env::var("PROVE_WORK")
            .ok()
            .and_then(|w| w.parse().ok())
            .unwrap_or(super::super::DEFAULT_MAX_WORK);
        println!("| density | table bytes | sampled max (s) | proven max (s), boxes, complete |");
        for d in [4, 8, 16] {
            let unmeasured = LowerOptions {
                density: Some(d),
                measure: false,
                max_exhaustive: 0,
                samples: 0,
                ..Default::default()
            };
            let plan = super::super::table::lower(&m, &unmeasured).expect("lowers");
            let extra = super::super::table::extra(plan.grid.as_ref().unwrap());
            let opts = LowerOptions {
                max_work: work,
                ..Default::default()
            };
            let t = std::time::Instant::now();
            let mut budget = Budget::new(&LowerOptions::default());
            let s = super::super::bound::measure_within(
                &m,
                &plan,
                &extra,
                &LowerOptions::default(),
                &mut budget,
                super::super::bound::SPECIAL,
                false,
            )
            .unwrap();
            let ts = t.elapsed().as_secs_f64();
            let t = std::time::Instant::now();
            let mut budget = Budget::new(&opts);
            let p = prove(&m, &plan, &s, &opts, &mut budget).expect("proven");
            let tp = t.elapsed().as_secs_f64();
            let f = |b: &Bound| {
                b.errors
                    .iter()
                    .map(|e| format!("{:.4}", e.max))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let (boxes, complete) = match p.method {
                Method::Proven {
                    boxes, complete, ..
                } => (boxes, complete),
                _ => (0, false),
            };
            println!(
                "| {d} | {} | {} ({ts:.1} s) | {} ({tp:.1} s), {boxes}, {complete} |",
                plan.table_bytes(),
                f(&s),
                f(&p)
            );
            for (pe, se) in p.errors.iter().zip(&s.errors) {
                assert!(pe.max >= se.max - 1e-9, "density {d}: {p:?} below {s:?}");
            }
        }
    }
}

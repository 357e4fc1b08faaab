//! The inline strategy for an engine outside the fixed-point class: a
//! Takagi–Sugeno or Tsukamoto engine of any number of inputs, in integer
//! codes ([`Model::engine`]), computed term by term and rule by rule as the
//! engine does, with no branch.
//!
//! - Degrees are integers on the scale [`ONE`] (1.0 = 2¹⁵). A piecewise
//!   linear term (Triangle, Trapezoid, Rectangle, Ramp, Binary) is computed
//!   in closed form over the input's code (clamp, subtract, multiply-shift,
//!   as the classic inline strategy); any other term (Gaussian, Bell,
//!   Sigmoid, Discrete, …) is read from a table of its degrees at codes
//!   `2^k` apart, linearly interpolated between neighbours (index
//!   `t >> k`, fraction `t & (2^k − 1)` of the offset `t` from the lowest
//!   code), with `k` the largest whose interpolation error over every code
//!   stays within a target. The height multiplies.
//! - `and`/`or` by the block's conjunction and disjunction (every T-norm
//!   and S-norm of fuzzylite; those with a quotient take one rounded
//!   division each), hedges (`not`, `very`, `extremely`, `any` in closed
//!   form; `somewhat`, `seldom` by a table over the degree), the rule's
//!   weight; a rule fires where its degree is above 0 (fuzzylite: above
//!   10⁻⁶, a difference the measured bound covers).
//! - Each output: Σ w·z / Σ w (WeightedAverage, one rounded division) or
//!   Σ w·z (WeightedSum), the default where Σ w = 0 (no rule fired), in the
//!   output's codes with `F` fraction bits: a Constant `z` is a number, a
//!   Linear `z` folds the input and output encodings into integer
//!   coefficients, a Tsukamoto `z` (the inverse of a monotonic term at the
//!   degree) is a table over the degree, interpolated as above.
//!
//! Mamdani outputs (integral defuzzifiers), Function terms, propositions on
//! outputs, disabled outputs are refused ([`Unsupported::EngineInline`]).

use std::collections::HashMap;

use fuzzy_dsl::engine::{
    Antecedent, Defuzzifier, Engine, Hedge, RuleBlock, SNorm, TNorm, TermKind, Values, VarRef,
    WeightedKind,
};

use super::inline::Deg;
use super::model::Model;
use super::ops::{Builder, Op, Program, Table, Ty, V};
use super::{Budget, LowerError, LowerOptions, Plan, Strategy, Unsupported, bound};

/// Bits of the degree scale.
pub const ONE_BITS: u32 = 15;
/// The degree scale: a degree of 1.0 is `ONE`.
pub const ONE: i64 = 1 << ONE_BITS;

/// The largest spacing exponent `k` of a table (entries `2^k` codes apart).
const MAX_K: u32 = 12;
/// The largest `k` of a table whose ends have tables of their own (of
/// `2^k` entries each).
const MAX_END_K: u32 = 6;

/// The fineness levels tried in turn until the measured error meets the
/// tolerance: the largest interpolation error allowed in a membership
/// table, in degree units (`ONE` = 1), and in an output's table, in
/// fractions of its tolerance.
pub const FINENESS: [(f64, f64); 3] = [(32.0, 0.125), (4.0, 0.03), (0.5, 0.0)];

/// A refusal of the inline strategy, naming what it does not take.
fn refuse(what: impl Into<String>) -> LowerError {
    LowerError::Unsupported(Unsupported::EngineInline {
        feature: what.into(),
    })
}

/// Whether the inline strategy of this module takes `e`: `Ok`, or the
/// first thing it does not take. It checks the engine's structure only
/// (no program is built).
pub fn supports(e: &Engine) -> Result<(), LowerError> {
    if e.inputs.is_empty() || e.inputs.len() > fuzzy_dsl::limits::MAX_INPUTS {
        return Err(refuse(format!(
            "an engine of {} inputs (it takes 1 to {})",
            e.inputs.len(),
            fuzzy_dsl::limits::MAX_INPUTS
        )));
    }
    for (k, o) in e.outputs.iter().enumerate() {
        output_kind(e, k)?;
        for t in &o.terms {
            if matches!(t.kind, TermKind::Function(_)) {
                return Err(refuse(format!(
                    "the Function term `{}` of output `{}`",
                    t.name, o.name
                )));
            }
        }
    }
    for i in &e.inputs {
        for t in &i.terms {
            if matches!(t.kind, TermKind::Function(_) | TermKind::Linear { .. }) {
                return Err(refuse(format!(
                    "the {} term `{}` of input `{}`",
                    t.kind.name(),
                    t.name,
                    i.name
                )));
            }
        }
    }
    for b in e.blocks.iter().filter(|b| b.enabled) {
        for r in &b.rules {
            check_antecedent(e, b, &r.antecedent)?;
        }
    }
    Ok(())
}

fn check_antecedent(e: &Engine, b: &RuleBlock, a: &Antecedent) -> Result<(), LowerError> {
    match a {
        Antecedent::And(l, r) => {
            if b.conjunction.is_none() {
                return Err(refuse("`and` in a rule block without a conjunction"));
            }
            check_antecedent(e, b, l)?;
            check_antecedent(e, b, r)
        }
        Antecedent::Or(l, r) => {
            if b.disjunction.is_none() {
                return Err(refuse("`or` in a rule block without a disjunction"));
            }
            check_antecedent(e, b, l)?;
            check_antecedent(e, b, r)
        }
        Antecedent::Is(p) => match p.variable {
            VarRef::Output(o) => Err(refuse(format!(
                "a proposition on output `{}` (a chained engine)",
                e.outputs.get(o).map_or("?", |o| o.name.as_str())
            ))),
            VarRef::Input(_) => Ok(()),
        },
    }
}

/// How an output's activated terms are read: Takagi–Sugeno or Tsukamoto,
/// and whether the weights are averaged.
fn output_kind(e: &Engine, k: usize) -> Result<(WeightedKind, bool), LowerError> {
    let o = &e.outputs[k];
    if !o.enabled {
        return Err(refuse(format!(
            "the disabled output `{}` (it keeps a value from before)",
            o.name
        )));
    }
    let (kind, average) = match o.defuzzifier {
        Some(Defuzzifier::WeightedAverage { kind }) => (kind, true),
        Some(Defuzzifier::WeightedSum { kind }) => (kind, false),
        Some(d) => {
            return Err(refuse(format!(
                "the {} defuzzifier of output `{}` (a Mamdani output: its fuzzy set is \
                 aggregated and integrated)",
                d.name(),
                o.name
            )));
        }
        None => {
            return Err(refuse(format!(
                "output `{}` without a defuzzifier (its value is NaN)",
                o.name
            )));
        }
    };
    let kind = match kind {
        WeightedKind::Automatic => {
            // fuzzylite decides by the first activated term: the same for
            // every input only if the terms named are all of one kind.
            let named: Vec<bool> = e
                .blocks
                .iter()
                .flat_map(|b| &b.rules)
                .flat_map(|r| &r.consequent)
                .filter(|c| c.output == k)
                .filter_map(|c| o.terms.get(c.term))
                .map(|t| t.kind.is_value())
                .collect();
            if named.iter().all(|&v| v) {
                WeightedKind::TakagiSugeno
            } else if named.iter().all(|&v| !v) {
                WeightedKind::Tsukamoto
            } else {
                return Err(refuse(format!(
                    "output `{}` mixing value terms (Constant, Linear) and shapes under an \
                     Automatic weighted defuzzifier (which of them fuzzylite takes depends on \
                     the first rule that fires)",
                    o.name
                )));
            }
        }
        k => k,
    };
    Ok((kind, average))
}

/// A table with its spacing: entries `2^k` apart; with `ends`, the
/// first and the last `2^k` offsets read from tables of their own, one
/// entry per offset (where the function is steepest: a Tsukamoto inverse
/// near a degree of 0 or 1).
#[derive(Debug, Clone, Copy)]
struct Curve {
    table: usize,
    k: u32,
    span: i64,
    ends: Option<(usize, usize)>,
}

/// Interpolation of `f` (exact values at the offsets `0..=span`, and
/// beyond for the last node) on nodes `2^k` apart: the entries, and the
/// largest error over the offsets, and over those beyond the first and
/// the last `2^k`.
fn fit(f: &dyn Fn(i64) -> f64, exact: &[f64], k: u32) -> (Vec<i64>, f64, f64) {
    let span = exact.len() as i64 - 1;
    let n = (span >> k) + 2;
    let entry = |j: i64| {
        let v = if j <= span { exact[j as usize] } else { f(j) };
        v.round().clamp(i32::MIN as f64, i32::MAX as f64) as i64
    };
    let e: Vec<i64> = (0..n).map(|i| entry(i << k)).collect();
    let mut worst = 0.0f64;
    let mut inner = 0.0f64;
    let mask = (1i64 << k) - 1;
    for (j, &x) in exact.iter().enumerate() {
        let j = j as i64;
        let i = (j >> k) as usize;
        let fr = j & mask;
        let v = if k == 0 {
            e[i]
        } else {
            (e[i] * (1 << k) + (e[i + 1] - e[i]) * fr + (1 << (k - 1))) >> k
        };
        let err = (v as f64 - x).abs();
        worst = worst.max(err);
        if j >= 1 << k && j <= span - (1 << k) {
            inner = inner.max(err);
        }
    }
    (e, worst, inner)
}

/// The narrowest entry type holding `data`.
fn entry_ty(data: &[i64]) -> Ty {
    let lo = data.iter().copied().min().unwrap_or(0);
    let hi = data.iter().copied().max().unwrap_or(0);
    [Ty::U8, Ty::I8, Ty::U16, Ty::I16, Ty::U32, Ty::I32, Ty::I64]
        .into_iter()
        .find(|t| t.range().0 <= lo && hi <= t.range().1)
        .unwrap_or(Ty::I64)
}

/// An identifier part: `heart rate` → `HEART_RATE`.
fn ident(s: &str) -> String {
    let mut out: String = s
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_uppercase()
            } else {
                '_'
            }
        })
        .take(24)
        .collect();
    if out.is_empty() {
        out.push('X');
    }
    out
}

/// One activated term of an output: its weight and what its `z` is.
struct Act {
    w: V,
    term: usize,
}

struct Lowering<'a> {
    m: &'a Model,
    e: &'a Engine,
    b: Builder,
    xs: Vec<V>,
    /// The largest interpolation error of a membership table, in degree units.
    deg_target: f64,
    /// The largest interpolation error of an output's table, in fractions of
    /// its tolerance.
    z_target: f64,
    degrees: HashMap<(usize, usize), V>,
    hedge_tables: HashMap<Hedge, Curve>,
    closed: usize,
    tabled: usize,
}

impl Lowering<'_> {
    /// A table of `f` over the offsets `0..=span` (`f` in the entries'
    /// units), its spacing the largest within `target` and `max_len`
    /// entries (else the closest to it within `max_len`); with `ends`, the
    /// error is judged beyond the first and last `2^k` offsets, which get
    /// tables of their own where the whole would exceed `target`.
    #[allow(clippy::too_many_arguments)]
    fn curve(
        &mut self,
        f: &dyn Fn(i64) -> f64,
        span: i64,
        target: f64,
        max_len: usize,
        ends: bool,
        name: String,
        doc: String,
    ) -> Curve {
        let exact: Vec<f64> = (0..=span).map(f).collect();
        let mut best: Option<(u32, Vec<i64>, f64, f64)> = None;
        let mut chosen = None;
        for k in (0..=MAX_K).rev() {
            // With ends, at most 2^MAX_END_K entries in each end table.
            if (span >> k) + 2 > max_len as i64 || (ends && (4 << k > span || k > MAX_END_K)) {
                continue;
            }
            let (e, all, inner) = fit(f, &exact, k);
            let err = if ends { inner } else { all };
            if err <= target {
                chosen = Some((k, e, all, err));
                break;
            }
            if best.as_ref().is_none_or(|b| err < b.3) {
                best = Some((k, e, all, err));
            }
        }
        let (k, data, all, _) = chosen.or(best).unwrap_or_else(|| {
            let (e, all, inner) = fit(f, &exact, MAX_K);
            (MAX_K, e, all, inner)
        });
        let ty = entry_ty(&data);
        let table = self.b.table(Table {
            name: name.clone(),
            ty,
            data,
            doc: doc.clone(),
        });
        let ends = (ends && k > 0 && all > target).then(|| {
            let w = 1i64 << k;
            let piece = |from: i64| -> Vec<i64> {
                (from..from + w)
                    .map(|j| f(j).round().clamp(i32::MIN as f64, i32::MAX as f64) as i64)
                    .collect()
            };
            let (lo, hi) = (piece(0), piece(span - w + 1));
            let (tlo, thi) = (entry_ty(&lo), entry_ty(&hi));
            let a = self.b.table(Table {
                name: format!("{name}_LO"),
                ty: tlo,
                data: lo,
                doc: format!("{doc}: at each of the first {w} offsets"),
            });
            let b = self.b.table(Table {
                name: format!("{name}_HI"),
                ty: thi,
                data: hi,
                doc: format!("{doc}: at each of the last {w} offsets"),
            });
            (a, b)
        });
        Curve {
            table,
            k,
            span,
            ends,
        }
    }

    /// The curve's value at the offset `t` (proven in its span).
    fn read(&mut self, c: Curve, t: V) -> V {
        if c.k == 0 {
            return self.b.load(c.table, t);
        }
        let idx = self.b.shr(t, c.k);
        let e0 = self.b.load(c.table, idx);
        let i1 = self.b.addc(idx, 1);
        let e1 = self.b.load(c.table, i1);
        let fr = self.b.andc(t, (1 << c.k) - 1);
        let r = self.b.tri([e0, e1, e1], fr, fr, 1 << c.k);
        let r = self.b.addc(r, 1 << (c.k - 1));
        let mut v = self.b.shr(r, c.k);
        if let Some((lo, hi)) = c.ends {
            let w = 1i64 << c.k;
            let last = self.b.c(w - 1);
            let first = self.b.min(t, last);
            let below = self.b.ge(last, t);
            let vlo = self.b.load(lo, first);
            v = self.b.select(below, vlo, v);
            let from = self.b.c(c.span - w + 1);
            let off = self.b.sub(t, from);
            let zero = self.b.c(0);
            let off = self.b.max(off, zero);
            let above = self.b.ge(t, from);
            let vhi = self.b.load(hi, off);
            v = self.b.select(above, vhi, v);
        }
        v
    }

    /// `round(a · b / ONE)`.
    fn prod(&mut self, a: V, b: V) -> V {
        let m = self.b.mul(a, b);
        let m = self.b.addc(m, ONE / 2);
        self.b.shr(m, ONE_BITS)
    }

    /// `round(a · c / ONE)` for a constant `c`.
    fn prodc(&mut self, a: V, c: i64) -> V {
        if c == ONE {
            return a;
        }
        let c = self.b.c(c);
        self.prod(a, c)
    }

    /// `n / d` rounded to nearest, `n` taken as at least 0 and `d` as at
    /// least 1 (the emitters divide non-negative numbers only; every
    /// quotient here is of non-negative ones, which the intervals may not
    /// show).
    fn rdiv(&mut self, n: V, d: V) -> V {
        let one = self.b.c(1);
        let d = self.b.max(d, one);
        let zero = self.b.c(0);
        let n = self.b.max(n, zero);
        let n2 = self.b.add(n, n);
        let n2 = self.b.add(n2, d);
        let d2 = self.b.add(d, d);
        self.b.div(n2, d2)
    }

    /// `round(n · ONE / d)`, `d` at least 1, within `0..=ONE`: the
    /// quotient norms of degrees in `0..=1` lie there.
    fn ratio(&mut self, n: V, d: V) -> V {
        let n = self.b.mulc(n, ONE);
        let q = self.rdiv(n, d);
        self.b.clamp(q, 0, ONE)
    }

    fn tnorm(&mut self, t: TNorm, a: V, c: V) -> V {
        let b = &mut self.b;
        match t {
            TNorm::Minimum => b.min(a, c),
            TNorm::AlgebraicProduct => self.prod(a, c),
            TNorm::BoundedDifference => {
                let s = b.add(a, c);
                let s = b.addc(s, -ONE);
                let z = b.c(0);
                b.max(s, z)
            }
            TNorm::DrasticProduct => {
                let hi = b.max(a, c);
                let lo = b.min(a, c);
                let one = b.c(ONE);
                let top = b.ge(hi, one);
                let z = b.c(0);
                b.select(top, lo, z)
            }
            TNorm::NilpotentMinimum => {
                let s = b.add(a, c);
                let lo = b.min(a, c);
                let over = b.c(ONE + 1);
                let on = b.ge(s, over);
                let z = b.c(0);
                b.select(on, lo, z)
            }
            TNorm::EinsteinProduct => {
                // ab / (2 − (a + b − ab))
                let p = self.prod(a, c);
                let s = self.b.add(a, c);
                let s = self.b.sub(s, p);
                let two = self.b.c(2 * ONE);
                let d = self.b.sub(two, s);
                self.ratio(p, d)
            }
            TNorm::HamacherProduct => {
                // ab / (a + b − ab), 0 where a + b = 0 (then ab = 0 too)
                let p = self.prod(a, c);
                let s = self.b.add(a, c);
                let d = self.b.sub(s, p);
                self.ratio(p, d)
            }
        }
    }

    fn snorm(&mut self, s: SNorm, a: V, c: V) -> V {
        let b = &mut self.b;
        match s {
            SNorm::Maximum => b.max(a, c),
            SNorm::AlgebraicSum => {
                let p = self.prod(a, c);
                let s = self.b.add(a, c);
                self.b.sub(s, p)
            }
            SNorm::BoundedSum => {
                let s = b.add(a, c);
                let one = b.c(ONE);
                b.min(s, one)
            }
            SNorm::DrasticSum => {
                let lo = b.min(a, c);
                let hi = b.max(a, c);
                let z = b.c(0);
                let none = b.ge(z, lo);
                let one = b.c(ONE);
                b.select(none, hi, one)
            }
            SNorm::NilpotentMaximum => {
                let s = b.add(a, c);
                let hi = b.max(a, c);
                let under = b.c(ONE - 1);
                let below = b.ge(under, s);
                let one = b.c(ONE);
                b.select(below, hi, one)
            }
            SNorm::NormalizedSum => {
                let s = b.add(a, c);
                let one = b.c(ONE);
                let d = b.max(s, one);
                self.ratio(s, d)
            }
            SNorm::UnboundedSum => b.add(a, c),
            SNorm::EinsteinSum => {
                // (a + b) / (1 + ab)
                let p = self.prod(a, c);
                let s = self.b.add(a, c);
                let d = self.b.addc(p, ONE);
                self.ratio(s, d)
            }
            SNorm::HamacherSum => {
                // (a + b − 2ab) / (1 − ab), 1 where ab = 1
                let p = self.prod(a, c);
                let s = self.b.add(a, c);
                let p2 = self.b.add(p, p);
                let n = self.b.sub(s, p2);
                let one = self.b.c(ONE);
                let d = self.b.sub(one, p);
                let q = self.ratio(n, d);
                let full = self.b.ge(p, one);
                self.b.select(full, one, q)
            }
        }
    }

    /// The hedge of degree `d` (`None`: no term, only `any` gives one).
    fn hedge(&mut self, h: Hedge, d: Option<V>) -> Result<V, LowerError> {
        if h == Hedge::Any {
            return Ok(self.b.c(ONE));
        }
        let Some(d) = d else {
            return Err(refuse("a proposition without a term"));
        };
        let b = &mut self.b;
        Ok(match h {
            Hedge::Any => unreachable!("handled above"),
            Hedge::Not => {
                let one = b.c(ONE);
                b.sub(one, d)
            }
            Hedge::Very => self.prod(d, d),
            Hedge::Extremely => {
                // 2d² up to 0.5, 1 − 2(1 − d)² above
                let sq = b.mul(d, d);
                let sq = b.addc(sq, ONE / 4);
                let lo = b.shr(sq, ONE_BITS - 1);
                let one = b.c(ONE);
                let r = b.sub(one, d);
                let rq = b.mul(r, r);
                let rq = b.addc(rq, ONE / 4);
                let rq = b.shr(rq, ONE_BITS - 1);
                let hi = b.sub(one, rq);
                let half = b.c(ONE / 2);
                let low = b.ge(half, d);
                b.select(low, lo, hi)
            }
            Hedge::Somewhat | Hedge::Seldom => {
                let curve = match self.hedge_tables.get(&h) {
                    Some(c) => *c,
                    None => {
                        let f = move |j: i64| h.apply(j as f64 / ONE as f64) * ONE as f64;
                        let c = self.curve(
                            &f,
                            ONE,
                            self.deg_target,
                            1 << 12,
                            true,
                            format!("HEDGE_{}", ident(h.name())),
                            format!("the hedge `{}` of a degree (2^15 = 1)", h.name()),
                        );
                        self.hedge_tables.insert(h, c);
                        c
                    }
                };
                let t = self.b.clamp(d, 0, ONE);
                self.read(curve, t)
            }
        })
    }

    /// The degree of term `t` of input `i`, height included.
    fn degree(&mut self, i: usize, t: usize) -> Result<V, LowerError> {
        if let Some(&v) = self.degrees.get(&(i, t)) {
            return Ok(v);
        }
        let input = &self.e.inputs[i];
        let mi = &self.m.inputs[i];
        let term = &input.terms[t];
        self.b.during(format!(
            "the degree of term `{}` of input `{}` ({} over codes {}..={})",
            term.name,
            input.name,
            term.kind.name(),
            mi.lo,
            mi.hi
        ));
        let enc = mi.encoding;
        let code = |v: f64| enc.encode(v);
        let x = self.xs[i];
        let dom = (mi.lo, mi.hi);
        let increasing = enc.scale > 0.0;
        let fin = |v: &[f64]| v.iter().all(|x| x.is_finite());
        let closed: Option<Option<V>> = match term.kind {
            TermKind::Function(_) | TermKind::Linear { .. } => {
                return Err(refuse(format!(
                    "the {} term `{}` of input `{}`",
                    term.kind.name(),
                    term.name,
                    input.name
                )));
            }
            TermKind::Constant { value } => {
                let v = (value * ONE as f64)
                    .round()
                    .clamp(-(1i64 << 40) as f64, (1i64 << 40) as f64)
                    as i64;
                let v = self.b.c(v);
                self.degrees.insert((i, t), v);
                return Ok(v);
            }
            _ if !increasing => None,
            TermKind::Triangle { a, b, c } if fin(&[b]) && !a.is_nan() && !c.is_nan() => {
                let mut dg = Deg {
                    b: &mut self.b,
                    x,
                    dom,
                    one: ONE,
                    exact: false,
                };
                let r = (a != f64::NEG_INFINITY).then(|| dg.rise(code(a), code(b)));
                let f = (c != f64::INFINITY).then(|| dg.fall(code(b), code(c)));
                Some(min_of(&mut self.b, r, f))
            }
            TermKind::Trapezoid { a, b, c, d } if fin(&[b, c]) && !a.is_nan() && !d.is_nan() => {
                let mut dg = Deg {
                    b: &mut self.b,
                    x,
                    dom,
                    one: ONE,
                    exact: false,
                };
                let r = (a != f64::NEG_INFINITY).then(|| dg.rise(code(a), code(b)));
                let f = (d != f64::INFINITY).then(|| dg.fall(code(c), code(d)));
                Some(min_of(&mut self.b, r, f))
            }
            TermKind::Rectangle { start, end } if !start.is_nan() && !end.is_nan() => {
                let mut dg = Deg {
                    b: &mut self.b,
                    x,
                    dom,
                    one: ONE,
                    exact: false,
                };
                let r = start.is_finite().then(|| dg.step_up(code(start)));
                let f = end.is_finite().then(|| dg.step_down(code(end)));
                if start == f64::INFINITY || end == f64::NEG_INFINITY {
                    Some(Some(self.b.c(0)))
                } else {
                    Some(min_of(&mut self.b, r, f))
                }
            }
            TermKind::Ramp { start, end } if fin(&[start, end]) => {
                let mut dg = Deg {
                    b: &mut self.b,
                    x,
                    dom,
                    one: ONE,
                    exact: false,
                };
                Some(Some(if (start - end).abs() < 1e-6 {
                    dg.b.c(0)
                } else if start < end {
                    dg.rise(code(start), code(end))
                } else {
                    dg.fall(code(end), code(start))
                }))
            }
            TermKind::Binary { start, direction } if fin(&[start]) && !direction.is_nan() => {
                let mut dg = Deg {
                    b: &mut self.b,
                    x,
                    dom,
                    one: ONE,
                    exact: false,
                };
                Some(Some(if direction > start {
                    dg.step_up(code(start))
                } else if direction < start {
                    dg.step_down(code(start))
                } else {
                    dg.b.c(0)
                }))
            }
            _ => None,
        };
        let v = match closed {
            Some(d) => {
                self.closed += 1;
                let d = d.unwrap_or_else(|| self.b.c(ONE));
                let h = term.height;
                if h == 1.0 {
                    d
                } else {
                    let hc = (h * ONE as f64)
                        .round()
                        .clamp(-(ONE * 64) as f64, (ONE * 64) as f64);
                    self.prodc(d, hc as i64)
                }
            }
            None => {
                self.tabled += 1;
                let lo = mi.lo;
                let f = |j: i64| {
                    let v = term.membership(enc.decode((lo + j) as f64)) * ONE as f64;
                    if v.is_nan() {
                        0.0
                    } else {
                        v.clamp(-(ONE * 64) as f64, (ONE * 64) as f64)
                    }
                };
                let c = self.curve(
                    &f,
                    mi.hi - mi.lo,
                    self.deg_target,
                    4097,
                    false,
                    format!("MU{i}_{t}_{}_{}", ident(&input.name), ident(&term.name)),
                    format!(
                        "the degree (2^15 = 1) of term `{}` of input `{}`, at every 2^k-th code",
                        term.name, input.name
                    ),
                );
                let base = self.b.c(lo);
                let off = self.b.sub(x, base);
                self.read(c, off)
            }
        };
        self.degrees.insert((i, t), v);
        Ok(v)
    }

    fn antecedent(&mut self, a: &Antecedent, blk: &RuleBlock) -> Result<V, LowerError> {
        Ok(match a {
            Antecedent::And(l, r) => {
                let t = blk
                    .conjunction
                    .ok_or_else(|| refuse("`and` in a rule block without a conjunction"))?;
                let l = self.antecedent(l, blk)?;
                let r = self.antecedent(r, blk)?;
                self.tnorm(t, l, r)
            }
            Antecedent::Or(l, r) => {
                let s = blk
                    .disjunction
                    .ok_or_else(|| refuse("`or` in a rule block without a disjunction"))?;
                let l = self.antecedent(l, blk)?;
                let r = self.antecedent(r, blk)?;
                self.snorm(s, l, r)
            }
            Antecedent::Is(p) => {
                let VarRef::Input(i) = p.variable else {
                    return Err(refuse("a proposition on an output (a chained engine)"));
                };
                let Some(input) = self.e.inputs.get(i) else {
                    return Err(refuse("a proposition on a missing input"));
                };
                if !input.enabled {
                    return Ok(self.b.c(0));
                }
                let any = p.hedges.last() == Some(&Hedge::Any);
                let mut d = match p.term {
                    Some(t) if !any && t < input.terms.len() => Some(self.degree(i, t)?),
                    _ => None,
                };
                for &h in p.hedges.iter().rev() {
                    d = Some(self.hedge(h, d)?);
                }
                d.ok_or_else(|| refuse("a proposition without a term"))?
            }
        })
    }
}

/// `min(a, b)`, a missing side being 1.
fn min_of(b: &mut Builder, r: Option<V>, f: Option<V>) -> Option<V> {
    match (r, f) {
        (Some(r), Some(f)) => Some(b.min(r, f)),
        (r, f) => r.or(f),
    }
}

/// Lowers `m` (an engine's model, [`Model::engine`]) inline at fineness
/// level `level` ([`FINENESS`]), with `z_bits` fraction bits of the
/// output codes; returns the program and a line on what it chose.
pub(super) fn build(m: &Model, level: usize, z_bits: u32) -> Result<(Program, String), LowerError> {
    let Some(e) = m.source_engine() else {
        return Err(refuse("a model that is not an engine's"));
    };
    supports(e)?;
    let (deg_target, z_target) = FINENESS[level.min(FINENESS.len() - 1)];
    let mut lw = Lowering {
        m,
        e,
        b: Builder::new(),
        xs: vec![],
        deg_target,
        z_target,
        degrees: HashMap::new(),
        hedge_tables: HashMap::new(),
        closed: 0,
        tabled: 0,
    };
    for (k, i) in m.inputs.iter().enumerate() {
        lw.b.during(format!(
            "input `{}` (clamped to codes {}..={})",
            i.name, i.lo, i.hi
        ));
        let x = lw.b.input(k, i.carrier.into());
        let x = lw.b.clamp(x, i.lo, i.hi);
        lw.xs.push(x);
    }
    // Each output's activated terms, in the order fuzzylite activates them.
    let mut acts: Vec<Vec<Act>> = (0..e.outputs.len()).map(|_| vec![]).collect();
    let mut rule_no = 0;
    for blk in e.blocks.iter() {
        if !blk.enabled {
            continue;
        }
        for r in &blk.rules {
            rule_no += 1;
            let a = lw.antecedent(&r.antecedent, blk)?;
            lw.b.during(format!("the activation of rule {rule_no}"));
            let a = if r.weight == 1.0 {
                a
            } else {
                let w = (r.weight * ONE as f64)
                    .round()
                    .clamp(-(ONE * 64) as f64, (ONE * 64) as f64);
                lw.prodc(a, w as i64)
            };
            // A rule fires where its degree is above 0.
            let zero = lw.b.c(0);
            let fired_degree = lw.b.max(a, zero);
            let mut d = fired_degree;
            let mut gate = false;
            for c in &r.consequent {
                if c.output >= e.outputs.len() {
                    continue;
                }
                for &h in c.hedges.iter().rev() {
                    gate |= matches!(h, Hedge::Not | Hedge::Any);
                    d = lw.hedge(h, Some(d))?;
                }
                // A hedge that lifts 0 must not lift a rule that did not fire.
                let w = if gate {
                    let one = lw.b.c(1);
                    let fired = lw.b.ge(fired_degree, one);
                    lw.b.select(fired, d, zero)
                } else {
                    d
                };
                // Weights are not negative (a hedge of a degree in 0..=1
                // stays there; the intervals may not show it).
                let w = lw.b.max(w, zero);
                acts[c.output].push(Act { w, term: c.term });
            }
        }
    }
    let mut outs = Vec::with_capacity(m.outputs.len());
    let mut notes = vec![];
    let n_in = m.inputs.len();
    for (o, (out, mo)) in e.outputs.iter().zip(&m.outputs).enumerate() {
        let (kind, average) = output_kind(e, o)?;
        lw.b.during(format!(
            "the weighted {} of output `{}` ({} activated terms)",
            if average { "average" } else { "sum" },
            out.name,
            acts[o].len()
        ));
        let carrier: Ty = mo.carrier.into();
        let (cmin, cmax) = (mo.carrier.min(), mo.carrier.max());
        let enc = mo.encoding;
        let def = enc
            .encode(mo.default)
            .round()
            .clamp(cmin as f64, cmax as f64) as i64;
        if acts[o].is_empty() {
            let v = lw.b.c(def);
            outs.push((v, carrier));
            notes.push(format!("{}: no rule, its default", out.name));
            continue;
        }
        // Fraction bits: as many as asked where a Linear term needs them,
        // none for values read from tables (the entries stay narrow), 8
        // for constants.
        let linear = acts[o].iter().any(|a| {
            matches!(
                out.terms.get(a.term).map(|t| &t.kind),
                Some(TermKind::Linear { .. })
            )
        });
        let curves = acts[o]
            .iter()
            .any(|a| out.terms.get(a.term).is_some_and(|t| !t.kind.is_value()));
        let z_bits = if linear {
            z_bits
        } else if curves {
            0
        } else {
            z_bits.min(8)
        };
        let scale_f = (1u64 << z_bits) as f64;
        let mut tables: HashMap<usize, Curve> = HashMap::new();
        let mut zs = Vec::with_capacity(acts[o].len());
        for act in &acts[o] {
            let Some(term) = out.terms.get(act.term) else {
                return Err(refuse(format!(
                    "a conclusion on a missing term of `{}`",
                    out.name
                )));
            };
            let z = match &term.kind {
                TermKind::Function(_) => {
                    return Err(refuse(format!(
                        "the Function term `{}` of output `{}`",
                        term.name, out.name
                    )));
                }
                TermKind::Constant { value } => {
                    let z = (enc.encode(*value) * scale_f).round();
                    if !z.is_finite() || z.abs() > (1u64 << 60) as f64 {
                        return Err(refuse(format!(
                            "the Constant term `{}` of output `{}`: {} is beyond its codes",
                            term.name, out.name, value
                        )));
                    }
                    lw.b.c(z as i64)
                }
                TermKind::Linear { coefficients } => {
                    // z = Σ cᵢ·(offᵢ + scaleᵢ·codeᵢ) (+ c_n), in output codes.
                    let mut k0 = -enc.offset;
                    if coefficients.len() > n_in {
                        k0 += coefficients.last().copied().unwrap_or(0.0);
                    }
                    let mut z = None;
                    for (i, (&c, mi)) in coefficients.iter().zip(&m.inputs).enumerate() {
                        k0 += c * mi.encoding.offset;
                        let k = (c * mi.encoding.scale / enc.scale * scale_f).round();
                        if !k.is_finite() || k.abs() > (1u64 << 50) as f64 {
                            return Err(refuse(format!(
                                "the Linear term `{}` of output `{}`: coefficient {c} is too \
                                 large for its codes",
                                term.name, out.name
                            )));
                        }
                        if k != 0.0 {
                            let t = lw.b.mulc(lw.xs[i], k as i64);
                            z = Some(match z {
                                Some(z) => lw.b.add(z, t),
                                None => t,
                            });
                        }
                    }
                    let k0 = (k0 / enc.scale * scale_f).round();
                    if !k0.is_finite() || k0.abs() > (1u64 << 60) as f64 {
                        return Err(refuse(format!(
                            "the Linear term `{}` of output `{}`: its constant is beyond its codes",
                            term.name, out.name
                        )));
                    }
                    let k0 = lw.b.c(k0 as i64);
                    match z {
                        Some(z) => lw.b.add(z, k0),
                        None => k0,
                    }
                }
                _ => {
                    let curve = match tables.get(&act.term) {
                        Some(c) => *c,
                        None => {
                            let (rmin, rmax) = out.range;
                            let tsukamoto = kind == WeightedKind::Tsukamoto;
                            let (zlo, zhi) = (cmin as f64 * scale_f, cmax as f64 * scale_f);
                            let f = |j: i64| {
                                let w = j as f64 / ONE as f64;
                                let z = if tsukamoto {
                                    term.tsukamoto(w, rmin, rmax, Values::NONE)
                                } else {
                                    term.membership(w)
                                };
                                let z = enc.encode(z) * scale_f;
                                if z.is_nan() {
                                    def as f64 * scale_f
                                } else {
                                    z.clamp(zlo, zhi)
                                }
                            };
                            let target = lw.z_target * mo.tolerance / enc.scale.abs() * scale_f;
                            let what = if tsukamoto {
                                "Tsukamoto value"
                            } else {
                                "value"
                            };
                            let c = lw.curve(
                                &f,
                                ONE,
                                target,
                                1025,
                                true,
                                format!(
                                    "Z{o}_{}_{}_{}",
                                    act.term,
                                    ident(&out.name),
                                    ident(&term.name)
                                ),
                                format!(
                                    "the {what} of term `{}` of output `{}` at a degree (2^15 \
                                     = 1), in its codes times 2^{z_bits}, every 2^k-th degree",
                                    term.name, out.name
                                ),
                            );
                            tables.insert(act.term, c);
                            c
                        }
                    };
                    let wi = lw.b.clamp(act.w, 0, ONE);
                    lw.read(curve, wi)
                }
            };
            zs.push(z);
        }
        let mut den = lw.b.c(0);
        for a in &acts[o] {
            den = lw.b.add(den, a.w);
        }
        let y = if average {
            let zlo = zs.iter().map(|&z| lw.b.range(z).0).min().unwrap_or(0);
            let base = (zlo >> z_bits) << z_bits;
            let basev = lw.b.c(base);
            let mut num = lw.b.c(0);
            for (a, &z) in acts[o].iter().zip(&zs) {
                let dz = lw.b.sub(z, basev);
                let t = lw.b.mul(a.w, dz);
                num = lw.b.add(num, t);
            }
            let d = lw.b.mulc(den, 1 << z_bits);
            let q = lw.rdiv(num, d);
            lw.b.addc(q, base >> z_bits)
        } else {
            let mut num = lw.b.c(0);
            for (a, &z) in acts[o].iter().zip(&zs) {
                let t = lw.b.mul(a.w, z);
                num = lw.b.add(num, t);
            }
            let s = ONE_BITS + z_bits;
            let num = lw.b.addc(num, 1 << (s - 1));
            lw.b.shr(num, s)
        };
        let zero = lw.b.c(0);
        let none = lw.b.ge(zero, den);
        let dv = lw.b.c(def);
        let mut y = lw.b.select(none, dv, y);
        if out.lock_range {
            let a = enc.encode(out.range.0).round();
            let b = enc.encode(out.range.1).round();
            let (a, b) = (a.min(b), a.max(b));
            y =
                lw.b.clamp(y, a.max(cmin as f64) as i64, b.min(cmax as f64) as i64);
        }
        y = lw.b.clamp(y, cmin, cmax);
        outs.push((y, carrier));
        notes.push(format!(
            "{}: {} {}, {} activated terms, {z_bits} fraction bits",
            out.name,
            match kind {
                WeightedKind::Tsukamoto => "Tsukamoto",
                _ => "Takagi–Sugeno",
            },
            if average {
                "weighted average (one division), the default where Σw = 0"
            } else {
                "weighted sum"
            },
            acts[o].len()
        ));
    }
    let (closed, tabled) = (lw.closed, lw.tabled);
    let names: Vec<&str> = m.outputs.iter().map(|o| o.name.as_str()).collect();
    let p =
        lw.b.finish_in_context(outs)
            .map_err(|f| LowerError::unprovable(&names, *f))?;
    let p = without_unread_tables(p);
    Ok((
        p,
        format!(
            "inline (engine): degrees on the scale ONE = 2^{ONE_BITS}, {closed} terms in closed \
             form, {tabled} by interpolated tables (within {deg_target} of ONE); {}",
            notes.join("; ")
        ),
    ))
}

/// The program without the tables no operation reads (an end table
/// whose offsets the degree never reaches), the rest renumbered.
fn without_unread_tables(mut p: Program) -> Program {
    let mut read = vec![false; p.tables.len()];
    for op in &p.ops {
        if let Op::Load(t, _) = op {
            read[*t] = true;
        }
    }
    let mut map = vec![0; p.tables.len()];
    let mut kept = vec![];
    for (k, t) in std::mem::take(&mut p.tables).into_iter().enumerate() {
        if read[k] {
            map[k] = kept.len();
            kept.push(t);
        }
    }
    p.tables = kept;
    for op in &mut p.ops {
        if let Op::Load(t, i) = *op {
            *op = Op::Load(map[t], i);
        }
    }
    p
}

/// Fraction bits of the output codes to try, most first: enough that a
/// Linear term's coefficients, rounded, move it by a sixteenth of a code
/// at most over the inputs' codes; 8 where there is none.
pub(super) fn z_bits(m: &Model) -> Vec<u32> {
    let linear = m.source_engine().is_some_and(|e| {
        e.outputs
            .iter()
            .flat_map(|o| &o.terms)
            .any(|t| matches!(t.kind, TermKind::Linear { .. }))
    });
    let span = m
        .inputs
        .iter()
        .map(|i| i.hi - i.lo)
        .max()
        .unwrap_or(1)
        .max(1) as f64;
    let bits = (span.log2().ceil() as u32 + 4).clamp(8, 22);
    if linear && bits > 8 {
        vec![bits, 8, 0]
    } else {
        vec![8, 0]
    }
}

/// Lowers `m` (an engine's model, [`Model::engine`]) by the inline
/// strategy and measures its error: at each fineness level of
/// [`FINENESS`] in turn until the error meets every tolerance (a level
/// that changes nothing is not measured again); the last level's refusal
/// if none does.
pub(super) fn lower(m: &Model, opts: &LowerOptions) -> Result<Plan, LowerError> {
    let mut budget = Budget::new(opts);
    let mut last: Option<(Program, LowerError)> = None;
    for level in 0..FINENESS.len() {
        let mut built = Err(refuse("no fraction bits fit"));
        for z in z_bits(m) {
            built = build(m, level, z);
            match &built {
                Ok(_) | Err(LowerError::Unsupported(_)) => break,
                Err(_) => continue,
            }
        }
        let (program, summary) = built?;
        if last.as_ref().is_some_and(|(p, _)| *p == program) {
            continue;
        }
        let mut plan = super::skeleton(m, opts, Strategy::Inline, program, None, summary);
        plan.bound = bound::measure_within(m, &plan, &[], opts, &mut budget, bound::SPECIAL, true)?;
        match super::check_tolerance(&plan) {
            Ok(()) => return Ok(plan),
            Err(e) => last = Some((plan.program, e)),
        }
    }
    Err(last.map_or_else(|| refuse("no program"), |l| l.1))
}

#[cfg(test)]
#[path = "engine_inline_tests.rs"]
mod tests;

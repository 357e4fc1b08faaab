//! Sound interval evaluation of an engine: for a box of inputs, an
//! enclosure of every value [`Engine::eval`] can give each output there.
//!
//! The enclosure follows the interpreter step by step (fuzzylite 6's
//! semantics, its 10⁻⁶ tolerance included): each term's membership over an
//! interval of its variable, each rule's degree, whether the rule may fire
//! (a degree that straddles the threshold gives both cases), each output's
//! fuzzy set, its defuzzified value, the default where no rule may fire,
//! and the range lock. A step built from correctly rounded operations in
//! the interpreter's order is enclosed exactly (rounding is monotone); the
//! library functions (`exp`, `cos`, `pow`, …) and the sums of the
//! defuzzifiers are widened by a bound on their rounding error.
//!
//! Where it cannot enclose soundly it says so ([`IntervalError`]) rather
//! than return a wrong enclosure.

use std::fmt;

use crate::engine::function::{BinaryOp, Expr, Func1, Func2, UnaryOp};
use crate::engine::norms::{is_eq, is_ge, is_gt, is_le, is_lt};
use crate::engine::{
    Antecedent, Defuzzifier, Engine, Hedge, OutputVariable, SNorm, TNorm, Term, TermKind, VarRef,
    WeightedKind,
};
use crate::limits::MAX_RESOLUTION;

/// `x` after `k` calls of `next_down`: for a positive or negative float
/// away from zero, one step of its bits each (the floats of one sign are
/// ordered as their bits), else the calls themselves.
fn steps_down(x: f64, k: u32) -> f64 {
    let b = x.to_bits();
    let k64 = u64::from(k);
    if x > 0.0 && x.is_finite() && (b & !(1 << 63)) > k64 {
        f64::from_bits(b - k64)
    } else if x < 0.0 && (b + k64) < f64::NEG_INFINITY.to_bits() {
        f64::from_bits(b + k64)
    } else {
        (0..k).fold(x, |v, _| v.next_down())
    }
}

/// A closed interval `[lo, hi]` of the extended reals (`lo <= hi`; an
/// infinite end means the value may be that infinity).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// The least value.
    pub lo: f64,
    /// The greatest value.
    pub hi: f64,
}

impl Interval {
    /// `[lo, hi]`, the ends swapped when given in decreasing order.
    pub fn new(lo: f64, hi: f64) -> Interval {
        if lo <= hi {
            Interval { lo, hi }
        } else {
            Interval { lo: hi, hi: lo }
        }
    }

    /// `[v, v]`.
    pub fn point(v: f64) -> Interval {
        Interval { lo: v, hi: v }
    }

    /// `hi - lo`.
    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }

    /// Whether `v` is in it (never for NaN).
    pub fn contains(&self, v: f64) -> bool {
        self.lo <= v && v <= self.hi
    }

    /// The smallest interval holding both.
    pub fn hull(self, other: Interval) -> Interval {
        Interval {
            lo: self.lo.min(other.lo),
            hi: self.hi.max(other.hi),
        }
    }

    const FULL: Interval = Interval {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
    };
}

/// What an output may be over a box of inputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Enclosure {
    /// Never NaN, always in the interval.
    Range(Interval),
    /// May be NaN (no rule fires and the default is NaN, a defuzzifier
    /// divides 0 by 0, a `Function` is NaN, …); any value that is not NaN
    /// is in the interval, and with `None` the value is always NaN.
    MayBeNaN(Option<Interval>),
}

impl Enclosure {
    /// Whether `v` (possibly NaN) is a value it allows.
    pub fn contains(&self, v: f64) -> bool {
        match self {
            Enclosure::Range(r) => r.contains(v),
            Enclosure::MayBeNaN(r) => v.is_nan() || r.is_some_and(|r| r.contains(v)),
        }
    }

    /// The interval the values that are not NaN lie in, if any.
    pub fn interval(&self) -> Option<Interval> {
        match self {
            Enclosure::Range(r) => Some(*r),
            Enclosure::MayBeNaN(r) => *r,
        }
    }

    /// Whether the value may be NaN.
    pub fn may_be_nan(&self) -> bool {
        matches!(self, Enclosure::MayBeNaN(_))
    }
}

/// Why an engine's outputs cannot be enclosed over a box.
#[derive(Debug, Clone, PartialEq)]
pub enum IntervalError {
    /// The box has the wrong number of bounds, an end that is not finite,
    /// or `lo > hi`.
    Box(String),
    /// An output with `lock-previous` whose value may fall back (no rule
    /// fires, or the defuzzifier fails): its value depends on the state.
    LockPrevious {
        /// The output's name.
        output: String,
    },
    /// A `Function` term reads an output's value from before this
    /// evaluation (an output not yet defuzzified, or a disabled one): its
    /// value depends on the state.
    StateRead {
        /// The variable whose term it is.
        variable: String,
        /// The term's name.
        term: String,
    },
    /// A term, a norm or an operator this evaluation does not bound.
    Unsupported {
        /// Where: the variable and term, or the output.
        place: String,
        /// What it cannot bound, and why.
        reason: String,
    },
    /// The engine names a term, variable or output that does not exist, or
    /// has a resolution beyond [`MAX_RESOLUTION`].
    Engine(String),
}

impl fmt::Display for IntervalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IntervalError::Box(m) => write!(f, "bad input box: {m}"),
            IntervalError::LockPrevious { output } => write!(
                f,
                "output `{output}` locks its previous value and may fall back to it: its value depends on the state"
            ),
            IntervalError::StateRead { variable, term } => write!(
                f,
                "term `{term}` of `{variable}` reads an output from before the evaluation: its value depends on the state"
            ),
            IntervalError::Unsupported { place, reason } => write!(f, "{place}: {reason}"),
            IntervalError::Engine(m) => write!(f, "{m}"),
        }
    }
}

impl std::error::Error for IntervalError {}

// ---------------------------------------------------------------------------
// Values that may be NaN.

/// A set of floats: the values that are not NaN lie in `r` (none when
/// `None`), and NaN is among them when `nan`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Val {
    r: Option<Interval>,
    nan: bool,
}

impl Val {
    const NAN: Val = Val { r: None, nan: true };
    const EMPTY: Val = Val {
        r: None,
        nan: false,
    };
    const FULL_NAN: Val = Val {
        r: Some(Interval::FULL),
        nan: true,
    };

    fn pt(v: f64) -> Val {
        if v.is_nan() {
            Val::NAN
        } else {
            Val {
                r: Some(Interval::point(v)),
                nan: false,
            }
        }
    }

    /// `[a, b]` in either order; a NaN end gives everything and NaN.
    fn iv(a: f64, b: f64) -> Val {
        if a.is_nan() || b.is_nan() {
            Val::FULL_NAN
        } else {
            Val {
                r: Some(Interval::new(a, b)),
                nan: false,
            }
        }
    }

    fn join(self, o: Val) -> Val {
        Val {
            r: match (self.r, o.r) {
                (Some(a), Some(b)) => Some(a.hull(b)),
                (a, b) => a.or(b),
            },
            nan: self.nan || o.nan,
        }
    }

    fn add(&mut self, v: f64) {
        *self = self.join(Val::pt(v));
    }

    fn with_nan(self, nan: bool) -> Val {
        Val {
            r: self.r,
            nan: self.nan || nan,
        }
    }

    /// Widened outward by `k` ulps at each end.
    fn ulps(self, k: u32) -> Val {
        Val {
            r: self.r.map(|r| Interval {
                lo: steps_down(r.lo, k),
                hi: -steps_down(-r.hi, k),
            }),
            nan: self.nan,
        }
    }

    /// Widened outward by `e` (absolute), rounding outward.
    fn abs_widen(self, e: f64) -> Val {
        Val {
            r: self.r.map(|r| Interval {
                lo: (r.lo - e).next_down(),
                hi: (r.hi + e).next_up(),
            }),
            nan: self.nan,
        }
    }

    /// Cut to `[lo, hi]`: for a quantity whose float value is known to lie
    /// there.
    fn clamp(self, lo: f64, hi: f64) -> Val {
        Val {
            r: self.r.map(|r| Interval {
                lo: r.lo.max(lo).min(hi),
                hi: r.hi.min(hi).max(lo),
            }),
            nan: self.nan,
        }
    }

    fn neg(self) -> Val {
        Val {
            r: self.r.map(|r| Interval {
                lo: -r.hi,
                hi: -r.lo,
            }),
            nan: self.nan,
        }
    }

    /// `f` over the two operands' corners, for an `f` monotone in each
    /// argument on the whole box (as the rounded `+`, `*`, `/` are within a
    /// sign quadrant); a NaN corner gives everything and NaN.
    fn corners(self, o: Val, f: impl Fn(f64, f64) -> f64) -> Val {
        let nan = self.nan || o.nan;
        let (Some(a), Some(b)) = (self.r, o.r) else {
            return Val { r: None, nan };
        };
        let c = [f(a.lo, b.lo), f(a.lo, b.hi), f(a.hi, b.lo), f(a.hi, b.hi)];
        if c.iter().any(|v| v.is_nan()) {
            return Val::FULL_NAN;
        }
        let lo = c.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = c.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Val {
            r: Some(Interval { lo, hi }),
            nan,
        }
    }

    fn plus(self, o: Val) -> Val {
        self.corners(o, |a, b| a + b)
    }

    fn minus(self, o: Val) -> Val {
        self.corners(o, |a, b| a - b)
    }

    fn times(self, o: Val) -> Val {
        // 0 · ∞ is NaN, also where 0 is inside an operand (not a corner).
        let zero_inf = |a: Option<Interval>, b: Option<Interval>| {
            a.is_some_and(|a| a.lo <= 0.0 && a.hi >= 0.0)
                && b.is_some_and(|b| b.lo.is_infinite() || b.hi.is_infinite())
        };
        let nan = zero_inf(self.r, o.r) || zero_inf(o.r, self.r);
        self.corners(o, |a, b| a * b).with_nan(nan)
    }

    fn over(self, o: Val) -> Val {
        match o.r {
            Some(b) if b.lo <= 0.0 && b.hi >= 0.0 => Val::FULL_NAN,
            _ => self.corners(o, |a, b| a / b),
        }
    }

    /// `f` over the interval, for `f` non-decreasing or non-increasing on
    /// `[dlo, dhi]` and NaN outside.
    fn mono(self, dlo: f64, dhi: f64, f: impl Fn(f64) -> f64) -> Val {
        let Some(r) = self.r else { return self };
        let nan = self.nan || r.lo < dlo || r.hi > dhi;
        let (lo, hi) = (r.lo.max(dlo), r.hi.min(dhi));
        if lo > hi {
            return Val { r: None, nan };
        }
        Val::iv(f(lo), f(hi)).with_nan(nan)
    }
}

/// Adds the values the interpreter's norm takes when an operand is NaN.
fn nan_cases(a: Val, b: Val, kind: NanCase) -> Val {
    let mut out = Val::EMPTY;
    for (x, other) in [(a, b), (b, a)] {
        if !x.nan {
            continue;
        }
        let other_num = Val {
            r: other.r,
            nan: false,
        };
        out = out.join(match kind {
            NanCase::Other => other_num.join(if other.nan { Val::NAN } else { Val::EMPTY }),
            NanCase::Nan => Val::NAN,
            NanCase::Zero => Val::pt(0.0),
            NanCase::One => Val::pt(1.0),
            NanCase::ZeroOrOther => Val::pt(0.0).join(other_num),
            NanCase::OneOrOther => Val::pt(1.0).join(other_num),
        });
    }
    out
}

#[derive(Clone, Copy)]
enum NanCase {
    Other,
    Nan,
    Zero,
    One,
    ZeroOrOther,
    OneOrOther,
}

/// Both operands without their NaN.
fn numbers(a: Val, b: Val) -> Option<(Interval, Interval)> {
    Some((a.r?, b.r?))
}

/// `[f(lo, lo), f(hi, hi)]` for a norm monotone on the box.
fn diag(a: Interval, b: Interval, f: impl Fn(f64, f64) -> f64) -> Val {
    Val::iv(f(a.lo, b.lo), f(a.hi, b.hi))
}

impl TNorm {
    fn enclose(self, a: Val, b: Val) -> Val {
        use NanCase::*;
        // The usual case, in one piece: two numbers within [0, 1].
        if let (false, false, Some(x), Some(y)) = (a.nan, b.nan, a.r, b.r)
            && unit_iv(x)
            && unit_iv(y)
        {
            return self.regular(x, y);
        }
        let nan = nan_cases(
            a,
            b,
            match self {
                TNorm::Minimum => Other,
                TNorm::AlgebraicProduct | TNorm::EinsteinProduct | TNorm::HamacherProduct => Nan,
                TNorm::BoundedDifference | TNorm::NilpotentMinimum => Zero,
                TNorm::DrasticProduct => ZeroOrOther,
            },
        );
        let Some((x, y)) = numbers(a, b) else {
            return nan;
        };
        let mut regular = Val::EMPTY;
        for x in pieces(x) {
            for y in pieces(y) {
                regular = regular.join(self.regular(x, y));
            }
        }
        regular.join(nan)
    }

    /// Over operands that are not NaN, each within [0, 1] or outside it.
    fn regular(self, x: Interval, y: Interval) -> Val {
        let f = |p, q| self.compute(p, q);
        if x.lo == x.hi && y.lo == y.hi {
            return Val::pt(f(x.lo, y.lo));
        }
        let (xu, yu) = (unit_iv(x), unit_iv(y));
        match self {
            // Monotone on all the reals, each step correctly rounded.
            TNorm::Minimum | TNorm::BoundedDifference => diag(x, y, f),
            TNorm::AlgebraicProduct => num(x).times(num(y)),
            TNorm::DrasticProduct | TNorm::NilpotentMinimum if xu && yu => diag(x, y, f),
            TNorm::DrasticProduct | TNorm::NilpotentMinimum => {
                Val::pt(0.0).join(diag(x, y, |p, q| p.min(q)))
            }
            TNorm::EinsteinProduct | TNorm::HamacherProduct if xu && yu => diag(x, y, f).ulps(16),
            TNorm::EinsteinProduct => {
                let ab = num(x).times(num(y));
                ab.over(Val::pt(2.0).minus(num(x).plus(num(y)).minus(ab)))
            }
            TNorm::HamacherProduct => {
                let ab = num(x).times(num(y));
                Val::pt(0.0).join(ab.over(num(x).plus(num(y)).minus(ab)))
            }
        }
    }
}

impl SNorm {
    fn enclose(self, a: Val, b: Val) -> Val {
        use NanCase::*;
        // The usual case, in one piece: two numbers within [0, 1].
        if let (false, false, Some(x), Some(y)) = (a.nan, b.nan, a.r, b.r)
            && unit_iv(x)
            && unit_iv(y)
        {
            return self.regular(x, y);
        }
        let nan = nan_cases(
            a,
            b,
            match self {
                SNorm::Maximum => Other,
                SNorm::AlgebraicSum
                | SNorm::EinsteinSum
                | SNorm::HamacherSum
                | SNorm::NormalizedSum
                | SNorm::UnboundedSum => Nan,
                SNorm::BoundedSum | SNorm::NilpotentMaximum => One,
                SNorm::DrasticSum => OneOrOther,
            },
        );
        let Some((x, y)) = numbers(a, b) else {
            return nan;
        };
        let mut regular = Val::EMPTY;
        for x in pieces(x) {
            for y in pieces(y) {
                regular = regular.join(self.regular(x, y));
            }
        }
        regular.join(nan)
    }

    /// Over operands that are not NaN, each within [0, 1] or outside it.
    fn regular(self, x: Interval, y: Interval) -> Val {
        let f = |p, q| self.compute(p, q);
        if x.lo == x.hi && y.lo == y.hi {
            return Val::pt(f(x.lo, y.lo));
        }
        let (xu, yu) = (unit_iv(x), unit_iv(y));
        match self {
            SNorm::Maximum | SNorm::BoundedSum | SNorm::UnboundedSum | SNorm::NormalizedSum => {
                diag(x, y, f)
            }
            SNorm::AlgebraicSum if xu && yu => diag(x, y, f).ulps(16),
            SNorm::AlgebraicSum => num(x).plus(num(y)).minus(num(x).times(num(y))),
            SNorm::DrasticSum | SNorm::NilpotentMaximum if xu && yu => diag(x, y, f),
            SNorm::DrasticSum | SNorm::NilpotentMaximum => {
                Val::pt(1.0).join(diag(x, y, |p, q| p.max(q)))
            }
            SNorm::EinsteinSum if xu && yu => diag(x, y, f).ulps(16),
            SNorm::EinsteinSum => num(x)
                .plus(num(y))
                .over(Val::pt(1.0).plus(num(x).times(num(y)))),
            // Its rounding is unbounded near a·b = 1 (1 - a·b cancels), so
            // the formula is enclosed step by step there.
            SNorm::HamacherSum if xu && yu && x.hi * y.hi <= 0.999 => {
                diag(x, y, f).abs_widen(1e-11)
            }
            SNorm::HamacherSum => {
                let ab = num(x).times(num(y));
                let den = Val::pt(1.0).minus(ab);
                // The formula is used only where the rounded a·b is not 1;
                // for operands up to 1 that leaves 1 - a·b ≥ 2⁻⁵³.
                let den = if xu && yu {
                    den.clamp(2f64.powi(-53), 1.0)
                } else {
                    den
                };
                let numer = num(x).plus(num(y)).minus(Val::pt(2.0).times(ab));
                Val::pt(1.0).join(numer.over(den))
            }
        }
    }
}

/// `i` cut into its parts below 0, within [0, 1] and above 1 (a degree a
/// hair outside [0, 1], as a tolerance branch gives, keeps the monotone
/// rule for the rest).
fn pieces(i: Interval) -> impl Iterator<Item = Interval> {
    let below = (i.lo < 0.0).then(|| Interval::new(i.lo, i.hi.min(0.0)));
    let unit = (i.hi >= 0.0 && i.lo <= 1.0).then(|| Interval::new(i.lo.max(0.0), i.hi.min(1.0)));
    let above = (i.hi > 1.0).then(|| Interval::new(i.lo.max(1.0), i.hi));
    [below, unit, above].into_iter().flatten()
}

fn num(i: Interval) -> Val {
    Val {
        r: Some(i),
        nan: false,
    }
}

fn unit_iv(i: Interval) -> bool {
    i.lo >= 0.0 && i.hi <= 1.0
}

// ---------------------------------------------------------------------------
// fuzzylite's tolerant comparisons over intervals.

/// Bounds the reals `x` with `is_eq(x, t)`: `|fl(x - t)| < 10⁻⁶` implies
/// `|x - t| < 10⁻⁶ (1 + ε)`.
const M: f64 = 1.000_000_1e-6;

/// The least `x` that can be within the tolerance of `t`.
fn dn(t: f64) -> f64 {
    (t - M).next_down()
}

/// The greatest `x` that can be within the tolerance of `t`.
fn up(t: f64) -> f64 {
    (t + M).next_up()
}

/// Whether some `x` in `[l, r]` has `is_eq(x, t)` (the set of such `x` is
/// an interval around `t`).
fn eq_some(l: f64, r: f64, t: f64) -> bool {
    is_eq(l, t) || is_eq(r, t) || (l <= t && t <= r)
}

/// `[max(l, a), min(r, b)]` if not empty.
fn clip(l: f64, r: f64, a: f64, b: f64) -> Option<(f64, f64)> {
    let (p, q) = (l.max(a), r.min(b));
    (p <= q).then_some((p, q))
}

/// The values of fuzzylite's `bound(x, lo, hi)` over the values of `v`.
fn bound_val(v: Val, lo: f64, hi: f64) -> Val {
    let Some(r) = v.r else { return v };
    let mut out = Val {
        r: None,
        nan: v.nan,
    };
    if is_gt(r.hi, hi) {
        out.add(hi);
    }
    if is_lt(r.lo, lo) {
        out.add(lo);
    }
    if !is_gt(r.lo, hi)
        && !is_lt(r.hi, lo)
        && let Some((p, q)) = clip(r.lo, r.hi, dn(lo), up(hi))
    {
        out = out.join(Val::iv(p, q));
    }
    out
}

// ---------------------------------------------------------------------------
// Hedges.

fn hedge(h: Hedge, v: Val) -> Val {
    if h == Hedge::Any {
        return Val::pt(1.0);
    }
    let nan = v.nan;
    let Some(x) = v.r else { return v };
    let (l, r) = (x.lo, x.hi);
    let mut out = Val { r: None, nan };
    match h {
        Hedge::Any => {}
        Hedge::Not => out = out.join(Val::iv(1.0 - r, 1.0 - l)),
        Hedge::Very => out = out.join(valley(|x| x * x, l, r, 0.0)),
        Hedge::Somewhat => out = out.join(num(x).mono(0.0, f64::INFINITY, f64::sqrt)),
        Hedge::Seldom => {
            if is_le(l, 0.5) {
                let p = num(Interval::new(l, r.min(up(0.5))));
                out = out.join(p.mono(0.0, f64::INFINITY, |x| (0.5 * x).sqrt()));
            }
            if !is_le(r, 0.5) {
                let p = num(Interval::new(l.max(0.5), r));
                out = out.join(p.mono(f64::NEG_INFINITY, 1.0, |x| 1.0 - (0.5 * (1.0 - x)).sqrt()));
            }
        }
        Hedge::Extremely => {
            if is_le(l, 0.5) {
                out = out.join(valley(|x| 2.0 * x * x, l, r.min(up(0.5)), 0.0));
            }
            if !is_le(r, 0.5) {
                let f = |x: f64| 1.0 - 2.0 * (1.0 - x) * (1.0 - x);
                out = out.join(valley(f, l.max(0.5), r, 1.0));
            }
        }
    }
    out
}

fn hedges(hs: &[Hedge], v: Val) -> Val {
    hs.iter().rev().fold(v, |d, h| hedge(*h, d))
}

/// The range over `[l, r]` of an `f` monotone on each side of `c` (a valley
/// or a peak there), evaluated at the ends and at `c`.
fn valley(f: impl Fn(f64) -> f64, l: f64, r: f64, c: f64) -> Val {
    if l > r {
        return Val::EMPTY;
    }
    let mut v = Val::iv(f(l), f(r));
    if l <= c && c <= r {
        v.add(f(c));
    }
    v
}

// ---------------------------------------------------------------------------
// Terms.

/// What a `Linear` or `Function` term can read: the inputs' intervals and
/// the outputs computed so far in this evaluation (`None`: not yet, its
/// value is the state's).
struct Vars<'a> {
    inputs: &'a [Val],
    outputs: &'a [Option<Val>],
}

fn unsupported(place: &str, reason: impl Into<String>) -> IntervalError {
    IntervalError::Unsupported {
        place: place.to_string(),
        reason: reason.into(),
    }
}

/// A term of height 1 of the shape `kind`, to evaluate the interpreter's
/// own formula at a point.
fn unit_term(kind: TermKind) -> Term {
    Term {
        name: String::new(),
        kind,
        height: 1.0,
        span: crate::Span::default(),
    }
}

/// The membership of `term` (of the variable called `var`) over the values
/// of `x`.
fn term_box(term: &Term, var: &str, x: Val, vars: &Vars<'_>) -> Result<Val, IntervalError> {
    let place = || format!("term `{}` of `{var}`", term.name);
    match &term.kind {
        TermKind::Constant { value } => Ok(Val::pt(*value)),
        TermKind::Linear { coefficients } => {
            let mut sum = Val::pt(0.0);
            let mut first = true;
            for (c, xi) in coefficients.iter().zip(vars.inputs) {
                let p = Val::pt(*c).times(*xi);
                sum = if first { p } else { sum.plus(p) };
                first = false;
            }
            if first {
                sum = Val::pt(0.0);
            }
            if coefficients.len() > vars.inputs.len() {
                sum = sum.plus(Val::pt(coefficients.last().copied().unwrap_or(0.0)));
            }
            Ok(sum)
        }
        TermKind::Function(f) => {
            let read = |v: VarRef| -> Result<Val, IntervalError> {
                match v {
                    VarRef::Input(i) => Ok(vars.inputs.get(i).copied().unwrap_or(Val::NAN)),
                    VarRef::Output(o) => match vars.outputs.get(o) {
                        Some(Some(v)) => Ok(*v),
                        Some(None) => Err(IntervalError::StateRead {
                            variable: var.to_string(),
                            term: term.name.clone(),
                        }),
                        None => Ok(Val::NAN),
                    },
                }
            };
            expr_box(&f.root, x, &read).map_err(|e| match e {
                ExprError::Err(e) => e,
                ExprError::Cannot(why) => unsupported(&place(), why),
            })
        }
        kind => {
            if !term.height.is_finite() {
                return Err(unsupported(&place(), "a height that is not finite"));
            }
            let Some(r) = x.r else { return Ok(x) };
            let s = if r.lo == r.hi {
                Val::pt(unit_term(kind.clone()).membership(r.lo))
            } else {
                shape_box(kind, r.lo, r.hi).map_err(|why| unsupported(&place(), why))?
            };
            Ok(s.times(Val::pt(term.height)).with_nan(x.nan))
        }
    }
}

/// The range of a shape (height 1) over `[l, r]`, `l < r` finite.
fn shape_box(kind: &TermKind, l: f64, r: f64) -> Result<Val, String> {
    let at = |x: f64| unit_term(kind.clone()).membership(x);
    let finite = |ps: &[f64]| -> Result<(), String> {
        if ps.iter().all(|p| p.is_finite()) {
            Ok(())
        } else {
            Err(format!(
                "a {} with a parameter that is not finite",
                kind.name()
            ))
        }
    };
    let mut acc = Val::EMPTY;
    match *kind {
        TermKind::Triangle { a, b, c } => {
            finite(&[b])?;
            if a.is_nan() || c.is_nan() || a == f64::INFINITY || c == f64::NEG_INFINITY {
                return Err("a Triangle with a parameter that is not finite".into());
            }
            if is_lt(l, a) || is_gt(r, c) {
                acc.add(0.0);
            }
            if !is_lt(r, a)
                && !is_gt(l, c)
                && let Some((il, ir)) = clip(l, r, dn(a), up(c))
            {
                if eq_some(il, ir, b) {
                    acc.add(1.0);
                }
                if is_lt(il, b) {
                    if a == f64::NEG_INFINITY {
                        acc.add(1.0);
                    } else if a < b
                        && let Some((p, q)) = clip(il, ir, il, b)
                    {
                        let f = |x: f64| (x - a) / (b - a);
                        acc = acc.join(Val::iv(f(p), f(q)));
                    }
                }
                if !is_lt(ir, b) {
                    if c == f64::INFINITY {
                        acc.add(1.0);
                    } else if c > b
                        && let Some((p, q)) = clip(il, ir, b, ir)
                    {
                        let f = |x: f64| (c - x) / (c - b);
                        acc = acc.join(Val::iv(f(p), f(q)));
                    }
                }
            }
        }
        TermKind::Trapezoid { a, b, c, d } => {
            finite(&[b, c])?;
            if a.is_nan() || d.is_nan() || a == f64::INFINITY || d == f64::NEG_INFINITY {
                return Err("a Trapezoid with a parameter that is not finite".into());
            }
            if is_lt(l, a) || is_gt(r, d) {
                acc.add(0.0);
            }
            if !is_lt(r, a)
                && !is_gt(l, d)
                && let Some((il, ir)) = clip(l, r, dn(a), up(d))
            {
                if is_lt(il, b) {
                    if a == f64::NEG_INFINITY {
                        acc.add(1.0);
                    } else if a < b
                        && let Some((p, q)) = clip(il, ir, il, b)
                    {
                        let f = |x: f64| crate::engine::norms::min(1.0, (x - a) / (b - a));
                        acc = acc.join(Val::iv(f(p), f(q)));
                    }
                }
                if !is_lt(ir, b) && is_le(il, c) && clip(il, ir, dn(b), up(c)).is_some() {
                    acc.add(1.0);
                }
                if !is_le(ir, c) && is_lt(il, d) {
                    if d == f64::INFINITY {
                        acc.add(1.0);
                    } else if d > c
                        && let Some((p, q)) = clip(il, ir, c.max(dn(b)), d)
                    {
                        let f = |x: f64| (d - x) / (d - c);
                        acc = acc.join(Val::iv(f(p), f(q)));
                    }
                }
                if !is_lt(ir, d) && !is_le(ir, c) {
                    acc.add(if d == f64::INFINITY { 1.0 } else { 0.0 });
                }
            }
        }
        TermKind::Rectangle { start, end } => {
            finite(&[start, end])?;
            acc.add(at(l));
            acc.add(at(r));
            if is_ge(r, start) && is_le(l, end) && clip(l, r, dn(start), up(end)).is_some() {
                acc.add(1.0);
            }
        }
        // Monotone through their tolerance steps (each step goes the way
        // the shape does).
        TermKind::Ramp { start, end } => {
            finite(&[start, end])?;
            acc = Val::iv(at(l), at(r));
        }
        TermKind::Binary { start, direction } => {
            finite(&[start])?;
            if direction.is_nan() {
                return Err("a Binary with a NaN direction".into());
            }
            acc = Val::iv(at(l), at(r));
        }
        TermKind::Discrete { ref points } => {
            let (Some(first), Some(last)) = (points.first(), points.last()) else {
                return Err("a Discrete without points".into());
            };
            let mut ymax: f64 = 0.0;
            for p in points {
                finite(&[p.0, p.1])?;
                ymax = ymax.max(p.1.abs());
            }
            acc.add(at(l));
            acc.add(at(r));
            if is_le(l, first.0) {
                acc.add(first.1);
            }
            if is_ge(r, last.0) {
                acc.add(last.1);
            }
            for p in points {
                if dn(p.0) <= r && up(p.0) >= l {
                    acc.add(p.1);
                }
            }
            acc = acc.abs_widen(8.0 * f64::EPSILON * ymax);
        }
        TermKind::Gaussian { mean, sd } => {
            finite(&[mean, sd])?;
            if sd == 0.0 {
                return Err("a Gaussian of standard deviation 0".into());
            }
            acc = peak(&at, l, r, mean);
        }
        TermKind::GaussianProduct {
            mean_a,
            sd_a,
            mean_b,
            sd_b,
        } => {
            finite(&[mean_a, sd_a, mean_b, sd_b])?;
            if sd_a == 0.0 || sd_b == 0.0 {
                return Err("a GaussianProduct of standard deviation 0".into());
            }
            let ga = |x: f64| (-(x - mean_a) * (x - mean_a) / (2.0 * sd_a * sd_a)).exp();
            let gb = |x: f64| (-(x - mean_b) * (x - mean_b) / (2.0 * sd_b * sd_b)).exp();
            let mut left = Val::EMPTY;
            if is_le(l, mean_a) {
                left = left.join(peak(&ga, l, r.min(up(mean_a)), mean_a));
            }
            if !is_le(r, mean_a) {
                left.add(1.0);
            }
            let mut right = Val::EMPTY;
            if is_ge(r, mean_b) {
                right = right.join(peak(&gb, l.max(dn(mean_b)), r, mean_b));
            }
            if !is_ge(l, mean_b) {
                right.add(1.0);
            }
            acc = left.times(right);
        }
        TermKind::Bell {
            center,
            width,
            slope,
        } => {
            finite(&[center, width, slope])?;
            if width == 0.0 {
                return Err("a Bell of width 0".into());
            }
            // A peak (slope > 0) or a valley (slope < 0) at the centre.
            let mut v = Val::iv(at(l), at(r)).ulps(8);
            if l <= center && center <= r {
                v.add(at(center));
            }
            acc = v.clamp(0.0, 1.0);
        }
        TermKind::PiShape {
            bottom_left,
            top_left,
            top_right,
            bottom_right,
        } => {
            finite(&[bottom_left, top_left, top_right, bottom_right])?;
            acc =
                s_shape(l, r, bottom_left, top_left).times(z_shape(l, r, top_right, bottom_right));
        }
        TermKind::SShape { start, end } => {
            finite(&[start, end])?;
            acc = s_shape(l, r, start, end);
        }
        TermKind::ZShape { start, end } => {
            finite(&[start, end])?;
            acc = z_shape(l, r, start, end);
        }
        TermKind::Sigmoid { inflection, slope } => {
            finite(&[inflection, slope])?;
            acc = sigmoid_box(l, r, inflection, slope);
        }
        TermKind::SigmoidDifference {
            left,
            rising,
            falling,
            right,
        } => {
            finite(&[left, rising, falling, right])?;
            let d = sigmoid_box(l, r, left, rising).minus(sigmoid_box(l, r, right, falling));
            acc = match d.r {
                Some(i) => valley(f64::abs, i.lo, i.hi, 0.0).with_nan(d.nan),
                None => d,
            };
        }
        TermKind::SigmoidProduct {
            left,
            rising,
            falling,
            right,
        } => {
            finite(&[left, rising, falling, right])?;
            acc = sigmoid_box(l, r, left, rising).times(sigmoid_box(l, r, right, falling));
        }
        TermKind::Cosine { center, width } => {
            finite(&[center, width])?;
            if width <= 0.0 {
                return Err("a Cosine of width 0 or less".into());
            }
            let (a, b) = (center - 0.5 * width, center + 0.5 * width);
            if is_lt(l, a) || is_gt(r, b) {
                acc.add(0.0);
            }
            if !is_lt(r, a)
                && !is_gt(l, b)
                && let Some((p, q)) = clip(l, r, dn(a), up(b))
            {
                // The argument, monotone in x, may span more than the
                // support's one period where the width is below the
                // tolerance: the cosine's range over it, then 0.5 (1 + ·).
                let arg = |x: f64| 2.0 / width * std::f64::consts::PI * (x - center);
                let cos = call1(Func1::Cos, Val::iv(arg(p), arg(q))).unwrap_or(Val::FULL_NAN);
                let v = Val::pt(0.5).times(Val::pt(1.0).plus(cos));
                acc = acc.join(v.clamp(0.0, 1.0));
            }
        }
        TermKind::Concave { inflection, end } => {
            finite(&[inflection, end])?;
            if is_le(inflection, end) {
                let p = end - inflection;
                if p < 0.0 {
                    return Err("a Concave with its inflection within 10⁻⁶ beyond its end".into());
                }
                if is_lt(l, end) {
                    let q = r.min(end);
                    if p == 0.0 {
                        acc.add(0.0);
                    } else {
                        let f = |x: f64| (end - inflection) / (2.0 * end - inflection - x);
                        acc = acc.join(Val::iv(f(l), f(q)));
                    }
                }
                if !is_lt(r, end) {
                    acc.add(1.0);
                }
            } else {
                if is_gt(r, end) {
                    let p = l.max(end);
                    let f = |x: f64| (inflection - end) / (inflection - 2.0 * end + x);
                    acc = acc.join(Val::iv(f(p), f(r)));
                }
                if !is_gt(l, end) {
                    acc.add(1.0);
                }
            }
        }
        TermKind::Spike { center, width } => {
            finite(&[center, width])?;
            if width == 0.0 {
                return Err("a Spike of width 0".into());
            }
            acc = peak(&at, l, r, center);
        }
        TermKind::Constant { .. } | TermKind::Linear { .. } | TermKind::Function(_) => {
            return Err("not a shape".into());
        }
    }
    Ok(acc)
}

/// An `exp`-based shape in `[0, 1]` with its peak 1 at `c`: the ends,
/// widened for the library's rounding, and 1 if `c` is inside.
fn peak(f: &dyn Fn(f64) -> f64, l: f64, r: f64, c: f64) -> Val {
    if l > r {
        return Val::EMPTY;
    }
    let mut v = Val::iv(f(l), f(r)).ulps(8);
    if l <= c && c <= r {
        v.add(1.0);
    }
    v.clamp(0.0, 1.0)
}

fn sigmoid_box(l: f64, r: f64, inflection: f64, slope: f64) -> Val {
    let f = |x: f64| 1.0 / (1.0 + (-slope * (x - inflection)).exp());
    Val::iv(f(l), f(r)).ulps(8).clamp(0.0, 1.0)
}

/// fuzzylite's SShape from `s` to `e` over `[l, r]`: 0, a rising parabola
/// to the midpoint, another to `e`, 1; each piece on the part of `[l, r]`
/// its branch may take.
fn s_shape(l: f64, r: f64, s: f64, e: f64) -> Val {
    let mid = 0.5 * (s + e);
    let mut acc = Val::EMPTY;
    if is_le(l, s) {
        acc.add(0.0);
    }
    if s < mid
        && !is_le(r, s)
        && is_le(l, mid)
        && let Some((p, q)) = clip(l, r, s, up(mid))
    {
        let f = |x: f64| 2.0 * ((x - s) / (e - s)).powi(2);
        acc = acc.join(Val::iv(f(p), f(q)));
    }
    if mid < e
        && !is_le(r, mid)
        && is_lt(l, e)
        && let Some((p, q)) = clip(l, r, mid.max(s), e)
    {
        let f = |x: f64| 1.0 - 2.0 * ((x - e) / (e - s)).powi(2);
        acc = acc.join(Val::iv(f(p), f(q)));
    }
    if !is_lt(r, e) && !is_le(r, mid) && !is_le(r, s) {
        acc.add(1.0);
    }
    acc
}

/// fuzzylite's ZShape from `s` to `e` over `[l, r]`, as [`s_shape`].
fn z_shape(l: f64, r: f64, s: f64, e: f64) -> Val {
    let mid = 0.5 * (s + e);
    let mut acc = Val::EMPTY;
    if is_le(l, s) {
        acc.add(1.0);
    }
    if s < mid
        && !is_le(r, s)
        && is_le(l, mid)
        && let Some((p, q)) = clip(l, r, s, up(mid))
    {
        let f = |x: f64| 1.0 - 2.0 * ((x - s) / (e - s)).powi(2);
        acc = acc.join(Val::iv(f(p), f(q)));
    }
    if mid < e
        && !is_le(r, mid)
        && is_lt(l, e)
        && let Some((p, q)) = clip(l, r, mid.max(s), e)
    {
        let f = |x: f64| 2.0 * ((x - e) / (e - s)).powi(2);
        acc = acc.join(Val::iv(f(p), f(q)));
    }
    if !is_lt(r, e) && !is_le(r, mid) && !is_le(r, s) {
        acc.add(0.0);
    }
    acc
}

/// The Tsukamoto value of `term` at the degrees `w` over `[min, max]`.
fn tsukamoto_box(
    term: &Term,
    var: &str,
    w: Val,
    min: f64,
    max: f64,
    vars: &Vars<'_>,
) -> Result<Val, IntervalError> {
    let place = || format!("term `{}` of `{var}`", term.name);
    let Some(r) = w.r else { return Ok(w) };
    let ts = |x: f64| {
        term.tsukamoto(
            x,
            min,
            max,
            crate::engine::Values {
                inputs: &[],
                outputs: &[],
            },
        )
    };
    let point = r.lo == r.hi;
    let v = match term.kind {
        TermKind::Ramp { .. } => Val::iv(ts(r.lo), ts(r.hi)),
        TermKind::Sigmoid { slope, .. } if point && slope != 0.0 => Val::pt(ts(r.lo)),
        TermKind::Sigmoid { inflection, slope } => {
            if slope == 0.0 || !slope.is_finite() || !inflection.is_finite() {
                return Err(unsupported(
                    &place(),
                    "a Sigmoid of slope 0 under Tsukamoto",
                ));
            }
            let mut v = Val::EMPTY;
            let (hi_end, lo_end) = if is_ge(slope, 0.0) {
                (max, min)
            } else {
                (min, max)
            };
            if eq_some(r.lo, r.hi, 1.0) {
                v.add(hi_end);
            }
            if eq_some(r.lo, r.hi, 0.0) {
                v.add(lo_end);
            }
            // Elsewhere `inflection + ln(1/w - 1) / -slope`, monotone on
            // (0, 1) where the comparisons leave w at least 10⁻⁶ (1 - ε)
            // from 0 and 1, NaN beyond.
            let e = 0.999_999_9e-6;
            if r.hi > 1.0 + e || r.lo < -e {
                v.nan = true;
            }
            if let Some((p, q)) = clip(r.lo, r.hi, e, 1.0 - e) {
                let f = |w: f64| inflection + (1.0 / w - 1.0).ln() / -slope;
                v = v.join(Val::iv(f(p), f(q)).ulps(8));
            }
            v
        }
        TermKind::SShape { start, end } | TermKind::ZShape { start, end } => {
            if point {
                Val::pt(ts(r.lo))
            } else {
                let d = end - start;
                let rise = |w: f64| (w * d * d / 2.0).sqrt();
                let fall = |w: f64| (d * d * (w - 1.0) / -2.0).sqrt();
                let s = matches!(term.kind, TermKind::SShape { .. });
                // The value is one of two candidates, whichever the
                // membership matches better; the second one is the value
                // when the first is NaN.
                let (a, b) = if s {
                    (
                        w.mono(0.0, f64::INFINITY, |w| start + rise(w)),
                        w.mono(f64::NEG_INFINITY, 1.0, |w| end + fall(w)),
                    )
                } else {
                    (
                        w.mono(f64::NEG_INFINITY, 1.0, |w| start + fall(w)),
                        w.mono(0.0, f64::INFINITY, |w| end + rise(w)),
                    )
                };
                Val { r: a.r, nan: false }.join(b)
            }
        }
        TermKind::Concave { inflection, end } => {
            let m = term_box(term, var, w, vars)?;
            Val::pt(inflection - end)
                .over(m)
                .plus(Val::pt(2.0 * end))
                .minus(Val::pt(inflection))
        }
        _ => term_box(term, var, w, vars)?,
    };
    Ok(v.with_nan(w.nan))
}

// ---------------------------------------------------------------------------
// Function expressions.

enum ExprError {
    Err(IntervalError),
    Cannot(String),
}

/// The values of `e` with `x` for [`Expr::X`] and `read` for variables.
fn expr_box(
    e: &Expr,
    x: Val,
    read: &dyn Fn(VarRef) -> Result<Val, IntervalError>,
) -> Result<Val, ExprError> {
    let go = |e: &Expr| expr_box(e, x, read);
    Ok(match e {
        Expr::Number(n) => Val::pt(*n),
        Expr::Variable(v) => read(*v).map_err(ExprError::Err)?,
        Expr::X => x,
        Expr::Unary(UnaryOp::Negate, a) => go(a)?.neg(),
        Expr::Unary(UnaryOp::Not, a) => {
            let a = go(a)?;
            let (t, f) = is_one(a);
            bools(f, t)
        }
        Expr::Binary(op, a, b) => {
            let (a, b) = (go(a)?, go(b)?);
            match op {
                BinaryOp::Add => a.plus(b),
                BinaryOp::Subtract => a.minus(b),
                BinaryOp::Multiply => a.times(b),
                BinaryOp::Divide => a.over(b),
                BinaryOp::Power => pow_box(a, b)?,
                BinaryOp::Modulo => fmod_box(a, b),
                BinaryOp::And | BinaryOp::Or => {
                    let ((at, af), (bt, bf)) = (is_one(a), is_one(b));
                    if *op == BinaryOp::And {
                        bools(at && bt, af || bf)
                    } else {
                        bools(at || bt, af && bf)
                    }
                }
            }
        }
        Expr::Call1(f, a) => call1(*f, go(a)?)?,
        Expr::Call2(f, a, b) => {
            let (a, b) = (go(a)?, go(b)?);
            call2(*f, a, b)
        }
    })
}

/// Whether `is_eq(a, 1)` may be true, and whether it may be false.
fn is_one(a: Val) -> (bool, bool) {
    match a.r {
        None => (false, true),
        Some(r) => {
            let t = eq_some(r.lo, r.hi, 1.0);
            let f = a.nan || !(is_eq(r.lo, 1.0) && is_eq(r.hi, 1.0));
            (t, f)
        }
    }
}

/// The set of 1 (if `t`) and 0 (if `f`).
fn bools(t: bool, f: bool) -> Val {
    let mut v = Val::EMPTY;
    if t {
        v.add(1.0);
    }
    if f {
        v.add(0.0);
    }
    v
}

fn pow_box(a: Val, b: Val) -> Result<Val, ExprError> {
    // pow(x, 0) and pow(1, y) are 1 even for a NaN operand.
    let extra = if a.nan || b.nan {
        Val::pt(1.0)
    } else {
        Val::EMPTY
    };
    let (Some(x), Some(y)) = (a.r, b.r) else {
        return Ok(Val::NAN.join(extra));
    };
    let p = |u: f64, v: f64| u.powf(v);
    let v = if y.lo == y.hi && y.lo == y.lo.round() && y.lo.abs() <= 9e15 {
        let n = y.lo;
        if n == 0.0 {
            Val::pt(1.0)
        } else if n > 0.0 && n % 2.0 == 0.0 {
            valley(|u| p(u, n), x.lo, x.hi, 0.0).ulps(4)
        } else if n > 0.0 {
            Val::iv(p(x.lo, n), p(x.hi, n)).ulps(4)
        } else if x.lo <= 0.0 && x.hi >= 0.0 {
            Val {
                r: Some(Interval::FULL),
                nan: false,
            }
        } else {
            Val::iv(p(x.lo, n), p(x.hi, n)).ulps(4)
        }
    } else if x.lo > 0.0 || (x.lo >= 0.0 && y.lo > 0.0) {
        num(x).corners(num(y), p).ulps(4)
    } else {
        return Err(ExprError::Cannot(
            "a power whose base may be negative or 0 and whose exponent is not an integer".into(),
        ));
    };
    Ok(v.with_nan(a.nan || b.nan).join(extra))
}

fn fmod_box(a: Val, b: Val) -> Val {
    let (Some(x), Some(y)) = (a.r, b.r) else {
        return Val::NAN;
    };
    let bmax = y.lo.abs().max(y.hi.abs());
    let lo = x.lo.min(0.0).max(-bmax);
    let hi = x.hi.max(0.0).min(bmax);
    let nan =
        a.nan || b.nan || (y.lo <= 0.0 && y.hi >= 0.0) || x.lo.is_infinite() || x.hi.is_infinite();
    Val::iv(lo, hi).with_nan(nan)
}

fn call1(f: Func1, a: Val) -> Result<Val, ExprError> {
    use std::f64::consts::PI;
    const INF: f64 = f64::INFINITY;
    const NINF: f64 = f64::NEG_INFINITY;
    let Some(r) = a.r else { return Ok(a) };
    let g = |x: f64| f.apply(x);
    Ok(match f {
        Func1::Abs | Func1::Fabs => valley(g, r.lo, r.hi, 0.0).with_nan(a.nan),
        Func1::Ceil | Func1::Floor | Func1::Round => a.mono(NINF, INF, g),
        Func1::Sqrt => a.mono(0.0, INF, g),
        Func1::Exp | Func1::Atan | Func1::Sinh | Func1::Tanh | Func1::Asinh => {
            a.mono(NINF, INF, g).ulps(4)
        }
        Func1::Log | Func1::Log10 => a.mono(0.0, INF, g).ulps(4),
        Func1::Log1p => a.mono(-1.0, INF, g).ulps(4),
        Func1::Acos | Func1::Asin | Func1::Atanh => a.mono(-1.0, 1.0, g).ulps(4),
        Func1::Acosh => a.mono(1.0, INF, g).ulps(4),
        Func1::Cosh => valley(g, r.lo, r.hi, 0.0).ulps(4).with_nan(a.nan),
        Func1::Sin | Func1::Cos => {
            if !(r.lo.is_finite() && r.hi.is_finite()) {
                Val::iv(-1.0, 1.0).with_nan(true)
            } else if r.hi - r.lo >= 2.0 * PI || r.lo.abs().max(r.hi.abs()) > 1e9 {
                Val::iv(-1.0, 1.0).with_nan(a.nan)
            } else {
                // Maxima at `phase + 2kπ`, minima at `phase + π + 2kπ`.
                let phase = if f == Func1::Sin { PI / 2.0 } else { 0.0 };
                let hits = |c: f64| {
                    let (t0, t1) = ((r.lo - c) / (2.0 * PI), (r.hi - c) / (2.0 * PI));
                    (t1 + 1e-9).floor() >= (t0 - 1e-9).ceil()
                };
                let mut v = Val::iv(g(r.lo), g(r.hi)).abs_widen(4.0 * f64::EPSILON);
                if hits(phase) {
                    v.add(1.0);
                }
                if hits(phase + PI) {
                    v.add(-1.0);
                }
                v.clamp(-1.0, 1.0).with_nan(a.nan)
            }
        }
        Func1::Tan => return Err(ExprError::Cannot("`tan` (its poles) is not bounded".into())),
    })
}

fn call2(f: Func2, a: Val, b: Val) -> Val {
    let (Some(x), Some(y)) = (a.r, b.r) else {
        return match f {
            Func2::Min | Func2::Max => a.join(b),
            Func2::Pow => pow_box(a, b).unwrap_or(Val::FULL_NAN),
            Func2::Atan2 | Func2::Fmod => Val::NAN,
            _ => bools(true, true),
        };
    };
    let nan = a.nan || b.nan;
    let infinite = !(x.lo.is_finite() && x.hi.is_finite() && y.lo.is_finite() && y.hi.is_finite());
    match f {
        Func2::Min | Func2::Max => {
            let m = |p: f64, q: f64| f.apply(p, q);
            let mut v = Val::iv(m(x.lo, y.lo), m(x.hi, y.hi));
            if a.nan {
                v = v.join(num(y));
            }
            if b.nan {
                v = v.join(num(x));
            }
            v.with_nan(a.nan && b.nan)
        }
        Func2::Pow => pow_box(a, b).unwrap_or(Val::FULL_NAN),
        Func2::Atan2 => Val::iv(-std::f64::consts::PI, std::f64::consts::PI)
            .ulps(4)
            .with_nan(nan),
        Func2::Fmod => fmod_box(a, b),
        Func2::Gt | Func2::Le | Func2::Lt | Func2::Ge => {
            // `gt(a, b)` holds exactly when fl(a - b) ≥ 10⁻⁶, monotone in
            // a and in -b; `lt` is `gt` swapped, `le` and `ge` their
            // negations.
            let (p, q) = if matches!(f, Func2::Gt | Func2::Le) {
                (x, y)
            } else {
                (y, x)
            };
            let gt_some = is_gt(p.hi, q.lo);
            let not_some = !is_gt(p.lo, q.hi);
            let (t, fl) = if matches!(f, Func2::Gt | Func2::Lt) {
                (gt_some, not_some)
            } else {
                (not_some, gt_some)
            };
            bools(t || nan || infinite, fl || nan || infinite)
        }
        Func2::Eq | Func2::Neq => {
            let d = num(x).minus(num(y));
            let (t, fl) = match d.r {
                Some(r) => (
                    eq_some(r.lo, r.hi, 0.0),
                    !(is_eq(r.lo, 0.0) && is_eq(r.hi, 0.0)),
                ),
                None => (true, true),
            };
            let (t, fl) = (t || nan || d.nan, fl || nan || d.nan);
            if f == Func2::Eq {
                bools(t, fl)
            } else {
                bools(fl, t)
            }
        }
    }
}

// ---------------------------------------------------------------------------
// Rules and outputs.

/// One term an output's fuzzy set may hold.
#[derive(Debug, Clone, Copy)]
struct Entry {
    term: usize,
    degree: Val,
    /// Whether its rule may not fire (else it surely does).
    maybe: bool,
    implication: Option<TNorm>,
}

struct Ctx<'a> {
    engine: &'a Engine,
    x: &'a [Val],
    fuzzy: &'a [Vec<Entry>],
    conjunction: Option<TNorm>,
    disjunction: Option<SNorm>,
}

impl Ctx<'_> {
    fn degree(&self, a: &Antecedent) -> Result<Val, IntervalError> {
        Ok(match a {
            Antecedent::And(l, r) => match self.conjunction {
                Some(t) => t.enclose(self.degree(l)?, self.degree(r)?),
                None => Val::NAN,
            },
            Antecedent::Or(l, r) => match self.disjunction {
                Some(s) => s.enclose(self.degree(l)?, self.degree(r)?),
                None => Val::NAN,
            },
            Antecedent::Is(p) => {
                let e = self.engine;
                let enabled = match p.variable {
                    VarRef::Input(i) => e.inputs.get(i).is_some_and(|v| v.enabled),
                    VarRef::Output(o) => e.outputs.get(o).is_some_and(|v| v.enabled),
                };
                if !enabled {
                    return Ok(Val::pt(0.0));
                }
                if p.hedges.last() == Some(&Hedge::Any) {
                    return Ok(hedges(&p.hedges, Val::NAN));
                }
                let Some(t) = p.term else {
                    return Ok(Val::NAN);
                };
                let d = match p.variable {
                    VarRef::Input(i) => {
                        let (Some(v), Some(&x)) = (e.inputs.get(i), self.x.get(i)) else {
                            return Ok(Val::NAN);
                        };
                        let Some(term) = v.terms.get(t) else {
                            return Ok(Val::NAN);
                        };
                        let none = vec![None; e.outputs.len()];
                        let vars = Vars {
                            inputs: self.x,
                            outputs: &none,
                        };
                        term_box(term, &v.name, x, &vars)?
                    }
                    VarRef::Output(o) => match (self.fuzzy.get(o), e.outputs.get(o)) {
                        (Some(set), Some(output)) => activation_degree(set, t, output),
                        _ => Val::NAN,
                    },
                };
                hedges(&p.hedges, d)
            }
        })
    }
}

/// An output's fuzzy set's degree for `term` so far: a maybe-present
/// entry gives the fold with and without it.
fn activation_degree(set: &[Entry], term: usize, output: &OutputVariable) -> Val {
    let mut acc = Val::pt(0.0);
    for a in set.iter().filter(|a| a.term == term) {
        let with = match output.aggregation {
            Some(s) => s.enclose(acc, a.degree),
            None => acc.plus(a.degree),
        };
        acc = if a.maybe { acc.join(with) } else { with };
    }
    acc
}

impl Engine {
    /// For every input vector `x` with `lo[i] <= x[i] <= hi[i]`, each
    /// output of `self.eval(&mut self.state(), x)` (a fresh state) lies in
    /// the returned enclosure, one per output in declaration order.
    ///
    /// As in the interpreter, an output takes its default only where its
    /// fuzzy set is empty (or the defuzzifier cannot read it); a set whose
    /// defuzzified value is NaN (an area of 0) leaves NaN. A disabled
    /// output keeps the fresh state's NaN. An output with `lock-previous`
    /// is enclosed where it cannot fall back (its flag is then never read,
    /// whatever the state).
    ///
    /// Errs where it cannot enclose soundly: an output with `lock-previous`
    /// that may fall back to its previous value, a `Function` that reads
    /// an output's value from before the evaluation, a term or operator it
    /// does not bound (e.g. `tan`, a Gaussian of deviation 0), a malformed
    /// engine or box.
    ///
    /// ```
    /// let fll = "Engine: e
    /// InputVariable: x
    ///   enabled: true
    ///   range: 0 1
    ///   lock-range: false
    ///   term: low Ramp 1 0
    ///   term: high Ramp 0 1
    /// OutputVariable: y
    ///   enabled: true
    ///   range: 0 10
    ///   lock-range: false
    ///   aggregation: none
    ///   defuzzifier: WeightedAverage TakagiSugeno
    ///   default: nan
    ///   lock-previous: false
    ///   term: zero Constant 0
    ///   term: ten Constant 10
    /// RuleBlock: rules
    ///   enabled: true
    ///   conjunction: none
    ///   disjunction: none
    ///   implication: none
    ///   activation: General
    ///   rule: if x is low then y is zero
    ///   rule: if x is high then y is ten
    /// ";
    /// let e = fuzzy_dsl::fll::read(fll).0.expect("an engine");
    /// // y = 10 x: over x in [0.25, 0.5], [2.5, 5] (to rounding), never NaN.
    /// let y = e.eval_box(&[0.25], &[0.5]).unwrap();
    /// let r = y[0].interval().unwrap();
    /// assert!(!y[0].may_be_nan());
    /// assert!(r.lo <= 2.5 && r.lo > 2.5 - 1e-12 && r.hi >= 5.0 && r.hi < 5.0 + 1e-12);
    /// ```
    pub fn eval_box(&self, lo: &[f64], hi: &[f64]) -> Result<Vec<Enclosure>, IntervalError> {
        let n = self.inputs.len();
        if lo.len() != n || hi.len() != n {
            return Err(IntervalError::Box(format!(
                "{} and {} bounds for {n} inputs",
                lo.len(),
                hi.len()
            )));
        }
        let mut x = Vec::with_capacity(n);
        for (k, v) in self.inputs.iter().enumerate() {
            let (l, h) = (lo[k], hi[k]);
            if !(l.is_finite() && h.is_finite() && l <= h) {
                return Err(IntervalError::Box(format!(
                    "input `{}`: [{l}, {h}] is not a finite interval",
                    v.name
                )));
            }
            let b = Val::iv(l, h);
            x.push(if v.lock_range {
                if v.range.0.is_nan() || v.range.1.is_nan() {
                    return Err(IntervalError::Engine(format!(
                        "input `{}` has a NaN range",
                        v.name
                    )));
                }
                bound_val(b, v.range.0, v.range.1)
            } else {
                b
            });
        }
        self.check_indices()?;

        let mut fuzzy: Vec<Vec<Entry>> = vec![Vec::new(); self.outputs.len()];
        for block in self.blocks.iter().filter(|b| b.enabled) {
            for rule in &block.rules {
                let ctx = Ctx {
                    engine: self,
                    x: &x,
                    fuzzy: &fuzzy,
                    conjunction: block.conjunction,
                    disjunction: block.disjunction,
                };
                let degree = Val::pt(rule.weight).times(ctx.degree(&rule.antecedent)?);
                // It fires exactly where is_gt(degree, 0): degree ≥ 10⁻⁶.
                let Some(r) = degree.r else { continue };
                if !is_gt(r.hi, 0.0) {
                    continue;
                }
                let maybe = degree.nan || !is_gt(r.lo, 0.0);
                let mut degree = Val::iv(r.lo.max(1e-6), r.hi);
                for c in &rule.consequent {
                    if !self.outputs.get(c.output).is_some_and(|o| o.enabled) {
                        continue;
                    }
                    degree = hedges(&c.hedges, degree);
                    fuzzy[c.output].push(Entry {
                        term: c.term,
                        degree,
                        maybe,
                        implication: block.implication,
                    });
                }
            }
        }

        let mut values: Vec<Option<Val>> = vec![None; self.outputs.len()];
        let mut out = Vec::with_capacity(self.outputs.len());
        for (k, output) in self.outputs.iter().enumerate() {
            let v = if output.enabled {
                let vars = Vars {
                    inputs: &x,
                    outputs: &values,
                };
                let v = output_box(output, &fuzzy[k], &vars)?;
                values[k] = Some(v);
                v
            } else {
                Val::NAN
            };
            out.push(if v.nan {
                Enclosure::MayBeNaN(v.r)
            } else {
                match v.r {
                    Some(r) => Enclosure::Range(r),
                    None => Enclosure::MayBeNaN(None),
                }
            });
        }
        Ok(out)
    }

    /// Every term, output and variable a rule names exists; resolutions are
    /// within the limit; ranges are not NaN.
    fn check_indices(&self) -> Result<(), IntervalError> {
        fn walk(e: &Engine, a: &Antecedent) -> bool {
            match a {
                Antecedent::And(l, r) | Antecedent::Or(l, r) => walk(e, l) && walk(e, r),
                Antecedent::Is(p) => {
                    let terms = match p.variable {
                        VarRef::Input(i) => e.inputs.get(i).map(|v| v.terms.len()),
                        VarRef::Output(o) => e.outputs.get(o).map(|v| v.terms.len()),
                    };
                    terms.is_some_and(|n| p.term.is_none_or(|t| t < n))
                }
            }
        }
        for b in &self.blocks {
            for r in &b.rules {
                let ok = walk(self, &r.antecedent)
                    && r.consequent.iter().all(|c| {
                        self.outputs
                            .get(c.output)
                            .is_some_and(|o| c.term < o.terms.len())
                    });
                if !ok {
                    return Err(IntervalError::Engine(
                        "a rule names a variable or term that does not exist".into(),
                    ));
                }
            }
        }
        for o in &self.outputs {
            if o.range.0.is_nan() || o.range.1.is_nan() {
                return Err(IntervalError::Engine(format!(
                    "output `{}` has a NaN range",
                    o.name
                )));
            }
            if o.defuzzifier
                .and_then(|d| d.resolution())
                .is_some_and(|r| r > MAX_RESOLUTION)
            {
                return Err(IntervalError::Engine(format!(
                    "output `{}`: resolution above {MAX_RESOLUTION}",
                    o.name
                )));
            }
        }
        Ok(())
    }
}

/// The values of an enabled output (after its range lock).
fn output_box(
    output: &OutputVariable,
    set: &[Entry],
    vars: &Vars<'_>,
) -> Result<Val, IntervalError> {
    let may_be_empty = set.iter().all(|e| e.maybe);
    let may_be_full = !set.is_empty();
    let mut result = Val::EMPTY;
    let mut fallback = may_be_empty;
    if may_be_full {
        match output.defuzzifier {
            None => fallback = true,
            Some(
                d @ (Defuzzifier::WeightedAverage { kind } | Defuzzifier::WeightedSum { kind }),
            ) => {
                result = weighted(output, set, d, kind, vars)?;
            }
            Some(d) => {
                let integrable =
                    output.aggregation.is_some() && set.iter().all(|a| a.implication.is_some());
                if !integrable {
                    // A set holding only entries with an implication may
                    // still be integrated; enclose that case as well.
                    fallback = true;
                    let ok: Vec<Entry> = set
                        .iter()
                        .filter(|a| a.implication.is_some())
                        .copied()
                        .collect();
                    let without_all_certain = set
                        .iter()
                        .filter(|a| a.implication.is_none())
                        .all(|a| a.maybe);
                    if output.aggregation.is_some() && without_all_certain && !ok.is_empty() {
                        result = integral(output, &ok, d, vars)?;
                    }
                } else {
                    result = integral(output, set, d, vars)?;
                }
            }
        }
    }
    if fallback {
        if output.lock_previous {
            return Err(IntervalError::LockPrevious {
                output: output.name.clone(),
            });
        }
        result = result.join(Val::pt(output.default));
    }
    Ok(if output.lock_range {
        bound_val(result, output.range.0, output.range.1)
    } else {
        result
    })
}

/// `Σ w z / Σ w` (or `Σ w z`) over the entries that may be present.
fn weighted(
    output: &OutputVariable,
    set: &[Entry],
    d: Defuzzifier,
    kind: WeightedKind,
    vars: &Vars<'_>,
) -> Result<Val, IntervalError> {
    let (min, max) = output.range;
    // The kinds the first present entry may make it.
    let kinds: Vec<WeightedKind> = match kind {
        WeightedKind::Automatic => {
            let mut ks = Vec::new();
            for e in set {
                let k = if output.terms[e.term].kind.is_value() {
                    WeightedKind::TakagiSugeno
                } else {
                    WeightedKind::Tsukamoto
                };
                if !ks.contains(&k) {
                    ks.push(k);
                }
                if !e.maybe {
                    break;
                }
            }
            ks
        }
        k => vec![k],
    };
    let mut result = Val::EMPTY;
    for kind in kinds {
        let mut items = Vec::with_capacity(set.len());
        for e in set {
            let term = &output.terms[e.term];
            let z = match kind {
                WeightedKind::Tsukamoto => {
                    tsukamoto_box(term, &output.name, e.degree, min, max, vars)?
                }
                _ => term_box(term, &output.name, e.degree, vars)?,
            };
            items.push((e.degree, z, e.maybe));
        }
        result = result.join(match d {
            Defuzzifier::WeightedSum { .. } => {
                let mut sum = Val::pt(0.0);
                for (w, z, maybe) in &items {
                    let t = w.times(*z);
                    sum = sum.plus(if *maybe { t.join(Val::pt(0.0)) } else { t });
                }
                sum
            }
            _ => weighted_average(&items),
        });
    }
    Ok(result)
}

fn weighted_average(items: &[(Val, Val, bool)]) -> Val {
    let finite = |v: &Val| v.r.is_some_and(|r| r.lo.is_finite() && r.hi.is_finite());
    let tight = items
        .iter()
        .all(|(w, z, _)| finite(w) && finite(z) && w.r.is_some_and(|r| r.lo >= 0.0));
    if !tight {
        let (mut sum, mut weights) = (Val::pt(0.0), Val::pt(0.0));
        for (w, z, maybe) in items {
            let (t, w) = if *maybe {
                (w.times(*z).join(Val::pt(0.0)), w.join(Val::pt(0.0)))
            } else {
                (w.times(*z), *w)
            };
            sum = sum.plus(t);
            weights = weights.plus(w);
        }
        return sum.over(weights);
    }
    let nan = items.iter().any(|(w, z, _)| w.nan || z.nan);
    let mut lo_pts = Vec::with_capacity(items.len());
    let mut hi_pts = Vec::with_capacity(items.len());
    let mut zmax: f64 = 0.0;
    let mut may_be_zero = false;
    for (w, z, maybe) in items {
        let (Some(w), Some(z)) = (w.r, z.r) else {
            continue;
        };
        let wl = if *maybe { 0.0 } else { w.lo };
        if w.lo <= 0.0 {
            may_be_zero = true;
        }
        zmax = zmax.max(z.lo.abs()).max(z.hi.abs());
        lo_pts.push((z.lo, wl, w.hi));
        hi_pts.push((z.hi, wl, w.hi));
    }
    let size: f64 = hi_pts
        .iter()
        .chain(&lo_pts)
        .map(|p| p.2.abs() * p.0.abs().max(1.0))
        .sum();
    if size.is_nan() || size >= 1e300 {
        return Val::FULL_NAN;
    }
    let (Some(lo), Some(hi)) = (scan(&mut lo_pts, false), scan(&mut hi_pts, true)) else {
        return Val::NAN;
    };
    let gamma = (2.0 * items.len() as f64 + 8.0) * f64::EPSILON * zmax * 2.0;
    let dmin = items
        .iter()
        .filter_map(|(w, _, _)| w.r.map(|r| r.lo))
        .fold(f64::INFINITY, f64::min);
    let under = underflow(items.len(), dmin, true);
    Val::iv(lo, hi)
        .abs_widen(gamma + under)
        .with_nan(nan || may_be_zero)
}

/// Below it a membership or weight is tiny: its products with the
/// samples may underflow.
const TINY: f64 = 1e-280;

/// A bound on what underflow adds to the error of `Σ μ z / Σ μ` over `n`
/// terms: each product may lose up to 2⁻¹⁰⁷⁵ (the sums of subnormals are
/// exact), divided by the least area, `least` when it is at least
/// [`TINY`] or when no term may be tiny without being 0 (`tiny` false:
/// then a nonzero area is at least [`TINY`]), else by the least positive
/// float; the quotient itself may lose 2⁻¹⁰⁷⁵.
fn underflow(n: usize, least: f64, tiny: bool) -> f64 {
    let lost = (n as f64 + 2.0) * 2f64.powi(-1074);
    if least >= TINY || !tiny {
        lost / least.max(TINY / 2.0)
    } else {
        n as f64 + 2.0
    }
}

/// The extreme of `Σ μ z / Σ μ` over `μ_i ∈ [l_i, h_i]` (points `(z, l,
/// h)`, `l_i ≥ 0` or `Σ l > 0`): the maximum (`max`) takes `h` above a
/// threshold in z and `l` below it; every threshold is tried. `None` when
/// every choice sums to 0.
fn scan(pts: &mut [(f64, f64, f64)], max: bool) -> Option<f64> {
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let n = pts.len();
    // Suffix sums with the upper (max) or lower (min) choice above k.
    let (mut num_hi, mut den_hi) = (vec![0.0; n + 1], vec![0.0; n + 1]);
    for i in (0..n).rev() {
        let m = if max { pts[i].2 } else { pts[i].1 };
        num_hi[i] = num_hi[i + 1] + m * pts[i].0;
        den_hi[i] = den_hi[i + 1] + m;
    }
    let (mut num_lo, mut den_lo) = (0.0, 0.0);
    let mut best: Option<f64> = None;
    for k in 0..=n {
        let (num, den) = (num_lo + num_hi[k], den_lo + den_hi[k]);
        if den > 0.0 {
            let y = num / den;
            if y.is_nan() {
                return Some(f64::NAN);
            }
            best = Some(match best {
                None => y,
                Some(b) if max => b.max(y),
                Some(b) => b.min(y),
            });
        }
        if k < n {
            let m = if max { pts[k].1 } else { pts[k].2 };
            num_lo += m * pts[k].0;
            den_lo += m;
        }
    }
    best
}

/// The integral defuzzifiers over the set (every entry with an
/// implication, the output with an aggregation).
fn integral(
    output: &OutputVariable,
    set: &[Entry],
    d: Defuzzifier,
    vars: &Vars<'_>,
) -> Result<Val, IntervalError> {
    let (min, max) = output.range;
    if !(min + max).is_finite() {
        return Ok(Val::NAN);
    }
    if !(max - min).is_finite() {
        return Err(unsupported(
            &format!("output `{}`", output.name),
            "a range wider than the largest float",
        ));
    }
    let Some(agg) = output.aggregation else {
        return Ok(Val::EMPTY);
    };
    let n = d.resolution().unwrap_or(1).max(1);
    let dx = (max - min) / n as f64;
    let left: Vec<f64> = (0..n).map(|i| min + (i as f64 + 0.5) * dx).collect();
    let right: Vec<f64> = (0..n).map(|i| max - (i as f64 + 0.5) * dx).collect();
    let tiny = std::cell::Cell::new(false);
    // Each sample's membership, and the entry whose degree it is for every
    // input of the box, if any.
    let mu_tagged = |z: f64| -> Result<(Val, Option<usize>), IntervalError> {
        let mut acc = Val::pt(0.0);
        let mut contributions = Vec::with_capacity(set.len());
        for a in set {
            let term = &output.terms[a.term];
            let m = if term.kind.is_value() {
                term_box(term, &output.name, Val::pt(z), vars)?
            } else {
                Val::pt(term.membership(z))
            };
            let Some(imp) = a.implication else { continue };
            let v = imp.enclose(m, a.degree);
            // A contribution that may be tiny but not 0, or outside
            // [0, 1], may make a tiny area.
            if v.nan
                || v.r
                    .is_none_or(|r| r.lo < 0.0 || r.hi > 1.0 || (r.lo < TINY && r.hi > 0.0))
            {
                tiny.set(true);
            }
            let with = agg.enclose(acc, v);
            acc = if a.maybe { acc.join(with) } else { with };
            contributions.push((m, v));
        }
        Ok((acc, degree_tag(set, &contributions, agg)))
    };
    let mu = |z: f64| mu_tagged(z).map(|(v, _)| v);
    let zmax = min.abs().max(max.abs());
    let gamma = (2.0 * n as f64 + 8.0) * f64::EPSILON * zmax;
    let samples =
        |zs: &[f64]| -> Result<Vec<Val>, IntervalError> { zs.iter().map(|&z| mu(z)).collect() };
    match d {
        Defuzzifier::Centroid { .. } => {
            let m = samples(&left)?;
            if let Some(p) = points(&m) {
                // Known memberships: the interpreter's sums themselves.
                let (mut area, mut moment) = (0.0, 0.0);
                for (y, z) in p.iter().zip(&left) {
                    moment += y * z;
                    area += y;
                }
                return Ok(Val::pt(moment / area));
            }
            let nan = m.iter().any(|v| v.nan);
            if m.iter().any(|v| v.r.is_none()) {
                return Ok(Val::NAN);
            }
            let pts: Vec<(f64, f64, f64)> = left
                .iter()
                .zip(&m)
                .filter_map(|(&z, v)| v.r.map(|r| (z, r.lo, r.hi)))
                .collect();
            // Sums that may overflow (or memberships that may be
            // infinite) may make the interpreter's ratio NaN or infinite.
            let size: f64 = pts
                .iter()
                .map(|p| p.1.abs().max(p.2.abs()) * p.0.abs().max(1.0))
                .sum();
            if size.is_nan() || size >= 1e300 {
                return Ok(Val::FULL_NAN);
            }
            let sum_l: f64 = pts.iter().map(|p| p.1).sum();
            let all_nonneg = pts.iter().all(|p| p.1 >= 0.0);
            if !all_nonneg && sum_l <= 0.0 {
                return Ok(Val::FULL_NAN);
            }
            let factor = if all_nonneg {
                1.0
            } else {
                pts.iter().map(|p| p.1.abs().max(p.2.abs())).sum::<f64>() / sum_l
            };
            // A zero area needs every sample at zero. An entry that may be
            // absent lowers each sample's least membership to 0, but if
            // each entry alone has an area above 0, so has every set
            // holding one (an S-norm is at least each operand), and the
            // set holding none takes the default, not this integral.
            let alone = |a: &Entry| -> Result<f64, IntervalError> {
                let Some(imp) = a.implication else {
                    return Ok(0.0);
                };
                let term = &output.terms[a.term];
                let mut area = 0.0;
                for &z in &left {
                    let m = if term.kind.is_value() {
                        term_box(term, &output.name, Val::pt(z), vars)?
                    } else {
                        Val::pt(term.membership(z))
                    };
                    let v = imp.enclose(m, a.degree);
                    match v.r {
                        Some(r) if !v.nan && r.lo >= 0.0 => area += r.lo,
                        _ => return Ok(0.0),
                    }
                }
                Ok(area)
            };
            let mut each_positive = all_nonneg && !set.is_empty();
            for a in set {
                if !each_positive {
                    break;
                }
                each_positive = alone(a)? > 0.0;
            }
            let may_be_zero = all_nonneg && pts.iter().all(|p| p.1 == 0.0) && !each_positive;
            let under = underflow(n as usize, sum_l, tiny.get());
            let (mut a, mut b) = (pts.clone(), pts);
            let (Some(lo), Some(hi)) = (scan(&mut a, false), scan(&mut b, true)) else {
                return Ok(Val::NAN);
            };
            Ok(Val::iv(lo, hi)
                .abs_widen(2.0 * gamma * (factor + 1.0) + under)
                .with_nan(nan || may_be_zero))
        }
        Defuzzifier::Bisector { .. } => {
            let (ml, mr) = (samples(&left)?, samples(&right)?);
            if let (Some(a), Some(b)) = (points(&ml), points(&mr)) {
                return Ok(Val::pt(bisector(&a, &b, min, max, dx)));
            }

            let nan = ml
                .iter()
                .chain(&mr)
                .any(|v| v.nan || v.r.is_none_or(|r| r.hi.is_nan() || r.hi >= 1e300));
            if ml
                .iter()
                .chain(&mr)
                .any(|v| v.r.is_some_and(|r| r.lo < 0.0))
            {
                return Ok(Val::FULL_NAN);
            }
            // The area is 0 only if every visited sample is: a prefix of
            // the left samples and one of the right, n in all.
            let zeros = |m: &[Val]| {
                m.iter()
                    .take_while(|v| v.r.is_some_and(|r| r.lo == 0.0))
                    .count()
            };
            let may_be_zero = zeros(&ml) + zeros(&mr) >= n as usize;
            let under = if tiny.get() { 1.0 } else { 0.0 };
            Ok(bisector_box(&ml, &mr, min, max, dx)
                .abs_widen(2.0 * gamma + under)
                .with_nan(nan || may_be_zero))
        }
        Defuzzifier::MeanOfMaximum { .. }
        | Defuzzifier::SmallestOfMaximum { .. }
        | Defuzzifier::LargestOfMaximum { .. } => {
            let from_right = matches!(d, Defuzzifier::LargestOfMaximum { .. });
            let zs = if from_right { &right } else { &left };
            let (m, tags): (Vec<Val>, Vec<Option<usize>>) = zs
                .iter()
                .map(|&z| mu_tagged(z))
                .collect::<Result<Vec<_>, _>>()?
                .into_iter()
                .unzip();
            if let Some(p) = points(&m) {
                return Ok(Val::pt(of_maximum(d, &p, zs, min, max)));
            }
            // The maximum found is within 10⁻⁶ of the largest membership
            // (an equal one within the tolerance does not replace it), so
            // a chosen point has a membership within 2·10⁻⁶ of it.
            let floor = m
                .iter()
                .filter(|v| !v.nan)
                .filter_map(|v| v.r.map(|r| r.lo))
                .fold(f64::NEG_INFINITY, f64::max);
            let mut v = Val::EMPTY;
            for (z, mv) in zs.iter().zip(&m) {
                if mv.r.is_some_and(|r| r.hi >= floor - 2.0 * M) {
                    v.add(*z);
                }
            }
            if floor < -1.0 + 2.0 * M {
                // No sample may ever count: the initial values stand.
                v.add(min);
                v.add(max);
                v.add((min + max) / 2.0);
            }
            let sim = of_maximum_box(d, &m, &tags, zs, min, max);
            // Both enclose the value: keep what they share.
            let v = match (v.r, sim.r) {
                (Some(a), Some(b)) if a.lo.max(b.lo) <= a.hi.min(b.hi) => {
                    Val::iv(a.lo.max(b.lo), a.hi.min(b.hi))
                }
                _ => v.join(sim),
            };
            Ok(v.abs_widen(4.0 * f64::EPSILON * zmax))
        }
        Defuzzifier::WeightedAverage { .. } | Defuzzifier::WeightedSum { .. } => Ok(Val::EMPTY),
    }
}

/// The entry whose degree a sample's membership is, exactly, for every
/// input of the box: aggregated by Maximum, the entry surely present and
/// cut by Minimum below its term's membership (or by AlgebraicProduct at
/// membership 1), every other contribution at most its least degree.
fn degree_tag(set: &[Entry], contributions: &[(Val, Val)], agg: SNorm) -> Option<usize> {
    if agg != SNorm::Maximum || contributions.len() != set.len() {
        return None;
    }
    let (e, _) = set.iter().enumerate().find(|(k, a)| {
        let (Some(m), Some(d)) = (contributions[*k].0.r, a.degree.r) else {
            return false;
        };
        let exact = match a.implication {
            Some(TNorm::Minimum) => m.lo == m.hi && d.hi <= m.lo,
            Some(TNorm::AlgebraicProduct) => m.lo == 1.0 && m.hi == 1.0,
            _ => false,
        };
        !a.maybe && !a.degree.nan && !contributions[*k].0.nan && d.lo >= 0.0 && exact
    })?;
    let d = set[e].degree.r?;
    let others_below = contributions
        .iter()
        .enumerate()
        .all(|(j, (_, v))| j == e || (!v.nan && v.r.is_none_or(|r| r.hi <= d.lo)));
    others_below.then_some(e)
}

/// What the *OfMaximum loop holds after a sample: the largest membership
/// so far, the smallest and largest point of it, whether on its plateau
/// (may be true, may be false).
#[derive(Clone, Copy)]
struct MaxState {
    y_max: Interval,
    /// The entry whose degree `y_max` is, when it is one.
    tag: Option<usize>,
    smallest: Interval,
    largest: Interval,
    plateau: (bool, bool),
}

impl MaxState {
    fn join(self, o: MaxState) -> MaxState {
        MaxState {
            y_max: self.y_max.hull(o.y_max),
            tag: if self.tag == o.tag { self.tag } else { None },
            smallest: self.smallest.hull(o.smallest),
            largest: self.largest.hull(o.largest),
            plateau: (self.plateau.0 || o.plateau.0, self.plateau.1 || o.plateau.1),
        }
    }
}

/// The interpreter's *OfMaximum loop run over intervals of memberships:
/// each comparison that may go either way takes both ways, and the states
/// are joined. `fl(y - y_max)` decides all three comparisons: `is_gt`
/// when at least 10⁻⁶, `is_lt` when at most -10⁻⁶, `is_eq` between.
fn of_maximum_box(
    d: Defuzzifier,
    m: &[Val],
    tags: &[Option<usize>],
    zs: &[f64],
    min: f64,
    max: f64,
) -> Val {
    let mean = matches!(d, Defuzzifier::MeanOfMaximum { .. });
    let start = if matches!(d, Defuzzifier::LargestOfMaximum { .. }) {
        max
    } else {
        min
    };
    let mut st = MaxState {
        y_max: Interval::point(-1.0),
        tag: None,
        smallest: Interval::point(if mean { min } else { start }),
        largest: Interval::point(max),
        plateau: (false, true),
    };
    const E: f64 = 1e-6;
    for ((&z, y), &tag) in zs.iter().zip(m).zip(tags) {
        let Some(yr) = y.r else { continue };
        // The same entry's degree: the very same float.
        let (dlo, dhi) = if tag.is_some() && tag == st.tag {
            (0.0, 0.0)
        } else {
            (yr.lo - st.y_max.hi, yr.hi - st.y_max.lo)
        };
        // Written so that a NaN difference (infinite memberships) leaves
        // every way open.
        let gt_may = dhi.is_nan() || dhi >= E;
        let gt_sure = !y.nan && dlo >= E;
        let lt_may = dlo.is_nan() || dlo <= -E;
        let lt_sure = !y.nan && dhi <= -E;
        let eq_may = !(dlo >= E || dhi <= -E);
        let eq_sure = !y.nan && dlo > -E && dhi < E;
        let mut next: Option<MaxState> = None;
        let mut take = |s: MaxState| {
            next = Some(match next {
                None => s,
                Some(n) => n.join(s),
            })
        };
        if gt_may {
            take(MaxState {
                y_max: yr,
                tag,
                smallest: Interval::point(z),
                largest: Interval::point(z),
                plateau: (true, false),
            });
        }
        if mean && !gt_sure && eq_may && st.plateau.0 {
            take(MaxState {
                largest: Interval::point(z),
                plateau: (true, false),
                ..st
            });
        }
        if mean && !gt_sure && lt_may {
            take(MaxState {
                plateau: (false, true),
                ..st
            });
        }
        let unchanged = if mean {
            !(gt_sure || lt_sure || (eq_sure && !st.plateau.1))
        } else {
            !gt_sure
        };
        if unchanged || y.nan {
            take(st);
        }
        if let Some(n) = next {
            st = n;
        }
    }
    if mean {
        Val::iv(
            (st.largest.lo + st.smallest.lo) / 2.0,
            (st.largest.hi + st.smallest.hi) / 2.0,
        )
    } else {
        num(st.smallest)
    }
}

/// The samples' memberships, when each is one number.
fn points(m: &[Val]) -> Option<Vec<f64>> {
    m.iter()
        .map(|v| match v.r {
            Some(r) if !v.nan && r.lo == r.hi => Some(r.lo),
            _ => None,
        })
        .collect()
}

/// Where the Bisector may end over memberships that are not NaN and not
/// negative: it adds each sample to the side of the smaller area (10⁻⁶
/// tolerant), so the two areas never differ by more than the largest
/// membership and the tolerance. Every split (`k` samples from the left,
/// `n - k` from the right) whose areas may be that close gives its last
/// two points; the value is between them.
fn bisector_box(ml: &[Val], mr: &[Val], min: f64, max: f64, dx: f64) -> Val {
    let n = ml.len();
    let prefix = |m: &[Val], hi: bool| {
        let mut p = vec![0.0; n + 1];
        for (i, v) in m.iter().enumerate() {
            let x = v.r.map_or(0.0, |r| if hi { r.hi } else { r.lo });
            p[i + 1] = p[i] + x;
        }
        p
    };
    let (left_lo, left_hi) = (prefix(ml, false), prefix(ml, true));
    let (right_lo, right_hi) = (prefix(mr, false), prefix(mr, true));
    let largest = ml
        .iter()
        .chain(mr)
        .filter_map(|v| v.r.map(|r| r.hi))
        .fold(0.0, f64::max);
    let total = left_hi[n] + right_hi[n];
    let slack = largest + M + (4.0 * n as f64 + 8.0) * f64::EPSILON * total;
    let mut v = Val::EMPTY;
    for k in 0..=n {
        let r = n - k;
        if left_lo[k] - right_hi[r] <= slack && left_hi[k] - right_lo[r] >= -slack {
            v.add(if k >= 1 {
                min + ((k - 1) as f64 + 0.5) * dx
            } else {
                min
            });
            v.add(if r >= 1 {
                max - ((r - 1) as f64 + 0.5) * dx
            } else {
                max
            });
        }
    }
    if v.r.is_none() {
        return Val::iv(min, max);
    }
    v
}

/// The interpreter's Bisector over known memberships at the left samples
/// (`ml`) and the right ones (`mr`).
fn bisector(ml: &[f64], mr: &[f64], min: f64, max: f64, dx: f64) -> f64 {
    let (mut left, mut right) = (0usize, 0usize);
    let (mut left_area, mut right_area) = (0.0, 0.0);
    let (mut x_left, mut x_right) = (min, max);
    for _ in 0..ml.len() {
        if is_le(left_area, right_area) {
            x_left = min + (left as f64 + 0.5) * dx;
            left_area += ml[left];
            left += 1;
        } else {
            x_right = max - (right as f64 + 0.5) * dx;
            right_area += mr[right];
            right += 1;
        }
    }
    (left_area * x_right + right_area * x_left) / (left_area + right_area)
}

/// The interpreter's MeanOfMaximum, SmallestOfMaximum or
/// LargestOfMaximum over known memberships `m` at the samples `zs` (from
/// the right for LargestOfMaximum).
fn of_maximum(d: Defuzzifier, m: &[f64], zs: &[f64], min: f64, max: f64) -> f64 {
    let mut y_max = -1.0;
    match d {
        Defuzzifier::MeanOfMaximum { .. } => {
            let (mut smallest, mut largest) = (min, max);
            let mut plateau = false;
            for (&z, &y) in zs.iter().zip(m) {
                if is_gt(y, y_max) {
                    y_max = y;
                    smallest = z;
                    largest = z;
                    plateau = true;
                } else if is_eq(y, y_max) && plateau {
                    largest = z;
                } else if is_lt(y, y_max) {
                    plateau = false;
                }
            }
            (largest + smallest) / 2.0
        }
        _ => {
            let mut best = if matches!(d, Defuzzifier::LargestOfMaximum { .. }) {
                max
            } else {
                min
            };
            for (&z, &y) in zs.iter().zip(m) {
                if is_gt(y, y_max) {
                    y_max = y;
                    best = z;
                }
            }
            best
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every norm is non-decreasing in each argument on a grid of [0, 1]
    /// (with the points around the tolerance), so the diagonal rule holds.
    #[test]
    fn norms_are_monotone_on_the_unit_square() {
        let mut grid: Vec<f64> = (0..=40).map(|i| i as f64 / 40.0).collect();
        for t in [0.0, 0.5, 1.0] {
            for d in [-2e-6, -1e-6, -5e-7, 5e-7, 1e-6, 2e-6] {
                let v: f64 = t + d;
                if (0.0..=1.0).contains(&v) {
                    grid.push(v);
                }
            }
        }
        grid.sort_by(f64::total_cmp);
        // The slack each enclosure allows for rounding (none: the diagonal
        // rule is used as is).
        let t_slack = |t: TNorm| match t {
            TNorm::EinsteinProduct | TNorm::HamacherProduct => 3e-15,
            _ => 0.0,
        };
        let s_slack = |s: SNorm| match s {
            SNorm::AlgebraicSum | SNorm::EinsteinSum => 3e-15,
            SNorm::HamacherSum => 1e-11,
            _ => 0.0,
        };
        for t in TNorm::ALL {
            let e = t_slack(t);
            for &a in &grid {
                for w in grid.windows(2) {
                    let (p, q) = (t.compute(a, w[0]), t.compute(a, w[1]));
                    assert!(p <= q + e, "{t:?}({a}, {} → {}) = {p} > {q}", w[0], w[1]);
                    let (p, q) = (t.compute(w[0], a), t.compute(w[1], a));
                    assert!(p <= q + e, "{t:?}: {p} > {q}");
                }
            }
        }
        for s in SNorm::ALL {
            let e = s_slack(s);
            for &a in &grid {
                for w in grid.windows(2) {
                    // HamacherSum's enclosure uses the rule only up to
                    // a·b = 0.999 (beyond, 1 - a·b cancels).
                    if s == SNorm::HamacherSum && a * w[1] > 0.999 {
                        continue;
                    }
                    let (p, q) = (s.compute(a, w[0]), s.compute(a, w[1]));
                    assert!(p <= q + e, "{s:?}({a}, {} → {}) = {p} > {q}", w[0], w[1]);
                }
            }
        }
    }

    /// Hedges over intervals hold every value at points inside.
    #[test]
    fn hedges_enclose_their_values() {
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for h in Hedge::ALL {
            for _ in 0..2000 {
                let a = next() * 1.4 - 0.2;
                let b = a + next() * next() * 0.8;
                let v = hedge(h, Val::iv(a, b));
                for _ in 0..20 {
                    let x = a + (b - a) * next();
                    let y = h.apply(x);
                    let ok = if y.is_nan() {
                        v.nan
                    } else {
                        v.r.is_some_and(|r| r.contains(y))
                    };
                    assert!(ok, "{h:?} over [{a}, {b}] at {x}: {y} not in {v:?}");
                }
            }
        }
    }
}

//! A straight-line integer program: what fixed-point code computes.
//!
//! Every value is produced by one [`Op`] from earlier values, so a program is
//! a list evaluated in order with no control flow. The builder tracks each
//! value's interval and gives it the narrowest [`Ty`] that holds it, which
//! proves every operation overflow-free, every divisor positive and every
//! table index in bounds before any code is printed.

use std::collections::HashMap;
use std::fmt;

/// An integer type of a value or a table entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Ty {
    /// `u8`
    U8,
    /// `i8`
    I8,
    /// `u16`
    U16,
    /// `i16`
    I16,
    /// `u32`
    U32,
    /// `i32`
    I32,
    /// `i64`
    I64,
}

impl Ty {
    /// The Rust (and `<stdint.h>` stem) name.
    pub fn name(self) -> &'static str {
        match self {
            Ty::U8 => "u8",
            Ty::I8 => "i8",
            Ty::U16 => "u16",
            Ty::I16 => "i16",
            Ty::U32 => "u32",
            Ty::I32 => "i32",
            Ty::I64 => "i64",
        }
    }

    /// The smallest and largest value it holds.
    pub fn range(self) -> (i64, i64) {
        match self {
            Ty::U8 => (0, u8::MAX as i64),
            Ty::I8 => (i8::MIN as i64, i8::MAX as i64),
            Ty::U16 => (0, u16::MAX as i64),
            Ty::I16 => (i16::MIN as i64, i16::MAX as i64),
            Ty::U32 => (0, u32::MAX as i64),
            Ty::I32 => (i32::MIN as i64, i32::MAX as i64),
            Ty::I64 => (i64::MIN, i64::MAX),
        }
    }

    /// Bytes of storage.
    pub fn bytes(self) -> usize {
        match self {
            Ty::U8 | Ty::I8 => 1,
            Ty::U16 | Ty::I16 => 2,
            Ty::U32 | Ty::I32 => 4,
            Ty::I64 => 8,
        }
    }

    /// Whether every value of `other` fits in `self`.
    pub fn holds(self, other: Ty) -> bool {
        let (a, b) = self.range();
        let (c, d) = other.range();
        a <= c && d <= b
    }

    /// The narrowest signed arithmetic type (`i16`, `i32`, `i64`) holding
    /// `lo..=hi`, if any.
    pub fn arith_for(lo: i64, hi: i64) -> Option<Ty> {
        [Ty::I16, Ty::I32, Ty::I64].into_iter().find(|t| {
            let (a, b) = t.range();
            a <= lo && hi <= b
        })
    }

    /// The narrowest arithmetic type holding every value of each of `tys`.
    pub fn common(tys: &[Ty]) -> Ty {
        [Ty::I16, Ty::I32, Ty::I64]
            .into_iter()
            .find(|w| tys.iter().all(|t| w.holds(*t)))
            .unwrap_or(Ty::I64)
    }
}

impl From<fuzzy_dsl::ir::Carrier> for Ty {
    fn from(c: fuzzy_dsl::ir::Carrier) -> Ty {
        use fuzzy_dsl::ir::Carrier;
        match c {
            Carrier::I8 => Ty::I8,
            Carrier::U8 => Ty::U8,
            Carrier::I16 => Ty::I16,
            Carrier::U16 => Ty::U16,
            Carrier::I32 => Ty::I32,
            Carrier::U32 => Ty::U32,
        }
    }
}

/// The index of a value in [`Program::ops`].
pub type V = usize;

/// One operation; operands are earlier values.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Op {
    /// Input number `k`, in its carrier type.
    Input(usize),
    /// A constant.
    Const(i64),
    /// `a + b`
    Add(V, V),
    /// `a - b`
    Sub(V, V),
    /// `a * b`
    Mul(V, V),
    /// `a >> s`, arithmetic (rounds toward −∞).
    Shr(V, u32),
    /// `a >> b` for a value `b` proven in `0..bits`.
    ShrV(V, V),
    /// `a & m` for a constant `m >= 0`.
    AndC(V, i64),
    /// `a / b` rounded toward zero; `b` is proven positive.
    Div(V, V),
    /// `n / d` rounded down, for `0 <= n < d·2^bits` and `d >= 1` proven
    /// ([`Builder::weighted_average`]): `bits` steps of restoring division,
    /// each a subtraction and a sign mask, no branch and no library call.
    /// The quotient lies in `0..2^bits`.
    DivSteps(V, V, u32),
    /// `min(a, b)`
    Min(V, V),
    /// `max(a, b)`
    Max(V, V),
    /// `clamp(a, lo, hi)`
    Clamp(V, i64, i64),
    /// `1` if `a >= b`, else `0` (a comparison, not a branch).
    Ge(V, V),
    /// `a` where `c` is 1, `b` where it is 0, by masks.
    Select(V, V, V),
    /// Entry `i` of table `t`; `i` is proven in bounds.
    Load(usize, V),
    /// `a ^ b` for non-negative `a` and `b`.
    Xor(V, V),
    /// Interpolation on a triangle (or, with `n1 == n2`, a segment):
    /// `n0·one + (n1 − n0)·hi + (n2 − n1)·lo`, where `0 <= lo <= hi <= one`
    /// is proven (`hi`/`lo` are the `max`/`min` of one pair, or `lo == hi`).
    /// It is the convex combination `n0·(one − hi) + n1·(hi − lo) + n2·lo`
    /// of the three entries, so its interval is theirs times `one`, which
    /// lets code compute it in 16 bits with wrapping arithmetic.
    Tri([V; 3], V, V, i64),
}

/// How many of each kind of operation one evaluation performs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct OpCounts {
    /// Additions and subtractions.
    pub adds: usize,
    /// Multiplications.
    pub muls: usize,
    /// Shifts.
    pub shifts: usize,
    /// Divisions (by a value known only at run time) left to the target's
    /// division: a library call on MCUs without a divider.
    pub divs: usize,
    /// Divisions by [`Op::DivSteps`], and their steps in all.
    pub div_steps: (usize, u32),
    /// Minimum, maximum, clamp, comparison and mask selection.
    pub compares: usize,
    /// Table reads.
    pub reads: usize,
}

impl fmt::Display for OpCounts {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} add/sub, {} mul, {} shift, {} div",
            self.adds, self.muls, self.shifts, self.divs
        )?;
        if self.div_steps.0 > 0 {
            let (n, steps) = self.div_steps;
            let s = if n == 1 { "" } else { "s" };
            write!(
                f,
                " ({n} division{s} by {steps} steps of restoring division in all, no library call)"
            )?;
        }
        write!(
            f,
            ", {} min/max/compare/select, {} table reads",
            self.compares, self.reads
        )
    }
}

/// A lookup table of integers.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Table {
    /// A name for it, a valid identifier in `SCREAMING_SNAKE_CASE`.
    pub name: String,
    /// The entry type.
    pub ty: Ty,
    /// The entries (each fits `ty`).
    pub data: Vec<i64>,
    /// What it holds, for documentation.
    pub doc: String,
}

impl Table {
    /// Its size in bytes.
    pub fn bytes(&self) -> usize {
        self.ty.bytes() * self.data.len()
    }
}

/// A straight-line integer program with its value types and tables.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Program {
    /// The operations, in evaluation order.
    pub ops: Vec<Op>,
    /// The type of each value (holds its interval).
    pub tys: Vec<Ty>,
    /// The interval of each value.
    pub ranges: Vec<(i64, i64)>,
    /// The tables that [`Op::Load`] reads.
    pub tables: Vec<Table>,
    /// The value of each output, in order.
    pub outputs: Vec<V>,
}

/// What the builder could not prove: an operation whose result may not fit
/// 64 bits, or that could fail. Values are numbered as in the builder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Unprovable {
    /// The result of `op` (value `value`) may leave 64 bits.
    Wide {
        /// The value it would have been.
        value: V,
        /// The operation.
        op: Op,
        /// Its interval, computed in 128 bits.
        range: (i128, i128),
    },
    /// The amount of a variable shift may lie outside `0..16`.
    ShiftAmount {
        /// The amount.
        value: V,
        /// Its interval.
        range: (i64, i64),
    },
    /// A divisor may be zero or negative.
    Divisor {
        /// The divisor.
        value: V,
        /// Its interval.
        range: (i64, i64),
    },
    /// A selector may be other than 0 or 1.
    Selector {
        /// The selector.
        value: V,
        /// Its interval.
        range: (i64, i64),
    },
    /// An operand of an exclusive or may be negative.
    NegativeXor {
        /// The operand.
        value: V,
        /// Its interval.
        range: (i64, i64),
    },
    /// Interpolation weights not proven `0 <= lo <= hi <= one`.
    Weights {
        /// The interval of `hi`.
        hi: (i64, i64),
        /// The interval of `lo`.
        lo: (i64, i64),
        /// The weight of 1.
        one: i64,
    },
    /// A table entry does not fit the table's type.
    TableEntry {
        /// The table.
        table: String,
        /// Its entry type.
        ty: Ty,
        /// The entry.
        entry: i64,
    },
    /// A table index may lie outside the table.
    TableIndex {
        /// The table.
        table: String,
        /// The index's interval.
        index: (i64, i64),
        /// The table's length.
        len: usize,
    },
    /// An output's interval exceeds its type.
    Output {
        /// The output's number.
        output: usize,
        /// Its interval.
        range: (i64, i64),
        /// Its type.
        ty: Ty,
    },
    /// A power of the degree scale exceeds 64 bits.
    Power {
        /// The scale.
        base: i64,
        /// The exponent.
        exp: u32,
    },
}

/// What the builder could not prove, and what it was building then.
#[derive(Debug, Clone, PartialEq)]
pub struct Failed {
    /// What failed.
    pub why: Unprovable,
    /// What was being computed, in the controller's words ([`Builder::during`]).
    pub during: Option<String>,
}

/// What an operation computes, in words (no value numbers).
fn op_words(op: &Op) -> &'static str {
    match op {
        Op::Input(_) | Op::Const(_) => "a value",
        Op::Add(..) => "a sum",
        Op::Sub(..) => "a difference",
        Op::Mul(..) => "a product",
        Op::Shr(..) | Op::ShrV(..) => "a shift",
        Op::Div(..) | Op::DivSteps(..) => "a quotient",
        Op::Tri(..) => "an interpolation",
        _ => "an intermediate value",
    }
}

impl fmt::Display for Unprovable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Unprovable::Wide { op, range, .. } => write!(
                f,
                "{} lies in {}..={}, beyond 64 bits",
                op_words(op),
                range.0,
                range.1
            ),
            Unprovable::ShiftAmount { range, .. } => write!(
                f,
                "a shift amount lies in {}..={}, not within 0..16",
                range.0, range.1
            ),
            Unprovable::Divisor { range, .. } => write!(
                f,
                "a divisor lies in {}..={}, not proven positive",
                range.0, range.1
            ),
            Unprovable::Selector { range, .. } => write!(
                f,
                "a selector lies in {}..={}, not within 0..=1",
                range.0, range.1
            ),
            Unprovable::NegativeXor { range, .. } => write!(
                f,
                "an exclusive-or operand lies in {}..={}, not proven non-negative",
                range.0, range.1
            ),
            Unprovable::Weights { hi, lo, one } => write!(
                f,
                "interpolation weights lo in {}..={} <= hi in {}..={} within 0..={one} not proven",
                lo.0, lo.1, hi.0, hi.1
            ),
            Unprovable::TableEntry { table, ty, entry } => {
                write!(f, "table {table}: entry {entry} does not fit {}", ty.name())
            }
            Unprovable::TableIndex { table, index, len } => write!(
                f,
                "table {table}: index in {}..={} may leave its {len} entries",
                index.0, index.1
            ),
            Unprovable::Output { output, range, ty } => write!(
                f,
                "output {output} lies in {}..={}, beyond {}",
                range.0,
                range.1,
                ty.name()
            ),
            Unprovable::Power { base, exp } => write!(f, "{base}^{exp} exceeds 64 bits"),
        }
    }
}

/// Builds a [`Program`], folding constants and proving ranges as it goes.
///
/// Values are numbered: an operation of the same kind on the same operands
/// as an earlier one (in either order, for the commutative ones) is that
/// earlier value, so no value is computed twice and [`Program::counts`]
/// counts what one evaluation does.
#[derive(Debug, Default)]
pub struct Builder {
    p: Program,
    err: Option<Unprovable>,
    known: HashMap<Op, V>,
    /// What is being built, in the controller's words ([`Builder::during`]).
    context: Option<String>,
    /// The context of the first failure.
    err_context: Option<String>,
}

fn gcd(a: i64, b: i64) -> i64 {
    if b == 0 { a.abs() } else { gcd(b, a % b) }
}

fn div_range(a: (i64, i64), b: (i64, i64)) -> (i64, i64) {
    let c = [a.0 / b.0, a.0 / b.1, a.1 / b.0, a.1 / b.1];
    (*c.iter().min().unwrap(), *c.iter().max().unwrap())
}

impl Builder {
    /// An empty program.
    pub fn new() -> Builder {
        Builder::default()
    }

    fn push(&mut self, op: Op, lo: i128, hi: i128, ty: Option<Ty>) -> V {
        if let Some(v) = self.known(&op) {
            return v;
        }
        let (lo, hi) = if lo < i64::MIN as i128 || hi > i64::MAX as i128 {
            self.fail(Unprovable::Wide {
                value: self.p.ops.len(),
                op: op.clone(),
                range: (lo, hi),
            });
            (0, 0)
        } else {
            (lo as i64, hi as i64)
        };
        let ty = ty.unwrap_or_else(|| Ty::arith_for(lo, hi).unwrap_or(Ty::I64));
        self.known.insert(op.clone(), self.p.ops.len());
        self.p.ops.push(op);
        self.p.tys.push(ty);
        self.p.ranges.push((lo, hi));
        self.p.ops.len() - 1
    }

    /// The earlier value that `op` computes, if any.
    fn known(&self, op: &Op) -> Option<V> {
        if let Some(&v) = self.known.get(op) {
            return Some(v);
        }
        let swapped = match *op {
            Op::Add(a, b) => Op::Add(b, a),
            Op::Mul(a, b) => Op::Mul(b, a),
            Op::Min(a, b) => Op::Min(b, a),
            Op::Max(a, b) => Op::Max(b, a),
            Op::Xor(a, b) => Op::Xor(b, a),
            _ => return None,
        };
        self.known.get(&swapped).copied()
    }

    fn fail(&mut self, why: Unprovable) {
        if self.err.is_none() {
            self.err = Some(why);
            self.err_context.clone_from(&self.context);
        }
    }

    /// Names what the following operations compute, in the controller's
    /// words (`the degree of term `A` of input `x``), for the message of a
    /// failure among them.
    pub fn during(&mut self, what: impl Into<String>) {
        self.context = Some(what.into());
    }

    /// As [`Builder::finish`], a failure with what was being built then.
    pub fn finish_in_context(mut self, outputs: Vec<(V, Ty)>) -> Result<Program, Box<Failed>> {
        let during = self.err_context.take();
        self.finish(outputs)
            .map_err(|why| Box::new(Failed { why, during }))
    }

    /// The operation that computes `v`.
    pub fn op(&self, v: V) -> &Op {
        &self.p.ops[v]
    }

    /// The interval of `v`.
    pub fn range(&self, v: V) -> (i64, i64) {
        self.p.ranges[v]
    }

    fn konst(&self, v: V) -> Option<i64> {
        match self.p.ops[v] {
            Op::Const(c) => Some(c),
            _ => None,
        }
    }

    /// Input `k`, of carrier type `ty`.
    pub fn input(&mut self, k: usize, ty: Ty) -> V {
        let (lo, hi) = ty.range();
        self.push(Op::Input(k), lo as i128, hi as i128, Some(ty))
    }

    /// A constant.
    pub fn c(&mut self, c: i64) -> V {
        self.push(Op::Const(c), c as i128, c as i128, None)
    }

    /// `a + b`
    pub fn add(&mut self, a: V, b: V) -> V {
        match (self.konst(a), self.konst(b)) {
            (Some(0), _) => return b,
            (_, Some(0)) => return a,
            (Some(x), Some(y)) => return self.c(x + y),
            _ => {}
        }
        let (ra, rb) = (self.range(a), self.range(b));
        self.push(
            Op::Add(a, b),
            ra.0 as i128 + rb.0 as i128,
            ra.1 as i128 + rb.1 as i128,
            None,
        )
    }

    /// `a - b`
    pub fn sub(&mut self, a: V, b: V) -> V {
        match (self.konst(a), self.konst(b)) {
            (_, Some(0)) => return a,
            (Some(x), Some(y)) => return self.c(x - y),
            _ => {}
        }
        let (ra, rb) = (self.range(a), self.range(b));
        self.push(
            Op::Sub(a, b),
            ra.0 as i128 - rb.1 as i128,
            ra.1 as i128 - rb.0 as i128,
            None,
        )
    }

    /// `a * b`
    pub fn mul(&mut self, a: V, b: V) -> V {
        match (self.konst(a), self.konst(b)) {
            (Some(1), _) => return b,
            (_, Some(1)) => return a,
            (Some(0), _) | (_, Some(0)) => return self.c(0),
            (Some(x), Some(y)) => return self.c(x * y),
            _ => {}
        }
        let (ra, rb) = (self.range(a), self.range(b));
        let c = [
            ra.0 as i128 * rb.0 as i128,
            ra.0 as i128 * rb.1 as i128,
            ra.1 as i128 * rb.0 as i128,
            ra.1 as i128 * rb.1 as i128,
        ];
        let (lo, hi) = (*c.iter().min().unwrap(), *c.iter().max().unwrap());
        // Keep the constant on the right: it prints as a literal.
        let op = if self.konst(a).is_some() {
            Op::Mul(b, a)
        } else {
            Op::Mul(a, b)
        };
        self.push(op, lo, hi, None)
    }

    /// `a * c` for a constant `c`.
    pub fn mulc(&mut self, a: V, c: i64) -> V {
        let c = self.c(c);
        self.mul(a, c)
    }

    /// `a + c` for a constant `c`.
    pub fn addc(&mut self, a: V, c: i64) -> V {
        let c = self.c(c);
        self.add(a, c)
    }

    /// `a >> s`
    pub fn shr(&mut self, a: V, s: u32) -> V {
        if s == 0 {
            return a;
        }
        if let Some(x) = self.konst(a) {
            return self.c(x >> s);
        }
        let r = self.range(a);
        self.push(Op::Shr(a, s), (r.0 >> s) as i128, (r.1 >> s) as i128, None)
    }

    /// `a >> b`, `b` proven in `0..bits` of `a`'s type.
    pub fn shrv(&mut self, a: V, b: V) -> V {
        let (ra, rb) = (self.range(a), self.range(b));
        if rb.0 < 0 || rb.1 >= 16 {
            self.fail(Unprovable::ShiftAmount {
                value: b,
                range: rb,
            });
            return a;
        }
        let c = [ra.0 >> rb.0, ra.0 >> rb.1, ra.1 >> rb.0, ra.1 >> rb.1];
        let (lo, hi) = (*c.iter().min().unwrap(), *c.iter().max().unwrap());
        self.push(Op::ShrV(a, b), lo as i128, hi as i128, None)
    }

    /// `a & m` for a constant `m >= 0`.
    pub fn andc(&mut self, a: V, m: i64) -> V {
        let r = self.range(a);
        let hi = if r.0 >= 0 { r.1.min(m) } else { m };
        self.push(Op::AndC(a, m), 0, hi as i128, None)
    }

    /// `a / b`, `b` proven positive.
    pub fn div(&mut self, a: V, b: V) -> V {
        let (ra, rb) = (self.range(a), self.range(b));
        if rb.0 <= 0 {
            self.fail(Unprovable::Divisor {
                value: b,
                range: rb,
            });
            return a;
        }
        if let Some(1) = self.konst(b) {
            return a;
        }
        let (lo, hi) = div_range(ra, rb);
        self.push(Op::Div(a, b), lo as i128, hi as i128, None)
    }

    /// `round(Σ z_k·q_k / (scale·Σ z_k))` over `terms` `(z_k, q_k)`, and
    /// `Σ z_k`: the weighted average of (10), the weights `z_k` values and
    /// the `q_k` constants, computed as `(2·num + dd) / (2·dd)` with
    /// `num = Σ z_k·q_k` and `dd = max(scale·Σ z_k, 1)`.
    ///
    /// Where every weight is proven non-negative and every `q_k` is, the
    /// quotient is proven small: `num <= q_max·Σ z_k <= q_max·dd / scale`,
    /// so `(2·num + dd) / (2·dd) <= (2·q_max + scale) / (2·scale) = top`,
    /// and the division is `bits` steps of restoring division
    /// ([`Op::DivSteps`]), `top < 2^bits` (where `Σ z_k = 0`, every
    /// `z_k` is 0 and the quotient `1 / 2` is 0). Otherwise it is an
    /// [`Op::Div`].
    pub fn weighted_average(&mut self, terms: &[(V, i64)], scale: i64) -> (V, V) {
        // num = g·Σ z_k·(q_k / g) for the greatest common divisor g of the
        // q_k: smaller products and sums, one multiply by g.
        let g = terms.iter().fold(0i64, |g, t| gcd(g, t.1)).max(1);
        let mut num = self.c(0);
        let mut den = self.c(0);
        for &(z, q) in terms {
            let t = self.mulc(z, q / g);
            num = self.add(num, t);
            den = self.add(den, z);
        }
        let dd = self.mulc(den, scale);
        let one = self.c(1);
        let dd = self.max(dd, one);
        let n2 = self.mulc(num, 2 * g);
        let n2 = self.add(n2, dd);
        let d2 = self.add(dd, dd);
        let proven = scale >= 1 && terms.iter().all(|&(z, q)| q >= 0 && self.range(z).0 >= 0);
        if !proven {
            return (self.div(n2, d2), den);
        }
        let q_max = terms.iter().map(|t| t.1).max().unwrap_or(0) as i128;
        let top = (2 * q_max + scale as i128) / (2 * scale as i128);
        if top == 0 {
            return (self.c(0), den);
        }
        let bits = 128 - top.leading_zeros();
        self.div_steps(n2, d2, bits, top as i64)
            .map_or_else(|| (self.div(n2, d2), den), |q| (q, den))
    }

    /// [`Op::DivSteps`] of `n` by `d` in `bits` steps, its quotient proven
    /// at most `top < 2^bits` by the caller; `None` where a step's values
    /// (up to `d·2^bits`) would leave 62 bits.
    fn div_steps(&mut self, n: V, d: V, bits: u32, top: i64) -> Option<V> {
        let (rn, rd) = (self.range(n), self.range(d));
        if rn.0 < 0 || rd.0 < 1 || bits > 32 {
            return None;
        }
        if (rd.1 as i128) << bits >= 1i128 << 62 {
            return None;
        }
        let hi = top.min(div_range(rn, rd).1);
        Some(self.push(Op::DivSteps(n, d, bits), 0, hi as i128, None))
    }

    /// `min(a, b)`
    pub fn min(&mut self, a: V, b: V) -> V {
        let (ra, rb) = (self.range(a), self.range(b));
        if ra.1 <= rb.0 {
            return a;
        }
        if rb.1 <= ra.0 {
            return b;
        }
        let (a, b) = if self.konst(a).is_some() {
            (b, a)
        } else {
            (a, b)
        };
        self.push(
            Op::Min(a, b),
            ra.0.min(rb.0) as i128,
            ra.1.min(rb.1) as i128,
            None,
        )
    }

    /// `max(a, b)`
    pub fn max(&mut self, a: V, b: V) -> V {
        let (ra, rb) = (self.range(a), self.range(b));
        if ra.0 >= rb.1 {
            return a;
        }
        if rb.0 >= ra.1 {
            return b;
        }
        let (a, b) = if self.konst(a).is_some() {
            (b, a)
        } else {
            (a, b)
        };
        self.push(
            Op::Max(a, b),
            ra.0.max(rb.0) as i128,
            ra.1.max(rb.1) as i128,
            None,
        )
    }

    /// `clamp(a, lo, hi)`
    pub fn clamp(&mut self, a: V, lo: i64, hi: i64) -> V {
        let r = self.range(a);
        if lo <= r.0 && r.1 <= hi {
            return a;
        }
        if r.0 >= hi {
            return self.c(hi);
        }
        if r.1 <= lo {
            return self.c(lo);
        }
        if r.0 >= lo {
            let h = self.c(hi);
            return self.min(a, h);
        }
        if r.1 <= hi {
            let l = self.c(lo);
            return self.max(a, l);
        }
        self.push(Op::Clamp(a, lo, hi), lo as i128, hi as i128, None)
    }

    /// `1` if `a >= b` else `0`.
    pub fn ge(&mut self, a: V, b: V) -> V {
        let (ra, rb) = (self.range(a), self.range(b));
        if ra.0 >= rb.1 {
            return self.c(1);
        }
        if ra.1 < rb.0 {
            return self.c(0);
        }
        self.push(Op::Ge(a, b), 0, 1, None)
    }

    /// `a` where `c` (0 or 1) is 1, else `b`.
    pub fn select(&mut self, c: V, a: V, b: V) -> V {
        let rc = self.range(c);
        if rc.0 < 0 || rc.1 > 1 {
            self.fail(Unprovable::Selector {
                value: c,
                range: rc,
            });
        }
        match self.konst(c) {
            Some(1) => return a,
            Some(0) => return b,
            _ => {}
        }
        let (ra, rb) = (self.range(a), self.range(b));
        self.push(
            Op::Select(c, a, b),
            ra.0.min(rb.0) as i128,
            ra.1.max(rb.1) as i128,
            None,
        )
    }

    /// `a ^ b`, both proven non-negative.
    pub fn xor(&mut self, a: V, b: V) -> V {
        let (ra, rb) = (self.range(a), self.range(b));
        if ra.0 < 0 || rb.0 < 0 {
            let (value, range) = if ra.0 < 0 { (a, ra) } else { (b, rb) };
            self.fail(Unprovable::NegativeXor { value, range });
            return a;
        }
        if let (Some(x), Some(y)) = (self.konst(a), self.konst(b)) {
            return self.c(x ^ y);
        }
        let top = ra.1.max(rb.1);
        let hi = if top == 0 {
            0
        } else {
            (1i64 << (64 - top.leading_zeros())) - 1
        };
        self.push(Op::Xor(a, b), 0, hi as i128, None)
    }

    /// Whether `lo <= hi` is proven: the same value, disjoint intervals, or
    /// the `min` and `max` of the same pair.
    fn ordered(&self, lo: V, hi: V) -> bool {
        if lo == hi || self.range(lo).1 <= self.range(hi).0 {
            return true;
        }
        match (&self.p.ops[lo], &self.p.ops[hi]) {
            (Op::Min(a, b), Op::Max(c, d)) => (a, b) == (c, d) || (a, b) == (d, c),
            _ => false,
        }
    }

    /// `n0·one + (n1 − n0)·hi + (n2 − n1)·lo` ([`Op::Tri`]), with
    /// `0 <= lo <= hi <= one` proven.
    pub fn tri(&mut self, n: [V; 3], hi: V, lo: V, one: i64) -> V {
        let (rh, rl) = (self.range(hi), self.range(lo));
        if rl.0 < 0 || rh.1 > one || !self.ordered(lo, hi) {
            self.fail(Unprovable::Weights {
                hi: rh,
                lo: rl,
                one,
            });
            return n[0];
        }
        let n_lo = n.iter().map(|&v| self.range(v).0).min().unwrap_or(0);
        let n_hi = n.iter().map(|&v| self.range(v).1).max().unwrap_or(0);
        let (a, b) = (n_lo as i128 * one as i128, n_hi as i128 * one as i128);
        self.push(Op::Tri(n, hi, lo, one), a.min(b), a.max(b), None)
    }

    /// Adds a table; returns its number.
    pub fn table(&mut self, t: Table) -> usize {
        let (lo, hi) = t.ty.range();
        if let Some(&entry) = t.data.iter().find(|&&d| d < lo || d > hi) {
            self.fail(Unprovable::TableEntry {
                table: t.name.clone(),
                ty: t.ty,
                entry,
            });
        }
        self.p.tables.push(t);
        self.p.tables.len() - 1
    }

    /// Entry `i` of table `t`.
    pub fn load(&mut self, t: usize, i: V) -> V {
        let r = self.range(i);
        let len = self.p.tables[t].data.len();
        if r.0 < 0 || r.1 >= len as i64 {
            self.fail(Unprovable::TableIndex {
                table: self.p.tables[t].name.clone(),
                index: r,
                len,
            });
        }
        let d = &self.p.tables[t].data;
        let lo = *d.iter().min().unwrap_or(&0);
        let hi = *d.iter().max().unwrap_or(&0);
        let ty = self.p.tables[t].ty;
        self.push(Op::Load(t, i), lo as i128, hi as i128, Some(ty))
    }

    /// Finishes with `outputs`, each of which must fit its carrier.
    pub fn finish(mut self, outputs: Vec<(V, Ty)>) -> Result<Program, Unprovable> {
        for (output, &(v, ty)) in outputs.iter().enumerate() {
            let (lo, hi) = self.range(v);
            let (a, b) = ty.range();
            if lo < a || hi > b {
                self.fail(Unprovable::Output {
                    output,
                    range: (lo, hi),
                    ty,
                });
            }
        }
        if let Some(e) = self.err {
            return Err(e);
        }
        self.p.outputs = outputs.into_iter().map(|(v, _)| v).collect();
        Ok(self.p.without_dead_values())
    }
}

impl Op {
    /// The values it reads.
    pub fn operands(&self) -> Vec<V> {
        match *self {
            Op::Input(_) | Op::Const(_) => vec![],
            Op::Shr(a, _) | Op::Clamp(a, _, _) | Op::Load(_, a) | Op::AndC(a, _) => vec![a],
            Op::ShrV(a, b) => vec![a, b],
            Op::Add(a, b)
            | Op::Sub(a, b)
            | Op::Mul(a, b)
            | Op::Div(a, b)
            | Op::DivSteps(a, b, _)
            | Op::Min(a, b)
            | Op::Max(a, b)
            | Op::Ge(a, b) => vec![a, b],
            Op::Select(c, a, b) => vec![c, a, b],
            Op::Xor(a, b) => vec![a, b],
            Op::Tri(n, hi, lo, _) => vec![n[0], n[1], n[2], hi, lo],
        }
    }

    fn renumber(&self, m: &[V]) -> Op {
        match *self {
            Op::Input(k) => Op::Input(k),
            Op::Const(c) => Op::Const(c),
            Op::Add(a, b) => Op::Add(m[a], m[b]),
            Op::Sub(a, b) => Op::Sub(m[a], m[b]),
            Op::Mul(a, b) => Op::Mul(m[a], m[b]),
            Op::Shr(a, s) => Op::Shr(m[a], s),
            Op::ShrV(a, b) => Op::ShrV(m[a], m[b]),
            Op::AndC(a, c) => Op::AndC(m[a], c),
            Op::Div(a, b) => Op::Div(m[a], m[b]),
            Op::DivSteps(a, b, s) => Op::DivSteps(m[a], m[b], s),
            Op::Min(a, b) => Op::Min(m[a], m[b]),
            Op::Max(a, b) => Op::Max(m[a], m[b]),
            Op::Clamp(a, lo, hi) => Op::Clamp(m[a], lo, hi),
            Op::Ge(a, b) => Op::Ge(m[a], m[b]),
            Op::Select(c, a, b) => Op::Select(m[c], m[a], m[b]),
            Op::Load(t, i) => Op::Load(t, m[i]),
            Op::Xor(a, b) => Op::Xor(m[a], m[b]),
            Op::Tri(n, hi, lo, one) => Op::Tri(n.map(|x| m[x]), m[hi], m[lo], one),
        }
    }
}

impl Program {
    /// Evaluates into `out` using `vals` as scratch (resized once): the exact
    /// model of the generated code.
    pub fn eval_into(&self, inputs: &[i64], vals: &mut Vec<i64>, out: &mut [i64]) {
        vals.resize(self.ops.len(), 0);
        for k in 0..self.ops.len() {
            let x = match self.ops[k] {
                Op::Input(i) => inputs[i],
                Op::Const(c) => c,
                Op::Add(a, b) => vals[a] + vals[b],
                Op::Sub(a, b) => vals[a] - vals[b],
                Op::Mul(a, b) => vals[a] * vals[b],
                Op::Shr(a, s) => vals[a] >> s,
                Op::ShrV(a, b) => vals[a] >> vals[b],
                Op::AndC(a, m) => vals[a] & m,
                Op::Div(a, b) | Op::DivSteps(a, b, _) => vals[a] / vals[b],
                Op::Min(a, b) => vals[a].min(vals[b]),
                Op::Max(a, b) => vals[a].max(vals[b]),
                Op::Clamp(a, lo, hi) => vals[a].clamp(lo, hi),
                Op::Ge(a, b) => (vals[a] >= vals[b]) as i64,
                Op::Select(c, a, b) => {
                    let m = -vals[c];
                    (vals[a] & m) | (vals[b] & !m)
                }
                Op::Load(t, i) => self.tables[t].data[vals[i] as usize],
                Op::Xor(a, b) => vals[a] ^ vals[b],
                Op::Tri(n, hi, lo, one) => {
                    let (n0, n1, n2) = (vals[n[0]], vals[n[1]], vals[n[2]]);
                    n0 * one + (n1 - n0) * vals[hi] + (n2 - n1) * vals[lo]
                }
            };
            vals[k] = x;
        }
        for (o, &v) in out.iter_mut().zip(&self.outputs) {
            *o = vals[v];
        }
    }

    /// Counts the operations of one evaluation (constants and inputs are free).
    pub fn counts(&self) -> OpCounts {
        let mut c = OpCounts::default();
        for op in &self.ops {
            match op {
                Op::Input(_) | Op::Const(_) => {}
                Op::Add(..) | Op::Sub(..) => c.adds += 1,
                Op::Mul(..) => c.muls += 1,
                Op::Shr(..) | Op::ShrV(..) => c.shifts += 1,
                Op::AndC(..) => c.adds += 1,
                Op::Div(..) => c.divs += 1,
                Op::DivSteps(_, _, s) => {
                    c.div_steps.0 += 1;
                    c.div_steps.1 += s;
                }
                Op::Min(..) | Op::Max(..) | Op::Clamp(..) | Op::Ge(..) | Op::Select(..) => {
                    c.compares += 1
                }
                Op::Load(..) => c.reads += 1,
                Op::Xor(..) => c.adds += 1,
                // Two products per edge of the triangle and their sum.
                Op::Tri(n, ..) => {
                    let edges = if n[1] == n[2] { 1 } else { 2 };
                    c.muls += edges;
                    c.adds += 2 * edges;
                }
            }
        }
        c
    }

    /// The cost model behind `strategy = auto`: an estimate of the cycles
    /// of one evaluation on an 8-bit MCU without a divider (the AVR), from
    /// each operation and the width of its operands. Per operation, with
    /// `w` the widest operand's bytes: add, subtract, compare, select,
    /// mask: `w`; multiply: 2 for bytes, 20 for 16 bits, 50 wider; divide:
    /// 250 up to 16 bits, 650 wider; shift: `w` + 1 (+ 8 by a variable
    /// amount); table read: 4 + `w`; the triangle interpolation: its
    /// products and sums. An order of magnitude, for ranking strategies:
    /// `docs/benchmarks.md` has measured cycles.
    pub fn cost(&self) -> u64 {
        let w = |v: &V| {
            let (lo, hi) = self.ranges[*v];
            let m = lo.unsigned_abs().max(hi.unsigned_abs());
            match m {
                0..=0xff => 1u64,
                0x100..=0xffff => 2,
                0x1_0000..=0xffff_ffff => 4,
                _ => 8,
            }
        };
        let wide = |vs: &[&V]| vs.iter().map(|v| w(v)).max().unwrap_or(1);
        let mul = |b: u64| match b {
            1 => 2,
            2 => 20,
            _ => 50,
        };
        self.ops
            .iter()
            .map(|op| match op {
                Op::Input(_) | Op::Const(_) => 0,
                Op::Add(a, b)
                | Op::Sub(a, b)
                | Op::Min(a, b)
                | Op::Max(a, b)
                | Op::Ge(a, b)
                | Op::Xor(a, b) => wide(&[a, b]),
                Op::AndC(a, _) | Op::Clamp(a, ..) => w(a),
                Op::Select(c, a, b) => wide(&[c, a, b]),
                Op::Mul(a, b) => mul(wide(&[a, b])),
                Op::Div(a, b) => {
                    if wide(&[a, b]) <= 2 {
                        250
                    } else {
                        650
                    }
                }
                // Per step: a subtraction, a sign mask, a masked add back
                // and a shift, at the dividend's width.
                Op::DivSteps(a, b, s) => u64::from(*s) * (4 * wide(&[a, b]) + 2),
                Op::Shr(a, _) => w(a) + 1,
                Op::ShrV(a, b) => wide(&[a, b]) + 9,
                Op::Load(_, i) => 4 + w(i),
                Op::Tri(n, hi, lo, _) => {
                    let b = wide(&[&n[0], &n[1], &n[2], hi, lo]);
                    let edges = if n[1] == n[2] { 1 } else { 2 };
                    edges * (mul(b) + 2 * b)
                }
            })
            .sum()
    }

    /// The same program without the values no output depends on.
    fn without_dead_values(self) -> Program {
        let n = self.ops.len();
        let mut live = vec![false; n];
        for &o in &self.outputs {
            live[o] = true;
        }
        for k in (0..n).rev() {
            if live[k] {
                for a in self.ops[k].operands() {
                    live[a] = true;
                }
            }
        }
        let mut map = vec![0; n];
        let mut p = Program {
            ops: vec![],
            tys: vec![],
            ranges: vec![],
            tables: self.tables,
            outputs: vec![],
        };
        for k in 0..n {
            if live[k] {
                map[k] = p.ops.len();
                p.ops.push(self.ops[k].renumber(&map));
                p.tys.push(self.tys[k]);
                p.ranges.push(self.ranges[k]);
            }
        }
        p.outputs = self.outputs.iter().map(|&o| map[o]).collect();
        p
    }

    /// A bound on the magnitude of every partial sum of the [`Op::Tri`]
    /// `n0·one + (n1 − n0)·hi + (n2 − n1)·lo`, from the intervals alone: a
    /// type holding `±bound` computes it exactly, term by term.
    pub fn tri_term_bound(&self, n: [V; 3], hi: V, lo: V, one: i64) -> i64 {
        let r = &self.ranges;
        let big = n
            .iter()
            .map(|&x| r[x].0.abs().max(r[x].1.abs()))
            .max()
            .unwrap_or(0);
        big.saturating_mul(one + 2 * r[hi].1 + 2 * r[lo].1)
    }

    /// Bytes of all tables.
    pub fn table_bytes(&self) -> usize {
        self.tables.iter().map(Table::bytes).sum()
    }
}

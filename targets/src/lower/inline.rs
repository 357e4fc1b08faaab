//! The inline strategy: integer membership degrees, rule strengths and one
//! rounded division per output (none where Σ z is structurally constant).
//!
//! Degrees are integers on a scale `ONE` (1.0 = `ONE`):
//! - *exact* scale, when every breakpoint is an integer and the least common
//!   multiple `L` of the segment widths is small: `ONE = L`, and a degree is
//!   `(clamp(x, a, b) − a) · (L / (b − a))` with no rounding at all;
//! - *scaled*, otherwise: `ONE = 2¹⁵` and a degree is the multiply-shift
//!   `(t · K + C) >> S` of the clamped offset `t`, then clamped to `0..=ONE`.

use fuzzy_dsl::ir::{And, Controller, Shape};

use super::ops::{Builder, Failed, Op, Program, Ty, Unprovable, V};
use super::{LowerError, full_grid, strong_partition};

/// Largest exact degree scale.
const MAX_EXACT_ONE: i64 = 1 << 15;
/// The scaled mode's degree scale, as a power of two.
const SCALED_BITS: u32 = 15;

fn gcd(a: i64, b: i64) -> i64 {
    if b == 0 { a.abs() } else { gcd(b, a % b) }
}

fn is_int(x: f64) -> bool {
    x.fract() == 0.0 && x.abs() < (1i64 << 52) as f64
}

/// The exact degree scale of `c`, if it has one.
fn exact_one(c: &Controller) -> Option<i64> {
    let mut l: i64 = 1;
    for i in &c.inputs {
        for t in &i.terms {
            let bp = t.shape.breakpoints();
            if !bp.iter().all(|&x| is_int(x)) {
                return None;
            }
            for w in bp.windows(2) {
                let w = (w[1] - w[0]) as i64;
                if w > 0 {
                    l = l / gcd(l, w) * w;
                    if l > MAX_EXACT_ONE {
                        return None;
                    }
                }
            }
        }
    }
    Some(l)
}

pub(super) struct Deg<'a> {
    pub(super) b: &'a mut Builder,
    pub(super) x: V,
    /// The input's integer domain: `x` lies in it.
    pub(super) dom: (i64, i64),
    pub(super) one: i64,
    pub(super) exact: bool,
}

/// How far beyond its input's domain a breakpoint may lie and still be
/// lowered as written; a side reaching farther is lowered from its part
/// over the domain ([`Deg::far_rise`]), so that no constant saturates or
/// overflows.
const FAR: i64 = 1 << 31;

impl Deg<'_> {
    /// `one` for `x >= t`, 0 below (integer `x`).
    pub(super) fn step_up(&mut self, t: f64) -> V {
        let t = self.near(t.ceil());
        let xc = self.b.clamp(self.x, t - 1, t);
        let lo = self.b.c(t - 1);
        let d = self.b.sub(xc, lo);
        self.b.mulc(d, self.one)
    }

    /// `one` for `x <= t`, 0 above.
    pub(super) fn step_down(&mut self, t: f64) -> V {
        let t = self.near(t.floor());
        let xc = self.b.clamp(self.x, t, t + 1);
        let hi = self.b.c(t + 1);
        let d = self.b.sub(hi, xc);
        self.b.mulc(d, self.one)
    }

    /// Integer `t` moved to within [`FAR`] of the domain: the same step for
    /// every `x` in it.
    fn near(&self, t: f64) -> i64 {
        t.clamp((self.dom.0 - FAR) as f64, (self.dom.1 + FAR) as f64) as i64
    }

    /// Whether a side from `a` to `b` reaches farther than [`FAR`] beyond
    /// the domain.
    fn far(&self, a: f64, b: f64) -> bool {
        a < (self.dom.0 - FAR) as f64 || b > (self.dom.1 + FAR) as f64
    }

    /// `round((t + off) / w · one)` clamped to `0..=one`, for `t` in
    /// `0..=span` and `(t + off) / w` in `0..=1`: a side of width `w` seen
    /// over a stretch `span` of the domain. The shift follows `span`, not
    /// `w`, so the constants stay small however wide the side (the builder
    /// proves every value fits its type, as for any term).
    fn far_affine(&mut self, t: V, span: i64, w: f64, off: f64) -> V {
        let s = (((span + 1) as f64).log2().ceil() as u32) + 8;
        let unit = self.one as f64 * (1u64 << s) as f64;
        let k = (unit / w).round() as i64;
        let c = ((off / w) * unit + (1u64 << (s - 1)) as f64).round() as i64;
        let m = self.b.mulc(t, k);
        let m = self.b.addc(m, c);
        let d = self.b.shr(m, s);
        self.b.clamp(d, 0, self.one)
    }

    /// [`Self::rise`] for a side reaching far beyond the domain: over the
    /// domain the degree is `(x − a) / (b − a)`, taken from the domain's
    /// part of the side.
    fn far_rise(&mut self, a: f64, b: f64) -> V {
        let (lo, hi) = self.dom;
        if b <= lo as f64 {
            return self.b.c(self.one);
        }
        if a >= hi as f64 {
            return self.b.c(0);
        }
        let fa = a.floor().max(lo as f64) as i64;
        let cb = b.ceil().min(hi as f64) as i64;
        let xc = self.b.clamp(self.x, fa, cb);
        let base = self.b.c(fa);
        let t = self.b.sub(xc, base);
        self.far_affine(t, cb - fa, b - a, fa as f64 - a)
    }

    /// [`Self::fall`] for a side reaching far beyond the domain.
    fn far_fall(&mut self, b: f64, c: f64) -> V {
        let (lo, hi) = self.dom;
        if c <= lo as f64 {
            return self.b.c(0);
        }
        if b >= hi as f64 {
            return self.b.c(self.one);
        }
        let fb = b.floor().max(lo as f64) as i64;
        let cc = c.ceil().min(hi as f64) as i64;
        let xc = self.b.clamp(self.x, fb, cc);
        let top = self.b.c(cc);
        let t = self.b.sub(top, xc);
        self.far_affine(t, cc - fb, c - b, c - cc as f64)
    }

    /// 0 at `a`, `one` at `b` and beyond; 0 before `a`.
    pub(super) fn rise(&mut self, a: f64, b: f64) -> V {
        if a >= b {
            return self.step_up(b);
        }
        if self.exact {
            let (a, b) = (a as i64, b as i64);
            let xc = self.b.clamp(self.x, a, b);
            let lo = self.b.c(a);
            let t = self.b.sub(xc, lo);
            return self.b.mulc(t, self.one / (b - a));
        }
        if self.far(a, b) {
            return self.far_rise(a, b);
        }
        let (fa, cb) = (a.floor() as i64, b.ceil() as i64);
        let xc = self.b.clamp(self.x, fa, cb);
        let lo = self.b.c(fa);
        let t = self.b.sub(xc, lo);
        self.affine(t, b - a, fa as f64 - a)
    }

    /// `one` up to `b`, 0 at `c` and beyond.
    pub(super) fn fall(&mut self, b: f64, c: f64) -> V {
        if b >= c {
            return self.step_down(b);
        }
        if self.exact {
            let (b, c) = (b as i64, c as i64);
            let xc = self.b.clamp(self.x, b, c);
            let hi = self.b.c(c);
            let t = self.b.sub(hi, xc);
            return self.b.mulc(t, self.one / (c - b));
        }
        if self.far(b, c) {
            return self.far_fall(b, c);
        }
        let (fb, cc) = (b.floor() as i64, c.ceil() as i64);
        let xc = self.b.clamp(self.x, fb, cc);
        let hi = self.b.c(cc);
        let t = self.b.sub(hi, xc);
        self.affine(t, c - b, c - cc as f64)
    }

    /// `clamp(round((t + off) / w · one), 0, one)` by multiply-shift.
    fn affine(&mut self, t: V, w: f64, off: f64) -> V {
        // At most 62 bits of shift: a term wider than 2^54 units (which
        // no carrier spans) gets a scale of 0, and its error is measured.
        let s = ((w.log2().ceil().max(0.0) as u32) + 8).min(62);
        let scale = self.one as f64 * (1u64 << s) as f64 / w;
        let k = scale.round() as i64;
        let c = (off * scale + (1u64 << (s - 1)) as f64).round() as i64;
        let m = self.b.mulc(t, k);
        let m = self.b.addc(m, c);
        let d = self.b.shr(m, s);
        self.b.clamp(d, 0, self.one)
    }

    fn shape(&mut self, s: &Shape) -> V {
        match *s {
            Shape::Triangle { a, b, c } => {
                let r = self.rise(a, b);
                let f = self.fall(b, c);
                self.b.min(r, f)
            }
            Shape::Trapezoid { a, b, c, d } => {
                let r = self.rise(a, b);
                let f = self.fall(c, d);
                self.b.min(r, f)
            }
            Shape::Ramp { from, to } => {
                if from <= to {
                    self.rise(from, to)
                } else {
                    self.fall(to, from)
                }
            }
            Shape::Rectangle { a, b } => {
                let r = self.step_up(a);
                let f = self.step_down(b);
                self.b.min(r, f)
            }
        }
    }
}

/// Lowers `c` inline over the integer input domain `dom`; returns the
/// program and a description of its scales.
pub(super) fn lower(c: &Controller, dom: &[(i64, i64)]) -> Result<(Program, String), LowerError> {
    let exact = exact_one(c);
    let first = exact.map(|one| build(c, dom, one, true));
    match first {
        Some(Ok(p)) => Ok(p),
        _ => build(c, dom, 1 << SCALED_BITS, false)
            .map_err(|u| LowerError::unprovable(&output_names(c), *u)),
    }
}

fn build(
    c: &Controller,
    dom: &[(i64, i64)],
    one: i64,
    exact: bool,
) -> Result<(Program, String), Box<Failed>> {
    let mut b = Builder::new();
    let xs: Vec<V> = c
        .inputs
        .iter()
        .zip(dom)
        .enumerate()
        .map(|(k, (i, &(lo, hi)))| {
            b.during(format!("input `{}` (clamped to {lo}..={hi})", i.name));
            let x = b.input(k, i.carrier.into());
            b.clamp(x, lo, hi)
        })
        .collect();
    let mut degs: Vec<Vec<Option<V>>> =
        c.inputs.iter().map(|i| vec![None; i.terms.len()]).collect();
    let nmax = c
        .rules
        .iter()
        .map(|r| r.antecedent.len())
        .max()
        .unwrap_or(0) as u32;
    let product_exact = exact && c.and == And::Product;
    let z_one = if product_exact {
        one.checked_pow(nmax).ok_or_else(|| {
            Box::new(Failed {
                why: Unprovable::Power {
                    base: one,
                    exp: nmax,
                },
                during: Some(format!(
                    "the product AND of {nmax} degrees on the scale {one} (the longest rule)"
                )),
            })
        })?
    } else {
        one
    };
    let mut zs = Vec::with_capacity(c.rules.len());
    for (ri, r) in c.rules.iter().enumerate() {
        let mut z: Option<V> = None;
        for &(i, t) in &r.antecedent {
            let d = match degs[i][t] {
                Some(d) => d,
                None => {
                    let input = &c.inputs[i];
                    b.during(format!(
                        "the degree of term `{}` of input `{}` ({} over {}..={})",
                        input.terms[t].name,
                        input.name,
                        shape_words(&input.terms[t].shape),
                        dom[i].0,
                        dom[i].1
                    ));
                    let mut dg = Deg {
                        b: &mut b,
                        x: xs[i],
                        dom: dom[i],
                        one,
                        exact,
                    };
                    let d = dg.shape(&c.inputs[i].terms[t].shape);
                    degs[i][t] = Some(d);
                    d
                }
            };
            b.during(format!(
                "the strength of rule {} ({})",
                ri + 1,
                rule_words(c, r)
            ));
            z = Some(match (z, c.and) {
                (None, _) => d,
                (Some(z), And::Min) => b.min(z, d),
                (Some(z), And::Product) if product_exact => b.mul(z, d),
                (Some(z), And::Product) => {
                    let m = b.mul(z, d);
                    let m = b.addc(m, one / 2);
                    b.shr(m, SCALED_BITS)
                }
            });
        }
        let z = match (z, c.and) {
            (None, And::Min) => b.c(0),
            (None, And::Product) => b.c(z_one),
            (Some(z), And::Product) if product_exact => {
                let pad = one.pow(nmax - r.antecedent.len() as u32);
                b.mulc(z, pad)
            }
            (Some(z), _) => z,
        };
        zs.push(z);
    }
    let strong = c.inputs.iter().all(strong_partition);
    let mut outs = Vec::with_capacity(c.outputs.len());
    let mut notes = Vec::new();
    for (o, out) in c.outputs.iter().enumerate() {
        // The terms of (10), grouped as the float program groups them; an
        // output's Σ z shared with another is one value (value numbering).
        let rules = crate::float::singletons_of(c, o);
        b.during(format!(
            "the weighted average of output `{}` ({} rules)",
            out.name,
            rules.len()
        ));
        let def = out.default.round() as i64;
        if rules.is_empty() {
            let v = b.c(def);
            outs.push((v, out.carrier.into()));
            continue;
        }
        let smin = rules.iter().map(|r| r.1).fold(f64::INFINITY, f64::min);
        let smax = rules.iter().map(|r| r.1).fold(f64::NEG_INFINITY, f64::max);
        let base = smin.floor();
        let fbits: u32 = if rules.iter().all(|r| is_int(r.1)) {
            0
        } else {
            8
        };
        let terms: Vec<(V, i64)> = rules
            .iter()
            .map(|&(k, s)| (zs[k], ((s - base) * (1u64 << fbits) as f64).round() as i64))
            .collect();
        let base = base as i64;
        let grid = full_grid(c, o, true);
        let y = if c.and == And::Product && strong && grid {
            let mut num = b.c(0);
            for &(z, q) in &terms {
                let t = b.mulc(z, q);
                num = b.add(num, t);
            }
            // Σ z = ONE^n everywhere: round(num / d) by shift or multiply-shift.
            let d = z_one << fbits;
            notes.push(format!("{}: Σz = {z_one} constant, no division", out.name));
            let n = b.addc(num, d / 2);
            let q = div_const(&mut b, n, d);
            b.addc(q, base)
        } else {
            // The quotient is the weighted average of the singletons'
            // offsets: in their range, so a few steps of restoring division.
            let (q, den) = b.weighted_average(&terms, 1 << fbits);
            let how = division_words(&b, q);
            let y = b.addc(q, base);
            if strong && full_grid(c, o, false) {
                notes.push(format!("{}: Σz > 0 everywhere, {how}", out.name));
                y
            } else {
                notes.push(format!("{}: {how}, default where Σz = 0", out.name));
                let zero = b.c(0);
                let is_zero = b.ge(zero, den);
                let dv = b.c(def);
                b.select(is_zero, dv, y)
            }
        };
        let lo = (smin.min(out.default)).floor() as i64;
        let hi = (smax.max(out.default)).ceil() as i64;
        let y = b.clamp(y, lo, hi);
        outs.push((y, out.carrier.into()));
    }
    let ty: Vec<Ty> = outs.iter().map(|o| o.1).collect();
    let _ = ty;
    let p = b.finish_in_context(outs)?;
    let mode = if exact {
        format!("exact degrees on the scale ONE = {one}")
    } else {
        format!("degrees on the scale ONE = 2^{SCALED_BITS} by multiply-shift")
    };
    let and = match c.and {
        And::Min => "min AND",
        And::Product => "product AND",
    };
    Ok((p, format!("inline: {mode}, {and}; {}", notes.join("; "))))
}

/// How the weighted average's quotient `q` is computed, in words.
fn division_words(b: &Builder, q: V) -> String {
    match b.op(q) {
        Op::DivSteps(_, _, bits) => {
            format!("one division by {bits} steps of restoring division (quotient in 0..2^{bits})")
        }
        Op::Div(..) => "one division".into(),
        _ => "no division (the quotient is constant)".into(),
    }
}

/// A shape as written: `tri(0, 10, 20)`.
fn shape_words(s: &Shape) -> String {
    match *s {
        Shape::Triangle { a, b, c } => format!("tri({a:?}, {b:?}, {c:?})"),
        Shape::Trapezoid { a, b, c, d } => format!("trap({a:?}, {b:?}, {c:?}, {d:?})"),
        Shape::Ramp { from, to } => format!("ramp({from:?}, {to:?})"),
        Shape::Rectangle { a, b } => format!("rect({a:?}, {b:?})"),
    }
}

/// A rule as written: `if x is A and y is B then z is C`.
pub(crate) fn rule_words(c: &Controller, r: &fuzzy_dsl::ir::Rule) -> String {
    let cond: Vec<String> = r
        .antecedent
        .iter()
        .map(|&(i, t)| format!("{} is {}", c.inputs[i].name, c.inputs[i].terms[t].name))
        .collect();
    let then: Vec<String> = r
        .consequent
        .iter()
        .map(|&(o, s)| format!("{} is {}", c.outputs[o].name, c.outputs[o].terms[s].name))
        .collect();
    format!("`if {} then {}`", cond.join(" and "), then.join(", "))
}

/// `floor(n / d)` for `n >= 0` and a constant `d > 0`: a shift when `d` is a
/// power of two, else a multiply-shift proven exact over `n`'s range
/// (Granlund–Montgomery), else a division by the constant.
fn div_const(b: &mut Builder, n: V, d: i64) -> V {
    if d.count_ones() == 1 {
        return b.shr(n, d.trailing_zeros());
    }
    let hi = b.range(n).1.max(1) as u128;
    let nbits = 128 - hi.leading_zeros();
    let l = 64 - (d as u64 - 1).leading_zeros();
    let sh = nbits + l;
    let m = (1u128 << sh).div_ceil(d as u128);
    if sh < 63 && m * hi < (1u128 << 62) {
        let p = b.mulc(n, m as i64);
        b.shr(p, sh)
    } else {
        let dv = b.c(d);
        b.div(n, dv)
    }
}

/// The names of `c`'s outputs, in order.
fn output_names(c: &Controller) -> Vec<&str> {
    c.outputs.iter().map(|o| o.name.as_str()).collect()
}

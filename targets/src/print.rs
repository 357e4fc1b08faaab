//! What the fixed-point back ends share: one walk over a plan's program and
//! one text of what the generated code promises.
//!
//! [`body`] visits the program in evaluation order and decides everything
//! but syntax: every value that is not a constant becomes one named local
//! (constants are written where they are used), of the type [`Locals`]
//! gives it, and a table read names its table. A back end implements
//! [`Syntax`], one method per kind of operation, and prints only how that
//! operation is written in its language.
//!
//! [`facts`] is the documentation both back ends print in front of the
//! evaluation: strategy, error bound, sizes and cost (counted from the
//! program), and what holds of its timing (from the operations it has).

use crate::lower::ops::V;
use crate::lower::{Bound, Method, Op, Plan, Program, Rounding, Table, Ty};

/// How a back end stores the values of a program.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Locals {
    /// In the 32-bit word where a value fits it (`i32`), else its proven
    /// type: no extensions between operations on 32-bit MCUs and hosts.
    Word,
    /// In the narrowest `<stdint.h>` type of its interval, bytes where they
    /// fit: what an 8-bit MCU computes fastest.
    Narrowest,
}

impl Locals {
    /// The type of a value of proven type `ty` and interval `r`.
    fn ty(self, ty: Ty, r: (i64, i64)) -> Ty {
        match self {
            Locals::Word => match ty {
                Ty::U8 | Ty::I8 | Ty::U16 | Ty::I16 => Ty::I32,
                t => t,
            },
            Locals::Narrowest => narrowest(r),
        }
    }
}

/// The narrowest type (bytes first, then 16, 32 and 64 bits) holding `r`.
pub(crate) fn narrowest(r: (i64, i64)) -> Ty {
    [Ty::U8, Ty::I8, Ty::I16, Ty::U16, Ty::I32, Ty::U32]
        .into_iter()
        .find(|t| within(r, *t))
        .unwrap_or(Ty::I64)
}

/// Whether `t` holds every value of `r`.
pub(crate) fn within(r: (i64, i64), t: Ty) -> bool {
    let (a, b) = t.range();
    a <= r.0 && r.1 <= b
}

/// The program with the type of each of its locals.
pub(crate) struct Walk<'a> {
    /// The program.
    pub p: &'a Program,
    tys: Vec<Ty>,
}

impl<'a> Walk<'a> {
    /// The walk of `p` with locals stored as `locals` says.
    pub(crate) fn new(p: &'a Program, locals: Locals) -> Walk<'a> {
        let tys = p
            .tys
            .iter()
            .zip(&p.ranges)
            .map(|(&t, &r)| locals.ty(t, r))
            .collect();
        Walk { p, tys }
    }

    /// The type of the local holding `v`.
    pub(crate) fn ty(&self, v: V) -> Ty {
        self.tys[v]
    }

    /// The proven interval of `v`.
    pub(crate) fn range(&self, v: V) -> (i64, i64) {
        self.p.ranges[v]
    }

    /// The value of `v` if it is a constant (written as a literal, not a
    /// local).
    pub(crate) fn konst(&self, v: V) -> Option<i64> {
        match self.p.ops[v] {
            Op::Const(c) => Some(c),
            _ => None,
        }
    }
}

/// The syntax of each operation in one language. `k` is the value being
/// defined; operands are earlier values, locals or (see [`Walk::konst`])
/// constants.
pub(crate) trait Syntax {
    /// An expression.
    type Expr;
    /// Input number `input`.
    fn input(&mut self, w: &Walk, k: V, input: usize) -> Self::Expr;
    /// `a + b`
    fn add(&mut self, w: &Walk, k: V, a: V, b: V) -> Self::Expr;
    /// `a - b`
    fn sub(&mut self, w: &Walk, k: V, a: V, b: V) -> Self::Expr;
    /// `a * b`
    fn mul(&mut self, w: &Walk, k: V, a: V, b: V) -> Self::Expr;
    /// `a >> s`, arithmetic.
    fn shr(&mut self, w: &Walk, k: V, a: V, s: u32) -> Self::Expr;
    /// `a >> b`, `b` proven in `0..16`.
    fn shr_var(&mut self, w: &Walk, k: V, a: V, b: V) -> Self::Expr;
    /// `a & m`, `m >= 0`.
    fn and_const(&mut self, w: &Walk, k: V, a: V, m: i64) -> Self::Expr;
    /// `a / b`, `a >= 0` and `b > 0` proven.
    fn div(&mut self, w: &Walk, k: V, a: V, b: V) -> Self::Expr;
    /// [`Op::DivSteps`]: `n / d` by `bits` steps of restoring division,
    /// `0 <= n < d·2^bits` and `d >= 1` proven.
    fn div_steps(&mut self, w: &Walk, k: V, n: V, d: V, bits: u32) -> Self::Expr;
    /// `min(a, b)`
    fn min(&mut self, w: &Walk, k: V, a: V, b: V) -> Self::Expr;
    /// `max(a, b)`
    fn max(&mut self, w: &Walk, k: V, a: V, b: V) -> Self::Expr;
    /// `clamp(a, lo, hi)`
    fn clamp(&mut self, w: &Walk, k: V, a: V, lo: i64, hi: i64) -> Self::Expr;
    /// `1` if `a >= b` else `0`.
    fn ge(&mut self, w: &Walk, k: V, a: V, b: V) -> Self::Expr;
    /// `a` where `c` is 1, `b` where it is 0.
    fn select(&mut self, w: &Walk, k: V, c: V, a: V, b: V) -> Self::Expr;
    /// Entry `i` of `table`, `i` proven in bounds.
    fn load(&mut self, w: &Walk, k: V, table: &Table, i: V) -> Self::Expr;
    /// `a ^ b`, both non-negative.
    fn xor(&mut self, w: &Walk, k: V, a: V, b: V) -> Self::Expr;
    /// [`Op::Tri`]: `n0·one + (n1 − n0)·hi + (n2 − n1)·lo`.
    fn tri(&mut self, w: &Walk, k: V, n: [V; 3], hi: V, lo: V, one: i64) -> Self::Expr;
    /// Defines the local holding `k`, of type [`Walk::ty`], as `e`.
    fn local(&mut self, w: &Walk, k: V, e: Self::Expr);
}

/// Prints the program of `w` through `s`: one local per value that is not a
/// constant, in evaluation order.
pub(crate) fn body<S: Syntax>(w: &Walk, s: &mut S) {
    for (k, op) in w.p.ops.iter().enumerate() {
        let e = match *op {
            Op::Const(_) => continue,
            Op::Input(i) => s.input(w, k, i),
            Op::Add(a, b) => s.add(w, k, a, b),
            Op::Sub(a, b) => s.sub(w, k, a, b),
            Op::Mul(a, b) => s.mul(w, k, a, b),
            Op::Shr(a, sh) => s.shr(w, k, a, sh),
            Op::ShrV(a, b) => s.shr_var(w, k, a, b),
            Op::AndC(a, m) => s.and_const(w, k, a, m),
            Op::Div(a, b) => s.div(w, k, a, b),
            Op::DivSteps(a, b, bits) => s.div_steps(w, k, a, b, bits),
            Op::Min(a, b) => s.min(w, k, a, b),
            Op::Max(a, b) => s.max(w, k, a, b),
            Op::Clamp(a, lo, hi) => s.clamp(w, k, a, lo, hi),
            Op::Ge(a, b) => s.ge(w, k, a, b),
            Op::Select(c, a, b) => s.select(w, k, c, a, b),
            Op::Load(t, i) => s.load(w, k, &w.p.tables[t], i),
            Op::Xor(a, b) => s.xor(w, k, a, b),
            Op::Tri(n, hi, lo, one) => s.tri(w, k, n, hi, lo, one),
        };
        s.local(w, k, e);
    }
}

/// A back end, for what it says of its code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Target {
    /// `rust_fixed`: 32-bit MCUs and hosts.
    Rust,
    /// `rust_fixed` on 16-bit targets (AVR): narrowest locals, sign masks.
    Rust16,
    /// `c`: 8-bit MCUs first.
    C,
}

/// The library routines a division in `width` compiles to on the targets
/// without a hardware divider, as `(compiler and target, routine)`.
pub(crate) fn division_routines(target: Target, width: Ty) -> Vec<(&'static str, &'static str)> {
    let wide = width.bytes() > 4;
    match target {
        Target::Rust if wide => vec![("thumbv6m", "__aeabi_uldivmod")],
        Target::Rust => vec![("thumbv6m", "__aeabi_uidiv")],
        Target::Rust16 => vec![(
            "avr",
            match width {
                Ty::U8 | Ty::I8 | Ty::U16 | Ty::I16 => "__udivmodhi4",
                Ty::U32 | Ty::I32 => "__udivmodsi4",
                Ty::I64 => "__udivmoddi4",
            },
        )],
        Target::C => {
            let avr = match width {
                Ty::U8 | Ty::I8 | Ty::U16 | Ty::I16 => "__udivmodhi4",
                Ty::U32 | Ty::I32 => "__udivmodsi4",
                Ty::I64 => "__divdi3",
            };
            let m0 = if wide {
                "__aeabi_ldivmod"
            } else {
                "__aeabi_uidiv"
            };
            vec![("avr-gcc", avr), ("Cortex-M0", m0)]
        }
    }
}

/// What holds of the timing of code with `divisions` divisions whose
/// library routines (see [`division_routines`]) are `routines`, and
/// `restoring` divisions by steps of restoring division ([`Op::DivSteps`]):
/// constant time only without a library division.
pub(crate) fn timing(
    target: Target,
    routines: &[(&'static str, &'static str)],
    divisions: usize,
    restoring: usize,
) -> Timing {
    if divisions == 0 {
        let what = if restoring == 0 {
            "No branch on data and no division in this source.".to_string()
        } else {
            let (s, are) = if restoring == 1 {
                ("", "is")
            } else {
                ("s", "are")
            };
            format!(
                "No branch on data and no library call: its {restoring} division{s} {are} a \
                 fixed number of steps of restoring division (a weighted average lies within \
                 its singletons, which bounds the quotient's bits), the same operations for \
                 every input."
            )
        };
        let text = match target {
            Target::C => format!(
                "{what} Compiled by avr-gcc -Os for the ATmega328P it runs in constant time (the \
                 same cycle count for every input, checked in simavr)."
            ),
            Target::Rust16 => format!(
                "{what} Its locals take the narrowest types that hold their ranges and \
                 min, max, clamp and >= are sign masks: built for the ATmega328P (avr-none), \
                 the paper's controller \
                 (examples/p3dx.fz) runs in constant time with either strategy (the same \
                 cycle count for every input, checked in simavr)."
            ),
            Target::Rust => format!(
                "{what} On Cortex-M3 (thumbv7m) it runs in constant time (the same instruction \
                 count for every input, checked under qemu); on Cortex-M0 (thumbv6m) the \
                 compiler turns some min/max into branches, so its count varies by a few \
                 instructions: not constant time there."
            ),
        };
        return Timing {
            constant: true,
            text,
        };
    }
    let mut names: Vec<String> = vec![];
    for &(on, r) in routines {
        let n = format!("{on}: `{r}`");
        if !names.contains(&n) {
            names.push(n);
        }
    }
    let s = if divisions == 1 { "" } else { "s" };
    Timing {
        constant: false,
        text: format!(
            "Not constant time: the code has no branch, but its {divisions} division{s} \
             compile{} to a library call on targets without a hardware divider ({}), which \
             branches on data.",
            if divisions == 1 { "s" } else { "" },
            names.join("; ")
        ),
    }
}

/// What the generated code says of its time.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Timing {
    /// Whether it says constant time.
    pub constant: bool,
    /// The sentence.
    pub text: String,
}

/// How a bound is qualified: "proven" only when every input was evaluated.
pub(crate) fn qualifier(b: &Bound) -> &'static str {
    match b.method {
        Method::Exhaustive => "proven",
        Method::Proven { .. } => "proven by interval evaluation, an upper bound",
        Method::Sampled { .. } => "sampled, a lower bound on the true maximum",
        Method::None => "not measured",
    }
}

/// The claim on one output of error `e`, for a field's docs.
pub(crate) fn field_bound(b: &Bound, e: f64) -> String {
    match b.method {
        Method::None => "error not measured".into(),
        _ => format!(
            "within {e:.3} of the reference interpreter ({})",
            qualifier(b)
        ),
    }
}

/// The paragraphs every fixed-point back end prints before its evaluation:
/// strategy, error bound, sizes and cost from the program, and `timing`.
pub(crate) fn facts(plan: &Plan, timing: &Timing) -> Vec<String> {
    let strategy = plan.strategy.name();
    let b = &plan.bound;
    let heading = match b.method {
        Method::Exhaustive => format!(
            "Worst-case error against the reference interpreter, proven ({}, {} points).",
            b.method, b.points
        ),
        // The method says what is proven and the largest error seen.
        Method::Proven { .. } => format!(
            "Error against the reference interpreter, an upper bound for every integer input, {}.",
            b.method
        ),
        // The method says "a lower bound on the true maximum".
        Method::Sampled { .. } => format!(
            "Largest error against the reference interpreter, {}.",
            b.method
        ),
        Method::None => "Error against the reference interpreter: not measured.".into(),
    };
    let mut errors = heading;
    for (k, (o, e)) in plan.outputs.iter().zip(&b.errors).enumerate() {
        match &b.method {
            Method::Proven { seen, .. } => errors.push_str(&format!(
                "\n- `{}`: at most {:.3} (the largest seen {:.3}, at {:?}; tolerance {})",
                o.name,
                e.max,
                seen.get(k).copied().unwrap_or(f64::NAN),
                e.at,
                fuzzy_dsl::Num(o.tolerance)
            )),
            _ => errors.push_str(&format!(
                "\n- `{}`: {:.3} (at {:?}; tolerance {})",
                o.name,
                e.max,
                e.at,
                fuzzy_dsl::Num(o.tolerance)
            )),
        }
    }
    match &b.rounding {
        Some(Rounding::Proven { max, .. }) => {
            errors.push_str(
                "\n\nRounding a real input to its code moves the reference by at most \
                 (proven by interval evaluation over every code's cell):",
            );
            for (o, r) in plan.outputs.iter().zip(max) {
                errors.push_str(&format!("\n- `{}`: {r:.3}", o.name));
            }
            errors.push_str(if b.method.is_proof() {
                "\n\nSo for every real input in the input box, encoded as above, the decoded \
                 output is within the sum of the two of the reference interpreter:"
            } else {
                "\n\nThe sum of the two, the first sampled (so no proof for every real \
                 input):"
            });
            for ((o, e), r) in plan.outputs.iter().zip(&b.errors).zip(max) {
                errors.push_str(&format!("\n- `{}`: {:.3}", o.name, e.max + r));
            }
        }
        Some(Rounding::Unproven(why)) => errors.push_str(&format!(
            "\n\nThe effect of rounding a real input to its code is not bounded: {why}."
        )),
        None => {}
    }
    let p = &plan.program;
    let mut paras = vec![format!("Strategy: {strategy} ({}).", plan.summary)];
    paras.extend(encodings(plan));
    paras.extend([
        errors,
        format!(
            "Tables: {} bytes. Per evaluation: {}.",
            p.table_bytes(),
            p.counts()
        ),
        timing.text.clone(),
    ]);
    paras
}

/// Whether every variable's code is its value.
pub(crate) fn identity_codes(plan: &Plan) -> bool {
    plan.inputs.iter().all(|i| i.encoding.is_identity())
        && plan.outputs.iter().all(|o| o.encoding.is_identity())
}

/// "in their declared units" or "as integer codes", for the structs' docs.
pub(crate) fn units_phrase(plan: &Plan) -> &'static str {
    if identity_codes(plan) {
        "in their declared units"
    } else {
        "as integer codes (see the evaluator's docs for the encoding)"
    }
}

/// The paragraph on how values become codes and back, unless every code is
/// its value.
fn encodings(plan: &Plan) -> Option<String> {
    if identity_codes(plan) {
        return None;
    }
    let n = |v: f64| fuzzy_dsl::Num(v).to_string();
    let mut t = String::from(
        "Integer codes: each variable is carried as an integer code, value = offset + scale · code \
         (errors above and below are in the variables' own units, their inputs in codes).",
    );
    for i in &plan.inputs {
        let e = &i.encoding;
        t.push_str(&format!(
            "\n- input `{}`: {} codes {} ..= {} for {} ..= {}; code = round((x - {}) / {}), \
             clamped to {} ..= {}",
            i.name,
            i.carrier.name(),
            i.lo,
            i.hi,
            n(e.decode(i.lo as f64)),
            n(e.decode(i.hi as f64)),
            n(e.offset),
            n(e.scale),
            i.lo,
            i.hi
        ));
    }
    for o in &plan.outputs {
        let e = &o.encoding;
        t.push_str(&format!(
            "\n- output `{}`: {}; value = {} + {} · code",
            o.name,
            o.carrier.name(),
            n(e.offset),
            n(e.scale)
        ));
    }
    Some(t)
}

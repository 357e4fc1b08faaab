//! The float program: a checked controller lowered once into straight-line
//! float code, pure data, that [`crate::rust_float`] prints and
//! [`FloatProgram::eval`] interprets.
//!
//! Both read the same [`Let`] bindings and the same [`Expr`] trees, and both
//! apply the same IEEE operations to them in the same order: `+ − × ÷`
//! (never fused), comparisons, and [`min`]/[`max`] written as a comparison
//! and a choice (so a NaN or a signed zero gives one answer, not the
//! either-operand latitude of `f32::min`). Every constant is held in `f64` and
//! rounded once, by [`Real::round`], whether it is printed or used. So the
//! generated `eval` and [`FloatProgram::eval`] agree bit for bit; the test
//! `float_equal` in the test crate holds them to it.
//!
//! What the program computes, for a controller with inputs `x_k`:
//!
//! 1. each input clamped to its range, `min(max(x, lo), hi)` (a NaN input
//!    is taken as `lo`);
//! 2. the degree of every term used by a rule, each side of a term as
//!    `(x − a)·(1/(b − a))` with the reciprocal folded in at build time, a
//!    vertical side as a step;
//! 3. each rule's strength `zᵢ`, the min or product of its degrees (11);
//! 4. each output `Σ zᵢSᵢ / Σ zᵢ` (10) over the rules that name it, with one
//!    reciprocal `1 / Σ zᵢ` per distinct rule set ([`sums`]), or its default
//!    where `Σ zᵢ` is not positive (no rule fires).

use std::ops::{Add, Div, Mul, Sub};

use fuzzy_dsl::ir::{And, Controller, Shape};

use crate::names;

/// A float type a [`FloatProgram`] can run in: `f32` or `f64`.
pub trait Real:
    Copy
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + std::fmt::Debug
{
    /// The constant `v` in this type: rounded to nearest (`v as f32`). The
    /// printer writes exactly this value, so the compiled literal is it.
    fn round(v: f64) -> Self;
}

impl Real for f32 {
    fn round(v: f64) -> Self {
        v as f32
    }
}

impl Real for f64 {
    fn round(v: f64) -> Self {
        v
    }
}

/// The smaller of `a` and `b`: `a` if `a < b`, else `b` (so `b` when they
/// compare equal or either is NaN). The generated code's `min` is this.
pub fn min<T: Real>(a: T, b: T) -> T {
    if a < b { a } else { b }
}

/// The larger of `a` and `b`: `a` if `a > b`, else `b` (so `b` when they
/// compare equal or either is NaN). The generated code's `max` is this.
pub fn max<T: Real>(a: T, b: T) -> T {
    if a > b { a } else { b }
}

/// A binary operation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BinOp {
    /// `a + b`.
    Add,
    /// `a − b`.
    Sub,
    /// `a · b`.
    Mul,
    /// `a / b`.
    Div,
    /// [`min`]`(a, b)`.
    Min,
    /// [`max`]`(a, b)`.
    Max,
}

/// A comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CmpOp {
    /// `a < b`.
    Lt,
    /// `a <= b`.
    Le,
    /// `a > b`.
    Gt,
    /// `a >= b`.
    Ge,
}

/// A condition of a [`Expr::Select`].
#[derive(Debug, Clone, PartialEq)]
pub enum Cond {
    /// A comparison of two values (false if either is NaN).
    Cmp(CmpOp, Expr, Expr),
    /// Both conditions (the second is evaluated only if the first holds;
    /// neither has side effects).
    And(Box<Cond>, Box<Cond>),
}

/// A float expression over the inputs and earlier bindings.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// Input `k`, as given (before clamping).
    Input(usize),
    /// The value of binding `i` of [`FloatProgram::lets`] (an earlier one).
    Var(usize),
    /// A constant, rounded by [`Real::round`] where it is used or printed.
    Const(f64),
    /// A binary operation.
    Bin(BinOp, Box<Expr>, Box<Expr>),
    /// `if cond { then } else { other }`.
    Select(Box<Cond>, Box<Expr>, Box<Expr>),
}

impl Expr {
    fn bin(op: BinOp, a: Expr, b: Expr) -> Expr {
        Expr::Bin(op, Box::new(a), Box::new(b))
    }

    fn select(cond: Cond, then: Expr, other: Expr) -> Expr {
        Expr::Select(Box::new(cond), Box::new(then), Box::new(other))
    }

    fn eval<T: Real>(&self, inputs: &[T], vars: &[T]) -> T {
        match self {
            Expr::Input(k) => inputs.get(*k).copied().unwrap_or(T::round(0.0)),
            Expr::Var(i) => vars[*i],
            Expr::Const(v) => T::round(*v),
            Expr::Bin(op, a, b) => {
                let (a, b) = (a.eval(inputs, vars), b.eval(inputs, vars));
                match op {
                    BinOp::Add => a + b,
                    BinOp::Sub => a - b,
                    BinOp::Mul => a * b,
                    BinOp::Div => a / b,
                    BinOp::Min => min(a, b),
                    BinOp::Max => max(a, b),
                }
            }
            Expr::Select(cond, then, other) => {
                if cond.eval(inputs, vars) {
                    then.eval(inputs, vars)
                } else {
                    other.eval(inputs, vars)
                }
            }
        }
    }

    /// Calls `f` on every variable this expression reads.
    fn vars(&self, f: &mut impl FnMut(usize)) {
        match self {
            Expr::Input(_) | Expr::Const(_) => {}
            Expr::Var(i) => f(*i),
            Expr::Bin(_, a, b) => {
                a.vars(f);
                b.vars(f);
            }
            Expr::Select(c, a, b) => {
                c.vars(f);
                a.vars(f);
                b.vars(f);
            }
        }
    }

    fn renumber(&mut self, map: &[usize]) {
        match self {
            Expr::Input(_) | Expr::Const(_) => {}
            Expr::Var(i) => *i = map[*i],
            Expr::Bin(_, a, b) => {
                a.renumber(map);
                b.renumber(map);
            }
            Expr::Select(c, a, b) => {
                c.renumber(map);
                a.renumber(map);
                b.renumber(map);
            }
        }
    }

    fn count(&self, cost: &mut Cost) {
        match self {
            Expr::Input(_) | Expr::Var(_) | Expr::Const(_) => {}
            Expr::Bin(op, a, b) => {
                cost.ops += 1;
                cost.divisions += usize::from(*op == BinOp::Div);
                a.count(cost);
                b.count(cost);
            }
            Expr::Select(c, a, b) => {
                c.count(cost);
                a.count(cost);
                b.count(cost);
            }
        }
    }
}

impl Cond {
    fn eval<T: Real>(&self, inputs: &[T], vars: &[T]) -> bool {
        match self {
            Cond::Cmp(op, a, b) => {
                let (a, b) = (a.eval(inputs, vars), b.eval(inputs, vars));
                match op {
                    CmpOp::Lt => a < b,
                    CmpOp::Le => a <= b,
                    CmpOp::Gt => a > b,
                    CmpOp::Ge => a >= b,
                }
            }
            Cond::And(a, b) => a.eval(inputs, vars) && b.eval(inputs, vars),
        }
    }

    fn vars(&self, f: &mut impl FnMut(usize)) {
        match self {
            Cond::Cmp(_, a, b) => {
                a.vars(f);
                b.vars(f);
            }
            Cond::And(a, b) => {
                a.vars(f);
                b.vars(f);
            }
        }
    }

    fn renumber(&mut self, map: &[usize]) {
        match self {
            Cond::Cmp(_, a, b) => {
                a.renumber(map);
                b.renumber(map);
            }
            Cond::And(a, b) => {
                a.renumber(map);
                b.renumber(map);
            }
        }
    }

    fn count(&self, cost: &mut Cost) {
        match self {
            Cond::Cmp(_, a, b) => {
                cost.ops += 1;
                a.count(cost);
                b.count(cost);
            }
            Cond::And(a, b) => {
                a.count(cost);
                b.count(cost);
            }
        }
    }
}

/// What a binding holds, for names and docs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Role {
    /// Input `k`, clamped to its range.
    Clamped(usize),
    /// The degree of term `term` of input `input`.
    Degree {
        /// The input.
        input: usize,
        /// The term.
        term: usize,
    },
    /// The strength `zᵢ` of rule `i` (11).
    Strength(usize),
    /// `Σ zᵢSᵢ` of output `o` (10).
    Numerator(usize),
    /// Sum `j` of [`sums`]: a `Σ zᵢ` (10).
    Denominator(usize),
    /// `1 / Σ zᵢ` of sum `j` of [`sums`].
    Reciprocal(usize),
}

/// One binding: `let name = expr`.
#[derive(Debug, Clone, PartialEq)]
pub struct Let {
    /// Its name, a Rust identifier unique in the program.
    pub name: String,
    /// What it holds.
    pub role: Role,
    /// Its value; it reads only inputs and earlier bindings.
    pub expr: Expr,
}

/// Operation counts of a program.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Cost {
    /// Arithmetic operations, `min`/`max` and comparisons.
    pub ops: usize,
    /// Of which divisions.
    pub divisions: usize,
}

/// The distinct `Σ zᵢ` of (10). Outputs named by the same rules share one
/// sum, and the generated code one reciprocal of it.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Sums {
    /// Each distinct sum: the rules it adds, in rule order (never empty).
    pub rules: Vec<Vec<usize>>,
    /// Per output: the sum it divides by, or `None` if no rule names it.
    pub of_output: Vec<Option<usize>>,
}

/// The rules that name output `o`, in rule order: the terms of its `Σ zᵢ`.
pub fn rules_of(c: &Controller, o: usize) -> Vec<usize> {
    (0..c.rules.len())
        .filter(|&r| c.rules[r].consequent.iter().any(|&(oo, _)| oo == o))
        .collect()
}

/// The `(rule, singleton value)` pairs of output `o`, in rule order: the
/// terms of its `Σ zᵢSᵢ` (10). Its rules are [`rules_of`]`(c, o)`.
pub fn singletons_of(c: &Controller, o: usize) -> Vec<(usize, f64)> {
    c.rules
        .iter()
        .enumerate()
        .filter_map(|(r, rule)| {
            rule.consequent
                .iter()
                .find(|&&(oo, _)| oo == o)
                .map(|&(_, t)| (r, c.outputs[o].terms[t].value))
        })
        .collect()
}

/// The distinct `Σ zᵢ` of `c`, numbered in the order of the first output
/// that uses each.
pub fn sums(c: &Controller) -> Sums {
    let mut s = Sums::default();
    for o in 0..c.outputs.len() {
        let key = rules_of(c, o);
        if key.is_empty() {
            s.of_output.push(None);
            continue;
        }
        let j = match s.rules.iter().position(|k| *k == key) {
            Some(j) => j,
            None => {
                s.rules.push(key);
                s.rules.len() - 1
            }
        };
        s.of_output.push(Some(j));
    }
    s
}

/// A controller as straight-line float code: the bindings in order, then
/// one expression per output.
#[derive(Debug, Clone, PartialEq)]
pub struct FloatProgram {
    /// The controller's name.
    pub name: String,
    /// Its AND (11).
    pub and: And,
    /// The bindings, in evaluation order; each reads only earlier ones.
    pub lets: Vec<Let>,
    /// The value of each output, in declaration order.
    pub outputs: Vec<Expr>,
}

/// The names the printed code uses besides the bindings.
const RESERVED: &[&str] = &["inputs", "min", "max", "Inputs", "Outputs", "eval"];

/// Whether `s` has the form of a generated binding name (`d0_1`, `z3`,
/// `num0`, `den0`, `inv0`).
fn generated_form(s: &str) -> bool {
    let digits = |t: &str| !t.is_empty() && t.bytes().all(|b| b.is_ascii_digit());
    ["num", "den", "inv", "z"]
        .iter()
        .any(|p| s.strip_prefix(p).is_some_and(digits))
        || s.strip_prefix('d')
            .and_then(|t| t.split_once('_'))
            .is_some_and(|(a, b)| digits(a) && digits(b))
}

/// Which side of a term, for [`side`].
#[derive(Clone, Copy)]
enum Side {
    /// 0 at `a`, 1 at `b` (`a <= b`).
    Rise,
    /// 1 at `a`, 0 at `b` (`a <= b`).
    Fall,
}

/// One side of a term of the clamped input `x`: `(x − a)·(1/(b − a))` or
/// `(b − x)·(1/(b − a))`, a step where `a == b`.
fn side(x: usize, kind: Side, a: f64, b: f64) -> Expr {
    let (zero, one) = (Expr::Const(0.0), Expr::Const(1.0));
    match kind {
        Side::Rise if a == b => Expr::select(
            Cond::Cmp(CmpOp::Lt, Expr::Var(x), Expr::Const(a)),
            zero,
            one,
        ),
        Side::Fall if a == b => Expr::select(
            Cond::Cmp(CmpOp::Gt, Expr::Var(x), Expr::Const(b)),
            zero,
            one,
        ),
        Side::Rise => Expr::bin(
            BinOp::Mul,
            Expr::bin(BinOp::Sub, Expr::Var(x), Expr::Const(a)),
            Expr::Const(1.0 / (b - a)),
        ),
        Side::Fall => Expr::bin(
            BinOp::Mul,
            Expr::bin(BinOp::Sub, Expr::Const(b), Expr::Var(x)),
            Expr::Const(1.0 / (b - a)),
        ),
    }
}

/// The degree of a term of the clamped input `x`, in [0, 1].
fn degree(x: usize, shape: &Shape) -> Expr {
    use BinOp::{Max, Min};
    let c = Expr::Const;
    match *shape {
        Shape::Triangle { a, b, c: cc } => Expr::bin(
            Max,
            Expr::bin(Min, side(x, Side::Rise, a, b), side(x, Side::Fall, b, cc)),
            c(0.0),
        ),
        Shape::Trapezoid { a, b, c: cc, d } => Expr::bin(
            Max,
            Expr::bin(
                Min,
                Expr::bin(Min, side(x, Side::Rise, a, b), c(1.0)),
                side(x, Side::Fall, cc, d),
            ),
            c(0.0),
        ),
        Shape::Ramp { from, to } => {
            let s = if from < to {
                side(x, Side::Rise, from, to)
            } else {
                side(x, Side::Fall, to, from)
            };
            Expr::bin(Min, Expr::bin(Max, s, c(0.0)), c(1.0))
        }
        Shape::Rectangle { a, b } => Expr::select(
            Cond::And(
                Box::new(Cond::Cmp(CmpOp::Ge, Expr::Var(x), c(a))),
                Box::new(Cond::Cmp(CmpOp::Le, Expr::Var(x), c(b))),
            ),
            c(1.0),
            c(0.0),
        ),
    }
}

/// `Σ` of `terms` from the left: `((t₀ + t₁) + t₂) + …`.
fn sum(terms: impl IntoIterator<Item = Expr>) -> Expr {
    let mut it = terms.into_iter();
    let first = it.next().unwrap_or(Expr::Const(0.0));
    it.fold(first, |acc, t| Expr::bin(BinOp::Add, acc, t))
}

impl FloatProgram {
    /// Lowers a checked controller. Terms no rule uses are left out.
    pub fn new(c: &Controller) -> Self {
        let mut lets: Vec<Let> = vec![];
        let push = |lets: &mut Vec<Let>, name: String, role: Role, expr: Expr| {
            lets.push(Let { name, role, expr });
            lets.len() - 1
        };

        // Local names of the clamped inputs: the field names, unless one
        // would clash with a name the code needs.
        let fields: Vec<String> = c
            .inputs
            .iter()
            .map(|i| names::rust_snake(&i.name))
            .collect();
        let mut taken: Vec<String> = fields.clone();
        let locals: Vec<String> = fields
            .iter()
            .map(|f| {
                let mut n = f.clone();
                while RESERVED.contains(&n.as_str())
                    || generated_form(&n)
                    || (n != *f && taken.contains(&n))
                {
                    n.push('_');
                }
                taken.push(n.clone());
                n
            })
            .collect();

        let mut deg: Vec<Vec<usize>> = vec![];
        for (k, input) in c.inputs.iter().enumerate() {
            let clamp = Expr::bin(
                BinOp::Min,
                Expr::bin(BinOp::Max, Expr::Input(k), Expr::Const(input.lo)),
                Expr::Const(input.hi),
            );
            let x = push(&mut lets, locals[k].clone(), Role::Clamped(k), clamp);
            let ds = input
                .terms
                .iter()
                .enumerate()
                .map(|(t, term)| {
                    push(
                        &mut lets,
                        format!("d{k}_{t}"),
                        Role::Degree { input: k, term: t },
                        degree(x, &term.shape),
                    )
                })
                .collect();
            deg.push(ds);
        }

        let z: Vec<usize> = c
            .rules
            .iter()
            .enumerate()
            .map(|(r, rule)| {
                let mut ds = rule.antecedent.iter().map(|&(i, t)| Expr::Var(deg[i][t]));
                let first = ds.next().unwrap_or(Expr::Const(1.0));
                let expr = ds.fold(first, |acc, d| match c.and {
                    And::Min => Expr::bin(BinOp::Min, acc, d),
                    And::Product => Expr::bin(BinOp::Mul, acc, d),
                });
                push(&mut lets, format!("z{r}"), Role::Strength(r), expr)
            })
            .collect();

        let s = sums(c);
        // (Σ zᵢ, 1 / Σ zᵢ) of each sum, bound where its first output needs it.
        let mut shared: Vec<Option<(usize, usize)>> = vec![None; s.rules.len()];
        let mut outputs = vec![];
        for (o, output) in c.outputs.iter().enumerate() {
            let default = Expr::Const(output.default);
            let Some(j) = s.of_output[o] else {
                outputs.push(default);
                continue;
            };
            let num = sum(singletons_of(c, o)
                .into_iter()
                .map(|(r, v)| Expr::bin(BinOp::Mul, Expr::Var(z[r]), Expr::Const(v))));
            let num = push(&mut lets, format!("num{o}"), Role::Numerator(o), num);
            let (den, inv) = match shared[j] {
                Some(v) => v,
                None => {
                    let den = sum(s.rules[j].iter().map(|&r| Expr::Var(z[r])));
                    let den = push(&mut lets, format!("den{j}"), Role::Denominator(j), den);
                    let inv = Expr::bin(BinOp::Div, Expr::Const(1.0), Expr::Var(den));
                    let inv = push(&mut lets, format!("inv{j}"), Role::Reciprocal(j), inv);
                    shared[j] = Some((den, inv));
                    (den, inv)
                }
            };
            outputs.push(Expr::select(
                Cond::Cmp(CmpOp::Gt, Expr::Var(den), Expr::Const(0.0)),
                Expr::bin(BinOp::Mul, Expr::Var(num), Expr::Var(inv)),
                default,
            ));
        }

        let mut p = FloatProgram {
            name: c.name.clone(),
            and: c.and,
            lets,
            outputs,
        };
        p.drop_unused();
        p
    }

    /// Removes the bindings nothing reads (the degrees of unused terms).
    fn drop_unused(&mut self) {
        let mut used = vec![false; self.lets.len()];
        for e in &self.outputs {
            e.vars(&mut |i| used[i] = true);
        }
        for i in (0..self.lets.len()).rev() {
            if used[i] {
                self.lets[i].expr.vars(&mut |j| used[j] = true);
            }
        }
        let mut map = vec![usize::MAX; self.lets.len()];
        let mut kept = vec![];
        for (i, l) in std::mem::take(&mut self.lets).into_iter().enumerate() {
            if used[i] {
                map[i] = kept.len();
                kept.push(l);
            }
        }
        for l in &mut kept {
            l.expr.renumber(&map);
        }
        for e in &mut self.outputs {
            e.renumber(&map);
        }
        self.lets = kept;
    }

    /// Calls `f` on every expression node of every binding and output.
    fn visit(&self, f: &mut impl FnMut(&Expr)) {
        fn expr(e: &Expr, f: &mut impl FnMut(&Expr)) {
            f(e);
            match e {
                Expr::Input(_) | Expr::Var(_) | Expr::Const(_) => {}
                Expr::Bin(_, a, b) => {
                    expr(a, f);
                    expr(b, f);
                }
                Expr::Select(c, a, b) => {
                    cond(c, f);
                    expr(a, f);
                    expr(b, f);
                }
            }
        }
        fn cond(c: &Cond, f: &mut impl FnMut(&Expr)) {
            match c {
                Cond::Cmp(_, a, b) => {
                    expr(a, f);
                    expr(b, f);
                }
                Cond::And(a, b) => {
                    cond(a, f);
                    cond(b, f);
                }
            }
        }
        for l in &self.lets {
            expr(&l.expr, f);
        }
        for e in &self.outputs {
            expr(e, f);
        }
    }

    /// The number of inputs it reads (the largest input index + 1).
    pub fn inputs_read(&self) -> usize {
        let mut n = 0;
        self.visit(&mut |e| {
            if let Expr::Input(k) = e {
                n = n.max(k + 1);
            }
        });
        n
    }

    /// Whether it uses the operation `op` anywhere.
    pub fn uses(&self, op: BinOp) -> bool {
        let mut used = false;
        self.visit(&mut |e| used |= matches!(e, Expr::Bin(o, ..) if *o == op));
        used
    }

    /// Its operation counts: every operation the code executes (a step or a
    /// rectangle counts its comparisons).
    pub fn cost(&self) -> Cost {
        let mut cost = Cost::default();
        for l in &self.lets {
            l.expr.count(&mut cost);
        }
        for e in &self.outputs {
            e.count(&mut cost);
        }
        cost
    }

    /// Evaluates at `inputs` (one per controller input, in declaration
    /// order; missing ones count as 0), exactly as the generated `eval` in
    /// the same type does.
    pub fn eval<T: Real>(&self, inputs: &[T]) -> Vec<T> {
        let zero = T::round(0.0);
        let mut vars = vec![zero; self.lets.len()];
        let mut out = vec![zero; self.outputs.len()];
        self.eval_into(inputs, &mut vars, &mut out);
        out
    }

    /// [`FloatProgram::eval`] without allocating: `vars` holds the bindings
    /// (at least [`FloatProgram::lets`]`.len()` of them), `out` receives the
    /// outputs (at most [`FloatProgram::outputs`]`.len()` are written).
    ///
    /// # Panics
    ///
    /// If `vars` is shorter than the bindings.
    pub fn eval_into<T: Real>(&self, inputs: &[T], vars: &mut [T], out: &mut [T]) {
        assert!(
            vars.len() >= self.lets.len(),
            "FloatProgram::eval_into: {} bindings need as many slots, got {}",
            self.lets.len(),
            vars.len()
        );
        for (i, l) in self.lets.iter().enumerate() {
            vars[i] = l.expr.eval(inputs, &vars[..i]);
        }
        for (o, e) in out.iter_mut().zip(&self.outputs) {
            *o = e.eval(inputs, vars);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn compile(src: &str) -> Controller {
        let checked = fuzzy_dsl::compile(src);
        match checked.controller {
            Some(c) => c,
            None => panic!("invalid test controller: {:?}", checked.diagnostics),
        }
    }

    fn paper() -> Controller {
        compile(include_str!("../../examples/p3dx.fz"))
    }

    #[test]
    fn it_is_within_1e_5_relative_of_the_interpreter() {
        for src in [
            include_str!("../../examples/p3dx.fz"),
            include_str!("../../examples/avoid.fz"),
            include_str!("../../examples/p3dx-5x5.fz"),
        ] {
            let c = compile(src);
            let p = FloatProgram::new(&c);
            let (a, b) = (&c.inputs[0], &c.inputs[1]);
            for i in 0..=120 {
                for j in 0..=120 {
                    let x = a.lo + (a.hi - a.lo) * (f64::from(i) / 100.0 - 0.1);
                    let y = b.lo + (b.hi - b.lo) * (f64::from(j) / 100.0 - 0.1);
                    let want = c.eval(&[x, y]);
                    let got32 = p.eval(&[x as f32, y as f32]);
                    let got64 = p.eval(&[x, y]);
                    for k in 0..want.len() {
                        let scale = want[k].abs().max(1.0);
                        let e32 = (f64::from(got32[k]) - want[k]).abs() / scale;
                        let e64 = (got64[k] - want[k]).abs() / scale;
                        assert!(e32 < 1e-5, "{} f32 at ({x}, {y}): {got32:?}", c.name);
                        assert!(e64 < 1e-12, "{} f64 at ({x}, {y}): {got64:?}", c.name);
                    }
                }
            }
        }
    }

    #[test]
    fn a_nan_input_is_the_low_end_of_its_range() {
        let p = FloatProgram::new(&paper());
        assert_eq!(p.eval(&[f32::NAN, 30.0]), p.eval(&[-1000.0, 30.0]));
        assert_eq!(p.eval(&[40.0, f32::NAN]), p.eval(&[40.0, -500.0]));
    }

    #[test]
    fn min_and_max_order_signed_zeros_by_position() {
        assert!(max(-0.0_f32, 0.0).is_sign_positive());
        assert!(max(0.0_f32, -0.0).is_sign_negative());
        assert!(min(-0.0_f32, 0.0).is_sign_positive());
        assert_eq!(max(f32::NAN, 2.0), 2.0);
        assert!(max(2.0, f32::NAN).is_nan());
    }

    #[test]
    fn outputs_named_by_the_same_rules_share_one_reciprocal() {
        let p = FloatProgram::new(&paper());
        assert_eq!(p.cost().divisions, 1);
        let s = sums(&paper());
        assert_eq!(s.rules, vec![(0..9).collect::<Vec<_>>()]);
        assert_eq!(s.of_output, vec![Some(0), Some(0)]);
    }

    #[test]
    fn different_rule_sets_get_their_own_sum_and_unused_terms_are_dropped() {
        let c = compile(
            "controller two { input x: i16 in -10.0 ..= 10.0 { A = tri(-10.0, 0.0, 10.0) \
             B = ramp(0.0, 10.0) U = rect(-1.0, 1.0) } \
             output y: i16 { L = 1.0 H = 3.0 } output w: i16 { L = -1.0 } \
             default (y, w) = (0.5, 7.0); \
             if x is A then y is L; if x is B then y is H, w is L; }",
        );
        let s = sums(&c);
        assert_eq!(s.rules, vec![vec![0, 1], vec![1]]);
        let p = FloatProgram::new(&c);
        assert_eq!(p.cost().divisions, 2);
        assert!(p.lets.iter().all(|l| l.name != "d0_2"), "{:?}", p.lets);
        // At x = -5 only A fires: w has its default, y is L.
        let o = p.eval(&[-5.0_f32]);
        assert_eq!(o[1], 7.0);
        assert!((o[0] - 1.0).abs() < 1e-6, "{o:?}");
    }

    #[test]
    fn clashing_input_names_are_renamed() {
        let c = compile(
            "controller clash { input min: i16 in -1.0 ..= 1.0 { A = ramp(-1.0, 1.0) } \
             input z0: i16 in -1.0 ..= 1.0 { A = ramp(-1.0, 1.0) } \
             output y: i16 { L = 1.0 } default y = 0.0; \
             if min is A and z0 is A then y is L; }",
        );
        let p = FloatProgram::new(&c);
        let names: Vec<&str> = p.lets.iter().map(|l| l.name.as_str()).collect();
        assert_eq!(names[0], "min_");
        assert!(names.contains(&"z0_"), "{names:?}");
        let mut seen = names.clone();
        seen.sort_unstable();
        seen.dedup();
        assert_eq!(seen.len(), names.len(), "{names:?}");
    }

    #[test]
    fn no_input_name_collides_with_a_generated_binding() {
        // Names shaped like the bindings and the printed code's own, with
        // pseudo-random ones; every pair that checks as two inputs.
        let mut pool: Vec<String> = [
            "d0_0", "d0_1", "d1_0", "D0_0", "z0", "z1", "Z0", "num0", "den0", "inv0", "inv1",
            "inputs", "Inputs", "min", "max", "eval", "Outputs", "x", "in", "d0_0_", "z0_",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let chars: Vec<char> = "dzn0_1iv".chars().collect();
        let mut x = 0x2545_f491_4f6c_dd1du64;
        for _ in 0..40 {
            let mut s = String::from("d");
            for _ in 0..(x % 5) {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                s.push(chars[(x % chars.len() as u64) as usize]);
            }
            pool.push(s);
        }
        let mut checked = 0;
        for a in &pool {
            for b in &pool {
                let src = format!(
                    "controller k {{ input {a}: i16 in 0.0 ..= 100.0 {{ L = ramp(100.0, 0.0) \
                     H = ramp(0.0, 100.0) }} input {b}: i16 in 0.0 ..= 100.0 {{ A = \
                     ramp(0.0, 100.0) }} output y: i16 {{ P = 0.0 Q = 100.0 }} default y = 0.0; \
                     if {a} is L then y is P; if {a} is H and {b} is A then y is Q; }}"
                );
                let Some(c) = fuzzy_dsl::compile(&src).controller else {
                    continue;
                };
                let Ok(code) = crate::rust_float::try_emit(&c, &Default::default()) else {
                    // Two names that are one field: refused, not printed.
                    assert_eq!(names::rust_snake(a), names::rust_snake(b), "{a} {b}");
                    continue;
                };
                checked += 1;
                let p = FloatProgram::new(&c);
                let mut lets: Vec<&str> = p.lets.iter().map(|l| l.name.as_str()).collect();
                assert!(
                    lets.iter().all(|n| !RESERVED.contains(n)),
                    "{a} {b}: {lets:?}"
                );
                lets.sort_unstable();
                let n = lets.len();
                lets.dedup();
                assert_eq!(lets.len(), n, "{a} {b}: a binding shadows another");
                syn::parse_file(&code).unwrap_or_else(|e| panic!("{a} {b}: {e}\n{code}"));
            }
        }
        assert!(checked > 1000, "{checked}");
    }
}

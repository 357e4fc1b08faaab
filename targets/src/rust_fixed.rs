//! The fixed-point Rust back end: prints a [`Plan`] as a module body.
//!
//! The generated code has typed `Inputs`/`Outputs` structs (named fields,
//! carrier types) and a `pub fn eval(inputs: Inputs) -> Outputs` that
//! computes exactly [`Plan::eval`]: one `let` per value of the plan's
//! program with its proven type, no `if` or `match`, no float, no
//! allocation, `core` only. Overflow is impossible because every type holds
//! its value's proven interval; table indices are clamped to the table's
//! length so the compiler removes the bounds check; divisions go through
//! `NonZero`, so there is no division-by-zero path either.

use std::fmt::Write as _;

use proc_macro2::TokenStream;
use quote::ToTokens;

use crate::lower::{Op, Plan, Strategy, Ty};

/// How to print.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RustOptions {
    /// The name of the evaluation function.
    pub fn_name: String,
}

impl Default for RustOptions {
    fn default() -> Self {
        RustOptions {
            fn_name: "eval".into(),
        }
    }
}

/// Why a plan could not be printed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum EmitError {
    /// A name is not usable as a Rust identifier.
    Name(String),
    /// The generated text did not parse (a bug in this back end).
    Syntax(String),
}

impl std::fmt::Display for EmitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EmitError::Name(n) => write!(f, "`{n}` is not a usable Rust name"),
            EmitError::Syntax(e) => write!(f, "generated Rust does not parse: {e}"),
        }
    }
}

impl std::error::Error for EmitError {}

/// A field name, made by the namer every Rust back end shares.
fn ident(name: &str) -> Result<String, EmitError> {
    let id = crate::names::rust_snake(name);
    syn::parse_str::<syn::Ident>(&id)
        .map(|_| id)
        .map_err(|_| EmitError::Name(name.to_string()))
}

fn unsigned(t: Ty) -> &'static str {
    match t {
        Ty::I16 | Ty::U16 | Ty::U8 | Ty::I8 => "u16",
        Ty::I32 | Ty::U32 => "u32",
        Ty::I64 => "u64",
    }
}

struct Printer<'a> {
    plan: &'a Plan,
}

impl Printer<'_> {
    /// The type of value `v` in the generated code: its proven type widened
    /// to `i32`, the word of the 32-bit MCUs and hosts this back end is for
    /// (no sign or zero extension between operations; every value fits).
    fn ty(&self, v: usize) -> Ty {
        match self.plan.program.tys[v] {
            Ty::U8 | Ty::I8 | Ty::U16 | Ty::I16 => Ty::I32,
            t => t,
        }
    }

    /// Value `v` as an operand of type `w`.
    fn operand(&self, v: usize, w: Ty) -> String {
        match self.plan.program.ops[v] {
            Op::Const(c) if c < 0 => format!("({c})"),
            Op::Const(c) => c.to_string(),
            _ if self.ty(v) == w => format!("v{v}"),
            _ => format!("(v{v} as {})", w.name()),
        }
    }

    fn common(&self, vs: &[usize], t: Ty) -> Ty {
        let mut tys: Vec<Ty> = vs
            .iter()
            .filter(|&&v| !matches!(self.plan.program.ops[v], Op::Const(_)))
            .map(|&v| self.ty(v))
            .collect();
        tys.push(t);
        for &v in vs {
            if let Op::Const(c) = self.plan.program.ops[v] {
                tys.push(Ty::arith_for(c, c).unwrap_or(Ty::I64));
            }
        }
        Ty::common(&tys)
    }

    fn cast(e: String, w: Ty, t: Ty) -> String {
        if w == t {
            e
        } else {
            format!("({e}) as {}", t.name())
        }
    }

    fn binary(&self, a: usize, b: usize, t: Ty, op: &str) -> String {
        let w = self.common(&[a, b], t);
        let e = format!("{} {op} {}", self.operand(a, w), self.operand(b, w));
        Self::cast(e, w, t)
    }

    fn method(&self, a: usize, args: &[String], w: Ty, t: Ty, m: &str) -> String {
        let e = format!("{}.{m}({})", self.operand(a, w), args.join(", "));
        Self::cast(e, w, t)
    }

    fn expr(&self, k: usize, fields: &[String]) -> String {
        let t = self.ty(k);
        match self.plan.program.ops[k] {
            Op::Input(i) => {
                let carrier = self.plan.program.tys[k];
                Self::cast(format!("inputs.{}", fields[i]), carrier, t)
            }
            Op::Const(c) => c.to_string(),
            Op::Add(a, b) => self.binary(a, b, t, "+"),
            Op::Sub(a, b) => self.binary(a, b, t, "-"),
            Op::Mul(a, b) => self.binary(a, b, t, "*"),
            Op::Shr(a, s) => {
                let w = self.ty(a);
                Self::cast(format!("{} >> {s}", self.operand(a, w)), w, t)
            }
            Op::ShrV(a, b) => {
                let w = self.ty(a);
                let e = format!("{} >> {}", self.operand(a, w), self.operand(b, self.ty(b)));
                Self::cast(e, w, t)
            }
            Op::AndC(a, m) => {
                let w = self.ty(a);
                Self::cast(format!("{} & {m}", self.operand(a, w)), w, t)
            }
            Op::Div(a, b) => {
                let u = unsigned(self.common(&[a, b], t));
                let as_u = |v: usize| match self.plan.program.ops[v] {
                    Op::Const(c) => format!("{c}{u}"),
                    _ => format!("(v{v} as {u})"),
                };
                format!(
                    "({} / ::core::num::NonZero::<{u}>::MIN.saturating_add({}.wrapping_sub(1))) as {}",
                    as_u(a),
                    as_u(b),
                    t.name()
                )
            }
            Op::Min(a, b) => {
                let w = self.common(&[a, b], t);
                self.method(a, &[self.operand(b, w)], w, t, "min")
            }
            Op::Max(a, b) => {
                let w = self.common(&[a, b], t);
                self.method(a, &[self.operand(b, w)], w, t, "max")
            }
            Op::Clamp(a, lo, hi) => {
                let w = self.ty(a);
                self.method(a, &[lo.to_string(), hi.to_string()], w, t, "clamp")
            }
            Op::Ge(a, b) => {
                let w = self.common(&[a, b], Ty::I16);
                format!(
                    "({} >= {}) as {}",
                    self.operand(a, w),
                    self.operand(b, w),
                    t.name()
                )
            }
            Op::Select(c, a, b) => {
                let w = self.common(&[c, a, b], t);
                let cv = self.operand(c, w);
                let e = format!(
                    "({} & -{cv}) | ({} & ({cv} - 1))",
                    self.operand(a, w),
                    self.operand(b, w)
                );
                Self::cast(e, w, t)
            }
            Op::Xor(a, b) => self.binary(a, b, t, "^"),
            Op::Tri(n, hi, lo, one) => {
                // Exact in a type that holds every partial sum.
                let bound = self.plan.program.tri_term_bound(n, hi, lo, one);
                let w = Ty::arith_for(-bound, bound).unwrap_or(Ty::I64);
                let o = |x: usize| self.operand(x, w);
                let mut e = format!(
                    "{} * {one} + ({} - {}) * {}",
                    o(n[0]),
                    o(n[1]),
                    o(n[0]),
                    o(hi)
                );
                if n[1] != n[2] {
                    let _ = write!(e, " + ({} - {}) * {}", o(n[2]), o(n[1]), o(lo));
                }
                Self::cast(e, w, t)
            }
            Op::Load(tb, i) => {
                let table = &self.plan.program.tables[tb];
                let e = format!(
                    "{}[(v{i} as usize).min({})]",
                    table.name,
                    table.data.len() - 1
                );
                Self::cast(e, table.ty, t)
            }
        }
    }
}

fn doc(s: &mut String, text: &str) {
    for line in text.lines() {
        if line.is_empty() {
            s.push_str("///\n");
        } else {
            let _ = writeln!(s, "/// {line}");
        }
    }
}

/// What every item's docs repeat: the error bound, size and cost.
fn facts(plan: &Plan) -> String {
    let mut s = String::new();
    let strategy = match plan.strategy {
        Strategy::Inline => "inline",
        Strategy::Table => "table",
    };
    let _ = writeln!(s, "Strategy: {strategy} ({}).", plan.summary);
    let _ = writeln!(s);
    let _ = writeln!(s, "Worst-case error against the reference interpreter:");
    for (o, e) in plan.outputs.iter().zip(&plan.bound.errors) {
        let _ = writeln!(
            s,
            "- `{}`: {:.3} (at {:?}; tolerance {})",
            o.name, e.max, e.at, o.tolerance
        );
    }
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "Measured {}, {} points.",
        plan.bound.method, plan.bound.points
    );
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "Tables: {} bytes. Per evaluation: {}.",
        plan.table_bytes(),
        plan.ops()
    );
    s
}

/// The generated module body as text (not yet formatted).
fn source(plan: &Plan, opts: &RustOptions) -> Result<String, EmitError> {
    let fields: Vec<String> = plan
        .inputs
        .iter()
        .map(|i| ident(&i.name))
        .collect::<Result<_, _>>()?;
    let outs: Vec<String> = plan
        .outputs
        .iter()
        .map(|o| ident(&o.name))
        .collect::<Result<_, _>>()?;
    let fn_name = ident(&opts.fn_name)?;
    for op in &plan.program.ops {
        if let Op::Div(a, b) = *op {
            let (ra, rb) = (plan.program.ranges[a], plan.program.ranges[b]);
            if ra.0 < 0 || rb.0 < 1 {
                return Err(EmitError::Syntax(format!("division of {ra:?} by {rb:?}")));
            }
        }
    }
    let facts = facts(plan);
    let mut s = String::new();
    doc(
        &mut s,
        &format!("The inputs of `{}`, in declared units.", plan.name),
    );
    s.push_str(
        "#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]\npub struct Inputs {\n",
    );
    for (i, f) in plan.inputs.iter().zip(&fields) {
        doc(
            &mut s,
            &format!(
                "`{}`; values outside {}..={} are clamped to it.",
                i.name, i.lo, i.hi
            ),
        );
        let _ = writeln!(s, "pub {f}: {},", i.carrier.name());
    }
    s.push_str("}\n");
    doc(
        &mut s,
        &format!("The outputs of `{}`, in declared units.", plan.name),
    );
    s.push_str(
        "#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]\npub struct Outputs {\n",
    );
    for ((o, f), e) in plan.outputs.iter().zip(&outs).zip(&plan.bound.errors) {
        doc(
            &mut s,
            &format!("`{}`, within {:.3} of the reference.", o.name, e.max),
        );
        let _ = writeln!(s, "pub {f}: {},", o.carrier.name());
    }
    s.push_str("}\n");
    doc(
        &mut s,
        "The worst-case error of each output against the reference interpreter, \
         in thousandths of an output unit, rounded up.",
    );
    let millis: Vec<String> = plan
        .bound
        .errors
        .iter()
        .map(|e| format!("{}", (e.max * 1000.0 - 1e-6).ceil().max(0.0) as u64))
        .collect();
    let _ = writeln!(
        s,
        "pub const ERROR_BOUND_MILLIS: [u32; {}] = [{}];",
        millis.len(),
        millis.join(", ")
    );
    for t in &plan.program.tables {
        doc(&mut s, &format!("{} ({} bytes).", t.doc, t.bytes()));
        let data: Vec<String> = t.data.iter().map(|d| d.to_string()).collect();
        let _ = writeln!(
            s,
            "static {}: [{}; {}] = [{}];",
            t.name,
            t.ty.name(),
            t.data.len(),
            data.join(", ")
        );
    }
    doc(
        &mut s,
        &format!(
            "Evaluates `{}` in fixed point: no branch on data, no panic, no float.\n\n{facts}",
            plan.name
        ),
    );
    let _ = writeln!(
        s,
        "#[must_use]\npub fn {fn_name}(inputs: Inputs) -> Outputs {{"
    );
    let p = Printer { plan };
    for (k, op) in plan.program.ops.iter().enumerate() {
        if matches!(op, Op::Const(_)) {
            continue;
        }
        let _ = writeln!(s, "let v{k}: {} = {};", p.ty(k).name(), p.expr(k, &fields));
    }
    s.push_str("Outputs {\n");
    for ((o, f), &v) in plan.outputs.iter().zip(&outs).zip(&plan.program.outputs) {
        let carrier: Ty = o.carrier.into();
        let e = match plan.program.ops[v] {
            Op::Const(c) => c.to_string(),
            _ if p.ty(v) == carrier => format!("v{v}"),
            _ => format!("v{v} as {}", carrier.name()),
        };
        let _ = writeln!(s, "{f}: {e},");
    }
    s.push_str("}\n}\n");
    Ok(s)
}

/// The generated module body as tokens (for the proc macro).
pub fn emit_tokens(plan: &Plan, opts: &RustOptions) -> Result<TokenStream, EmitError> {
    let file: syn::File =
        syn::parse_str(&source(plan, opts)?).map_err(|e| EmitError::Syntax(e.to_string()))?;
    Ok(file.into_token_stream())
}

/// The generated module body, formatted.
pub fn emit(plan: &Plan, opts: &RustOptions) -> Result<String, EmitError> {
    let file: syn::File =
        syn::parse_str(&source(plan, opts)?).map_err(|e| EmitError::Syntax(e.to_string()))?;
    Ok(prettyplease::unparse(&file))
}

#[cfg(test)]
mod tests {
    use std::process::Command;

    use super::*;
    use crate::lower::{LowerOptions, lower};

    fn p3dx() -> fuzzy_dsl::ir::Controller {
        let src = include_str!("../../examples/p3dx.fz");
        fuzzy_dsl::compile(src).controller.expect("p3dx checks")
    }

    /// Points on a grid over each input's range and a little beyond.
    fn axis(p: &Plan, k: usize) -> Vec<i64> {
        let i = &p.inputs[k];
        let pad = (i.hi - i.lo) / 20 + 1;
        let lo = (i.lo - pad).max(i.carrier.min());
        let hi = (i.hi + pad).min(i.carrier.max());
        let step = ((hi - lo) / 400).max(1) as usize;
        let mut v: Vec<i64> = (lo..=hi).step_by(step).collect();
        v.push(hi);
        v
    }

    /// Compiles `code` into a program that prints `eval` on a grid, runs it,
    /// and checks every line against [`Plan::eval`].
    fn compile_and_compare(plan: &Plan, code: &str, tag: &str) {
        let dir =
            std::env::temp_dir().join(format!("fuzzy-rust-fixed-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("generated.rs"), code).unwrap();
        assert_eq!(plan.inputs.len(), 2, "this test drives two inputs");
        let (a, b) = (&plan.inputs[0], &plan.inputs[1]);
        let (xa, xb) = (axis(plan, 0), axis(plan, 1));
        let list = |v: &[i64]| {
            v.iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let outs: Vec<String> = plan
            .outputs
            .iter()
            .map(|o| format!("o.{}", o.name))
            .collect();
        let main = format!(
            "#![deny(warnings)]\nmod generated {{ include!(\"generated.rs\"); }}\n\
             fn main() {{\n    println!(\"{{:?}}\", generated::ERROR_BOUND_MILLIS);\n    for a in [{}] {{ for b in [{}] {{\n        \
             let o = generated::eval(generated::Inputs {{ {}: a, {}: b }});\n        \
             println!(\"{{a}} {{b}}{}\", {});\n    }} }}\n}}\n",
            list(&xa),
            list(&xb),
            a.name,
            b.name,
            " {}".repeat(outs.len()),
            outs.join(", ")
        );
        std::fs::write(dir.join("main.rs"), main).unwrap();
        let bin = dir.join("main");
        let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
        let out = Command::new(&rustc)
            .args(["--edition", "2024", "-O", "-D", "warnings", "-o"])
            .arg(&bin)
            .arg(dir.join("main.rs"))
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "rustc: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        // No panic path survives optimisation in a no_std library.
        let lib =
            "#![no_std]\n#![deny(warnings)]\npub mod generated { include!(\"generated.rs\"); }\n";
        std::fs::write(dir.join("lib.rs"), lib).unwrap();
        let out = Command::new(&rustc)
            .args([
                "--edition",
                "2024",
                "--crate-type",
                "lib",
                "-C",
                "opt-level=3",
                "-C",
                "panic=abort",
                "--emit",
                "llvm-ir",
                "-o",
            ])
            .arg(dir.join("lib.ll"))
            .arg(dir.join("lib.rs"))
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "rustc lib: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let ir = std::fs::read_to_string(dir.join("lib.ll")).unwrap();
        assert!(ir.contains("define"), "the library has code");
        assert!(!ir.contains("panic"), "a panic path is left");
        // Clippy, where installed, finds nothing either.
        if let Ok(out) = Command::new("clippy-driver")
            .args([
                "--edition",
                "2024",
                "-D",
                "warnings",
                "--emit",
                "metadata",
                "-o",
            ])
            .arg(dir.join("clippy.rmeta"))
            .arg(dir.join("main.rs"))
            .output()
        {
            assert!(
                out.status.success(),
                "clippy: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        let run = Command::new(&bin).output().unwrap();
        assert!(run.status.success());
        let text = String::from_utf8(run.stdout).unwrap();
        let mut lines = text.lines();
        let millis: Vec<String> = plan
            .bound
            .errors
            .iter()
            .map(|e| ((e.max * 1000.0 - 1e-6).ceil() as u64).to_string())
            .collect();
        assert_eq!(
            lines.next(),
            Some(format!("[{}]", millis.join(", ")).as_str())
        );
        let mut n = 0;
        for line in lines {
            let v: Vec<i64> = line.split(' ').map(|x| x.parse().unwrap()).collect();
            assert_eq!(&v[2..], &plan.eval(&v[..2])[..], "at {:?}", &v[..2]);
            n += 1;
        }
        assert_eq!(n, xa.len() * xb.len());
        let _ = std::fs::remove_dir_all(&dir);
    }

    fn check(strategy: Strategy, tolerance: Option<f64>, tag: &str) {
        let c = p3dx();
        let opts = LowerOptions {
            strategy: Some(strategy),
            tolerance,
            ..Default::default()
        };
        let plan = lower(&c, &opts).unwrap();
        let code = emit(&plan, &RustOptions::default()).unwrap();
        for banned in [
            "if ", "match ", "f32", "f64", "unsafe", "std::", "loop", "while",
        ] {
            assert!(
                !code.contains(banned),
                "`{banned}` in generated code:\n{code}"
            );
        }
        assert!(code.contains("pub struct Inputs"));
        assert!(code.contains("pub e: i16"));
        assert!(emit_tokens(&plan, &RustOptions::default()).is_ok());
        compile_and_compare(&plan, &code, tag);
    }

    #[test]
    fn inline_code_compiles_and_equals_the_plan() {
        check(Strategy::Inline, None, "inline");
    }

    #[test]
    fn table_code_compiles_and_equals_the_plan() {
        check(Strategy::Table, Some(6.0), "table");
    }
}

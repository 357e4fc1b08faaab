//! The `rust_float` back end: the controller as straight-line `f32` or `f64`
//! Rust for hosts and FPU-equipped MCUs, `core` only.
//!
//! It prints the controller's [`FloatProgram`]: inputs clamped, degrees with
//! the reciprocals of the term widths folded in at build time, min or
//! product AND (11), weighted average (10) with one division per distinct
//! Σ zᵢ (outputs named by the same rules share it), default where no rule
//! fires. Each binding of the program is one `let`, each operation one
//! operator or a call of the printed `min`/`max`, each constant the value
//! [`Real::round`] gives; so the `f32` code computes what
//! [`FloatProgram::eval`] computes in `f32`, bit for bit (the test crate's
//! `float_equal` checks it through `fuzzy!`). The golden tests hold it to
//! 1e-5 relative of the interpreter.

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

use fuzzy_dsl::ir::{And, Controller};

use crate::float::{BinOp, CmpOp, Cond, Expr, FloatProgram, Real};
use crate::names;
use crate::rust_fixed::EmitError;

/// The float type of the generated code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Precision {
    /// `f32`: fast on Cortex-M4F and hosts.
    #[default]
    F32,
    /// `f64`.
    F64,
}

/// Options of the float back end.
#[derive(Debug, Clone, Default)]
pub struct FloatOptions {
    /// The float type.
    pub precision: Precision,
}

fn ident(s: &str) -> Ident {
    Ident::new(s, Span::call_site())
}

/// How tightly an expression binds, for parentheses: sums, products, atoms.
fn prec(e: &Expr) -> u8 {
    match e {
        Expr::Bin(BinOp::Add | BinOp::Sub, ..) => 1,
        Expr::Bin(BinOp::Mul | BinOp::Div, ..) => 2,
        // Printed as `if … { … } else { … }`: parenthesised as an operand.
        Expr::Select(..) => 0,
        _ => 3,
    }
}

/// The printer of one program in one float type.
struct Printer<'a> {
    precision: Precision,
    fty: TokenStream,
    /// The names of the inputs' fields.
    fields: &'a [Ident],
    /// The names of the bindings.
    vars: Vec<Ident>,
    /// The first constant that is not finite in the float type.
    bad: std::cell::Cell<Option<f64>>,
}

impl Printer<'_> {
    /// The constant `v` as the float type rounds it ([`Real::round`]),
    /// printed in the shortest digits that read back as the same value.
    fn constant(&self, v: f64) -> TokenStream {
        let fty = &self.fty;
        let (finite, negative, lit) = match self.precision {
            Precision::F32 => {
                let x = <f32 as Real>::round(v);
                (
                    x.is_finite(),
                    x.is_sign_negative(),
                    x.is_finite().then(|| Literal::f32_unsuffixed(x.abs())),
                )
            }
            Precision::F64 => {
                let x = <f64 as Real>::round(v);
                (
                    x.is_finite(),
                    x.is_sign_negative(),
                    x.is_finite().then(|| Literal::f64_unsuffixed(x.abs())),
                )
            }
        };
        if !finite && self.bad.get().is_none() {
            self.bad.set(Some(v));
        }
        match (finite, negative, lit) {
            (true, false, Some(l)) => quote!(#l),
            (true, true, Some(l)) => quote!(-#l),
            (_, false, _) => quote!(#fty::INFINITY),
            (_, true, _) => quote!(#fty::NEG_INFINITY),
        }
    }

    /// `e` as an operand of an operator binding at `p`; `right` for the
    /// right operand, which needs parentheses at equal binding too (float
    /// `+` and `·` are not associative).
    fn operand(&self, e: &Expr, p: u8, right: bool) -> TokenStream {
        let t = self.expr(e);
        let q = prec(e);
        if q < p || (right && q == p) {
            quote!((#t))
        } else {
            t
        }
    }

    fn expr(&self, e: &Expr) -> TokenStream {
        match e {
            Expr::Input(k) => {
                let f = &self.fields[*k];
                quote!(inputs.#f)
            }
            Expr::Var(i) => {
                let v = &self.vars[*i];
                quote!(#v)
            }
            Expr::Const(v) => self.constant(*v),
            Expr::Bin(op @ (BinOp::Min | BinOp::Max), a, b) => {
                let f = ident(if *op == BinOp::Min { "min" } else { "max" });
                let (a, b) = (self.expr(a), self.expr(b));
                quote!(#f(#a, #b))
            }
            Expr::Bin(op, a, b) => {
                let p = prec(e);
                let (a, b) = (self.operand(a, p, false), self.operand(b, p, true));
                match op {
                    BinOp::Add => quote!(#a + #b),
                    BinOp::Sub => quote!(#a - #b),
                    BinOp::Mul => quote!(#a * #b),
                    BinOp::Div => quote!(#a / #b),
                    BinOp::Min | BinOp::Max => unreachable!("printed as calls above"),
                }
            }
            Expr::Select(c, a, b) => {
                let (c, a, b) = (self.cond(c), self.expr(a), self.expr(b));
                quote!(if #c { #a } else { #b })
            }
        }
    }

    fn cond(&self, c: &Cond) -> TokenStream {
        match c {
            Cond::Cmp(op, a, b) => {
                // Comparisons bind more loosely than arithmetic.
                let (a, b) = (self.operand(a, 1, false), self.operand(b, 1, false));
                match op {
                    CmpOp::Lt => quote!(#a < #b),
                    CmpOp::Le => quote!(#a <= #b),
                    CmpOp::Gt => quote!(#a > #b),
                    CmpOp::Ge => quote!(#a >= #b),
                }
            }
            Cond::And(a, b) => {
                let (a, b) = (self.cond(a), self.cond(b));
                quote!(#a && #b)
            }
        }
    }
}

/// The items of the float evaluator: `Inputs`, `Outputs`, `eval`, and the
/// `min`/`max` it calls. A constant that is not finite in the float type
/// is printed as its infinity; [`try_tokens`] refuses it instead.
pub fn tokens(c: &Controller, opts: &FloatOptions) -> TokenStream {
    print(&FloatProgram::new(c), c, opts)
}

/// As [`tokens`], refused with [`EmitError::Literal`] if a constant is not
/// finite in the float type (the code would compute with an infinity), and
/// with [`EmitError::Name`] or [`EmitError::Collision`] if a name is not a
/// usable identifier or two become one.
pub fn try_tokens(c: &Controller, opts: &FloatOptions) -> Result<TokenStream, EmitError> {
    try_print(&FloatProgram::new(c), c, opts)
}

/// As [`try_tokens`], formatted ([`emit`]).
pub fn try_emit(c: &Controller, opts: &FloatOptions) -> Result<String, EmitError> {
    try_tokens(c, opts).map(crate::format_rust)
}

/// The items of the float evaluator of `program`, the [`FloatProgram`] of
/// `c` (which gives the names, units and ranges of the docs).
pub fn print(program: &FloatProgram, c: &Controller, opts: &FloatOptions) -> TokenStream {
    print_checked(program, c, opts).0
}

/// As [`print()`], refused with [`EmitError::Literal`] if a constant is not
/// finite in the float type.
pub fn try_print(
    program: &FloatProgram,
    c: &Controller,
    opts: &FloatOptions,
) -> Result<TokenStream, EmitError> {
    let ty = match opts.precision {
        Precision::F32 => "f32",
        Precision::F64 => "f64",
    };
    crate::rust_fixed::fields(c.inputs.iter().map(|i| i.name.as_str()))?;
    crate::rust_fixed::fields(c.outputs.iter().map(|o| o.name.as_str()))?;
    match print_checked(program, c, opts) {
        (t, None) => Ok(t),
        (_, Some(value)) => Err(EmitError::Literal { value, ty }),
    }
}

/// The printed items and the first constant not finite in the float type.
fn print_checked(
    program: &FloatProgram,
    c: &Controller,
    opts: &FloatOptions,
) -> (TokenStream, Option<f64>) {
    let (fty, fname) = match opts.precision {
        Precision::F32 => (quote!(f32), "f32"),
        Precision::F64 => (quote!(f64), "f64"),
    };
    let in_names: Vec<Ident> = c
        .inputs
        .iter()
        .map(|i| ident(&names::rust_snake(&i.name)))
        .collect();
    let out_names: Vec<Ident> = c
        .outputs
        .iter()
        .map(|o| ident(&names::rust_snake(&o.name)))
        .collect();
    let unit = |u: &Option<String>| u.as_ref().map(|u| format!(", {u}")).unwrap_or_default();
    let in_docs: Vec<String> = c
        .inputs
        .iter()
        .map(|i| {
            format!(
                "`{}`{}; clamped to {} ..= {}.",
                i.name,
                unit(&i.unit),
                i.lo,
                i.hi
            )
        })
        .collect();
    let out_docs: Vec<String> = c
        .outputs
        .iter()
        .map(|o| {
            format!(
                "`{}`{}; {} where no rule fires.",
                o.name,
                unit(&o.unit),
                o.default
            )
        })
        .collect();

    let printer = Printer {
        precision: opts.precision,
        fty: fty.clone(),
        fields: &in_names,
        vars: program.lets.iter().map(|l| ident(&l.name)).collect(),
        bad: std::cell::Cell::new(None),
    };
    let mut body = TokenStream::new();
    for (l, v) in program.lets.iter().zip(&printer.vars) {
        let e = printer.expr(&l.expr);
        body.extend(quote! { let #v: #fty = #e; });
    }
    if program.inputs_read() == 0 {
        // No rule reads an input: the outputs are their defaults.
        body.extend(quote! { let _ = inputs; });
    }
    let results = program.outputs.iter().map(|e| printer.expr(e));
    // `min` and `max` as comparisons, so a signed zero or a NaN gives one
    // answer (`f32::min` may return either of two equal zeros).
    let mut helpers = TokenStream::new();
    if program.uses(BinOp::Min) {
        helpers.extend(quote! {
            /// The smaller of `a` and `b`: `a` if `a < b`, else `b` (also when
            /// they are equal zeros of either sign, or either is NaN).
            #[inline]
            fn min(a: #fty, b: #fty) -> #fty {
                if a < b { a } else { b }
            }
        });
    }
    if program.uses(BinOp::Max) {
        helpers.extend(quote! {
            /// The larger of `a` and `b`: `a` if `a > b`, else `b` (also when
            /// they are equal zeros of either sign, or either is NaN).
            #[inline]
            fn max(a: #fty, b: #fty) -> #fty {
                if a > b { a } else { b }
            }
        });
    }

    let cost = program.cost();
    let and = match c.and {
        And::Min => "min",
        And::Product => "product",
    };
    let eval_doc = format!(
        " Evaluates `{name}` in `{fname}`: inputs clamped to their ranges (a NaN input counts \
         as the low end), each rule's strength the {and} of its degrees (11), each output \
         Σ zᵢSᵢ / Σ zᵢ (10), or its default where no rule fires (Σ zᵢ = 0).\n\n \
         The bindings: the clamped inputs under their own names; `dK_T` the degree of term T of \
         input K, each side `(x − a)·(1/(b − a))` with the reciprocal folded in; `zR` the strength \
         of rule R; `numO` Σ zᵢSᵢ of output O; `denJ` a Σ zᵢ and `invJ` its reciprocal, shared \
         by the outputs the same rules name.\n\n \
         Cost: {ops} float operations (arithmetic, `min`/`max`, comparisons), of which \
         {divs} division(s); no allocation, no panic. Error: `{fname}` rounding only — within 1e-5 \
         relative of the reference interpreter (checked by the golden tests).",
        name = c.name,
        ops = cost.ops,
        divs = cost.divisions,
    );
    let eval_doc: Vec<String> = eval_doc.lines().map(str::to_string).collect();
    let inputs_doc = format!(" The inputs of `{}`, in their declared units.", c.name);
    let outputs_doc = format!(" The outputs of `{}`, in their declared units.", c.name);
    let results: Vec<TokenStream> = results.collect();
    let tokens = quote! {
        #[doc = #inputs_doc]
        #[derive(Debug, Clone, Copy, PartialEq, Default)]
        pub struct Inputs {
            #( #[doc = #in_docs] pub #in_names: #fty, )*
        }

        #[doc = #outputs_doc]
        #[derive(Debug, Clone, Copy, PartialEq, Default)]
        pub struct Outputs {
            #( #[doc = #out_docs] pub #out_names: #fty, )*
        }

        #helpers

        #(#[doc = #eval_doc])*
        #[must_use]
        #[allow(clippy::excessive_precision, clippy::unreadable_literal)]
        pub fn eval(inputs: Inputs) -> Outputs {
            #body
            Outputs { #( #out_names: #results, )* }
        }
    };
    (tokens, printer.bad.get())
}

/// The float evaluator as formatted Rust source (a module body).
pub fn emit(c: &Controller, opts: &FloatOptions) -> String {
    crate::format_rust(tokens(c, opts))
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

    #[test]
    fn constants_are_printed_as_the_float_type_rounds_them() {
        let c = compile(include_str!("../../examples/p3dx.fz"));
        let f32_code = emit(&c, &FloatOptions::default());
        let f64_code = emit(
            &c,
            &FloatOptions {
                precision: Precision::F64,
            },
        );
        // 1/150 rounded to f32 and to f64, each in its shortest digits.
        assert!(f32_code.contains("* 0.006666667,"), "{f32_code}");
        assert!(f64_code.contains("* 0.006666666666666667,"), "{f64_code}");
        assert!(
            f64_code.contains("fn min(a: f64, b: f64) -> f64"),
            "{f64_code}"
        );
        // No float method whose result on signed zeros is unspecified.
        for code in [&f32_code, &f64_code] {
            assert!(!code.contains(".min(") && !code.contains(".max("), "{code}");
        }
    }

    #[test]
    fn a_constant_beyond_the_float_type_is_an_error_not_a_panic() {
        // The check pass refuses such terms; the emitter is held to refuse
        // them too, given a controller whose term is narrowed after it.
        let narrowed = |c: f64| {
            let mut ctl = compile(
                "controller n { input x: i16 in -1.0 ..= 1.0 { A = tri(-1.0, 0.0, 0.5) } \
                 output y: i16 { L = 100.0 } default y = 0.0; if x is A then y is L; }",
            );
            ctl.inputs[0].terms[0].shape = fuzzy_dsl::ir::Shape::Triangle { a: -1.0, b: 0.0, c };
            ctl
        };
        // A term 1e-320 wide: its reciprocal is infinite in f64 and f32.
        let narrow = narrowed(1e-320);
        for precision in [Precision::F32, Precision::F64] {
            let opts = FloatOptions { precision };
            match try_emit(&narrow, &opts) {
                Err(EmitError::Literal { value, .. }) => assert!(value.is_infinite()),
                other => panic!("{other:?}"),
            }
        }
        // A term 1e-40 wide: its reciprocal 1e40 is beyond f32, not f64.
        let wide = narrowed(1e-40);
        let err = try_emit(&wide, &FloatOptions::default()).unwrap_err();
        assert_eq!(
            err,
            EmitError::Literal {
                value: 1.0 / 1e-40,
                ty: "f32"
            }
        );
        assert!(err.to_string().contains("not a finite f32"), "{err}");
        let f64_code = try_emit(
            &wide,
            &FloatOptions {
                precision: Precision::F64,
            },
        )
        .unwrap();
        assert!(
            f64_code.contains(&format!("{}{}", 1, "0".repeat(40))),
            "{f64_code}"
        );
        // The paper's controller has none.
        let c = compile(include_str!("../../examples/p3dx.fz"));
        assert_eq!(
            try_emit(&c, &FloatOptions::default()).unwrap(),
            emit(&c, &FloatOptions::default())
        );
    }

    #[test]
    fn helpers_nothing_calls_are_left_out() {
        let c = compile(
            "controller r { input x: i16 in -4.0 ..= 4.0 { A = rect(-1.0, 1.0) } \
             output y: i16 { L = 1.0 } default y = 0.5; if x is A then y is L; }",
        );
        let code = emit(&c, &FloatOptions::default());
        assert!(
            code.contains("fn min(") && code.contains("fn max("),
            "{code}"
        );
        // A program that reads nothing: no helpers, and `inputs` marked used.
        let p = FloatProgram {
            lets: vec![],
            outputs: vec![Expr::Const(0.5)],
            ..FloatProgram::new(&c)
        };
        let code = crate::format_rust(print(&p, &c, &FloatOptions::default()));
        assert!(
            !code.contains("fn min(") && !code.contains("fn max("),
            "{code}"
        );
        assert!(code.contains("let _ = inputs;"), "{code}");
        assert!(code.contains("Outputs { y: 0.5 }"), "{code}");
    }
}

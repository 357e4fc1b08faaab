//! The `rust_float` back end: the controller as straight-line `f32` or `f64`
//! Rust for hosts and FPU-equipped MCUs, `core` only.
//!
//! It computes what the interpreter computes (clamp, degrees, min or product
//! AND (11), weighted average (10), default where no rule fires), with
//! reciprocals of the term widths folded in at build time, and one division
//! per distinct Σ zᵢ (outputs named by the same rules share it). The golden
//! tests hold it to 1e-5 relative of the interpreter.

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

use fuzzy_dsl::ir::{And, Controller, Shape};

use crate::names;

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

fn lit(v: f64) -> Literal {
    Literal::f64_unsuffixed(v)
}

/// The degree of one term of a clamped input `x`, as an expression.
fn degree(x: &Ident, shape: &Shape, fty: &TokenStream) -> TokenStream {
    // A rising side from `a` (0) to `b` (1); vertical when a == b.
    let rise = |a: f64, b: f64| {
        if a == b {
            let a = lit(a);
            quote! { (if #x < #a { 0.0 as #fty } else { 1.0 }) }
        } else {
            let (a, r) = (lit(a), lit(1.0 / (b - a)));
            quote! { ((#x - #a) * #r) }
        }
    };
    let fall = |c: f64, d: f64| {
        if c == d {
            let d = lit(d);
            quote! { (if #x > #d { 0.0 as #fty } else { 1.0 }) }
        } else {
            let (d, r) = (lit(d), lit(1.0 / (d - c)));
            quote! { ((#d - #x) * #r) }
        }
    };
    match *shape {
        Shape::Triangle { a, b, c } => {
            let (r, f) = (rise(a, b), fall(b, c));
            quote! { #r.min(#f).max(0.0) }
        }
        Shape::Trapezoid { a, b, c, d } => {
            let (r, f) = (rise(a, b), fall(c, d));
            quote! { #r.min(1.0).min(#f).max(0.0) }
        }
        Shape::Ramp { from, to } => {
            let s = if from < to {
                rise(from, to)
            } else {
                fall(to, from)
            };
            quote! { #s.max(0.0).min(1.0) }
        }
        Shape::Rectangle { a, b } => {
            let (a, b) = (lit(a), lit(b));
            quote! { (if #x >= #a && #x <= #b { 1.0 as #fty } else { 0.0 }) }
        }
    }
}

/// Operation counts of the generated evaluation, for its docs.
fn cost(c: &Controller) -> (usize, usize) {
    let terms: usize = c.inputs.iter().map(|i| i.terms.len()).sum();
    let ands: usize = c
        .rules
        .iter()
        .map(|r| r.antecedent.len().saturating_sub(1))
        .sum();
    let sums: usize = c.rules.iter().map(|r| r.consequent.len() * 3).sum();
    let mut keys: Vec<Vec<usize>> = (0..c.outputs.len())
        .map(|o| rules_of(c, o))
        .filter(|k| !k.is_empty())
        .collect();
    keys.sort();
    keys.dedup();
    (terms * 4 + ands + sums, keys.len())
}

/// The rules that name output `o`: its Σ zᵢ, shared by outputs with the same.
fn rules_of(c: &Controller, o: usize) -> Vec<usize> {
    (0..c.rules.len())
        .filter(|&r| c.rules[r].consequent.iter().any(|&(oo, _)| oo == o))
        .collect()
}

/// The items of the float evaluator: `Inputs`, `Outputs`, `eval`.
pub fn tokens(c: &Controller, opts: &FloatOptions) -> TokenStream {
    let fty = match opts.precision {
        Precision::F32 => quote!(f32),
        Precision::F64 => quote!(f64),
    };
    let fname = match opts.precision {
        Precision::F32 => "f32",
        Precision::F64 => "f64",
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

    let mut body = TokenStream::new();
    for (k, i) in c.inputs.iter().enumerate() {
        let x = &in_names[k];
        let (lo, hi) = (lit(i.lo), lit(i.hi));
        body.extend(quote! { let #x = inputs.#x.max(#lo).min(#hi); });
        for (t, term) in i.terms.iter().enumerate() {
            let d = ident(&format!("d{k}_{t}"));
            let expr = degree(x, &term.shape, &fty);
            body.extend(quote! { let #d: #fty = #expr; });
        }
    }
    for (r, rule) in c.rules.iter().enumerate() {
        let z = ident(&format!("z{r}"));
        let mut degs = rule
            .antecedent
            .iter()
            .map(|&(i, t)| ident(&format!("d{i}_{t}")));
        let first = degs.next().map(|d| quote!(#d)).unwrap_or(quote!(1.0));
        let expr = degs.fold(first, |acc, d| match c.and {
            And::Min => quote! { #acc.min(#d) },
            And::Product => quote! { #acc * #d },
        });
        body.extend(quote! { let #z: #fty = #expr; });
    }
    let mut fields = TokenStream::new();
    // Outputs whose rules are the same share Σ zᵢ: one division for them
    // all (its reciprocal), then one product each.
    let mut dens: Vec<(Vec<usize>, Ident, Ident)> = vec![];
    for (o, output) in c.outputs.iter().enumerate() {
        let terms: Vec<(usize, f64)> = c
            .rules
            .iter()
            .enumerate()
            .filter_map(|(r, rule)| {
                rule.consequent
                    .iter()
                    .find(|&&(oo, _)| oo == o)
                    .map(|&(_, s)| (r, output.terms[s].value))
            })
            .collect();
        let name = &out_names[o];
        let default = lit(output.default);
        if terms.is_empty() {
            fields.extend(quote! { #name: #default, });
            continue;
        }
        let num = terms.iter().map(|&(r, s)| {
            let (z, s) = (ident(&format!("z{r}")), lit(s));
            quote! { #z * #s }
        });
        let n = ident(&format!("num{o}"));
        body.extend(quote! { let #n: #fty = #(#num)+*; });
        let key = rules_of(c, o);
        let (d, inv) = match dens.iter().find(|(k, ..)| *k == key) {
            Some((_, d, inv)) => (d.clone(), inv.clone()),
            None => {
                let d = ident(&format!("den{o}"));
                let inv = ident(&format!("inv{o}"));
                let den = key.iter().map(|r| ident(&format!("z{r}")));
                body.extend(quote! {
                    let #d: #fty = #(#den)+*;
                    let #inv: #fty = 1.0 / #d;
                });
                dens.push((key, d.clone(), inv.clone()));
                (d, inv)
            }
        };
        fields.extend(quote! { #name: if #d > 0.0 { #n * #inv } else { #default }, });
    }
    let (ops, divs) = cost(c);
    let and = match c.and {
        And::Min => "min",
        And::Product => "product",
    };
    let eval_doc = format!(
        " Evaluates `{}` in `{fname}`: inputs clamped to their ranges, each rule's strength \
         the {and} of its degrees (11), each output Σ zᵢSᵢ / Σ zᵢ (10) or its default where \
         no rule fires.\n\n Cost: about {ops} float operations and {divs} division(s); no \
         allocation, no panic. Error: `{fname}` rounding only — within 1e-5 relative of the \
         reference interpreter (checked by the golden tests).",
        c.name
    );
    let eval_doc: Vec<String> = eval_doc.lines().map(str::to_string).collect();
    let inputs_doc = format!(" The inputs of `{}`, in their declared units.", c.name);
    let outputs_doc = format!(" The outputs of `{}`, in their declared units.", c.name);
    quote! {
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

        #(#[doc = #eval_doc])*
        #[must_use]
        #[allow(clippy::excessive_precision, clippy::unreadable_literal)]
        pub fn eval(inputs: Inputs) -> Outputs {
            #body
            Outputs { #fields }
        }
    }
}

/// The float evaluator as formatted Rust source (a module body).
pub fn emit(c: &Controller, opts: &FloatOptions) -> String {
    crate::format_rust(tokens(c, opts))
}

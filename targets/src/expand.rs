//! The expansion of the `fuzzy!` proc macro, as a library function so the
//! macro crate stays a one-line forwarder and tests can call it directly.
//!
//! ```text
//! fuzzy! { controller name { ... } }               // inline .fz text
//! fuzzy!(file = "examples/p3dx.fz")                // relative to CARGO_MANIFEST_DIR
//! fuzzy!(file = "examples/p3dx.fz", strategy = table, module = p3dx_table)
//! ```
//!
//! Inline text is rebuilt from the tokens with a map from byte offsets back
//! to token spans, so every diagnostic lands on the offending token. For a
//! file, errors point at the macro call and carry `file:line:col` and the
//! source snippet in the message; the expansion `include_str!`s the file so
//! cargo rebuilds when it changes.

use proc_macro2::{Delimiter, Span, TokenStream, TokenTree};
use quote::{format_ident, quote};

use fuzzy_dsl::ir::{Controller, Strategy};

use crate::lower::{self, LowerOptions};
use crate::{names, rust_fixed, rust_float};

/// Rust-token text with a map back to the tokens.
struct Mapped {
    text: String,
    /// (start, end, span) of each token, in order.
    spans: Vec<(usize, usize, Span)>,
}

impl Mapped {
    fn new(ts: TokenStream) -> Mapped {
        let mut m = Mapped {
            text: String::new(),
            spans: Vec::new(),
        };
        m.flatten(ts);
        m
    }

    fn push(&mut self, s: &str, span: Span, space_after: bool) {
        let start = self.text.len();
        self.text.push_str(s);
        self.spans.push((start, self.text.len(), span));
        if space_after {
            self.text.push(' ');
        }
    }

    fn flatten(&mut self, ts: TokenStream) {
        for tt in ts {
            match tt {
                TokenTree::Group(g) => {
                    let (open, close) = match g.delimiter() {
                        Delimiter::Parenthesis => ("(", ")"),
                        Delimiter::Brace => ("{", "}"),
                        Delimiter::Bracket => ("[", "]"),
                        Delimiter::None => ("", ""),
                    };
                    if !open.is_empty() {
                        self.push(open, g.span_open(), true);
                    }
                    self.flatten(g.stream());
                    if !close.is_empty() {
                        self.push(close, g.span_close(), true);
                    }
                }
                TokenTree::Ident(i) => self.push(&i.to_string(), i.span(), true),
                TokenTree::Punct(p) => {
                    let joint = p.spacing() == proc_macro2::Spacing::Joint;
                    self.push(&p.as_char().to_string(), p.span(), !joint)
                }
                TokenTree::Literal(l) => self.push(&l.to_string(), l.span(), true),
            }
        }
    }

    /// The span of the token at byte `offset` (the last one for offsets past the end).
    fn span_at(&self, offset: usize) -> Span {
        let k = self.spans.partition_point(|&(_, end, _)| end <= offset);
        self.spans
            .get(k)
            .or(self.spans.last())
            .map_or_else(Span::call_site, |s| s.2)
    }
}

/// Options given in the macro call.
#[derive(Default)]
struct Options {
    file: Option<(String, Span)>,
    strategy: Option<Strategy>,
    module: Option<proc_macro2::Ident>,
}

fn parse_options(input: TokenStream) -> syn::Result<Options> {
    let mut opts = Options::default();
    let mut it = input.into_iter().peekable();
    while let Some(tt) = it.next() {
        let TokenTree::Ident(key) = &tt else {
            return Err(syn::Error::new(
                tt.span(),
                "expected `file = \"...\"` or `strategy = inline | table`",
            ));
        };
        match it.next() {
            Some(TokenTree::Punct(p)) if p.as_char() == '=' => {}
            other => {
                let span = other.map_or(key.span(), |t| t.span());
                return Err(syn::Error::new(span, format!("expected `=` after `{key}`")));
            }
        }
        let value = it
            .next()
            .ok_or_else(|| syn::Error::new(key.span(), format!("`{key} =` needs a value")))?;
        match key.to_string().as_str() {
            "file" => {
                let lit: syn::LitStr = syn::parse2(value.into())?;
                opts.file = Some((lit.value(), lit.span()));
            }
            "strategy" => {
                let s = value.to_string();
                opts.strategy = Some(match s.as_str() {
                    "inline" => Strategy::Inline,
                    "table" => Strategy::Table,
                    _ => {
                        return Err(syn::Error::new(
                            value.span(),
                            "expected `inline` or `table`",
                        ));
                    }
                });
            }
            "module" => match value {
                TokenTree::Ident(i) => opts.module = Some(i),
                _ => return Err(syn::Error::new(value.span(), "expected a module name")),
            },
            other => {
                return Err(syn::Error::new(
                    key.span(),
                    format!(
                        "unknown option `{other}`: the options are `file`, `strategy` and `module`"
                    ),
                ));
            }
        }
        match it.next() {
            None => {}
            Some(TokenTree::Punct(p)) if p.as_char() == ',' => {}
            Some(t) => return Err(syn::Error::new(t.span(), "expected `,` between options")),
        }
    }
    if opts.file.is_none() {
        return Err(syn::Error::new(
            Span::call_site(),
            "give the controller inline (`fuzzy! { controller name { ... } }`) or as `fuzzy!(file = \"path.fz\")`",
        ));
    }
    Ok(opts)
}

fn diagnostics_error(
    diags: &fuzzy_dsl::Diagnostics,
    span_of: impl Fn(&fuzzy_dsl::Diagnostic) -> Span,
    message: impl Fn(&fuzzy_dsl::Diagnostic) -> String,
) -> Option<syn::Error> {
    let mut err: Option<syn::Error> = None;
    for d in diags.iter().filter(|d| d.is_error()) {
        let e = syn::Error::new(span_of(d), message(d));
        match &mut err {
            Some(all) => all.combine(e),
            None => err = Some(e),
        }
    }
    err
}

fn inline_message(d: &fuzzy_dsl::Diagnostic) -> String {
    let mut m = d.message.clone();
    if !d.message.contains(&d.primary.message) {
        m = format!("{m} ({})", d.primary.message);
    }
    for n in &d.notes {
        m.push_str("\nnote: ");
        m.push_str(n);
    }
    m
}

/// Expands `fuzzy! { ... }`: the generated module, or `compile_error!`s.
pub fn expand(input: TokenStream) -> TokenStream {
    match try_expand(input) {
        Ok(ts) => ts,
        Err(e) => e.to_compile_error(),
    }
}

fn try_expand(input: TokenStream) -> syn::Result<TokenStream> {
    let inline =
        matches!(input.clone().into_iter().next(), Some(TokenTree::Ident(i)) if i == "controller");
    let (controller, tracked, strategy, module_name) = if inline {
        let mapped = Mapped::new(input);
        let checked = fuzzy_dsl::compile(&mapped.text);
        if let Some(e) = diagnostics_error(
            &checked.diagnostics,
            |d| mapped.span_at(d.primary.span.start),
            inline_message,
        ) {
            return Err(e);
        }
        (
            checked
                .controller
                .ok_or_else(|| syn::Error::new(Span::call_site(), "invalid controller"))?,
            None,
            None,
            None,
        )
    } else {
        let opts = parse_options(input)?;
        let (file, span) = opts
            .file
            .clone()
            .ok_or_else(|| syn::Error::new(Span::call_site(), "no `file = \"...\"` given"))?;
        let root = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into());
        let path = std::path::Path::new(&root).join(&file);
        let source = std::fs::read_to_string(&path)
            .map_err(|e| syn::Error::new(span, format!("cannot read `{}`: {e}", path.display())))?;
        let checked = fuzzy_dsl::compile(&source);
        if let Some(e) = diagnostics_error(
            &checked.diagnostics,
            |_| Span::call_site(),
            |d| d.render(&file, &source, false),
        ) {
            return Err(e);
        }
        let c = checked
            .controller
            .ok_or_else(|| syn::Error::new(span, "invalid controller"))?;
        (
            c,
            Some(path.display().to_string()),
            opts.strategy,
            opts.module,
        )
    };
    Ok(module(
        &controller,
        tracked.as_deref(),
        strategy,
        module_name,
    ))
}

/// The module the macro generates for a checked controller.
fn module_tokens(
    c: &Controller,
    tracked: Option<&str>,
    strategy: Option<Strategy>,
    module: Option<proc_macro2::Ident>,
) -> syn::Result<TokenStream> {
    let name = module.unwrap_or_else(|| format_ident!("{}", names::rust_snake(&c.name)));
    let float = rust_float::tokens(c, &rust_float::FloatOptions::default());
    let opts = LowerOptions {
        strategy: strategy.or(c.strategy),
        ..LowerOptions::default()
    };
    let plan = lower::lower(c, &opts)
        .map_err(|e| syn::Error::new(Span::call_site(), format!("{}: {e}", c.name)))?;
    let fixed = rust_fixed::emit_tokens(&plan, &rust_fixed::RustOptions::default())
        .map_err(|e| syn::Error::new(Span::call_site(), e.to_string()))?;
    let track = tracked.map(|p| quote! { const _: &str = ::core::include_str!(#p); });
    let (ni, no) = (c.inputs.len(), c.outputs.len());
    let in_fields: Vec<_> = c
        .inputs
        .iter()
        .map(|i| format_ident!("{}", names::rust_snake(&i.name)))
        .collect();
    let in_tys: Vec<_> = c
        .inputs
        .iter()
        .map(|i| format_ident!("{}", i.carrier.name()))
        .collect();
    let out_fields: Vec<_> = c
        .outputs
        .iter()
        .map(|o| format_ident!("{}", names::rust_snake(&o.name)))
        .collect();
    let idx: Vec<usize> = (0..ni).collect();
    let doc = format!(
        " The fuzzy controller `{}`: {} inputs, {} outputs, {} rules.\n\n `eval` is the fixed-point \
         evaluator ({} strategy, worst-case error {:.3} output units against the reference \
         interpreter, {}); `float::eval` the `f32` one. [`Fixed`] and [`Float`] implement the \
         runtime's `Controller` trait.",
        c.name,
        ni,
        no,
        c.rules.len(),
        match plan.strategy {
            Strategy::Inline => "inline",
            Strategy::Table => "table",
        },
        plan.bound.max(),
        plan.bound.method
    );
    Ok(quote! {
        #[doc = #doc]
        #[allow(clippy::all)]
        pub mod #name {
            #track
            #fixed

            /// The `f32` evaluator.
            pub mod float {
                #float
            }

            /// The fixed-point evaluator as a runtime `Controller` (inputs saturated to the carriers).
            #[derive(Debug, Clone, Copy, Default)]
            pub struct Fixed;

            impl ::fuzzy_runtime::Controller<#ni, #no> for Fixed {
                fn eval(&mut self, inputs: [i32; #ni]) -> [i32; #no] {
                    let out = self::eval(Inputs {
                        #( #in_fields: inputs[#idx].clamp(#in_tys::MIN as i32, #in_tys::MAX as i32) as #in_tys, )*
                    });
                    [ #( out.#out_fields as i32 ),* ]
                }
            }

            /// The `f32` evaluator as a runtime `Controller`, rounding its outputs.
            #[derive(Debug, Clone, Copy, Default)]
            pub struct Float;

            impl ::fuzzy_runtime::Controller<#ni, #no> for Float {
                fn eval(&mut self, inputs: [i32; #ni]) -> [i32; #no] {
                    let out = float::eval(float::Inputs { #( #in_fields: inputs[#idx] as f32, )* });
                    [ #( round(out.#out_fields) ),* ]
                }
            }

            /// Rounds to the nearest integer without `std`.
            fn round(x: f32) -> i32 {
                (if x >= 0.0 { x + 0.5 } else { x - 0.5 }) as i32
            }
        }
    })
}

fn module(
    c: &Controller,
    tracked: Option<&str>,
    strategy: Option<Strategy>,
    module: Option<proc_macro2::Ident>,
) -> TokenStream {
    module_tokens(c, tracked, strategy, module).unwrap_or_else(|e| e.to_compile_error())
}

//! The expansion of the `fuzzy!` proc macro, as a library function so the
//! macro crate stays a one-line forwarder and tests can call it directly.
//!
//! ```text
//! fuzzy! { controller name { ... } }                  // inline .fz text
//! fuzzy! { strategy = table, module = m; controller name { ... } }
//! fuzzy!(file = "examples/p3dx.fz")                   // relative to CARGO_MANIFEST_DIR
//! fuzzy!(file = "examples/p3dx.fz", strategy = table, module = p3dx_table)
//! ```
//!
//! Options are `key = value` pairs separated by commas, parsed with
//! `syn::meta`: `strategy = inline | table | auto`, `module = name`,
//! `default = number` (engines whose outputs default to NaN), and in file
//! mode `file = "path.fz"`; inline, they come before the controller and end
//! with `;`. An unknown or repeated option is an error at its span.
//!
//! An engine outside the fixed-point class is lowered over integer codes of
//! its variables ([`Model::engine`], [`crate::lower::lower_model`]) during the
//! build (plan files record the class only); its module has the fixed-point
//! `eval` and no `float` module.
//!
//! Inline text is rebuilt from the tokens with a map from byte offsets back
//! to token spans, so every diagnostic lands on the offending token. For a
//! file, errors point at the `file = "…"` literal and carry `file:line:col`
//! and the source snippet in the message; the expansion `include_str!`s the
//! file (and its plan file) so cargo rebuilds when they change.
//!
//! In file mode the table density and the error bound come from the plan
//! file beside the `.fz` ([`crate::plan_file`]) when it has an entry for this
//! source, these options and this very program; otherwise they are searched
//! and measured here, which an unoptimised proc macro does slowly. The
//! module's docs say which.
//!
//! `Fixed` and `Float`, implementing `fuzzy_runtime::Controller`, are
//! generated when the calling crate depends on `fuzzy-runtime` (found, under
//! whatever name, by `proc-macro-crate` in the caller's `Cargo.toml`).

use proc_macro_crate::FoundCrate;
use proc_macro2::{Delimiter, Span, TokenStream, TokenTree};
use quote::{ToTokens as _, format_ident, quote};

use fuzzy_dsl::ir::{Controller, Strategy};

use crate::lower::{LowerOptions, Method, Model, ModelError, Plan};
use crate::plan_file::{self, PlanFile};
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
    file: Option<syn::LitStr>,
    strategy: Option<Strategy>,
    module: Option<proc_macro2::Ident>,
    /// Every output's value where no rule fires, for an engine whose
    /// default is NaN, with where it was given.
    default: Option<(f64, Span)>,
}

/// A number literal, optionally negative: `0`, `-1.5`.
fn number(input: syn::parse::ParseStream) -> syn::Result<(f64, Span)> {
    let neg = input.parse::<Option<syn::Token![-]>>()?.is_some();
    let lit: syn::Lit = input.parse()?;
    let v = match &lit {
        syn::Lit::Float(f) => f.base10_parse::<f64>()?,
        syn::Lit::Int(i) => i.base10_parse::<f64>()?,
        _ => return Err(syn::Error::new(lit.span(), "expected a number, like `0.0`")),
    };
    if !v.is_finite() {
        return Err(syn::Error::new(lit.span(), "expected a finite number"));
    }
    Ok((if neg { -v } else { v }, lit.span()))
}

/// Parses `key = value, …` with `syn::meta`; `inline`: the controller is
/// given inline, so `file` is refused.
fn parse_options(input: TokenStream, inline: bool) -> syn::Result<Options> {
    let mut opts = Options::default();
    let parser = syn::meta::parser(|meta| {
        let name = meta
            .path
            .get_ident()
            .map(ToString::to_string)
            .unwrap_or_default();
        let fresh = |given: bool| {
            if given {
                Err(meta.error(format!("`{name}` is given twice")))
            } else if !meta.input.peek(syn::Token![=]) {
                Err(meta.error(format!("`{name}` needs a value: `{name} = …`")))
            } else {
                Ok(())
            }
        };
        match name.as_str() {
            "file" if inline => Err(meta.error(
                "`file` names a .fz file, but the controller is given inline here: \
                 drop one of them",
            )),
            "file" => {
                fresh(opts.file.is_some())?;
                opts.file = Some(meta.value()?.parse()?);
                Ok(())
            }
            "strategy" => {
                fresh(opts.strategy.is_some())?;
                let v: proc_macro2::Ident = meta.value()?.parse()?;
                opts.strategy = Some(
                    Strategy::from_name(&v.to_string())
                        .ok_or_else(|| syn::Error::new(v.span(), Strategy::expected()))?,
                );
                Ok(())
            }
            "module" => {
                fresh(opts.module.is_some())?;
                opts.module = Some(meta.value()?.parse()?);
                Ok(())
            }
            "default" => {
                fresh(opts.default.is_some())?;
                opts.default = Some(number(meta.value()?)?);
                Ok(())
            }
            _ => Err(meta.error(format!(
                "unknown option `{}`: the options are {}`strategy`, `module` and `default`",
                meta.path.to_token_stream().to_string().replace(' ', ""),
                if inline { "" } else { "`file`, " }
            ))),
        }
    });
    syn::parse::Parser::parse2(parser, input)?;
    Ok(opts)
}

/// The call's two forms: `options; controller …` (inline, options
/// optional) or `options` with `file`.
fn split(input: TokenStream) -> (TokenStream, Option<TokenStream>) {
    let tokens: Vec<TokenTree> = input.into_iter().collect();
    let start = tokens.iter().enumerate().position(|(k, t)| {
        matches!(t, TokenTree::Ident(i) if i == "controller")
            && (k == 0 || matches!(&tokens[k - 1], TokenTree::Punct(p) if p.as_char() == ';'))
    });
    match start {
        Some(k) => (
            tokens[..k.saturating_sub(1)].iter().cloned().collect(),
            Some(tokens[k..].iter().cloned().collect()),
        ),
        None => (tokens.into_iter().collect(), None),
    }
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

/// A diagnostic rendered with its snippet, without the renderer's own
/// `Error: ` header (rustc prints `error: ` before it).
fn file_message(d: &fuzzy_dsl::Diagnostic, file: &str, source: &str) -> String {
    let r = d.render(file, source, false);
    match r.strip_prefix("Error: ") {
        Some(rest) => rest.to_string(),
        None => r,
    }
}

/// Expands `fuzzy! { ... }`: the generated module, or `compile_error!`s.
pub fn expand(input: TokenStream) -> TokenStream {
    match try_expand(input) {
        Ok(ts) => ts,
        Err(e) => e.to_compile_error(),
    }
}

/// What the generated module is built from.
struct Input {
    what: What,
    source: String,
    /// The `.fz` file and its plan file, in file mode.
    file: Option<FileInput>,
    opts: Options,
    /// Where errors about the whole controller point.
    span: Span,
}

/// A controller of the fixed-point class, or an engine outside it.
enum What {
    Class(Controller),
    Engine {
        engine: fuzzy_dsl::engine::Engine,
        /// Its first feature outside the class, with where it is.
        why: String,
        /// Where each variable's errors point.
        span_of: Vec<(String, Span)>,
    },
}

/// What `checked` is: its controller, else its engine outside the class.
fn what(
    checked: fuzzy_dsl::check::Checked,
    span: Span,
    place: impl Fn(usize) -> (String, Span),
) -> syn::Result<What> {
    match (checked.controller, checked.engine, checked.unsupported) {
        (Some(c), _, _) => Ok(What::Class(c)),
        (None, Some(engine), Some(u)) => {
            let (at, _) = place(u.span.start);
            let span_of = engine
                .inputs
                .iter()
                .map(|i| (i.name.clone(), i.span))
                .chain(engine.outputs.iter().map(|o| (o.name.clone(), o.span)))
                .map(|(n, s)| (n, place(s.start).1))
                .collect();
            Ok(What::Engine {
                why: format!("{at}: {}", u.feature),
                engine,
                span_of,
            })
        }
        _ => Err(syn::Error::new(span, "invalid controller")),
    }
}

struct FileInput {
    path: std::path::PathBuf,
    plan_path: std::path::PathBuf,
    plan: Option<PlanFile>,
}

fn try_expand(input: TokenStream) -> syn::Result<TokenStream> {
    let (options, inline) = split(input);
    let input = match inline {
        Some(text) => {
            let opts = parse_options(options, true)?;
            let mapped = Mapped::new(text);
            let checked = fuzzy_dsl::compile(&mapped.text);
            if let Some(e) = diagnostics_error(
                &checked.diagnostics,
                |d| mapped.span_at(d.primary.span.start),
                inline_message,
            ) {
                return Err(e);
            }
            let text = &mapped.text;
            let what = what(checked, Span::call_site(), |offset| {
                let (line, col) = fuzzy_dsl::diag::line_col(text, offset);
                (
                    format!("line {line}, column {col} of the macro's text"),
                    mapped.span_at(offset),
                )
            })?;
            Input {
                what,
                source: mapped.text,
                file: None,
                opts,
                span: Span::call_site(),
            }
        }
        None => {
            let opts = parse_options(options, false)?;
            let Some(lit) = opts.file.clone() else {
                return Err(syn::Error::new(
                    Span::call_site(),
                    "give the controller inline (`fuzzy! { controller name { ... } }`, options \
                     before it ending with `;`) or as `fuzzy!(file = \"path.fz\")`",
                ));
            };
            let (file, span) = (lit.value(), lit.span());
            let root = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into());
            let path = std::path::Path::new(&root).join(&file);
            let source = std::fs::read_to_string(&path).map_err(|e| {
                syn::Error::new(span, format!("cannot read `{}`: {e}", path.display()))
            })?;
            let format = fuzzy_dsl::Format::from_path(&path).unwrap_or(fuzzy_dsl::Format::Fz);
            let checked = format.read(&source);
            if let Some(e) = diagnostics_error(
                &checked.diagnostics,
                |_| span,
                |d| file_message(d, &file, &source),
            ) {
                return Err(e);
            }
            let what = what(checked, span, |offset| {
                let (line, col) = fuzzy_dsl::diag::line_col(&source, offset);
                (format!("{file}:{line}:{col}"), span)
            })?;
            let plan_path = plan_file::path_for(&path);
            let plan = match std::fs::read_to_string(&plan_path) {
                Ok(text) => Some(PlanFile::parse(&text).map_err(|e| {
                    syn::Error::new(
                        span,
                        format!(
                            "cannot read the plan file `{}`: {e}; regenerate it (`fuzzy_targets::\
                             plan_file::prepare`) or delete it",
                            plan_path.display()
                        ),
                    )
                })?),
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
                Err(e) => {
                    return Err(syn::Error::new(
                        span,
                        format!("cannot read the plan file `{}`: {e}", plan_path.display()),
                    ));
                }
            };
            Input {
                what,
                source,
                file: Some(FileInput {
                    path,
                    plan_path,
                    plan,
                }),
                opts,
                span,
            }
        }
    };
    module_tokens(&input)
}

/// How the generated code names `fuzzy_runtime`, if the calling crate
/// depends on it.
fn runtime_path() -> Option<TokenStream> {
    match proc_macro_crate::crate_name("fuzzy-runtime").ok()? {
        FoundCrate::Itself
            if std::env::var("CARGO_CRATE_NAME").as_deref() == Ok("fuzzy_runtime") =>
        {
            Some(quote!(crate))
        }
        FoundCrate::Itself => Some(quote!(::fuzzy_runtime)),
        FoundCrate::Name(n) => {
            let n = format_ident!("{n}");
            Some(quote!(::#n))
        }
    }
}

/// The sentence of the docs on the bound and where it comes from.
fn bound_doc(plan: &Plan, source: &plan_file::Source, file: Option<&FileInput>) -> String {
    let b = &plan.bound;
    let what = match b.method {
        Method::Exhaustive => format!(
            "worst-case error {:.3} output units against the reference interpreter, proven by \
             evaluating every one of the {} integer inputs of the declared ranges",
            b.max(),
            b.points
        ),
        Method::Proven { .. } => format!(
            "worst-case error at most {:.3} output units against the reference interpreter \
             ({})",
            b.max(),
            b.method
        ),
        Method::Sampled { .. } => format!(
            "largest error found {:.3} output units against the reference interpreter ({}; not a \
             proof)",
            b.max(),
            b.method
        ),
        Method::None => "error not measured".to_string(),
    };
    let plan_name = file.map(|f| {
        f.plan_path
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
    });
    let plan_name = plan_name.unwrap_or_default();
    let whence = match source {
        plan_file::Source::Recorded => format!(
            "measured when `{plan_name}` was written, for this very program (its fingerprint \
             matches)"
        ),
        plan_file::Source::NoFile if file.is_none() => "measured during this build".to_string(),
        plan_file::Source::NoFile => {
            format!("measured during this build: there is no plan file `{plan_name}`")
        }
        plan_file::Source::NoEntry => format!(
            "measured during this build: `{plan_name}` has no entry for this source and these \
             options"
        ),
        plan_file::Source::ProgramChanged => {
            format!("measured during this build: the entry of `{plan_name}` is for another program")
        }
        plan_file::Source::ChoicesFailed(_) => {
            format!("measured during this build: the choices of `{plan_name}` no longer lower")
        }
    };
    format!("{what}; {whence}")
}

/// The module the macro generates.
fn module_tokens(input: &Input) -> syn::Result<TokenStream> {
    match &input.what {
        What::Class(c) => class_module(input, c),
        What::Engine {
            engine,
            why,
            span_of,
        } => engine_module(input, engine, why, span_of),
    }
}

/// `include_str!`s of the file and its plan file, so that cargo rebuilds
/// when they change.
fn tracked(input: &Input) -> TokenStream {
    let track: Vec<String> = input
        .file
        .iter()
        .flat_map(|f| {
            std::iter::once(f.path.display().to_string())
                .chain(f.plan.is_some().then(|| f.plan_path.display().to_string()))
        })
        .collect();
    quote! { #( const _: &str = ::core::include_str!(#track); )* }
}

/// The module's name: the option's, else the controller's in snake case.
fn module_name(input: &Input, name: &str) -> syn::Result<proc_macro2::Ident> {
    if let Some(m) = &input.opts.module {
        return Ok(m.clone());
    }
    let id = names::rust_snake(name);
    syn::parse_str(&id).map_err(|_| {
        syn::Error::new(
            input.span,
            format!(
                "`{name}` makes no Rust module name (`{id}`): name the module with the option \
                 `module = name`"
            ),
        )
    })
}

/// The sentence on the runtime's `Controller` impls.
fn impls_doc(has_runtime: bool, ni: usize, no: usize, float: bool) -> String {
    let which = if float {
        "[`Fixed`] and [`Float`] implement"
    } else {
        "[`Fixed`] implements"
    };
    if has_runtime {
        format!("{which} `fuzzy_runtime::Controller<{ni}, {no}>`.")
    } else {
        format!(
            "The calling crate does not depend on `fuzzy-runtime`, so no `Controller` impls are \
             generated; with it, {} `fuzzy_runtime::Controller`.",
            if float {
                "`Fixed` and `Float` implement"
            } else {
                "`Fixed` implements"
            }
        )
    }
}

/// The module for a controller of the fixed-point class.
fn class_module(input: &Input, c: &Controller) -> syn::Result<TokenStream> {
    if let Some((_, span)) = input.opts.default {
        return Err(syn::Error::new(
            span,
            format!(
                "`default` is for an engine whose outputs default to NaN; `{}` declares the \
                 default of every output (the fixed-point class has no NaN default): change it \
                 in the controller",
                c.name
            ),
        ));
    }
    let name = module_name(input, &c.name)?;
    let float = rust_float::try_tokens(c, &rust_float::FloatOptions::default())
        .map_err(|e| syn::Error::new(input.span, format!("{}: {e}", c.name)))?;
    let opts = LowerOptions {
        strategy: input.opts.strategy.or(c.strategy),
        ..LowerOptions::default()
    };
    let plan_file = input.file.as_ref().and_then(|f| f.plan.as_ref());
    let (plan, source) = plan_file::lower(&input.source, c, &opts, plan_file)
        .map_err(|e| syn::Error::new(input.span, format!("{}: {e}", c.name)))?;
    let fixed = rust_fixed::emit_tokens(&plan, &rust_fixed::RustOptions::default())
        .map_err(|e| syn::Error::new(input.span, e.to_string()))?;
    let track = tracked(input);
    let (ni, no) = (c.inputs.len(), c.outputs.len());
    let runtime = runtime_path();
    let doc = format!(
        " The fuzzy controller `{}`: {} inputs, {} outputs, {} rules.\n\n `eval` is the fixed-point \
         evaluator ({} strategy, {}); `float::eval` the `f32` one. {}",
        c.name,
        ni,
        no,
        c.rules.len(),
        plan.strategy,
        bound_doc(&plan, &source, input.file.as_ref()),
        impls_doc(runtime.is_some(), ni, no, true),
    );
    let impls = runtime.as_ref().map(|rt| controller_impls(&plan, rt, true));
    let signals = runtime.and_then(|rt| signals_const(c, &rt));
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

            #impls

            #signals
        }
    })
}

/// The module for an engine outside the fixed-point class: fixed-point
/// code over integer codes of its variables ([`Model::engine`]), lowered
/// and measured during the build (plan files record the class only).
fn engine_module(
    input: &Input,
    e: &fuzzy_dsl::engine::Engine,
    why: &str,
    span_of: &[(String, Span)],
) -> syn::Result<TokenStream> {
    let defaults = vec![input.opts.default.map(|d| d.0); e.outputs.len()];
    let m = Model::engine(e, &defaults).map_err(|err| {
        let span = span_of
            .iter()
            .find(|(n, _)| n == err.variable())
            .map_or(input.span, |s| s.1);
        let message = match &err {
            // fuzzyc's flag means nothing here: the macro's option instead.
            ModelError::NanDefault { output } => format!(
                "output `{output}` defaults to NaN (its value where no rule fires), which no \
                 integer code stands for: declare a number (`default {output} = 0.0;` in the \
                 controller), or give `fuzzy!` the option `default = 0.0` (for every output)"
            ),
            other => other.to_string(),
        };
        syn::Error::new(span, format!("{}: {message}", e.name))
    })?;
    let opts = LowerOptions {
        strategy: input.opts.strategy.or(m.strategy),
        ..LowerOptions::default()
    };
    let plan = crate::lower::lower_model(&m, &opts)
        .map_err(|err| syn::Error::new(input.span, format!("{}: {err}", e.name)))?;
    let fixed = rust_fixed::emit_tokens(&plan, &rust_fixed::RustOptions::default())
        .map_err(|err| syn::Error::new(input.span, err.to_string()))?;
    let name = module_name(input, &e.name)?;
    let track = tracked(input);
    let (ni, no) = (e.inputs.len(), e.outputs.len());
    let runtime = runtime_path();
    let doc = format!(
        " The fuzzy engine `{}`: {ni} inputs, {no} outputs, {} rules. It is outside the \
         fixed-point class ({why}), so `eval` computes it over integer codes of its variables \
         ({} strategy, lowered and measured during this build): its docs say how to encode \
         each input and decode each output, and bound the error end to end. There is no \
         `float` module: the `f32` back end takes the fixed-point class only. {}",
        e.name,
        e.rule_count(),
        plan.strategy,
        impls_doc(runtime.is_some(), ni, no, false),
    );
    let impls = runtime.map(|rt| controller_impls(&plan, &rt, false));
    Ok(quote! {
        #[doc = #doc]
        #[allow(clippy::all)]
        pub mod #name {
            #track
            #fixed

            #impls
        }
    })
}

/// `SIGNALS`, when every input names the follower's signal that feeds it
/// (`from curvature`).
fn signals_const(c: &Controller, rt: &TokenStream) -> Option<TokenStream> {
    let names: Vec<&str> = c
        .inputs
        .iter()
        .map(|i| i.signal.as_deref())
        .collect::<Option<_>>()?;
    let variants: Vec<_> = names
        .iter()
        .map(|n| match *n {
            "e" => quote!(Error),
            "de" => quote!(ErrorRate),
            "curvature" => quote!(Curvature),
            _ => quote!(Integral),
        })
        .collect();
    let n = names.len();
    let doc = format!(
        " The path follower's signals for the inputs, in their order ({}): \
         `PathFollower::with_signals(Fixed, SIGNALS, path, profile)`.",
        c.inputs
            .iter()
            .zip(&names)
            .map(|(i, s)| format!("`{}` from `{s}`", i.name))
            .collect::<Vec<_>>()
            .join(", ")
    );
    Some(quote! {
        #[doc = #doc]
        pub const SIGNALS: [#rt::control::Signal; #n] = [ #( #rt::control::Signal::#variants ),* ];
    })
}

/// `Fixed` (and with `float`, `Float`) with their `Controller` impls over
/// the plan's inputs and outputs, the runtime named `rt`.
fn controller_impls(plan: &Plan, rt: &TokenStream, float: bool) -> TokenStream {
    let (ni, no) = (plan.inputs.len(), plan.outputs.len());
    let in_fields: Vec<_> = plan
        .inputs
        .iter()
        .map(|i| format_ident!("{}", names::rust_snake(&i.name)))
        .collect();
    let in_tys: Vec<_> = plan
        .inputs
        .iter()
        .map(|i| format_ident!("{}", i.carrier.name()))
        .collect();
    let out_fields: Vec<_> = plan
        .outputs
        .iter()
        .map(|o| format_ident!("{}", names::rust_snake(&o.name)))
        .collect();
    let idx: Vec<usize> = (0..ni).collect();
    let fixed = quote! {
        /// The fixed-point evaluator as a runtime `Controller` (inputs saturated to the carriers).
        #[derive(Debug, Clone, Copy, Default)]
        pub struct Fixed;

        impl #rt::Controller<#ni, #no> for Fixed {
            fn eval(&mut self, inputs: [i32; #ni]) -> [i32; #no] {
                let out = self::eval(Inputs {
                    #( #in_fields: inputs[#idx].clamp(#in_tys::MIN as i32, #in_tys::MAX as i32) as #in_tys, )*
                });
                [ #( out.#out_fields as i32 ),* ]
            }
        }
    };
    if !float {
        return fixed;
    }
    quote! {
        #fixed

        /// The `f32` evaluator as a runtime `Controller`, rounding its outputs.
        #[derive(Debug, Clone, Copy, Default)]
        pub struct Float;

        impl #rt::Controller<#ni, #no> for Float {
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
}

#[cfg(test)]
mod tests {
    use super::*;

    const STEER: &str = "controller steer {
        input x: i8 in -100 ..= 100 { Left = ramp(0, -100) Mid = tri(-100, 0, 100) Right = ramp(0, 100) }
        output turn: i16 deg/s { Hard = -60 Zero = 0 Soft = 60 }
        default turn = 0;
        tolerance = 2.0;
        rules turn by x { Left: Soft  Mid: Zero  Right: Hard }
    }";

    fn expand_file(path: &std::path::Path, strategy: &str) -> String {
        let path = path.display().to_string();
        let strategy = format_ident!("{strategy}");
        expand(quote!(file = #path, strategy = #strategy)).to_string()
    }

    #[test]
    fn committed_plan_file_states_its_proven_bound() {
        let fz = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/p3dx.fz");
        for s in ["inline", "table"] {
            let out = expand_file(&fz, s);
            assert!(
                out.contains("proven by evaluating every one of the 2003001 integer inputs"),
                "{out}"
            );
            assert!(
                out.contains("measured when `p3dx.plan` was written"),
                "{out}"
            );
            // The compiler does not depend on fuzzy-runtime: no impls, and
            // the docs say why (tests/tests/outside_crate.rs builds a crate
            // that has them).
            assert!(!out.contains("for Fixed"), "{out}");
            assert!(
                out.contains("does not depend on `fuzzy-runtime`, so no `Controller` impls"),
                "{out}"
            );
        }
    }

    #[test]
    fn auto_takes_the_recorded_table_of_the_paper() {
        // Both strategies from `p3dx.plan`, the cheaper by the cost model.
        let fz = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/p3dx.fz");
        let out = expand_file(&fz, "auto");
        assert!(
            out.contains("auto took table as the cheapest by the cost model"),
            "{out}"
        );
        assert!(out.contains("V_L_TABLE"), "{out}");
        assert!(
            out.contains("measured when `p3dx.plan` was written"),
            "{out}"
        );
    }

    #[test]
    fn missing_and_stale_plan_files_are_said() {
        let dir = std::env::temp_dir().join(format!("fuzzy-expand-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let fz = dir.join("steer.fz");
        std::fs::write(&fz, STEER).unwrap();
        let out = expand_file(&fz, "table");
        assert!(out.contains("there is no plan file `steer.plan`"), "{out}");

        // A plan file for another text of the controller.
        let other = STEER.replace("Hard = -60", "Hard = -50");
        let c = fuzzy_dsl::compile(&other).controller.unwrap();
        let file = plan_file::prepare(&other, &c).unwrap();
        std::fs::write(plan_file::path_for(&fz), file.render()).unwrap();
        let out = expand_file(&fz, "table");
        assert!(out.contains("has no entry for this source"), "{out}");

        // The right one.
        let c = fuzzy_dsl::compile(STEER).controller.unwrap();
        let file = plan_file::prepare(STEER, &c).unwrap();
        std::fs::write(plan_file::path_for(&fz), file.render()).unwrap();
        let out = expand_file(&fz, "table");
        assert!(
            out.contains("measured when `steer.plan` was written"),
            "{out}"
        );

        // A damaged one: an error, not a panic.
        std::fs::write(plan_file::path_for(&fz), "[steer table]\nkey = 1\n").unwrap();
        let out = expand_file(&fz, "table");
        assert!(out.contains("compile_error"), "{out}");
        assert!(out.contains("cannot read the plan file"), "{out}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

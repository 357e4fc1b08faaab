//! The check pass: from the syntax tree to the checked IR, collecting every
//! problem at once.
//!
//! Stages, each adding to one list of diagnostics: constants (`consts`),
//! variables and their terms (`vars`), settings and defaults, then rules
//! (`rules`). A stage that meets a broken item skips what depends on it
//! instead of reporting the same problem twice.
//!
//! A file in the fixed-point class (`classic`, decided on the syntax) goes
//! through those stages and gets the [`ir::Controller`] and its engine; any
//! other goes through `engine`, which builds the
//! [`Engine`](crate::engine::Engine) directly, with the same care for
//! diagnostics, and no controller.

mod classic;
pub(crate) use engine::default_tolerance;
pub(crate) mod consts;
mod engine;
mod names;
mod rules;
mod vars;

use std::collections::HashMap;

use crate::diag::{Diagnostic, Diagnostics, Span};
use crate::ir;
use crate::syntax::ast::{self, Item};

/// The result of checking: the IR when there is no error, and every
/// diagnostic (warnings too) in source order.
#[derive(Debug, Clone)]
pub struct Checked {
    /// The engine, if there was no error.
    pub engine: Option<crate::engine::Engine>,
    /// The controller the fixed-point back ends compile, if there was no
    /// error and the engine is in their class.
    pub controller: Option<ir::Controller>,
    /// Why there is an engine but no controller: its first feature outside
    /// the fixed-point class.
    pub unsupported: Option<crate::engine::Unsupported>,
    /// Every error and warning.
    pub diagnostics: Diagnostics,
}

impl Checked {
    /// The result of a reader of another format: the engine, and the
    /// controller where [`Engine::to_controller`](crate::engine::Engine::to_controller)
    /// accepts it.
    pub fn from_engine(
        (engine, mut diagnostics): (Option<crate::engine::Engine>, Diagnostics),
    ) -> Checked {
        let engine = engine.filter(|e| {
            let over = e.check_limits();
            let ok = over.is_empty();
            diagnostics.0.extend(over.0);
            ok
        });
        let diagnostics = diagnostics.sorted();
        Checked {
            engine,
            controller: None,
            unsupported: None,
            diagnostics,
        }
        .projected()
    }

    /// Fills in the controller from the engine where the reader did not.
    fn projected(mut self) -> Checked {
        if let (Some(e), None) = (&self.engine, &self.controller) {
            match e.to_controller() {
                Ok(c) => self.controller = Some(c),
                Err(u) => self.unsupported = Some(u),
            }
        }
        self
    }
}

/// Parses and checks `source` in one go.
pub fn compile(source: &str) -> Checked {
    match crate::syntax::parse(source) {
        Ok(ast) => {
            let mut checked = check(&ast);
            if let Some(e) = &checked.engine {
                let bad = e.check_limits();
                if bad.has_errors() {
                    checked.engine = None;
                    checked.controller = None;
                    checked.diagnostics.0.extend(bad.0);
                    checked.diagnostics = checked.diagnostics.sorted();
                }
            }
            checked.projected()
        }
        Err(diagnostics) => Checked {
            engine: None,
            controller: None,
            unsupported: None,
            diagnostics,
        },
    }
}

/// Checks a parsed controller: a file in the fixed-point class (see
/// [`Checked::unsupported`]) gives the controller and its engine, any other
/// valid file the engine alone.
pub fn check(def: &ast::ControllerDef) -> Checked {
    match classic::outside(def) {
        None => check_classic(def),
        Some(why) => {
            let mut cx = Cx::default();
            let engine = engine::build(&mut cx, def);
            let diagnostics = cx.diags.sorted();
            let engine = engine.filter(|_| !diagnostics.has_errors());
            Checked {
                unsupported: engine.as_ref().map(|_| why),
                engine,
                controller: None,
                diagnostics,
            }
        }
    }
}

fn check_classic(def: &ast::ControllerDef) -> Checked {
    let mut cx = Cx::default();
    // A stage that finds a size limit exceeded stops the check there: the
    // later stages' work grows with the sizes the limits bound.
    let stopped = |cx: Cx| Checked {
        engine: None,
        controller: None,
        unsupported: None,
        diagnostics: cx.diags.sorted(),
    };
    let consts = consts::collect(&mut cx, def);
    if cx.over {
        return stopped(cx);
    }
    let scope = consts::Scope { consts: &consts };
    let (inputs, outputs) = vars::collect(&mut cx, def, &scope);
    if cx.over {
        return stopped(cx);
    }
    let settings = settings(&mut cx, def);
    let mut outputs = outputs;
    defaults_and_tolerances(&mut cx, def, &scope, &mut outputs);
    let rules = rules::collect(&mut cx, def, &inputs, &outputs);
    if cx.over {
        return stopped(cx);
    }
    names::check(&mut cx, def);

    let diagnostics = cx.diags.sorted();
    let controller = (!diagnostics.has_errors()).then(|| ir::Controller {
        name: def.name.name.clone(),
        inputs: inputs.into_iter().flatten().collect(),
        outputs: outputs.into_iter().flatten().collect(),
        rules,
        and: settings.and,
        strategy: settings.strategy,
    });
    Checked {
        engine: controller
            .as_ref()
            .map(crate::engine::Engine::from_controller),
        controller,
        unsupported: None,
        diagnostics,
    }
}

/// The checker's shared state.
#[derive(Default)]
pub(crate) struct Cx {
    pub(crate) diags: Diagnostics,
    /// Whether a size limit ([`crate::limits`]) was exceeded.
    pub(crate) over: bool,
}

impl Cx {
    pub(crate) fn error(&mut self, d: Diagnostic) {
        debug_assert!(d.is_error());
        self.diags.push(d);
    }

    /// Reports a size limit exceeded: the check stops after this stage.
    pub(crate) fn over_limit(&mut self, d: Diagnostic) {
        self.over = true;
        self.error(d);
    }

    pub(crate) fn warn(&mut self, d: Diagnostic) {
        self.diags.push(d);
    }

    /// Reports `name` defined twice; returns whether it was new.
    pub(crate) fn unique<'a>(
        &mut self,
        seen: &mut HashMap<&'a str, Span>,
        what: &str,
        id: &'a ast::Ident,
    ) -> bool {
        if let Some(first) = seen.get(id.name.as_str()) {
            self.error(
                Diagnostic::error(
                    id.span,
                    format!("{what} `{}` is defined twice", id.name),
                    "defined again here",
                )
                .with_label(*first, "first defined here"),
            );
            false
        } else {
            seen.insert(&id.name, id.span);
            true
        }
    }
}

struct Settings {
    and: ir::And,
    strategy: Option<ir::Strategy>,
}

fn settings(cx: &mut Cx, def: &ast::ControllerDef) -> Settings {
    let mut out = Settings {
        and: ir::And::Min,
        strategy: None,
    };
    let mut seen: HashMap<&str, Span> = HashMap::new();
    for item in &def.items {
        let Item::Setting { key, value, .. } = item else {
            continue;
        };
        let Some(value) = value.name() else {
            continue; // outside the class: not checked here
        };
        if !cx.unique(&mut seen, "setting", key) {
            continue;
        }
        match key.name.as_str() {
            "and" => match value.name.as_str() {
                "min" | "minimum" => out.and = ir::And::Min,
                "product" | "prod" | "algebraic_product" => out.and = ir::And::Product,
                other => cx.error(
                    Diagnostic::error(value.span, format!("unknown AND operator `{other}`"), "expected `min` or `product`")
                        .with_note("`and = min;` takes the smaller degree, as the paper's (11); `and = product;` multiplies them"),
                ),
            },
            "strategy" => match ir::Strategy::from_name(&value.name) {
                Some(s) => out.strategy = Some(s),
                None => cx.error(Diagnostic::error(
                    value.span,
                    format!("unknown strategy `{}`", value.name),
                    ir::Strategy::expected(),
                )),
            },
            other => cx.error(
                Diagnostic::error(key.span, format!("unknown setting `{other}`"), "not a setting")
                    .with_note("settings are `and = min | product;` and `strategy = inline | table | auto;`"),
            ),
        }
    }
    out
}

fn defaults_and_tolerances(
    cx: &mut Cx,
    def: &ast::ControllerDef,
    scope: &consts::Scope<'_>,
    outputs: &mut [Option<ir::Output>],
) {
    let index: HashMap<&str, usize> = def
        .items
        .iter()
        .filter_map(|i| {
            if let Item::Output(o) = i {
                Some(o)
            } else {
                None
            }
        })
        .enumerate()
        .map(|(k, o)| (o.name.name.as_str(), k))
        .collect();
    let mut given: HashMap<usize, Span> = HashMap::new();
    let mut tolerance_given: HashMap<Option<usize>, Span> = HashMap::new();
    let mut global_tolerance = None;
    for item in &def.items {
        match item {
            Item::Default {
                names,
                values,
                span,
            } => {
                if names.len() != values.len() {
                    cx.error(
                        Diagnostic::error(
                            *span,
                            format!(
                                "`default` names {} outputs but gives {} values",
                                names.len(),
                                values.len()
                            ),
                            "count these",
                        )
                        .with_note(
                            "write one value per output: `default (v_l, v_r) = (0.0, 0.0);`",
                        ),
                    );
                }
                for (name, value) in names.iter().zip(values) {
                    let Some(v) = scope.eval(cx, value) else {
                        continue;
                    };
                    if !vars::float_value(cx, value.span(), v, "the default") {
                        continue;
                    }
                    let Some(&k) = index.get(name.name.as_str()) else {
                        cx.error(unknown(name, "output", index.keys().copied()));
                        continue;
                    };
                    if let Some(first) = given.get(&k) {
                        cx.error(
                            Diagnostic::error(
                                name.span,
                                format!("output `{}` has two defaults", name.name),
                                "second default",
                            )
                            .with_label(*first, "first default"),
                        );
                        continue;
                    }
                    given.insert(k, name.span);
                    if let Some(o) = &mut outputs[k] {
                        o.default = v;
                        vars::check_output_value(cx, o, v, value.span(), "the default");
                    }
                }
            }
            Item::Tolerance {
                output,
                value,
                span,
            } => {
                let Some(v) = scope.eval(cx, value) else {
                    continue;
                };
                if v <= 0.0 {
                    cx.error(Diagnostic::error(
                        value.span(),
                        "a tolerance must be above zero",
                        "not above zero",
                    ));
                    continue;
                }
                let k = match output {
                    None => None,
                    Some(name) => match index.get(name.name.as_str()) {
                        Some(&k) => Some(k),
                        None => {
                            cx.error(unknown(name, "output", index.keys().copied()));
                            continue;
                        }
                    },
                };
                if let Some(first) = tolerance_given.insert(k, *span) {
                    cx.error(
                        Diagnostic::error(*span, "tolerance given twice", "second")
                            .with_label(first, "first"),
                    );
                    continue;
                }
                match k {
                    None => global_tolerance = Some(v),
                    Some(k) => {
                        if let Some(o) = &mut outputs[k] {
                            o.tolerance = v;
                        }
                    }
                }
            }
            _ => {}
        }
    }
    for (k, o) in outputs.iter_mut().enumerate() {
        let Some(o) = o else { continue };
        if !tolerance_given.contains_key(&Some(k))
            && let Some(t) = global_tolerance
        {
            o.tolerance = t;
        }
        if !given.contains_key(&k) {
            cx.error(
                Diagnostic::error(o.span, format!("output `{}` has no default", o.name), "declared here")
                    .with_note(format!(
                        "add `default {} = 0.0;` (or another value): it is returned where no rule fires",
                        o.name
                    )),
            );
        }
    }
}

/// "unknown X `name`", with the known names listed and the closest suggested.
pub(crate) fn unknown<'a>(
    id: &ast::Ident,
    what: &str,
    known: impl Iterator<Item = &'a str>,
) -> Diagnostic {
    unknown_of(id, what, None, known)
}

/// As [`unknown`], for a name that belongs to `owner` (a term of an input).
pub(crate) fn unknown_of<'a>(
    id: &ast::Ident,
    what: &str,
    owner: Option<&str>,
    known: impl Iterator<Item = &'a str>,
) -> Diagnostic {
    let mut known: Vec<&str> = known.collect();
    known.sort();
    let of = owner.map(|o| format!(" of {o}")).unwrap_or_default();
    let mut d = Diagnostic::error(
        id.span,
        format!("unknown {what} `{}`{of}", id.name),
        format!("no {what}{of} is called this"),
    );
    if let Some(best) = known
        .iter()
        .map(|k| (edit_distance(k, &id.name), *k))
        .filter(|(d, k)| *d <= 2.max(k.len() / 3))
        .min()
    {
        d = d.with_note(format!("did you mean `{}`?", best.1));
    }
    if known.is_empty() {
        d.with_note(format!("no {what}{of} is declared"))
    } else {
        d.with_note(format!(
            "{what}s{of}: {}",
            known
                .iter()
                .map(|k| format!("`{k}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ))
    }
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur.push(sub.min(prev[j + 1] + 1).min(cur[j] + 1));
        }
        prev = cur;
    }
    prev[b.len()]
}

/// The T-norm called `name` in `.fz`: fuzzylite's name in snake case, or
/// `min`, `product` (`prod`).
pub(crate) fn tnorm(name: &str) -> Option<crate::engine::TNorm> {
    use crate::engine::TNorm;
    match name {
        "min" => Some(TNorm::Minimum),
        "product" | "prod" => Some(TNorm::AlgebraicProduct),
        _ => TNorm::ALL.into_iter().find(|t| tnorm_name(*t) == name),
    }
}

/// The S-norm called `name` in `.fz`: fuzzylite's name in snake case, or
/// `max`.
pub(crate) fn snorm(name: &str) -> Option<crate::engine::SNorm> {
    use crate::engine::SNorm;
    match name {
        "max" => Some(SNorm::Maximum),
        _ => SNorm::ALL.into_iter().find(|t| snorm_name(*t) == name),
    }
}

/// fuzzylite's name of `t` in snake case: `algebraic_product`.
pub(crate) fn tnorm_name(t: crate::engine::TNorm) -> &'static str {
    use crate::engine::TNorm;
    match t {
        TNorm::Minimum => "minimum",
        TNorm::AlgebraicProduct => "algebraic_product",
        TNorm::BoundedDifference => "bounded_difference",
        TNorm::DrasticProduct => "drastic_product",
        TNorm::EinsteinProduct => "einstein_product",
        TNorm::HamacherProduct => "hamacher_product",
        TNorm::NilpotentMinimum => "nilpotent_minimum",
    }
}

/// fuzzylite's name of `s` in snake case: `algebraic_sum`.
pub(crate) fn snorm_name(s: crate::engine::SNorm) -> &'static str {
    use crate::engine::SNorm;
    match s {
        SNorm::Maximum => "maximum",
        SNorm::AlgebraicSum => "algebraic_sum",
        SNorm::BoundedSum => "bounded_sum",
        SNorm::DrasticSum => "drastic_sum",
        SNorm::EinsteinSum => "einstein_sum",
        SNorm::HamacherSum => "hamacher_sum",
        SNorm::NilpotentMaximum => "nilpotent_maximum",
        SNorm::NormalizedSum => "normalized_sum",
        SNorm::UnboundedSum => "unbounded_sum",
    }
}

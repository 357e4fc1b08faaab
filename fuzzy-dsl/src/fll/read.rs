//! Reading FLL: fuzzylite 6's `FllImporter`, with a diagnostic at the
//! token for everything it cannot read.
//!
//! A line is `key: value`; `#` starts a comment. `Engine:`,
//! `InputVariable:`, `OutputVariable:` and `RuleBlock:` start a section;
//! the properties after it belong to it. Rules and `Function` formulas are
//! resolved once every variable is read, so they may name any of them (a
//! formula only those declared before its own variable, as fuzzylite
//! resolves it).
//!
//! Where fuzzylite logs a rule it cannot load and goes on without it, or
//! throws while evaluating (a rule using `and` in a block whose conjunction
//! is `none`), this reader refuses the file with an error at the token.

use crate::diag::{Diagnostic, Diagnostics, Num};
use crate::engine::{
    Activation, Antecedent, Conclusion, Defuzzifier, Engine, Function, Hedge, InputVariable,
    OutputVariable, Proposition, Rule, RuleBlock, SNorm, TNorm, Term, TermKind, VarRef,
    WeightedKind,
};
use crate::{Span, limits};

pub use crate::limits::MAX_RESOLUTION;

/// The most diagnostics one read reports: each costs a pass over the
/// source to render.
pub const MAX_DIAGNOSTICS: usize = 100;

/// Reads an FLL engine; the engine when there is no error, and every
/// diagnostic (spans are byte offsets into `source`).
pub fn read(source: &str) -> (Option<Engine>, Diagnostics) {
    let mut r = Reader::default();
    if source.len() > limits::MAX_SOURCE_BYTES {
        r.error(
            Span::new(0, 0),
            format!(
                "the source is {} bytes, more than the {} accepted",
                source.len(),
                limits::MAX_SOURCE_BYTES
            ),
            "too long",
        );
        return (None, r.diags);
    }
    r.read(source);
    let engine = r.finish();
    let mut diags = r.diags.sorted();
    if diags.len() > MAX_DIAGNOSTICS {
        let more = diags.len() - MAX_DIAGNOSTICS;
        diags.0.truncate(MAX_DIAGNOSTICS);
        let end = source.len();
        diags.push(Diagnostic::error(
            Span::new(end, end),
            format!("{more} more errors not shown"),
            "after the errors above",
        ));
    }
    if diags.has_errors() {
        (None, diags)
    } else {
        (engine, diags)
    }
}

/// A word of the source and where it is.
#[derive(Debug, Clone, Copy)]
struct Tok<'a> {
    s: &'a str,
    span: Span,
}

/// The whitespace-separated words of `text`, which starts at byte `base`.
fn words(text: &str, base: usize) -> Vec<Tok<'_>> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in text
        .char_indices()
        .chain(std::iter::once((text.len(), ' ')))
    {
        match (c.is_whitespace(), start) {
            (true, Some(s)) => {
                out.push(Tok {
                    s: &text[s..i],
                    span: Span::new(base + s, base + i),
                });
                start = None;
            }
            (false, None) => start = Some(i),
            _ => {}
        }
    }
    out
}

/// `text` trimmed, with where it starts.
fn trimmed(text: &str, base: usize) -> Tok<'_> {
    let lead = text.len() - text.trim_start().len();
    let s = text.trim();
    Tok {
        s,
        span: Span::new(base + lead, base + lead + s.len()),
    }
}

/// A rule as written, resolved at the end.
struct PendingRule<'a> {
    block: usize,
    text: Tok<'a>,
}

/// A `Function` term's formula, parsed at the end.
struct PendingFunction<'a> {
    var: VarRef,
    term: usize,
    formula: Tok<'a>,
    /// How many inputs and outputs were declared before the term's
    /// variable: fuzzylite 6 resolves a formula's names among those.
    before: (usize, usize),
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Section {
    None,
    Engine,
    Input(usize),
    Output(usize),
    Block(usize),
    /// A section past a limit: its properties are skipped.
    Ignored,
}

#[derive(Default)]
struct Reader<'a> {
    diags: Diagnostics,
    engine: Option<(String, Span)>,
    description: String,
    inputs: Vec<InputVariable>,
    outputs: Vec<OutputVariable>,
    blocks: Vec<RuleBlock>,
    /// Whether each variable's range was given (inputs, outputs).
    ranged: (Vec<bool>, Vec<bool>),
    rules: Vec<PendingRule<'a>>,
    functions: Vec<PendingFunction<'a>>,
    /// Variables and terms that were refused, so that a rule naming them
    /// adds no second error.
    failed_vars: Vec<String>,
    failed_terms: Vec<(VarRef, String)>,
    /// Blocks whose conjunction (`true`) or disjunction could not be read.
    failed_norms: Vec<(usize, bool)>,
}

impl<'a> Reader<'a> {
    fn error(&mut self, span: Span, message: impl Into<String>, label: impl Into<String>) {
        self.diags.push(Diagnostic::error(span, message, label));
    }

    fn read(&mut self, source: &'a str) {
        let mut section = Section::None;
        let mut offset = 0;
        for raw in source.split_inclusive('\n') {
            let base = offset;
            offset += raw.len();
            let line = raw.split('#').next().unwrap_or("");
            let line = line.trim_end_matches(['\n', '\r']);
            if line.trim().is_empty() {
                continue;
            }
            let Some(colon) = line.find(':') else {
                let t = trimmed(line, base);
                self.error(
                    t.span,
                    format!("expected `key: value`, found `{}`", clip(t.s)),
                    "no `:` on this line",
                );
                continue;
            };
            let key = trimmed(&line[..colon], base);
            let value = trimmed(&line[colon + 1..], base + colon + 1);
            section = self.line(section, key, value);
        }
    }

    /// One `key: value` line in `section`; the section after it.
    fn line(&mut self, section: Section, key: Tok<'a>, value: Tok<'a>) -> Section {
        match key.s {
            "Engine" => {
                if let Some((_, first)) = &self.engine {
                    let first = *first;
                    self.diags.push(
                        Diagnostic::error(key.span, "a second `Engine:`", "one engine per file")
                            .with_label(first, "the first"),
                    );
                    return Section::Ignored;
                }
                self.engine = Some((value.s.to_string(), key.span));
                return Section::Engine;
            }
            "InputVariable" | "OutputVariable" | "RuleBlock" => {
                if self.engine.is_none() {
                    self.error(
                        key.span,
                        "expected `Engine:` before the first section",
                        "no `Engine:` line before this",
                    );
                    self.engine = Some((String::new(), key.span));
                }
                return self.section(key, value);
            }
            _ => {}
        }
        match section {
            Section::None => {
                self.error(
                    key.span,
                    format!("expected `Engine:`, found `{}:`", clip(key.s)),
                    "outside any section",
                );
                Section::Ignored
            }
            Section::Ignored => section,
            Section::Engine => {
                match key.s {
                    "description" => self.description = value.s.to_string(),
                    _ => self.unknown_key(key, "Engine", &["description"]),
                }
                section
            }
            Section::Input(i) => {
                self.input_property(i, key, value);
                section
            }
            Section::Output(o) => {
                self.output_property(o, key, value);
                section
            }
            Section::Block(b) => {
                self.block_property(b, key, value);
                section
            }
        }
    }

    fn unknown_key(&mut self, key: Tok<'_>, what: &str, known: &[&str]) {
        self.diags.push(
            Diagnostic::error(
                key.span,
                format!("unknown property `{}` of {what}", clip(key.s)),
                "not a property here",
            )
            .with_note(format!("expected one of: {}", known.join(", "))),
        );
    }

    /// A name of a variable, term or block: fuzzylite's valid names.
    fn name(&mut self, t: Tok<'_>, what: &str, empty_ok: bool) -> bool {
        if t.s.is_empty() {
            if empty_ok {
                return true;
            }
            self.error(
                t.span,
                format!("expected the {what}'s name"),
                "missing name",
            );
            return false;
        }
        if t.s.len() > limits::MAX_NAME_BYTES {
            self.diags.push(
                Diagnostic::error(
                    t.span,
                    format!(
                        "the {what}'s name is {} bytes, more than the {} accepted",
                        t.s.len(),
                        limits::MAX_NAME_BYTES
                    ),
                    "name too long",
                )
                .with_note("shorten it, or raise fuzzy_dsl::limits::MAX_NAME_BYTES"),
            );
            return false;
        }
        if let Some((k, c)) =
            t.s.char_indices()
                .find(|&(_, c)| !(c.is_ascii_alphanumeric() || c == '_' || c == '.'))
        {
            let at = Span::new(t.span.start + k, t.span.start + k + c.len_utf8());
            self.diags.push(
                Diagnostic::error(
                    at,
                    format!("`{}` is not a valid {what} name", clip(t.s)),
                    format!("`{}` is not allowed in a name", c.escape_debug()),
                )
                .with_note("fuzzylite's names are letters, digits, `_` and `.`"),
            );
            return false;
        }
        true
    }

    fn duplicate_variable(&mut self, t: Tok<'_>) -> bool {
        let first = self
            .inputs
            .iter()
            .map(|v| (&v.name, v.span))
            .chain(self.outputs.iter().map(|v| (&v.name, v.span)))
            .find(|(n, _)| n.as_str() == t.s)
            .map(|(_, s)| s);
        if let Some(first) = first {
            self.diags.push(
                Diagnostic::error(
                    t.span,
                    format!("a second variable `{}`", t.s),
                    "already declared",
                )
                .with_label(first, "first declared here"),
            );
            return true;
        }
        false
    }

    fn section(&mut self, key: Tok<'a>, value: Tok<'a>) -> Section {
        let (what, limit, count) = match key.s {
            "InputVariable" => ("input", limits::MAX_INPUTS, self.inputs.len()),
            "OutputVariable" => ("output", limits::MAX_OUTPUTS, self.outputs.len()),
            _ => ("rule block", usize::MAX, self.blocks.len()),
        };
        let is_block = key.s == "RuleBlock";
        if !is_block {
            // Refused below or not, a rule naming it needs no second error.
            self.failed_vars.push(value.s.to_string());
        }
        if !self.name(value, what, is_block) {
            return Section::Ignored;
        }
        if !is_block && self.duplicate_variable(value) {
            return Section::Ignored;
        }
        if count >= limit {
            self.diags.push(
                Diagnostic::error(
                    key.span,
                    format!("more than {limit} {what}s"),
                    format!("{what} {} of at most {limit}", count + 1),
                )
                .with_note(format!(
                    "raise fuzzy_dsl::limits::MAX_{}S if a controller needs more",
                    what.to_ascii_uppercase()
                )),
            );
            return Section::Ignored;
        }
        let span = key.span.to(value.span);
        let name = value.s.to_string();
        match key.s {
            "InputVariable" => {
                self.inputs.push(InputVariable::fuzzylite(name, span));
                self.ranged.0.push(false);
                self.failed_vars.pop();
                Section::Input(self.inputs.len() - 1)
            }
            "OutputVariable" => {
                self.outputs.push(OutputVariable::fuzzylite(name, span));
                self.ranged.1.push(false);
                self.failed_vars.pop();
                Section::Output(self.outputs.len() - 1)
            }
            _ => {
                self.blocks.push(RuleBlock {
                    name,
                    description: String::new(),
                    enabled: true,
                    conjunction: None,
                    disjunction: None,
                    implication: None,
                    activation: Activation::General,
                    rules: Vec::new(),
                    span,
                });
                Section::Block(self.blocks.len() - 1)
            }
        }
    }

    fn input_property(&mut self, i: usize, key: Tok<'a>, value: Tok<'a>) {
        match key.s {
            "description" => self.inputs[i].description = value.s.to_string(),
            "enabled" => {
                if let Some(b) = self.boolean(value) {
                    self.inputs[i].enabled = b;
                }
            }
            "range" => {
                // A bad range is reported here, not again as a missing one.
                self.ranged.0[i] = true;
                if let Some(r) = self.range(value) {
                    self.inputs[i].range = r;
                }
            }
            "lock-range" => {
                if let Some(b) = self.boolean(value) {
                    self.inputs[i].lock_range = b;
                }
            }
            "term" => {
                let n = self.inputs[i].terms.len();
                match self.term(VarRef::Input(i), n, value) {
                    Some(t) => self.inputs[i].terms.push(t),
                    None => {
                        let name = value.s.split_whitespace().next().unwrap_or("");
                        self.failed_terms.push((VarRef::Input(i), name.to_string()));
                    }
                }
            }
            _ => self.unknown_key(
                key,
                "an input variable",
                &["description", "enabled", "range", "lock-range", "term"],
            ),
        }
    }

    fn output_property(&mut self, o: usize, key: Tok<'a>, value: Tok<'a>) {
        match key.s {
            "description" => self.outputs[o].description = value.s.to_string(),
            "enabled" => {
                if let Some(b) = self.boolean(value) {
                    self.outputs[o].enabled = b;
                }
            }
            "range" => {
                // A bad range is reported here, not again as a missing one.
                self.ranged.1[o] = true;
                if let Some(r) = self.range(value) {
                    self.outputs[o].range = r;
                }
            }
            "lock-range" => {
                if let Some(b) = self.boolean(value) {
                    self.outputs[o].lock_range = b;
                }
            }
            "lock-previous" => {
                if let Some(b) = self.boolean(value) {
                    self.outputs[o].lock_previous = b;
                }
            }
            "default" => {
                if let Some(v) = self.single_number(value, "a default value") {
                    self.outputs[o].default = v;
                }
            }
            "aggregation" => {
                if let Some(s) = self.snorm(value, "aggregation") {
                    self.outputs[o].aggregation = s;
                }
            }
            "defuzzifier" => {
                if let Some(d) = self.defuzzifier(value) {
                    self.outputs[o].defuzzifier = d;
                }
            }
            "term" => {
                let n = self.outputs[o].terms.len();
                match self.term(VarRef::Output(o), n, value) {
                    Some(t) => self.outputs[o].terms.push(t),
                    None => {
                        let name = value.s.split_whitespace().next().unwrap_or("");
                        self.failed_terms
                            .push((VarRef::Output(o), name.to_string()));
                    }
                }
            }
            "accumulation" | "lock-valid" => {
                let new = if key.s == "accumulation" {
                    "aggregation"
                } else {
                    "lock-previous"
                };
                self.diags.push(
                    Diagnostic::error(
                        key.span,
                        format!("`{}` is fuzzylite 5's property", key.s),
                        "not fuzzylite 6's",
                    )
                    .with_note(format!("fuzzylite 6 calls it `{new}`")),
                );
            }
            _ => self.unknown_key(
                key,
                "an output variable",
                &[
                    "description",
                    "enabled",
                    "range",
                    "lock-range",
                    "aggregation",
                    "defuzzifier",
                    "default",
                    "lock-previous",
                    "term",
                ],
            ),
        }
    }

    fn block_property(&mut self, b: usize, key: Tok<'a>, value: Tok<'a>) {
        match key.s {
            "description" => self.blocks[b].description = value.s.to_string(),
            "enabled" => {
                if let Some(e) = self.boolean(value) {
                    self.blocks[b].enabled = e;
                }
            }
            "conjunction" => match self.tnorm(value, "conjunction") {
                Some(t) => self.blocks[b].conjunction = t,
                None => self.failed_norms.push((b, true)),
            },
            "implication" => {
                if let Some(t) = self.tnorm(value, "implication") {
                    self.blocks[b].implication = t;
                }
            }
            "disjunction" => match self.snorm(value, "disjunction") {
                Some(s) => self.blocks[b].disjunction = s,
                None => self.failed_norms.push((b, false)),
            },
            "activation" => match value.s {
                // fuzzylite 6 activates a block without one as General.
                "General" | "none" => self.blocks[b].activation = Activation::General,
                "First" | "Last" | "Highest" | "Lowest" | "Proportional" | "Threshold" => {
                    self.diags.push(
                        Diagnostic::error(
                            value.span,
                            format!("the activation method `{}` is not supported", value.s),
                            "not supported",
                        )
                        .with_note("only `General` (every rule, in order) is supported"),
                    );
                }
                _ => {
                    self.diags.push(
                        Diagnostic::error(
                            value.span,
                            format!("unknown activation method `{}`", clip(value.s)),
                            "expected an activation method",
                        )
                        .with_note("only `General` (every rule, in order) is supported"),
                    );
                }
            },
            "rule" => {
                let total = self.rules.len();
                if total >= limits::MAX_RULES {
                    if total == limits::MAX_RULES {
                        self.diags.push(
                            Diagnostic::error(
                                value.span,
                                format!("more than {} rules", limits::MAX_RULES),
                                "one rule too many",
                            )
                            .with_note(
                                "raise fuzzy_dsl::limits::MAX_RULES if a controller needs more",
                            ),
                        );
                        // Counted once; the rest are skipped.
                        self.rules.push(PendingRule {
                            block: usize::MAX,
                            text: value,
                        });
                    }
                    return;
                }
                self.rules.push(PendingRule {
                    block: b,
                    text: value,
                });
            }
            _ => self.unknown_key(
                key,
                "a rule block",
                &[
                    "description",
                    "enabled",
                    "conjunction",
                    "disjunction",
                    "implication",
                    "activation",
                    "rule",
                ],
            ),
        }
    }

    fn boolean(&mut self, v: Tok<'_>) -> Option<bool> {
        match v.s {
            "true" => Some(true),
            "false" => Some(false),
            _ => {
                self.error(
                    v.span,
                    format!("expected `true` or `false`, found `{}`", clip(v.s)),
                    "not a boolean",
                );
                None
            }
        }
    }

    /// A number as fuzzylite reads one: decimal, `nan`, `inf`, `-inf`.
    fn number(&mut self, t: Tok<'_>, what: &str) -> Option<f64> {
        match parse_number(t.s) {
            Some(v) => Some(v),
            None => {
                self.diags.push(
                    Diagnostic::error(
                        t.span,
                        format!("expected {what}, found `{}`", clip(t.s)),
                        "not a number",
                    )
                    .with_note("numbers are decimal (`-1.5`, `2e-3`), `nan`, `inf` or `-inf`"),
                );
                None
            }
        }
    }

    fn single_number(&mut self, v: Tok<'_>, what: &str) -> Option<f64> {
        let w = words(v.s, v.span.start);
        match w.as_slice() {
            [t] => self.number(*t, what),
            [] => {
                self.error(v.span, format!("expected {what}"), "missing number");
                None
            }
            [_, extra, ..] => {
                self.error(
                    extra.span,
                    format!("expected one number, {what}"),
                    "unexpected after the number",
                );
                None
            }
        }
    }

    fn range(&mut self, v: Tok<'_>) -> Option<(f64, f64)> {
        let w = words(v.s, v.span.start);
        match w.as_slice() {
            [a, b] => {
                let lo = self.number(*a, "the range's minimum");
                let hi = self.number(*b, "the range's maximum");
                Some((lo?, hi?))
            }
            [_, _, extra, ..] => {
                self.error(
                    extra.span,
                    "expected a range `MIN MAX`",
                    "unexpected after the maximum",
                );
                None
            }
            _ => {
                self.error(
                    v.span,
                    "expected a range `MIN MAX`",
                    format!("{} number(s), expected 2", w.len()),
                );
                None
            }
        }
    }

    fn tnorm(&mut self, v: Tok<'_>, what: &str) -> Option<Option<TNorm>> {
        if v.s == "none" {
            return Some(None);
        }
        if let Some(t) = TNorm::from_name(v.s) {
            return Some(Some(t));
        }
        let names: Vec<&str> = TNorm::ALL.iter().map(|t| t.name()).collect();
        self.diags.push(
            Diagnostic::error(
                v.span,
                format!("unknown T-norm `{}` for the {what}", clip(v.s)),
                "expected a T-norm",
            )
            .with_note(format!("expected `none` or one of: {}", names.join(", "))),
        );
        None
    }

    fn snorm(&mut self, v: Tok<'_>, what: &str) -> Option<Option<SNorm>> {
        if v.s == "none" {
            return Some(None);
        }
        if let Some(s) = SNorm::from_name(v.s) {
            return Some(Some(s));
        }
        let names: Vec<&str> = SNorm::ALL.iter().map(|s| s.name()).collect();
        self.diags.push(
            Diagnostic::error(
                v.span,
                format!("unknown S-norm `{}` for the {what}", clip(v.s)),
                "expected an S-norm",
            )
            .with_note(format!("expected `none` or one of: {}", names.join(", "))),
        );
        None
    }

    fn defuzzifier(&mut self, v: Tok<'_>) -> Option<Option<Defuzzifier>> {
        let w = words(v.s, v.span.start);
        let Some(name) = w.first() else {
            self.error(v.span, "expected a defuzzifier", "missing defuzzifier");
            return None;
        };
        if let Some(extra) = w.get(2) {
            self.error(
                extra.span,
                "expected `NAME [RESOLUTION]` or `NAME [TYPE]`",
                "unexpected",
            );
            return None;
        }
        let param = w.get(1);
        if name.s == "none" {
            if let Some(p) = param {
                self.error(p.span, "`none` takes no parameter", "unexpected");
                return None;
            }
            return Some(None);
        }
        if let Some(d) = Defuzzifier::integral(name.s, Defuzzifier::DEFAULT_RESOLUTION) {
            let Some(p) = param else {
                return Some(Some(d));
            };
            let r = self.number(*p, "the resolution")?;
            if !(r >= 1.0 && r <= MAX_RESOLUTION as f64) {
                self.error(
                    p.span,
                    format!(
                        "the resolution must be from 1 to {MAX_RESOLUTION}, not {}",
                        Num(r)
                    ),
                    "resolution out of bounds",
                );
                return None;
            }
            // fuzzylite reads it as a number and keeps its integer part.
            return Defuzzifier::integral(name.s, r as u32).map(Some);
        }
        if name.s == "WeightedAverage" || name.s == "WeightedSum" {
            let kind = match param {
                None => WeightedKind::Automatic,
                Some(p) => match WeightedKind::from_name(p.s) {
                    Some(k) => k,
                    None => {
                        self.diags.push(
                            Diagnostic::error(
                                p.span,
                                format!("unknown weighted defuzzifier type `{}`", clip(p.s)),
                                "expected a type",
                            )
                            .with_note("expected Automatic, TakagiSugeno or Tsukamoto"),
                        );
                        return None;
                    }
                },
            };
            return Some(Some(if name.s == "WeightedAverage" {
                Defuzzifier::WeightedAverage { kind }
            } else {
                Defuzzifier::WeightedSum { kind }
            }));
        }
        self.diags.push(
            Diagnostic::error(
                name.span,
                format!("unknown defuzzifier `{}`", clip(name.s)),
                "expected a defuzzifier",
            )
            .with_note(
                "expected `none`, Centroid, Bisector, MeanOfMaximum, SmallestOfMaximum, \
                 LargestOfMaximum, WeightedAverage or WeightedSum",
            ),
        );
        None
    }

    /// `term: NAME CLASS PARAMETERS...` of variable `var`, which has `n`
    /// terms so far.
    fn term(&mut self, var: VarRef, n: usize, v: Tok<'a>) -> Option<Term> {
        let w = words(v.s, v.span.start);
        let Some(&name) = w.first() else {
            self.error(
                v.span,
                "expected `NAME CLASS PARAMETERS...`",
                "missing term",
            );
            return None;
        };
        if !self.name(name, "term", false) {
            return None;
        }
        let Some(&class) = w.get(1) else {
            self.error(
                name.span,
                format!("expected the class of term `{}` after its name", name.s),
                "missing class",
            );
            return None;
        };
        let terms = match var {
            VarRef::Input(i) => &self.inputs[i].terms,
            VarRef::Output(o) => &self.outputs[o].terms,
        };
        if let Some(first) = terms.iter().find(|t| t.name == name.s) {
            let first = first.span;
            self.diags.push(
                Diagnostic::error(
                    name.span,
                    format!("a second term `{}`", name.s),
                    "already defined in this variable",
                )
                .with_label(first, "first defined here"),
            );
            return None;
        }
        if n >= limits::MAX_TERMS {
            self.diags.push(
                Diagnostic::error(
                    name.span,
                    format!("more than {} terms in one variable", limits::MAX_TERMS),
                    "one term too many",
                )
                .with_note("raise fuzzy_dsl::limits::MAX_TERMS if a controller needs more"),
            );
            return None;
        }
        let span = v.span;
        let params = &w[2..];
        if class.s == "Function" {
            let Some(first) = params.first() else {
                self.error(
                    class.span,
                    "expected the formula of the Function term",
                    "missing formula",
                );
                return None;
            };
            let end = v.span.end;
            let text = &v.s[first.span.start - v.span.start..];
            let before = match var {
                VarRef::Input(i) => (i, self.outputs.len()),
                VarRef::Output(o) => (self.inputs.len(), o),
            };
            self.functions.push(PendingFunction {
                var,
                term: n,
                before,
                formula: Tok {
                    s: text,
                    span: Span::new(first.span.start, end),
                },
            });
            return Some(Term {
                name: name.s.to_string(),
                kind: TermKind::Constant { value: f64::NAN },
                height: 1.0,
                span,
            });
        }
        let mut nums = Vec::with_capacity(params.len());
        let mut bad = false;
        for p in params {
            match self.number(*p, &format!("a parameter of the {} term", class.s)) {
                Some(x) => nums.push(x),
                None => bad = true,
            }
        }
        let arity: usize = match class.s {
            "Triangle" => 3,
            "Trapezoid" | "PiShape" | "SigmoidDifference" | "SigmoidProduct"
            | "GaussianProduct" => 4,
            "Rectangle" | "Ramp" | "Gaussian" | "SShape" | "ZShape" | "Sigmoid" | "Cosine"
            | "Concave" | "Spike" | "Binary" => 2,
            "Bell" => 3,
            "Constant" => 1,
            "Discrete" | "Linear" => 0,
            _ => {
                self.diags.push(
                    Diagnostic::error(
                        class.span,
                        format!("unknown term class `{}`", clip(class.s)),
                        "expected a term class",
                    )
                    .with_note(
                        "expected one of: Triangle, Trapezoid, Rectangle, Ramp, Discrete, \
                         Gaussian, GaussianProduct, Bell, PiShape, SShape, ZShape, Sigmoid, \
                         SigmoidDifference, SigmoidProduct, Cosine, Concave, Spike, Binary, \
                         Constant, Linear, Function",
                    ),
                );
                return None;
            }
        };
        if bad {
            return None;
        }
        let mut height = 1.0;
        let kind = match class.s {
            "Discrete" => {
                if nums.len() % 2 == 1 {
                    height = nums.pop().unwrap_or(1.0);
                }
                if nums.is_empty() {
                    self.error(
                        class.span,
                        "a Discrete term needs at least one `x y` point",
                        "no points",
                    );
                    return None;
                }
                let points: Vec<(f64, f64)> = nums.chunks(2).map(|p| (p[0], p[1])).collect();
                if let Some(k) = points
                    .windows(2)
                    .position(|p| p[0].0.partial_cmp(&p[1].0).is_none_or(|o| o.is_gt()))
                {
                    let at = params.get(2 * k + 2).map_or(class.span, |t| t.span);
                    self.error(
                        at,
                        "a Discrete term's points must be in increasing order of x",
                        "x smaller than the point before",
                    );
                    return None;
                }
                TermKind::Discrete { points }
            }
            "Linear" => TermKind::Linear { coefficients: nums },
            "Constant" => {
                if nums.len() != 1 {
                    self.error(
                        params.get(1).map_or(class.span, |t| t.span),
                        format!(
                            "a Constant term takes 1 parameter, its value; found {}",
                            nums.len()
                        ),
                        "expected one number",
                    );
                    return None;
                }
                TermKind::Constant { value: nums[0] }
            }
            _ => {
                if nums.len() != arity && nums.len() != arity + 1 {
                    let at = params.get(arity + 1).map_or(
                        params.last().map_or(class.span, |t| class.span.to(t.span)),
                        |t| t.span,
                    );
                    self.error(
                        at,
                        format!(
                            "a {} term takes {arity} parameters and an optional height; found {}",
                            class.s,
                            nums.len()
                        ),
                        format!("expected {arity} or {} numbers", arity + 1),
                    );
                    return None;
                }
                if nums.len() > arity {
                    height = nums[arity];
                }
                let p = &nums;
                match class.s {
                    "Triangle" => TermKind::Triangle {
                        a: p[0],
                        b: p[1],
                        c: p[2],
                    },
                    "Trapezoid" => TermKind::Trapezoid {
                        a: p[0],
                        b: p[1],
                        c: p[2],
                        d: p[3],
                    },
                    "Rectangle" => TermKind::Rectangle {
                        start: p[0],
                        end: p[1],
                    },
                    "Ramp" => TermKind::Ramp {
                        start: p[0],
                        end: p[1],
                    },
                    "Gaussian" => TermKind::Gaussian {
                        mean: p[0],
                        sd: p[1],
                    },
                    "GaussianProduct" => TermKind::GaussianProduct {
                        mean_a: p[0],
                        sd_a: p[1],
                        mean_b: p[2],
                        sd_b: p[3],
                    },
                    "Bell" => TermKind::Bell {
                        center: p[0],
                        width: p[1],
                        slope: p[2],
                    },
                    "PiShape" => TermKind::PiShape {
                        bottom_left: p[0],
                        top_left: p[1],
                        top_right: p[2],
                        bottom_right: p[3],
                    },
                    "SShape" => TermKind::SShape {
                        start: p[0],
                        end: p[1],
                    },
                    "ZShape" => TermKind::ZShape {
                        start: p[0],
                        end: p[1],
                    },
                    "Sigmoid" => TermKind::Sigmoid {
                        inflection: p[0],
                        slope: p[1],
                    },
                    "SigmoidDifference" => TermKind::SigmoidDifference {
                        left: p[0],
                        rising: p[1],
                        falling: p[2],
                        right: p[3],
                    },
                    "SigmoidProduct" => TermKind::SigmoidProduct {
                        left: p[0],
                        rising: p[1],
                        falling: p[2],
                        right: p[3],
                    },
                    "Cosine" => TermKind::Cosine {
                        center: p[0],
                        width: p[1],
                    },
                    "Concave" => TermKind::Concave {
                        inflection: p[0],
                        end: p[1],
                    },
                    "Spike" => TermKind::Spike {
                        center: p[0],
                        width: p[1],
                    },
                    _ => TermKind::Binary {
                        start: p[0],
                        direction: p[1],
                    },
                }
            }
        };
        Some(Term {
            name: name.s.to_string(),
            kind,
            height,
            span,
        })
    }

    /// Checks ranges, parses the formulas, resolves the rules and builds the
    /// engine.
    fn finish(&mut self) -> Option<Engine> {
        let Some((name, _)) = self.engine.take() else {
            self.error(Span::new(0, 0), "expected `Engine: NAME`", "no engine here");
            return None;
        };
        for (v, ranged) in self.inputs.iter().zip(&self.ranged.0) {
            if !ranged {
                let span = v.span;
                let msg = format!("input `{}` has no range", v.name);
                self.diags.push(
                    Diagnostic::error(span, msg, "missing `range: MIN MAX`")
                        .with_note("add `range: MIN MAX` to the variable"),
                );
            }
        }
        for (v, ranged) in self.outputs.iter().zip(&self.ranged.1) {
            if !ranged {
                let span = v.span;
                let msg = format!("output `{}` has no range", v.name);
                self.diags.push(
                    Diagnostic::error(span, msg, "missing `range: MIN MAX`")
                        .with_note("add `range: MIN MAX` to the variable"),
                );
            }
        }
        let functions = std::mem::take(&mut self.functions);
        for f in functions {
            let (ni, no) = f.before;
            let lookup = |n: &str| variable(&self.inputs[..ni], &self.outputs[..no], n);
            match Function::parse(f.formula.s, &lookup) {
                Ok(func) => {
                    let term = match f.var {
                        VarRef::Input(i) => &mut self.inputs[i].terms[f.term],
                        VarRef::Output(o) => &mut self.outputs[o].terms[f.term],
                    };
                    term.kind = TermKind::Function(func);
                }
                Err(e) => {
                    let at = f.formula.span.start + e.offset.min(f.formula.s.len());
                    let end = f.formula.s[e.offset.min(f.formula.s.len())..]
                        .chars()
                        .next()
                        .map_or(at, |c| at + c.len_utf8());
                    let mut d = Diagnostic::error(
                        Span::new(at, end),
                        format!("in the formula of a Function term: {}", e.message),
                        "here",
                    );
                    let later = self.inputs[ni..]
                        .iter()
                        .map(|v| &v.name)
                        .chain(self.outputs[no..].iter().map(|v| &v.name))
                        .find(|n| f.formula.s.contains(n.as_str()));
                    if let Some(n) = later {
                        d = d.with_note(format!(
                            "a formula names only the variables declared before its own \
                             (fuzzylite 6 resolves them as it reads the term); `{n}` is not"
                        ));
                    }
                    self.diags.push(d);
                }
            }
        }
        let rules = std::mem::take(&mut self.rules);
        for r in rules {
            if r.block == usize::MAX {
                continue;
            }
            if let Some(rule) = self.rule(r.block, r.text) {
                self.blocks[r.block].rules.push(rule);
            }
        }
        Some(Engine {
            name,
            description: std::mem::take(&mut self.description),
            inputs: std::mem::take(&mut self.inputs),
            outputs: std::mem::take(&mut self.outputs),
            blocks: std::mem::take(&mut self.blocks),
            strategy: None,
        })
    }

    /// `if ANTECEDENT then CONSEQUENT [with WEIGHT]`.
    fn rule(&mut self, block: usize, text: Tok<'_>) -> Option<Rule> {
        let toks = rule_tokens(text.s, text.span.start);
        let Some(first) = toks.first() else {
            self.error(text.span, "expected a rule `if ... then ...`", "empty rule");
            return None;
        };
        if first.s != "if" {
            self.error(
                first.span,
                format!("expected `if`, found `{}`", clip(first.s)),
                "a rule starts with `if`",
            );
            return None;
        }
        let Some(then) = toks.iter().position(|t| t.s == "then") else {
            self.error(
                text.span,
                "expected `then` in the rule",
                "no `then` in this rule",
            );
            return None;
        };
        let with = toks.iter().position(|t| t.s == "with");
        let end = with.unwrap_or(toks.len());
        if with.is_some_and(|w| w < then) {
            self.error(
                toks[end].span,
                "expected `then` before `with`",
                "`with` inside the condition",
            );
            return None;
        }
        let weight = match with {
            None => 1.0,
            Some(w) => match &toks[w + 1..] {
                [t] => self.number(*t, "the rule's weight")?,
                [] => {
                    self.error(
                        toks[w].span,
                        "expected the rule's weight after `with`",
                        "missing weight",
                    );
                    return None;
                }
                [_, extra, ..] => {
                    self.error(
                        extra.span,
                        "expected the end of the rule after its weight",
                        "unexpected",
                    );
                    return None;
                }
            },
        };
        let cond = &toks[1..then];
        let ops = cond.iter().filter(|t| t.s == "and" || t.s == "or").count();
        if ops > limits::MAX_EXPR_OPS {
            self.error(
                text.span,
                format!(
                    "a condition with {ops} `and`/`or`, more than the {} accepted",
                    limits::MAX_EXPR_OPS
                ),
                "condition too long",
            );
            return None;
        }
        let mut p = CondParser {
            toks: cond,
            pos: 0,
            depth: 0,
            end: toks[then].span,
        };
        let antecedent = match p.or(self) {
            Ok(a) => a,
            Err(d) => {
                if let Some(d) = d {
                    self.diags.push(d);
                }
                return None;
            }
        };
        if let Some(t) = cond.get(p.pos) {
            self.error(
                t.span,
                format!("expected `and`, `or` or `then`, found `{}`", clip(t.s)),
                "unexpected",
            );
            return None;
        }
        let b = &self.blocks[block];
        if uses(&antecedent, true) && b.conjunction.is_none() {
            if self.failed_norms.contains(&(block, true)) {
                return None;
            }
            let span = b.span;
            self.diags.push(
                Diagnostic::error(
                    text.span,
                    "the rule uses `and`, but its block's conjunction is `none`",
                    "uses `and`",
                )
                .with_label(span, "this block")
                .with_note("give the block a `conjunction:`"),
            );
            return None;
        }
        if uses(&antecedent, false) && b.disjunction.is_none() {
            if self.failed_norms.contains(&(block, false)) {
                return None;
            }
            let span = b.span;
            self.diags.push(
                Diagnostic::error(
                    text.span,
                    "the rule uses `or`, but its block's disjunction is `none`",
                    "uses `or`",
                )
                .with_label(span, "this block")
                .with_note("give the block a `disjunction:`"),
            );
            return None;
        }
        let consequent = self.consequent(&toks[then + 1..end], toks[then].span)?;
        Some(Rule {
            antecedent,
            consequent,
            weight,
            span: text.span,
        })
    }

    /// `output is [hedges] term (and output is [hedges] term)*`.
    fn consequent(&mut self, toks: &[Tok<'_>], then: Span) -> Option<Vec<Conclusion>> {
        let mut out = Vec::new();
        let mut pos = 0;
        let mut prev = then;
        loop {
            let Some(var) = toks.get(pos) else {
                self.error(
                    prev,
                    format!("expected an output variable after `{}`", "then/and"),
                    "expected `OUTPUT is TERM` after this",
                );
                return None;
            };
            let Some(o) = self.outputs.iter().position(|v| v.name == var.s) else {
                if self.failed_vars.iter().any(|v| v == var.s) {
                    return None;
                }
                let mut d = Diagnostic::error(
                    var.span,
                    format!("unknown output variable `{}`", clip(var.s)),
                    "not an output",
                );
                if self.inputs.iter().any(|v| v.name == var.s) {
                    d = d.with_note("an input cannot be concluded on");
                }
                self.diags.push(d);
                return None;
            };
            let Some(is) = toks.get(pos + 1).filter(|t| t.s == "is") else {
                self.error(
                    toks.get(pos + 1).map_or(var.span, |t| t.span),
                    format!("expected `is` after `{}`", var.s),
                    "expected `is`",
                );
                return None;
            };
            pos += 2;
            let mut hedges = Vec::new();
            let mut last = is.span;
            while let Some(h) = toks.get(pos).and_then(|t| Hedge::from_name(t.s)) {
                hedges.push(h);
                last = toks[pos].span;
                pos += 1;
            }
            let Some(t) = toks.get(pos) else {
                self.error(last, "expected a term", "expected a term after this");
                return None;
            };
            let Some(term) = self.outputs[o].terms.iter().position(|x| x.name == t.s) else {
                if self
                    .failed_terms
                    .iter()
                    .any(|(v, n)| *v == VarRef::Output(o) && n == t.s)
                {
                    return None;
                }
                self.unknown_term(t, VarRef::Output(o));
                return None;
            };
            out.push(Conclusion {
                output: o,
                hedges,
                term,
                span: var.span.to(t.span),
            });
            pos += 1;
            match toks.get(pos) {
                None => return Some(out),
                Some(a) if a.s == "and" => {
                    prev = a.span;
                    pos += 1;
                }
                Some(x) => {
                    self.error(
                        x.span,
                        format!("expected `and`, `with` or the end, found `{}`", clip(x.s)),
                        "unexpected",
                    );
                    return None;
                }
            }
        }
    }

    fn unknown_term(&mut self, t: &Tok<'_>, var: VarRef) {
        let (name, terms) = match var {
            VarRef::Input(i) => (&self.inputs[i].name, &self.inputs[i].terms),
            VarRef::Output(o) => (&self.outputs[o].name, &self.outputs[o].terms),
        };
        let names: Vec<&str> = terms.iter().map(|t| t.name.as_str()).collect();
        let d = Diagnostic::error(
            t.span,
            format!("`{}` has no term `{}`", name, clip(t.s)),
            "unknown term",
        )
        .with_note(if names.is_empty() {
            format!("`{name}` has no terms")
        } else {
            format!("its terms: {}", names.join(", "))
        });
        self.diags.push(d);
    }
}

fn variable(inputs: &[InputVariable], outputs: &[OutputVariable], name: &str) -> Option<VarRef> {
    inputs
        .iter()
        .position(|v| v.name == name)
        .map(VarRef::Input)
        .or_else(|| {
            outputs
                .iter()
                .position(|v| v.name == name)
                .map(VarRef::Output)
        })
}

/// Whether `a` uses `and` (`conj`) or `or`.
pub(crate) fn uses(a: &Antecedent, conj: bool) -> bool {
    match a {
        Antecedent::Is(_) => false,
        Antecedent::And(l, r) => conj || uses(l, conj) || uses(r, conj),
        Antecedent::Or(l, r) => !conj || uses(l, conj) || uses(r, conj),
    }
}

/// A rule's words, with `(` and `)` words of their own.
fn rule_tokens(text: &str, base: usize) -> Vec<Tok<'_>> {
    let mut out = Vec::new();
    for w in words(text, base) {
        let mut start = 0;
        for (i, c) in w.s.char_indices() {
            if c == '(' || c == ')' {
                if i > start {
                    out.push(Tok {
                        s: &w.s[start..i],
                        span: Span::new(w.span.start + start, w.span.start + i),
                    });
                }
                out.push(Tok {
                    s: &w.s[i..i + 1],
                    span: Span::new(w.span.start + i, w.span.start + i + 1),
                });
                start = i + 1;
            }
        }
        if start < w.s.len() {
            out.push(Tok {
                s: &w.s[start..],
                span: Span::new(w.span.start + start, w.span.end),
            });
        }
    }
    out
}

/// The condition's parser: `or` binds looser than `and`, both left to
/// right, brackets group.
struct CondParser<'t, 'a> {
    toks: &'t [Tok<'a>],
    pos: usize,
    depth: usize,
    /// Where the condition ends (`then`).
    end: Span,
}

impl CondParser<'_, '_> {
    fn peek(&self) -> Option<&str> {
        self.toks.get(self.pos).map(|t| t.s)
    }

    fn here(&self) -> Span {
        self.toks.get(self.pos).map_or(self.end, |t| t.span)
    }

    fn or(&mut self, r: &Reader<'_>) -> Result<Antecedent, Option<Diagnostic>> {
        let mut a = self.and(r)?;
        while self.peek() == Some("or") {
            self.pos += 1;
            let b = self.and(r)?;
            a = Antecedent::Or(Box::new(a), Box::new(b));
        }
        Ok(a)
    }

    fn and(&mut self, r: &Reader<'_>) -> Result<Antecedent, Option<Diagnostic>> {
        let mut a = self.primary(r)?;
        while self.peek() == Some("and") {
            self.pos += 1;
            let b = self.primary(r)?;
            a = Antecedent::And(Box::new(a), Box::new(b));
        }
        Ok(a)
    }

    fn primary(&mut self, r: &Reader<'_>) -> Result<Antecedent, Option<Diagnostic>> {
        let Some(&t) = self.toks.get(self.pos) else {
            return Err(Some(Diagnostic::error(
                self.end,
                "expected a proposition `VARIABLE is TERM` before `then`",
                "condition ends too soon",
            )));
        };
        if t.s == "(" {
            if self.depth >= limits::MAX_NESTING {
                return Err(Some(Diagnostic::error(
                    t.span,
                    format!("brackets nested more than {} deep", limits::MAX_NESTING),
                    "too deep",
                )));
            }
            self.depth += 1;
            self.pos += 1;
            let a = self.or(r)?;
            if self.peek() != Some(")") {
                return Err(Some(
                    Diagnostic::error(self.here(), "expected `)`", "unclosed bracket")
                        .with_label(t.span, "opened here"),
                ));
            }
            self.pos += 1;
            self.depth -= 1;
            return Ok(a);
        }
        let Some(var) = variable(&r.inputs, &r.outputs, t.s) else {
            if r.failed_vars.iter().any(|v| v == t.s) {
                return Err(None);
            }
            return Err(Some(Diagnostic::error(
                t.span,
                format!("unknown variable `{}`", clip(t.s)),
                "expected an input or output variable",
            )));
        };
        self.pos += 1;
        if self.peek() != Some("is") {
            return Err(Some(Diagnostic::error(
                self.here(),
                format!("expected `is` after `{}`", t.s),
                "expected `is`",
            )));
        }
        self.pos += 1;
        let mut hedges = Vec::new();
        while let Some(h) = self.peek().and_then(Hedge::from_name) {
            hedges.push(h);
            self.pos += 1;
            if h == Hedge::Any {
                return Ok(Antecedent::Is(Proposition {
                    variable: var,
                    hedges,
                    term: None,
                    span: t.span.to(self.toks[self.pos - 1].span),
                }));
            }
        }
        let Some(&term) = self.toks.get(self.pos) else {
            return Err(Some(Diagnostic::error(
                self.end,
                format!("expected a term of `{}`", t.s),
                "missing term",
            )));
        };
        let (vname, terms) = match var {
            VarRef::Input(i) => (&r.inputs[i].name, &r.inputs[i].terms),
            VarRef::Output(o) => (&r.outputs[o].name, &r.outputs[o].terms),
        };
        let Some(k) = terms.iter().position(|x| x.name == term.s) else {
            if r.failed_terms.iter().any(|(v, n)| *v == var && n == term.s) {
                return Err(None);
            }
            let names: Vec<&str> = terms.iter().map(|t| t.name.as_str()).collect();
            return Err(Some(
                Diagnostic::error(
                    term.span,
                    format!("`{vname}` has no term `{}`", clip(term.s)),
                    "unknown term",
                )
                .with_note(if names.is_empty() {
                    format!("`{vname}` has no terms")
                } else {
                    format!("its terms: {}", names.join(", "))
                }),
            ));
        };
        self.pos += 1;
        Ok(Antecedent::Is(Proposition {
            variable: var,
            hedges,
            term: Some(k),
            span: t.span.to(term.span),
        }))
    }
}

/// A number as fuzzylite 6's `Op::toScalar` reads one.
fn parse_number(s: &str) -> Option<f64> {
    match s {
        "nan" | "-nan" | "+nan" => return Some(f64::NAN),
        "inf" | "+inf" => return Some(f64::INFINITY),
        "-inf" => return Some(f64::NEG_INFINITY),
        _ => {}
    }
    // Decimal only: Rust's `parse` would also take `infinity` and `NaN`.
    if !s
        .bytes()
        .all(|b| b.is_ascii_digit() || matches!(b, b'+' | b'-' | b'.' | b'e' | b'E'))
        || !s.bytes().any(|b| b.is_ascii_digit())
    {
        return None;
    }
    s.parse().ok()
}

/// `s` shortened for a message.
fn clip(s: &str) -> String {
    const MAX: usize = 60;
    if s.len() <= MAX {
        s.to_string()
    } else {
        format!("{}…", &s[..s.floor_char_boundary(MAX)])
    }
}

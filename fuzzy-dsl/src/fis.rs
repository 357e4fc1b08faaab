//! MATLAB's (and Octave's) FIS format, read as fuzzylite 6 reads it.
//!
//! The engine [`read`] returns is the one fuzzylite 6's `FisImporter`
//! builds from the same text, defaults included:
//!
//! - Lines: a line is cut before its first `//`, then before its first `#`
//!   (as fuzzylite's split does it: when the line starts with the
//!   delimiter, the text up to the next one is kept), trimmed, skipped when
//!   empty or starting with `%`, `#` or `//`; then every `'` is removed.
//!   Lines end at `\n`; a `\r` before it is trimmed. A section starts at a line
//!   beginning with `[System]`, `[Input`, `[Output` or `[Rules]`; sections
//!   are read in order (a `[Rules]` section sees the variables declared
//!   before it), each `[Rules]` is a rule block of its own.
//! - `[System]`: `Name` (kept as written), `AndMethod`, `OrMethod`,
//!   `ImpMethod`, `AggMethod`, `DefuzzMethod`; `Type`, `Version`,
//!   `NumInputs`, `NumOutputs`, `NumRules` and `NumMFs` are ignored (`Type`
//!   changes nothing: a `sugeno` engine is read as any other). A method not
//!   given is fuzzylite's `none`. T-norms: `min`, `prod`,
//!   `bounded_difference`, `drastic_product`, `einstein_product`,
//!   `hamacher_product`, `nilpotent_minimum`; S-norms: `max`, `probor`
//!   (AlgebraicSum), `sum` (UnboundedSum), `bounded_sum`, `normalized_sum`,
//!   `drastic_sum`, `einstein_sum`, `hamacher_sum`, `nilpotent_maximum`;
//!   defuzzifiers: `centroid`, `bisector`, `mom`, `som`, `lom` (resolution
//!   100), `wtaver`, `wtsum` (Automatic); fuzzylite's class names
//!   (`Minimum`, `Centroid`, ...) are accepted as well. The methods apply to
//!   every rule block and every output.
//! - `[Input…]`: `Name` (only letters, digits, `_` and `.` are kept),
//!   `Enabled`, `Range=[a b]` (default `[-inf inf]`), `MF…='name':'type',[p…]`,
//!   `NumMFs` (ignored). `[Output…]` also takes `Default` (default NaN),
//!   `LockPrevious` and `LockRange` (default off; on when the value is 1).
//! - Membership functions: MATLAB's `trimf`, `trapmf`, `gaussmf` `[σ c]`,
//!   `gauss2mf` `[σ1 c1 σ2 c2]`, `gbellmf` `[a b c]`, `pimf`, `smf`, `zmf`,
//!   `sigmf` `[a c]`, `dsigmf`/`psigmf` `[a1 c1 a2 c2]`, `constant`,
//!   `linear`; fuzzylite's `rectmf`, `rampmf`, `discretemf`, `cosinemf`,
//!   `concavemf`, `spikemf`, `binarymf`, `function`; and fuzzylite's class
//!   names, which take fuzzylite's parameter order. One parameter past the
//!   required ones is the term's height; empty parameters leave them NaN.
//! - Rules `i… , o… (w) : c`: a code `n.f` names term `n` (1-based), a
//!   negative code adds `not`, 0 leaves the variable out; the fraction `f`
//!   is a hedge: .01 seldom, .05 somewhat, .2 very, .3 extremely, .4 very
//!   very, .99 any (every comparison within fuzzylite's 1e-6). The
//!   connective `c` is 1 (and) or 2 (or). A weight within 1e-6 of 1 is 1,
//!   any other is rounded to 3 decimals, as fuzzylite writes it into the
//!   rule's text.
//!
//! A rule fuzzylite cannot load (no condition, no conclusion, a hedge
//! without its term) is kept by fuzzylite but never fires; it is left out
//! here with a warning. Where fuzzylite's rule parser would misread a name
//! (a name equal to a hedge, `and`, `or`, `then`, `with` or one of its
//! function names), the rule is refused, as are duplicate names and a
//! variable without a name. Counts (`NumInputs`, `NumMFs`, …) that disagree
//! with the sections are warnings: fuzzylite ignores them.

use crate::diag::{Diagnostic, Diagnostics, Span};
use crate::engine::{
    Activation, Antecedent, Conclusion, Defuzzifier, Engine, Function, Hedge, InputVariable,
    OutputVariable, Proposition, Rule, RuleBlock, SNorm, TNorm, Term, TermKind, VarRef,
    WeightedKind,
};
use crate::limits::{
    MAX_BLOCKS, MAX_INPUTS, MAX_NAME_BYTES, MAX_OUTPUTS, MAX_POINTS, MAX_RULES, MAX_SOURCE_BYTES,
    MAX_TERMS,
};

/// Reads a FIS engine; the engine when there is no error, and every
/// diagnostic (spans are byte offsets into `source`).
///
/// ```
/// let (engine, diagnostics) = fuzzy_dsl::fis::read(
///     "[System]\nName='demo'\nAndMethod='min'\nImpMethod='min'\nAggMethod='max'\n\
///      DefuzzMethod='centroid'\n[Input1]\nName='x'\nRange=[0 1]\n\
///      MF1='low':'trimf',[0 0 1]\n[Output1]\nName='y'\nRange=[0 1]\n\
///      MF1='small':'trimf',[0 0 1]\n[Rules]\n1, 1 (1) : 1\n",
/// );
/// assert!(diagnostics.is_empty());
/// let engine = engine.unwrap();
/// assert_eq!(engine.inputs[0].name, "x");
/// assert_eq!(engine.rule_count(), 1);
/// ```
pub fn read(source: &str) -> (Option<Engine>, Diagnostics) {
    let mut r = Reader::default();
    let engine = if source.len() > MAX_SOURCE_BYTES {
        r.error(
            Span::new(0, 0),
            format!(
                "the source is {} bytes: the limit is {MAX_SOURCE_BYTES}",
                source.len()
            ),
            "here",
        );
        None
    } else {
        r.run(source)
    };
    let diagnostics = r.diags.sorted();
    if diagnostics.has_errors() {
        (None, diagnostics)
    } else {
        (engine, diagnostics)
    }
}

/// fuzzylite's tolerance in comparisons.
const MACHEPS: f64 = 1e-6;

/// fuzzylite's `Op::isEq`.
fn is_eq(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() < MACHEPS || (a.is_nan() && b.is_nan())
}

/// C's `isspace` in the C locale.
fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\n' | b'\x0b' | b'\x0c' | b'\r')
}

/// A number as fuzzylite's `Op::toScalar` reads it: C++'s stream
/// extraction of a decimal number (leading white space skipped, nothing
/// after it, no overflow), or exactly `nan`, `inf` or `-inf`.
fn to_scalar(text: &str) -> Option<f64> {
    match text {
        "nan" => return Some(f64::NAN),
        "inf" => return Some(f64::INFINITY),
        "-inf" => return Some(f64::NEG_INFINITY),
        _ => {}
    }
    let t = text.trim_start_matches(|c: char| c.is_ascii() && is_space(c as u8));
    let b = t.as_bytes();
    let mut i = 0;
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        i += 1;
    }
    let int_start = i;
    while i < b.len() && b[i].is_ascii_digit() {
        i += 1;
    }
    let mut digits = i - int_start;
    if i < b.len() && b[i] == b'.' {
        i += 1;
        let f = i;
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
        digits += i - f;
    }
    if digits == 0 {
        return None;
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        i += 1;
        if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
            i += 1;
        }
        let e = i;
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
        if i == e {
            return None;
        }
    }
    if i != b.len() {
        return None;
    }
    let v: f64 = t.parse().ok()?;
    // An overflow fails the stream; an underflow reads as 0.
    v.is_finite().then_some(v)
}

/// fuzzylite's `Op::validName`: letters, digits, `_` and `.` only;
/// `unnamed` when nothing is left.
fn valid_name(text: &str) -> String {
    let s: String = text
        .chars()
        .filter(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == '.')
        .collect();
    if s.is_empty() { "unnamed".into() } else { s }
}

/// The weight fuzzylite's rule text carries: `w` within 1e-6 of 1 is left
/// out (1), any other is written with 3 decimals and read back.
fn rule_weight(w: f64) -> f64 {
    if is_eq(w, 1.0) {
        1.0
    } else if w.is_finite() {
        format!("{w:.3}").parse().unwrap_or(w)
    } else {
        w
    }
}

/// Names fuzzylite's rule parser reads as something else than a name.
fn misread_name(name: &str) -> Option<&'static str> {
    const FUNCTIONS: [&str; 33] = [
        "gt", "ge", "eq", "neq", "le", "lt", "acos", "asin", "atan", "ceil", "cos", "cosh", "exp",
        "abs", "fabs", "floor", "log", "log10", "round", "sin", "sinh", "sqrt", "tan", "tanh",
        "log1p", "acosh", "asinh", "atanh", "pow", "atan2", "fmod", "min", "max",
    ];
    if Hedge::from_name(name).is_some() {
        Some("a hedge")
    } else if matches!(name, "and" | "or" | "then" | "with") {
        Some("a keyword of its rules")
    } else if FUNCTIONS.contains(&name) {
        Some("one of its functions")
    } else {
        None
    }
}

/// A processed line: its text (quotes removed) and where each byte came
/// from.
struct Line {
    text: String,
    /// Source offset of each byte of `text`, then the end offset.
    at: Vec<usize>,
}

/// A piece of a [`Line`]'s text: the text and where it starts in the line.
#[derive(Clone, Copy)]
struct P<'a> {
    s: &'a str,
    at: usize,
}

impl<'a> P<'a> {
    fn end(self) -> usize {
        self.at + self.s.len()
    }

    /// C's white space trimmed from both ends.
    fn trim(self) -> P<'a> {
        let b = self.s.as_bytes();
        let mut a = 0;
        let mut e = b.len();
        while a < e && is_space(b[a]) {
            a += 1;
        }
        while e > a && is_space(b[e - 1]) {
            e -= 1;
        }
        // Both ends are next to ASCII bytes or at the ends: char boundaries.
        P {
            s: self.s.get(a..e).unwrap_or(""),
            at: self.at + a,
        }
    }

    /// fuzzylite's `Op::split`: the pieces between the delimiters, empty
    /// pieces left out.
    fn split(self, delim: &str) -> Vec<P<'a>> {
        let mut out = Vec::new();
        let mut pos = 0;
        for (k, _) in self.s.match_indices(delim) {
            if k > pos {
                out.push(P {
                    s: self.s.get(pos..k).unwrap_or(""),
                    at: self.at + pos,
                });
            }
            pos = k + delim.len();
        }
        if pos < self.s.len() {
            out.push(P {
                s: self.s.get(pos..).unwrap_or(""),
                at: self.at + pos,
            });
        }
        out
    }
}

impl Line {
    fn whole(&self) -> P<'_> {
        P {
            s: &self.text,
            at: 0,
        }
    }

    /// The source span of line bytes `a..b`.
    fn span(&self, a: usize, b: usize) -> Span {
        let last = self.at.len().saturating_sub(1);
        let start = self.at.get(a.min(last)).copied().unwrap_or(0);
        let end = if b > a {
            self.at
                .get((b - 1).min(last))
                .map_or(start, |&o| o + 1)
                .max(start)
        } else {
            start
        };
        Span::new(start, end)
    }

    fn of(&self, p: P<'_>) -> Span {
        self.span(p.at, p.end())
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    System,
    Input,
    Output,
    Rules,
}

struct Section {
    kind: Kind,
    header: Line,
    lines: Vec<Line>,
}

/// A method named in `[System]`, with where.
#[derive(Default)]
struct Methods {
    and: Option<(String, Span)>,
    or: Option<(String, Span)>,
    imp: Option<(String, Span)>,
    agg: Option<(String, Span)>,
    defuzz: Option<(String, Span)>,
}

#[derive(Default)]
struct Reader {
    diags: Diagnostics,
    methods: Methods,
    /// `NumInputs`, `NumOutputs`, `NumRules` as declared.
    declared: [Option<(String, Span)>; 3],
    /// Rule lines read, before any is left out.
    rule_lines: usize,
    /// A size limit was exceeded: stop reading.
    stopped: bool,
    /// The `MF…` lines of each input and output, read or refused: a rule
    /// code past the terms read but within these was refused already.
    mf_lines: [Vec<usize>; 2],
}

impl Reader {
    fn error(&mut self, span: Span, message: impl Into<String>, label: impl Into<String>) {
        self.diags.push(Diagnostic::error(span, message, label));
    }

    fn warn(&mut self, span: Span, message: impl Into<String>, label: impl Into<String>) {
        self.diags.push(Diagnostic::warning(span, message, label));
    }

    fn number(&mut self, line: &Line, p: P<'_>, what: &str) -> Option<f64> {
        let v = to_scalar(p.s);
        if v.is_none() {
            let shown = if p.s.is_empty() { "nothing" } else { p.s };
            self.diags.push(
                Diagnostic::error(
                    line.of(p),
                    format!("expected a number as {what}, found `{shown}`"),
                    "not a number",
                )
                .with_note(
                    "a number is decimal (`-1.5e3`), `nan`, `inf` or `-inf`, \
                     and within the range of a 64-bit float",
                ),
            );
        }
        v
    }

    fn lines(&mut self, source: &str) -> Vec<Section> {
        let mut sections: Vec<Section> = Vec::new();
        let mut offset = 0;
        for raw in source.split('\n') {
            let start = offset;
            offset += raw.len() + 1;
            // Comments: cut at the first `//`, then at the first `#`, when
            // something follows them (as fuzzylite's split does).
            let mut text = raw;
            let mut off = 0;
            for delim in ["//", "#"] {
                let parts = P { s: text, at: off }.split(delim);
                if parts.len() > 1 {
                    let first = parts[0];
                    text = first.s;
                    off = first.at;
                }
            }
            let p = P {
                s: text,
                at: start + off,
            }
            .trim();
            let t = p.s;
            if t.is_empty() || t.starts_with('%') || t.starts_with('#') || t.starts_with("//") {
                continue;
            }
            let mut line = Line {
                text: String::with_capacity(t.len()),
                at: Vec::with_capacity(t.len() + 1),
            };
            for (k, c) in t.char_indices() {
                if c == '\'' {
                    continue;
                }
                line.text.push(c);
                for j in 0..c.len_utf8() {
                    line.at.push(p.at + k + j);
                }
            }
            line.at.push(p.end());
            let kind = if line.text.starts_with("[System]") {
                Some(Kind::System)
            } else if line.text.starts_with("[Input") {
                Some(Kind::Input)
            } else if line.text.starts_with("[Output") {
                Some(Kind::Output)
            } else if line.text.starts_with("[Rules]") {
                Some(Kind::Rules)
            } else {
                None
            };
            match (kind, sections.last_mut()) {
                (Some(kind), _) => sections.push(Section {
                    kind,
                    header: line,
                    lines: Vec::new(),
                }),
                (None, _) if line.text.starts_with('[') => {
                    let end = line.text.find(']').map_or(line.text.len(), |k| k + 1);
                    let span = line.span(0, end);
                    let name = line.text.get(..end).unwrap_or("").to_string();
                    self.diags.push(
                        Diagnostic::error(span, format!("unknown section `{name}`"), "here")
                            .with_note(
                                "the sections are [System], [Input…], [Output…] and [Rules]",
                            ),
                    );
                }
                (None, Some(s)) => s.lines.push(line),
                (None, None) => {
                    let span = line.span(0, line.text.len());
                    self.diags.push(
                        Diagnostic::error(span, "this line belongs to no section", "here")
                            .with_note("a FIS file starts with a section such as [System]"),
                    );
                }
            }
        }
        sections
    }

    fn run(&mut self, source: &str) -> Option<Engine> {
        let sections = self.lines(source);
        if sections.is_empty() && !self.diags.has_errors() {
            self.error(
                Span::new(0, source.len().min(1)),
                "no FIS section: the source is empty or all comments",
                "here",
            );
            return None;
        }
        let mut engine = Engine {
            name: String::new(),
            description: String::new(),
            inputs: Vec::new(),
            outputs: Vec::new(),
            blocks: Vec::new(),
            strategy: None,
        };
        for s in &sections {
            if self.stopped {
                break;
            }
            match s.kind {
                Kind::System => self.system(s, &mut engine),
                Kind::Input => self.input(s, &mut engine),
                Kind::Output => self.output(s, &mut engine),
                Kind::Rules => self.rules(s, &mut engine),
            }
        }
        if self.stopped {
            return None;
        }
        self.counts(&engine);
        self.configure(&mut engine);
        Some(engine)
    }

    /// Warnings for declared counts the sections disagree with.
    fn counts(&mut self, engine: &Engine) {
        let actual = [
            ("NumInputs", "input sections", engine.inputs.len()),
            ("NumOutputs", "output sections", engine.outputs.len()),
            ("NumRules", "rule lines", self.rule_lines),
        ];
        let declared = std::mem::take(&mut self.declared);
        for ((key, what, n), d) in actual.into_iter().zip(declared) {
            let Some((value, span)) = d else { continue };
            if to_scalar(&value).is_none_or(|v| v != n as f64) {
                self.warn(
                    span,
                    format!("{key}={value}, but there are {n} {what}"),
                    "fuzzylite ignores this count",
                );
            }
        }
    }

    fn system(&mut self, s: &Section, engine: &mut Engine) {
        for line in &s.lines {
            let parts = line.whole().split("=");
            let Some(&first) = parts.first() else {
                self.error(
                    line.span(0, line.text.len()),
                    "expected `key=value`",
                    "here",
                );
                continue;
            };
            let key = first.trim();
            // fuzzylite joins everything after the first `=` (dropping the
            // other `=`).
            let value: String = parts[1..].iter().map(|p| p.s).collect();
            let value = value
                .trim_matches(|c: char| c.is_ascii() && is_space(c as u8))
                .to_string();
            let vspan = match (parts.get(1), parts.last()) {
                (Some(a), Some(b)) => line.span(a.at, b.end()),
                _ => line.span(key.end(), key.end()),
            };
            match key.s {
                "Name" => engine.name = value,
                "AndMethod" => self.methods.and = Some((value, vspan)),
                "OrMethod" => self.methods.or = Some((value, vspan)),
                "ImpMethod" => self.methods.imp = Some((value, vspan)),
                "AggMethod" => self.methods.agg = Some((value, vspan)),
                "DefuzzMethod" => self.methods.defuzz = Some((value, vspan)),
                "NumInputs" => self.declared[0] = Some((value, vspan)),
                "NumOutputs" => self.declared[1] = Some((value, vspan)),
                "NumRules" => self.declared[2] = Some((value, vspan)),
                "Type" | "Version" | "NumMFs" => {}
                other => {
                    let d = Diagnostic::error(
                        line.of(key),
                        format!("unknown key `{other}` in [System]"),
                        "not a [System] key",
                    )
                    .with_note(
                        "[System] takes Name, Type, Version, NumInputs, NumOutputs, NumRules, \
                         AndMethod, OrMethod, ImpMethod, AggMethod and DefuzzMethod",
                    );
                    self.diags.push(d);
                }
            }
        }
    }

    /// A `key=value` line of a variable's section.
    fn key_value<'l>(&mut self, line: &'l Line) -> Option<(P<'l>, P<'l>)> {
        let parts = line.whole().split("=");
        if parts.len() != 2 {
            self.diags.push(
                Diagnostic::error(
                    line.span(0, line.text.len()),
                    "expected `key=value`",
                    if parts.len() > 2 {
                        "more than one `=`"
                    } else {
                        "no value"
                    },
                )
                .with_note("fuzzylite reads a variable's lines as exactly one key and one value"),
            );
            return None;
        }
        Some((parts[0].trim(), parts[1].trim()))
    }

    /// A variable's name, checked; `None` when refused.
    fn name(&mut self, line: &Line, value: P<'_>, taken: &[&str], what: &str) -> Option<String> {
        let name = valid_name(value.s);
        let span = line.of(value);
        if name != value.s {
            self.warn(
                span,
                format!("the name `{}` is read as `{name}`", value.s),
                "fuzzylite keeps only letters, digits, `_` and `.`",
            );
        }
        if name.len() > MAX_NAME_BYTES {
            self.error(
                span,
                format!(
                    "a name of {} bytes: the limit is {MAX_NAME_BYTES}",
                    name.len()
                ),
                "too long",
            );
            return None;
        }
        if taken.contains(&name.as_str()) {
            self.diags.push(
                Diagnostic::error(span, format!("{what} `{name}` is declared twice"), "again")
                    .with_note("fuzzylite's rules would name the first one"),
            );
            return None;
        }
        Some(name)
    }

    fn range(&mut self, line: &Line, value: P<'_>) -> Option<(f64, f64)> {
        let parts = value.split(" ");
        let ok = parts.len() == 2
            && parts[0].s.starts_with('[')
            && parts.get(1).is_some_and(|p| p.s.ends_with(']'));
        if !ok {
            self.diags.push(
                Diagnostic::error(
                    line.of(value),
                    format!("expected a range `[begin end]`, found `{}`", value.s),
                    "not a range",
                )
                .with_note("fuzzylite separates the two numbers by spaces only"),
            );
            return None;
        }
        let a = P {
            s: parts[0].s.get(1..).unwrap_or(""),
            at: parts[0].at + 1,
        };
        let bs = parts[1].s;
        let b = P {
            s: bs.get(..bs.len().saturating_sub(1)).unwrap_or(""),
            at: parts[1].at,
        };
        let lo = self.number(line, a, "the range's beginning");
        let hi = self.number(line, b, "the range's end");
        Some((lo?, hi?))
    }

    fn flag(&mut self, line: &Line, value: P<'_>, what: &str) -> Option<bool> {
        self.number(line, value, what).map(|v| is_eq(v, 1.0))
    }

    fn input(&mut self, s: &Section, engine: &mut Engine) {
        if engine.inputs.len() >= MAX_INPUTS {
            self.error(
                s.header.span(0, s.header.text.len()),
                format!("more than {MAX_INPUTS} inputs: the limit is {MAX_INPUTS}"),
                "one too many",
            );
            self.stopped = true;
            return;
        }
        let mut v = InputVariable::fuzzylite(String::new(), s.header.span(0, s.header.text.len()));
        let mut named = false;
        let mut mfs = None;
        let mut mf_lines = 0;
        for line in &s.lines {
            let Some((key, value)) = self.key_value(line) else {
                continue;
            };
            match key.s {
                "Name" => {
                    let taken: Vec<&str> = engine.inputs.iter().map(|i| i.name.as_str()).collect();
                    if let Some(n) = self.name(line, value, &taken, "the input") {
                        v.name = n;
                    }
                    named = true;
                }
                "Enabled" => {
                    if let Some(f) = self.flag(line, value, "Enabled") {
                        v.enabled = f;
                    }
                }
                "Range" => {
                    if let Some(r) = self.range(line, value) {
                        v.range = r;
                    }
                }
                "NumMFs" => mfs = Some((value.s.to_string(), line.of(value))),
                k if k.starts_with("MF") => {
                    mf_lines += 1;
                    let current =
                        named.then_some((v.name.as_str(), VarRef::Input(engine.inputs.len())));
                    if let Some(t) = self.term(line, value, engine, current) {
                        self.add_term(&mut v.terms, t, line);
                    }
                }
                other => self.unknown_key(line, key, other, "[Input…]", INPUT_KEYS),
            }
        }
        self.finish_variable(named, &s.header, mfs, mf_lines, "input");
        self.mf_lines[0].push(mf_lines);
        engine.inputs.push(v);
    }

    fn output(&mut self, s: &Section, engine: &mut Engine) {
        if engine.outputs.len() >= MAX_OUTPUTS {
            self.error(
                s.header.span(0, s.header.text.len()),
                format!("more than {MAX_OUTPUTS} outputs: the limit is {MAX_OUTPUTS}"),
                "one too many",
            );
            self.stopped = true;
            return;
        }
        let mut v = OutputVariable::fuzzylite(String::new(), s.header.span(0, s.header.text.len()));
        let mut named = false;
        let mut mfs = None;
        let mut mf_lines = 0;
        for line in &s.lines {
            let Some((key, value)) = self.key_value(line) else {
                continue;
            };
            match key.s {
                "Name" => {
                    let taken: Vec<&str> = engine.outputs.iter().map(|o| o.name.as_str()).collect();
                    if let Some(n) = self.name(line, value, &taken, "the output") {
                        v.name = n;
                    }
                    named = true;
                }
                "Enabled" => {
                    if let Some(f) = self.flag(line, value, "Enabled") {
                        v.enabled = f;
                    }
                }
                "Range" => {
                    if let Some(r) = self.range(line, value) {
                        v.range = r;
                    }
                }
                "Default" => {
                    if let Some(d) = self.number(line, value, "the default value") {
                        v.default = d;
                    }
                }
                "LockPrevious" => {
                    if let Some(f) = self.flag(line, value, "LockPrevious") {
                        v.lock_previous = f;
                    }
                }
                "LockRange" => {
                    if let Some(f) = self.flag(line, value, "LockRange") {
                        v.lock_range = f;
                    }
                }
                "NumMFs" => mfs = Some((value.s.to_string(), line.of(value))),
                k if k.starts_with("MF") => {
                    mf_lines += 1;
                    let current =
                        named.then_some((v.name.as_str(), VarRef::Output(engine.outputs.len())));
                    if let Some(t) = self.term(line, value, engine, current) {
                        self.add_term(&mut v.terms, t, line);
                    }
                }
                other => self.unknown_key(line, key, other, "[Output…]", OUTPUT_KEYS),
            }
        }
        self.finish_variable(named, &s.header, mfs, mf_lines, "output");
        self.mf_lines[1].push(mf_lines);
        engine.outputs.push(v);
    }

    fn unknown_key(&mut self, line: &Line, key: P<'_>, name: &str, section: &str, keys: &str) {
        self.diags.push(
            Diagnostic::error(
                line.of(key),
                format!("unknown key `{name}` in {section}"),
                "not a key here",
            )
            .with_note(format!("{section} takes {keys}")),
        );
    }

    fn finish_variable(
        &mut self,
        named: bool,
        header: &Line,
        mfs: Option<(String, Span)>,
        terms: usize,
        what: &str,
    ) {
        if !named {
            self.diags.push(
                Diagnostic::error(
                    header.span(0, header.text.len()),
                    format!("this {what} has no Name"),
                    "no `Name=` line in this section",
                )
                .with_note("fuzzylite leaves it nameless: no rule could name it"),
            );
        }
        if let Some((value, span)) = mfs
            && to_scalar(&value).is_none_or(|v| v != terms as f64)
        {
            self.warn(
                span,
                format!("NumMFs={value}, but the {what} has {terms} membership functions"),
                "fuzzylite ignores this count",
            );
        }
    }

    fn add_term(&mut self, terms: &mut Vec<Term>, t: Term, line: &Line) {
        if terms.len() >= MAX_TERMS {
            self.error(
                line.span(0, line.text.len()),
                format!("more than {MAX_TERMS} terms: the limit is {MAX_TERMS}"),
                "one too many",
            );
            self.stopped = true;
            return;
        }
        if terms.iter().any(|o| o.name == t.name) {
            self.diags.push(
                Diagnostic::error(
                    t.span,
                    format!("the term `{}` is declared twice in this variable", t.name),
                    "again",
                )
                .with_note("fuzzylite's rules would name the first one"),
            );
            return;
        }
        terms.push(t);
    }

    /// `'name':'type',[params]`.
    fn term(
        &mut self,
        line: &Line,
        value: P<'_>,
        engine: &Engine,
        current: Option<(&str, VarRef)>,
    ) -> Option<Term> {
        let span = line.span(0, line.text.len());
        // fuzzylite drops every bracket, then splits at `:` and `,`.
        let kept: String = value.s.chars().filter(|c| *c != '[' && *c != ']').collect();
        let mut at = Vec::with_capacity(kept.len() + 1);
        for (k, c) in value.s.char_indices() {
            if c != '[' && c != ']' {
                for j in 0..c.len_utf8() {
                    at.push(line.at.get(value.at + k + j).copied().unwrap_or(0));
                }
            }
        }
        at.push(line.at.get(value.end()).copied().unwrap_or(0));
        let inner = Line { text: kept, at };
        let expected = "expected a term `'name':'type',[parameters]`";
        let name_type = inner.whole().split(":");
        if name_type.len() != 2 {
            self.diags.push(
                Diagnostic::error(span, expected, "not a term")
                    .with_note("the name and the type are separated by exactly one `:`"),
            );
            return None;
        }
        let type_params = name_type[1].split(",");
        if type_params.len() != 2 {
            self.diags.push(
                Diagnostic::error(
                    inner.of(name_type[1]),
                    expected,
                    "not `'type',[parameters]`",
                )
                .with_note(
                    "the type and the parameters are separated by exactly one `,`; \
                         parameters are separated by spaces",
                ),
            );
            return None;
        }
        let raw_name = name_type[0].trim();
        let name = valid_name(raw_name.s);
        if name != raw_name.s {
            self.warn(
                inner.of(raw_name),
                format!("the name `{}` is read as `{name}`", raw_name.s),
                "fuzzylite keeps only letters, digits, `_` and `.`",
            );
        }
        if name.len() > MAX_NAME_BYTES {
            self.error(
                inner.of(raw_name),
                format!(
                    "a name of {} bytes: the limit is {MAX_NAME_BYTES}",
                    name.len()
                ),
                "too long",
            );
            return None;
        }
        let class = type_params[0].trim();
        let params: Vec<P<'_>> = type_params[1]
            .split(" ")
            .into_iter()
            .map(P::trim)
            .filter(|p| !p.s.is_empty())
            .collect();
        let (kind, height) = self.term_kind(
            &inner,
            class,
            &params,
            inner.of(type_params[1]),
            engine,
            current,
        )?;
        Some(Term {
            name,
            kind,
            height,
            span,
        })
    }

    fn term_kind(
        &mut self,
        line: &Line,
        class: P<'_>,
        params: &[P<'_>],
        params_span: Span,
        engine: &Engine,
        current: Option<(&str, VarRef)>,
    ) -> Option<(TermKind, f64)> {
        // (fuzzylite's class, parameters required, FIS order → fuzzylite's)
        let (flclass, required, order): (&str, usize, &[usize]) = match class.s {
            "trimf" | "Triangle" => ("Triangle", 3, &[0, 1, 2]),
            "trapmf" | "Trapezoid" => ("Trapezoid", 4, &[0, 1, 2, 3]),
            "rectmf" | "Rectangle" => ("Rectangle", 2, &[0, 1]),
            "rampmf" | "Ramp" => ("Ramp", 2, &[0, 1]),
            "gaussmf" => ("Gaussian", 2, &[1, 0]),
            "Gaussian" => ("Gaussian", 2, &[0, 1]),
            "gauss2mf" => ("GaussianProduct", 4, &[1, 0, 3, 2]),
            "GaussianProduct" => ("GaussianProduct", 4, &[0, 1, 2, 3]),
            "gbellmf" => ("Bell", 3, &[2, 0, 1]),
            "Bell" => ("Bell", 3, &[0, 1, 2]),
            "pimf" | "PiShape" => ("PiShape", 4, &[0, 1, 2, 3]),
            "smf" | "SShape" => ("SShape", 2, &[0, 1]),
            "zmf" | "ZShape" => ("ZShape", 2, &[0, 1]),
            "sigmf" => ("Sigmoid", 2, &[1, 0]),
            "Sigmoid" => ("Sigmoid", 2, &[0, 1]),
            "dsigmf" => ("SigmoidDifference", 4, &[1, 0, 2, 3]),
            "SigmoidDifference" => ("SigmoidDifference", 4, &[0, 1, 2, 3]),
            "psigmf" => ("SigmoidProduct", 4, &[1, 0, 2, 3]),
            "SigmoidProduct" => ("SigmoidProduct", 4, &[0, 1, 2, 3]),
            "cosinemf" | "Cosine" => ("Cosine", 2, &[0, 1]),
            "concavemf" | "Concave" => ("Concave", 2, &[0, 1]),
            "spikemf" | "Spike" => ("Spike", 2, &[0, 1]),
            "binarymf" | "Binary" => ("Binary", 2, &[0, 1]),
            "discretemf" | "Discrete" => ("Discrete", 0, &[]),
            "constant" | "Constant" => ("Constant", 0, &[]),
            "linear" | "Linear" => ("Linear", 0, &[]),
            "function" | "Function" => ("Function", 0, &[]),
            other => {
                let shown = if other.is_empty() { "(none)" } else { other };
                self.diags.push(
                    Diagnostic::error(
                        line.of(class),
                        format!("unknown membership function type `{shown}`"),
                        "not a type fuzzylite knows",
                    )
                    .with_note(
                        "the types are trimf, trapmf, gaussmf, gauss2mf, gbellmf, pimf, smf, \
                         zmf, sigmf, dsigmf, psigmf, constant, linear, rectmf, rampmf, \
                         discretemf, cosinemf, concavemf, spikemf, binarymf, function, \
                         and fuzzylite's class names (Triangle, …)",
                    ),
                );
                return None;
            }
        };
        match flclass {
            "Discrete" => {
                let mut values = Vec::with_capacity(params.len());
                for p in params {
                    values.push(self.number(line, *p, "a Discrete value")?);
                }
                let height = if values.len() % 2 == 1 {
                    values.pop().unwrap_or(1.0)
                } else {
                    1.0
                };
                if values.len() / 2 > MAX_POINTS {
                    self.error(
                        params_span,
                        format!("{} points: the limit is {MAX_POINTS}", values.len() / 2),
                        "too many",
                    );
                    return None;
                }
                let points = values.chunks_exact(2).map(|c| (c[0], c[1])).collect();
                return Some((TermKind::Discrete { points }, height));
            }
            "Constant" => {
                let value = match params {
                    [] => f64::NAN,
                    [p] => self.number(line, *p, "the constant's value")?,
                    [first, .., last] => {
                        self.diags.push(
                            Diagnostic::error(
                                line.span(first.at, last.end()),
                                format!("`constant` takes one value, found {}", params.len()),
                                "more than one",
                            )
                            .with_note("fuzzylite reads the parameters as a single number"),
                        );
                        return None;
                    }
                };
                return Some((TermKind::Constant { value }, 1.0));
            }
            "Linear" => {
                let mut coefficients = Vec::with_capacity(params.len());
                for p in params {
                    coefficients.push(self.number(line, *p, "a coefficient")?);
                }
                return Some((TermKind::Linear { coefficients }, 1.0));
            }
            "Function" => {
                // fuzzylite joins the parameters without a separator.
                let text: String = params.iter().map(|p| p.s).collect();
                if text.is_empty() {
                    self.error(params_span, "the function's formula is empty", "here");
                    return None;
                }
                let lookup = |name: &str| -> Option<VarRef> {
                    if let Some((n, r)) = current
                        && n == name
                    {
                        return Some(r);
                    }
                    engine.variable(name)
                };
                return match Function::parse(&text, &lookup) {
                    Ok(f) => Some((TermKind::Function(f), 1.0)),
                    Err(e) => {
                        self.diags.push(
                            Diagnostic::error(
                                params_span,
                                format!("in the formula `{text}`: {}", e.message),
                                "here",
                            )
                            .with_note(
                                "fuzzylite evaluates the formula when it reads it: it may name \
                                 only the variables declared before it",
                            ),
                        );
                        None
                    }
                };
            }
            _ => {}
        }
        let mut x = [f64::NAN; 4];
        let mut height = 1.0;
        if !params.is_empty() {
            if params.len() < required {
                self.diags.push(
                    Diagnostic::error(
                        params_span,
                        format!(
                            "`{}` takes {required} parameters ({} with a height), found {}",
                            class.s,
                            required + 1,
                            params.len()
                        ),
                        "too few",
                    )
                    .with_note("parameters are separated by spaces"),
                );
                return None;
            }
            for (k, &from) in order.iter().enumerate() {
                x[k] = self.number(line, params[from], "a parameter")?;
            }
            if let Some(h) = params.get(required) {
                height = self.number(line, *h, "the height")?;
            }
            if params.len() > required + 1 {
                let (a, b) = (params[required + 1], params[params.len() - 1]);
                self.warn(
                    line.span(a.at, b.end()),
                    format!(
                        "`{}` takes {required} parameters and a height; fuzzylite ignores the rest",
                        class.s
                    ),
                    "ignored",
                );
            }
        }
        let [a, b, c, d] = x;
        let kind = match flclass {
            "Triangle" => TermKind::Triangle { a, b, c },
            "Trapezoid" => TermKind::Trapezoid { a, b, c, d },
            "Rectangle" => TermKind::Rectangle { start: a, end: b },
            "Ramp" => TermKind::Ramp { start: a, end: b },
            "Gaussian" => TermKind::Gaussian { mean: a, sd: b },
            "GaussianProduct" => TermKind::GaussianProduct {
                mean_a: a,
                sd_a: b,
                mean_b: c,
                sd_b: d,
            },
            "Bell" => TermKind::Bell {
                center: a,
                width: b,
                slope: c,
            },
            "PiShape" => TermKind::PiShape {
                bottom_left: a,
                top_left: b,
                top_right: c,
                bottom_right: d,
            },
            "SShape" => TermKind::SShape { start: a, end: b },
            "ZShape" => TermKind::ZShape { start: a, end: b },
            "Sigmoid" => TermKind::Sigmoid {
                inflection: a,
                slope: b,
            },
            "SigmoidDifference" => TermKind::SigmoidDifference {
                left: a,
                rising: b,
                falling: c,
                right: d,
            },
            "SigmoidProduct" => TermKind::SigmoidProduct {
                left: a,
                rising: b,
                falling: c,
                right: d,
            },
            "Cosine" => TermKind::Cosine {
                center: a,
                width: b,
            },
            "Concave" => TermKind::Concave {
                inflection: a,
                end: b,
            },
            "Spike" => TermKind::Spike {
                center: a,
                width: b,
            },
            _ => TermKind::Binary {
                start: a,
                direction: b,
            },
        };
        Some((kind, height))
    }

    fn rules(&mut self, s: &Section, engine: &mut Engine) {
        if engine.blocks.len() >= MAX_BLOCKS {
            self.error(
                s.header.span(0, s.header.text.len()),
                format!("more than {MAX_BLOCKS} rule blocks: the limit is {MAX_BLOCKS}"),
                "one too many",
            );
            self.stopped = true;
            return;
        }
        let mut block = RuleBlock {
            name: String::new(),
            description: String::new(),
            enabled: true,
            conjunction: None,
            disjunction: None,
            implication: None,
            activation: Activation::General,
            rules: Vec::new(),
            span: s.header.span(0, s.header.text.len()),
        };
        for line in &s.lines {
            self.rule_lines += 1;
            if engine.rule_count() + block.rules.len() >= MAX_RULES {
                self.error(
                    line.span(0, line.text.len()),
                    format!("more than {MAX_RULES} rules: the limit is {MAX_RULES}"),
                    "one too many",
                );
                self.stopped = true;
                return;
            }
            if let Some(rule) = self.rule(line, engine) {
                block.rules.push(rule);
            }
        }
        engine.blocks.push(block);
    }

    /// One rule line; `None` when refused or left out.
    fn rule(&mut self, line: &Line, engine: &Engine) -> Option<Rule> {
        let span = line.span(0, line.text.len());
        let pattern = |d: Diagnostic| {
            d.with_note("a rule is `input codes, output codes (weight) : connective`, e.g. `1 -2, 3 (1) : 1`")
        };
        let halves = line.whole().split(",");
        if halves.len() != 2 {
            self.diags.push(pattern(Diagnostic::error(
                span,
                "expected a rule",
                if halves.len() < 2 {
                    "no `,` between inputs and outputs"
                } else {
                    "more than one `,`"
                },
            )));
            return None;
        }
        let rest = halves[1].split(":");
        if rest.len() != 2 {
            self.diags.push(pattern(Diagnostic::error(
                line.of(halves[1]),
                "expected a rule",
                if rest.len() < 2 {
                    "no `:` before the connective"
                } else {
                    "more than one `:`"
                },
            )));
            return None;
        }
        let inputs = halves[0].split(" ");
        let mut outputs = rest[0].split(" ");
        let Some(weight_tok) = outputs.pop() else {
            self.diags.push(pattern(Diagnostic::error(
                line.of(rest[0]),
                "expected output codes and a weight",
                "nothing here",
            )));
            return None;
        };
        let connector = rest[1].trim();
        let mut ok = true;
        if inputs.len() != engine.inputs.len() {
            self.diags.push(pattern(Diagnostic::error(
                line.of(halves[0]),
                format!(
                    "expected {} input codes (one per input declared before [Rules]), found {}",
                    engine.inputs.len(),
                    inputs.len()
                ),
                "here",
            )));
            ok = false;
        }
        if outputs.len() != engine.outputs.len() {
            let at = match (outputs.first(), outputs.last()) {
                (Some(a), Some(b)) => line.span(a.at, b.end()),
                _ => line.of(weight_tok),
            };
            self.diags.push(pattern(Diagnostic::error(
                at,
                format!(
                    "expected {} output codes (one per output declared before [Rules]) and a weight, found {} codes",
                    engine.outputs.len(),
                    outputs.len()
                ),
                "here",
            )).with_note("the last number before `:` is the weight, as in `(1)`"));
            ok = false;
        }
        if !ok {
            return None;
        }
        let mut props = Vec::new();
        let mut unloadable: Option<(Span, &str)> = None;
        for (i, tok) in inputs.iter().enumerate() {
            let code = self.number(line, *tok, "an input code")?;
            if is_eq(code, 0.0) {
                continue;
            }
            let v = &engine.inputs[i];
            let lines = self.mf_lines[0].get(i).copied().unwrap_or(0);
            let (hedges, term) = self.code(line, *tok, code, &v.name, &v.terms, lines)?;
            let last_any = hedges.last() == Some(&Hedge::Any);
            if term.is_none() != last_any {
                unloadable.get_or_insert((
                    line.of(*tok),
                    if last_any {
                        "`any` (.99) is followed by a term"
                    } else {
                        "its hedge has no term"
                    },
                ));
            }
            props.push(Proposition {
                variable: VarRef::Input(i),
                hedges,
                term: if last_any { None } else { term },
                span: line.of(*tok),
            });
        }
        let mut consequent = Vec::new();
        for (i, tok) in outputs.iter().enumerate() {
            let code = self.number(line, *tok, "an output code")?;
            if is_eq(code, 0.0) {
                continue;
            }
            let v = &engine.outputs[i];
            let lines = self.mf_lines[1].get(i).copied().unwrap_or(0);
            let (hedges, term) = self.code(line, *tok, code, &v.name, &v.terms, lines)?;
            match term {
                Some(term) => consequent.push(Conclusion {
                    output: i,
                    hedges,
                    term,
                    span: line.of(*tok),
                }),
                None => {
                    unloadable.get_or_insert((line.of(*tok), "a conclusion without a term"));
                }
            }
        }
        let w: String = weight_tok
            .s
            .chars()
            .filter(|c| !matches!(c, '(' | ')' | ' '))
            .collect();
        let Some(weight) = to_scalar(&w) else {
            self.diags.push(
                Diagnostic::error(
                    line.of(weight_tok),
                    format!("expected a weight such as `(1)`, found `{}`", weight_tok.s),
                    "not a number",
                )
                .with_note("the last number before `:` is the rule's weight"),
            );
            return None;
        };
        let and = match connector.s {
            "1" => Some(true),
            "2" => Some(false),
            _ => None,
        };
        if and.is_none() {
            let cspan = line.of(connector);
            let message = format!(
                "the connective `{}` is neither 1 (and) nor 2 (or)",
                connector.s
            );
            if props.len() >= 2 {
                self.error(cspan, message, "not a connective");
                return None;
            }
            self.warn(
                cspan,
                message,
                "fuzzylite ignores it: the rule has one condition",
            );
        }
        if props.is_empty() {
            unloadable.get_or_insert((line.of(halves[0]), "no condition: every input code is 0"));
        }
        if consequent.is_empty() {
            unloadable.get_or_insert((line.of(rest[0]), "no conclusion"));
        }
        if let Some((at, why)) = unloadable {
            self.diags.push(
                Diagnostic::warning(at, format!("this rule is left out: {why}"), "here")
                    .with_label(span, "this rule")
                    .with_note("fuzzylite cannot load the rule: it keeps it, but it never fires"),
            );
            return None;
        }
        for p in &props {
            let VarRef::Input(i) = p.variable else {
                continue;
            };
            let v = &engine.inputs[i];
            let names =
                std::iter::once(v.name.as_str()).chain(p.term.map(|t| v.terms[t].name.as_str()));
            self.misread(names, p.span)?;
        }
        for c in &consequent {
            let v = &engine.outputs[c.output];
            self.misread([v.name.as_str(), v.terms[c.term].name.as_str()], c.span)?;
        }
        let and = and.unwrap_or(true);
        let mut it = props.into_iter().map(Antecedent::Is);
        let first = it.next()?;
        let antecedent = it.fold(first, |l, r| {
            if and {
                Antecedent::And(Box::new(l), Box::new(r))
            } else {
                Antecedent::Or(Box::new(l), Box::new(r))
            }
        });
        Some(Rule {
            antecedent,
            consequent,
            weight: rule_weight(weight),
            span,
        })
    }

    fn misread<'n>(&mut self, names: impl IntoIterator<Item = &'n str>, span: Span) -> Option<()> {
        for n in names {
            if let Some(what) = misread_name(n) {
                self.diags.push(
                    Diagnostic::error(
                        span,
                        format!(
                            "this rule names `{n}`, which fuzzylite's rule parser reads as {what}"
                        ),
                        "here",
                    )
                    .with_note("rename the variable or term"),
                );
                return None;
            }
        }
        Some(())
    }

    /// A rule code: its hedges and its term (`None`: below 1).
    fn code(
        &mut self,
        line: &Line,
        tok: P<'_>,
        code: f64,
        var: &str,
        terms: &[Term],
        mf_lines: usize,
    ) -> Option<(Vec<Hedge>, Option<usize>)> {
        let a = code.abs();
        let index = a.floor() - 1.0;
        if a.is_finite() && index >= terms.len() as f64 && index < mf_lines as f64 {
            // Its term was refused, with an error of its own.
            return None;
        }
        if !a.is_finite() || index >= terms.len() as f64 {
            self.diags.push(
                Diagnostic::error(
                    line.of(tok),
                    format!(
                        "the code {} names no term of `{var}`, which has {} terms",
                        tok.s,
                        terms.len()
                    ),
                    "out of range",
                )
                .with_note("a code's integer part is the term's number, from 1"),
            );
            return None;
        }
        let frac = a % 1.0;
        let mut hedges = Vec::new();
        if code < 0.0 {
            hedges.push(Hedge::Not);
        }
        if is_eq(frac, 0.01) {
            hedges.push(Hedge::Seldom);
        } else if is_eq(frac, 0.05) {
            hedges.push(Hedge::Somewhat);
        } else if is_eq(frac, 0.2) {
            hedges.push(Hedge::Very);
        } else if is_eq(frac, 0.3) {
            hedges.push(Hedge::Extremely);
        } else if is_eq(frac, 0.4) {
            hedges.extend([Hedge::Very, Hedge::Very]);
        } else if is_eq(frac, 0.99) {
            hedges.push(Hedge::Any);
        } else if !is_eq(frac, 0.0) {
            self.diags.push(
                Diagnostic::error(
                    line.of(tok),
                    format!("the code {} has a fraction that is no hedge", tok.s),
                    "no hedge",
                )
                .with_note(
                    "fractions: .01 seldom, .05 somewhat, .2 very, .3 extremely, \
                     .4 very very, .99 any",
                ),
            );
            return None;
        }
        let term = (index >= 0.0).then_some(index as usize);
        Some((hedges, term))
    }

    /// fuzzylite's `Engine::configure` with the [`Methods`].
    fn configure(&mut self, engine: &mut Engine) {
        let m = std::mem::take(&mut self.methods);
        let and = self.tnorm(m.and, "AndMethod");
        let or = self.snorm(m.or, "OrMethod");
        let imp = self.tnorm(m.imp, "ImpMethod");
        let agg = self.snorm(m.agg, "AggMethod");
        let defuzz = self.defuzzifier(m.defuzz);
        for b in &mut engine.blocks {
            b.conjunction = and;
            b.disjunction = or;
            b.implication = imp;
        }
        // fuzzylite reads such a rule but throws when it is evaluated.
        for (conj, missing, key) in [
            (true, and.is_none(), "AndMethod"),
            (false, or.is_none(), "OrMethod"),
        ] {
            let users: Vec<Span> = engine
                .blocks
                .iter()
                .flat_map(|b| &b.rules)
                .filter(|r| crate::fll::uses(&r.antecedent, conj))
                .map(|r| r.span)
                .collect();
            if let (true, Some(&first)) = (missing, users.first()) {
                let word = if conj { "1 (and)" } else { "2 (or)" };
                let mut d = Diagnostic::error(
                    first,
                    format!("the rule's connective is {word}, but [System] has no {key}"),
                    "needs it",
                )
                .with_note(format!(
                    "fuzzylite reads it and throws when the rule is evaluated; add e.g. \
                     {key}='{}'",
                    if conj { "min" } else { "max" }
                ));
                if users.len() > 1 {
                    d = d.with_note(format!("{} more rules use it", users.len() - 1));
                }
                self.diags.push(d);
            }
        }
        for o in &mut engine.outputs {
            o.aggregation = agg;
            o.defuzzifier = defuzz;
        }
    }

    fn tnorm(&mut self, m: Option<(String, Span)>, key: &str) -> Option<TNorm> {
        let (name, span) = m?;
        let t = match name.as_str() {
            "" => return None,
            "min" => Some(TNorm::Minimum),
            "prod" => Some(TNorm::AlgebraicProduct),
            "bounded_difference" => Some(TNorm::BoundedDifference),
            "drastic_product" => Some(TNorm::DrasticProduct),
            "einstein_product" => Some(TNorm::EinsteinProduct),
            "hamacher_product" => Some(TNorm::HamacherProduct),
            "nilpotent_minimum" => Some(TNorm::NilpotentMinimum),
            other => TNorm::from_name(other),
        };
        if t.is_none() {
            self.diags.push(
                Diagnostic::error(
                    span,
                    format!("{key}: unknown T-norm `{name}`"),
                    "not a T-norm",
                )
                .with_note(
                    "T-norms: min, prod, bounded_difference, drastic_product, \
                         einstein_product, hamacher_product, nilpotent_minimum \
                         (or fuzzylite's class names)",
                ),
            );
        }
        t
    }

    fn snorm(&mut self, m: Option<(String, Span)>, key: &str) -> Option<SNorm> {
        let (name, span) = m?;
        let s = match name.as_str() {
            "" => return None,
            "max" => Some(SNorm::Maximum),
            "probor" => Some(SNorm::AlgebraicSum),
            "sum" => Some(SNorm::UnboundedSum),
            "bounded_sum" => Some(SNorm::BoundedSum),
            "normalized_sum" => Some(SNorm::NormalizedSum),
            "drastic_sum" => Some(SNorm::DrasticSum),
            "einstein_sum" => Some(SNorm::EinsteinSum),
            "hamacher_sum" => Some(SNorm::HamacherSum),
            "nilpotent_maximum" => Some(SNorm::NilpotentMaximum),
            other => SNorm::from_name(other),
        };
        if s.is_none() {
            self.diags.push(
                Diagnostic::error(
                    span,
                    format!("{key}: unknown S-norm `{name}`"),
                    "not an S-norm",
                )
                .with_note(
                    "S-norms: max, probor, sum, bounded_sum, normalized_sum, drastic_sum, \
                         einstein_sum, hamacher_sum, nilpotent_maximum \
                         (or fuzzylite's class names)",
                ),
            );
        }
        s
    }

    fn defuzzifier(&mut self, m: Option<(String, Span)>) -> Option<Defuzzifier> {
        let (name, span) = m?;
        let res = Defuzzifier::DEFAULT_RESOLUTION;
        let kind = WeightedKind::Automatic;
        let d = match name.as_str() {
            "" => return None,
            "centroid" => Some(Defuzzifier::Centroid { resolution: res }),
            "bisector" => Some(Defuzzifier::Bisector { resolution: res }),
            "mom" => Some(Defuzzifier::MeanOfMaximum { resolution: res }),
            "som" => Some(Defuzzifier::SmallestOfMaximum { resolution: res }),
            "lom" => Some(Defuzzifier::LargestOfMaximum { resolution: res }),
            "wtaver" | "WeightedAverage" => Some(Defuzzifier::WeightedAverage { kind }),
            "wtsum" | "WeightedSum" => Some(Defuzzifier::WeightedSum { kind }),
            other => Defuzzifier::integral(other, res),
        };
        if d.is_none() {
            self.diags.push(
                Diagnostic::error(
                    span,
                    format!("DefuzzMethod: unknown defuzzifier `{name}`"),
                    "not a defuzzifier",
                )
                .with_note(
                    "defuzzifiers: centroid, bisector, mom, som, lom, wtaver, wtsum \
                     (or fuzzylite's class names)",
                ),
            );
        }
        d
    }
}

const INPUT_KEYS: &str = "Name, Enabled, Range, NumMFs and MF…";
const OUTPUT_KEYS: &str = "Name, Enabled, Range, NumMFs, MF…, Default, LockPrevious and LockRange";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_as_fuzzylite_reads_them() {
        for (t, v) in [
            ("1", 1.0),
            ("+1", 1.0),
            ("-.5", -0.5),
            ("5.", 5.0),
            ("1E2", 100.0),
            ("5e+0005", 5e5),
            ("1e-400", 0.0),
            (" 2", 2.0),
        ] {
            assert_eq!(to_scalar(t), Some(v), "{t}");
        }
        assert!(to_scalar("nan").is_some_and(f64::is_nan));
        assert_eq!(to_scalar("-inf"), Some(f64::NEG_INFINITY));
        for t in [
            "", ".", "1e", "e5", ".e1", "1.5.3", "0x10", "1e400", "NaN", "Inf", "+inf", "-nan",
            "infinity", "1 ", "1_0", "0.5f",
        ] {
            assert_eq!(to_scalar(t), None, "{t}");
        }
    }

    #[test]
    fn weights_as_the_rule_text_carries_them() {
        assert_eq!(rule_weight(0.12345), 0.123);
        assert_eq!(rule_weight(0.9999995), 1.0);
        assert_eq!(rule_weight(0.0004), 0.0);
        assert_eq!(rule_weight(1e20), 1e20);
        assert_eq!(rule_weight(0.5), 0.5);
        assert!(rule_weight(f64::NAN).is_nan());
    }

    #[test]
    fn names_keep_letters_digits_underscore_and_dot() {
        assert_eq!(valid_name("a-b.c_d$é(1)"), "ab.c_d1");
        assert_eq!(valid_name("a b"), "ab");
        assert_eq!(valid_name("$$"), "unnamed");
    }
}

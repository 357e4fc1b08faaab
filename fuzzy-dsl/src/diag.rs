//! Diagnostics: cheap values collected by every stage, rendered once.
//!
//! The check pass never stops at the first problem: it collects all of them
//! into a [`Diagnostics`] list. The CLI renders them with colour; tests and
//! the proc macro render them as plain text with [`Diagnostic::render`].

use std::fmt;

/// A byte range in the source text.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, PartialOrd, Ord)]
pub struct Span {
    /// First byte.
    pub start: usize,
    /// One past the last byte.
    pub end: usize,
}

impl Span {
    /// The span from `start` to `end`.
    pub fn new(start: usize, end: usize) -> Self {
        Span { start, end }
    }

    /// The smallest span covering both.
    pub fn to(self, other: Span) -> Span {
        Span::new(self.start.min(other.start), self.end.max(other.end))
    }
}

/// How bad a diagnostic is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    /// The controller still compiles, but something is likely wrong.
    Warning,
    /// The controller cannot be compiled.
    Error,
}

/// A span with a message, pointing at part of the source.
#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    /// Where.
    pub span: Span,
    /// What to say there.
    pub message: String,
}

/// One problem found in a controller.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// The headline.
    pub message: String,
    /// The main place, with its label.
    pub primary: Label,
    /// Other places that explain the problem (e.g. a first definition).
    pub secondary: Vec<Label>,
    /// Notes and hints, printed after the snippet.
    pub notes: Vec<String>,
}

impl Diagnostic {
    /// An error at `span`.
    pub fn error(span: Span, message: impl Into<String>, label: impl Into<String>) -> Self {
        Self::new(Severity::Error, span, message, label)
    }

    /// A warning at `span`.
    pub fn warning(span: Span, message: impl Into<String>, label: impl Into<String>) -> Self {
        Self::new(Severity::Warning, span, message, label)
    }

    fn new(
        severity: Severity,
        span: Span,
        message: impl Into<String>,
        label: impl Into<String>,
    ) -> Self {
        Diagnostic {
            severity,
            message: message.into(),
            primary: Label {
                span,
                message: label.into(),
            },
            secondary: Vec::new(),
            notes: Vec::new(),
        }
    }

    /// Adds a secondary label.
    pub fn with_label(mut self, span: Span, message: impl Into<String>) -> Self {
        self.secondary.push(Label {
            span,
            message: message.into(),
        });
        self
    }

    /// Adds a note.
    pub fn with_note(mut self, note: impl Into<String>) -> Self {
        self.notes.push(note.into());
        self
    }

    /// Whether this is an error.
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    /// The 1-based line and column (in characters) where the diagnostic starts.
    pub fn line_col(&self, source: &str) -> (usize, usize) {
        line_col(source, self.primary.span.start)
    }

    /// Renders the diagnostic with a source snippet, as `fuzzyc check` shows it.
    /// `file` names the source in the header line (`file:line:col`). A line
    /// longer than [`LONG_LINE`] bytes is shown only around the labels on it,
    /// so that rendering costs no more than the labels, however long the
    /// line (the header's `line:col` is the original's).
    pub fn render(&self, file: &str, source: &str, color: bool) -> String {
        use ariadne::{Config, IndexType, Label as ALabel, Report, ReportKind, Source};
        let kind = match self.severity {
            Severity::Error => ReportKind::Error,
            Severity::Warning => ReportKind::Warning,
        };
        // Spans from the parser may end inside a multi-byte character.
        let clamp = |s: Span| {
            let end = source.ceil_char_boundary(s.end.min(source.len()));
            source.floor_char_boundary(s.start.min(end))..end
        };
        let spans: Vec<std::ops::Range<usize>> = std::iter::once(&self.primary)
            .chain(&self.secondary)
            .map(|l| clamp(l.span))
            .collect();
        let view = View::new(source, &spans);
        let (text, at) = match &view {
            Some(v) => (
                v.text.as_str(),
                spans.iter().map(|r| v.map(r.start)..v.map(r.end)).collect(),
            ),
            None => (source, spans),
        };
        let (line, col) = self.line_col(source);
        let mut report = Report::build(kind, (file, at[0].clone()))
            .with_config(
                Config::default()
                    .with_color(color)
                    .with_index_type(IndexType::Byte),
            )
            .with_message(format!("{file}:{line}:{col}: {}", self.message))
            .with_label(
                ALabel::new((file, at[0].clone()))
                    .with_message(&self.primary.message)
                    .with_order(0),
            );
        for (i, (l, r)) in self.secondary.iter().zip(&at[1..]).enumerate() {
            report = report.with_label(
                ALabel::new((file, r.clone()))
                    .with_message(&l.message)
                    .with_order(i as i32 + 1),
            );
        }
        for n in &self.notes {
            report = report.with_note(n);
        }
        let mut out = Vec::new();
        // Writing into a Vec cannot fail.
        let _ = report.finish().write((file, Source::from(text)), &mut out);
        String::from_utf8_lossy(&out).into_owned()
    }
}

/// Lines longer than this many bytes are shown in pieces around the labels.
pub const LONG_LINE: usize = 400;
/// Bytes shown either side of a label's end on a long line.
const CONTEXT: usize = 40;

/// The source with every long line cut down to the pieces around the label
/// ends on it (joined by `…`), and the map from old offsets to new.
struct View {
    text: String,
    /// `(old start, old end, new start)` of each piece kept, in order.
    pieces: Vec<(usize, usize, usize)>,
}

impl View {
    /// `None` when no label touches a long line.
    fn new(source: &str, spans: &[std::ops::Range<usize>]) -> Option<View> {
        let line_of = |o: usize| {
            let start = source[..o].rfind('\n').map_or(0, |k| k + 1);
            let end = source[o..].find('\n').map_or(source.len(), |k| o + k);
            (start, end)
        };
        let ends: Vec<usize> = spans.iter().flat_map(|r| [r.start, r.end]).collect();
        if ends.iter().all(|&o| {
            let (a, b) = line_of(o);
            b - a <= LONG_LINE
        }) {
            return None;
        }
        let mut ends = ends;
        ends.sort_unstable();
        let mut text = String::new();
        let mut pieces = Vec::new();
        let mut keep = |text: &mut String, a: usize, b: usize| {
            pieces.push((a, b, text.len()));
            text.push_str(&source[a..b]);
        };
        let mut at = 0; // start of the next line
        let mut k = 0; // next label end
        while at <= source.len() {
            let end = source[at..].find('\n').map_or(source.len(), |n| at + n);
            if end - at <= LONG_LINE {
                keep(&mut text, at, end);
            } else {
                // Windows around the label ends on this line, merged.
                let mut windows: Vec<(usize, usize)> = Vec::new();
                while k < ends.len() && ends[k] <= end {
                    let o = ends[k];
                    if o >= at {
                        let a = source.floor_char_boundary(o.saturating_sub(CONTEXT).max(at));
                        let b = source.ceil_char_boundary((o + CONTEXT).min(end));
                        match windows.last_mut() {
                            Some(w) if w.1 >= a => w.1 = w.1.max(b),
                            _ => windows.push((a, b)),
                        }
                    }
                    k += 1;
                }
                for (j, &(a, b)) in windows.iter().enumerate() {
                    if j > 0 || a > at {
                        text.push('…');
                    }
                    keep(&mut text, a, b);
                }
                if windows.last().is_some_and(|w| w.1 < end) {
                    text.push('…');
                }
            }
            while k < ends.len() && ends[k] <= end {
                k += 1;
            }
            if end == source.len() {
                break;
            }
            text.push('\n');
            at = end + 1;
        }
        Some(View { text, pieces })
    }

    /// Where old offset `o` (a label end) stands in the view.
    fn map(&self, o: usize) -> usize {
        let k = self.pieces.partition_point(|p| p.0 <= o).saturating_sub(1);
        let (a, b, n) = self.pieces[k];
        n + o.clamp(a, b) - a
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let kind = match self.severity {
            Severity::Error => "error",
            Severity::Warning => "warning",
        };
        write!(f, "{kind}: {}", self.message)
    }
}

/// A number as diagnostics print it: the shortest digits that read back as
/// the same `f64`, in scientific notation when very small or very large
/// (`1e-300`, not 300 zeros).
///
/// ```
/// use fuzzy_dsl::Num;
/// assert_eq!(Num(1e-300).to_string(), "1e-300");
/// assert_eq!(Num(-2.5e20).to_string(), "-2.5e20");
/// assert_eq!(Num(0.0001).to_string(), "0.0001");
/// assert_eq!(Num(150.0).to_string(), "150");
/// assert_eq!(Num(0.1 + 0.2).to_string(), "0.30000000000000004");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let a = self.0.abs();
        if a == 0.0 || !a.is_finite() || (1e-4..1e16).contains(&a) {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

/// The 1-based line and column (in characters) of byte `offset`.
pub fn line_col(source: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(source.len());
    let before = &source[..source.floor_char_boundary(offset)];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Every diagnostic a stage found, in source order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Diagnostics(pub Vec<Diagnostic>);

impl Diagnostics {
    /// Adds one.
    pub fn push(&mut self, d: Diagnostic) {
        self.0.push(d);
    }

    /// Whether any is an error.
    pub fn has_errors(&self) -> bool {
        self.0.iter().any(Diagnostic::is_error)
    }

    /// The errors and warnings, sorted by position (errors first on a tie).
    pub fn sorted(mut self) -> Self {
        self.0.sort_by(|a, b| {
            (a.primary.span.start, std::cmp::Reverse(a.severity))
                .cmp(&(b.primary.span.start, std::cmp::Reverse(b.severity)))
        });
        self
    }

    /// Renders them all, one after another.
    pub fn render(&self, file: &str, source: &str, color: bool) -> String {
        self.0
            .iter()
            .map(|d| d.render(file, source, color))
            .collect()
    }

    /// Iterates over them.
    pub fn iter(&self) -> std::slice::Iter<'_, Diagnostic> {
        self.0.iter()
    }

    /// How many there are.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

//! The syntax tree of a `.fz` file: what was written, with byte spans, before
//! any name is resolved or any number is checked.

use crate::Span;

/// A name as written, with where it was written.
#[derive(Debug, Clone, PartialEq)]
pub struct Ident {
    /// The name.
    pub name: String,
    /// Where it stands in the source.
    pub span: Span,
}

/// A binary arithmetic operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
}

/// An arithmetic expression over numbers and constants.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// A literal number, as written.
    Number {
        /// The digits as written (underscores included).
        text: String,
        /// Where.
        span: Span,
    },
    /// A constant's name.
    Name(Ident),
    /// `-x`
    Neg {
        /// The operand.
        operand: Box<Expr>,
        /// The whole expression.
        span: Span,
    },
    /// `a op b`
    Binary {
        /// The operator.
        op: BinOp,
        /// Left operand.
        lhs: Box<Expr>,
        /// Right operand.
        rhs: Box<Expr>,
        /// The whole expression.
        span: Span,
    },
}

impl Expr {
    /// Where the whole expression stands.
    pub fn span(&self) -> Span {
        match self {
            Expr::Number { span, .. } | Expr::Neg { span, .. } | Expr::Binary { span, .. } => *span,
            Expr::Name(id) => id.span,
        }
    }
}

/// `lo ..= hi`
#[derive(Debug, Clone, PartialEq)]
pub struct Range {
    /// Lower end.
    pub lo: Expr,
    /// Upper end.
    pub hi: Expr,
    /// The whole range.
    pub span: Span,
}

/// A unit of measure such as `mm/s`, kept as text (it documents, it is not
/// checked dimensionally).
#[derive(Debug, Clone, PartialEq)]
pub struct Unit {
    /// The unit with spaces removed, e.g. `mm/s`.
    pub text: String,
    /// Where.
    pub span: Span,
}

/// `tri(-M, 0.0, M)`: a function's name and its arguments.
#[derive(Debug, Clone, PartialEq)]
pub struct Call {
    /// The function's name (`tri`, `gaussian`, `centroid`, ...).
    pub name: Ident,
    /// Its arguments.
    pub args: Vec<Expr>,
    /// The whole call.
    pub span: Span,
}

/// What a term is defined as.
#[derive(Debug, Clone, PartialEq)]
pub enum TermBody {
    /// `tri(a, b, c)`, `linear(1.0, 2.0)`, `discrete(0.0, 1.0, 1.0, 0.0)`.
    Call(Call),
    /// `function(x * y)`: the formula as written, with its span.
    Formula {
        /// The formula's text, trimmed.
        text: String,
        /// Where the text stands.
        span: Span,
    },
    /// `100.0`: a constant (a singleton).
    Value(Expr),
}

/// `N = tri(-M, 0.0, M)`, `L = 100.0`, `S = gaussian(0.0, 1.0) * 0.5`
#[derive(Debug, Clone, PartialEq)]
pub struct TermDef {
    /// The term's name.
    pub name: Ident,
    /// What it computes.
    pub body: TermBody,
    /// Its height (`* 0.5`), if written.
    pub height: Option<Expr>,
    /// The whole definition.
    pub span: Span,
}

impl TermDef {
    /// The shape's call when the term is a call, as the fixed-point class
    /// writes its input terms.
    pub fn call(&self) -> Option<&Call> {
        match &self.body {
            TermBody::Call(c) => Some(c),
            _ => None,
        }
    }
}

/// `input e: i16 mm in -1000.0 ..= 1000.0 { ... }`
#[derive(Debug, Clone, PartialEq)]
pub struct InputDef {
    /// The input's name.
    pub name: Ident,
    /// Its integer carrier type for MCU code (`i16`, ...), if declared.
    pub carrier: Option<Ident>,
    /// Its unit, if any.
    pub unit: Option<Unit>,
    /// Its range.
    pub range: Range,
    /// The integer codes carrying the range (`as 0 ..= 255`), if declared.
    pub codes: Option<Range>,
    /// The path follower's signal that feeds it (`from curvature`), if
    /// named.
    pub signal: Option<Ident>,
    /// Its terms.
    pub terms: Vec<TermDef>,
    /// The whole declaration.
    pub span: Span,
}

/// `output v_l: i16 mm/s in 0.0 ..= 600.0 { L = 100.0 ... }`
#[derive(Debug, Clone, PartialEq)]
pub struct OutputDef {
    /// The output's name.
    pub name: Ident,
    /// Its integer carrier type, if declared.
    pub carrier: Option<Ident>,
    /// Its unit, if any.
    pub unit: Option<Unit>,
    /// Its declared range, if any.
    pub range: Option<Range>,
    /// The integer codes carrying the range (`as 0 ..= 255`), if declared.
    pub codes: Option<Range>,
    /// Its terms.
    pub terms: Vec<TermDef>,
    /// The whole declaration.
    pub span: Span,
}

/// One cell of a rule table: a term per output, or `_` for none.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// The names as written: one ident when run together (`HL`), several
    /// when separated by `/`.
    pub parts: Vec<Ident>,
    /// The whole cell.
    pub span: Span,
}

/// One row of a rule table.
#[derive(Debug, Clone, PartialEq)]
pub struct TableRow {
    /// The row's term of the first `by` input.
    pub label: Ident,
    /// Its cells.
    pub cells: Vec<Cell>,
    /// The whole row.
    pub span: Span,
}

/// `rules (v_l, v_r) by de, e { ... }`
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The outputs each cell assigns, in order.
    pub outputs: Vec<Ident>,
    /// Where the head's outputs stand.
    pub outputs_span: Span,
    /// The row input, then the column input if any.
    pub by: Vec<Ident>,
    /// Column labels (terms of the second `by` input).
    pub header: Vec<Ident>,
    /// Where the header stands (empty span when there is none).
    pub header_span: Span,
    /// The rows.
    pub rows: Vec<TableRow>,
    /// `tune` after the inputs: `fuzzyc tune` may change its cells.
    pub tune: Option<Span>,
    /// The whole table.
    pub span: Span,
}

/// `x is T`, `x is not very T`, `x is any`
#[derive(Debug, Clone, PartialEq)]
pub struct Clause {
    /// The variable.
    pub var: Ident,
    /// The words before the last, as written (hedges).
    pub hedges: Vec<Ident>,
    /// The last word: the term (or the hedge `any`).
    pub term: Ident,
    /// The whole clause.
    pub span: Span,
}

/// A rule's condition as written.
#[derive(Debug, Clone, PartialEq)]
pub enum Condition {
    /// `x is T`
    Is(Clause),
    /// `a and b and ...` (two or more)
    And(Vec<Condition>),
    /// `a or b or ...` (two or more)
    Or(Vec<Condition>),
}

impl Condition {
    /// Its clauses, left to right.
    pub fn clauses(&self) -> Vec<&Clause> {
        let mut out = Vec::new();
        let mut stack = vec![self];
        while let Some(c) = stack.pop() {
            match c {
                Condition::Is(clause) => out.push(clause),
                Condition::And(all) | Condition::Or(all) => stack.extend(all.iter().rev()),
            }
        }
        out
    }

    /// Whether an `or` is in it.
    pub fn has_or(&self) -> bool {
        let mut stack = vec![self];
        while let Some(c) = stack.pop() {
            match c {
                Condition::Is(_) => {}
                Condition::Or(..) => return true,
                Condition::And(all) => stack.extend(all),
            }
        }
        false
    }
}

/// `if e is N and de is P then v_l is H, v_r is L with 0.5;`
#[derive(Debug, Clone, PartialEq)]
pub struct IfRule {
    /// The antecedent.
    pub condition: Condition,
    /// The antecedent's clauses, left to right.
    pub conditions: Vec<Clause>,
    /// The consequent's clauses.
    pub conclusions: Vec<Clause>,
    /// The weight (`with 0.5`), if written.
    pub weight: Option<Expr>,
    /// The whole rule.
    pub span: Span,
}

/// The value of a setting.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A number, or a name such as `min` (an [`Expr::Name`]).
    Expr(Expr),
    /// `centroid(200)`
    Call(Call),
    /// `"text"`, without the quotes.
    Text {
        /// The text between the quotes.
        text: String,
        /// Where the whole string stands.
        span: Span,
    },
}

impl Value {
    /// Where the value stands.
    pub fn span(&self) -> Span {
        match self {
            Value::Expr(e) => e.span(),
            Value::Call(c) => c.span,
            Value::Text { span, .. } => *span,
        }
    }

    /// The name, when the value is one name.
    pub fn name(&self) -> Option<&Ident> {
        match self {
            Value::Expr(Expr::Name(id)) => Some(id),
            _ => None,
        }
    }
}

/// `block NAME { settings and rules }`
#[derive(Debug, Clone, PartialEq)]
pub struct BlockDef {
    /// Its name, if written.
    pub name: Option<Ident>,
    /// Its settings, tables and rules, in source order.
    pub items: Vec<Item>,
    /// The whole block.
    pub span: Span,
}

/// One item of a controller's body.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    /// `const M = 150.0;`, or `const M = 150.0 tune 20.0 ..= 400.0;`
    Const {
        /// Its name.
        name: Ident,
        /// Its value.
        value: Expr,
        /// The range `fuzzyc tune` may move it in, if declared tunable.
        tune: Option<Range>,
        /// The whole item.
        span: Span,
    },
    /// An input variable.
    Input(InputDef),
    /// An output variable.
    Output(OutputDef),
    /// `default (a, b) = (x, y);` or `default a = x;`
    Default {
        /// The outputs named.
        names: Vec<Ident>,
        /// Their values, in the same order (the lengths may differ: checked later).
        values: Vec<Expr>,
        /// The whole item.
        span: Span,
    },
    /// `tolerance = 0.5;` or `tolerance v_l = 1.0;`
    Tolerance {
        /// The output it applies to, or all.
        output: Option<Ident>,
        /// The tolerance in output units.
        value: Expr,
        /// The whole item.
        span: Span,
    },
    /// `key = value;`, such as `and = min;`, or `key var = value;`, such
    /// as `defuzzifier v = centroid(200);`
    Setting {
        /// The key.
        key: Ident,
        /// The variable it is about, if written.
        target: Option<Ident>,
        /// The value.
        value: Value,
        /// The whole item.
        span: Span,
    },
    /// A rule table.
    Table(Table),
    /// A single rule.
    Rule(IfRule),
    /// A rule block.
    Block(BlockDef),
}

/// A whole `.fz` file: one controller.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerDef {
    /// The controller's name.
    pub name: Ident,
    /// Its items, in source order.
    pub items: Vec<Item>,
    /// The whole controller.
    pub span: Span,
}

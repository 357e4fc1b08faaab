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

/// `N = tri(-M, 0.0, M)`
#[derive(Debug, Clone, PartialEq)]
pub struct TermDef {
    /// The term's name.
    pub name: Ident,
    /// The shape's name (`tri`, `trap`, `ramp`, `rect`).
    pub shape: Ident,
    /// Its arguments.
    pub args: Vec<Expr>,
    /// The whole definition.
    pub span: Span,
}

/// `input e: i16 mm in -1000.0 ..= 1000.0 { ... }`
#[derive(Debug, Clone, PartialEq)]
pub struct InputDef {
    /// The input's name.
    pub name: Ident,
    /// Its integer carrier type for MCU code (`i16`, ...).
    pub carrier: Ident,
    /// Its unit, if any.
    pub unit: Option<Unit>,
    /// Its range.
    pub range: Range,
    /// Its terms.
    pub terms: Vec<TermDef>,
    /// The whole declaration.
    pub span: Span,
}

/// `L = 100.0`
#[derive(Debug, Clone, PartialEq)]
pub struct SingletonDef {
    /// The term's name.
    pub name: Ident,
    /// Its value.
    pub value: Expr,
    /// The whole definition.
    pub span: Span,
}

/// `output v_l: i16 mm/s in 0.0 ..= 600.0 { L = 100.0 ... }`
#[derive(Debug, Clone, PartialEq)]
pub struct OutputDef {
    /// The output's name.
    pub name: Ident,
    /// Its integer carrier type.
    pub carrier: Ident,
    /// Its unit, if any.
    pub unit: Option<Unit>,
    /// Its declared range, if any.
    pub range: Option<Range>,
    /// Its singleton terms.
    pub terms: Vec<SingletonDef>,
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
    /// The whole table.
    pub span: Span,
}

/// `x is T`
#[derive(Debug, Clone, PartialEq)]
pub struct Clause {
    /// The variable.
    pub var: Ident,
    /// The term.
    pub term: Ident,
    /// The whole clause.
    pub span: Span,
}

/// `if e is N and de is P then v_l is H, v_r is L;`
#[derive(Debug, Clone, PartialEq)]
pub struct IfRule {
    /// The antecedent's clauses, joined by AND.
    pub conditions: Vec<Clause>,
    /// The consequent's clauses.
    pub conclusions: Vec<Clause>,
    /// The whole rule.
    pub span: Span,
}

/// One item of a controller's body.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    /// `const M = 150.0;`
    Const {
        /// Its name.
        name: Ident,
        /// Its value.
        value: Expr,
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
    /// `key = value;`, such as `and = min;`
    Setting {
        /// The key.
        key: Ident,
        /// The value.
        value: Ident,
        /// The whole item.
        span: Span,
    },
    /// A rule table.
    Table(Table),
    /// A single rule.
    Rule(IfRule),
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

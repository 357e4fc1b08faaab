//! fuzzylite's `Function` term: an infix expression over the engine's
//! variables, with fuzzylite 6's operators and functions.
//!
//! The syntax is fuzzylite 6's (its `FunctionFactory`), tightest first:
//!
//! | operators       | meaning                                   | grouping |
//! |-----------------|-------------------------------------------|----------|
//! | `~a`, `!a`      | `-a`; 0 if `a` = 1, else 1                 | prefix   |
//! | `a ^ b`         | `pow(a, b)`                               | right    |
//! | `*`, `/`, `%`   | product, quotient, `fmod`                 | left     |
//! | `+`, `-`        | sum, difference                           | left     |
//! | `a and b`       | 1 if both are 1, else 0                   | left     |
//! | `a or b`        | 1 if either is 1, else 0                  | left     |
//!
//! A prefix operator binds tighter than `^`, as in fuzzylite: `~2^2` is 4.
//! fuzzylite 6 has no unary minus (`-a` is refused: write `~a`), and it cuts
//! a formula at every operator character, so a number cannot have a signed
//! exponent (`1e-3` is refused: write `0.001`; `1e3` is fine). Comparisons
//! with 1 and the comparison functions use fuzzylite's tolerance of 10⁻⁶.
//!
//! The functions ([`Func1`], [`Func2`]) are called as `name(a)` or
//! `name(a, b)`. A number is written with digits, an optional `.` and an
//! optional unsigned exponent, or as `nan` or `inf`. `x` is the term's
//! argument (the value of the variable for a membership, the rule's degree
//! under a Takagi–Sugeno defuzzifier), even when a variable is called `x`;
//! any other name is a variable of the engine.
//!
//! fuzzylite parses a formula by a shunting-yard pass that also accepts
//! text that is not infix (`2 3 +`, `sin x`); this parser accepts infix
//! only, with the same tree for every formula it accepts.

use std::fmt;

use crate::engine::VarRef;
use crate::limits::{MAX_EXPR_OPS, MAX_NESTING};

/// fuzzylite's tolerance in comparisons (`fuzzylite::macheps`).
const MACHEPS: f64 = 1e-6;

/// A parsed `Function` term.
#[derive(Debug, Clone, PartialEq)]
pub struct Function {
    /// The formula as written.
    pub text: String,
    /// Its expression tree.
    pub root: Expr,
}

/// A node of a [`Function`]'s expression.
///
/// Two expressions are equal when they have the same shape and their numbers
/// have the same bits (so `nan` equals `nan`, and `0` differs from `-0`).
#[derive(Debug, Clone)]
pub enum Expr {
    /// A number.
    Number(f64),
    /// A variable's current value.
    Variable(VarRef),
    /// The term's argument `x` (for a WeightedAverage/Sum, the rule's degree).
    X,
    /// A prefix operator applied to an operand.
    Unary(UnaryOp, Box<Expr>),
    /// An infix operator applied to two operands.
    Binary(BinaryOp, Box<Expr>, Box<Expr>),
    /// A function of one argument.
    Call1(Func1, Box<Expr>),
    /// A function of two arguments.
    Call2(Func2, Box<Expr>, Box<Expr>),
}

impl PartialEq for Expr {
    fn eq(&self, other: &Expr) -> bool {
        match (self, other) {
            (Expr::Number(a), Expr::Number(b)) => a.to_bits() == b.to_bits(),
            (Expr::Variable(a), Expr::Variable(b)) => a == b,
            (Expr::X, Expr::X) => true,
            (Expr::Unary(o, a), Expr::Unary(p, b)) => o == p && a == b,
            (Expr::Binary(o, a, b), Expr::Binary(p, c, d)) => o == p && a == c && b == d,
            (Expr::Call1(f, a), Expr::Call1(g, b)) => f == g && a == b,
            (Expr::Call2(f, a, b), Expr::Call2(g, c, d)) => f == g && a == c && b == d,
            _ => false,
        }
    }
}

/// A prefix operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum UnaryOp {
    /// `~a`: `-a`.
    Negate,
    /// `!a`: 0 if `a` is 1 (within 10⁻⁶), else 1.
    Not,
}

/// An infix operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BinaryOp {
    /// `a ^ b`: `pow(a, b)`.
    Power,
    /// `a * b`.
    Multiply,
    /// `a / b`.
    Divide,
    /// `a % b`: `fmod(a, b)`.
    Modulo,
    /// `a + b`.
    Add,
    /// `a - b`.
    Subtract,
    /// `a and b`: 1 if both are 1 (within 10⁻⁶), else 0.
    And,
    /// `a or b`: 1 if either is 1 (within 10⁻⁶), else 0.
    Or,
}

/// A function of one argument, as C's `<cmath>` defines it.
#[allow(missing_docs)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Func1 {
    Abs,
    Fabs,
    Acos,
    Asin,
    Atan,
    Ceil,
    Cos,
    Cosh,
    Exp,
    Floor,
    Log,
    Log10,
    /// Half away from zero: `floor(a + 0.5)` for `a > 0`, else `ceil(a - 0.5)`.
    Round,
    Sin,
    Sinh,
    Sqrt,
    Tan,
    Tanh,
    Log1p,
    Acosh,
    Asinh,
    Atanh,
}

/// A function of two arguments.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Func2 {
    /// `gt(a, b)`: 1 if `a > b` beyond 10⁻⁶, else 0.
    Gt,
    /// `ge(a, b)`: 1 if `a ≥ b` within 10⁻⁶, else 0.
    Ge,
    /// `eq(a, b)`: 1 if `a = b` within 10⁻⁶ (or both NaN), else 0.
    Eq,
    /// `neq(a, b)`: `1 - eq(a, b)`.
    Neq,
    /// `le(a, b)`: 1 if `a ≤ b` within 10⁻⁶, else 0.
    Le,
    /// `lt(a, b)`: 1 if `a < b` beyond 10⁻⁶, else 0.
    Lt,
    /// `min(a, b)`, the other where one is NaN.
    Min,
    /// `max(a, b)`, the other where one is NaN.
    Max,
    /// `pow(a, b)`.
    Pow,
    /// `atan2(a, b)`: the angle of the point `(b, a)`.
    Atan2,
    /// `fmod(a, b)`.
    Fmod,
}

/// Why a formula could not be parsed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FunctionError {
    /// Byte offset in the formula.
    pub offset: usize,
    /// What was wrong.
    pub message: String,
}

impl fmt::Display for FunctionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "at byte {}: {}", self.offset, self.message)
    }
}

impl std::error::Error for FunctionError {}

impl UnaryOp {
    /// Its symbol: `~`.
    pub fn symbol(self) -> &'static str {
        match self {
            UnaryOp::Negate => "~",
            UnaryOp::Not => "!",
        }
    }

    /// Its value at `a`.
    pub fn apply(self, a: f64) -> f64 {
        match self {
            UnaryOp::Negate => -a,
            UnaryOp::Not => {
                if is_eq(a, 1.0) {
                    0.0
                } else {
                    1.0
                }
            }
        }
    }
}

impl BinaryOp {
    /// Every infix operator.
    pub const ALL: [BinaryOp; 8] = [
        BinaryOp::Power,
        BinaryOp::Multiply,
        BinaryOp::Divide,
        BinaryOp::Modulo,
        BinaryOp::Add,
        BinaryOp::Subtract,
        BinaryOp::And,
        BinaryOp::Or,
    ];

    /// Its symbol or keyword: `^`, `and`.
    pub fn symbol(self) -> &'static str {
        match self {
            BinaryOp::Power => "^",
            BinaryOp::Multiply => "*",
            BinaryOp::Divide => "/",
            BinaryOp::Modulo => "%",
            BinaryOp::Add => "+",
            BinaryOp::Subtract => "-",
            BinaryOp::And => "and",
            BinaryOp::Or => "or",
        }
    }

    /// fuzzylite's precedence (higher binds tighter; the prefix operators
    /// have 100).
    pub fn precedence(self) -> u8 {
        match self {
            BinaryOp::Power => 90,
            BinaryOp::Multiply | BinaryOp::Divide | BinaryOp::Modulo => 80,
            BinaryOp::Add | BinaryOp::Subtract => 70,
            BinaryOp::And => 60,
            BinaryOp::Or => 50,
        }
    }

    /// Whether `a op b op c` is `a op (b op c)` (only `^`).
    pub fn is_right_associative(self) -> bool {
        self == BinaryOp::Power
    }

    /// Its value at `(a, b)`.
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            BinaryOp::Power => a.powf(b),
            BinaryOp::Multiply => a * b,
            BinaryOp::Divide => a / b,
            BinaryOp::Modulo => a % b,
            BinaryOp::Add => a + b,
            BinaryOp::Subtract => a - b,
            BinaryOp::And => bool_value(is_eq(a, 1.0) && is_eq(b, 1.0)),
            BinaryOp::Or => bool_value(is_eq(a, 1.0) || is_eq(b, 1.0)),
        }
    }

    fn from_symbol(s: &str) -> Option<BinaryOp> {
        BinaryOp::ALL.into_iter().find(|o| o.symbol() == s)
    }
}

impl Func1 {
    /// Every function of one argument.
    pub const ALL: [Func1; 22] = [
        Func1::Abs,
        Func1::Fabs,
        Func1::Acos,
        Func1::Asin,
        Func1::Atan,
        Func1::Ceil,
        Func1::Cos,
        Func1::Cosh,
        Func1::Exp,
        Func1::Floor,
        Func1::Log,
        Func1::Log10,
        Func1::Round,
        Func1::Sin,
        Func1::Sinh,
        Func1::Sqrt,
        Func1::Tan,
        Func1::Tanh,
        Func1::Log1p,
        Func1::Acosh,
        Func1::Asinh,
        Func1::Atanh,
    ];

    /// Its name in a formula: `log10`.
    pub fn name(self) -> &'static str {
        match self {
            Func1::Abs => "abs",
            Func1::Fabs => "fabs",
            Func1::Acos => "acos",
            Func1::Asin => "asin",
            Func1::Atan => "atan",
            Func1::Ceil => "ceil",
            Func1::Cos => "cos",
            Func1::Cosh => "cosh",
            Func1::Exp => "exp",
            Func1::Floor => "floor",
            Func1::Log => "log",
            Func1::Log10 => "log10",
            Func1::Round => "round",
            Func1::Sin => "sin",
            Func1::Sinh => "sinh",
            Func1::Sqrt => "sqrt",
            Func1::Tan => "tan",
            Func1::Tanh => "tanh",
            Func1::Log1p => "log1p",
            Func1::Acosh => "acosh",
            Func1::Asinh => "asinh",
            Func1::Atanh => "atanh",
        }
    }

    /// The function called `name`.
    pub fn from_name(name: &str) -> Option<Func1> {
        Func1::ALL.into_iter().find(|f| f.name() == name)
    }

    /// Its value at `a`.
    pub fn apply(self, a: f64) -> f64 {
        match self {
            Func1::Abs | Func1::Fabs => a.abs(),
            Func1::Acos => a.acos(),
            Func1::Asin => a.asin(),
            Func1::Atan => a.atan(),
            Func1::Ceil => a.ceil(),
            Func1::Cos => a.cos(),
            Func1::Cosh => a.cosh(),
            Func1::Exp => a.exp(),
            Func1::Floor => a.floor(),
            Func1::Log => a.ln(),
            Func1::Log10 => a.log10(),
            Func1::Round => {
                if a > 0.0 {
                    (a + 0.5).floor()
                } else {
                    (a - 0.5).ceil()
                }
            }
            Func1::Sin => a.sin(),
            Func1::Sinh => a.sinh(),
            Func1::Sqrt => a.sqrt(),
            Func1::Tan => a.tan(),
            Func1::Tanh => a.tanh(),
            Func1::Log1p => a.ln_1p(),
            Func1::Acosh => a.acosh(),
            Func1::Asinh => a.asinh(),
            Func1::Atanh => a.atanh(),
        }
    }
}

impl Func2 {
    /// Every function of two arguments.
    pub const ALL: [Func2; 11] = [
        Func2::Gt,
        Func2::Ge,
        Func2::Eq,
        Func2::Neq,
        Func2::Le,
        Func2::Lt,
        Func2::Min,
        Func2::Max,
        Func2::Pow,
        Func2::Atan2,
        Func2::Fmod,
    ];

    /// Its name in a formula: `atan2`.
    pub fn name(self) -> &'static str {
        match self {
            Func2::Gt => "gt",
            Func2::Ge => "ge",
            Func2::Eq => "eq",
            Func2::Neq => "neq",
            Func2::Le => "le",
            Func2::Lt => "lt",
            Func2::Min => "min",
            Func2::Max => "max",
            Func2::Pow => "pow",
            Func2::Atan2 => "atan2",
            Func2::Fmod => "fmod",
        }
    }

    /// The function called `name`.
    pub fn from_name(name: &str) -> Option<Func2> {
        Func2::ALL.into_iter().find(|f| f.name() == name)
    }

    /// Its value at `(a, b)`.
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            Func2::Gt => bool_value(!is_eq(a, b) && a > b),
            Func2::Ge => bool_value(is_eq(a, b) || a > b),
            Func2::Eq => bool_value(is_eq(a, b)),
            Func2::Neq => bool_value(!is_eq(a, b)),
            Func2::Le => bool_value(is_eq(a, b) || a < b),
            Func2::Lt => bool_value(!is_eq(a, b) && a < b),
            Func2::Min => {
                if a.is_nan() {
                    b
                } else if b.is_nan() || a < b {
                    a
                } else {
                    b
                }
            }
            Func2::Max => {
                if a.is_nan() {
                    b
                } else if b.is_nan() || a > b {
                    a
                } else {
                    b
                }
            }
            Func2::Pow => a.powf(b),
            Func2::Atan2 => a.atan2(b),
            Func2::Fmod => a % b,
        }
    }
}

/// fuzzylite's `Op::isEq` at its default tolerance.
fn is_eq(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() < MACHEPS || (a.is_nan() && b.is_nan())
}

fn bool_value(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

impl Expr {
    /// Its value, with `x` for [`Expr::X`] and `value` for the variables.
    ///
    /// It recurses as deep as the tree, which for a parsed formula is at most
    /// [`MAX_EXPR_OPS`] + 1.
    pub fn eval(&self, x: f64, value: &dyn Fn(VarRef) -> f64) -> f64 {
        match self {
            Expr::Number(n) => *n,
            Expr::Variable(v) => value(*v),
            Expr::X => x,
            Expr::Unary(op, a) => op.apply(a.eval(x, value)),
            Expr::Binary(op, a, b) => {
                let a = a.eval(x, value);
                op.apply(a, b.eval(x, value))
            }
            Expr::Call1(f, a) => f.apply(a.eval(x, value)),
            Expr::Call2(f, a, b) => {
                let a = a.eval(x, value);
                f.apply(a, b.eval(x, value))
            }
        }
    }

    /// Its text in fuzzylite 6's syntax, naming the variables by `name`;
    /// [`Function::parse`] reads it back to the same value at every point
    /// (and to the same tree, when every number is positive or NaN).
    pub fn to_fll(&self, name: &dyn Fn(VarRef) -> String) -> String {
        let mut out = String::new();
        self.write(name, &mut out);
        out
    }

    /// How tightly it binds as an operand: 100 for prefix operators (and
    /// negative numbers, written `~n`), 255 for atoms.
    fn precedence(&self) -> u8 {
        match self {
            Expr::Number(n) if n.is_sign_negative() && !n.is_nan() => 100,
            Expr::Unary(..) => 100,
            Expr::Binary(op, ..) => op.precedence(),
            _ => 255,
        }
    }

    fn write(&self, name: &dyn Fn(VarRef) -> String, out: &mut String) {
        match self {
            Expr::Number(n) => out.push_str(&formula_number(*n)),
            Expr::Variable(v) => out.push_str(&name(*v)),
            Expr::X => out.push('x'),
            Expr::Unary(op, a) => {
                out.push_str(op.symbol());
                a.write_operand(a.precedence() < 100, name, out);
            }
            Expr::Binary(op, a, b) => {
                let p = op.precedence();
                let right = op.is_right_associative();
                a.write_operand(
                    a.precedence() < p || (right && a.precedence() == p),
                    name,
                    out,
                );
                out.push(' ');
                out.push_str(op.symbol());
                out.push(' ');
                b.write_operand(
                    b.precedence() < p || (!right && b.precedence() == p),
                    name,
                    out,
                );
            }
            Expr::Call1(f, a) => {
                out.push_str(f.name());
                out.push('(');
                a.write(name, out);
                out.push(')');
            }
            Expr::Call2(f, a, b) => {
                out.push_str(f.name());
                out.push('(');
                a.write(name, out);
                out.push_str(", ");
                b.write(name, out);
                out.push(')');
            }
        }
    }

    fn write_operand(&self, parens: bool, name: &dyn Fn(VarRef) -> String, out: &mut String) {
        if parens {
            out.push('(');
            self.write(name, out);
            out.push(')');
        } else {
            self.write(name, out);
        }
    }
}

/// `n` as a formula reads it: no signed exponent (fuzzylite would cut it),
/// a negative number negated with `~`.
fn formula_number(n: f64) -> String {
    if n.is_nan() {
        "nan".into()
    } else if n.is_sign_negative() {
        format!("~{}", formula_number(-n))
    } else if n.is_infinite() {
        "inf".into()
    } else if n >= 1e16 {
        format!("{n:e}")
    } else {
        format!("{n}")
    }
}

impl Function {
    /// Parses `text`, resolving names with `lookup`.
    ///
    /// The error's offset is the byte where the formula stops making sense,
    /// and its message says what was expected there. A formula with more
    /// than [`MAX_EXPR_OPS`] operators and calls, or brackets nested deeper
    /// than [`MAX_NESTING`], is refused.
    pub fn parse(
        text: &str,
        lookup: &dyn Fn(&str) -> Option<VarRef>,
    ) -> Result<Function, FunctionError> {
        let root = Parser::new(text, lookup).run()?;
        Ok(Function {
            text: text.to_string(),
            root,
        })
    }

    /// Its value at `x`, reading the variables with `value`.
    pub fn eval(&self, x: f64, value: &dyn Fn(VarRef) -> f64) -> f64 {
        self.root.eval(x, value)
    }

    /// Its formula in fuzzylite 6's syntax, regenerated from the tree (see
    /// [`Expr::to_fll`]).
    pub fn to_fll(&self, name: &dyn Fn(VarRef) -> String) -> String {
        self.root.to_fll(name)
    }
}

/// A token of a formula: fuzzylite cuts it at white space, brackets, commas
/// and operator characters.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Token<'a> {
    Open,
    Close,
    Comma,
    /// One of `! ~ ^ * / % + -`.
    Symbol(char),
    /// Anything else: a number, a name, a function, `and`, `or`.
    Word(&'a str),
    End,
}

const SYMBOLS: &str = "!~^*/%+-";

/// What waits on the operator stack.
#[derive(Debug, Clone, Copy)]
enum Pending {
    Prefix(UnaryOp),
    Infix(BinaryOp),
    /// `(` at this offset.
    Paren(usize),
    /// A function's `(` at this offset, with the arguments closed so far.
    Call(Callee, usize, usize),
}

#[derive(Debug, Clone, Copy)]
enum Callee {
    One(Func1),
    Two(Func2),
}

impl Callee {
    fn arity(self) -> usize {
        match self {
            Callee::One(_) => 1,
            Callee::Two(_) => 2,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Callee::One(f) => f.name(),
            Callee::Two(f) => f.name(),
        }
    }
}

/// A shunting-yard parser that checks, token by token, that the formula is
/// infix: no recursion at all, so nesting costs no stack.
struct Parser<'a, 'l> {
    text: &'a str,
    pos: usize,
    lookup: &'l dyn Fn(&str) -> Option<VarRef>,
    operands: Vec<Expr>,
    pending: Vec<Pending>,
    ops: usize,
    depth: usize,
}

impl<'a, 'l> Parser<'a, 'l> {
    fn new(text: &'a str, lookup: &'l dyn Fn(&str) -> Option<VarRef>) -> Self {
        Parser {
            text,
            pos: 0,
            lookup,
            operands: Vec::new(),
            pending: Vec::new(),
            ops: 0,
            depth: 0,
        }
    }

    fn error<T>(&self, offset: usize, message: impl Into<String>) -> Result<T, FunctionError> {
        Err(FunctionError {
            offset,
            message: message.into(),
        })
    }

    /// The next token and its offset.
    fn next(&mut self) -> (Token<'a>, usize) {
        let rest = &self.text[self.pos..];
        let trimmed = rest.trim_start_matches(is_space);
        let start = self.pos + (rest.len() - trimmed.len());
        let Some(c) = trimmed.chars().next() else {
            self.pos = self.text.len();
            return (Token::End, self.text.len());
        };
        let token = match c {
            '(' => Token::Open,
            ')' => Token::Close,
            ',' => Token::Comma,
            c if SYMBOLS.contains(c) => Token::Symbol(c),
            _ => {
                let len = trimmed
                    .find(|c: char| is_space(c) || "(),".contains(c) || SYMBOLS.contains(c))
                    .unwrap_or(trimmed.len());
                self.pos = start + len;
                return (Token::Word(&trimmed[..len]), start);
            }
        };
        self.pos = start + c.len_utf8();
        (token, start)
    }

    fn count_op(&mut self, offset: usize) -> Result<(), FunctionError> {
        self.ops += 1;
        if self.ops > MAX_EXPR_OPS {
            return self.error(
                offset,
                format!("more than {MAX_EXPR_OPS} operators and function calls in one formula"),
            );
        }
        Ok(())
    }

    fn open(&mut self, offset: usize) -> Result<(), FunctionError> {
        self.depth += 1;
        if self.depth > MAX_NESTING {
            return self.error(offset, format!("brackets nested deeper than {MAX_NESTING}"));
        }
        Ok(())
    }

    fn pop_operand(&mut self) -> Expr {
        // The token checks keep an operand for every operator; NaN is never
        // reached.
        self.operands.pop().unwrap_or(Expr::Number(f64::NAN))
    }

    /// Applies the operator on top of the stack to its operands.
    fn reduce(&mut self, op: Pending) {
        let e = match op {
            Pending::Prefix(op) => {
                let a = self.pop_operand();
                Expr::Unary(op, Box::new(a))
            }
            Pending::Infix(op) => {
                let b = self.pop_operand();
                let a = self.pop_operand();
                Expr::Binary(op, Box::new(a), Box::new(b))
            }
            Pending::Paren(_) | Pending::Call(..) => return,
        };
        self.operands.push(e);
    }

    /// Reduces every operator above the innermost bracket whose precedence
    /// says it goes before `op` (all of them for `None`).
    fn reduce_before(&mut self, op: Option<BinaryOp>) {
        while let Some(&top) = self.pending.last() {
            let p = match top {
                Pending::Prefix(_) => 100,
                Pending::Infix(t) => t.precedence(),
                Pending::Paren(_) | Pending::Call(..) => return,
            };
            let goes = match op {
                None => true,
                Some(op) => {
                    p > op.precedence() || (p == op.precedence() && !op.is_right_associative())
                }
            };
            if !goes {
                return;
            }
            self.pending.pop();
            self.reduce(top);
        }
    }

    /// An operand word: a number, `x`, or a variable.
    fn operand(&mut self, word: &str, offset: usize) -> Result<Expr, FunctionError> {
        if let Some(n) = number(word) {
            return if n.is_infinite() && word != "inf" {
                self.error(
                    offset,
                    format!(
                        "`{word}` is beyond the largest number (fuzzylite 6 reads it as a name)"
                    ),
                )
            } else {
                Ok(Expr::Number(n))
            };
        }
        if word == "x" {
            return Ok(Expr::X);
        }
        if let Some(v) = (self.lookup)(word) {
            return Ok(Expr::Variable(v));
        }
        let shown = shorten(word);
        let rest = &self.text[offset + word.len()..];
        let cut_exponent = word.len() > 1
            && (word.ends_with('e') || word.ends_with('E'))
            && number(&word[..word.len() - 1]).is_some()
            && (rest.starts_with('-') || rest.starts_with('+'));
        if rest.trim_start_matches(is_space).starts_with('(') {
            self.error(offset, format!("`{shown}` is no function of fuzzylite 6"))
        } else if cut_exponent {
            self.error(
                offset,
                format!(
                    "fuzzylite 6 cuts a number at `{}`, so `{shown}` is no number: write it without a signed exponent",
                    &rest[..1]
                ),
            )
        } else {
            self.error(
                offset,
                format!("`{shown}` is neither a number, `x`, nor a variable of the engine"),
            )
        }
    }

    fn run(mut self) -> Result<Expr, FunctionError> {
        if self.text.trim_matches(is_space).is_empty() {
            return self.error(0, "expected a formula, found nothing");
        }
        let mut expect_operand = true;
        loop {
            let (token, at) = self.next();
            if expect_operand {
                match token {
                    Token::Open => {
                        self.open(at)?;
                        self.pending.push(Pending::Paren(at));
                    }
                    Token::Symbol('~') | Token::Symbol('!') => {
                        self.count_op(at)?;
                        let op = if token == Token::Symbol('~') {
                            UnaryOp::Negate
                        } else {
                            UnaryOp::Not
                        };
                        self.pending.push(Pending::Prefix(op));
                    }
                    Token::Symbol('-') => {
                        return self.error(
                            at,
                            "expected an operand, found `-`: fuzzylite 6 has no unary minus, negate with `~`",
                        );
                    }
                    Token::Word(w) if w == "and" || w == "or" => {
                        return self.error(at, format!("expected an operand before `{w}`"));
                    }
                    Token::Word(w) => {
                        let callee = Func1::from_name(w)
                            .map(Callee::One)
                            .or_else(|| Func2::from_name(w).map(Callee::Two));
                        if let Some(callee) = callee {
                            let (next, paren) = self.next();
                            if next != Token::Open {
                                return self.error(
                                    paren,
                                    format!("expected `(` after the function `{w}`"),
                                );
                            }
                            self.count_op(at)?;
                            self.open(paren)?;
                            self.pending.push(Pending::Call(callee, paren, 0));
                        } else {
                            let e = self.operand(w, at)?;
                            self.operands.push(e);
                            expect_operand = false;
                        }
                    }
                    Token::Close | Token::Comma | Token::Symbol(_) | Token::End => {
                        let found = describe(token, &self.text[at..]);
                        return self.error(
                            at,
                            format!(
                                "expected a number, a variable, a function or `(`, found {found}"
                            ),
                        );
                    }
                }
            } else {
                match token {
                    Token::Symbol(c) => {
                        let Some(op) = BinaryOp::from_symbol(c.encode_utf8(&mut [0; 4])) else {
                            return self.error(
                                at,
                                format!("expected an operator, `)`, `,` or the end, found `{c}`"),
                            );
                        };
                        self.infix(op, at)?;
                        expect_operand = true;
                    }
                    Token::Word("and") => {
                        self.infix(BinaryOp::And, at)?;
                        expect_operand = true;
                    }
                    Token::Word("or") => {
                        self.infix(BinaryOp::Or, at)?;
                        expect_operand = true;
                    }
                    Token::Close => {
                        self.reduce_before(None);
                        match self.pending.pop() {
                            Some(Pending::Paren(_)) => {}
                            Some(Pending::Call(callee, _, args)) => {
                                if args + 1 != callee.arity() {
                                    return self.arity_error(callee, at, args + 1);
                                }
                                self.call(callee);
                            }
                            _ => return self.error(at, "`)` closes no `(`"),
                        }
                        self.depth -= 1;
                    }
                    Token::Comma => {
                        self.reduce_before(None);
                        match self.pending.last_mut() {
                            Some(Pending::Call(callee, _, args)) => {
                                *args += 1;
                                let (callee, args) = (*callee, *args);
                                if args >= callee.arity() {
                                    return self.arity_error(callee, at, args + 1);
                                }
                            }
                            _ => {
                                return self.error(at, "`,` outside a function's arguments");
                            }
                        }
                        expect_operand = true;
                    }
                    Token::End => {
                        self.reduce_before(None);
                        return match self.pending.pop() {
                            Some(Pending::Paren(open)) => self.error(open, "`(` is never closed"),
                            Some(Pending::Call(callee, open, _)) => self.error(
                                open,
                                format!("the `(` of `{}` is never closed", callee.name()),
                            ),
                            _ => Ok(self.pop_operand()),
                        };
                    }
                    Token::Open | Token::Word(_) => {
                        let found = describe(token, &self.text[at..]);
                        return self.error(
                            at,
                            format!("expected an operator, `)`, `,` or the end, found {found}"),
                        );
                    }
                }
            }
        }
    }

    fn infix(&mut self, op: BinaryOp, at: usize) -> Result<(), FunctionError> {
        self.count_op(at)?;
        self.reduce_before(Some(op));
        self.pending.push(Pending::Infix(op));
        Ok(())
    }

    fn call(&mut self, callee: Callee) {
        let e = match callee {
            Callee::One(f) => {
                let a = self.pop_operand();
                Expr::Call1(f, Box::new(a))
            }
            Callee::Two(f) => {
                let b = self.pop_operand();
                let a = self.pop_operand();
                Expr::Call2(f, Box::new(a), Box::new(b))
            }
        };
        self.operands.push(e);
    }

    fn arity_error<T>(&self, callee: Callee, at: usize, got: usize) -> Result<T, FunctionError> {
        let n = callee.arity();
        self.error(
            at,
            format!(
                "`{}` takes {n} argument{}, found {}{got}",
                callee.name(),
                if n == 1 { "" } else { "s" },
                if got > n { "at least " } else { "" },
            ),
        )
    }
}

/// C's `isspace`: what fuzzylite's tokenizer skips.
fn is_space(c: char) -> bool {
    matches!(c, ' ' | '\t' | '\n' | '\u{b}' | '\u{c}' | '\r')
}

/// The number `word` is for fuzzylite 6 (`Op::toScalar` of a whole token):
/// digits with an optional `.` and an unsigned exponent, `nan` or `inf`;
/// infinite where the digits overflow.
fn number(word: &str) -> Option<f64> {
    match word {
        "nan" => return Some(f64::NAN),
        "inf" => return Some(f64::INFINITY),
        _ => {}
    }
    let b = word.as_bytes();
    let mut i = 0;
    let mut digits = 0;
    while i < b.len() && b[i].is_ascii_digit() {
        i += 1;
        digits += 1;
    }
    if i < b.len() && b[i] == b'.' {
        i += 1;
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
            digits += 1;
        }
    }
    if digits == 0 {
        return None;
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        i += 1;
        let start = i;
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
        if i == start {
            return None;
        }
    }
    if i != b.len() {
        return None;
    }
    word.parse().ok()
}

/// A word cut to a readable length for a message.
fn shorten(word: &str) -> String {
    const MAX: usize = 40;
    if word.len() <= MAX {
        word.to_string()
    } else {
        let cut = word.floor_char_boundary(MAX);
        format!("{}…", &word[..cut])
    }
}

fn describe(token: Token<'_>, rest: &str) -> String {
    match token {
        Token::End => "the end".into(),
        Token::Word(w) => format!("`{}`", shorten(w)),
        _ => format!("`{}`", rest.chars().next().unwrap_or(' ')),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::process::Command;

    const NAMES: [&str; 3] = ["a", "b", "d"];

    fn lookup(name: &str) -> Option<VarRef> {
        NAMES.iter().position(|n| *n == name).map(VarRef::Input)
    }

    fn parse(text: &str) -> Function {
        Function::parse(text, &lookup).unwrap_or_else(|e| panic!("`{text}`: {e}"))
    }

    fn at(text: &str, vars: [f64; 3], x: f64) -> f64 {
        parse(text).eval(x, &|v| match v {
            VarRef::Input(i) => vars[i],
            VarRef::Output(_) => f64::NAN,
        })
    }

    fn error(text: &str) -> FunctionError {
        match Function::parse(text, &lookup) {
            Ok(f) => panic!("`{text}` parsed as {:?}", f.root),
            Err(e) => e,
        }
    }

    fn name(v: VarRef) -> String {
        match v {
            VarRef::Input(i) => NAMES[i].to_string(),
            VarRef::Output(i) => format!("out{i}"),
        }
    }

    #[test]
    fn precedence_is_fuzzylites() {
        let v = [2.0, 3.0, 4.0];
        assert_eq!(at("~2^2", v, 0.0), 4.0);
        assert_eq!(at("~ ~2^3", v, 0.0), 8.0);
        assert_eq!(at("2^3^2", v, 0.0), 512.0);
        assert_eq!(at("2^~3^2", v, 0.0), 512.0);
        assert_eq!(at("1 + 2 * 3", v, 0.0), 7.0);
        assert_eq!(at("(1 + 2) * 3", v, 0.0), 9.0);
        assert_eq!(at("a - b - d", v, 0.0), -5.0);
        assert_eq!(at("d / a * b", v, 0.0), 6.0);
        assert_eq!(at("7 % d * 2", v, 0.0), 6.0);
        assert_eq!(at("x * a", v, 0.5), 1.0);
        assert_eq!(at("1 + 0 and 1", v, 0.0), 1.0);
        // `and` binds tighter than `or`.
        assert_eq!(at("1 or 1 and 0", v, 0.0), 1.0);
        assert_eq!(at("(1 or 1) and 0", v, 0.0), 0.0);
        assert_eq!(at("!a", v, 0.0), 1.0);
        assert_eq!(at("!(a - 1)", v, 0.0), 0.0);
        assert_eq!(at("!a - 1", v, 0.0), 0.0);
        assert_eq!(at("pow(a, b) + max(min(a, b), d)", v, 0.0), 12.0);
        assert_eq!(at("sin (0)", v, 0.0), 0.0);
    }

    #[test]
    fn numbers_are_fuzzylite_6s() {
        let v = [0.0; 3];
        assert_eq!(at("1e3", v, 0.0), 1000.0);
        assert_eq!(at("1E3", v, 0.0), 1000.0);
        assert_eq!(at(".5", v, 0.0), 0.5);
        assert_eq!(at("5.", v, 0.0), 5.0);
        assert_eq!(at("inf", v, 0.0), f64::INFINITY);
        assert!(at("nan", v, 0.0).is_nan());
        assert_eq!(at("~inf", v, 0.0), f64::NEG_INFINITY);
        assert_eq!(at("0.1 + 0.2", v, 0.0), 0.1 + 0.2);
        // fuzzylite 6 reads both as numbers (105).
        assert_eq!(at("1.e2 + 0.5e1", v, 0.0), 105.0);
        // `x` is the argument even where a variable is called `x`.
        let shadow = Function::parse("x", &|_| Some(VarRef::Input(0))).map(|f| f.root);
        assert_eq!(shadow, Ok(Expr::X));
    }

    fn tree() -> impl proptest::strategy::Strategy<Value = Expr> {
        use proptest::prelude::*;
        let leaf = prop_oneof![
            (0u32..2000).prop_map(|n| Expr::Number(f64::from(n) / 8.0)),
            Just(Expr::Number(1e300)),
            Just(Expr::Number(f64::NAN)),
            Just(Expr::X),
            (0usize..3).prop_map(|i| Expr::Variable(VarRef::Input(i))),
        ];
        leaf.prop_recursive(6, 48, 2, |inner| {
            prop_oneof![
                (0usize..2, inner.clone()).prop_map(|(k, a)| {
                    Expr::Unary([UnaryOp::Negate, UnaryOp::Not][k], Box::new(a))
                }),
                (0usize..8, inner.clone(), inner.clone()).prop_map(|(k, a, b)| {
                    Expr::Binary(BinaryOp::ALL[k], Box::new(a), Box::new(b))
                }),
                (0usize..22, inner.clone())
                    .prop_map(|(k, a)| Expr::Call1(Func1::ALL[k], Box::new(a))),
                (0usize..11, inner.clone(), inner)
                    .prop_map(|(k, a, b)| { Expr::Call2(Func2::ALL[k], Box::new(a), Box::new(b)) }),
            ]
        })
    }

    proptest::proptest! {
        /// Every tree is written as a formula that reads back to it.
        #[test]
        fn every_tree_is_written_back_to_itself(root in tree()) {
            let written = root.to_fll(&name);
            let back = Function::parse(&written, &lookup).map(|f| f.root);
            proptest::prop_assert_eq!(back, Ok(root), "written as `{}`", written);
        }


        /// Any text: an error with an offset inside it, or a tree that
        /// writes back to itself; never a panic.
        #[test]
        fn any_text_parses_or_is_refused(text in "[a-dx0-9.eE()~!^*/%+, -]{0,40}|(sin|pow|and|or|nan|inf|[ab(),~^ ]){0,30}") {
            match Function::parse(&text, &lookup) {
                Err(e) => proptest::prop_assert!(e.offset <= text.len(), "{e} in `{text}`"),
                Ok(f) => {
                    let written = f.to_fll(&name);
                    let back = Function::parse(&written, &lookup);
                    proptest::prop_assert_eq!(back.map(|b| b.root), Ok(f.root.clone()), "`{}` as `{}`", text, written);
                }
            }
        }
    }

    #[test]
    fn tolerance_and_nan_are_fuzzylites() {
        let v = [1.0000005, 1.0, f64::NAN];
        assert_eq!(at("eq(a, b)", v, 0.0), 1.0);
        assert_eq!(at("gt(a, b)", v, 0.0), 0.0);
        assert_eq!(at("ge(b, a)", v, 0.0), 1.0);
        assert_eq!(at("lt(b, a)", v, 0.0), 0.0);
        assert_eq!(at("a and 1", v, 0.0), 1.0);
        assert_eq!(at("eq(d, d)", v, 0.0), 1.0);
        assert_eq!(at("neq(d, d)", v, 0.0), 0.0);
        assert_eq!(at("min(d, b)", v, 0.0), 1.0);
        assert_eq!(at("max(b, d)", v, 0.0), 1.0);
        assert_eq!(at("round(~2.5)", v, 0.0), -3.0);
        assert_eq!(at("round(0.49999999999999994)", v, 0.0), 1.0);
    }

    #[test]
    fn refusals_say_where_and_what() {
        let e = error("a * -b");
        assert_eq!(e.offset, 4);
        assert!(e.message.contains("unary minus"), "{}", e.message);
        let e = error("1e-3 + a");
        assert_eq!(e.offset, 0);
        assert!(e.message.contains("signed exponent"), "{}", e.message);
        let e = error("sin a");
        assert_eq!(
            (e.offset, e.message.as_str()),
            (4, "expected `(` after the function `sin`")
        );
        let e = error("pow(a)");
        assert_eq!(
            (e.offset, e.message.as_str()),
            (5, "`pow` takes 2 arguments, found 1")
        );
        let e = error("sin(a, b)");
        assert_eq!(e.offset, 5);
        assert!(e.message.contains("takes 1 argument"), "{}", e.message);
        assert_eq!(error("(a + b").offset, 0);
        assert_eq!(error("a + (b").offset, 4);
        assert_eq!(error("a)").offset, 1);
        assert_eq!(error("a b").offset, 2);
        assert_eq!(error("2 3 +").offset, 2);
        assert_eq!(error("a +").offset, 3);
        assert_eq!(error("").offset, 0);
        assert_eq!(error("  ").offset, 0);
        assert_eq!(error("(a, b)").offset, 2);
        assert_eq!(error("sin()").offset, 4);
        assert_eq!(error("and a").offset, 0);
        assert_eq!(error("a ~ b").offset, 2);
        let e = error("a + c");
        assert_eq!(e.offset, 4);
        assert!(e.message.contains("`c`"), "{}", e.message);
        assert!(error("1e400").message.contains("largest"));
        let e = error("expm1(a)");
        assert_eq!(
            (e.offset, e.message.as_str()),
            (0, "`expm1` is no function of fuzzylite 6")
        );
        assert_eq!(error("a + é").offset, 4);
    }

    #[test]
    fn limits_are_enforced() {
        let deep = format!("{}a{}", "(".repeat(MAX_NESTING), ")".repeat(MAX_NESTING));
        assert_eq!(at(&deep, [3.0, 0.0, 0.0], 0.0), 3.0);
        let deeper = format!("({deep})");
        assert!(error(&deeper).message.contains("nested"));
        let calls = format!(
            "{}a{}",
            "sin(".repeat(MAX_NESTING + 1),
            ")".repeat(MAX_NESTING + 1)
        );
        assert_eq!(error(&calls).offset, 4 * MAX_NESTING + 3);
        let many = vec!["1"; MAX_EXPR_OPS + 1].join(" + ");
        assert_eq!(at(&many, [0.0; 3], 0.0), (MAX_EXPR_OPS + 1) as f64);
        let too_many = format!("{many} + 1");
        assert!(error(&too_many).message.contains("more than"));
        let prefixes = format!("{}a", "~".repeat(MAX_EXPR_OPS + 1));
        assert!(error(&prefixes).message.contains("more than"));
        // A long formula of nested calls and brackets parses without
        // recursion; its depth stays within the limits.
        let long = "1 + ".repeat(10_000) + "1";
        assert!(error(&long).message.contains("more than"));
    }

    #[test]
    fn to_fll_reads_back_to_the_same_tree() {
        for text in [
            "a + b * d",
            "(a + b) * d",
            "a - (b - d)",
            "a - b - d",
            "(2 ^ 3) ^ 2",
            "2 ^ 3 ^ 2",
            "~2 ^ 2",
            "~(2 ^ 2)",
            "!(a and b) or ~a",
            "a or (b or d)",
            "(a or b) and d",
            "a % (b * d)",
            "x * sin(a) / pow(b, ~d)",
            "atan2(a, b) + fmod(a, 0.1)",
            "nan + inf + 1e300 + 0.000001 + 123456789012345680000",
        ] {
            let f = parse(text);
            let written = f.to_fll(&name);
            let back = parse(&written);
            assert_eq!(back.root, f.root, "`{text}` written as `{written}`");
        }
        let negative = Expr::Binary(
            BinaryOp::Power,
            Box::new(Expr::Number(-2.0)),
            Box::new(Expr::Number(1e-7)),
        );
        assert_eq!(negative.to_fll(&name), "~2 ^ 0.0000001");
        let back = parse(&negative.to_fll(&name));
        assert_eq!(
            back.eval(0.0, &|_| 0.0).to_bits(),
            (-2f64).powf(1e-7).to_bits()
        );
    }

    /// Every operator and function, evaluated by fuzzylite 6 as the
    /// Takagi–Sugeno term of an output (x is the rule's degree, here `d`).
    #[test]
    fn values_match_fuzzylite() {
        let formulas = [
            "a + b",
            "a - b - d",
            "a * b / 3",
            "a % 3",
            "a ^ 2",
            "2 ^ 3 ^ 0.5",
            "~a ^ 2",
            "~a",
            "!eq(a, 1)",
            "!a",
            "a and b",
            "eq(a, 1) or eq(b, 1)",
            "x",
            "x * a + 1e3",
            ".5 * a + 5.",
            "abs(a)",
            "fabs(a)",
            "acos(d)",
            "asin(d)",
            "atan(a)",
            "ceil(a)",
            "cos(a)",
            "cosh(a)",
            "exp(a)",
            "floor(a)",
            "log(d)",
            "log10(d)",
            "round(a)",
            "sin(a)",
            "sinh(a)",
            "sqrt(d)",
            "tan(a)",
            "tanh(a)",
            "log1p(d)",
            "acosh(1 + d)",
            "asinh(a)",
            "atanh(d * 0.9)",
            "gt(a, b)",
            "ge(a, b)",
            "eq(a, b)",
            "neq(a, b)",
            "le(a, b)",
            "lt(a, b)",
            "min(a, b)",
            "max(a, b)",
            "pow(d, a)",
            "atan2(a, b)",
            "fmod(a, b)",
            "max(min(a, b), sin(a) * 2) - 1",
            "a - b * ~d ^ 2 / (1 + d)",
            "sqrt(~d) + 1",
        ];
        // And random trees written with the fewest brackets: fuzzylite
        // groups them as this parser does only if the precedences agree.
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let generated: Vec<String> = (0..150)
            .map(|_| random_tree(&mut seed, 4).to_fll(&name))
            .collect();
        let formulas: Vec<&str> = formulas
            .iter()
            .copied()
            .chain(generated.iter().map(String::as_str))
            .collect();
        let rows: [[f64; 3]; 7] = [
            [2.5, 1.0, 0.5],
            [-2.5, 1.0, 0.25],
            [1.0, 1.0, 1.0],
            [0.3, -7.0, 0.75],
            [-0.5, -0.5, 0.1],
            [1.0000004, 1.0, 0.9],
            [-9.75, 3.5, 0.0625],
        ];
        let mut fll = String::from("Engine: functions\n");
        for n in NAMES {
            let range = if n == "d" { "0 1" } else { "-10 10" };
            fll += &format!(
                "InputVariable: {n}\n  enabled: true\n  range: {range}\n  lock-range: false\n  term: r Ramp 0 1\n"
            );
        }
        for (k, f) in formulas.iter().enumerate() {
            fll += &format!(
                "OutputVariable: y{k}\n  enabled: true\n  range: -1000 1000\n  lock-range: false\n  aggregation: none\n  defuzzifier: WeightedAverage TakagiSugeno\n  default: nan\n  lock-previous: false\n  term: f Function {f}\n"
            );
        }
        fll += "RuleBlock: \n  enabled: true\n  conjunction: none\n  disjunction: none\n  implication: none\n  activation: General\n";
        for k in 0..formulas.len() {
            fll += &format!("  rule: if d is r then y{k} is f\n");
        }
        let mut fld = String::from("a b d\n");
        for r in rows {
            fld += &format!("{:?} {:?} {:?}\n", r[0], r[1], r[2]);
        }
        let out = run_fuzzylite(&fll, &fld);
        let lines: Vec<&str> = out.lines().collect();
        assert_eq!(lines.len(), rows.len() + 1, "fuzzylite wrote:\n{out}");
        for (r, line) in rows.iter().zip(&lines[1..]) {
            let theirs: Vec<f64> = line
                .split_whitespace()
                .map(|v| v.parse().unwrap_or_else(|_| panic!("`{v}` in `{line}`")))
                .collect();
            assert_eq!(theirs.len(), 3 + formulas.len(), "{line}");
            // x is the ramp's degree at d, which is d; the weighted average
            // of one term is w·z / w.
            let w = r[2];
            for (k, f) in formulas.iter().enumerate() {
                let z = at(f, *r, w);
                let ours = (w * z) / w;
                let theirs = theirs[3 + k];
                let same = if ours.is_nan() || theirs.is_nan() {
                    ours.is_nan() && theirs.is_nan()
                } else if ours.is_infinite() || theirs.is_infinite() {
                    ours == theirs
                } else {
                    (ours - theirs).abs() <= 1e-9 * ours.abs().max(1.0)
                };
                assert!(same, "`{f}` at {r:?}: ours {ours}, fuzzylite {theirs}");
            }
        }
    }

    /// A random expression of depth at most `depth`, by a xorshift over
    /// `seed`.
    fn random_tree(seed: &mut u64, depth: u32) -> Expr {
        let mut next = |n: u64| {
            *seed ^= *seed << 13;
            *seed ^= *seed >> 7;
            *seed ^= *seed << 17;
            (*seed % n) as usize
        };
        if depth == 0 || next(4) == 0 {
            return match next(3) {
                0 => Expr::Number(next(9) as f64 / 2.0),
                1 => Expr::X,
                _ => Expr::Variable(VarRef::Input(next(3))),
            };
        }
        match next(10) {
            0 => {
                let op = [UnaryOp::Negate, UnaryOp::Not][next(2)];
                Expr::Unary(op, Box::new(random_tree(seed, depth - 1)))
            }
            1 => {
                let f = [Func2::Min, Func2::Max, Func2::Gt][next(3)];
                let a = random_tree(seed, depth - 1);
                Expr::Call2(f, Box::new(a), Box::new(random_tree(seed, depth - 1)))
            }
            _ => {
                let op = BinaryOp::ALL[next(8)];
                let a = random_tree(seed, depth - 1);
                Expr::Binary(op, Box::new(a), Box::new(random_tree(seed, depth - 1)))
            }
        }
    }

    /// Runs fuzzylite 6 on an engine and a data file; its FLD output.
    fn run_fuzzylite(fll: &str, fld: &str) -> String {
        let dir = std::env::temp_dir().join(format!("fuzzy-dsl-function-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("a temporary directory");
        let (engine, data, out) = (dir.join("f.fll"), dir.join("in.fld"), dir.join("out.fld"));
        std::fs::write(&engine, fll).expect("writing the engine");
        std::fs::write(&data, fld).expect("writing the data");
        let _ = std::fs::remove_file(&out);
        let status = Command::new("fuzzylite")
            .arg("-i")
            .arg(&engine)
            .args(["-of", "fld", "-decimals", "9", "-d"])
            .arg(&data)
            .arg("-o")
            .arg(&out)
            .output()
            .expect("fuzzylite 6 must be installed (the `fuzzylite` binary) for this test");
        let text = std::fs::read_to_string(&out).unwrap_or_default();
        assert!(
            !text.trim().is_empty(),
            "fuzzylite wrote nothing: {}",
            String::from_utf8_lossy(&status.stdout)
        );
        let _ = std::fs::remove_dir_all(&dir);
        text
    }
}

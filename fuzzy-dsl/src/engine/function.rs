//! fuzzylite's `Function` term: an infix expression over the engine's
//! variables, with fuzzylite 6's operators and functions.

use crate::engine::VarRef;

/// A parsed `Function` term.
#[derive(Debug, Clone, PartialEq)]
pub struct Function {
    /// The formula as written.
    pub text: String,
    /// Its expression tree.
    pub root: Expr,
}

/// A node of a [`Function`]'s expression.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// A number.
    Number(f64),
    /// A variable's current value.
    Variable(VarRef),
    /// The term's argument `x` (for a WeightedAverage/Sum, the rule's degree).
    X,
}

/// Why a formula could not be parsed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FunctionError {
    /// Byte offset in the formula.
    pub offset: usize,
    /// What was wrong.
    pub message: String,
}

impl Function {
    /// Parses `text`, resolving names with `lookup`.
    pub fn parse(
        text: &str,
        lookup: &dyn Fn(&str) -> Option<VarRef>,
    ) -> Result<Function, FunctionError> {
        let _ = lookup;
        Err(FunctionError {
            offset: 0,
            message: format!("cannot parse `{text}` yet"),
        })
    }
}

//! pest grammar to AST.

use pest::Parser as _;
use pest::iterators::Pair;

use super::ast::*;
use crate::diag::{Diagnostic, Diagnostics, Span};
use crate::limits;

#[derive(pest_derive::Parser)]
#[grammar = "syntax/grammar.pest"]
struct FzParser;

/// Parses one controller. On a syntax error, returns that one error (the
/// parser cannot recover past it); the check pass then finds the rest.
pub fn parse(source: &str) -> Result<ControllerDef, Diagnostics> {
    if source.len() > limits::MAX_SOURCE_BYTES {
        return Err(Diagnostics(vec![
            Diagnostic::error(
                Span::new(0, 0),
                format!(
                    "the source is {} bytes long; the limit is {} bytes",
                    source.len(),
                    limits::MAX_SOURCE_BYTES
                ),
                "file starts here",
            )
            .with_note("split the controller, or raise fuzzy_dsl::limits::MAX_SOURCE_BYTES"),
        ]));
    }
    if let Some(d) = check_nesting(source) {
        return Err(Diagnostics(vec![d]));
    }
    let mut pairs = FzParser::parse(Rule::file, source)
        .map_err(|e| Diagnostics(vec![syntax_error(e, source.len())]))?;
    let file = pairs.next().expect("grammar: file");
    if let Some(d) = check_sizes(file.clone()) {
        return Err(Diagnostics(vec![d]));
    }
    let controller = file.into_inner().next().expect("grammar: controller");
    Ok(controller_def(controller))
}

/// Rejects brackets nested deeper than the limit before pest recurses into
/// them, and block comments that are never closed.
fn check_nesting(source: &str) -> Option<Diagnostic> {
    let bytes = source.as_bytes();
    let mut depth = 0usize;
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if bytes.get(i + 1) == Some(&b'*') => {
                let start = i;
                i += 2;
                while i < bytes.len() && !(bytes[i] == b'*' && bytes.get(i + 1) == Some(&b'/')) {
                    i += 1;
                }
                if i >= bytes.len() {
                    return Some(
                        Diagnostic::error(
                            Span::new(start, start + 2),
                            "this block comment is never closed",
                            "opened here",
                        )
                        .with_note("close it with `*/`"),
                    );
                }
                i += 1;
            }
            b'"' => {
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    i += 1;
                }
            }
            b'(' | b'{' | b'[' => {
                depth += 1;
                if depth > limits::MAX_NESTING {
                    return Some(
                        Diagnostic::error(
                            Span::new(i, i + 1),
                            format!("brackets nested more than {} deep", limits::MAX_NESTING),
                            "this one is too deep",
                        )
                        .with_note("simplify the expression, or name parts of it with `const`"),
                    );
                }
            }
            b')' | b'}' | b']' => depth = depth.saturating_sub(1),
            _ => {}
        }
        i += 1;
    }
    None
}

/// Rejects an expression with more operators than the limit before its
/// tree is built (every later pass over an expression recurses into it, and
/// a chain of 20,000 `+` or `-` would exhaust the stack), and a name longer
/// than the limit. One pass over the parse tree, which pest keeps flat.
fn check_sizes(file: Pair<'_, Rule>) -> Option<Diagnostic> {
    let mut top_end = 0usize;
    let mut ops = 0usize;
    for p in file.into_inner().flatten() {
        let s = p.as_span();
        match p.as_rule() {
            // A new outermost expression: nested ones start inside it.
            Rule::expr if s.start() >= top_end => {
                top_end = s.end();
                ops = 0;
            }
            Rule::ident if p.as_str().len() > limits::MAX_NAME_BYTES => {
                let start = s.start();
                return Some(
                    Diagnostic::error(
                        Span::new(start, start + p.as_str().len()),
                        format!(
                            "a name of {} bytes; the limit is {}",
                            p.as_str().len(),
                            limits::MAX_NAME_BYTES
                        ),
                        "this name",
                    )
                    .with_note("shorten it, or raise fuzzy_dsl::limits::MAX_NAME_BYTES"),
                );
            }
            Rule::add_op | Rule::mul_op | Rule::neg => {
                ops += 1;
                if ops > limits::MAX_EXPR_OPS {
                    return Some(
                        Diagnostic::error(
                            span_of(&p),
                            format!(
                                "expression nested too deeply: more than {} operators",
                                limits::MAX_EXPR_OPS
                            ),
                            format!("operator {ops} of this expression"),
                        )
                        .with_note(
                            "split the expression: name parts of it with `const`, or raise \
                             fuzzy_dsl::limits::MAX_EXPR_OPS",
                        ),
                    );
                }
            }
            _ => {}
        }
    }
    None
}

fn rule_name(rule: &Rule) -> String {
    match rule {
        Rule::EOI => "end of input",
        Rule::ident => "a name",
        Rule::number => "a number",
        Rule::expr | Rule::product | Rule::unary => "a number or constant",
        Rule::add_op => "an operator",
        Rule::mul_op => "an operator",
        Rule::neg => "`-`",
        Rule::kw_controller => "`controller`",
        Rule::kw_const => "`const`",
        Rule::kw_input => "`input`",
        Rule::kw_output => "`output`",
        Rule::kw_in => "`in`",
        Rule::kw_default => "`default`",
        Rule::kw_tolerance => "`tolerance`",
        Rule::kw_rules => "`rules`",
        Rule::kw_by => "`by`",
        Rule::kw_if => "`if`",
        Rule::kw_is => "`is`",
        Rule::kw_and => "`and`",
        Rule::kw_then => "`then`",
        Rule::kw_or => "`or`",
        Rule::kw_with => "`with`",
        Rule::kw_block => "`block`",
        Rule::kw_function => "`function`",
        Rule::kw_as => "`as`",
        // Left out of "expected ..." lists: after a constant's value, the
        // usual mistake is a missing `;`, and `tune` would only crowd it.
        Rule::kw_tune | Rule::tune_range => "",
        Rule::codes => "codes `as lo ..= hi`",
        Rule::kw_from | Rule::signal => "a signal `from e`",
        Rule::call => "a call `name(...)`",
        Rule::height => "a height `* h`",
        Rule::formula_call => "a formula `function(...)`",
        Rule::formula => "a formula",
        Rule::string => "a string",
        Rule::disjunction | Rule::conjunction => "a condition",
        Rule::weight => "a weight `with w`",
        Rule::formula_body => "a formula",
        Rule::cond_atom => "a condition",
        Rule::word => "a term or hedge",
        Rule::const_item
        | Rule::input_item
        | Rule::output_item
        | Rule::default_item
        | Rule::tolerance_item
        | Rule::rules_item
        | Rule::if_rule
        | Rule::block_item
        | Rule::setting => {
            "an item (`const`, `input`, `output`, `default`, `rules`, `if`, `and = ...`)"
        }
        Rule::range => "a range `lo ..= hi`",
        Rule::unit | Rule::unit_atom => "a unit",
        Rule::unit_op => "`/` or `*`",
        Rule::term_def => "a term `NAME = shape(...)`",
        Rule::args => "arguments",
        Rule::default_tuple | Rule::default_one => "outputs and values",
        Rule::outputs_head => "an output or `(outputs, ...)`",
        Rule::table_header => "column labels",
        Rule::table_row => "a row `TERM: cells`",
        Rule::cell => "a cell",
        Rule::table_tune => "`tune`",
        Rule::condition => "a condition `input is TERM`",
        Rule::conclusion => "a conclusion `output is TERM`",
        Rule::file | Rule::controller => "a controller",
        Rule::range_op => "`..=`",
        Rule::semi => "`;`",
        Rule::atom => "a number, constant or `(`",
        Rule::item => "an item",
        Rule::WHITESPACE | Rule::COMMENT | Rule::ident_char => "",
    }
    .to_string()
}

fn syntax_error(e: pest::error::Error<Rule>, len: usize) -> Diagnostic {
    use pest::error::{ErrorVariant, InputLocation};
    let span = match e.location {
        // At the end of the input there is no character to point at.
        InputLocation::Pos(p) => Span::new(p.min(len), (p + 1).min(len)),
        InputLocation::Span((a, b)) => Span::new(a, b),
    };
    let expected = match &e.variant {
        ErrorVariant::ParsingError { positives, .. } => {
            let mut names: Vec<String> = positives
                .iter()
                .map(rule_name)
                .filter(|n| !n.is_empty())
                .collect();
            names.sort();
            names.dedup();
            match names.len() {
                0 => "something else".to_string(),
                1 => names.remove(0),
                _ => {
                    let last = names.pop().unwrap_or_default();
                    format!("{} or {}", names.join(", "), last)
                }
            }
        }
        ErrorVariant::CustomError { message } => message.clone(),
    };
    Diagnostic::error(
        span,
        format!("syntax error: expected {expected}"),
        format!("expected {expected}"),
    )
}

/// The pair's span, without the whitespace pest lets trail after it.
fn span_of(p: &Pair<'_, Rule>) -> Span {
    let s = p.as_span();
    Span::new(s.start(), s.start() + p.as_str().trim_end().len())
}

fn ident(p: Pair<'_, Rule>) -> Ident {
    debug_assert_eq!(p.as_rule(), Rule::ident);
    Ident {
        name: p.as_str().to_string(),
        span: span_of(&p),
    }
}

fn controller_def(p: Pair<'_, Rule>) -> ControllerDef {
    let span = span_of(&p);
    let mut inner = p
        .into_inner()
        .filter(|p| p.as_rule() != Rule::kw_controller);
    let name = ident(inner.next().expect("grammar: controller name"));
    let items = inner.map(item).collect();
    ControllerDef { name, items, span }
}

/// The inner pairs of `p`, without keywords.
fn parts(p: Pair<'_, Rule>) -> impl Iterator<Item = Pair<'_, Rule>> {
    p.into_inner().filter(|p| !is_keyword(p.as_rule()))
}

fn is_keyword(r: Rule) -> bool {
    matches!(
        r,
        Rule::kw_controller
            | Rule::kw_const
            | Rule::kw_input
            | Rule::kw_output
            | Rule::kw_in
            | Rule::kw_default
            | Rule::kw_tolerance
            | Rule::kw_rules
            | Rule::kw_by
            | Rule::kw_if
            | Rule::kw_is
            | Rule::kw_and
            | Rule::kw_then
            | Rule::kw_or
            | Rule::kw_with
            | Rule::kw_block
            | Rule::kw_function
            | Rule::kw_as
            | Rule::kw_tune
            | Rule::kw_from
    )
}

fn item(p: Pair<'_, Rule>) -> Item {
    let span = span_of(&p);
    match p.as_rule() {
        Rule::const_item => {
            let mut it = parts(p).filter(|q| q.as_rule() != Rule::semi);
            let name = ident(it.next().expect("const name"));
            let value = expr(it.next().expect("const value"));
            let tune = it.next().map(|t| {
                let r = parts(t)
                    .find(|q| q.as_rule() == Rule::range)
                    .expect("tuning range");
                range(r)
            });
            Item::Const {
                name,
                value,
                tune,
                span,
            }
        }
        Rule::input_item => {
            let mut it = parts(p).peekable();
            let name = ident(it.next().expect("input name"));
            let carrier = it.next_if(|p| p.as_rule() == Rule::ident).map(ident);
            let unit = it.next_if(|p| p.as_rule() == Rule::unit).map(unit);
            let range = range(it.next().expect("input range"));
            let codes = it.next_if(|p| p.as_rule() == Rule::codes).map(codes);
            let signal = it
                .next_if(|p| p.as_rule() == Rule::signal)
                .map(|p| ident(parts(p).next().expect("grammar: signal name")));
            let terms = it.map(term_def).collect();
            Item::Input(InputDef {
                name,
                carrier,
                unit,
                range,
                codes,
                signal,
                terms,
                span,
            })
        }
        Rule::output_item => {
            let mut it = parts(p).peekable();
            let name = ident(it.next().expect("output name"));
            let carrier = it.next_if(|p| p.as_rule() == Rule::ident).map(ident);
            let unit = it.next_if(|p| p.as_rule() == Rule::unit).map(unit);
            let range = it.next_if(|p| p.as_rule() == Rule::range).map(range);
            let codes = it.next_if(|p| p.as_rule() == Rule::codes).map(codes);
            let terms = it.map(term_def).collect();
            Item::Output(OutputDef {
                name,
                carrier,
                unit,
                range,
                codes,
                terms,
                span,
            })
        }
        Rule::default_item => {
            let body = parts(p).next().expect("default body");
            let (mut names, mut values) = (Vec::new(), Vec::new());
            for q in body.into_inner() {
                match q.as_rule() {
                    Rule::ident => names.push(ident(q)),
                    _ => values.push(expr(q)),
                }
            }
            Item::Default {
                names,
                values,
                span,
            }
        }
        Rule::tolerance_item => {
            let mut it = parts(p).peekable();
            let output = it.next_if(|p| p.as_rule() == Rule::ident).map(ident);
            let value = expr(it.next().expect("tolerance value"));
            Item::Tolerance {
                output,
                value,
                span,
            }
        }
        Rule::setting => {
            let mut it = p.into_inner().peekable();
            let key = ident(it.next().expect("setting key"));
            let target = it.next_if(|p| p.as_rule() == Rule::ident).map(ident);
            let v = it.next().expect("setting value");
            let value = match v.as_rule() {
                Rule::string => {
                    let s = v.as_str();
                    Value::Text {
                        text: s[1..s.len() - 1].to_string(),
                        span: span_of(&v),
                    }
                }
                Rule::call => Value::Call(call(v)),
                _ => Value::Expr(expr(v)),
            };
            Item::Setting {
                key,
                target,
                value,
                span,
            }
        }
        Rule::block_item => {
            let mut it = parts(p).peekable();
            let name = it.next_if(|p| p.as_rule() == Rule::ident).map(ident);
            let items = it.map(item).collect();
            Item::Block(BlockDef { name, items, span })
        }
        Rule::rules_item => Item::Table(table(p)),
        Rule::if_rule => {
            let mut condition = None;
            let mut conclusions = Vec::new();
            let mut weight = None;
            for q in parts(p) {
                match q.as_rule() {
                    Rule::disjunction => condition = Some(cond(q)),
                    Rule::conclusion => conclusions.push(clause(q)),
                    Rule::weight => {
                        weight = Some(expr(parts(q).next().expect("weight value")));
                    }
                    r => unreachable!("grammar: unexpected in rule {r:?}"),
                }
            }
            let condition = condition.expect("grammar: condition");
            let conditions = condition.clauses().into_iter().cloned().collect();
            Item::Rule(IfRule {
                condition,
                conditions,
                conclusions,
                weight,
                span,
            })
        }
        r => unreachable!("grammar: unexpected item {r:?}"),
    }
}

fn table(p: Pair<'_, Rule>) -> Table {
    let span = span_of(&p);
    let mut it = parts(p);
    let head = it.next().expect("table head");
    let outputs_span = span_of(&head);
    let outputs = head.into_inner().map(ident).collect();
    let mut by = Vec::new();
    let mut header = Vec::new();
    let mut header_span = Span::default();
    let mut rows = Vec::new();
    let mut tune = None;
    for q in it {
        match q.as_rule() {
            Rule::ident => by.push(ident(q)),
            Rule::table_tune => tune = Some(span_of(&q)),
            Rule::table_header => {
                header_span = span_of(&q);
                header = q.into_inner().map(ident).collect();
            }
            Rule::table_row => {
                let span = span_of(&q);
                let mut i = q.into_inner();
                let label = ident(i.next().expect("row label"));
                let cells = i
                    .map(|c| Cell {
                        span: span_of(&c),
                        parts: c.into_inner().map(ident).collect(),
                    })
                    .collect();
                rows.push(TableRow { label, cells, span });
            }
            r => unreachable!("grammar: unexpected in table {r:?}"),
        }
    }
    Table {
        outputs,
        outputs_span,
        by,
        header,
        header_span,
        rows,
        tune,
        span,
    }
}

fn unit(p: Pair<'_, Rule>) -> Unit {
    let span = span_of(&p);
    let text = p.as_str().chars().filter(|c| !c.is_whitespace()).collect();
    Unit { text, span }
}

fn range(p: Pair<'_, Rule>) -> Range {
    let span = span_of(&p);
    let mut it = p.into_inner().filter(|q| q.as_rule() != Rule::range_op);
    let lo = expr(it.next().expect("range lo"));
    let hi = expr(it.next().expect("range hi"));
    Range { lo, hi, span }
}

/// `as lo ..= hi`: the range of codes.
fn codes(p: Pair<'_, Rule>) -> Range {
    range(parts(p).next().expect("grammar: codes range"))
}

fn term_def(p: Pair<'_, Rule>) -> TermDef {
    let span = span_of(&p);
    let mut it = p.into_inner();
    let name = ident(it.next().expect("term name"));
    let b = it.next().expect("term body");
    let mut height = it.next().map(height_of);
    let body = match b.as_rule() {
        Rule::call => TermBody::Call(call(b)),
        Rule::formula_call => {
            let mut i = parts(b);
            let f = i.next().expect("formula");
            height = i.next().map(height_of);
            let text = f.as_str().trim();
            let lead = f.as_str().len() - f.as_str().trim_start().len();
            let start = f.as_span().start() + lead;
            TermBody::Formula {
                text: text.to_string(),
                span: Span::new(start, start + text.len()),
            }
        }
        _ => TermBody::Value(expr(b)),
    };
    TermDef {
        name,
        body,
        height,
        span,
    }
}

fn height_of(p: Pair<'_, Rule>) -> Expr {
    expr(p.into_inner().next().expect("height value"))
}

fn call(p: Pair<'_, Rule>) -> Call {
    let span = span_of(&p);
    let mut it = p.into_inner();
    let name = ident(it.next().expect("call name"));
    let args = it
        .next()
        .map(|a| a.into_inner().map(expr).collect())
        .unwrap_or_default();
    Call { name, args, span }
}

fn clause(p: Pair<'_, Rule>) -> Clause {
    let span = span_of(&p);
    let mut i = parts(p);
    let var = ident(i.next().expect("clause var"));
    let mut words: Vec<Ident> = i.map(ident).collect();
    let term = words.pop().expect("grammar: a clause has a word");
    Clause {
        var,
        hedges: words,
        term,
        span,
    }
}

/// A `disjunction` or `conjunction`; one operand stands for itself.
fn cond(p: Pair<'_, Rule>) -> Condition {
    let is_or = p.as_rule() == Rule::disjunction;
    let mut all: Vec<Condition> = parts(p)
        .map(|q| match q.as_rule() {
            Rule::condition => Condition::Is(clause(q)),
            _ => cond(q),
        })
        .collect();
    if all.len() == 1 {
        return all.remove(0);
    }
    if is_or {
        Condition::Or(all)
    } else {
        Condition::And(all)
    }
}

fn expr(p: Pair<'_, Rule>) -> Expr {
    match p.as_rule() {
        Rule::expr | Rule::product => {
            let mut it = p.into_inner();
            let mut lhs = expr(it.next().expect("operand"));
            while let Some(op) = it.next() {
                let rhs = expr(it.next().expect("operand"));
                let op = match op.as_str() {
                    "+" => BinOp::Add,
                    "-" => BinOp::Sub,
                    "*" => BinOp::Mul,
                    _ => BinOp::Div,
                };
                let span = lhs.span().to(rhs.span());
                lhs = Expr::Binary {
                    op,
                    lhs: Box::new(lhs),
                    rhs: Box::new(rhs),
                    span,
                };
            }
            lhs
        }
        Rule::unary => {
            let span = span_of(&p);
            let mut negs = Vec::new();
            let mut atom = None;
            for q in p.into_inner() {
                if q.as_rule() == Rule::neg {
                    negs.push(span_of(&q).start);
                } else {
                    atom = Some(expr(q));
                }
            }
            let mut e = atom.expect("grammar: unary operand");
            for start in negs.into_iter().rev() {
                e = Expr::Neg {
                    operand: Box::new(e),
                    span: Span::new(start, span.end),
                };
            }
            e
        }
        Rule::number => Expr::Number {
            text: p.as_str().to_string(),
            span: span_of(&p),
        },
        Rule::ident => Expr::Name(ident(p)),
        r => unreachable!("grammar: unexpected in expression {r:?}"),
    }
}

//! Rule tables and `if` rules: names resolved, shapes checked, conflicts found.

use std::collections::HashMap;

use super::{Cx, unknown, unknown_of};
use crate::diag::{Diagnostic, Span};
use crate::ir;
use crate::limits;
use crate::syntax::ast::{self, Item};

struct Names<'a> {
    inputs: &'a [Option<ir::Input>],
    outputs: &'a [Option<ir::Output>],
}

impl Names<'_> {
    fn input(&self, cx: &mut Cx, id: &ast::Ident) -> Option<usize> {
        let k = self
            .inputs
            .iter()
            .position(|i| i.as_ref().is_some_and(|i| i.name == id.name));
        if k.is_none() {
            let mut d = unknown(
                id,
                "input",
                self.inputs.iter().flatten().map(|i| i.name.as_str()),
            );
            if self.outputs.iter().flatten().any(|o| o.name == id.name) {
                d = Diagnostic::error(
                    id.span,
                    format!("`{}` is an output, not an input", id.name),
                    "an output",
                )
                .with_note("conditions (`x is T`, table rows and columns) name inputs");
            }
            cx.error(d);
        }
        k
    }

    fn output(&self, cx: &mut Cx, id: &ast::Ident) -> Option<usize> {
        let k = self
            .outputs
            .iter()
            .position(|o| o.as_ref().is_some_and(|o| o.name == id.name));
        if k.is_none() {
            let mut d = unknown(
                id,
                "output",
                self.outputs.iter().flatten().map(|o| o.name.as_str()),
            );
            if self.inputs.iter().flatten().any(|i| i.name == id.name) {
                d = Diagnostic::error(
                    id.span,
                    format!("`{}` is an input, not an output", id.name),
                    "an input",
                )
                .with_note("conclusions and the outputs of a table name outputs");
            }
            cx.error(d);
        }
        k
    }

    fn input_term(&self, cx: &mut Cx, input: usize, id: &ast::Ident) -> Option<usize> {
        let i = self.inputs[input].as_ref()?;
        let k = i.terms.iter().position(|t| t.name == id.name);
        if k.is_none() {
            cx.error(unknown_of(
                id,
                "term",
                Some(&format!("input `{}`", i.name)),
                i.terms.iter().map(|t| t.name.as_str()),
            ));
        }
        k
    }

    fn output_term(&self, cx: &mut Cx, output: usize, id: &ast::Ident) -> Option<usize> {
        let o = self.outputs[output].as_ref()?;
        let k = o.terms.iter().position(|t| t.name == id.name);
        if k.is_none() {
            cx.error(unknown_of(
                id,
                "term",
                Some(&format!("output `{}`", o.name)),
                o.terms.iter().map(|t| t.name.as_str()),
            ));
        }
        k
    }
}

/// Expands tables cell by cell and resolves `if` rules, then looks for
/// conflicts and for variables no rule uses.
pub(crate) fn collect(
    cx: &mut Cx,
    def: &ast::ControllerDef,
    inputs: &[Option<ir::Input>],
    outputs: &[Option<ir::Output>],
) -> Vec<ir::Rule> {
    let names = Names { inputs, outputs };
    if !within_rule_limit(cx, def) {
        return Vec::new();
    }
    let errors_before = cx.diags.iter().filter(|d| d.is_error()).count();
    let mut rules = Vec::new();
    let mut any_rule_item = false;
    for item in &def.items {
        match item {
            Item::Table(t) => {
                any_rule_item = true;
                table(cx, &names, t, &mut rules);
            }
            Item::Rule(r) => {
                any_rule_item = true;
                if let Some(rule) = if_rule(cx, &names, r) {
                    rules.push(rule);
                }
            }
            _ => {}
        }
    }
    if !any_rule_item {
        cx.error(
            Diagnostic::error(
                def.name.span,
                "the controller has no rules",
                "this controller",
            )
            .with_note(
                "add a table `rules (out) by a, b { ... }` or rules `if a is X then out is Y;`",
            ),
        );
    }
    conflicts(cx, &rules);
    // With a broken rule, "unused" would only repeat that error.
    if cx.diags.iter().filter(|d| d.is_error()).count() == errors_before {
        unused(cx, def, &names, &rules);
    }
    rules
}

/// Counts the rules as written (each non-empty table cell one) before any is
/// resolved; more than [`limits::MAX_RULES`] stops the check.
fn within_rule_limit(cx: &mut Cx, def: &ast::ControllerDef) -> bool {
    let written = def
        .items
        .iter()
        .flat_map(|i| -> Box<dyn Iterator<Item = Span> + '_> {
            match i {
                Item::Table(t) => Box::new(
                    t.rows
                        .iter()
                        .flat_map(|r| &r.cells)
                        .filter(|c| !(c.parts.len() == 1 && c.parts[0].name == "_"))
                        .map(|c| c.span),
                ),
                Item::Rule(r) => Box::new(std::iter::once(r.span)),
                _ => Box::new(std::iter::empty()),
            }
        });
    let mut count = 0usize;
    let mut first_over = None;
    for span in written {
        count += 1;
        if count == limits::MAX_RULES + 1 {
            first_over = Some(span);
        }
    }
    let Some(span) = first_over else {
        return true;
    };
    cx.over_limit(Diagnostic::error(
        span,
        format!("{count} rules; the limit is {}", limits::MAX_RULES),
        "the first rule over the limit",
    ));
    false
}

fn table(cx: &mut Cx, names: &Names<'_>, t: &ast::Table, rules: &mut Vec<ir::Rule>) {
    let mut outs = Vec::new();
    let mut seen = HashMap::new();
    let mut heads_ok = true;
    for o in &t.outputs {
        heads_ok &= cx.unique(&mut seen, "table output", o);
        match names.output(cx, o) {
            Some(k) => outs.push(k),
            None => heads_ok = false,
        }
    }
    let mut by = Vec::new();
    for id in &t.by {
        match names.input(cx, id) {
            Some(k) if by.contains(&k) => {
                cx.error(Diagnostic::error(
                    id.span,
                    format!("the table is by `{}` twice", id.name),
                    "used twice",
                ));
                return;
            }
            Some(k) => by.push(k),
            None => return,
        }
    }
    let (row_input, col_input) = (by[0], by.get(1).copied());
    let cells = t.rows.len() * t.header.len().max(1);
    if cells > limits::MAX_TABLE_CELLS {
        cx.error(Diagnostic::error(
            t.span,
            format!(
                "the table has {cells} cells; the limit is {}",
                limits::MAX_TABLE_CELLS
            ),
            "this table",
        ));
        return;
    }
    // Columns.
    let mut columns: Vec<Option<usize>> = Vec::new();
    match col_input {
        Some(col) => {
            if t.header.is_empty() {
                cx.error(
                    Diagnostic::error(
                        t.span,
                        format!(
                            "the table is by two inputs but has no header naming the terms of `{}`",
                            t.by[1].name
                        ),
                        "this table",
                    )
                    .with_note(
                        "the first line of a two-input table lists the column terms, e.g. `N Z P`",
                    ),
                );
                return;
            }
            let mut seen = HashMap::new();
            for h in &t.header {
                // A repeated column is reported once; its cells are skipped.
                let first = cx.unique(&mut seen, "column", h);
                let term = names.input_term(cx, col, h);
                columns.push(if first { term } else { None });
            }
            missing(cx, names, col, &t.header, t.header_span, "columns");
        }
        None => {
            if !t.header.is_empty() {
                cx.error(
                    Diagnostic::error(
                        t.header_span,
                        "a table by one input has no header",
                        "unexpected header",
                    )
                    .with_note("write one row per term: `N: L  Z: M  P: H`"),
                );
                return;
            }
            columns.push(None);
        }
    }
    let mut seen = HashMap::new();
    let row_labels: Vec<ast::Ident> = t.rows.iter().map(|r| r.label.clone()).collect();
    for row in &t.rows {
        if !cx.unique(&mut seen, "row", &row.label) {
            continue; // reported once; its cells would only repeat it
        }
        let row_term = names.input_term(cx, row_input, &row.label);
        if row.cells.len() != columns.len() {
            let want = columns.len();
            let cells_span = row.cells.iter().fold(row.label.span, |s, c| s.to(c.span));
            cx.error(
                Diagnostic::error(
                    cells_span,
                    format!(
                        "row `{}` has {} cells; the table has {want} columns",
                        row.label.name,
                        row.cells.len()
                    ),
                    format!("expected {want} cells"),
                )
                .with_note("every row has one cell per column; write `_` for a cell with no rule"),
            );
            continue;
        }
        for (cell, col_term) in row.cells.iter().zip(&columns) {
            let Some(consequent) = cell_terms(cx, names, &outs, t, cell, heads_ok) else {
                continue;
            };
            let (Some(rt), true) = (row_term, col_input.is_none() || col_term.is_some()) else {
                continue;
            };
            if consequent.is_empty() {
                continue; // `_`
            }
            let mut antecedent = vec![(row_input, rt)];
            if let (Some(ci), Some(ct)) = (col_input, col_term) {
                antecedent.push((ci, *ct));
            }
            rules.push(ir::Rule {
                antecedent,
                consequent,
                span: cell.span,
            });
        }
    }
    missing(cx, names, row_input, &row_labels, t.span, "rows");
}

/// A table must list every term of its inputs, as rows or columns.
fn missing(
    cx: &mut Cx,
    names: &Names<'_>,
    input: usize,
    listed: &[ast::Ident],
    span: Span,
    what: &str,
) {
    let Some(i) = names.inputs[input].as_ref() else {
        return;
    };
    let absent: Vec<String> = i
        .terms
        .iter()
        .filter(|t| !listed.iter().any(|l| l.name == t.name))
        .map(|t| format!("`{}`", t.name))
        .collect();
    if !absent.is_empty() {
        cx.error(
            Diagnostic::error(
                span,
                format!(
                    "the table's {what} miss terms of `{}`: {}",
                    i.name,
                    absent.join(", ")
                ),
                format!("{what} must list every term of `{}`", i.name),
            )
            .with_note("write `_` in the cells of a row or column that has no rule"),
        );
    }
}

/// Resolves one cell to `(output, singleton)` pairs; empty for `_`.
fn cell_terms(
    cx: &mut Cx,
    names: &Names<'_>,
    outs: &[usize],
    t: &ast::Table,
    cell: &ast::Cell,
    heads_ok: bool,
) -> Option<Vec<(usize, usize)>> {
    if cell.parts.len() == 1 && cell.parts[0].name == "_" {
        return Some(Vec::new());
    }
    if !heads_ok {
        return None;
    }
    let k = outs.len();
    let head = t
        .outputs
        .iter()
        .map(|o| format!("`{}`", o.name))
        .collect::<Vec<_>>()
        .join(", ");
    if cell.parts.len() > 1 {
        if cell.parts.len() != k {
            cx.error(Diagnostic::error(
                cell.span,
                format!(
                    "cell names {} terms; the table assigns {k} outputs ({head})",
                    cell.parts.len()
                ),
                format!("expected {k} terms"),
            ));
            return None;
        }
        let mut out = Vec::new();
        for (part, &o) in cell.parts.iter().zip(outs) {
            out.push((o, names.output_term(cx, o, part)?));
        }
        return Some(out);
    }
    let id = &cell.parts[0];
    if k == 1 {
        return Some(vec![(outs[0], names.output_term(cx, outs[0], id)?)]);
    }
    let terms: Vec<Vec<&str>> = outs
        .iter()
        .map(|&o| {
            names.outputs[o].as_ref().map_or(Vec::new(), |o| {
                o.terms.iter().map(|s| s.name.as_str()).collect()
            })
        })
        .collect();
    let mut parses = split(&id.name, &terms);
    match parses.len() {
        1 => Some(
            parses
                .remove(0)
                .into_iter()
                .zip(outs)
                .map(|(t, &o)| (o, t))
                .collect(),
        ),
        0 => {
            cx.error(split_error(names, outs, id, &terms, &head));
            None
        }
        _ => {
            let others = parses.len() > READINGS;
            let readings: Vec<String> = parses
                .iter()
                .take(READINGS)
                .map(|p| {
                    p.iter()
                        .zip(&terms)
                        .map(|(&t, ts)| ts[t])
                        .collect::<Vec<_>>()
                        .join("/")
                })
                .collect();
            cx.error(
                Diagnostic::error(
                    id.span,
                    format!(
                        "cell `{}` can be read as {}{}",
                        id.name,
                        readings.join(" or "),
                        if others { ", and in more ways" } else { "" }
                    ),
                    "ambiguous",
                )
                .with_note("separate the terms with `/`, e.g. `High/Low`"),
            );
            None
        }
    }
}

/// The ways to cut `s` into one term of each output, in order: all of them
/// when there are at most [`READINGS`], else one more (enough to call the
/// cell ambiguous and say there are others). Counting the ways to finish from each position first keeps
/// this linear in the cell's length even when terms are prefixes of others.
pub(crate) fn split(s: &str, terms: &[Vec<&str>]) -> Vec<Vec<usize>> {
    let n = s.len();
    let k = terms.len();
    // ways[j][p]: whether there is a way to cut s[p..] into terms of outputs j...
    let mut ways = vec![vec![false; n + 1]; k + 1];
    ways[k][n] = true;
    for j in (0..k).rev() {
        for p in 0..=n {
            ways[j][p] = terms[j]
                .iter()
                .any(|t| s[p..].starts_with(t) && ways[j + 1][p + t.len()]);
        }
    }
    let mut out = Vec::new();
    let mut acc = Vec::new();
    walk(s, 0, terms, &ways, &mut acc, &mut out);
    out
}

/// Readings of an ambiguous cell listed in its error.
const READINGS: usize = 4;

/// Follows only the cuts that finish, until one more than [`READINGS`] are
/// found: each step leads to a reading, so this takes at most that many
/// times the cell's length in steps.
fn walk(
    s: &str,
    p: usize,
    terms: &[Vec<&str>],
    ways: &[Vec<bool>],
    acc: &mut Vec<usize>,
    out: &mut Vec<Vec<usize>>,
) {
    let j = acc.len();
    if j == terms.len() {
        out.push(acc.clone());
        return;
    }
    for (t, term) in terms[j].iter().enumerate() {
        if out.len() > READINGS {
            return;
        }
        if s[p..].starts_with(term) && ways[j + 1][p + term.len()] {
            acc.push(t);
            walk(s, p + term.len(), terms, ways, acc, out);
            acc.pop();
        }
    }
}

fn split_error(
    names: &Names<'_>,
    outs: &[usize],
    id: &ast::Ident,
    terms: &[Vec<&str>],
    head: &str,
) -> Diagnostic {
    let single = terms
        .iter()
        .all(|ts| ts.iter().all(|t| t.chars().count() == 1));
    let n = id.name.chars().count();
    let list = outs
        .iter()
        .zip(terms)
        .map(|(&o, ts)| {
            let name = names.outputs[o].as_ref().map_or("?", |o| o.name.as_str());
            format!("`{name}`: {}", ts.join(", "))
        })
        .collect::<Vec<_>>()
        .join("; ");
    if single && n != outs.len() {
        return Diagnostic::error(
            id.span,
            format!(
                "cell `{}` names {n} terms; the table assigns {} outputs ({head})",
                id.name,
                outs.len()
            ),
            format!("expected {} letters, one per output", outs.len()),
        )
        .with_note(format!("terms: {list}"));
    }
    if single {
        for (j, (ch, ts)) in id.name.char_indices().zip(terms).enumerate() {
            let (at, c) = ch;
            if !ts.iter().any(|t| t.starts_with(c)) {
                let o = names.outputs[outs[j]]
                    .as_ref()
                    .map_or("?", |o| o.name.as_str());
                let span = Span::new(id.span.start + at, id.span.start + at + c.len_utf8());
                return Diagnostic::error(
                    span,
                    format!("`{c}` in cell `{}` is not a term of output `{o}`", id.name),
                    format!("not a term of `{o}`"),
                )
                .with_note(format!("terms of `{o}`: {}", ts.join(", ")));
            }
        }
    }
    Diagnostic::error(
        id.span,
        format!(
            "cell `{}` does not name one term of each output ({head})",
            id.name
        ),
        "cannot be split into terms",
    )
    .with_note(format!("terms: {list}"))
    .with_note("write the terms run together (`HL`) or separated by `/` (`High/Low`)")
}

fn if_rule(cx: &mut Cx, names: &Names<'_>, r: &ast::IfRule) -> Option<ir::Rule> {
    // One condition per input and one conclusion per output at most: a
    // longer rule repeats one, and is refused before it is resolved.
    for (clauses, what, max) in [
        (&r.conditions, "conditions", limits::MAX_INPUTS),
        (&r.conclusions, "conclusions", limits::MAX_OUTPUTS),
    ] {
        if clauses.len() > max {
            let (one, each) = if what == "conditions" {
                ("input", "tests each input")
            } else {
                ("output", "assigns each output")
            };
            cx.error(
                Diagnostic::error(
                    clauses[max].span,
                    format!("this rule has {} {what}; the limit is {max}", clauses.len()),
                    format!("{what} beyond the {max}th"),
                )
                .with_note(format!(
                    "a rule {each} at most once, and a controller has at most {max} {one}s"
                )),
            );
            return None;
        }
    }
    let mut antecedent: Vec<(usize, usize)> = Vec::new();
    let mut ok = true;
    let mut first_use: HashMap<usize, Span> = HashMap::new();
    for c in &r.conditions {
        let Some(i) = names.input(cx, &c.var) else {
            ok = false;
            continue;
        };
        if let Some(first) = first_use.insert(i, c.span) {
            cx.error(
                Diagnostic::error(
                    c.span,
                    format!("input `{}` appears twice in one rule", c.var.name),
                    "again here",
                )
                .with_label(first, "first here"),
            );
            ok = false;
        }
        match names.input_term(cx, i, &c.term) {
            Some(t) => antecedent.push((i, t)),
            None => ok = false,
        }
    }
    let mut consequent = Vec::new();
    let mut first_use: HashMap<usize, Span> = HashMap::new();
    for c in &r.conclusions {
        let Some(o) = names.output(cx, &c.var) else {
            ok = false;
            continue;
        };
        if let Some(first) = first_use.insert(o, c.span) {
            cx.error(
                Diagnostic::error(
                    c.span,
                    format!("output `{}` is assigned twice in one rule", c.var.name),
                    "again here",
                )
                .with_label(first, "first here"),
            );
            ok = false;
        }
        match names.output_term(cx, o, &c.term) {
            Some(t) => consequent.push((o, t)),
            None => ok = false,
        }
    }
    ok.then_some(ir::Rule {
        antecedent,
        consequent,
        span: r.span,
    })
}

/// Further places of a grouped diagnostic shown as labels; the rest are
/// counted in a note.
const MORE_LABELS: usize = 3;

/// Two rules with the same antecedent must agree on every output they share;
/// a rule whose every conclusion an earlier rule with the same antecedent
/// already draws is a repeat. One diagnostic per antecedent with a conflict,
/// one per rule that is repeated; hashed, so linear in the rules (each rule
/// adds the subsets of its consequent, at most 2^MAX_OUTPUTS).
fn conflicts(cx: &mut Cx, rules: &[ir::Rule]) {
    #[derive(Default)]
    struct Group {
        /// Per output, each term assigned and the first rule assigning it.
        assigned: HashMap<usize, Vec<(usize, usize)>>,
        /// Each subset of a consequent drawn so far, and its first rule.
        covered: HashMap<Vec<(usize, usize)>, usize>,
        /// The rules that disagree with an earlier one, with that one.
        conflicts: Vec<(usize, usize)>,
    }
    let mut groups: HashMap<Vec<(usize, usize)>, Group> = HashMap::new();
    let mut order: Vec<Vec<(usize, usize)>> = Vec::new();
    // Per rule repeated, its repeats.
    let mut repeats: HashMap<usize, Vec<usize>> = HashMap::new();
    let mut repeated: Vec<usize> = Vec::new();
    for (k, r) in rules.iter().enumerate() {
        let mut key = r.antecedent.clone();
        key.sort_unstable();
        let g = groups.entry(key.clone()).or_insert_with(|| {
            order.push(key);
            Group::default()
        });
        let mut cons = r.consequent.clone();
        cons.sort_unstable();
        let disagrees = cons.iter().find_map(|&(o, t)| {
            g.assigned
                .get(&o)?
                .iter()
                .find(|&&(pt, _)| pt != t)
                .map(|&(_, j)| j)
        });
        if let Some(j) = disagrees {
            g.conflicts.push((k, j));
        } else if let Some(&j) = g.covered.get(&cons) {
            let list = repeats.entry(j).or_default();
            if list.is_empty() {
                repeated.push(j);
            }
            list.push(k);
        }
        for &(o, t) in &cons {
            let terms = g.assigned.entry(o).or_default();
            if !terms.iter().any(|&(pt, _)| pt == t) {
                terms.push((t, k));
            }
        }
        let n = cons.len().min(limits::MAX_OUTPUTS);
        for mask in 1u32..(1 << n) {
            let subset: Vec<(usize, usize)> = (0..n)
                .filter(|b| mask & (1 << b) != 0)
                .map(|b| cons[b])
                .collect();
            g.covered.entry(subset).or_insert(k);
        }
    }
    for key in &order {
        let g = &groups[key];
        let Some(&(k, j)) = g.conflicts.first() else {
            continue;
        };
        let mut d = Diagnostic::error(
            rules[k].span,
            "two rules with the same antecedent and different consequents",
            "this rule",
        )
        .with_label(rules[j].span, "disagrees with this one");
        let more = &g.conflicts[1..];
        for &(m, _) in more.iter().take(MORE_LABELS) {
            d = d.with_label(rules[m].span, "disagrees too");
        }
        if more.len() > MORE_LABELS {
            let n = more.len() - MORE_LABELS;
            d = d.with_note(format!(
                "{n} more rule{} with this antecedent disagree{} with an earlier one",
                if n == 1 { "" } else { "s" },
                if n == 1 { "s" } else { "" }
            ));
        }
        cx.error(d.with_note("remove one, or merge them into one rule"));
    }
    for j in repeated {
        let list = &repeats[&j];
        let message = match list.len() {
            1 => "this rule repeats an earlier one".to_string(),
            n => format!("this rule repeats an earlier one, as do {} more", n - 1),
        };
        let mut d = Diagnostic::warning(rules[list[0]].span, message, "a repeat")
            .with_label(rules[j].span, "the earlier rule");
        let more = &list[1..];
        for &m in more.iter().take(MORE_LABELS) {
            d = d.with_label(rules[m].span, "repeated again");
        }
        if more.len() > MORE_LABELS {
            let n = more.len() - MORE_LABELS;
            d = d.with_note(format!(
                "and {n} more repeat{} of it, not shown",
                if n == 1 { "" } else { "s" }
            ));
        }
        cx.warn(d.with_note("a repeated rule counts twice in the weighted average (10)"));
    }
}

fn unused(cx: &mut Cx, def: &ast::ControllerDef, names: &Names<'_>, rules: &[ir::Rule]) {
    let mut k_in = 0;
    let mut k_out = 0;
    for item in &def.items {
        match item {
            Item::Input(i) => {
                if names.inputs.get(k_in).is_some()
                    && !rules
                        .iter()
                        .any(|r| r.antecedent.iter().any(|&(x, _)| x == k_in))
                {
                    cx.warn(
                        Diagnostic::warning(
                            i.name.span,
                            format!("input `{}` is not used by any rule", i.name.name),
                            "unused input",
                        )
                        .with_note("its value never changes the outputs"),
                    );
                }
                k_in += 1;
            }
            Item::Output(o) => {
                if !rules
                    .iter()
                    .any(|r| r.consequent.iter().any(|&(x, _)| x == k_out))
                {
                    cx.warn(
                        Diagnostic::warning(
                            o.name.span,
                            format!("output `{}` is not set by any rule", o.name.name),
                            "unused output",
                        )
                        .with_note("it always takes its default"),
                    );
                }
                k_out += 1;
            }
            _ => {}
        }
    }
}

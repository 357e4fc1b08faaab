//! Names as the back ends print them: every name must have a form in each
//! target language ([`crate::names`]), and two inputs (or two outputs) must
//! not share one, or the generated structs would have the same field twice.

use std::collections::HashMap;

use super::Cx;
use crate::diag::Diagnostic;
use crate::names;
use crate::syntax::ast::{self, Item};

/// The forms of a name of each kind, with where they are used.
type Form = (&'static str, fn(&str) -> String);

const VARIABLE_FORMS: &[Form] = &[("Rust", names::rust_snake), ("C", names::c_snake)];

/// Outputs also name the constants of the table strategy (`V_L_TABLE`).
const OUTPUT_FORMS: &[Form] = &[
    ("Rust", names::rust_snake),
    ("C", names::c_snake),
    ("the table constants", table_const),
];

fn table_const(name: &str) -> String {
    format!("{}_TABLE", name.to_uppercase())
}

/// Refuses names with no form and names that collide in one.
pub(crate) fn check(cx: &mut Cx, def: &ast::ControllerDef) {
    unusable(cx, &def.name, "the controller");
    let mut inputs = Vec::new();
    let mut outputs = Vec::new();
    for item in &def.items {
        match item {
            Item::Input(i) => inputs.push(&i.name),
            Item::Output(o) => outputs.push(&o.name),
            _ => {}
        }
    }
    for (what, ids, forms) in [
        ("input", &inputs, VARIABLE_FORMS),
        ("output", &outputs, OUTPUT_FORMS),
    ] {
        let mut seen: Vec<HashMap<String, &ast::Ident>> = vec![HashMap::new(); forms.len()];
        for id in ids.iter().copied() {
            if !unusable(cx, id, &format!("{what} `{}`", id.name)) {
                continue;
            }
            // The first earlier name it collides with, and in which forms.
            let mut clash: Option<(&ast::Ident, String, Vec<&str>)> = None;
            for (k, (lang, form)) in forms.iter().enumerate() {
                let f = form(&id.name);
                match seen[k].get(&f) {
                    // The same name twice is reported as defined twice.
                    Some(first) if first.name != id.name => match &mut clash {
                        Some((c, _, langs)) if c.name == first.name => langs.push(lang),
                        None => clash = Some((first, f, vec![lang])),
                        Some(_) => {}
                    },
                    Some(_) => {}
                    None => {
                        seen[k].insert(f, id);
                    }
                }
            }
            let Some((first, f, langs)) = clash else {
                continue;
            };
            cx.error(
                Diagnostic::error(
                    id.span,
                    format!(
                        "{what}s `{}` and `{}` are both `{f}` in {}",
                        first.name,
                        id.name,
                        langs.join(" and ")
                    ),
                    format!("`{f}` in the generated code"),
                )
                .with_label(first.span, format!("`{f}` already"))
                .with_note(
                    "the back ends make identifiers by case mapping (`vL` and `v_l` are both \
                     `v_l`, `e` and `E` both `e`): rename one",
                ),
            );
        }
    }
}

/// Reports a name with no form; returns whether it has them.
fn unusable(cx: &mut Cx, id: &ast::Ident, what: &str) -> bool {
    if names::usable(&id.name) {
        return true;
    }
    cx.error(
        Diagnostic::error(
            id.span,
            format!("{what} has no name in the generated code"),
            "no letter or digit",
        )
        .with_note(
            "the back ends make identifiers from the letters and digits of a name, dropping \
             underscores: add a letter",
        ),
    );
    false
}

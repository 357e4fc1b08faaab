//! One namer for every back end: names from the `.fz` made into identifiers
//! of each target language, with that language's keywords avoided.
//!
//! The check pass refuses two names of one kind that map to the same
//! identifier, and a name that maps to none ([`usable`]), so the back ends
//! can print these forms without checking them again.
//!
//! Words are split as the `heck` crate splits them (0.5): at every character
//! that is not alphanumeric, between a lowercase and an uppercase letter,
//! and before the last capital of a run followed by a lowercase letter
//! (`HTTPServer` is `HTTP`, `Server`).

const RUST_KEYWORDS: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern",
    "false", "fn", "for", "gen", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut",
    "pub", "ref", "return", "self", "Self", "static", "struct", "super", "trait", "true", "type",
    "unsafe", "use", "where", "while", "abstract", "become", "box", "do", "final", "macro",
    "override", "priv", "try", "typeof", "unsized", "virtual", "yield",
];

const C_KEYWORDS: &[&str] = &[
    "auto",
    "break",
    "case",
    "char",
    "const",
    "continue",
    "default",
    "do",
    "double",
    "else",
    "enum",
    "extern",
    "float",
    "for",
    "goto",
    "if",
    "inline",
    "int",
    "long",
    "register",
    "restrict",
    "return",
    "short",
    "signed",
    "sizeof",
    "static",
    "struct",
    "switch",
    "typedef",
    "union",
    "unsigned",
    "void",
    "volatile",
    "while",
    "_Bool",
    "_Complex",
    "_Imaginary",
    "bool",
    "true",
    "false",
    "NULL",
    "main",
];

/// The words of `s`.
fn words(s: &str) -> Vec<&str> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mode {
        Boundary,
        Lower,
        Upper,
    }
    let mut out = Vec::new();
    for word in s.split(|c: char| !c.is_alphanumeric()) {
        let mut chars = word.char_indices().peekable();
        let mut init = 0;
        let mut mode = Mode::Boundary;
        while let Some((i, c)) = chars.next() {
            if let Some(&(next_i, next)) = chars.peek() {
                let next_mode = if c.is_lowercase() {
                    Mode::Lower
                } else if c.is_uppercase() {
                    Mode::Upper
                } else {
                    mode
                };
                if next_mode == Mode::Lower && next.is_uppercase() {
                    out.push(&word[init..next_i]);
                    init = next_i;
                    mode = Mode::Boundary;
                } else if mode == Mode::Upper && c.is_uppercase() && next.is_lowercase() {
                    out.push(&word[init..i]);
                    init = i;
                    mode = Mode::Boundary;
                } else {
                    mode = next_mode;
                }
            } else {
                out.push(&word[init..]);
                break;
            }
        }
    }
    out
}

fn join(s: &str, sep: &str, word: impl Fn(&str) -> String) -> String {
    words(s).into_iter().map(word).collect::<Vec<_>>().join(sep)
}

fn snake_case(s: &str) -> String {
    join(s, "_", str::to_lowercase)
}

fn shouty_snake_case(s: &str) -> String {
    join(s, "_", str::to_uppercase)
}

fn upper_camel_case(s: &str) -> String {
    join(s, "", |w| {
        let mut c = w.chars();
        c.next().map_or_else(String::new, |f| {
            f.to_uppercase()
                .chain(c.flat_map(char::to_lowercase))
                .collect()
        })
    })
}

fn avoid(name: String, keywords: &[&str]) -> String {
    let name = if name.is_empty() || name.starts_with(|c: char| c.is_ascii_digit()) {
        format!("_{name}")
    } else {
        name
    };
    if keywords.contains(&name.as_str()) {
        format!("{name}_")
    } else {
        name
    }
}

/// A Rust field or function name: `v_l`, `r#in` never (`in_`).
pub fn rust_snake(name: &str) -> String {
    avoid(snake_case(name), RUST_KEYWORDS)
}

/// A Rust type name: `P3dx`.
pub fn rust_type(name: &str) -> String {
    avoid(upper_camel_case(name), RUST_KEYWORDS)
}

/// A Rust or C constant name: `V_L_TABLE`.
pub fn shouty(name: &str) -> String {
    avoid(shouty_snake_case(name), C_KEYWORDS)
}

/// A C identifier: `p3dx_eval`.
pub fn c_snake(name: &str) -> String {
    avoid(snake_case(name), C_KEYWORDS)
}

/// Whether `name` has a form in every back end: a name with no letter or
/// digit (`_`, `__`) has none, since every form drops its underscores and
/// `_` alone is no Rust name.
pub fn usable(name: &str) -> bool {
    name.chars().any(|c| c.is_ascii_alphanumeric())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keywords_are_avoided() {
        assert_eq!(rust_snake("in"), "in_");
        assert_eq!(rust_snake("type"), "type_");
        assert_eq!(c_snake("int"), "int_");
        assert_eq!(c_snake("default"), "default_");
        assert_eq!(rust_type("p3dx"), "P3dx");
        assert_eq!(rust_type("path_follower"), "PathFollower");
        assert_eq!(shouty("v_l"), "V_L");
        assert_eq!(rust_snake("vL"), "v_l");
        assert_eq!(rust_snake("HTTPServer"), "http_server");
        assert_eq!(rust_snake("_"), "_");
        assert!(!usable("__") && usable("_1"));
    }
}

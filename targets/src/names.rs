//! One namer for every back end: names from the `.fz` made into identifiers
//! of each target language, with that language's keywords avoided.

use heck::{ToShoutySnakeCase, ToSnakeCase, ToUpperCamelCase};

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
    avoid(name.to_snake_case(), RUST_KEYWORDS)
}

/// A Rust type name: `P3dx`.
pub fn rust_type(name: &str) -> String {
    avoid(name.to_upper_camel_case(), RUST_KEYWORDS)
}

/// A Rust or C constant name: `V_L_TABLE`.
pub fn shouty(name: &str) -> String {
    avoid(name.to_shouty_snake_case(), C_KEYWORDS)
}

/// A C identifier: `p3dx_eval`.
pub fn c_snake(name: &str) -> String {
    avoid(name.to_snake_case(), C_KEYWORDS)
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
    }
}

#[cfg(test)]
mod properties {
    use heck::ToSnakeCase;

    /// Every string of `alphabet` up to `len` characters.
    fn all(alphabet: &[char], len: usize) -> Vec<String> {
        let mut out = vec![String::new()];
        let mut last = vec![String::new()];
        for _ in 0..len {
            last = last
                .iter()
                .flat_map(|s| alphabet.iter().map(move |c| format!("{s}{c}")))
                .collect();
            out.extend(last.iter().cloned());
        }
        out
    }

    #[test]
    fn heck_snake_case_never_makes_a_double_or_an_edge_underscore() {
        // What a mangling scheme of `__` or a leading `_` relies on: no user
        // name becomes such an identifier (heck 0.5).
        let mut names = all(&['a', 'B', '0', '_', 'é'], 6);
        // And longer ones, pseudo-random (xorshift), of identifier characters.
        let chars: Vec<char> = "aZz0_9Xé".chars().collect();
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..20_000 {
            let mut s = String::new();
            for _ in 0..(x % 24) {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                s.push(chars[(x % chars.len() as u64) as usize]);
            }
            names.push(s);
        }
        for n in &names {
            let s = n.to_snake_case();
            assert!(
                !s.contains("__") && !s.starts_with('_') && !s.ends_with('_'),
                "{n:?} -> {s:?}"
            );
        }
    }
}

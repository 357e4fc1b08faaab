//! The hostile corpus: `.fz` inputs a careless or hostile user may write,
//! generated deterministically (no randomness, no clock) so every run and
//! every machine sees the same files.
//!
//! Families:
//! - `issue_*`: each `.fz` case of the hostile-input issue, as reported;
//! - `p3dx_trunc_*`, `p3dx_del_*`, `p3dx_dup_*`: `examples/p3dx.fz` cut at
//!   many offsets (also inside a UTF-8 character of a comment), with one
//!   token deleted or doubled;
//! - `p3dx_num_*`: the paper's controller (with ranges narrowed so that
//!   its exhaustive bound stays cheap) with one number replaced by a
//!   hostile value;
//! - `carrier_*`: every carrier at its extremes and just beyond, as an
//!   input's and an output's range;
//! - `name_*`, `collide_*`: Rust and C keywords, names the back ends
//!   generate, unicode, very long names, names that collide after a back
//!   end's case mapping;
//! - `limit_*`: each limit of `fuzzy_dsl::limits` at and just over it.

use fuzzy_dsl::limits;

/// One input of the corpus.
pub struct Case {
    /// A file-name-safe name, unique in the corpus.
    pub name: String,
    /// The bytes of the `.fz` file (not always UTF-8).
    pub source: Vec<u8>,
    /// Extra `fuzzyc` command lines for this case, with `{}` for the file.
    pub extra: Vec<Vec<String>>,
}

fn case(name: impl Into<String>, source: impl Into<Vec<u8>>) -> Case {
    Case {
        name: name.into(),
        source: source.into(),
        extra: Vec::new(),
    }
}

/// The paper's controller, as checked in.
pub const P3DX: &str = include_str!("../../../../examples/p3dx.fz");

/// Every case, in a fixed order.
pub fn all() -> Vec<Case> {
    let mut v = Vec::new();
    issue_cases(&mut v);
    p3dx_mutations(&mut v);
    carriers(&mut v);
    names(&mut v);
    limit_cases(&mut v);
    v
}

/// A one-input, one-output controller on a 21-point domain, its terms
/// named `n1`/`n2`, its singletons `s1`/`s2`; `body` is added before `}`.
fn small(ctrl: &str, input: &str, output: &str, n: [&str; 2], s: [&str; 2], body: &str) -> String {
    format!(
        "controller {ctrl} {{\n    input {input}: i8 in -10.0 ..= 10.0 {{ {} = ramp(0.0, -5.0) {} = ramp(0.0, 5.0) }}\n    \
         output {output}: i8 in -10.0 ..= 10.0 {{ {} = -5.0 {} = 5.0 }}\n    default {output} = 0.0;\n    \
         if {input} is {} then {output} is {};\n    if {input} is {} then {output} is {};\n{body}}}\n",
        n[0], n[1], s[0], s[1], n[0], s[0], n[1], s[1]
    )
}

fn plain(body: &str) -> String {
    small("hostile", "x", "y", ["N", "P"], ["L", "H"], body)
}

/// Two inputs `a`, `b` and one or two outputs, named by the caller.
fn two_inputs(a: &str, b: &str, outs: &[&str]) -> String {
    let mut s = String::from("controller pair {\n");
    for i in [a, b] {
        s += &format!(
            "    input {i}: i8 in -10.0 ..= 10.0 {{ N = ramp(0.0, -5.0) P = ramp(0.0, 5.0) }}\n"
        );
    }
    for o in outs {
        s += &format!(
            "    output {o}: i8 in -10.0 ..= 10.0 {{ L = -5.0 H = 5.0 }}\n    default {o} = 0.0;\n"
        );
    }
    let cell = |x: &str| vec![x; outs.len()].join("/");
    let head = if outs.len() == 1 {
        outs[0].to_string()
    } else {
        format!("({})", outs.join(", "))
    };
    s += &format!(
        "    rules {head} by {a}, {b} {{\n        N P\n        N: {} {}\n        P: {} {}\n    }}\n}}\n",
        cell("L"),
        cell("H"),
        cell("H"),
        cell("L")
    );
    s
}

/// A controller with one input of the given carrier, range and terms.
fn input_with(carrier: &str, lo: &str, hi: &str, terms: &str, body: &str) -> String {
    format!(
        "controller wide {{\n    input x: {carrier} in {lo} ..= {hi} {{ {terms} }}\n    \
         output y: i16 in -100.0 ..= 100.0 {{ L = -50.0 H = 50.0 }}\n    default y = 0.0;\n    \
         if x is A then y is L;\n    if x is B then y is H;\n{body}}}\n"
    )
}

fn issue_cases(v: &mut Vec<Case>) {
    let deep = format!("{}1.0", "-".repeat(20_000));
    v.push(case(
        "issue_neg_20000",
        plain(&format!("    const K = {deep};\n")),
    ));
    let plus = vec!["1.0"; 20_000].join(" + ");
    v.push(case(
        "issue_plus_20000",
        plain(&format!("    const K = {plus};\n")),
    ));
    let times = vec!["1.0"; 20_000].join(" * ");
    v.push(case(
        "issue_times_20000",
        plain(&format!("    const K = {times};\n")),
    ));
    // Deeper still, under the 1 MiB limit: 20,000 fit the stack of some
    // builds, not of others.
    let deep = format!("{}1.0", "-".repeat(200_000));
    v.push(case(
        "issue_neg_200000",
        plain(&format!("    const K = {deep};\n")),
    ));
    let plus = vec!["1.0"; 150_000].join(" + ");
    v.push(case(
        "issue_plus_150000",
        plain(&format!("    const K = {plus};\n")),
    ));
    let times = vec!["1.0"; 150_000].join("*");
    v.push(case(
        "issue_times_150000",
        plain(&format!("    const K = {times};\n")),
    ));
    let parens = format!("{}1.0{}", "(-".repeat(30), ")".repeat(30));
    v.push(case(
        "issue_neg_in_parens",
        plain(&format!("    const K = {parens};\n")),
    ));
    // The same in a term's argument, where the value is used.
    v.push(case(
        "issue_neg_20000_used",
        small("hostile", "x", "y", ["N", "P"], ["L", "H"], "").replace(
            "ramp(0.0, 5.0)",
            &format!("ramp(0.0, 5.0 + {}0.0)", "-".repeat(20_000)),
        ),
    ));
    v.push(case(
        "issue_tri_subnormal",
        input_with(
            "i16",
            "-1.0",
            "1.0",
            "A = tri(-1.0, 0.0, 1e-320) B = ramp(0.0, 1.0)",
            "",
        ),
    ));
    v.push(case(
        "issue_singleton_subnormal",
        plain("").replace("= 5.0 }", "= 1e-320 }"),
    ));
    let mut c = case(
        "issue_i32_output_full",
        "controller full {\n    input x: i8 in -10.0 ..= 10.0 { N = ramp(0.0, -5.0) P = ramp(0.0, 5.0) }\n    \
         output y: i32 in -2147483648.0 ..= 2147483647.0 { L = -1000.0 H = 1000.0 }\n    default y = 0.0;\n    \
         if x is N then y is L;\n    if x is P then y is H;\n}\n",
    );
    for d in ["0", "4294967295", "1,0", "65536"] {
        c.extra.push(vec![
            "report".into(),
            "{}".into(),
            "--densities".into(),
            d.into(),
        ]);
    }
    v.push(c);
    let mut c = case("issue_report_densities", plain(""));
    for d in ["0", "4294967295", "2,0,4", "100000"] {
        c.extra.push(vec![
            "report".into(),
            "{}".into(),
            "--densities".into(),
            d.into(),
        ]);
    }
    v.push(c);
    for n in [1_025, 5_000] {
        v.push(case(
            format!("issue_identical_rules_{n}"),
            plain(&"    if x is N then y is L;\n".repeat(n)),
        ));
    }
    let cond = vec!["x is N"; 30_000].join(" and ");
    v.push(case(
        "issue_condition_30000",
        plain(&format!("    if {cond} then y is L;\n")),
    ));
    // A 32-term input for the table strategy.
    let terms: String = (0..32)
        .map(|k| {
            let c = -310.0 + 20.0 * k as f64;
            format!("T{k} = tri({}, {c:.1}, {}) ", c - 20.0, c + 20.0)
        })
        .collect();
    let rules: String = (0..32)
        .map(|k| {
            format!(
                "    if x is T{k} then y is {};\n",
                if k % 2 == 0 { "L" } else { "H" }
            )
        })
        .collect();
    v.push(case(
        "issue_table_32_terms",
        format!(
            "controller many {{\n    input x: i16 in -330.0 ..= 330.0 {{ {terms} }}\n    \
             output y: i16 in -100.0 ..= 100.0 {{ L = -50.0 H = 50.0 }}\n    default y = 0.0;\n    \
             strategy = table;\n{rules}}}\n"
        ),
    ));
    v.push(case(
        "issue_table_2_24_points",
        "controller big {\n    input a: u16 in 0.0 ..= 4095.0 { N = ramp(2048.0, 0.0) P = ramp(2048.0, 4095.0) }\n    \
         input b: u16 in 0.0 ..= 4095.0 { N = ramp(2048.0, 0.0) P = ramp(2048.0, 4095.0) }\n    \
         output y: i16 in -100.0 ..= 100.0 { L = -50.0 H = 50.0 }\n    default y = 0.0;\n    strategy = table;\n    \
         rules y by a, b {\n        N P\n        N: L H\n        P: H L\n    }\n}\n",
    ));
    v.push(case("issue_inputs_e_E", two_inputs("e", "E", &["y"])));
    v.push(case("issue_inputs_vL_v_l", two_inputs("vL", "v_l", &["y"])));
    v.push(case("issue_outputs_e_E", two_inputs("a", "b", &["e", "E"])));
    v.push(case(
        "issue_outputs_vL_v_l",
        two_inputs("a", "b", &["vL", "v_l"]),
    ));
    for name in ["inputs", "_", "d0_0", "z0", "den0", "inv0"] {
        v.push(case(
            format!("issue_input_{}", file_safe(name)),
            small("hostile", name, "y", ["N", "P"], ["L", "H"], ""),
        ));
        v.push(case(
            format!("issue_output_{}", file_safe(name)),
            small("hostile", "x", name, ["N", "P"], ["L", "H"], ""),
        ));
    }
    v.push(case(
        "issue_range_1e-300_wide",
        input_with(
            "i16",
            "0.0",
            "1e-300",
            "A = ramp(1e-300, 0.0) B = ramp(0.0, 1e-300)",
            "",
        ),
    ));
    v.push(case(
        "issue_range_1e-300_wide_output",
        plain("").replace(
            "output y: i8 in -10.0 ..= 10.0 { L = -5.0 H = 5.0 }",
            "output y: i8 in 0.0 ..= 1e-300 { L = 0.0 H = 1e-300 }",
        ),
    ));
    v.push(case(
        "issue_ramp_1e300",
        input_with(
            "i32",
            "-1e300",
            "1e300",
            "A = ramp(0.0, -1e300) B = ramp(0.0, 1e300)",
            "",
        ),
    ));
    v.push(case(
        "issue_singleton_1e300",
        plain("").replace(
            "output y: i8 in -10.0 ..= 10.0 { L = -5.0 H = 5.0 }",
            "output y: i32 { L = -1e300 H = 1e300 }",
        ),
    ));
    // A rule that never fires: its term lies outside the range.
    v.push(case(
        "issue_rules_never_fire",
        input_with(
            "i16",
            "-100.0",
            "100.0",
            "A = ramp(0.0, -50.0) B = ramp(0.0, 50.0) C = tri(200.0, 300.0, 400.0)",
            "",
        )
        .replace(
            "if x is A then y is L;\n    if x is B then y is H;\n",
            "if x is C then y is H;\n",
        ),
    ));
    // The same condition twice in one rule (an error).
    v.push(case(
        "issue_same_input_twice",
        input_with(
            "i8",
            "-10.0",
            "10.0",
            "A = tri(-10.0, -8.0, -6.0) B = tri(6.0, 8.0, 10.0)",
            "",
        )
        .replace(
            "if x is A then y is L;\n    if x is B then y is H;\n",
            "if x is A and x is B then y is L;\n",
        ),
    ));
    // Ramps whose far end is at ±1e300 on a narrow range.
    v.push(case(
        "issue_ramp_1e300_narrow",
        input_with(
            "i16",
            "-100.0",
            "100.0",
            "A = ramp(0.0, -1e300) B = ramp(0.0, 1e300)",
            "",
        ),
    ));
    v.push(case(
        "issue_no_rules_fire_at_all",
        "controller idle {\n    input x: i8 in -10.0 ..= 10.0 { A = tri(-10.0, -8.0, -6.0) }\n    \
         output y: i8 { L = -5.0 }\n    default y = 0.0;\n}\n",
    ));
    v.push(case(
        "issue_i8_tiny_range",
        input_with(
            "i8",
            "0.0001",
            "0.0002",
            "A = ramp(0.0002, 0.0001) B = ramp(0.0001, 0.0002)",
            "",
        ),
    ));
    v.push(case(
        "issue_u32_full",
        input_with(
            "u32",
            "0.0",
            "4294967295.0",
            "A = ramp(2147483648.0, 0.0) B = ramp(2147483648.0, 4294967295.0)",
            "",
        ),
    ));
    v.push(case(
        "issue_tolerance_1e-300",
        plain("    tolerance = 1e-300;\n"),
    ));
    v.push(case(
        "issue_tolerance_1e300",
        plain("    tolerance = 1e300;\n"),
    ));
    let mut bom = b"\xEF\xBB\xBF".to_vec();
    bom.extend_from_slice(plain("").as_bytes());
    v.push(case("issue_utf8_bom", bom));
}

fn file_safe(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .take(24)
        .collect();
    format!(
        "{s}{}",
        if name.len() > 24 {
            format!("_len{}", name.len())
        } else {
            String::new()
        }
    )
}

/// The tokens of `text` without its comments: words (identifiers and
/// numbers), `..=`, and single punctuation characters.
fn tokens(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let b = text.as_bytes();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if text[i..].starts_with("//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if c.is_ascii_whitespace() {
            i += 1;
        } else if text[i..].starts_with("..=") {
            out.push("..=".to_string());
            i += 3;
        } else if c.is_ascii_alphanumeric() || c == b'_' {
            let start = i;
            while i < b.len()
                && (b[i].is_ascii_alphanumeric()
                    || b[i] == b'_'
                    || (b[i] == b'.' && i + 1 < b.len() && b[i + 1].is_ascii_digit()))
            {
                i += 1;
            }
            out.push(text[start..i].to_string());
        } else {
            let len = text[i..].chars().next().map_or(1, char::len_utf8);
            out.push(text[i..i + len].to_string());
            i += len;
        }
    }
    out
}

/// `examples/p3dx.fz` with ranges and set widths divided by ten: the same
/// structure on a 20,301-point domain, so its exhaustive bound is cheap.
pub fn p3dx_small() -> String {
    let mut s = P3DX.to_string();
    for (from, to) in [
        ("-1000.0 ..= 1000.0", "-100.0 ..= 100.0"),
        ("-500.0 ..= 500.0", "-50.0 ..= 50.0"),
        ("const ME = 150.0", "const ME = 15.0"),
        ("const MD = 100.0", "const MD = 10.0"),
    ] {
        assert!(
            s.contains(from),
            "examples/p3dx.fz no longer has `{from}`: update the corpus"
        );
        s = s.replace(from, to);
    }
    s
}

fn p3dx_mutations(v: &mut Vec<Case>) {
    let bytes = P3DX.as_bytes();
    // Truncations, evenly spread, plus inside a multi-byte character.
    let n = 24;
    for k in 1..n {
        let at = bytes.len() * k / n;
        v.push(case(format!("p3dx_trunc_{at}"), bytes[..at].to_vec()));
    }
    let body = P3DX.find("controller").expect("p3dx.fz has a controller");
    // (Cutting only the final newline leaves the paper's controller, whose
    // table strategy and report are too slow for this test in a debug build.)
    for back in [2, 3, 10] {
        let at = bytes.len() - back;
        v.push(case(format!("p3dx_trunc_{at}"), bytes[..at].to_vec()));
    }
    if let Some((i, ch)) = P3DX.char_indices().find(|(_, c)| c.len_utf8() > 1) {
        v.push(case(
            format!("p3dx_trunc_{}_mid_char", i + 1),
            bytes[..i + 1].to_vec(),
        ));
        let mut s = bytes.to_vec();
        s.remove(i + ch.len_utf8() - 1);
        v.push(case("p3dx_broken_utf8", s));
    }
    v.push(case("p3dx_trunc_header", bytes[..body + 10].to_vec()));

    // Token deletions and duplications on the small copy (valid mutants lower quickly).
    let toks = tokens(&p3dx_small());
    let join = |t: &[String]| t.join(" ") + "\n";
    for k in 0..28 {
        let at = (k * 37 + 5) % toks.len();
        let mut t = toks.clone();
        t.remove(at);
        v.push(case(
            format!("p3dx_del_{at}_{}", file_safe(&toks[at])),
            join(&t),
        ));
    }
    for k in 0..20 {
        let at = (k * 53 + 11) % toks.len();
        let mut t = toks.clone();
        t.insert(at, toks[at].clone());
        v.push(case(
            format!("p3dx_dup_{at}_{}", file_safe(&toks[at])),
            join(&t),
        ));
    }
    // Numbers replaced by hostile values.
    let numbers: Vec<usize> = toks
        .iter()
        .enumerate()
        .filter(|(_, t)| t.as_bytes()[0].is_ascii_digit())
        .map(|(i, _)| i)
        .collect();
    let values = [
        "0",
        "0.0",
        "-0.0",
        "1e-320",
        "1e-45",
        "1e300",
        "-1e300",
        "3.5e38",
        "1e39",
        "1e400",
        "NaN",
        "nan",
        "inf",
        "Infinity",
        "99999999999999999999999999999",
        "18446744073709551616",
        "0.000000000000000000000000000001",
        "1_0_0.0_0",
        "1e",
        "0x10",
    ];
    for (k, val) in values.iter().enumerate() {
        for j in 0..2 {
            let at = numbers[(k * 5 + j * 11 + 1) % numbers.len()];
            let mut t = toks.clone();
            t[at] = (*val).to_string();
            v.push(case(format!("p3dx_num_{at}_{}", file_safe(val)), join(&t)));
        }
    }
}

fn carriers(v: &mut Vec<Case>) {
    let ranges: [(&str, i64, i64); 6] = [
        ("i8", -128, 127),
        ("u8", 0, 255),
        ("i16", -32768, 32767),
        ("u16", 0, 65535),
        ("i32", -2147483648, 2147483647),
        ("u32", 0, 4294967295),
    ];
    for (ty, lo, hi) in ranges {
        for (tag, lo, hi) in [("exact", lo, hi), ("beyond", lo - 1, hi + 1)] {
            let mid = (lo + hi) / 2;
            v.push(case(
                format!("carrier_input_{ty}_{tag}"),
                input_with(
                    ty,
                    &format!("{lo}.0"),
                    &format!("{hi}.0"),
                    &format!("A = ramp({mid}.0, {lo}.0) B = ramp({mid}.0, {hi}.0)"),
                    "",
                ),
            ));
            v.push(case(
                format!("carrier_output_{ty}_{tag}"),
                plain("").replace(
                    "output y: i8 in -10.0 ..= 10.0 { L = -5.0 H = 5.0 }",
                    &format!("output y: {ty} in {lo}.0 ..= {hi}.0 {{ L = {lo}.0 H = {hi}.0 }}"),
                ),
            ));
        }
    }
}

fn names(v: &mut Vec<Case>) {
    let mut list: Vec<String> = [
        // Rust keywords, strict and reserved, and raw-identifier traps.
        "fn",
        "let",
        "match",
        "type",
        "struct",
        "impl",
        "mod",
        "crate",
        "super",
        "self",
        "Self",
        "loop",
        "move",
        "ref",
        "return",
        "static",
        "true",
        "false",
        "where",
        "async",
        "await",
        "dyn",
        "unsafe",
        "use",
        "while",
        "yield",
        "gen",
        "try",
        "abstract",
        "macro",
        "r#x",
        "r",
        // C keywords and reserved names.
        "int",
        "char",
        "double",
        "float",
        "void",
        "struct_",
        "union",
        "typedef",
        "unsigned",
        "long",
        "register",
        "volatile",
        "auto",
        "extern",
        "goto",
        "sizeof",
        "switch",
        "restrict",
        "inline",
        "_Bool",
        "bool",
        "NULL",
        "errno",
        "main",
        "printf",
        "memcpy",
        "int32_t",
        "uint8_t",
        "INT32_MAX",
        "assert",
        "abs",
        "_Static_assert",
        "__x",
        "_X",
        // Names the back ends generate or use.
        "Inputs",
        "Outputs",
        "eval",
        "float",
        "f32",
        "i32",
        "u8",
        "core",
        "std",
        "Option",
        "Some",
        "None",
        "min",
        "max",
        "clamp",
        "v0",
        "v1",
        "ONE",
        "ERROR_BOUND_MILLIS",
        "TABLE",
        "in_",
        "out",
        "z",
        "w",
        "sum",
        "den",
        "inv",
        "d0",
        "num0",
        "x0",
        "s0",
        // Keywords of the language itself in other positions.
        "controller",
        "rules",
        "by",
        "is",
        "then",
        "default",
        "tolerance",
        "strategy",
        "and_",
    ]
    .iter()
    .map(|s| (*s).to_string())
    .collect();
    list.push("a".repeat(255));
    list.push("b".repeat(4096));
    list.push(format!("c{}", "_".repeat(300)));
    for (k, name) in list.iter().enumerate() {
        let f = file_safe(name);
        // Each name in turn as an input, an output, the controller's name,
        // an input, and a term and a singleton.
        let (kind, src) = match k % 5 {
            0 | 3 => (
                "input",
                small("hostile", name, "y", ["N", "P"], ["L", "H"], ""),
            ),
            1 => (
                "output",
                small("hostile", "x", name, ["N", "P"], ["L", "H"], ""),
            ),
            2 => (
                "controller",
                small(name, "x", "y", ["N", "P"], ["L", "H"], ""),
            ),
            _ => (
                "term",
                small("hostile", "x", "y", [name, "P"], [name, "H"], ""),
            ),
        };
        v.push(case(format!("name_{kind}_{k}_{f}"), src));
    }
    // Unicode, which the grammar does not accept.
    for (k, name) in ["é", "ε", "x\u{200b}", "日本"].iter().enumerate() {
        v.push(case(
            format!("name_unicode_{k}"),
            small("hostile", name, "y", ["N", "P"], ["L", "H"], ""),
        ));
    }
    // Pairs that collide after snake, camel or upper case mapping.
    for (a, b) in [
        ("Speed", "speed"),
        ("V_L", "v_l"),
        ("x1", "x_1"),
        ("aB", "a_b"),
        ("a__b", "a_b"),
        ("_x", "x"),
        ("x_", "x"),
        ("HTTPServer", "http_server"),
        ("inputs", "Inputs"),
    ] {
        v.push(case(
            format!("collide_inputs_{a}_{b}"),
            two_inputs(a, b, &["y"]),
        ));
        v.push(case(
            format!("collide_outputs_{a}_{b}"),
            two_inputs("p", "q", &[a, b]),
        ));
    }
    // An input and an output whose names collide.
    v.push(case(
        "collide_input_output_e_E",
        small("hostile", "e", "E", ["N", "P"], ["L", "H"], ""),
    ));
    v.push(case(
        "collide_controller_input",
        small("x", "x", "y", ["N", "P"], ["L", "H"], ""),
    ));
    v.push(case(
        "collide_terms_n_N",
        small("hostile", "x", "y", ["n", "N"], ["L", "H"], ""),
    ));
    v.push(case(
        "collide_singletons_l_L",
        small("hostile", "x", "y", ["N", "P"], ["l", "L"], ""),
    ));
}

fn limit_cases(v: &mut Vec<Case>) {
    // Source size: padded with a comment to the limit and one byte over.
    for (tag, n) in [
        ("at", limits::MAX_SOURCE_BYTES),
        ("over", limits::MAX_SOURCE_BYTES + 1),
    ] {
        let base = plain("");
        let pad = n - base.len() - 3;
        let s = format!("//{}\n{base}", "x".repeat(pad));
        assert_eq!(s.len(), n);
        v.push(case(format!("limit_source_bytes_{tag}"), s));
    }
    // Bracket nesting in a constant.
    for (tag, n) in [
        ("at", limits::MAX_NESTING - 1),
        ("over", limits::MAX_NESTING),
    ] {
        let e = format!("{}1.0{}", "(".repeat(n), ")".repeat(n));
        v.push(case(
            format!("limit_nesting_{tag}"),
            plain(&format!("    const K = {e};\n")),
        ));
    }
    // Constants, each defined from the one before.
    for (tag, n) in [("at", limits::MAX_CONSTS), ("over", limits::MAX_CONSTS + 1)] {
        let mut body = String::from("    const K0 = 1.0;\n");
        for k in 1..n {
            body += &format!("    const K{k} = K{} + 1.0;\n", k - 1);
        }
        v.push(case(format!("limit_consts_{tag}"), plain(&body)));
    }
    // Inputs, three points each, one rule per input.
    for (tag, n) in [("at", limits::MAX_INPUTS), ("over", limits::MAX_INPUTS + 1)] {
        let mut s = String::from("controller wide {\n");
        for k in 0..n {
            s += &format!(
                "    input x{k}: i8 in -1.0 ..= 1.0 {{ N = ramp(0.0, -1.0) P = ramp(0.0, 1.0) }}\n"
            );
        }
        s += "    output y: i8 in -10.0 ..= 10.0 { L = -5.0 H = 5.0 }\n    default y = 0.0;\n";
        for k in 0..n {
            s += &format!("    if x{k} is N then y is L;\n    if x{k} is P then y is H;\n");
        }
        s += "}\n";
        v.push(case(format!("limit_inputs_{tag}"), s));
    }
    // Outputs.
    for (tag, n) in [
        ("at", limits::MAX_OUTPUTS),
        ("over", limits::MAX_OUTPUTS + 1),
    ] {
        let mut s = String::from(
            "controller many {\n    input x: i8 in -10.0 ..= 10.0 { N = ramp(0.0, -5.0) P = ramp(0.0, 5.0) }\n",
        );
        for k in 0..n {
            s += &format!(
                "    output y{k}: i8 in -10.0 ..= 10.0 {{ L = -5.0 H = 5.0 }}\n    default y{k} = 0.0;\n"
            );
        }
        let concl = |t: &str| {
            (0..n)
                .map(|k| format!("y{k} is {t}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        s += &format!(
            "    if x is N then {};\n    if x is P then {};\n}}\n",
            concl("L"),
            concl("H")
        );
        v.push(case(format!("limit_outputs_{tag}"), s));
    }
    // Terms of an input and of an output.
    for (tag, n) in [("at", limits::MAX_TERMS), ("over", limits::MAX_TERMS + 1)] {
        let terms: String = (0..n)
            .map(|k| format!("T{k} = tri({}.0, {k}.0, {}.0) ", k as i64 - 1, k + 1))
            .collect();
        let outs: String = (0..n).map(|k| format!("S{k} = {k}.0 ")).collect();
        let rules: String = (0..n)
            .map(|k| format!("    if x is T{k} then y is S{k};\n"))
            .collect();
        v.push(case(
            format!("limit_terms_{tag}"),
            format!(
                "controller many {{\n    input x: i8 in 0.0 ..= {}.0 {{ {terms} }}\n    \
                 output y: i8 in 0.0 ..= 40.0 {{ {outs} }}\n    default y = 0.0;\n{rules}}}\n",
                n - 1
            ),
        ));
    }
    // Rules: distinct conditions over two 32-term inputs, then one more
    // from a third input; and a 32 × 32 table.
    let terms: String = (0..32)
        .map(|k| format!("T{k} = tri({}.0, {k}.0, {}.0) ", k as i64 - 1, k + 1))
        .collect();
    let head = |inputs: usize| {
        let mut s = String::from("controller rules {\n");
        for i in 0..inputs {
            s += &format!("    input x{i}: i8 in 0.0 ..= 31.0 {{ {terms} }}\n");
        }
        s += "    output y: i8 in 0.0 ..= 40.0 { L = 1.0 H = 30.0 }\n    default y = 0.0;\n";
        s
    };
    for (tag, n) in [("at", limits::MAX_RULES), ("over", limits::MAX_RULES + 1)] {
        let mut s = head(3);
        for r in 0..n {
            let (i, j) = (r % 32, (r / 32) % 32);
            let extra = if r >= 1024 { " and x2 is T0" } else { "" };
            s += &format!(
                "    if x0 is T{i} and x1 is T{j}{extra} then y is {};\n",
                if (i + j) % 2 == 0 { "L" } else { "H" }
            );
        }
        s += "}\n";
        v.push(case(format!("limit_rules_{tag}"), s));
    }
    let mut s = head(2);
    let cols: Vec<String> = (0..32).map(|k| format!("T{k}")).collect();
    s += &format!("    rules y by x0, x1 {{\n        {}\n", cols.join(" "));
    for i in 0..32 {
        let row: Vec<&str> = (0..32)
            .map(|j| if (i + j) % 2 == 0 { "L" } else { "H" })
            .collect();
        s += &format!("        T{i}: {}\n", row.join(" "));
    }
    s += "    }\n}\n";
    v.push(case("limit_table_cells_at", s.clone()));
    // A full table and one more rule: one over the rule limit.
    v.push(case(
        "limit_rules_table_plus_one",
        s.replacen(
            "    rules y by",
            "    if x0 is T0 then y is H;\n    rules y by",
            1,
        ),
    ));
}

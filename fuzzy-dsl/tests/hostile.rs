//! Hostile inputs: deep expressions, thousands of repeated rules or
//! conditions, cells with many readings. Each is refused (or warned about)
//! with a bounded number of diagnostics, on the stack a test thread has.

use std::time::{Duration, Instant};

/// The stack of a test thread (and of a thread a caller spawns by default).
const STACK: usize = 2 << 20;

/// Checks `src` on a thread with a 2 MiB stack; its diagnostics rendered.
fn check(src: String) -> (fuzzy_dsl::Checked, String, Duration) {
    std::thread::Builder::new()
        .stack_size(STACK)
        .spawn(move || {
            let t = Instant::now();
            let c = fuzzy_dsl::compile(&src);
            let text = c.diagnostics.render("h.fz", &src, false);
            let dt = t.elapsed();
            drop(src);
            (c, text, dt)
        })
        .unwrap()
        .join()
        .unwrap()
}

fn controller(consts: &str, rules: &str) -> String {
    format!(
        "controller h {{
    {consts}
    input x: i16 in -100.0 ..= 100.0 {{ N = ramp(50.0, -100.0) P = ramp(-50.0, 100.0) }}
    output y: i16 {{ L = -50.0 H = 50.0 }}
    default y = 0.0;
    {rules}
}}
"
    )
}

const TABLE: &str = "rules y by x { N: L  P: H }";

fn messages(c: &fuzzy_dsl::Checked) -> Vec<String> {
    c.diagnostics.iter().map(|d| d.to_string()).collect()
}

#[test]
fn deep_expressions_are_refused_before_any_pass_recurses() {
    let deep = 20_000;
    for (what, e) in [
        ("minus signs", format!("{}1.0", "-".repeat(deep))),
        ("sums", vec!["1.0"; deep].join(" + ")),
        ("products", vec!["1.0"; deep].join(" * ")),
        ("differences", vec!["1.0"; deep].join("-")),
        (
            "mixed, in brackets",
            format!("({})", vec!["-1.0 * 2.0"; deep / 2].join(" / ")),
        ),
    ] {
        let src = controller(&format!("const A = {e};"), TABLE);
        assert!(src.len() < fuzzy_dsl::limits::MAX_SOURCE_BYTES);
        let (c, text, _) = check(src);
        assert!(c.controller.is_none(), "{what}");
        assert_eq!(
            messages(&c),
            [format!(
                "error: expression nested too deeply: more than {} operators",
                fuzzy_dsl::limits::MAX_EXPR_OPS
            )],
            "{what}"
        );
        assert!(text.contains("h.fz:2:"), "{what}: {text}");
    }
}

#[test]
fn expressions_up_to_the_limit_are_evaluated() {
    let n = fuzzy_dsl::limits::MAX_EXPR_OPS;
    // n minus signs, and a sum with n operators: 2 - 1 - 1 ... = 2 - n.
    let negs = format!("{}5.0", "-".repeat(n));
    let sum = format!("{}.0{}", n + 2, " - 1.0".repeat(n));
    let src = controller(
        &format!("const A = {negs}; const B = {sum};"),
        "rules y by x { N: L  P: H }",
    )
    .replace("L = -50.0", "L = A * 10.0")
    .replace("H = 50.0", "H = B * 25.0");
    let (c, text, _) = check(src);
    let c = c.controller.unwrap_or_else(|| panic!("{text}"));
    assert_eq!(c.outputs[0].terms[0].value, 50.0);
    assert_eq!(c.outputs[0].terms[1].value, 50.0);
}

#[test]
fn repeated_rules_give_one_warning_per_set() {
    let n = fuzzy_dsl::limits::MAX_RULES - 1;
    let rules = vec!["if x is N then y is L;"; n].join("\n") + "\nif x is P then y is H;";
    let (c, text, _) = check(controller("", &rules));
    assert!(c.controller.is_some(), "{text}");
    assert_eq!(
        messages(&c),
        [format!(
            "warning: this rule repeats an earlier one, as do {} more",
            n - 2
        )]
    );
    assert!(text.len() < 4000, "{} bytes", text.len());
}

#[test]
fn conflicting_rules_give_one_error_per_antecedent() {
    let rules = ["if x is N then y is L;", "if x is N then y is H;"]
        .repeat(500)
        .join("\n")
        + "\nif x is P then y is H;";
    let (c, text, _) = check(controller("", &rules));
    assert!(c.controller.is_none());
    let m = messages(&c);
    assert_eq!(
        m.iter().filter(|m| m.starts_with("error")).count(),
        1,
        "{m:?}"
    );
    assert!(
        text.contains("more rules with this antecedent disagree"),
        "{text}"
    );
}

#[test]
fn the_rule_limit_is_checked_before_rules_are_compared() {
    let n = fuzzy_dsl::limits::MAX_RULES + 1;
    let rules = vec!["if x is N then y is L;"; n].join("\n");
    let (c, _, _) = check(controller("", &rules));
    assert_eq!(
        messages(&c),
        [format!(
            "error: {n} rules; the limit is {}",
            fuzzy_dsl::limits::MAX_RULES
        )]
    );
}

#[test]
fn a_condition_repeated_thirty_thousand_times_is_one_error() {
    let rule = format!("if {} then y is L;", vec!["x is N"; 30_000].join(" and "));
    let (c, text, _) = check(controller("", &format!("{rule}\nif x is P then y is H;")));
    assert_eq!(
        messages(&c),
        ["error: this rule has 30000 conditions; the limit is 8"]
    );
    // The rule is on one long line, rendered once.
    assert!(text.len() < 2 * 330_000, "{} bytes", text.len());
}

#[test]
fn too_many_constants_stop_the_check_at_once() {
    let n = 40_000;
    let consts: String = (0..n).map(|k| format!("const C{k} = {k}.0;\n")).collect();
    let (c, _, dt) = check(controller(&consts, TABLE));
    assert_eq!(
        messages(&c),
        [format!(
            "error: {n} constants; the limit is {}",
            fuzzy_dsl::limits::MAX_CONSTS
        )]
    );
    assert!(dt < Duration::from_secs(10), "{dt:?}");
}

#[test]
fn a_cell_with_countless_readings_is_split_in_linear_time() {
    // Eight outputs whose terms are A, AA, ... (32 of them): a cell of 64
    // A's can be cut into eight terms in half a billion ways, and a search
    // for a cut of 63 A's and a B tries as many.
    let terms: String = (1..=32)
        .map(|k| format!("{} = {k}.0 ", "A".repeat(k)))
        .collect();
    let outs: String = (0..8)
        .map(|j| format!("output o{j}: i16 {{ {terms} }}\ndefault o{j} = 0.0;\n"))
        .collect();
    let src = format!(
        "controller h {{
    input x: i16 in -100.0 ..= 100.0 {{ N = ramp(50.0, -100.0) P = ramp(-50.0, 100.0) }}
    {outs}
    rules (o0, o1, o2, o3, o4, o5, o6, o7) by x {{ N: {}  P: {} }}
}}",
        "A".repeat(64),
        "A".repeat(63) + "B"
    );
    let (c, _, dt) = check(src);
    let m = messages(&c);
    assert_eq!(m.len(), 2, "{m:?}");
    assert!(m[0].ends_with(", and in more ways"), "{}", m[0]);
    assert!(
        m[1].contains("does not name one term of each output"),
        "{}",
        m[1]
    );
    assert!(dt < Duration::from_secs(10), "{dt:?}");
}

#[test]
fn long_names_are_refused_before_any_is_compared() {
    // Suggesting a name for a misspelt one compares them: two names of
    // 300,000 bytes would take hours.
    let a = "A".repeat(300_000);
    let src = controller(&format!("const {a} = 1.0; const B = {a}B;"), TABLE);
    let (c, text, dt) = check(src);
    assert_eq!(
        messages(&c),
        [format!(
            "error: a name of 300000 bytes; the limit is {}",
            fuzzy_dsl::limits::MAX_NAME_BYTES
        )]
    );
    assert!(text.contains("h.fz:2:11"), "{}", &text[..200]);
    assert!(dt < Duration::from_secs(10), "{dt:?}");
}

#[test]
fn errors_on_one_long_line_render_in_pieces() {
    // A thousand errors on one line that a comment pads to 900 kB: each
    // rendering used to print the whole line.
    let rules = vec!["if x is Q then y is L;"; 1000].join(" ");
    let pad = format!("/*{}*/", "x".repeat(900_000));
    let (c, text, dt) = check(controller("", &format!("{rules} {pad}")));
    assert_eq!(c.diagnostics.len(), 1000);
    assert!(text.len() < 1_000_000, "{} bytes", text.len());
    assert!(text.contains("h.fz:6:"), "{}", &text[..300]);
    assert!(dt < Duration::from_secs(10), "{dt:?}");
}

//! The FIS reader against fuzzylite 6's own reading of the same files, and
//! on malformed input.
//!
//! fuzzylite converts each example FIS to FLL (`-decimals 9`); the engine
//! read here is printed in the same FLL lines and the two are compared
//! token by token, numbers within 1e-9 (relative above 1).

use std::path::{Path, PathBuf};
use std::process::Command;

use fuzzy_dsl::engine::{Defuzzifier, Engine, SNorm, TNorm, TermKind};
use fuzzy_dsl::fis;

const EXAMPLES: &str = "/usr/share/doc/fuzzylite/examples";

/// The engine in fuzzylite's FLL lines, as the FLL writer prints them.
fn fll(e: &Engine) -> Vec<String> {
    fuzzy_dsl::fll::write(e).lines().map(String::from).collect()
}

fn same_token(a: &str, b: &str) -> bool {
    match (a.parse::<f64>(), b.parse::<f64>()) {
        (Ok(x), Ok(y)) if a != "inf" || b == "inf" => {
            (x.is_nan() && y.is_nan()) || x == y || (x - y).abs() <= 1e-9 * x.abs().max(1.0)
        }
        _ => a == b,
    }
}

fn fuzzylite_fll(fis: &Path) -> String {
    let out = std::env::temp_dir().join(format!(
        "fuzzy-dsl-fis-{}-{}.fll",
        std::process::id(),
        fis.to_string_lossy().replace('/', "_")
    ));
    let status = Command::new("fuzzylite")
        .arg("-i")
        .arg(fis)
        .args(["-if", "fis", "-of", "fll", "-decimals", "9", "-o"])
        .arg(&out)
        .status()
        .unwrap_or_else(|e| panic!("fuzzylite 6 is required for this test (`fuzzylite`): {e}"));
    assert!(status.success(), "fuzzylite failed on {}", fis.display());
    let text = std::fs::read_to_string(&out)
        .unwrap_or_else(|e| panic!("fuzzylite wrote no FLL for {}: {e}", fis.display()));
    let _ = std::fs::remove_file(&out);
    assert!(
        !text.trim().is_empty(),
        "fuzzylite wrote an empty FLL for {}",
        fis.display()
    );
    text
}

fn examples() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let entries = std::fs::read_dir(dir).unwrap_or_else(|e| {
            panic!("fuzzylite's examples are required ({}): {e}", dir.display())
        });
        for entry in entries.flatten() {
            let p = entry.path();
            if p.is_dir() {
                if p.file_name().is_some_and(|n| n != "original") {
                    walk(&p, out);
                }
            } else if p.extension().is_some_and(|x| x == "fis") {
                out.push(p);
            }
        }
    }
    let mut out = Vec::new();
    walk(Path::new(EXAMPLES), &mut out);
    out.sort();
    out
}

#[test]
fn every_example_reads_as_fuzzylite_reads_it() {
    let files = examples();
    assert_eq!(files.len(), 18, "the 18 example engines: {files:?}");
    let mut failures = Vec::new();
    for file in &files {
        let source = std::fs::read_to_string(file).expect("readable example");
        let (engine, diags) = fis::read(&source);
        let Some(engine) = engine else {
            failures.push(format!(
                "{}: not read:\n{}",
                file.display(),
                diags.render("x.fis", &source, false)
            ));
            continue;
        };
        let theirs = fuzzylite_fll(file);
        // fuzzylite keeps a rule it cannot load (`if  then …`) but never
        // fires it; the reader leaves it out with a warning.
        let mut dead = 0;
        let theirs: Vec<&str> = theirs
            .lines()
            .filter(|l| !l.trim().is_empty())
            .filter(|l| {
                let d = l.trim_start().starts_with("rule: if  then");
                dead += usize::from(d);
                !d
            })
            .collect();
        let left_out = diags
            .iter()
            .filter(|d| d.message.starts_with("this rule is left out"))
            .count();
        if diags.len() != left_out {
            failures.push(format!(
                "{}: diagnostics besides the rules left out:\n{}",
                file.display(),
                diags.render("x.fis", &source, false)
            ));
        }
        if dead != left_out {
            failures.push(format!(
                "{}: fuzzylite has {dead} rules it cannot load, the reader left out {left_out}",
                file.display()
            ));
        }
        let ours = fll(&engine);
        if ours.len() != theirs.len() {
            failures.push(format!(
                "{}: {} lines, fuzzylite {}:\n{}\n---\n{}",
                file.display(),
                ours.len(),
                theirs.len(),
                ours.join("\n"),
                theirs.join("\n")
            ));
            continue;
        }
        for (o, t) in ours.iter().zip(&theirs) {
            let (a, b): (Vec<&str>, Vec<&str>) = (
                o.split_whitespace().collect(),
                t.split_whitespace().collect(),
            );
            if a.len() != b.len() || a.iter().zip(&b).any(|(x, y)| !same_token(x, y)) {
                failures.push(format!(
                    "{}:\n  ours:      {o}\n  fuzzylite: {t}",
                    file.display()
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The reader's engine for a small engine with `rules` as its [Rules].
fn with_rules(rules: &str) -> (Option<Engine>, fuzzy_dsl::Diagnostics, String) {
    let src = format!(
        "[System]\nName='t'\nAndMethod='min'\nOrMethod='max'\nImpMethod='min'\nAggMethod='max'\n\
         DefuzzMethod='centroid'\n[Input1]\nName='a'\nRange=[0 1]\nMF1='lo':'trimf',[0 0 1]\n\
         MF2='hi':'trimf',[0 1 1]\n[Input2]\nName='b'\nRange=[0 1]\nMF1='lo':'trimf',[0 0 1]\n\
         [Output1]\nName='y'\nRange=[0 1]\nMF1='lo':'trimf',[0 0 1]\nMF2='hi':'trimf',[0 1 1]\n\
         [Rules]\n{rules}\n"
    );
    let (e, d) = fis::read(&src);
    (e, d, src)
}

#[test]
fn rule_codes_hedges_and_weights() {
    let (e, d, src) = with_rules(
        "1.01 1, 1 (0.12345) : 1\n1.05 -1, 1 (0.0004) : 2\n-1.2 0.99, 1 (0.9999995) : 1\n\
         -2.3 -0.99, 1 (2) : 1\n2.4 0, -2.2 (1e20) : 1\n1 1, 2.99 (1) : 1",
    );
    let e = e.unwrap_or_else(|| panic!("{}", d.render("t.fis", &src, false)));
    let rules: Vec<String> = fll(&e)
        .into_iter()
        .filter(|l| l.starts_with("  rule:"))
        .collect();
    assert_eq!(
        rules,
        [
            "  rule: if a is seldom lo and b is lo then y is lo with 0.123",
            "  rule: if a is somewhat lo or b is not lo then y is lo with 0",
            "  rule: if a is not very lo and b is any then y is lo",
            "  rule: if a is not extremely hi and b is not any then y is lo with 2",
            "  rule: if a is very very hi then y is not very hi with 1e20",
            "  rule: if a is lo and b is lo then y is any hi",
        ]
    );
    assert!(d.is_empty(), "{d:?}");
}

#[test]
fn rules_fuzzylite_cannot_load_are_left_out_with_a_warning() {
    for (rule, why) in [
        ("0 0, 1 (1) : 1", "no condition"),
        ("1 1, 0 (1) : 1", "no conclusion"),
        ("0.05 1, 1 (1) : 1", "hedge has no term"),
        ("1.99 1, 1 (1) : 1", "`any`"),
        ("1 1, 0.99 (1) : 1", "without a term"),
    ] {
        let (e, d, _) = with_rules(rule);
        let e = e.unwrap_or_else(|| panic!("{rule}: {d:?}"));
        assert_eq!(e.rule_count(), 0, "{rule}");
        assert_eq!(d.len(), 1, "{rule}: {d:?}");
        assert!(!d.has_errors(), "{rule}");
        assert!(d.0[0].message.contains(why), "{rule}: {}", d.0[0].message);
    }
}

/// `source` is refused, with an error whose span covers `at`.
fn refused(source: &str, at: &str, message: &str) {
    let (e, d) = fis::read(source);
    assert!(e.is_none(), "{source:?} read");
    let k = source
        .rfind(at)
        .unwrap_or_else(|| panic!("`{at}` not in the source"));
    let hit = d.iter().any(|x| {
        x.is_error()
            && x.primary.span.start <= k
            && k + at.len() <= x.primary.span.end.max(x.primary.span.start + at.len())
            && x.message.contains(message)
    });
    assert!(hit, "no error `{message}` at `{at}` in {source:?}: {d:#?}");
}

const HEAD: &str = "[System]\nName='t'\n[Input1]\nName='a'\nRange=[0 1]\nMF1='lo':'trimf',[0 0 1]\n\
                    [Output1]\nName='y'\nRange=[0 1]\nMF1='lo':'trimf',[0 0 1]\n";

#[test]
fn malformed_files_are_refused_at_the_token() {
    let cases: &[(&str, &str, &str)] = &[
        ("[System]\nColour=red\n", "Colour", "unknown key `Colour`"),
        ("[Systems]\nName=x\n", "[Systems]", "unknown section"),
        ("Name=x\n[System]\n", "Name=x", "no section"),
        (
            "[Input1]\nName=a\nRange=[0 1e400]\n",
            "1e400",
            "expected a number",
        ),
        (
            "[Input1]\nName=a\nRange=[0 abc]\n",
            "abc",
            "expected a number",
        ),
        ("[Input1]\nName=a\nRange=[0 1\n", "[0 1", "expected a range"),
        (
            "[Input1]\nName=a\nMF1='x':'wavymf',[0 1]\n",
            "wavymf",
            "`wavymf`",
        ),
        (
            "[Input1]\nName=a\nMF1='x':'trimf',[0 1]\n",
            "0 1",
            "takes 3 parameters",
        ),
        (
            "[Input1]\nName=a\nMF1='x':'gbellmf',[1 2]\n",
            "1 2",
            "takes 3 parameters",
        ),
        (
            "[Input1]\nName=a\nMF1='x':'constant',[1 2]\n",
            "1 2",
            "takes one value",
        ),
        (
            "[Input1]\nName=a\nMF1='x' 'trimf',[0 1 2]\n",
            "MF1",
            "expected a term",
        ),
        (
            "[Input1]\nName=a\nMF1='x':'trimf' [0 1 2]\n",
            "trimf",
            "expected a term",
        ),
        ("[Input1]\nRange=[0 1]\n", "[Input1]", "has no Name"),
        (
            "[Input1]\nName=a\nLockRange=1\n",
            "LockRange",
            "unknown key",
        ),
        (
            "[Input1]\nName=a\n[Input2]\nName=a\n",
            "a",
            "declared twice",
        ),
        (
            "[Input1]\nName=a\nMF1=x:trimf,[0 1 2]\nMF2=x:trimf,[0 1 2]\n",
            "MF2",
            "declared twice",
        ),
        (
            "[System]\nAndMethod='minimum'\n",
            "minimum",
            "unknown T-norm",
        ),
        ("[System]\nAggMethod='min'\n", "min", "unknown S-norm"),
        (
            "[System]\nDefuzzMethod='Centroids'\n",
            "Centroids",
            "unknown defuzzifier",
        ),
        (
            "[Output1]\nName=y\nDefault=big\n",
            "big",
            "expected a number",
        ),
    ];
    for (src, at, message) in cases {
        refused(src, at, message);
    }
    let rules: &[(&str, &str, &str)] = &[
        ("2, 1 (1) : 1", "2,", "names no term"),
        ("1, 2 (1) : 1", "2 (1)", "names no term"),
        ("-3, 1 (1) : 1", "-3", "names no term"),
        ("1e300, 1 (1) : 1", "1e300", "names no term"),
        ("nan, 1 (1) : 1", "nan", "names no term"),
        ("1.5, 1 (1) : 1", "1.5", "no hedge"),
        ("1 1, 1 (1) : 1", "1 1", "expected 1 input codes"),
        ("1, 1 1 (1) : 1", "1 1 (1)", "expected 1 output codes"),
        ("1, 1 : 1", "1 : 1", "expected 1 output codes"),
        ("1, 1 (x) : 1", "(x)", "expected a weight"),
        ("1 1 (1) : 1", "1 1 (1) : 1", "expected a rule"),
        ("1, 1 (1)", "1 (1)", "expected a rule"),
        ("1, 1 (1) : 1 : 2", "1 (1) : 1 : 2", "expected a rule"),
        ("x, 1 (1) : 1", "x,", "expected a number"),
    ];
    for (rule, at, message) in rules {
        let src = format!("{HEAD}[Rules]\n{rule}\n");
        refused(&src, at, message);
    }
    // Two conditions need a connective of 1 or 2.
    let src = "[Input1]\nName=a\nMF1=lo:trimf,[0 1 2]\n[Input2]\nName=b\nMF1=lo:trimf,[0 1 2]\n\
               [Output1]\nName=y\nMF1=lo:trimf,[0 1 2]\n[Rules]\n1 1, 1 (1) : 3\n";
    refused(src, "3", "connective");
    // And without an AndMethod (or or without an OrMethod): fuzzylite reads
    // the rule but cannot evaluate it.
    for (c, key) in [("1", "has no AndMethod"), ("2", "has no OrMethod")] {
        let src = format!(
            "[Input1]\nName=a\nMF1=lo:trimf,[0 1 2]\n[Input2]\nName=b\nMF1=lo:trimf,[0 1 2]\n\
             [Output1]\nName=y\nMF1=lo:trimf,[0 1 2]\n[Rules]\n1 1, 1 (1) : {c}\n"
        );
        refused(&src, &format!("1 1, 1 (1) : {c}"), key);
    }
    // A name fuzzylite's rule parser misreads.
    let src = "[Input1]\nName=a\nMF1=max:trimf,[0 1 2]\n[Output1]\nName=y\n\
               MF1=lo:trimf,[0 1 2]\n[Rules]\n1, 1 (1) : 1\n";
    refused(src, "1, 1", "reads as one of its functions");
}

#[test]
fn what_fuzzylite_accepts_is_read_with_its_defaults() {
    let src = "% comment\n[System]\nName=  my eng%ine # trailing\nType='sugeno'\n\
               [Input1]\nName='a b'\nMF1='t':'gaussmf',[0.2 3 0.5 9]\n\
               MF2='d':'discretemf',[0 1 2 0 0.5]\nMF3='n':'trimf',[ ]\nNumMFs=2\n\
               [Output1]\nName='y'\nDefault=inf\nLockPrevious=1.0000001\nLockRange=0.9999999\n\
               MF1='c':'constant',[7]\nMF2='l':'linear',[1 2 3]\n";
    let (e, d) = fis::read(src);
    let e = e.unwrap_or_else(|| panic!("{}", d.render("t.fis", src, false)));
    assert_eq!(e.name, "my eng%ine");
    let a = &e.inputs[0];
    assert_eq!(a.name, "ab");
    assert_eq!(a.range, (f64::NEG_INFINITY, f64::INFINITY));
    assert_eq!(a.terms[0].kind, TermKind::Gaussian { mean: 3.0, sd: 0.2 });
    assert_eq!(a.terms[0].height, 0.5);
    assert_eq!(
        a.terms[1].kind,
        TermKind::Discrete {
            points: vec![(0.0, 1.0), (2.0, 0.0)]
        }
    );
    assert_eq!(a.terms[1].height, 0.5);
    assert!(matches!(a.terms[2].kind, TermKind::Triangle { a, .. } if a.is_nan()));
    let y = &e.outputs[0];
    assert_eq!(y.default, f64::INFINITY);
    assert!(y.lock_previous && y.lock_range);
    assert_eq!((y.aggregation, y.defuzzifier), (None, None));
    assert_eq!(
        y.terms[1].kind,
        TermKind::Linear {
            coefficients: vec![1.0, 2.0, 3.0]
        }
    );
    assert!(e.blocks.is_empty());
    // Warnings: the renamed input, the extra parameter, the wrong NumMFs.
    let messages: Vec<&str> = d.iter().map(|x| x.message.as_str()).collect();
    assert!(!d.has_errors(), "{messages:?}");
    assert_eq!(d.len(), 3, "{messages:?}");
    assert!(messages.iter().any(|m| m.contains("`a b` is read as `ab`")));
    assert!(messages.iter().any(|m| m.contains("NumMFs=2")));
}

#[test]
fn methods_translate_as_fuzzylite_translates_them() {
    let read = |sys: &str| {
        let src = format!("[System]\n{sys}\n[Output1]\nName=y\n[Rules]\n");
        let (e, d) = fis::read(&src);
        e.unwrap_or_else(|| panic!("{sys}: {d:?}"))
    };
    let e = read(
        "AndMethod=prod\nOrMethod=probor\nImpMethod=einstein_product\nAggMethod=sum\nDefuzzMethod=wtaver",
    );
    let b = &e.blocks[0];
    assert_eq!(b.conjunction, Some(TNorm::AlgebraicProduct));
    assert_eq!(b.disjunction, Some(SNorm::AlgebraicSum));
    assert_eq!(b.implication, Some(TNorm::EinsteinProduct));
    assert_eq!(e.outputs[0].aggregation, Some(SNorm::UnboundedSum));
    assert!(matches!(
        e.outputs[0].defuzzifier,
        Some(Defuzzifier::WeightedAverage { .. })
    ));
    let e = read("AndMethod=NilpotentMinimum\nAggMethod=nilpotent_maximum\nDefuzzMethod=lom");
    assert_eq!(e.blocks[0].conjunction, Some(TNorm::NilpotentMinimum));
    assert_eq!(e.blocks[0].disjunction, None);
    assert_eq!(e.outputs[0].aggregation, Some(SNorm::NilpotentMaximum));
    assert_eq!(
        e.outputs[0].defuzzifier,
        Some(Defuzzifier::LargestOfMaximum { resolution: 100 })
    );
}

#[test]
fn hostile_input_gives_diagnostics_never_a_panic() {
    let mut inputs: Vec<String> = vec![
        String::new(),
        "\n\n%\n#\n//".into(),
        "\u{0}\u{1}garbage\u{7f}".into(),
        "[".into(),
        "[Rules]".into(),
        "[Rules]\n,:".into(),
        "[Rules]\n , : ".into(),
        "[Rules]\n( ) , ( ) : ( )".into(),
        "[Input1]\n=".into(),
        "[Input1]\n==\n".into(),
        "[System]\n=\n".into(),
        "[Input1]\nName=é'ü'\nMF1=é:é,é".into(),
        "[Input1]\nName=a\nMF1=:,".into(),
        "[Input1]\nName=a\nRange=[ ]".into(),
        "[Input1]\nName=a\nRange=[]".into(),
        format!("[Input1]\nName={}\n", "n".repeat(10_000)),
        format!(
            "[Input1]\nName=a\nMF1=d:discretemf,[{}]\n",
            "1 ".repeat(5000)
        ),
        format!("{HEAD}[Rules]\n{}\n", "1, 1 (1) : 1\n".repeat(2000)),
        "[Input1]\nName=a\n".repeat(20),
        format!("[Input1]\nName=a\n{}", "MF=t:trimf,[0 1 2]\n".repeat(40)),
        format!("{HEAD}[Rules]\n1e999999, -1e-999999 (1e999999) : 1\n"),
        "x".repeat(fuzzy_dsl::limits::MAX_SOURCE_BYTES + 1),
    ];
    // Every prefix of an example: truncated files.
    let example = std::fs::read_to_string(format!("{EXAMPLES}/mamdani/SimpleDimmer.fis"))
        .expect("fuzzylite's examples are required");
    for (k, _) in example.char_indices().step_by(7) {
        inputs.push(example[..k].to_string());
    }
    for src in &inputs {
        let (e, d) = fis::read(src);
        assert!(
            e.is_some() || d.has_errors(),
            "no engine and no error: {src:?}"
        );
        for x in d.iter() {
            let s = x.primary.span;
            assert!(
                s.start <= s.end && s.end <= src.len(),
                "span {s:?} in {src:?}"
            );
            let _ = x.render("t.fis", src, false);
        }
    }
    // Limits refuse clearly.
    let mfs: String = (0..40)
        .map(|i| format!("MF{i}=t{i}:trimf,[0 1 2]\n"))
        .collect();
    let big = format!("[Input1]\nName=a\n{mfs}");
    let (_, d) = fis::read(&big);
    assert!(
        d.iter().any(|x| x.message.contains("the limit is 32")),
        "{d:?}"
    );
    let many: String = (0..9).map(|i| format!("[Input{i}]\nName=a{i}\n")).collect();
    let (e, d) = fis::read(&many);
    assert!(e.is_none() && d.iter().any(|x| x.message.contains("the limit is 8")));
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2000))]

    /// Any edit of an example: an engine or an error, spans in the source.
    #[test]
    fn edited_examples_never_panic(
        which in 0usize..18,
        edits in proptest::collection::vec((0usize..4000, proptest::char::any(), 0usize..3), 1..6),
    ) {
        let files = examples();
        let mut src = std::fs::read_to_string(&files[which % files.len()]).expect("example");
        for (at, c, op) in edits {
            let k = src.floor_char_boundary(at % (src.len() + 1));
            match op {
                0 => src.insert(k, c),
                1 => {
                    if let Some(ch) = src[k..].chars().next() {
                        src.replace_range(k..k + ch.len_utf8(), "");
                    }
                }
                _ => src.insert_str(k, [",", ":", "=", "'", "[", "]", " ", "\n", "#", "-", ".9"][at % 11]),
            }
        }
        let (e, d) = fis::read(&src);
        proptest::prop_assert!(e.is_some() || d.has_errors());
        for x in d.iter() {
            let s = x.primary.span;
            proptest::prop_assert!(s.start <= s.end && s.end <= src.len());
        }
    }
}

/// Whether fuzzylite can load the rule in its FLL line (names here are
/// never keywords, so the tokens tell).
fn loadable(rule: &str) -> bool {
    let hedges = ["not", "very", "somewhat", "seldom", "extremely", "any"];
    let body = rule.trim_start().trim_start_matches("rule:").trim();
    let Some(body) = body.strip_prefix("if ") else {
        return false;
    };
    let Some((ante, cons)) = body.split_once(" then") else {
        return false;
    };
    let cons = cons.split(" with ").next().unwrap_or("");
    let group_ok = |g: &[&str], antecedent: bool| -> bool {
        if g.len() < 3 || g[1] != "is" {
            return false;
        }
        let rest = &g[2..];
        let last = rest[rest.len() - 1];
        if antecedent && let Some(k) = rest.iter().position(|t| *t == "any") {
            return k == rest.len() - 1;
        }
        !hedges.contains(&last)
    };
    let groups = |s: &str, seps: &[&str]| -> Vec<Vec<String>> {
        let mut out = vec![Vec::new()];
        for t in s.split_whitespace() {
            if seps.contains(&t) {
                out.push(Vec::new());
            } else if let Some(g) = out.last_mut() {
                g.push(t.to_string());
            }
        }
        out
    };
    let a = groups(ante, &["and", "or"]);
    let c = groups(cons, &["and"]);
    let ok = |gs: &[Vec<String>], antecedent| {
        gs.iter().all(|g| {
            let g: Vec<&str> = g.iter().map(String::as_str).collect();
            group_ok(&g, antecedent)
        })
    };
    ok(&a, true) && ok(&c, false)
}

/// Random FIS files, each read here and by fuzzylite: both refuse it, or
/// both read the same engine. fuzzylite runs at its default 3 decimals
/// (the numbers here have no more), which is also what it writes a rule's
/// weight with.
#[test]
fn generated_files_read_as_fuzzylite_reads_them() {
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = |n: usize| -> usize {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed % n as u64) as usize
    };
    let tnorms = [
        "min",
        "prod",
        "einstein_product",
        "hamacher_product",
        "bounded_difference",
        "drastic_product",
        "nilpotent_minimum",
        "Minimum",
        "",
        "max",
    ];
    let snorms = [
        "max",
        "probor",
        "sum",
        "bounded_sum",
        "normalized_sum",
        "drastic_sum",
        "einstein_sum",
        "hamacher_sum",
        "nilpotent_maximum",
        "UnboundedSum",
        "",
        "min",
    ];
    let defuzz = [
        "centroid",
        "bisector",
        "mom",
        "som",
        "lom",
        "wtaver",
        "wtsum",
        "Centroid",
        "WeightedSum",
        "",
        "foo",
    ];
    let types: [(&str, usize); 22] = [
        ("trimf", 3),
        ("trapmf", 4),
        ("gaussmf", 2),
        ("gauss2mf", 4),
        ("gbellmf", 3),
        ("pimf", 4),
        ("smf", 2),
        ("zmf", 2),
        ("sigmf", 2),
        ("dsigmf", 4),
        ("psigmf", 4),
        ("rectmf", 2),
        ("rampmf", 2),
        ("cosinemf", 2),
        ("concavemf", 2),
        ("spikemf", 2),
        ("binarymf", 2),
        ("discretemf", 4),
        ("constant", 1),
        ("linear", 3),
        ("Triangle", 3),
        ("SigmoidProduct", 4),
    ];
    let values = [
        "0", "1", "-2.5", "1e3", ".5", "nan", "inf", "3.", "0.25", "-inf", "7",
    ];
    let fracs = ["", "", "", "", ".2", ".05", ".3", ".4", ".01", ".99"];
    let weights = [
        "(1)",
        "(0.5)",
        "(0.12345)",
        "(2)",
        "(0.9999999)",
        "(0)",
        "1",
        "(x)",
    ];
    let dir = std::env::temp_dir().join(format!("fuzzy-dsl-fis-gen-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temporary directory");
    let mut failures = Vec::new();
    let (mut both_read, mut both_refused, mut unevaluable) = (0, 0, 0);
    for case in 0..400 {
        let mut s = String::new();
        if next(3) == 0 {
            s += "% a comment\n";
        }
        s += &format!("[System]\nName='case {case}'\nType='sugeno'\n");
        let pick = |k: usize, xs: &[&str]| xs[k % xs.len()].to_string();
        for (key, list) in [
            ("AndMethod", &tnorms[..]),
            ("OrMethod", &snorms[..]),
            ("ImpMethod", &tnorms[..]),
            ("AggMethod", &snorms[..]),
            ("DefuzzMethod", &defuzz[..]),
        ] {
            match next(12) {
                0 => {}
                1 => s += &format!("{key}='{}'\n", pick(next(100), list)),
                _ => s += &format!("{key}='{}'\n", pick(next(100), &list[..list.len() - 2])),
            }
        }
        let nin = 1 + next(3);
        let nout = 1 + next(2);
        s += &format!(
            "Version=6.0\nNumInputs={nin}\nNumOutputs={}\n",
            nout + next(2)
        );
        let mut nterms = Vec::new();
        for (kind, n) in [("Input", nin), ("Output", nout)] {
            for v in 0..n {
                s += &format!("[{kind}{}]\nName='{} {v}'\n", v + 1, kind.to_lowercase());
                if next(4) != 0 {
                    s += &format!(
                        "Range=[{} {}]\n",
                        pick(next(100), &values),
                        pick(next(100), &values)
                    );
                }
                if kind == "Output" && next(3) == 0 {
                    s += &format!(
                        "Default={}\nLockPrevious={}\nLockRange={}\n",
                        pick(next(100), &values),
                        next(2),
                        pick(next(100), &["1", "0", "0.9999999"])
                    );
                }
                let k = 1 + next(4);
                nterms.push(k);
                for t in 0..k {
                    let (ty, req) = types[next(types.len())];
                    let count = match next(40) {
                        0 => 0,
                        1..=4 => req + 1,
                        5 => req + 2,
                        6 => req.saturating_sub(1),
                        _ => req,
                    };
                    let ps: Vec<String> = (0..count).map(|_| pick(next(100), &values)).collect();
                    s += &format!("MF{}='t{t}':'{ty}',[{}]", t + 1, ps.join(" "));
                    s += if next(5) == 0 { " # note\n" } else { "\n" };
                }
            }
        }
        s += "[Rules]\n";
        for r in 0..next(6) {
            if r == 2 && next(3) == 0 {
                s += "[Rules]\n";
            }
            let mut codes = Vec::new();
            for (v, &k) in nterms.iter().enumerate() {
                if v == nin {
                    codes.push(",".to_string());
                }
                let code = match next(40) {
                    0..=5 => "0".to_string(),
                    6..=8 => format!("0{}", pick(next(100), &fracs)),
                    9 => format!("{}", k + 1),
                    10 => "1.5".to_string(),
                    _ => format!(
                        "{}{}{}",
                        if next(3) == 0 { "-" } else { "" },
                        1 + next(k),
                        pick(next(100), &fracs)
                    ),
                };
                codes.push(code);
            }
            s += &format!(
                "{} {} : {}\n",
                codes.join(" ").replace(" ,", ","),
                pick(next(100), &weights),
                pick(
                    next(100),
                    &["1", "2", "1", "2", "1", "2", "1", "2", "1", "2", "3", "(x)"]
                )
            );
        }
        let path = dir.join(format!("case{case}.fis"));
        std::fs::write(&path, &s).expect("temporary file");
        let out = dir.join(format!("case{case}.fll"));
        let _ = std::fs::remove_file(&out);
        Command::new("fuzzylite")
            .arg("-i")
            .arg(&path)
            .args(["-if", "fis", "-of", "fll", "-o"])
            .arg(&out)
            .output()
            .unwrap_or_else(|e| panic!("fuzzylite 6 is required for this test (`fuzzylite`): {e}"));
        let theirs = std::fs::read_to_string(&out).unwrap_or_default();
        let (engine, diags) = fis::read(&s);
        match (engine, theirs.trim().is_empty()) {
            (None, true) => both_refused += 1,
            (Some(_), true) => failures.push(format!("case {case}: read, fuzzylite refuses:\n{s}")),
            // A rule of `and` without an AndMethod (`or`, OrMethod):
            // fuzzylite converts the file but throws when it evaluates it.
            (None, false) if diags.iter().any(|d| d.message.contains("[System] has no")) => {
                let data = dir.join(format!("case{case}.in.fld"));
                std::fs::write(&data, format!("{}\n", vec!["0.5"; nin].join(" ")))
                    .expect("temporary file");
                let run = Command::new("fuzzylite")
                    .arg("-i")
                    .arg(&path)
                    .args(["-if", "fis", "-of", "fld", "-d"])
                    .arg(&data)
                    .arg("-o")
                    .arg(dir.join(format!("case{case}.out.fld")))
                    .output()
                    .expect("fuzzylite runs");
                let err = String::from_utf8_lossy(&run.stdout).into_owned()
                    + &String::from_utf8_lossy(&run.stderr);
                if err.contains("requires a conjunction operator")
                    || err.contains("requires a disjunction operator")
                {
                    unevaluable += 1;
                } else {
                    failures.push(format!(
                        "case {case}: refused for a missing method, but fuzzylite evaluates it:\n{s}\n{err}"
                    ));
                }
            }
            (None, false) => failures.push(format!(
                "case {case}: refused, fuzzylite reads it:\n{s}\n{}",
                diags.render("t.fis", &s, false)
            )),
            (Some(e), false) => {
                both_read += 1;
                let theirs: Vec<&str> = theirs
                    .lines()
                    .filter(|l| !l.trim().is_empty())
                    .filter(|l| !l.trim_start().starts_with("rule:") || loadable(l))
                    .collect();
                let ours = fll(&e);
                let same = ours.len() == theirs.len()
                    && ours.iter().zip(&theirs).all(|(o, t)| {
                        let (a, b): (Vec<&str>, Vec<&str>) = (
                            o.split_whitespace().collect(),
                            t.split_whitespace().collect(),
                        );
                        a.len() == b.len() && a.iter().zip(&b).all(|(x, y)| same_token(x, y))
                    });
                if !same {
                    failures.push(format!(
                        "case {case}:\n{s}\nours:\n{}\nfuzzylite:\n{}",
                        ours.join("\n"),
                        theirs.join("\n")
                    ));
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    eprintln!(
        "generated FIS files: {both_read} read by both, {both_refused} refused by both, \
         {unevaluable} refused that fuzzylite converts but cannot evaluate"
    );
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n\n")
    );
    // Both outcomes are exercised.
    assert!(
        both_read >= 20 && both_refused >= 20,
        "read {both_read}, refused {both_refused}"
    );
}

/// Both read `s` the same way (engine lines equal), or both refuse it.
fn agree(s: &str, dir: &Path, case: usize) -> Result<bool, String> {
    let path = dir.join(format!("lex{case}.fis"));
    std::fs::write(&path, s).expect("temporary file");
    let out = dir.join(format!("lex{case}.fll"));
    let _ = std::fs::remove_file(&out);
    Command::new("fuzzylite")
        .arg("-i")
        .arg(&path)
        .args(["-if", "fis", "-of", "fll", "-o"])
        .arg(&out)
        .output()
        .unwrap_or_else(|e| panic!("fuzzylite 6 is required for this test (`fuzzylite`): {e}"));
    let theirs = std::fs::read_to_string(&out).unwrap_or_default();
    let (engine, diags) = fis::read(s);
    match (engine, theirs.trim().is_empty()) {
        (None, true) => Ok(false),
        (Some(_), true) => Err(format!("read, fuzzylite refuses:\n{s}")),
        (None, false) => Err(format!(
            "refused, fuzzylite reads it:\n{s}\n{}",
            diags.render("t.fis", s, false)
        )),
        (Some(e), false) => {
            let theirs: Vec<&str> = theirs
                .lines()
                .filter(|l| !l.trim().is_empty())
                .filter(|l| !l.trim_start().starts_with("rule:") || loadable(l))
                .collect();
            let ours = fll(&e);
            let same = ours.len() == theirs.len()
                && ours.iter().zip(&theirs).all(|(o, t)| {
                    let (a, b): (Vec<&str>, Vec<&str>) = (
                        o.split_whitespace().collect(),
                        t.split_whitespace().collect(),
                    );
                    a.len() == b.len() && a.iter().zip(&b).all(|(x, y)| same_token(x, y))
                });
            if same {
                Ok(true)
            } else {
                Err(format!(
                    "{s}\nours:\n{}\nfuzzylite:\n{}",
                    ours.join("\n"),
                    theirs.join("\n")
                ))
            }
        }
    }
}

/// An example's lines with lexical variations (spaces, comments, brackets,
/// quotes, `=`, line ends): both refuse it, or both read the same engine.
#[test]
fn lexical_variations_read_as_fuzzylite_reads_them() {
    let base = std::fs::read_to_string(format!("{EXAMPLES}/hybrid/tipper.fis"))
        .expect("fuzzylite's examples are required");
    let lines: Vec<&str> = base.lines().collect();
    let mut seed: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = |n: usize| -> usize {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed % n as u64) as usize
    };
    let dir = std::env::temp_dir().join(format!("fuzzy-dsl-fis-lex-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temporary directory");
    let mut failures = Vec::new();
    let (mut read, mut refused) = (0, 0);
    for case in 0..300 {
        let mut ls: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
        for _ in 0..1 + next(3) {
            let k = next(ls.len());
            let l = ls[k].clone();
            ls[k] = match next(22) {
                0 => format!("  {l}  "),
                1 => format!("{l}\r"),
                2 => format!("{l} # comment"),
                3 => format!("{l} // comment"),
                4 => format!("{l} % not a comment"),
                5 => l.replace('=', " = "),
                6 => l.replace('=', "=="),
                7 => l.replace(' ', "  "),
                8 => l.replace(' ', "\t"),
                9 => l.replace('\'', ""),
                10 => l.replace('[', "[["),
                11 => l.replace(']', ""),
                12 => l.replace(',', " , "),
                13 => l.replace(':', " : "),
                14 => l.replace("(1.000)", "((1))"),
                15 => l.replace("(1.000)", "1"),
                16 => l.replace(".000", ""),
                17 => l.replace("Name=", "Name= x"),
                18 => format!("% {l}"),
                19 => l.replace("'mamdani'", "'nonsense'"),
                20 => l.replace('1', "-1"),
                _ => l.replace("0.000", "+0.0e0"),
            };
        }
        if next(8) == 0 {
            let k = next(ls.len());
            ls.insert(
                k,
                ["[Rules]", "", "%%", "#", "[Inputs]", "x"][next(6)].to_string(),
            );
        }
        let s = ls.join("\n") + "\n";
        match agree(&s, &dir, case) {
            Ok(true) => read += 1,
            Ok(false) => refused += 1,
            Err(e) => failures.push(format!("case {case}: {e}")),
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    eprintln!("lexical variations: {read} read by both, {refused} refused by both");
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n\n")
    );
    assert!(
        read >= 30 && refused >= 30,
        "read {read}, refused {refused}"
    );
}

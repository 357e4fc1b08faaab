//! The FLL reader and the engine interpreter held to fuzzylite 6: its 18
//! example engines against the reference data shipped with them, and small
//! engines written here against the `fuzzylite` command.

use std::path::{Path, PathBuf};
use std::process::Command;

use fuzzy_dsl::engine::Engine;

const EXAMPLES: &str = "/usr/share/doc/fuzzylite/examples";

const INSTALL: &str = "install Debian's fuzzylite (apt-get install fuzzylite libfuzzylite-dev)";

/// Every `X.fll` under the examples directory (not `original/`), sorted.
fn example_engines() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let entries = std::fs::read_dir(dir)
            .unwrap_or_else(|e| panic!("cannot read {}: {e}; {INSTALL}", dir.display()));
        for entry in entries {
            let path = entry.unwrap().path();
            if path.is_dir() {
                if path.file_name().is_some_and(|n| n != "original") {
                    walk(&path, out);
                }
            } else if path.extension().is_some_and(|e| e == "fll") {
                out.push(path);
            }
        }
    }
    let root = Path::new(EXAMPLES);
    assert!(
        root.is_dir(),
        "fuzzylite's examples are not at {EXAMPLES}; {INSTALL}"
    );
    let mut out = Vec::new();
    walk(root, &mut out);
    out.sort();
    out
}

/// An FLD file: the header's names and the rows of numbers.
struct Fld {
    names: Vec<String>,
    rows: Vec<Vec<f64>>,
}

fn parse_fld(text: &str) -> Fld {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header = lines.next().expect("an FLD file starts with a header");
    let names = header
        .trim_start_matches('#')
        .split_whitespace()
        .map(str::to_string)
        .collect::<Vec<_>>();
    let rows = lines
        .map(|l| {
            let row: Vec<f64> = l
                .split_whitespace()
                .map(|w| match w {
                    "nan" | "-nan" => f64::NAN,
                    "inf" => f64::INFINITY,
                    "-inf" => f64::NEG_INFINITY,
                    _ => w
                        .parse()
                        .unwrap_or_else(|e| panic!("bad FLD number `{w}`: {e}")),
                })
                .collect();
            assert_eq!(row.len(), names.len(), "FLD row `{l}` has the wrong width");
            row
        })
        .collect();
    Fld { names, rows }
}

fn read_engine(path: &Path) -> Engine {
    let source = std::fs::read_to_string(path).unwrap();
    let (engine, diags) = fuzzy_dsl::fll::read(&source);
    let file = path.display().to_string();
    assert!(
        !diags.has_errors(),
        "{file} does not read:\n{}",
        diags.render(&file, &source, false)
    );
    engine.unwrap_or_else(|| panic!("{file}: no engine"))
}

/// Whether `got` is fuzzylite's `want`: NaN exactly where it is NaN, else
/// within 1e-6 relative (absolute below 1).
fn close(got: f64, want: f64) -> bool {
    if want.is_nan() || got.is_nan() {
        return want.is_nan() && got.is_nan();
    }
    if want.is_infinite() {
        return got == want;
    }
    (got - want).abs() <= 1e-6 * want.abs().max(1.0)
}

/// Evaluates `engine` at each row of `fld` (inputs by name), state carried
/// across rows; the largest difference and every mismatch.
fn compare(label: &str, engine: &Engine, fld: &Fld) -> (f64, Vec<String>) {
    let col = |name: &str| {
        fld.names
            .iter()
            .position(|n| n == name)
            .unwrap_or_else(|| panic!("{label}: no column `{name}`"))
    };
    let ins: Vec<usize> = engine.inputs.iter().map(|v| col(&v.name)).collect();
    let outs: Vec<usize> = engine.outputs.iter().map(|v| col(&v.name)).collect();
    let mut state = engine.state();
    let mut max_diff: f64 = 0.0;
    let mut failures = Vec::new();
    for (r, row) in fld.rows.iter().enumerate() {
        let x: Vec<f64> = ins.iter().map(|&k| row[k]).collect();
        let y = engine.eval(&mut state, &x);
        for (o, &k) in outs.iter().enumerate() {
            let (got, want) = (y[o], row[k]);
            if !got.is_nan() && !want.is_nan() && want.is_finite() {
                max_diff = max_diff.max((got - want).abs());
            }
            if !close(got, want) {
                failures.push(format!(
                    "{label} row {} {:?}: {} = {got}, fuzzylite {want}",
                    r + 1,
                    x,
                    engine.outputs[o].name
                ));
            }
        }
    }
    (max_diff, failures)
}

#[test]
fn the_examples_match_fuzzylites_reference_data() {
    let engines = example_engines();
    assert_eq!(
        engines.len(),
        18,
        "expected fuzzylite 6's 18 example engines, found {}: {engines:?}",
        engines.len()
    );
    let mut failures = Vec::new();
    for path in &engines {
        let engine = read_engine(path);
        let fld_path = path.with_extension("fld");
        let fld = parse_fld(&std::fs::read_to_string(&fld_path).unwrap());
        let label = path.strip_prefix(EXAMPLES).unwrap().display().to_string();
        assert!(!fld.rows.is_empty(), "{label}: no reference rows");
        let (max_diff, f) = compare(&label, &engine, &fld);
        println!(
            "{label:48} rows {:5}  max diff {max_diff:.3e}  mismatches {}",
            fld.rows.len(),
            f.len()
        );
        failures.extend(f.into_iter().take(5));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The `fuzzylite` command, after checking it is fuzzylite 6.
fn fuzzylite() -> &'static str {
    let out = Command::new("fuzzylite")
        .arg("--help")
        .output()
        .unwrap_or_else(|e| panic!("running `fuzzylite --help` failed: {e}; {INSTALL}"));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("version: 6."),
        "`fuzzylite --help` does not say `version: 6.`; {INSTALL}:\n{text}"
    );
    "fuzzylite"
}

/// Has fuzzylite evaluate `fll` at `rows` (columns named by the inputs);
/// the FLD it writes.
fn fuzzylite_eval(name: &str, fll: &str, inputs: &[&str], rows: &[Vec<f64>]) -> Fld {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzzylite_fll");
    std::fs::create_dir_all(&dir).unwrap();
    let fll_path = dir.join(format!("{name}.fll"));
    let data_path = dir.join(format!("{name}.in.fld"));
    let out_path = dir.join(format!("{name}.out.fld"));
    std::fs::write(&fll_path, fll).unwrap();
    let mut data = inputs.join(" ");
    data.push('\n');
    for r in rows {
        let line: Vec<String> = r
            .iter()
            .map(|x| {
                if x.is_nan() {
                    "nan".to_string()
                } else {
                    format!("{x:.17e}")
                }
            })
            .collect();
        data.push_str(&line.join(" "));
        data.push('\n');
    }
    std::fs::write(&data_path, data).unwrap();
    let _ = std::fs::remove_file(&out_path);
    let out = Command::new(fuzzylite())
        .args(["-i"])
        .arg(&fll_path)
        .args(["-of", "fld", "-d"])
        .arg(&data_path)
        .arg("-o")
        .arg(&out_path)
        .args(["-decimals", "12"])
        .output()
        .unwrap_or_else(|e| panic!("running fuzzylite failed: {e}; {INSTALL}"));
    let text = std::fs::read_to_string(&out_path).unwrap_or_default();
    assert!(
        !text.trim().is_empty(),
        "fuzzylite wrote nothing for {name}:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    parse_fld(&text)
}

/// Reads `fll` here and has fuzzylite evaluate it at `rows`; asserts the
/// two agree on every output.
fn peer(name: &str, fll: &str, rows: &[Vec<f64>]) -> usize {
    let (engine, diags) = fuzzy_dsl::fll::read(fll);
    assert!(
        !diags.has_errors(),
        "{name} does not read:\n{}",
        diags.render(name, fll, false)
    );
    let engine = engine.unwrap();
    let inputs: Vec<&str> = engine.inputs.iter().map(|v| v.name.as_str()).collect();
    let fld = fuzzylite_eval(name, fll, &inputs, rows);
    assert_eq!(fld.rows.len(), rows.len(), "{name}: fuzzylite's row count");
    let (max_diff, failures) = compare(name, &engine, &fld);
    println!("{name:24} rows {:5}  max diff {max_diff:.3e}", rows.len());
    assert!(
        failures.is_empty(),
        "{}",
        failures
            .iter()
            .take(20)
            .cloned()
            .collect::<Vec<_>>()
            .join("\n")
    );
    fld.rows.len()
}

/// Degrees from 0 to 1, the ends, fuzzylite's tolerance either side of
/// them and of 0.5, and NaN.
fn degrees() -> Vec<f64> {
    let mut v: Vec<f64> = (0..=20).map(|i| i as f64 / 20.0).collect();
    v.extend([
        1e-7,
        2e-6,
        0.5 - 1e-7,
        0.5 + 1e-7,
        1.0 - 1e-7,
        0.3333,
        0.7777,
    ]);
    v
}

fn pairs() -> Vec<Vec<f64>> {
    let d = degrees();
    d.iter()
        .flat_map(|&a| d.iter().map(move |&b| vec![a, b]))
        .collect()
}

/// Two inputs whose term `id` is the identity on [0, 1].
const TWO_DEGREES: &str = "\
InputVariable: a
  enabled: true
  range: 0.000 1.000
  lock-range: false
  term: id Ramp 0.000 1.000
InputVariable: b
  enabled: true
  range: 0.000 1.000
  lock-range: false
  term: id Ramp 0.000 1.000
OutputVariable: y
  enabled: true
  range: 0.000 1.000
  lock-range: false
  aggregation: none
  defuzzifier: WeightedSum TakagiSugeno
  default: -1.000
  lock-previous: false
  term: one Constant 1.000
";

#[test]
fn t_norms_match_fuzzylite() {
    for t in fuzzy_dsl::engine::TNorm::ALL {
        let fll = format!(
            "Engine: t\n{TWO_DEGREES}RuleBlock: \n  enabled: true\n  conjunction: {}\n  \
             disjunction: none\n  implication: none\n  activation: General\n  \
             rule: if a is id and b is id then y is one\n",
            t.name()
        );
        peer(&format!("tnorm_{}", t.name()), &fll, &pairs());
    }
}

#[test]
fn s_norms_match_fuzzylite() {
    for s in fuzzy_dsl::engine::SNorm::ALL {
        let fll = format!(
            "Engine: s\n{TWO_DEGREES}RuleBlock: \n  enabled: true\n  conjunction: none\n  \
             disjunction: {}\n  implication: none\n  activation: General\n  \
             rule: if a is id or b is id then y is one\n",
            s.name()
        );
        peer(&format!("snorm_{}", s.name()), &fll, &pairs());
    }
}

#[test]
fn aggregations_match_fuzzylite() {
    // The second block reads the first's fuzzy set of `m` for `t`: the
    // aggregation of the two degrees it was activated with.
    for s in fuzzy_dsl::engine::SNorm::ALL
        .iter()
        .map(|s| s.name())
        .chain(["none"])
    {
        let fll = format!(
            "Engine: agg\n{TWO_DEGREES}OutputVariable: m\n  enabled: true\n  range: 0 1\n  \
             lock-range: false\n  aggregation: {s}\n  defuzzifier: WeightedSum TakagiSugeno\n  \
             default: -2\n  lock-previous: false\n  term: t Constant 1\n\
             RuleBlock: first\n  enabled: true\n  conjunction: none\n  disjunction: none\n  \
             implication: none\n  activation: General\n  rule: if a is id then m is t\n  \
             rule: if b is id then m is t\n\
             RuleBlock: second\n  enabled: true\n  conjunction: none\n  disjunction: none\n  \
             implication: none\n  activation: General\n  rule: if m is t then y is one\n"
        );
        peer(&format!("aggregation_{s}"), &fll, &pairs());
    }
}

#[test]
fn hedges_match_fuzzylite() {
    let rows: Vec<Vec<f64>> = degrees().into_iter().map(|a| vec![a, 0.0]).collect();
    for hedges in [
        "not",
        "very",
        "somewhat",
        "seldom",
        "extremely",
        "any",
        "not very",
        "very not",
        "seldom extremely",
        "not any",
    ] {
        let fll = format!(
            "Engine: h\n{TWO_DEGREES}RuleBlock: \n  enabled: true\n  conjunction: none\n  \
             disjunction: none\n  implication: none\n  activation: General\n  \
             rule: if a is {hedges}{} then y is one\n",
            if hedges.ends_with("any") { "" } else { " id" }
        );
        peer(&format!("hedge_{}", hedges.replace(' ', "_")), &fll, &rows);
    }
}

/// Every shape, with and without a height, on one input.
const SHAPES: &[&str] = &[
    "Triangle 0.2 0.5 0.8",
    "Triangle 0.2 0.2 0.8 0.5",
    "Trapezoid 0.1 0.3 0.6 0.9",
    "Trapezoid 0.1 0.1 0.6 0.6 0.7",
    "Rectangle 0.3 0.7",
    "Ramp 0.2 0.8",
    "Ramp 0.8 0.2 0.9",
    "Discrete 0.0 0.0 0.25 1.0 0.5 0.5 0.75 1.0 1.0 0.0",
    "Discrete 0.1 0.2 0.9 0.8 0.5",
    "Gaussian 0.5 0.2",
    "GaussianProduct 0.4 0.1 0.6 0.2",
    "GaussianProduct 0.6 0.1 0.4 0.2",
    "Bell 0.5 0.2 3.0",
    "PiShape 0.1 0.4 0.6 0.9",
    "SShape 0.2 0.8",
    "ZShape 0.2 0.8 0.75",
    "Sigmoid 0.5 20.0",
    "Sigmoid 0.5 -10.0",
    "SigmoidDifference 0.25 20.0 30.0 0.75",
    "SigmoidProduct 0.25 20.0 -30.0 0.75",
    "Cosine 0.5 0.6",
    "Concave 0.4 0.6",
    "Concave 0.6 0.4",
    "Spike 0.5 0.3",
    "Binary 0.5 1.0",
    "Binary 0.5 -1.0",
    "Triangle -inf 0.2 0.6",
    "Triangle 0.4 0.8 inf",
    "Trapezoid -inf -inf 0.3 0.6",
    "Trapezoid 0.4 0.7 inf inf",
    "Ramp 0.5 0.5",
    "Rectangle 0.5 0.5",
    "Discrete 0.5 0.7",
];

#[test]
fn terms_match_fuzzylite() {
    let mut rows: Vec<Vec<f64>> = (-5..=105).map(|i| vec![i as f64 / 100.0]).collect();
    rows.extend([0.1, 0.2, 0.25, 0.3, 0.4, 0.5, 0.6, 0.7, 0.75, 0.8, 0.9].map(|x| vec![x]));
    rows.push(vec![f64::NAN]);
    for (k, shape) in SHAPES.iter().enumerate() {
        let fll = format!(
            "Engine: term\nInputVariable: x\n  enabled: true\n  range: 0 1\n  lock-range: false\n  \
             term: t {shape}\nOutputVariable: y\n  enabled: true\n  range: 0 1\n  \
             lock-range: false\n  aggregation: none\n  defuzzifier: WeightedSum TakagiSugeno\n  \
             default: -1\n  lock-previous: false\n  term: one Constant 1\n\
             RuleBlock: \n  enabled: true\n  conjunction: none\n  disjunction: none\n  \
             implication: none\n  activation: General\n  rule: if x is t then y is one\n"
        );
        peer(&format!("term_{k}"), &fll, &rows);
    }
}

/// A Mamdani output of every integral defuzzifier and a Tsukamoto one, on
/// two inputs, with hedged conclusions, weights and both locks.
#[test]
fn defuzzifiers_and_locks_match_fuzzylite() {
    for defuzzifier in [
        "Centroid 100",
        "Bisector 100",
        "MeanOfMaximum 100",
        "SmallestOfMaximum 77",
        "LargestOfMaximum 100",
        "Centroid",
    ] {
        let fll = format!(
            "Engine: d\n{TWO_DEGREES}OutputVariable: m\n  enabled: true\n  range: 0 1\n  \
             lock-range: true\n  aggregation: AlgebraicSum\n  defuzzifier: {defuzzifier}\n  \
             default: 0.25\n  lock-previous: true\n  term: lo Triangle 0 0.2 0.5\n  \
             term: hi Trapezoid 0.3 0.6 0.8 1.2 0.8\n  term: far Triangle 2 3 4\n\
             RuleBlock: \n  enabled: true\n  conjunction: AlgebraicProduct\n  \
             disjunction: Maximum\n  implication: Minimum\n  activation: General\n  \
             rule: if a is id and b is not id then m is lo\n  \
             rule: if a is very id or b is id then m is very hi with 0.8\n  \
             rule: if a is extremely id and b is extremely id then m is far and y is one\n"
        );
        peer(
            &format!("defuzzifier_{}", defuzzifier.replace(' ', "_")),
            &fll,
            &pairs(),
        );
    }
}

#[test]
fn tsukamoto_and_sugeno_match_fuzzylite() {
    let fll = "Engine: ts
InputVariable: a
  enabled: true
  range: 0 1
  lock-range: true
  term: lo Ramp 0.6 0.0
  term: hi Ramp 0.4 1.0
InputVariable: b
  enabled: true
  range: -1 1
  lock-range: false
  term: neg Triangle -1 -0.5 0.2
  term: pos Triangle -0.2 0.5 1
OutputVariable: tsuk
  enabled: true
  range: 0 1
  lock-range: false
  aggregation: none
  defuzzifier: WeightedAverage Tsukamoto
  default: nan
  lock-previous: false
  term: r Ramp 0.1 0.9
  term: s Sigmoid 0.5 12
  term: ss SShape 0.2 0.8
  term: zs ZShape 0.2 0.8
  term: cv Concave 0.3 0.7
OutputVariable: sug
  enabled: true
  range: -10 10
  lock-range: true
  aggregation: none
  defuzzifier: WeightedSum Automatic
  default: 3
  lock-previous: false
  term: c Constant 2.5
  term: l Linear 1.5 -2.0 0.25
  term: l2 Linear 3.0
RuleBlock: 
  enabled: true
  conjunction: Minimum
  disjunction: Maximum
  implication: none
  activation: General
  rule: if a is lo and b is neg then tsuk is r and sug is c
  rule: if a is hi and b is neg then tsuk is s and sug is l
  rule: if a is lo and b is pos then tsuk is ss and sug is l2 with 0.5
  rule: if a is hi and b is pos then tsuk is zs
  rule: if a is somewhat hi then tsuk is cv
";
    let mut rows = Vec::new();
    for i in -2..=12 {
        for j in -6..=6 {
            rows.push(vec![i as f64 / 10.0, j as f64 / 6.0]);
        }
    }
    peer("tsukamoto_sugeno", fll, &rows);
}

#[test]
fn malformed_fll_gives_diagnostics() {
    let good = std::fs::read_to_string(Path::new(EXAMPLES).join("hybrid/tipper.fll"))
        .unwrap_or_else(|e| panic!("cannot read the tipper example: {e}; {INSTALL}"));
    let cases: Vec<(String, &str)> = vec![
        (good.replace("Trapezoid", "Trapezium"), "unknown term class"),
        (
            good.replace("range: 0.000 10.000", "range: 0.000 1O"),
            "expected the range's maximum",
        ),
        (good.replace("range: 0.000 10.000\n", ""), "has no range"),
        (
            good.replace("conjunction: AlgebraicProduct", "conjunction: Product"),
            "unknown T-norm",
        ),
        (
            good.replace("disjunction: AlgebraicSum", "disjunction: Sum"),
            "unknown S-norm",
        ),
        (
            good.replace("activation: General", "activation: Highest"),
            "`Highest` is not supported",
        ),
        (
            good.replace("service is poor", "service is awful"),
            "has no term `awful`",
        ),
        (
            good.replace("service is poor", "servise is poor"),
            "unknown variable `servise`",
        ),
        (
            good.replace("service is poor", "service is very very poor"),
            "",
        ),
        (
            good.replace("service is poor", "service is rather poor"),
            "has no term `rather`",
        ),
        (
            good.replace("defuzzifier: Centroid 100", "defuzzifier: Middle 100"),
            "unknown defuzzifier",
        ),
        (
            good.replace("defuzzifier: Centroid 100", "defuzzifier: Centroid 1e12"),
            "resolution",
        ),
        (
            good.replace("lock-range: false", "lock-range: maybe"),
            "expected `true` or `false`",
        ),
        (good.replace(" then ", " than "), "expected `then`"),
        (
            good.replace("enabled: true", "enabled"),
            "expected `key: value`",
        ),
        (
            format!("{good}\n  rule: if service is good then mTip is generous with\n"),
            "weight",
        ),
        (
            format!("{good}\n  rule: if (service is good then mTip is generous\n"),
            "expected `)`",
        ),
        (
            format!("{good}\n  rule: if service is good then food is rancid\n"),
            "unknown output",
        ),
        (format!("{good}\n  unknown: 3\n"), "unknown property"),
        (
            format!("{good}\nOutputVariable: mTip\n"),
            "a second variable",
        ),
    ];
    for (k, (src, expect)) in cases.iter().enumerate() {
        let (engine, diags) = fuzzy_dsl::fll::read(src);
        let text = diags.render("case.fll", src, false);
        if expect.is_empty() {
            assert!(!diags.has_errors(), "case {k} should read:\n{text}");
            continue;
        }
        assert!(engine.is_none(), "case {k} ({expect}) read an engine");
        assert!(
            diags.iter().any(|d| d.is_error() && text.contains(expect)),
            "case {k}: expected a diagnostic containing `{expect}`, got:\n{text}"
        );
        for d in diags.iter() {
            assert!(d.primary.span.end <= src.len() && d.primary.span.start <= d.primary.span.end);
        }
    }
    // Every prefix of a good file, cut at any byte (on a char boundary):
    // diagnostics or an engine, never a panic.
    for cut in 0..good.len() {
        if good.is_char_boundary(cut) {
            let _ = fuzzy_dsl::fll::read(&good[..cut]);
        }
    }
    // A formula names only the variables declared before its own.
    let later = "Engine: e\nInputVariable: x\n  range: 0 1\n  term: t Ramp 0 1\n\
        OutputVariable: y\n  range: 0 1\n  defuzzifier: WeightedAverage\n  \
        term: f Function z + x\nOutputVariable: z\n  range: 0 1\n  \
        defuzzifier: WeightedAverage\n  term: c Constant 1\n";
    let (e, d) = fuzzy_dsl::fll::read(later);
    let text = d.render("later.fll", later, false);
    assert!(e.is_none() && text.contains("`z` is not"), "{text}");
    // Many errors are reported, up to a bound.
    let junk = "nonsense\n".repeat(10_000);
    let (e, d) = fuzzy_dsl::fll::read(&junk);
    assert!(e.is_none() && d.len() == fuzzy_dsl::fll::MAX_DIAGNOSTICS + 1);
    assert!(
        d.iter()
            .any(|d| d.message.contains("more errors not shown"))
    );
    // Huge inputs are refused by the limits.
    let big = "#".repeat(fuzzy_dsl::limits::MAX_SOURCE_BYTES + 1);
    let (e, d) = fuzzy_dsl::fll::read(&big);
    assert!(e.is_none() && d.has_errors());
    let many_inputs: String = (0..20)
        .map(|i| format!("InputVariable: x{i}\n  range: 0 1\n"))
        .collect();
    let (e, d) = fuzzy_dsl::fll::read(&format!("Engine: e\n{many_inputs}"));
    assert!(e.is_none() && d.iter().any(|d| d.message.contains("more than 8 inputs")));
    let long = format!(
        "Engine: e\nInputVariable: {}\n  range: 0 1\n",
        "x".repeat(100)
    );
    let (e, d) = fuzzy_dsl::fll::read(&long);
    assert!(e.is_none() && d.iter().any(|d| d.message.contains("name is 100 bytes")));
    let deep = format!(
        "Engine: e\nInputVariable: x\n  range: 0 1\n  term: t Ramp 0 1\nOutputVariable: y\n  \
         range: 0 1\n  term: u Constant 1\nRuleBlock: \n  rule: if {}x is t{} then y is u\n",
        "(".repeat(100),
        ")".repeat(100)
    );
    let (e, d) = fuzzy_dsl::fll::read(&deep);
    assert!(e.is_none() && d.iter().any(|d| d.message.contains("nested")));
    let chain = format!(
        "Engine: e\nInputVariable: x\n  range: 0 1\n  term: t Ramp 0 1\nOutputVariable: y\n  \
         range: 0 1\n  term: u Constant 1\nRuleBlock: \n  conjunction: Minimum\n  \
         rule: if x is t{} then y is u\n",
        " and x is t".repeat(10_000)
    );
    let (e, d) = fuzzy_dsl::fll::read(&chain);
    assert!(e.is_none() && d.iter().any(|d| d.message.contains("more than the 256")));
}

/// A rule's hedged conclusion, disabled parts, a defuzzified NaN, both
/// locks and `activation: none`, against fuzzylite.
#[test]
fn edge_cases_match_fuzzylite() {
    let fll = "Engine: edges
InputVariable: a
  enabled: true
  range: 0 1
  lock-range: true
  term: id Ramp 0 1
InputVariable: off
  enabled: false
  range: 0 1
  lock-range: false
  term: id Ramp 0 1
OutputVariable: first
  enabled: true
  range: 0 1
  lock-range: false
  aggregation: none
  defuzzifier: WeightedSum TakagiSugeno
  default: -1
  lock-previous: false
  term: one Constant 1
OutputVariable: second
  enabled: true
  range: 0 1
  lock-range: false
  aggregation: none
  defuzzifier: WeightedSum TakagiSugeno
  default: -1
  lock-previous: false
  term: one Constant 1
OutputVariable: outside
  enabled: true
  range: 0 1
  lock-range: false
  aggregation: Maximum
  defuzzifier: Centroid 50
  default: 0.125
  lock-previous: true
  term: far Triangle 2 3 4
  term: near Triangle 0 0.5 1
OutputVariable: nowhere
  enabled: true
  range: 0 1
  lock-range: false
  aggregation: Maximum
  defuzzifier: Bisector 50
  default: 0.125
  lock-previous: false
  term: far Triangle 2 3 4
OutputVariable: nowhere_kept
  enabled: true
  range: 0 1
  lock-range: true
  aggregation: Maximum
  defuzzifier: MeanOfMaximum 50
  default: 0.125
  lock-previous: true
  term: far Triangle 2 3 4
OutputVariable: locked
  enabled: true
  range: 0.2 0.6
  lock-range: true
  aggregation: Maximum
  defuzzifier: LargestOfMaximum 50
  default: 5
  lock-previous: true
  term: near Triangle 0.5 0.9 1.0
OutputVariable: disabled
  enabled: false
  range: 0 1
  lock-range: false
  aggregation: Maximum
  defuzzifier: Centroid 50
  default: 0.5
  lock-previous: false
  term: near Triangle 0 0.5 1
RuleBlock: first
  enabled: true
  conjunction: Minimum
  disjunction: Maximum
  implication: Minimum
  activation: none
  rule: if a is id then first is very one and second is one
  rule: if a is somewhat id and off is not id then outside is far
  rule: if a is not id then outside is near and locked is near
  rule: if a is id then disabled is near
  rule: if a is somewhat id then nowhere is far and nowhere_kept is far
RuleBlock: disabled
  enabled: false
  conjunction: none
  disjunction: none
  implication: Minimum
  activation: General
  rule: if a is id then outside is near
";
    let mut rows = Vec::new();
    for i in [
        0.0,
        0.3,
        1.0,
        0.9,
        f64::NAN,
        0.2,
        0.0,
        1.2,
        0.05,
        -0.5,
        0.95,
    ] {
        rows.push(vec![i, 0.5]);
    }
    peer("edges", fll, &rows);
}

/// Function terms on an input and on an output (reading the outputs
/// declared, so defuzzified, before it), Linear with more coefficients than
/// inputs, and a non-monotonic term under Tsukamoto, against fuzzylite.
#[test]
fn value_terms_match_fuzzylite() {
    let fll = "Engine: values
InputVariable: a
  enabled: true
  range: -1 2
  lock-range: false
  term: f Function 1 / (1 + (x - 0.5) ^ 2)
  term: g Function max(0, min(1, x * x - 0.25))
InputVariable: b
  enabled: true
  range: 0 1
  lock-range: true
  term: id Ramp 0 1
OutputVariable: lin
  enabled: true
  range: -5 5
  lock-range: false
  aggregation: none
  defuzzifier: WeightedAverage TakagiSugeno
  default: 0.5
  lock-previous: false
  term: l Linear 2.0 -1.0 7.0 0.25
  term: l1 Linear 3.0
OutputVariable: late
  enabled: true
  range: -5 5
  lock-range: false
  aggregation: none
  defuzzifier: WeightedSum Tsukamoto
  default: -3
  lock-previous: true
  term: tri Triangle 0 0.5 1
  term: r Ramp 1 0
OutputVariable: reads
  enabled: true
  range: -5 5
  lock-range: false
  aggregation: none
  defuzzifier: WeightedAverage Automatic
  default: nan
  lock-previous: false
  term: reads_late Function late * lin + x
RuleBlock: 
  enabled: true
  conjunction: AlgebraicProduct
  disjunction: AlgebraicSum
  implication: none
  activation: General
  rule: if a is f then reads is reads_late and lin is l
  rule: if a is g or b is very id then lin is l1 and late is tri with 0.7
  rule: if a is f and b is id then late is r
";
    let mut rows = Vec::new();
    for i in -4..=8 {
        for j in [-0.5, 0.0, 0.25, 0.5, 1.0, 1.5] {
            rows.push(vec![i as f64 / 4.0, j]);
        }
    }
    peer("value_terms", fll, &rows);
}

/// A small deterministic generator for the mutation test.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 >> 33
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Every example, mutated many ways (bytes cut, lines doubled or dropped,
/// words swapped for others or for junk): reading never panics, every span
/// lies in the source, and an engine that reads evaluates.
#[test]
fn mutated_examples_never_panic() {
    const JUNK: &[&str] = &[
        "",
        "nan",
        "-inf",
        "1e308",
        "-0",
        "(",
        ")",
        "((",
        "is",
        "and",
        "or",
        "then",
        "with",
        "any",
        "very",
        ":",
        "#",
        "é",
        "\u{1F600}",
        "Function",
        "Discrete",
        "none",
        "1 2 3 4 5",
        "0.0.0",
        "--1",
    ];
    let mut rng = Lcg(12);
    let mut read_ok = 0;
    let mut total = 0;
    for path in example_engines() {
        let good = std::fs::read_to_string(&path).unwrap();
        let words: Vec<&str> = good.split_whitespace().collect();
        for _ in 0..150 {
            let mut src = good.clone();
            for _ in 0..1 + rng.below(3) {
                let lines: Vec<&str> = src.lines().collect();
                src = match rng.below(5) {
                    0 => {
                        let a = src.floor_char_boundary(rng.below(src.len()));
                        let b = src.floor_char_boundary((a + rng.below(40)).min(src.len()));
                        format!("{}{}", &src[..a], &src[b..])
                    }
                    1 => {
                        let k = rng.below(lines.len());
                        let mut l = lines.clone();
                        l.insert(k, lines[k]);
                        l.join("\n")
                    }
                    2 => {
                        let k = rng.below(lines.len());
                        let mut l = lines.clone();
                        l.remove(k);
                        l.join("\n")
                    }
                    3 => {
                        let w = words[rng.below(words.len())];
                        let by = words[rng.below(words.len())];
                        src.replacen(w, by, 1)
                    }
                    _ => {
                        let w = words[rng.below(words.len())];
                        src.replacen(w, JUNK[rng.below(JUNK.len())], 1)
                    }
                };
            }
            total += 1;
            let (engine, diags) = fuzzy_dsl::fll::read(&src);
            for d in diags.iter() {
                let s = d.primary.span;
                assert!(s.start <= s.end && s.end <= src.len(), "span {s:?} outside");
            }
            let _ = diags.render("m.fll", &src, false);
            if let Some(e) = engine {
                read_ok += 1;
                let mut state = e.state();
                for x in [0.0, 0.5, -1.0, f64::NAN, 1e9] {
                    let y = e.eval(&mut state, &vec![x; e.inputs.len()]);
                    assert_eq!(y.len(), e.outputs.len());
                }
            }
        }
    }
    println!("{read_ok} of {total} mutated files read");
    assert!(
        read_ok > 0 && read_ok < total,
        "mutations should both break and keep files"
    );
}

#[test]
fn explain_records_each_rule_and_fuzzy_set() {
    let engine = read_engine(&Path::new(EXAMPLES).join("hybrid/tipper.fll"));
    let mut a = engine.state();
    let mut b = engine.state();
    for x in [[3.0, 7.0], [9.5, 1.0], [20.0, -4.0]] {
        let ex = engine.explain(&mut a, &x);
        assert_eq!(ex.outputs, engine.eval(&mut b, &x));
        assert_eq!(ex.degrees.len(), engine.blocks.len());
        for (d, block) in ex.degrees.iter().zip(&engine.blocks) {
            assert_eq!(d.len(), block.rules.len());
        }
        // Locked inputs are clamped to [0, 10].
        assert!(ex.inputs.iter().all(|v| (0.0..=10.0).contains(v)));
        // Each output's fuzzy set holds one term per rule that fired on it.
        let fired = |o: usize| {
            engine
                .blocks
                .iter()
                .zip(&ex.degrees)
                .flat_map(|(b, d)| b.rules.iter().zip(d))
                .filter(|(r, d)| **d > 1e-6 && r.consequent.iter().any(|c| c.output == o))
                .count()
        };
        for o in 0..engine.outputs.len() {
            assert_eq!(ex.fuzzy[o].len(), fired(o));
        }
    }
}

/// `and` binds tighter than `or`, brackets group, and outputs named in a
/// condition read the fuzzy set so far, against fuzzylite.
#[test]
fn conditions_match_fuzzylite() {
    for cond in [
        "a is id or b is id and a is very id",
        "(a is id or b is id) and a is very id",
        "a is not id and (b is id or (a is somewhat id and b is seldom id))",
        "((a is id)) or b is extremely id",
        "a is id and b is any",
    ] {
        let fll = format!(
            "Engine: c\n{TWO_DEGREES}RuleBlock: \n  enabled: true\n  \
             conjunction: AlgebraicProduct\n  disjunction: Maximum\n  implication: none\n  \
             activation: General\n  rule: if {cond} then y is one\n"
        );
        peer("condition", &fll, &pairs());
    }
}

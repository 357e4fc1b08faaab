//! `Engine::eval_box` held to the interpreter: over fuzzylite's 18 example
//! engines and the repository's examples, at many points of many boxes,
//! every value `Engine::eval` gives lies in the enclosure (no tolerance);
//! point boxes give (nearly) the point; small boxes give small enclosures.

use std::path::{Path, PathBuf};

use fuzzy_dsl::engine::{Enclosure, Engine, IntervalError};

const EXAMPLES: &str = "/usr/share/doc/fuzzylite/examples";

/// Every `X.fll` under fuzzylite's examples (not `original/`), sorted.
fn fuzzylite_engines() -> Vec<(String, Engine)> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let entries = std::fs::read_dir(dir).unwrap_or_else(|e| {
            panic!(
                "cannot read {}: {e}; install Debian's fuzzylite (apt-get install fuzzylite)",
                dir.display()
            )
        });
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
        "fuzzylite's examples are not at {EXAMPLES}; install Debian's fuzzylite"
    );
    let mut paths = Vec::new();
    walk(root, &mut paths);
    paths.sort();
    assert_eq!(paths.len(), 18, "fuzzylite's 18 example engines");
    paths
        .iter()
        .map(|p| {
            let source = std::fs::read_to_string(p).unwrap();
            let (engine, diags) = fuzzy_dsl::fll::read(&source);
            assert!(!diags.has_errors(), "{} does not read", p.display());
            let name = p.strip_prefix(root).unwrap().display().to_string();
            (name, engine.expect("an engine"))
        })
        .collect()
}

/// The repository's `.fz` examples.
fn repo_engines() -> Vec<(String, Engine)> {
    ["p3dx.fz", "p3dx-5x5.fz", "p3dx-corrected.fz", "avoid.fz"]
        .iter()
        .map(|file| {
            let path = format!("{}/../examples/{file}", env!("CARGO_MANIFEST_DIR"));
            let src = std::fs::read_to_string(&path).unwrap();
            let checked = fuzzy_dsl::Format::Fz.read(&src);
            (file.to_string(), checked.engine.expect("an engine"))
        })
        .collect()
}

fn all_engines() -> Vec<(String, Engine)> {
    let mut e = fuzzylite_engines();
    e.extend(repo_engines());
    e
}

/// A xorshift generator of uniform numbers in [0, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// An input's range, finite.
fn input_range(e: &Engine, i: usize) -> (f64, f64) {
    let (lo, hi) = e.inputs[i].range;
    (
        if lo.is_finite() { lo } else { -10.0 },
        if hi.is_finite() { hi } else { 10.0 },
    )
}

/// An output's range width (1 when not finite or 0).
fn output_width(e: &Engine, o: usize) -> f64 {
    let (lo, hi) = e.outputs[o].range;
    let w = hi - lo;
    if w.is_finite() && w > 0.0 { w } else { 1.0 }
}

/// A random box of `frac` of each input's range (the whole range and a bit
/// beyond when `frac` > 1), inside it otherwise.
fn random_box(e: &Engine, rng: &mut Rng, frac: f64) -> (Vec<f64>, Vec<f64>) {
    let mut lo = Vec::new();
    let mut hi = Vec::new();
    for i in 0..e.inputs.len() {
        let (a, b) = input_range(e, i);
        let w = (b - a) * frac;
        let (a, b) = if frac > 1.0 {
            let m = (w - (b - a)) / 2.0;
            (a - m, b + m)
        } else {
            (a, b)
        };
        let start = a + (b - a - w.min(b - a)) * rng.next();
        lo.push(start);
        hi.push((start + w).min(b.max(start)));
    }
    (lo, hi)
}

/// Checks the interpreter at `points` random points of the box (and its
/// corners' ends); returns the enclosures, or the error.
fn check_box(
    name: &str,
    e: &Engine,
    lo: &[f64],
    hi: &[f64],
    rng: &mut Rng,
    points: usize,
) -> Result<Vec<Enclosure>, IntervalError> {
    let enc = e.eval_box(lo, hi)?;
    assert_eq!(enc.len(), e.outputs.len());
    for k in 0..points + 3 {
        let x: Vec<f64> = lo
            .iter()
            .zip(hi)
            .map(|(&a, &b)| match k {
                0 => a,
                1 => b,
                2 => 0.5 * (a + b),
                _ => {
                    // Some points on the ends of single inputs.
                    let t = rng.next();
                    if t < 0.1 {
                        a
                    } else if t < 0.2 {
                        b
                    } else {
                        (a + (b - a) * rng.next()).clamp(a, b)
                    }
                }
            })
            .collect();
        let y = e.eval(&mut e.state(), &x);
        for (o, (v, en)) in y.iter().zip(&enc).enumerate() {
            assert!(
                en.contains(*v),
                "{name}: output `{}` at {x:?} is {v}, outside {en:?} over the box {lo:?}..{hi:?}",
                e.outputs[o].name
            );
        }
    }
    Ok(enc)
}

/// Whether an error is one an engine is expected to give: only
/// lock-previous (fuzzylite's approximation example) here.
fn expected_error(name: &str, err: &IntervalError) {
    assert!(
        matches!(err, IntervalError::LockPrevious { .. }) && name.contains("approximation"),
        "{name}: unexpected error {err}"
    );
}

#[test]
fn interpreter_values_lie_in_the_enclosures() {
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let mut total = 0;
    for (name, e) in all_engines() {
        let (mut ok, mut errs) = (0, 0);
        for frac in [1.1, 1.0, 0.3, 0.05, 1.0 / 255.0, 1.0 / 65535.0, 0.0] {
            for _ in 0..40 {
                let (lo, hi) = random_box(&e, &mut rng, frac);
                match check_box(&name, &e, &lo, &hi, &mut rng, 40) {
                    Ok(_) => ok += 1,
                    Err(err) => {
                        expected_error(&name, &err);
                        errs += 1;
                    }
                }
            }
        }
        assert!(ok > errs, "{name}: {ok} boxes enclosed, {errs} refused");
        total += ok;
    }
    assert!(total > 5000, "{total} boxes");
}

/// Boxes around the terms' breakpoints, where the tolerance of 10⁻⁶ makes
/// the interpreter's branches: small boxes straddling each parameter.
#[test]
fn boxes_at_breakpoints_are_enclosed() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for (name, e) in all_engines() {
        for (i, v) in e.inputs.iter().enumerate() {
            let mut params = Vec::new();
            for t in &v.terms {
                // Every number in the term's text: its parameters.
                let text = format!("{:?}", t.kind);
                for w in text.split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-')) {
                    if let Ok(p) = w.parse::<f64>() {
                        params.push(p);
                    }
                }
            }
            for p in params {
                for half in [0.0, 2e-7, 1e-6, 3e-6, 1e-3] {
                    let (mut lo, mut hi) = random_box(&e, &mut rng, 1.0 / 255.0);
                    lo[i] = p - half * rng.next() * 2.0;
                    hi[i] = p + half * rng.next() * 2.0;
                    if let Err(err) = check_box(&name, &e, &lo, &hi, &mut rng, 30) {
                        expected_error(&name, &err);
                    }
                }
            }
        }
    }
}

/// A point box gives the point's value, within 10⁻⁶ of the output's
/// range.
#[test]
fn point_boxes_give_the_point() {
    let mut rng = Rng(0x1234_5678_9abc_def1);
    for (name, e) in all_engines() {
        for _ in 0..200 {
            let (lo, _) = random_box(&e, &mut rng, 0.0);
            let enc = match e.eval_box(&lo, &lo) {
                Ok(enc) => enc,
                Err(err) => {
                    expected_error(&name, &err);
                    continue;
                }
            };
            let y = e.eval(&mut e.state(), &lo);
            for (o, (v, en)) in y.iter().zip(&enc).enumerate() {
                assert!(en.contains(*v), "{name}: {v} outside {en:?} at {lo:?}");
                if let Some(r) = en.interval() {
                    assert!(
                        r.width() <= 1e-6 * output_width(&e, o),
                        "{name}: output {o} at {lo:?}: {en:?} for {v}"
                    );
                }
                assert_eq!(en.may_be_nan(), v.is_nan(), "{name} at {lo:?}: {en:?}");
            }
        }
    }
}

/// Enclosures shrink with the box; over 1/255 of each input's range they
/// are small. Prints each engine's mean width there, as a fraction of the
/// output's range.
#[test]
fn small_boxes_give_small_enclosures() {
    let mut rng = Rng(0x0bad_cafe_f00d_beef);
    println!(
        "mean enclosure width over boxes of 1/255 and 1/65535 of each input's range, / output range"
    );
    for (name, e) in all_engines() {
        let centroid = e.outputs.iter().all(|o| {
            matches!(
                o.defuzzifier,
                Some(fuzzy_dsl::engine::Defuzzifier::Centroid { .. })
            )
        });
        let mut line = format!("{name:48}");
        let mut medians = Vec::new();
        for frac in [1.0, 1.0 / 255.0, 1.0 / 65535.0] {
            let mut widths = Vec::new();
            let mut unbounded = 0;
            for _ in 0..200 {
                let (lo, hi) = random_box(&e, &mut rng, frac);
                let Ok(enc) = e.eval_box(&lo, &hi) else {
                    continue;
                };
                for (o, en) in enc.iter().enumerate() {
                    match en.interval() {
                        Some(r) if r.width().is_finite() => {
                            widths.push(r.width() / output_width(&e, o))
                        }
                        _ => unbounded += 1,
                    }
                }
            }
            if widths.is_empty() {
                // Only the lock-previous engine refuses every box.
                assert!(name.contains("approximation"), "{name}: no enclosure");
                medians.push(f64::INFINITY);
                continue;
            }
            widths.sort_by(f64::total_cmp);
            let mean = widths.iter().sum::<f64>() / widths.len() as f64;
            let median = widths[widths.len() / 2];
            medians.push(median);
            if frac < 1.0 {
                line += &format!(
                    "  1/{:<6} mean {mean:.2e} median {median:.2e}{}",
                    (1.0 / frac).round(),
                    if unbounded > 0 {
                        format!(" ({unbounded} unbounded)")
                    } else {
                        String::new()
                    }
                );
            }
        }
        println!("{line}");
        assert!(
            medians[2] <= medians[1] && medians[1] <= medians[0],
            "{name}: medians {medians:?} do not shrink"
        );
        if centroid {
            assert!(medians[1] < 0.1, "{name}: median {} over 1/255", medians[1]);
        }
    }
}

/// One input, two triangles, two singletons: over x in [0, 1] the output
/// is 10 x, and the enclosure over [0.2, 0.3] is [2, 3]: the weights are
/// 1 - x in [0.7, 0.8] and x in [0.2, 0.3], the largest average
/// 10·0.3 / (0.7 + 0.3), the least 10·0.2 / (0.8 + 0.2).
#[test]
fn a_tiny_engine_by_hand() {
    let fll = "Engine: tiny
InputVariable: x
  enabled: true
  range: -1.000 2.000
  lock-range: false
  term: A Triangle -1.000 0.000 1.000
  term: B Triangle 0.000 1.000 2.000
OutputVariable: y
  enabled: true
  range: 0.000 10.000
  lock-range: false
  aggregation: none
  defuzzifier: WeightedAverage TakagiSugeno
  default: nan
  lock-previous: false
  term: zero Constant 0.000
  term: ten Constant 10.000
RuleBlock: rules
  enabled: true
  conjunction: none
  disjunction: none
  implication: none
  activation: General
  rule: if x is A then y is zero
  rule: if x is B then y is ten
";
    let (e, d) = fuzzy_dsl::fll::read(fll);
    assert!(!d.has_errors());
    let e = e.unwrap();
    let close = |en: &Enclosure, lo: f64, hi: f64| match en {
        Enclosure::Range(r) => r.lo <= lo && lo - r.lo < 1e-12 && r.hi >= hi && r.hi - hi < 1e-12,
        Enclosure::MayBeNaN(_) => false,
    };
    let enc = e.eval_box(&[0.2], &[0.3]).unwrap();
    assert!(close(&enc[0], 2.0, 3.0), "{enc:?}");
    // Over [-0.5, 0.5], B fires only for x > 10⁻⁶: y is 0 left of 0 and
    // 10 x right of it; A always fires, so there is no default.
    let enc = e.eval_box(&[-0.5], &[0.5]).unwrap();
    assert!(close(&enc[0], 0.0, 5.0), "{enc:?}");
    // A point: 10 · 0.25.
    let enc = e.eval_box(&[0.25], &[0.25]).unwrap();
    assert!(close(&enc[0], 2.5, 2.5), "{enc:?}");
    // Beyond A (x in [1.5, 1.9]) only B fires: 10 exactly.
    let enc = e.eval_box(&[1.5], &[1.9]).unwrap();
    assert!(close(&enc[0], 10.0, 10.0), "{enc:?}");
    // At x = 2 neither fires (B is 0 there): the default, NaN, may be the
    // value; the rest is 10.
    let enc = e.eval_box(&[1.5], &[2.0]).unwrap();
    assert!(
        matches!(enc[0], Enclosure::MayBeNaN(Some(r)) if r.lo > 10.0 - 1e-12 && r.hi < 10.0 + 1e-12),
        "{enc:?}"
    );
    assert!(e.eval(&mut e.state(), &[2.0])[0].is_nan());
}

/// The errors name what they refuse.
#[test]
fn refusals_say_why() {
    let (name, e) = fuzzylite_engines()
        .into_iter()
        .find(|(n, _)| n.contains("approximation"))
        .unwrap();
    // inputX near 0: no rule fires and outputFx locks its previous value.
    let err = e.eval_box(&[0.0], &[0.5]).unwrap_err();
    assert!(
        matches!(&err, IntervalError::LockPrevious { output } if output == "outputFx"),
        "{name}: {err}"
    );
    let err = e.eval_box(&[0.0], &[]).unwrap_err();
    assert!(matches!(err, IntervalError::Box(_)), "{err}");
    let err = e.eval_box(&[1.0], &[0.5]).unwrap_err();
    assert!(matches!(err, IntervalError::Box(_)), "{err}");
}

/// fuzzylite's SimpleDimmer and AllTerms with each integral defuzzifier in
/// place of their Centroid: enclosed at points of small boxes; prints the
/// mean width over boxes of 1/255 of the range.
#[test]
fn every_integral_defuzzifier_over_small_boxes() {
    use fuzzy_dsl::engine::Defuzzifier;
    let mut rng = Rng(0x7777_1234_abcd_0001);
    let engines: Vec<(String, Engine)> = fuzzylite_engines()
        .into_iter()
        .filter(|(n, _)| n == "mamdani/SimpleDimmer.fll" || n == "mamdani/AllTerms.fll")
        .collect();
    assert_eq!(engines.len(), 2);
    for (name, base) in engines {
        for d in [
            Defuzzifier::Centroid { resolution: 200 },
            Defuzzifier::Bisector { resolution: 200 },
            Defuzzifier::MeanOfMaximum { resolution: 200 },
            Defuzzifier::SmallestOfMaximum { resolution: 200 },
            Defuzzifier::LargestOfMaximum { resolution: 200 },
        ] {
            let mut e = base.clone();
            e.outputs[0].defuzzifier = Some(d);
            let mut widths = Vec::new();
            for _ in 0..150 {
                let (lo, hi) = random_box(&e, &mut rng, 1.0 / 255.0);
                let enc = check_box(&name, &e, &lo, &hi, &mut rng, 20)
                    .unwrap_or_else(|err| panic!("{name} {d:?}: {err}"));
                if let Some(r) = enc[0].interval() {
                    widths.push(r.width() / output_width(&e, 0));
                }
            }
            widths.sort_by(f64::total_cmp);
            let mean = widths.iter().sum::<f64>() / widths.len() as f64;
            println!(
                "{name:30} {:18} 1/255: mean {mean:.2e} median {:.2e}",
                d.name(),
                widths[widths.len() / 2]
            );
        }
    }
}

/// Every shape the fixed-point class has, the degenerate ones too, under
/// both conjunctions and with rules no input can fire together.
const CLASSIC: &str = "\
controller shapes {
    input a: i16 in -100.0 ..= 100.0 {
        T = tri(-100.0, -20.0, 30.0)
        L = tri(-50.0, -50.0, 0.0)
        R = tri(0.0, 40.0, 40.0)
        P = tri(6.0, 7.0, 7.5)
        Z = trap(-30.0, -30.0, 10.0, 60.0)
        Y = trap(-80.0, -10.0, 20.0, 20.0)
        U = ramp(10.0, 70.0)
        D = ramp(-10.0, -90.0)
        S = ramp(25.0, 26.0)
        Q = rect(-5.0, 15.0)
        O = rect(33.0, 34.0)
    }
    input b: u8 in 0.0 ..= 200.0 {
        LO = ramp(120.0, 10.0)
        MID = tri(20.0, 100.0, 180.0)
        HI = ramp(90.0, 190.0)
        EDGE = rect(0.0, 3.0)
    }
    output y: i16 in -500.0 ..= 500.0 {
        N = -400.0
        M = -17.5
        C = 3.0
        X = 250.0
        F = 480.0
    }
    output w: i16 {
        A = -2.0
        B = 9.0
    }
    default y = 123.0;
    default w = -7.0;
    and = AND;
    if a is T and b is LO then y is N, w is A;
    if a is L and b is MID then y is X;
    if a is R and b is HI then y is F, w is B;
    if a is P then y is M;
    if a is Z and b is EDGE then y is C, w is B;
    if a is Y and b is MID then y is M;
    if a is U and b is LO then y is X, w is A;
    if a is D and b is HI then y is N;
    if a is S then y is F;
    if a is Q and b is MID then y is C;
    if a is O and b is EDGE then y is N, w is A;
}
";

/// `Controller::eval_box` (the fixed-point class's interpreter) holds every
/// value `Controller::eval` gives in random boxes, boxes around every
/// breakpoint and the boxes of single floats around them; a point box gives
/// the point within its rounding slack.
#[test]
fn classic_interpreter_values_lie_in_their_boxes() {
    let mut controllers = vec![];
    for and in ["min", "product"] {
        let src = CLASSIC.replace("and = AND", &format!("and = {and}"));
        let checked = fuzzy_dsl::Format::Fz.read(&src);
        assert!(!checked.diagnostics.has_errors(), "{src}");
        controllers.push((
            format!("shapes/{and}"),
            checked.controller.expect("in the class"),
        ));
    }
    for file in ["p3dx.fz", "p3dx-5x5.fz", "p3dx-corrected.fz", "avoid.fz"] {
        let path = format!("{}/../examples/{file}", env!("CARGO_MANIFEST_DIR"));
        let checked = fuzzy_dsl::Format::Fz.read(&std::fs::read_to_string(&path).unwrap());
        controllers.push((file.to_string(), checked.controller.expect("in the class")));
    }
    let mut rng = Rng(0x5eed_1234_abcd);
    let mut checked_points = 0u64;
    for (name, c) in &controllers {
        let n = c.inputs.len();
        let range = |k: usize| (c.inputs[k].lo, c.inputs[k].hi);
        let mut boxes: Vec<(Vec<f64>, Vec<f64>)> = vec![];
        for frac in [1.2, 1.0, 0.3, 0.05, 0.004, 0.0] {
            for _ in 0..150 {
                let (lo, hi): (Vec<f64>, Vec<f64>) = (0..n)
                    .map(|k| {
                        let (a, b) = range(k);
                        let w = (b - a) * frac;
                        let m = (w - (b - a)).max(0.0) / 2.0;
                        let start = a - m + (b - a - w).max(0.0) * rng.next();
                        (start, start + w)
                    })
                    .unzip();
                boxes.push((lo, hi));
            }
        }
        // Around each breakpoint of each input: the float box and a few units.
        for k in 0..n {
            let mut bps: Vec<f64> = c.inputs[k]
                .terms
                .iter()
                .flat_map(|t| t.shape.breakpoints())
                .collect();
            bps.sort_by(f64::total_cmp);
            for p in bps {
                for (l, h) in [
                    (p.next_down(), p.next_up()),
                    (p, p),
                    (p.next_down(), p.next_down()),
                    (p.next_up(), p.next_up()),
                    (p - 1.0, p + 1.0),
                    (p, p + 3.0),
                    (p - 3.0, p),
                ] {
                    let (mut lo, mut hi): (Vec<f64>, Vec<f64>) = (0..n)
                        .map(|j| {
                            let (a, b) = range(j);
                            let x = a + (b - a) * rng.next();
                            (x, x)
                        })
                        .unzip();
                    lo[k] = l;
                    hi[k] = h;
                    boxes.push((lo, hi));
                }
            }
        }
        for (lo, hi) in &boxes {
            let enc = c.eval_box(lo, hi);
            assert_eq!(enc.len(), c.outputs.len());
            for p in 0..40 {
                let x: Vec<f64> = lo
                    .iter()
                    .zip(hi)
                    .map(|(&a, &b)| match p {
                        0 => a,
                        1 => b,
                        2 => b.next_down().max(a),
                        3 => a.next_up().min(b),
                        // Integers inside, as codes are.
                        4..=9 => (a + (b - a) * rng.next()).round().clamp(a, b),
                        _ => (a + (b - a) * rng.next()).clamp(a, b),
                    })
                    .collect();
                let y = c.eval(&x);
                for (o, (v, iv)) in y.iter().zip(&enc).enumerate() {
                    assert!(
                        iv.contains(*v),
                        "{name}: output `{}` at {x:?} is {v}, outside {iv:?} over {lo:?}..{hi:?}",
                        c.outputs[o].name
                    );
                }
                checked_points += 1;
            }
            if lo == hi {
                for (v, iv) in c.eval(lo).iter().zip(&enc) {
                    assert!(
                        iv.width() <= 1e-9 * (1.0 + v.abs()),
                        "{name}: {iv:?} at {lo:?}"
                    );
                }
            }
        }
    }
    assert!(checked_points > 100_000, "{checked_points}");
}

/// The boxes are not trivially wide: over small boxes of the paper's
/// controller the enclosure's width shrinks with the box.
#[test]
fn classic_enclosures_shrink_with_the_box() {
    let path = format!("{}/../examples/p3dx.fz", env!("CARGO_MANIFEST_DIR"));
    let checked = fuzzy_dsl::Format::Fz.read(&std::fs::read_to_string(&path).unwrap());
    let c = checked.controller.expect("in the class");
    let whole: Vec<f64> = c
        .eval_box(
            &[c.inputs[0].lo, c.inputs[1].lo],
            &[c.inputs[0].hi, c.inputs[1].hi],
        )
        .iter()
        .map(|i| i.width())
        .collect();
    let mut rng = Rng(0x77);
    for side in [100.0, 10.0, 1.0] {
        let mut worst = 0.0f64;
        let mut all = vec![];
        for _ in 0..500 {
            // Where the terms slope: within ±150 mm and ±100 mm/s.
            let x: Vec<f64> = [150.0, 100.0]
                .iter()
                .map(|m| -m + (2.0 * m - side) * rng.next())
                .collect();
            let hi: Vec<f64> = x.iter().map(|v| v + side).collect();
            for (w, iv) in whole.iter().zip(c.eval_box(&x, &hi)) {
                worst = worst.max(iv.width() / w);
                all.push(iv.width() / w);
            }
        }
        all.sort_by(f64::total_cmp);
        println!(
            "side {side}: enclosures {:.5} of the whole at the median, {worst:.5} at most",
            all[all.len() / 2]
        );
        assert!(worst < side / 50.0, "side {side}: {worst}");
    }
}

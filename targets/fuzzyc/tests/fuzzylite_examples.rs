//! The 18 engines Debian's fuzzylite package ships with reference data,
//! read from the installed package (`scripts/test.sh` installs it): each
//! `X.fld` under /usr/share/doc/fuzzylite/examples outside `original/`,
//! beside `X.fll` and `X.fis`.
//!
//! - FLL: `fuzzyc eval X.fll --data X.fld` equals X.fld's outputs;
//! - FIS: `fuzzyc eval X.fis --data X.fld` equals what fuzzylite computes
//!   from the same FIS file;
//! - `.fz`: `fuzzyc convert` of each to `.fz`, evaluated again, equals the
//!   same references;
//! - FLL written: the `.fz` converted to FLL and run by fuzzylite equals
//!   X.fld.
//!
//! Equal means |a − b| ≤ 10⁻⁶·max(1, |a|), NaN exactly where the reference
//! has NaN, at every row. The test prints a table: each engine, its type,
//! terms and operators, rows compared and the largest difference of each
//! path.

use std::collections::BTreeSet;
use std::path::Path;

use fuzzy_dsl::Format;
use fuzzy_dsl::engine::{Antecedent, Engine};

mod examples;
use examples::{EXAMPLES, engines, fld, fuzzyc, fuzzylite, ok};

/// The largest difference between `got` and `want` over the columns named
/// in `outputs`, asserting the tolerance and NaN placement at every row.
fn compare(what: &str, outputs: &[String], want: &Path, got: &Path) -> (usize, f64) {
    let (wn, wr) = fld(want);
    let (gn, gr) = fld(got);
    assert_eq!(wr.len(), gr.len(), "{what}: rows");
    let mut worst = 0.0f64;
    for name in outputs {
        let w = wn
            .iter()
            .position(|n| n == name)
            .unwrap_or_else(|| panic!("{what}: no `{name}` in {}", want.display()));
        let g = gn
            .iter()
            .position(|n| n == name)
            .unwrap_or_else(|| panic!("{what}: no `{name}` in {}", got.display()));
        for (row, (a, b)) in wr.iter().zip(&gr).enumerate() {
            let (a, b) = (a[w], b[g]);
            if a.is_nan() || b.is_nan() {
                assert!(
                    a.is_nan() && b.is_nan(),
                    "{what}: `{name}` at row {}: want {a}, got {b}",
                    row + 2
                );
                continue;
            }
            let d = (a - b).abs();
            assert!(
                d <= 1e-6 * a.abs().max(1.0),
                "{what}: `{name}` at row {}: want {a}, got {b}",
                row + 2
            );
            worst = worst.max(d);
        }
    }
    (wr.len(), worst)
}

/// Term kinds, operators and hedges an engine uses, for the table.
fn features(e: &Engine) -> String {
    let mut f = BTreeSet::new();
    for t in e
        .inputs
        .iter()
        .flat_map(|i| &i.terms)
        .chain(e.outputs.iter().flat_map(|o| &o.terms))
    {
        f.insert(t.kind.name().to_string());
    }
    fn walk(a: &Antecedent, f: &mut BTreeSet<String>) {
        match a {
            Antecedent::Is(p) => {
                for h in &p.hedges {
                    f.insert(h.name().to_string());
                }
            }
            Antecedent::And(l, r) => {
                f.insert("and".into());
                walk(l, f);
                walk(r, f);
            }
            Antecedent::Or(l, r) => {
                f.insert("or".into());
                walk(l, f);
                walk(r, f);
            }
        }
    }
    for b in &e.blocks {
        for n in [
            b.conjunction.map(|t| t.name()),
            b.implication.map(|t| t.name()),
        ] {
            f.extend(n.map(String::from));
        }
        f.extend(b.disjunction.map(|s| s.name().to_string()));
        for r in &b.rules {
            walk(&r.antecedent, &mut f);
            if r.weight != 1.0 {
                f.insert("with".into());
            }
            for c in &r.consequent {
                for h in &c.hedges {
                    f.insert(h.name().to_string());
                }
            }
        }
    }
    for o in &e.outputs {
        f.extend(o.defuzzifier.map(|d| d.name().to_string()));
        f.extend(o.aggregation.map(|s| s.name().to_string()));
        if o.lock_previous {
            f.insert("lock-previous".into());
        }
        if o.lock_range {
            f.insert("lock-range".into());
        }
    }
    f.into_iter().collect::<Vec<_>>().join(" ")
}

#[test]
fn the_18_engines_give_fuzzylites_answers_from_fll_fis_fz_and_written_fll() {
    let all = engines();
    assert_eq!(all.len(), 18, "engines with reference data: {all:?}");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzzylite-examples");
    std::fs::create_dir_all(&dir).unwrap();
    let mut table = vec![
        "| engine | type | terms, operators | rows | FLL | FIS | FLL→.fz | FIS→.fz | .fz→FLL→fuzzylite |".to_string(),
        "|---|---|---|---|---|---|---|---|---|".to_string(),
    ];
    for base in &all {
        let name = base.file_name().unwrap().to_string_lossy().into_owned();
        let kind = base
            .strip_prefix(EXAMPLES)
            .unwrap()
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy()
            .into_owned();
        let tag = format!("{kind}-{name}");
        let p = |ext: &str| dir.join(format!("{tag}.{ext}"));
        let s = |p: &Path| p.to_str().unwrap().to_string();
        let (fll, fis, data) = (
            base.with_extension("fll"),
            base.with_extension("fis"),
            base.with_extension("fld"),
        );
        let source = std::fs::read_to_string(&fll).unwrap();
        let checked = Format::Fll.read(&source);
        let engine = checked.engine.unwrap_or_else(|| {
            panic!(
                "{tag}: {}",
                checked.diagnostics.render(&s(&fll), &source, false)
            )
        });
        let outputs: Vec<String> = engine.outputs.iter().map(|o| o.name.clone()).collect();

        // From the FLL, against X.fld.
        let ours = p("fll-ours.fld");
        ok(
            &fuzzyc(&["eval", &s(&fll), "--data", &s(&data), "-o", &s(&ours)]),
            &tag,
        );
        let (rows, d_fll) = compare(&format!("{tag} (FLL)"), &outputs, &data, &ours);

        // From the FIS, against fuzzylite on the same FIS.
        let fis_ref = p("fis-ref.fld");
        fuzzylite(
            &[
                "-i",
                &s(&fis),
                "-if",
                "fis",
                "-of",
                "fld",
                "-d",
                &s(&data),
                "-decimals",
                "9",
            ],
            &fis_ref,
        );
        let fis_ours = p("fis-ours.fld");
        ok(
            &fuzzyc(&["eval", &s(&fis), "--data", &s(&data), "-o", &s(&fis_ours)]),
            &tag,
        );
        let (_, d_fis) = compare(&format!("{tag} (FIS)"), &outputs, &fis_ref, &fis_ours);

        // Converted to .fz and evaluated again.
        let fz = p("fz");
        ok(&fuzzyc(&["convert", &s(&fll), "-o", &s(&fz)]), &tag);
        let fz_ours = p("fz-ours.fld");
        ok(
            &fuzzyc(&["eval", &s(&fz), "--data", &s(&data), "-o", &s(&fz_ours)]),
            &tag,
        );
        let (_, d_fz) = compare(&format!("{tag} (FLL→.fz)"), &outputs, &data, &fz_ours);
        let fis_fz = p("fis.fz");
        ok(&fuzzyc(&["convert", &s(&fis), "-o", &s(&fis_fz)]), &tag);
        let fis_fz_ours = p("fis-fz-ours.fld");
        ok(
            &fuzzyc(&[
                "eval",
                &s(&fis_fz),
                "--data",
                &s(&data),
                "-o",
                &s(&fis_fz_ours),
            ]),
            &tag,
        );
        let (_, d_fis_fz) = compare(
            &format!("{tag} (FIS→.fz)"),
            &outputs,
            &fis_ref,
            &fis_fz_ours,
        );

        // The .fz written as FLL, run by fuzzylite.
        let back = p("back.fll");
        ok(&fuzzyc(&["convert", &s(&fz), "-o", &s(&back)]), &tag);
        let back_ref = p("back-ref.fld");
        fuzzylite(
            &[
                "-i",
                &s(&back),
                "-of",
                "fld",
                "-d",
                &s(&data),
                "-decimals",
                "9",
            ],
            &back_ref,
        );
        let (_, d_back) = compare(
            &format!("{tag} (.fz→FLL→fuzzylite)"),
            &outputs,
            &data,
            &back_ref,
        );

        table.push(format!(
            "| {name} | {kind} | {} | {rows} | {d_fll:.1e} | {d_fis:.1e} | {d_fz:.1e} | {d_fis_fz:.1e} | {d_back:.1e} |",
            features(&engine)
        ));
    }
    println!("{}", table.join("\n"));
}

//! Every check of the front end, as rendered for a user.
//!
//! Each `tests/diagnostics/NAME.fz` is checked and its diagnostics rendered
//! as plain text; the result must equal `NAME.txt` beside it, byte for byte.
//! After a deliberate change, regenerate the expected files with
//! `BLESS_DIAGNOSTICS=1 cargo test -p fuzzy-dsl --test diagnostics` and review
//! the diff (`git diff fuzzy-dsl/tests/diagnostics`). The variable blesses
//! these files only.

use std::path::Path;

fn render(path: &Path) -> String {
    let source = std::fs::read_to_string(path).expect("read case");
    let name = path.file_name().unwrap().to_string_lossy();
    let checked = fuzzy_dsl::compile(&source);
    assert!(
        !checked.diagnostics.is_empty(),
        "{name}: a diagnostics case must produce at least one diagnostic"
    );
    let errors = checked.diagnostics.iter().filter(|d| d.is_error()).count();
    assert_eq!(
        checked.controller.is_some(),
        errors == 0,
        "{name}: the IR is built exactly when there is no error"
    );
    checked.diagnostics.render(&name, &source, false)
}

#[test]
fn every_case_renders_as_expected() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/diagnostics");
    let bless = std::env::var_os("BLESS_DIAGNOSTICS").is_some();
    let mut cases: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "fz"))
        .collect();
    cases.sort();
    assert!(
        cases.len() >= 15,
        "expected the diagnostics cases in {}",
        dir.display()
    );
    let mut failed = Vec::new();
    for case in &cases {
        let got = render(case);
        let want_path = case.with_extension("txt");
        if bless {
            std::fs::write(&want_path, &got).unwrap();
            continue;
        }
        match std::fs::read_to_string(&want_path) {
            Ok(want) if want == got => {}
            Ok(want) => failed.push(format!(
                "{}: rendered text differs\n--- expected\n{want}\n--- got\n{got}",
                case.display()
            )),
            Err(_) => failed.push(format!(
                "{}: no expected file {}; run with BLESS_DIAGNOSTICS=1 and review it",
                case.display(),
                want_path.display()
            )),
        }
    }
    assert!(failed.is_empty(), "{}", failed.join("\n\n"));
}

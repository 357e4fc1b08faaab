//! `fuzzy!` in crates outside the workspace, as a user has them: one whose
//! only dependency is `fuzzy-macros` (the module has `eval`, no
//! `Controller` impls), and one that also depends on `fuzzy-runtime` under
//! another name (`Fixed` and `Float` implement its `Controller`). Both are
//! built with `-D warnings` and run. (trybuild cannot test the first: its
//! cases see every dev-dependency of `fuzzy-macros-ui`, the runtime among
//! them.)

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Writes the crate `name` under the test's temp dir, builds and runs it.
fn run(name: &str, deps: &str, main: &str) -> Result<String, String> {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("outside")
        .join(name);
    std::fs::create_dir_all(dir.join("src")).unwrap();
    let root = root().canonicalize().unwrap();
    std::fs::write(
        dir.join("Cargo.toml"),
        format!(
            "[package]\nname = \"{name}\"\nversion = \"0.1.0\"\nedition = \"2024\"\npublish = false\n\n\
             [dependencies]\n{}\n\n[workspace]\n",
            deps.replace("$ROOT", &root.display().to_string())
        ),
    )
    .unwrap();
    std::fs::write(dir.join("src/main.rs"), main).unwrap();
    for f in ["p3dx.fz", "p3dx.plan"] {
        std::fs::copy(root.join("examples").join(f), dir.join(f)).unwrap();
    }
    std::fs::copy(root.join("Cargo.lock"), dir.join("Cargo.lock")).unwrap();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .current_dir(&dir)
        .args(["run", "--quiet"])
        .env_remove("CARGO_TARGET_DIR")
        .env_remove("CARGO_BUILD_TARGET")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .env("RUSTFLAGS", "-D warnings")
        // Shared by both crates, kept between runs.
        .env(
            "CARGO_TARGET_DIR",
            Path::new(env!("CARGO_TARGET_TMPDIR")).join("outside/target"),
        )
        .output()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    if out.status.success() {
        Ok(String::from_utf8_lossy(&out.stdout).into_owned())
    } else {
        Err(String::from_utf8_lossy(&out.stderr).into_owned())
    }
}

/// The fixed-point outputs at (120, −30) of the workspace's own expansion.
fn expected() -> String {
    fuzzy_macros::fuzzy!(
        file = "../examples/p3dx.fz",
        strategy = table,
        module = p3dx
    );
    let o = p3dx::eval(p3dx::Inputs { e: 120, de: -30 });
    format!("{} {}\n", o.v_l, o.v_r)
}

#[test]
fn only_fuzzy_macros() {
    let out = run(
        "only-macros",
        "fuzzy-macros = { path = \"$ROOT/fuzzy-macros\" }",
        r#"//! Only fuzzy-macros.
fuzzy_macros::fuzzy!(file = "p3dx.fz", strategy = table);

fn main() {
    let o = p3dx::eval(p3dx::Inputs { e: 120, de: -30 });
    println!("{} {}", o.v_l, o.v_r);
}
"#,
    )
    .unwrap_or_else(|e| panic!("a crate with only fuzzy-macros does not build:\n{e}"));
    assert_eq!(out, expected());
    // Without the runtime there is no `Fixed`.
    let err = run(
        "only-macros-no-fixed",
        "fuzzy-macros = { path = \"$ROOT/fuzzy-macros\" }",
        r#"//! Only fuzzy-macros, asking for an impl it does not get.
fuzzy_macros::fuzzy!(file = "p3dx.fz", strategy = table);

fn main() {
    let _ = p3dx::Fixed;
}
"#,
    )
    .expect_err("`Fixed` without fuzzy-runtime");
    assert!(err.contains("Fixed"), "{err}");
}

#[test]
fn with_fuzzy_runtime_renamed() {
    let out = run(
        "with-runtime",
        "fuzzy-macros = { path = \"$ROOT/fuzzy-macros\" }\n\
         rt = { package = \"fuzzy-runtime\", path = \"$ROOT/runtime\" }",
        r#"//! fuzzy-macros and fuzzy-runtime, renamed `rt`.
use rt::Controller as _;

fuzzy_macros::fuzzy!(file = "p3dx.fz", strategy = table);

fn main() {
    let [l, r] = p3dx::Fixed.eval([120, -30]);
    let _ = p3dx::Float.eval([120, -30]);
    println!("{l} {r}");
}
"#,
    )
    .unwrap_or_else(|e| panic!("a crate with fuzzy-runtime renamed does not build:\n{e}"));
    assert_eq!(out, expected());
}

//! The operator link's key, fixed at build time: `FUZZY_OPERATOR_KEY`, 32
//! hex digits (16 bytes). Without it the firmware gets the test key
//! `000102…0F` (the operator module's example vectors), which anyone can
//! read here: fit for simavr, never for a robot on a radio.

use std::env;
use std::fs;
use std::path::PathBuf;

/// The key when `FUZZY_OPERATOR_KEY` is not set: a test key, public.
const TEST_KEY: &str = "000102030405060708090a0b0c0d0e0f";

fn main() {
    println!("cargo:rerun-if-env-changed=FUZZY_OPERATOR_KEY");
    let text = env::var("FUZZY_OPERATOR_KEY").unwrap_or_else(|_| TEST_KEY.to_owned());
    let text = text.trim();
    // The key's text is never printed: a bad key is described by its shape.
    if text.len() != 32 || !text.bytes().all(|b| b.is_ascii_hexdigit()) {
        panic!(
            "FUZZY_OPERATOR_KEY must be 32 hex digits (16 bytes); it has {} characters",
            text.len()
        );
    }
    let bytes: Vec<String> = (0..16)
        .map(|i| format!("0x{}", &text[2 * i..2 * i + 2]))
        .collect();
    let out = PathBuf::from(env::var_os("OUT_DIR").unwrap()).join("key.rs");
    fs::write(
        out,
        format!(
            "/// The operator link's key (`FUZZY_OPERATOR_KEY` at build time).\n\
             const KEY_BYTES: [u8; 16] = [{}];\n",
            bytes.join(", ")
        ),
    )
    .unwrap();
}

//! The memory map and the chip, as for every firmware here
//! (`../memory/build.rs`), and the operator link's key: 32 hex digits from
//! `FUZZY_OPERATOR_KEY` at build time, the documented test key
//! `000102030405060708090a0b0c0d0e0f` without it. The key goes into the
//! firmware only; it is never sent over the radio.

#[path = "../memory/build.rs"]
mod memory;

use std::path::PathBuf;

/// The test key, bytes 00 01 … 0F (the operator module's example vectors).
const TEST_KEY: &str = "000102030405060708090a0b0c0d0e0f";

fn main() {
    memory::main();
    println!("cargo:rerun-if-env-changed=FUZZY_OPERATOR_KEY");
    let text = std::env::var("FUZZY_OPERATOR_KEY").unwrap_or_else(|_| TEST_KEY.to_string());
    let text = text.trim();
    let ok = text.len() == 32 && text.bytes().all(|b| b.is_ascii_hexdigit());
    if !ok {
        // The value is not echoed: it is meant to be a secret.
        panic!("FUZZY_OPERATOR_KEY must be 32 hex digits (16 bytes)");
    }
    let bytes: Vec<String> = (0..16)
        .map(|i| format!("0x{}", &text[2 * i..2 * i + 2]))
        .collect();
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap());
    std::fs::write(
        out.join("operator_key.rs"),
        format!(
            "/// The operator link's key, set at build time (`FUZZY_OPERATOR_KEY`).\n\
             pub const OPERATOR_KEY: [u8; 16] = [{}];\n",
            bytes.join(", ")
        ),
    )
    .unwrap();
    println!("cargo:rerun-if-changed=build.rs");
}

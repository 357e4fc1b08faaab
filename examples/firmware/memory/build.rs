//! Puts the memory map of the machine the target runs on (`memory.x`) where
//! cortex-m-rt's `link.x` finds it: the LM3S6965 for thumbv7m, the nRF51822
//! of the micro:bit for thumbv6m. It also names the chip for the code, as
//! `cfg(chip = "lm3s6965")` or `cfg(chip = "nrf51822")`.

use std::path::PathBuf;

/// Writes `memory.x` and names the chip.
pub fn main() {
    let target = std::env::var("TARGET").unwrap_or_default();
    println!("cargo::rustc-check-cfg=cfg(chip, values(\"lm3s6965\", \"nrf51822\"))");
    let (chip, memory): (&str, &[u8]) = match target.as_str() {
        "thumbv7m-none-eabi" => ("lm3s6965", include_bytes!("lm3s6965.x")),
        "thumbv6m-none-eabi" => ("nrf51822", include_bytes!("nrf51822.x")),
        other => {
            panic!("no memory map for target `{other}` (thumbv7m-none-eabi or thumbv6m-none-eabi)")
        }
    };
    println!("cargo::rustc-cfg=chip=\"{chip}\"");
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap());
    std::fs::write(out.join("memory.x"), memory).unwrap();
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=../memory");
}

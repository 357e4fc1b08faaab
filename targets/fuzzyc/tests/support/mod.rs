//! What the tests that talk to `fuzzyc robot` share.

use std::io::BufRead;
use std::process::{Child, Command, Stdio};

/// Starts `fuzzyc robot` on a loopback port the system picks (so parallel
/// tests never race for one) with `extra` arguments, and returns the child
/// and the address it printed.
pub fn spawn_robot(extra: &[&str]) -> (Child, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_fuzzyc"))
        .args(["robot", "--tcp", "127.0.0.1:0"])
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start fuzzyc robot");
    let mut line = String::new();
    std::io::BufReader::new(child.stderr.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let addr = line
        .split_whitespace()
        .find(|w| w.starts_with("127.0.0.1:"))
        .unwrap_or_else(|| panic!("no address in `{line}`"))
        .to_string();
    (child, addr)
}

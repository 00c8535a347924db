//! Helpers shared by the integration tests that run the binary.

use std::process::Command;

/// Runs `kedsweep ARGS`: (exit code, stdout, stderr).
pub fn kedsweep(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_kedsweep"))
        .args(args)
        .output()
        .expect("the kedsweep binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).expect("UTF-8 stdout"),
        String::from_utf8(out.stderr).expect("UTF-8 stderr"),
    )
}

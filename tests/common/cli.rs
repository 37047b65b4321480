//! Helpers for tests that run the `mimic` binary: run it, check that it
//! succeeded, and a scratch folder per test binary.

use std::path::PathBuf;
use std::process::{Command, Output};

/// Runs the `mimic` binary with `args`.
pub fn mimic(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mimic"))
        .args(args)
        .output()
        .unwrap()
}

/// A path `name` in a scratch folder of this test process, tagged `tag`.
pub fn tmp(tag: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mimic-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Asserts that the run succeeded (showing its stderr if not); its stdout.
pub fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

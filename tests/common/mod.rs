//! Shared helpers for integration tests: locating the reference data in
//! `../shared` (or `$MIMIC_SHARED`).
#![allow(dead_code)]

pub mod builtin;
pub mod cli;
pub mod faces;
pub mod photos;

use std::io::Write;
use std::path::PathBuf;

/// The shared reference folder: `$MIMIC_SHARED`, else `../shared` beside the checkout.
pub fn shared_dir() -> PathBuf {
    match std::env::var_os("MIMIC_SHARED") {
        Some(p) => PathBuf::from(p),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared"),
    }
}

/// `shared/<sub>` if it exists. If not: fails the test when
/// `MIMIC_REQUIRE_REFERENCE=1`, otherwise prints a visible
/// `skipped: reference data not found` (past the test harness' capture) and
/// returns `None`.
pub fn reference(sub: &str) -> Option<PathBuf> {
    let path = shared_dir().join(sub);
    if path.exists() {
        return Some(path);
    }
    if std::env::var("MIMIC_REQUIRE_REFERENCE").as_deref() == Ok("1") {
        panic!(
            "reference data {} not found and MIMIC_REQUIRE_REFERENCE=1",
            path.display()
        );
    }
    // Written to the process' stderr directly so `cargo test` shows it.
    let _ = writeln!(
        std::io::stderr(),
        "skipped: reference data not found ({})",
        path.display()
    );
    None
}

//! Shared by the integration tests: where the real data is.
#![allow(dead_code)]

use std::path::PathBuf;

/// `FEWIMU_DATA`, or `../shared/data` beside the repository. `None` (with a message) when
/// absent, except in CI (`CI` set), where the data must be there and the test fails.
pub fn data_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("FEWIMU_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data"));
    if dir.is_dir() {
        return Some(dir);
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "CI: the shared data is missing at {}",
        dir.display()
    );
    eprintln!(
        "skipped: no shared data at {} (set FEWIMU_DATA)",
        dir.display()
    );
    None
}

/// The bytes of a file below the data directory (panics with the path if it is missing
/// while the directory exists: a missing fixture is a test failure).
pub fn read(dir: &std::path::Path, rel: &str) -> Vec<u8> {
    let p = dir.join(rel);
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

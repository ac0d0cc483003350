//! Helpers shared by the CLI's integration tests: the repository root, running the binary, and
//! writing a design file into a per-test temporary folder.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;

/// The repository root (examples and robots are found from it).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs `luenberger ARGS` from the repository root: exit code, stdout, stderr. A panic is never an
/// acceptable outcome, whatever the input, so it fails the test here.
pub fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_luenberger")).args(args).current_dir(root()).output().unwrap();
    let err: String = String::from_utf8_lossy(&out.stderr).into();
    assert!(!err.contains("panicked"), "panic: {err}");
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stdout).into(), err)
}

/// Writes `text` to `name` in a temporary folder of this test binary (`tag` names the folder).
pub fn write_temp(tag: &str, name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("luenberger-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

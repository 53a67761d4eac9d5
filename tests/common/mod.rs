//! Helpers shared by the integration tests that run the real binary.
#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output};

/// Runs `goalbabble ARGS` in `dir`.
pub fn goalbabble(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_goalbabble"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

/// Runs it and expects success; its stdout.
pub fn ok(dir: &Path, args: &[&str]) -> String {
    let out = goalbabble(dir, args);
    assert!(
        out.status.success(),
        "goalbabble {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Runs it and expects failure; its stderr.
pub fn fails(dir: &Path, args: &[&str]) -> String {
    let out = goalbabble(dir, args);
    assert!(!out.status.success(), "goalbabble {args:?} should have failed");
    String::from_utf8(out.stderr).unwrap()
}

/// A file's text.
pub fn read(p: impl AsRef<Path>) -> String {
    std::fs::read_to_string(p.as_ref()).unwrap_or_else(|e| panic!("{}: {e}", p.as_ref().display()))
}

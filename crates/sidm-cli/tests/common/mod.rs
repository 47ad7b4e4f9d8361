//! Helpers shared by the CLI integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn sidm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sidm")).args(args).output().expect("run sidm")
}

pub fn sidm_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_sidm"));
    c.args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("run sidm")
}

/// `../shared/meshes/NAME` relative to the workspace root, or None (with a message) when
/// the shared folder is absent.
pub fn shared_mesh(name: &str) -> Option<PathBuf> {
    shared("meshes", name)
}

/// `../shared/assets/NAME` (the glTF and OBJ assets), or None with a message.
pub fn shared_asset(name: &str) -> Option<PathBuf> {
    shared("assets", name)
}

fn shared(folder: &str, name: &str) -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared").join(folder).join(name);
    if p.exists() {
        Some(p)
    } else {
        eprintln!("skipping: {} not found (../shared is absent)", p.display());
        None
    }
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "sidm failed: {}", stderr(o));
    serde_json::from_slice(&o.stdout).expect("stdout is one JSON object")
}

/// Assert the SPEC §6 bad-input contract: exit 2, exactly one line on stderr that names
/// `needle` (the file), no panic.
pub fn assert_bad_input(o: &Output, needle: &str) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "exit code for {needle}: stderr {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line on stderr, got: {err}");
    assert!(err.contains(needle), "stderr names {needle}: {err}");
    assert!(!err.contains("panicked") && !err.contains("internal error"), "no panic: {err}");
}

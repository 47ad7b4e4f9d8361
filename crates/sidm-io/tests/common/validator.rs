//! The Khronos glTF-Validator (npm `gltf-validator`, run by scripts/validate-gltf.mjs) for the
//! tests of sidm-io and of the workspace root. It is found through SIDM_GLTF_VALIDATOR (its
//! node_modules folder, set by .ci/run); without it a test skips with a message, unless CI is
//! set: then it fails.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

pub fn validator() -> Option<PathBuf> {
    match std::env::var_os("SIDM_GLTF_VALIDATOR") {
        Some(p) if !p.is_empty() => Some(PathBuf::from(p)),
        _ if std::env::var_os("CI").is_some() => {
            panic!("CI is set but SIDM_GLTF_VALIDATOR is not: .ci/run installs gltf-validator and sets it")
        }
        _ => {
            eprintln!(
                "skipping: SIDM_GLTF_VALIDATOR is not set (the node_modules folder holding the npm package \
                 gltf-validator; .ci/run installs it)"
            );
            None
        }
    }
}

/// The validator's stdout over `files` (it exits 1 on errors: that is for the caller to judge).
pub fn run_validator(modules: &Path, files: &[PathBuf]) -> String {
    // from sidm-io's tests or from the workspace root's (which include this file too)
    let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let script = [here.join("scripts/validate-gltf.mjs"), here.join("../../scripts/validate-gltf.mjs")]
        .into_iter()
        .find(|p| p.is_file())
        .expect("scripts/validate-gltf.mjs");
    let run = Command::new("node")
        .arg(script)
        .arg(modules)
        .args(files)
        .output()
        .unwrap_or_else(|e| panic!("cannot run node (Node.js is needed for the validator): {e}"));
    let stdout = String::from_utf8_lossy(&run.stdout).into_owned();
    eprint!("{stdout}");
    assert!(
        matches!(run.status.code(), Some(0 | 1)),
        "validator failed ({}):\n{}",
        run.status,
        String::from_utf8_lossy(&run.stderr)
    );
    stdout
}

/// Every one of `files` 0 errors and 0 warnings (nothing when the validator is absent).
pub fn assert_valid(files: &[PathBuf]) {
    let Some(modules) = validator() else { return };
    let report = run_validator(&modules, files);
    let summaries: Vec<&str> = report.lines().filter(|l| l.contains(": errors=")).collect();
    assert_eq!(summaries.len(), files.len(), "one report per file expected:\n{report}");
    assert!(summaries.iter().all(|s| s.contains(": errors=0 warnings=0 ")), "{report}");
}

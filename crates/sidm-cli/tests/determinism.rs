//! Issue 7, determinism (ARCHITECTURE.md, "Invariants"): `simplify` with a ratio, with
//! `--budget`, and `lod`, each run with RAYON_NUM_THREADS=1 and 2, give byte-identical
//! outputs and identical JSON (times aside).
//!
//! ```text
//! for threads in 1, 2: run the command into its own folder DIR_threads
//! compare: the list of files written, the bytes of each mesh, the JSON with every
//!          `*_ms`/`time_ms` key removed and the folder replaced by "DIR"
//! ```

mod common;
use common::*;
use std::collections::BTreeMap;
use std::fs;
use std::path::Path;

/// Remove timing keys (their values differ run to run) everywhere in a JSON value.
fn strip_times(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            m.retain(|k, _| k != "time_ms" && !k.ends_with("_ms") && k != "seconds");
            m.values_mut().for_each(strip_times);
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(strip_times),
        _ => {}
    }
}

/// Every file of `dir`: name -> bytes, with JSON normalised (times removed, `dir` -> "DIR").
fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    for e in fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        let mut bytes = fs::read(&p).unwrap();
        if name.ends_with(".json") {
            let text = String::from_utf8(bytes).unwrap().replace(dir.to_str().unwrap(), "DIR");
            let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
            strip_times(&mut v);
            bytes = serde_json::to_vec_pretty(&v).unwrap();
        }
        out.insert(name, bytes);
    }
    out
}

/// Run `args` (with `{DIR}` replaced by a fresh folder) for 1 and 2 threads; the folders'
/// contents must be identical.
fn same_for_one_and_two_threads(args: &[&str]) {
    let root = tempfile::tempdir().unwrap();
    let mut snaps = Vec::new();
    for threads in ["1", "2"] {
        let dir = root.path().join(format!("t{threads}"));
        fs::create_dir(&dir).unwrap();
        let d = dir.to_str().unwrap();
        let a: Vec<String> = args.iter().map(|s| s.replace("{DIR}", d)).collect();
        let a: Vec<&str> = a.iter().map(|s| s.as_str()).collect();
        let o = sidm_env(&a, &[("RAYON_NUM_THREADS", threads)]);
        assert!(o.status.success(), "{args:?} with {threads} threads: {}", stderr(&o));
        snaps.push(snapshot(&dir));
    }
    let (a, b) = (&snaps[0], &snaps[1]);
    assert!(!a.is_empty(), "{args:?} wrote nothing");
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>(), "{args:?}: files written");
    for (name, bytes) in a {
        assert!(bytes == &b[name], "{args:?}: {name} differs between 1 and 2 threads");
    }
}

#[test]
fn issue_7_simplify_ratio_same_bytes_for_one_and_two_threads() {
    let Some(src) = shared_mesh("spot.obj") else { return };
    let src = src.to_str().unwrap();
    same_for_one_and_two_threads(&[
        "simplify",
        src,
        "{DIR}/out.obj",
        "--ratio",
        "0.1",
        "--report",
        "{DIR}/r.json",
        "--quiet",
    ]);
    same_for_one_and_two_threads(&["simplify", src, "{DIR}/out.glb", "--ratio", "0.3", "--quiet"]);
    // the demo mesh needs no file: always runs
    same_for_one_and_two_threads(&["simplify", "demo:", "{DIR}/demo.ply", "--ratio", "0.05", "--quiet"]);
}

#[test]
fn issue_7_simplify_budget_same_bytes_for_one_and_two_threads() {
    let Some(src) = shared_mesh("spot.obj") else { return };
    same_for_one_and_two_threads(&[
        "simplify",
        src.to_str().unwrap(),
        "{DIR}/out.obj",
        "--budget",
        "0.05",
        "--report",
        "{DIR}/r.json",
        "--quiet",
    ]);
}

#[test]
fn issue_7_lod_same_bytes_for_one_and_two_threads() {
    let Some(src) = shared_mesh("spot.obj") else { return };
    same_for_one_and_two_threads(&[
        "lod",
        src.to_str().unwrap(),
        "--budgets",
        "0.02,0.05",
        "--out-dir",
        "{DIR}",
    ]);
}

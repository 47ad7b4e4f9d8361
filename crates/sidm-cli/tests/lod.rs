//! `sidm lod` (issue 6): LOD chains by SIDM budgets in one decimation pass, batch mode over
//! files and directories, the per-level summary, the error contract and determinism.

mod common;

use common::{assert_bad_input, json, shared_mesh, sidm, sidm_env, stderr};
use serde_json::Value;
use std::path::Path;

const BUDGETS: &str = "0.01,0.03,0.1";

fn run_lod(inputs: &[&str], budgets: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    let out = out.to_str().unwrap();
    let mut args = vec!["lod"];
    args.extend_from_slice(inputs);
    args.extend_from_slice(&["--budgets", budgets, "--out-dir", out, "--quiet"]);
    args.extend_from_slice(extra);
    sidm(&args)
}

fn read_json(p: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))).unwrap()
}

/// The chain of one shared mesh: faces decrease level to level, every level's SIDM measured
/// by `sidm compare` is within its budget, the summary has the documented keys.
fn chain_on(name: &str) {
    let Some(src) = shared_mesh(name) else { return };
    let dir = tempfile::tempdir().unwrap();
    let v = json(&run_lod(&[src.to_str().unwrap()], BUDGETS, dir.path(), &["--json"]));
    assert_eq!(v["failed"].as_array().unwrap().len(), 0);
    let stem = name.trim_end_matches(".obj");
    let summary = read_json(&dir.path().join(format!("{stem}_lod.json")));
    assert_eq!(summary, v["files"][0].as_object().map(|o| Value::Object(o.clone())).unwrap());
    for key in ["h_source", "bins", "time_ms", "levels", "file", "floor_faces"] {
        assert!(summary.get(key).is_some(), "{name}: key {key}");
    }
    let levels = summary["levels"].as_array().unwrap();
    assert_eq!(levels.len(), 4, "{name}: level 0 and one per budget");
    let budgets = [0.01, 0.03, 0.1];
    for (k, l) in levels.iter().enumerate() {
        for key in [
            "level",
            "budget",
            "faces",
            "vertices",
            "sidm",
            "h_other",
            "hausdorff_max",
            "hausdorff_rms",
            "reused",
            "file",
        ] {
            assert!(l.get(key).is_some(), "{name} level {k}: key {key}");
        }
        assert_eq!(l["level"], k);
        let file = dir.path().join(l["file"].as_str().unwrap());
        assert!(file.exists(), "{}", file.display());
        if k == 0 {
            continue;
        }
        let (faces, prev) = (l["faces"].as_u64().unwrap(), levels[k - 1]["faces"].as_u64().unwrap());
        if l["reused"].as_bool().unwrap() {
            assert_eq!(faces, prev, "{name} level {k}: a reused level equals the previous one");
        } else {
            assert!(faces < prev, "{name} level {k}: {faces} faces, previous {prev}");
        }
        assert_eq!(l["budget"].as_f64().unwrap(), budgets[k - 1]);
        let c = json(&sidm(&["compare", src.to_str().unwrap(), file.to_str().unwrap(), "--json"]));
        let s = c["sidm"].as_f64().unwrap();
        assert!(s <= budgets[k - 1], "{name} level {k}: compare SIDM {s} > budget {}", budgets[k - 1]);
        assert!(
            (s - l["sidm"].as_f64().unwrap()).abs() < 1e-9,
            "{name} level {k}: summary {} vs compare {s}",
            l["sidm"]
        );
        let h = l["hausdorff_max"].as_f64().unwrap();
        // Every level holds the default error bound (SPEC §5.7), as `compare --geometric`
        // measures it.
        assert!(h > 0.0 && h <= 0.01, "{name} level {k}: hausdorff_max {h}");
        assert_eq!(l["max_error"], 0.01, "{name} level {k}");
        let g =
            json(&sidm(&["compare", src.to_str().unwrap(), file.to_str().unwrap(), "--geometric", "--json"]));
        let hg = g["hausdorff_max"].as_f64().unwrap();
        assert!((hg - h).abs() <= 1e-12 * h, "{name} level {k}: summary {h} vs compare --geometric {hg}");
    }
    // The coarsest level removes most of the faces.
    assert!(levels[3]["faces"].as_u64().unwrap() < levels[0]["faces"].as_u64().unwrap() / 2);
}

#[test]
fn issue_6_chain_on_bunny() {
    chain_on("bunny.obj");
}

#[test]
fn issue_6_chain_on_spot() {
    chain_on("spot.obj");
}

#[test]
fn issue_6_chain_on_nefertiti() {
    chain_on("nefertiti.obj");
}

/// Level 1 starts from the source under the same rule as `simplify --budget B_1`.
#[test]
fn issue_6_first_level_equals_simplify_with_the_first_budget() {
    let Some(src) = shared_mesh("spot.obj") else { return };
    let dir = tempfile::tempdir().unwrap();
    let o = run_lod(&[src.to_str().unwrap()], "0.1,0.02", dir.path(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let single = dir.path().join("single.obj");
    let o =
        sidm(&["simplify", src.to_str().unwrap(), single.to_str().unwrap(), "--budget", "0.02", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read(single).unwrap(), std::fs::read(dir.path().join("spot_lod1.obj")).unwrap());
}

#[test]
fn issue_6_demo_with_glb_and_msft_lod() {
    let dir = tempfile::tempdir().unwrap();
    let o = run_lod(&["demo:"], "0.02,0.2", dir.path(), &["--batch", "0.1", "--format", "glb"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = read_json(&dir.path().join("demo_lod.json"));
    let levels = s["levels"].as_array().unwrap();
    assert_eq!(levels.len(), 3);
    for k in 0..3 {
        assert!(dir.path().join(format!("demo_lod{k}.glb")).exists());
    }
    let lods = dir.path().join("demo_lods.glb");
    assert_eq!(s["lods_file"], "demo_lods.glb");
    let coverage: Vec<f64> =
        s["screen_coverage"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert_eq!(coverage.len(), s["lods_levels"].as_array().unwrap().len());
    assert!(coverage.windows(2).all(|w| w[1] < w[0]), "{coverage:?}");
    // The container reads back as the finest level (a reader without MSFT_lod sees LOD0).
    let info = json(&sidm(&["info", lods.to_str().unwrap(), "--json"]));
    assert_eq!(info["faces"], levels[0]["faces"]);
    let bytes = std::fs::read(&lods).unwrap();
    assert!(String::from_utf8_lossy(&bytes).contains("MSFT_lod"));
}

/// Two good files and a bad one in a directory: the good ones are written, the bad one is
/// named on stderr and writes nothing, exit 1.
#[test]
fn issue_6_batch_directory_with_a_bad_file() {
    let (Some(spot), Some(fandisk)) = (shared_mesh("spot.obj"), shared_mesh("fandisk.obj")) else { return };
    let input = tempfile::tempdir().unwrap();
    std::fs::copy(spot, input.path().join("a_spot.obj")).unwrap();
    std::fs::copy(fandisk, input.path().join("c_fandisk.obj")).unwrap();
    std::fs::write(input.path().join("b_bad.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 9\n").unwrap();
    std::fs::write(input.path().join("readme.txt"), "not a mesh\n").unwrap();
    let out = tempfile::tempdir().unwrap();
    let out_dir = out.path().join("new/lods");
    let o = sidm(&[
        "lod",
        input.path().to_str().unwrap(),
        "--budgets",
        "0.03,0.1",
        "--out-dir",
        out_dir.to_str().unwrap(),
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.lines().any(|l| l.contains("b_bad.obj")), "the bad file is named: {err}");
    assert!(!err.contains("panicked"), "{err}");
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("a_spot.obj") && table.contains("c_fandisk.obj"), "{table}");
    let mut names: Vec<String> = std::fs::read_dir(&out_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut expected = Vec::new();
    for stem in ["a_spot", "c_fandisk"] {
        expected.push(format!("{stem}_lod.json"));
        expected.extend((0..3).map(|k| format!("{stem}_lod{k}.obj")));
    }
    expected.sort();
    assert_eq!(names, expected);
}

#[test]
fn issue_6_bad_budgets_are_usage_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    for budgets in ["0.1,0.1", "-0.1", "0.01,nan", "inf", "x"] {
        let o = sidm(&["lod", "demo:", "--budgets", budgets, "--out-dir", out.to_str().unwrap()]);
        assert_bad_input(&o, "budget");
        assert!(!out.exists(), "nothing written for {budgets}");
    }
    let o = sidm(&[
        "lod",
        "demo:",
        "--budgets",
        "0.1",
        "--attribute-weight",
        "-1",
        "--out-dir",
        out.to_str().unwrap(),
    ]);
    assert_bad_input(&o, "attribute-weight");
    assert!(!out.exists());
    for e in ["-0.1", "nan", "1.5"] {
        let o =
            sidm(&["lod", "demo:", "--budgets", "0.1", "--max-error", e, "--out-dir", out.to_str().unwrap()]);
        assert_bad_input(&o, "max-error");
        assert!(!out.exists(), "nothing written for --max-error {e}");
    }
    // A lone bad input file: exit 2, one line naming it.
    let bad = dir.path().join("bad.obj");
    std::fs::write(&bad, "v 0 0 nan\n").unwrap();
    let o = sidm(&["lod", bad.to_str().unwrap(), "--budgets", "0.1", "--out-dir", out.to_str().unwrap()]);
    assert_bad_input(&o, "bad.obj");
    assert!(!out.exists());
}

/// The outputs (meshes and summaries without their timings) do not depend on the thread
/// count, in batch mode too.
#[test]
fn issue_6_identical_outputs_for_one_and_two_threads() {
    let (Some(spot), Some(fandisk)) = (shared_mesh("spot.obj"), shared_mesh("fandisk.obj")) else { return };
    let dirs: Vec<_> = (0..2).map(|_| tempfile::tempdir().unwrap()).collect();
    for (threads, dir) in ["1", "2"].iter().zip(&dirs) {
        let o = sidm_env(
            &[
                "lod",
                spot.to_str().unwrap(),
                fandisk.to_str().unwrap(),
                "--budgets",
                BUDGETS,
                "--out-dir",
                dir.path().to_str().unwrap(),
                "--quiet",
            ],
            &[("RAYON_NUM_THREADS", threads)],
        );
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let mut names: Vec<_> =
        std::fs::read_dir(dirs[0].path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    names.sort();
    assert_eq!(names.len(), 10);
    for n in names {
        let (a, b) = (dirs[0].path().join(&n), dirs[1].path().join(&n));
        if n.to_string_lossy().ends_with(".json") {
            let (mut x, mut y) = (read_json(&a), read_json(&b));
            x.as_object_mut().unwrap().remove("time_ms");
            y.as_object_mut().unwrap().remove("time_ms");
            assert_eq!(x, y, "{n:?}");
        } else {
            assert!(std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap(), "{n:?} differs");
        }
    }
}

//! Issue 5 through the CLI: `sidm simplify --budget B` on the shared meshes, checked by
//! `sidm compare` from scratch; determinism of output and report; usage errors.

mod common;
use common::*;
use std::fs;

/// Run `simplify --budget` and check the written mesh with `sidm compare` (exact mode).
fn budget_run(name: &str, budget: &str) -> Option<serde_json::Value> {
    let src = shared_mesh(name)?;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.obj");
    let rep = dir.path().join("report.json");
    let o = sidm(&[
        "simplify",
        src.to_str().unwrap(),
        out.to_str().unwrap(),
        "--budget",
        budget,
        "--report",
        rep.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{name}: {}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&fs::read(&rep).unwrap()).unwrap();
    let b: f64 = budget.parse().unwrap();
    let cmp = json(&sidm(&["compare", src.to_str().unwrap(), out.to_str().unwrap(), "--json"]));
    let s = cmp["sidm"].as_f64().unwrap();
    assert!(r["image_error"].is_null() && r["image_budget"].is_null());
    assert!(s <= b, "{name}: SIDM of the written mesh {s} > budget {b}");
    assert!((s - r["sidm"].as_f64().unwrap()).abs() < 1e-9, "{name}: report says {}, compare {s}", r["sidm"]);
    assert_eq!(cmp["bins"], r["bins"]);
    let faces_in = r["input"]["faces"].as_u64().unwrap();
    let faces_out = r["output"]["faces"].as_u64().unwrap();
    assert!(faces_out < faces_in, "{name}: nothing removed");
    // A checkpoint past the chosen one exceeds the budget, or the floor was reached.
    let later_fail = r["checkpoints"]
        .as_array()
        .unwrap()
        .iter()
        .any(|c| c["faces"].as_u64().unwrap() < faces_out && c["passed"] == false);
    assert!(later_fail || r["stop"] == "FloorReached", "{name}: {}", r["stop"]);
    for c in r["checkpoints"].as_array().unwrap() {
        for k in ["faces", "sidm", "passed", "h_q", "vertices"] {
            assert!(c.get(k).is_some(), "checkpoint key {k}");
        }
    }
    for k in ["collapse", "saliency", "bisection", "total"] {
        assert!(r["time_ms"][k].as_f64().is_some(), "time_ms.{k}");
    }
    Some(r)
}

#[test]
fn issue_5_budget_on_nefertiti() {
    budget_run("nefertiti.obj", "0.05");
}

#[test]
fn issue_5_budget_on_bunny() {
    budget_run("bunny.obj", "0.05");
}

#[test]
fn issue_5_budget_on_igea() {
    budget_run("igea.obj", "0.05");
}

/// Same budget, same input: byte-identical output and report (times aside) for 1 and 2
/// threads.
#[test]
fn issue_5_deterministic_for_one_and_two_threads() {
    let Some(src) = shared_mesh("bunny.obj") else { return };
    let dir = tempfile::tempdir().unwrap();
    let mut outs = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path().join(format!("out{threads}.obj"));
        let rep = dir.path().join(format!("rep{threads}.json"));
        let o = sidm_env(
            &[
                "simplify",
                src.to_str().unwrap(),
                out.to_str().unwrap(),
                "--budget",
                "0.05",
                "--report",
                rep.to_str().unwrap(),
                "--quiet",
            ],
            &[("RAYON_NUM_THREADS", threads)],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let mut r: serde_json::Value = serde_json::from_slice(&fs::read(&rep).unwrap()).unwrap();
        r.as_object_mut().unwrap().remove("time_ms");
        for k in ["input", "output"] {
            r[k].as_object_mut().unwrap().remove("file");
        }
        outs.push((fs::read(&out).unwrap(), r));
    }
    assert!(outs[0].0 == outs[1].0, "output bytes differ between 1 and 2 threads");
    assert_eq!(outs[0].1, outs[1].1, "reports differ between 1 and 2 threads");
}

#[test]
fn issue_5_budget_zero_and_huge_on_the_demo() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("z.obj");
    let o = sidm(&["simplify", "demo:", out.to_str().unwrap(), "--budget", "0", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&sidm(&["info", out.to_str().unwrap(), "--json"]));
    assert_eq!(v["faces"], 81920, "budget 0 returns the input unchanged");
    let o =
        sidm(&["simplify", "demo:", out.to_str().unwrap(), "--budget", "1000", "--ratio", "0.3", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&sidm(&["info", out.to_str().unwrap(), "--json"]));
    let f = v["faces"].as_u64().unwrap();
    assert!(f.abs_diff(24576) <= 1, "a huge budget stops at the floor: {f}");
}

#[test]
fn issue_5_bad_budget_is_a_usage_error() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.obj");
    for b in ["-0.1", "nan", "abc", "inf"] {
        let o = sidm(&["simplify", "demo:", out.to_str().unwrap(), "--budget", b]);
        assert_eq!(o.status.code(), Some(2), "--budget {b}: {}", stderr(&o));
        assert_eq!(stderr(&o).trim_end().lines().count(), 1, "{}", stderr(&o));
        assert!(!out.exists(), "no output written for --budget {b}");
    }
    let o = sidm(&["simplify", "demo:", out.to_str().unwrap(), "--batch", "0.1"]);
    assert_eq!(o.status.code(), Some(2), "--batch needs --budget: {}", stderr(&o));
}

#[test]
fn issue_5_degenerate_source_is_refused_with_a_hint() {
    // A regular icosahedron: every vertex alike, so the saliency is constant.
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("ico.obj");
    sidm_io::write_mesh(&src, &sidm_mesh::shapes::icosphere(0, 1.0)).unwrap();
    let out = dir.path().join("o.obj");
    let o = sidm(&["simplify", src.to_str().unwrap(), out.to_str().unwrap(), "--budget", "0.05"]);
    assert_bad_input(&o, "ico.obj");
    assert!(stderr(&o).contains("degenerate saliency") && stderr(&o).contains("--faces"), "{}", stderr(&o));
    assert!(!out.exists());
}

/// Issue 8: `--image-budget` on nefertiti: `compare --image` of the output is within it,
/// with a failing checkpoint past it in the report.
#[test]
fn issue_8_image_budget_on_nefertiti() {
    let Some(src) = shared_mesh("nefertiti.obj") else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("img.obj");
    let rep = dir.path().join("img.json");
    let (s, o, r) = (src.to_str().unwrap(), out.to_str().unwrap(), rep.to_str().unwrap());
    let run = sidm(&["simplify", s, o, "--image-budget", "0.01", "--report", r, "--quiet"]);
    assert!(run.status.success(), "{}", stderr(&run));
    let r: serde_json::Value = serde_json::from_slice(&fs::read(&rep).unwrap()).unwrap();
    let v = json(&sidm(&["compare", s, o, "--image", "--json"]));
    let e = v["image_error"].as_f64().unwrap();
    assert!(e <= 0.01, "image error of the written mesh {e}");
    assert!(
        (e - r["image_error"].as_f64().unwrap()).abs() < 1e-6,
        "report {} vs compare {e}",
        r["image_error"]
    );
    let faces_out = r["output"]["faces"].as_u64().unwrap();
    let later_fail = r["checkpoints"]
        .as_array()
        .unwrap()
        .iter()
        .any(|c| c["faces"].as_u64().unwrap() < faces_out && c["passed"] == false);
    assert!(later_fail, "a failing checkpoint past the output");
    assert!(r["sidm"].is_null() && r["budget"].is_null());
}

//! Issue 5 through the CLI: `sidm simplify --budget B` on the shared meshes, checked by
//! `sidm compare` from scratch; determinism of output and report; usage errors. Issue 22:
//! estimated checkpoints (SPEC §5.4). Issue 19: the error bound `--max-error` (SPEC §5.7),
//! as a guard of every budget and as a stop rule of its own.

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
    check_estimates(name, &r);
    // The default guard (SPEC §5.7), verified on the written mesh as `compare --geometric`.
    assert_eq!(r["max_error"], 0.01);
    check_geometric(name, &src, &out, &r, 0.01);
    Some(r)
}

/// SPEC §5.4 in a report: every entry says whether its values are estimated, the written
/// state is exact, and so is the first evaluated state past it (which fails).
fn check_estimates(name: &str, r: &serde_json::Value) {
    assert_eq!(r["chosen"]["estimated"], false, "{name}: the output's values are exact");
    let chosen = r["chosen"]["collapses"].as_u64().unwrap();
    let mut all: Vec<&serde_json::Value> = r["checkpoints"].as_array().unwrap().iter().collect();
    all.extend(r["bisection"].as_array().unwrap());
    for c in &all {
        assert!(c["estimated"].is_boolean(), "{name}: 'estimated' on every entry: {c}");
    }
    let past = all
        .iter()
        .filter(|c| c["collapses"].as_u64().unwrap() > chosen)
        .min_by_key(|c| c["collapses"].as_u64());
    if let Some(p) = past {
        assert_eq!(p["estimated"], false, "{name}: the state past the output is exact: {p}");
        assert_eq!(p["passed"], false, "{name}: {p}");
    }
}

/// The report's `hausdorff_max` is what `sidm compare --geometric` measures on the written
/// mesh, and within `bound`.
fn check_geometric(
    name: &str,
    src: &std::path::Path,
    out: &std::path::Path,
    r: &serde_json::Value,
    bound: f64,
) {
    let g = json(&sidm(&["compare", src.to_str().unwrap(), out.to_str().unwrap(), "--geometric", "--json"]));
    let h = g["hausdorff_max"].as_f64().unwrap();
    assert!(h <= bound, "{name}: Hausdorff max of the written mesh {h} > {bound}");
    let reported = r["hausdorff_max"].as_f64().unwrap();
    assert!((reported - h).abs() <= 1e-12 * h, "{name}: report {reported} vs compare --geometric {h}");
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

/// Issue 19: `--max-error E` alone is the stop rule: the written mesh is within E
/// (`compare --geometric`), and a state past it exceeds E unless the floor was reached.
#[test]
fn issue_19_max_error_alone_is_a_stop_rule() {
    let Some(src) = shared_mesh("bunny.obj") else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("e.obj");
    let rep = dir.path().join("e.json");
    let (s, o, rp) = (src.to_str().unwrap(), out.to_str().unwrap(), rep.to_str().unwrap());
    let run = sidm(&["simplify", s, o, "--max-error", "0.002", "--report", rp, "--quiet"]);
    assert!(run.status.success(), "{}", stderr(&run));
    let r: serde_json::Value = serde_json::from_slice(&fs::read(&rep).unwrap()).unwrap();
    assert_eq!(r["max_error"], 0.002);
    assert!(r["sidm"].is_null() && r["budget"].is_null());
    check_geometric("bunny.obj", &src, &out, &r, 0.002);
    check_estimates("bunny.obj", &r);
    let faces = r["output"]["faces"].as_u64().unwrap();
    assert!(faces < 69451 / 2, "{faces}: far below half the faces within 0.2 % of the diagonal");
    // With a floor above that: the floor.
    let run = sidm(&["simplify", s, o, "--max-error", "0.002", "--ratio", "0.6", "--report", rp, "--quiet"]);
    assert!(run.status.success(), "{}", stderr(&run));
    let r: serde_json::Value = serde_json::from_slice(&fs::read(&rep).unwrap()).unwrap();
    assert_eq!(r["stop"], "FloorReached");
    assert!(r["output"]["faces"].as_u64().unwrap().abs_diff(41671) <= 1, "{}", r["output"]);
}

/// Issue 19: the default guard of a budget binds where the budget alone would go further;
/// `--max-error 1` turns it off.
#[test]
fn issue_19_the_guard_binds_and_turns_off() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("g.obj");
    let rep = dir.path().join("g.json");
    let (o, rp) = (out.to_str().unwrap(), rep.to_str().unwrap());
    let run = sidm(&[
        "simplify",
        "demo:",
        o,
        "--budget",
        "1000",
        "--max-error",
        "0.003",
        "--report",
        rp,
        "--quiet",
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    let r: serde_json::Value = serde_json::from_slice(&fs::read(&rep).unwrap()).unwrap();
    let guarded = r["output"]["faces"].as_u64().unwrap();
    assert!(r["hausdorff_max"].as_f64().unwrap() <= 0.003);
    assert!(r["notes"].to_string().contains("error bound"), "{}", r["notes"]);
    let run =
        sidm(&["simplify", "demo:", o, "--budget", "1000", "--max-error", "1", "--report", rp, "--quiet"]);
    assert!(run.status.success(), "{}", stderr(&run));
    let r: serde_json::Value = serde_json::from_slice(&fs::read(&rep).unwrap()).unwrap();
    assert!(r["hausdorff_max"].is_null() && r["max_error"] == 1.0);
    assert_eq!(r["stop"], "FloorReached");
    assert!(r["output"]["faces"].as_u64().unwrap() < guarded);
}

#[test]
fn issue_19_bad_max_error_is_a_usage_error() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.obj");
    for e in ["-0.1", "nan", "1.5", "abc"] {
        for extra in [&[][..], &["--budget", "0.05"][..], &["--ratio", "0.5"][..]] {
            let mut args = vec!["simplify", "demo:", out.to_str().unwrap(), "--max-error", e];
            args.extend(extra);
            let o = sidm(&args);
            assert_eq!(o.status.code(), Some(2), "--max-error {e} {extra:?}: {}", stderr(&o));
            assert_eq!(stderr(&o).trim_end().lines().count(), 1, "{}", stderr(&o));
            assert!(!out.exists(), "no output written for --max-error {e}");
        }
    }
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

//! Issue 3 through the CLI: face targets, the report, usage errors, non-manifold input,
//! determinism across thread counts.

mod common;
use common::*;
use std::fs;

#[test]
fn issue_3_simplify_bunny_to_10_percent_with_report() {
    let Some(src) = shared_mesh("bunny.obj") else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("b.ply");
    let rep = dir.path().join("r.json");
    let o = sidm(&[
        "simplify",
        src.to_str().unwrap(),
        out.to_str().unwrap(),
        "--faces",
        "6945",
        "--report",
        rep.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&fs::read(&rep).unwrap()).unwrap();
    assert_eq!(r["input"]["faces"], 69451);
    let f = r["output"]["faces"].as_u64().unwrap();
    assert!(f.abs_diff(6945) <= 1, "{f}");
    for k in ["load", "init", "collapse", "write", "total"] {
        assert!(r["time_ms"][k].as_f64().unwrap() >= 0.0, "time_ms.{k}");
    }
    assert!(r["decimation"]["max_error"].as_f64().unwrap() > 0.0);
    for k in ["frozen", "link", "normal_turn", "fold", "quality", "seam", "uv_flip"] {
        assert!(r["decimation"]["rejections"][k].as_u64().is_some(), "rejections.{k}");
    }
    let v = json(&sidm(&["info", out.to_str().unwrap(), "--json"]));
    assert_eq!(v["faces"].as_u64().unwrap(), f);
    assert_eq!(v["non_manifold_edges"], 0);
    assert_eq!(v["boundary_loops"], 5, "holes kept");
}

#[test]
fn issue_3_default_keeps_half_the_faces() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("half.obj");
    let o = sidm(&["simplify", "demo:", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stdout.is_empty(), "--quiet prints nothing");
    let v = json(&sidm(&["info", out.to_str().unwrap(), "--json"]));
    assert!(v["faces"].as_u64().unwrap().abs_diff(40960) <= 1);
    assert_eq!((v["euler_characteristic"].as_i64(), v["components"].as_u64()), (Some(2), Some(1)));
}

#[test]
fn issue_3_usage_errors_exit_2_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.obj");
    let o_str = out.to_str().unwrap();
    for args in [
        vec!["simplify", "demo:", o_str, "--ratio", "0"],
        vec!["simplify", "demo:", o_str, "--ratio", "1.5"],
        vec!["simplify", "demo:", o_str, "--ratio", "-0.5"],
        vec!["simplify", "demo:", o_str, "--faces", "0"],
        vec!["simplify", "demo:", o_str, "--faces", "10", "--ratio", "0.5"],
        vec!["simplify", "demo:"],
    ] {
        let o = sidm(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert_eq!(stderr(&o).trim_end().lines().count(), 1, "{args:?}: {}", stderr(&o));
        assert!(!out.exists(), "{args:?} wrote an output");
    }
}

#[test]
fn issue_3_target_above_face_count_is_a_noop_with_a_note() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("same.obj");
    let o = sidm(&["simplify", "demo:", out.to_str().unwrap(), "--faces", "1000000"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("note:"), "{}", stderr(&o));
    let v = json(&sidm(&["info", out.to_str().unwrap(), "--json"]));
    assert_eq!(v["faces"], 81920);
}

#[test]
fn issue_3_non_manifold_input_is_decimated_without_crashing() {
    // A grid with two extra fins on one interior edge: a non-manifold edge.
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("nm.obj");
    let n = 20;
    let mut text = String::new();
    for j in 0..=n {
        for i in 0..=n {
            text += &format!(
                "v {} {} {}\n",
                i as f64 / n as f64,
                j as f64 / n as f64,
                0.01 * ((i * j) % 7) as f64
            );
        }
    }
    text += "v 0.5 0.5 0.5\nv 0.5 0.45 -0.5\n";
    let id = |i: usize, j: usize| j * (n + 1) + i + 1;
    for j in 0..n {
        for i in 0..n {
            text += &format!(
                "f {} {} {}\nf {} {} {}\n",
                id(i, j),
                id(i + 1, j),
                id(i + 1, j + 1),
                id(i, j),
                id(i + 1, j + 1),
                id(i, j + 1)
            );
        }
    }
    let (a, b) = (id(10, 10), id(11, 11));
    let (t1, t2) = ((n + 1) * (n + 1) + 1, (n + 1) * (n + 1) + 2);
    text += &format!("f {a} {b} {t1}\nf {b} {a} {t2}\n");
    fs::write(&src, text).unwrap();
    let before = json(&sidm(&["info", src.to_str().unwrap(), "--json"]));
    assert_eq!(before["non_manifold_edges"], 1);
    let out = dir.path().join("nm_out.obj");
    let o = sidm(&["simplify", src.to_str().unwrap(), out.to_str().unwrap(), "--ratio", "0.2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let after = json(&sidm(&["info", out.to_str().unwrap(), "--json"]));
    assert!(after["non_manifold_edges"].as_u64().unwrap() <= 1, "no new non-manifold edges");
    assert!(after["faces"].as_u64().unwrap() < before["faces"].as_u64().unwrap());
}

#[test]
fn issue_3_output_identical_for_one_and_two_threads() {
    let Some(src) = shared_mesh("fandisk.obj") else { return };
    let dir = tempfile::tempdir().unwrap();
    let mut bytes = Vec::new();
    for t in ["1", "2"] {
        let out = dir.path().join(format!("f{t}.obj"));
        let o = sidm_env(
            &["simplify", src.to_str().unwrap(), out.to_str().unwrap(), "--ratio", "0.1", "--quiet"],
            &[("RAYON_NUM_THREADS", t)],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        bytes.push(fs::read(&out).unwrap());
    }
    assert!(bytes[0] == bytes[1], "outputs differ between 1 and 2 threads");
}

#[test]
fn issue_3_failed_run_leaves_existing_output_intact() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("keep.obj");
    fs::write(&out, "previous content\n").unwrap();
    let bad = dir.path().join("bad.obj");
    fs::write(&bad, "v 0 0 0\nv 1 0 0\nv 0 1 nan\nf 1 2 3\n").unwrap();
    let o = sidm(&["simplify", bad.to_str().unwrap(), out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(fs::read_to_string(&out).unwrap(), "previous content\n");
}

/// A flat UV-mapped grid and a small square (a second part) 0.005 above it: `--prune`
/// removes the square once nothing else is left to collapse; without it the run stops and
/// the report says what blocked.
#[test]
fn issue_19_permissive_and_prune_flags_reach_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("parts.obj");
    let mut obj = String::new();
    // A 6 x 6 grid (the main part) and a small square above its middle.
    for j in 0..=6 {
        for i in 0..=6 {
            obj += &format!("v {} {} 0\n", i as f64 / 6.0, j as f64 / 6.0);
            obj += &format!("vt {} {}\n", i as f64 / 6.0, j as f64 / 6.0);
        }
    }
    for j in 0..6 {
        for i in 0..6 {
            let (a, b, c, d) = (j * 7 + i + 1, j * 7 + i + 2, (j + 1) * 7 + i + 2, (j + 1) * 7 + i + 1);
            obj += &format!("f {a}/{a} {b}/{b} {c}/{c}\nf {a}/{a} {c}/{c} {d}/{d}\n");
        }
    }
    obj += "v 0.5 0.5 0.005\nv 0.52 0.5 0.005\nv 0.52 0.52 0.005\nv 0.5 0.52 0.005\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n";
    obj += "f 50/50 51/51 52/52\nf 50/50 52/52 53/53\n";
    fs::write(&src, obj).unwrap();
    let (out, rep) = (dir.path().join("o.obj"), dir.path().join("r.json"));
    let run = |flags: &[&str]| {
        let mut args = vec!["simplify", src.to_str().unwrap(), out.to_str().unwrap(), "--faces", "1"];
        args.extend_from_slice(flags);
        args.extend_from_slice(&["--report", rep.to_str().unwrap()]);
        let o = sidm(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        let r: serde_json::Value = serde_json::from_slice(&fs::read(&rep).unwrap()).unwrap();
        (o, r["decimation"].clone())
    };
    let (o, d) = run(&["--permissive", "--prune"]);
    assert_eq!(d["pruned_parts"], 1, "{d}");
    assert_eq!(d["pruned_faces"], 2);
    assert!(stderr(&o).contains("1 parts removed whole (2 faces)"), "{}", stderr(&o));
    // Without --prune the square stays, and the run says which guarantees stopped it.
    let (o, d) = run(&[]);
    assert_eq!(
        (d["pruned_parts"].as_u64(), d["stop_reason"].as_str()),
        (Some(0), Some("NoValidCollapse")),
        "{d}"
    );
    let blocked: u64 = d["blocked"].as_object().unwrap().values().map(|v| v.as_u64().unwrap()).sum();
    assert!(blocked > 0, "{d}");
    assert!(stderr(&o).contains("edges left"), "{}", stderr(&o));
}

//! Issue 20 through the CLI: `simplify` and `lod` on glTF keep the scene (SPEC §5.9), the
//! report and the lod JSON list every mesh, `--compress` writes EXT_meshopt_compression,
//! and every output passes the Khronos validator with 0 errors and 0 warnings (when
//! SIDM_GLTF_VALIDATOR is set; .ci/run sets it).

mod common;

use common::*;
use std::path::{Path, PathBuf};
use std::process::Command;

fn asset(name: &str) -> Option<PathBuf> {
    shared_asset(name)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn doc(p: &Path) -> serde_json::Value {
    let b = std::fs::read(p).unwrap();
    if b.starts_with(b"glTF") {
        let len = u32::from_le_bytes(b[12..16].try_into().unwrap()) as usize;
        serde_json::from_slice(&b[20..20 + len]).unwrap()
    } else {
        serde_json::from_slice(&b).unwrap()
    }
}

fn node_names(v: &serde_json::Value) -> Vec<serde_json::Value> {
    v["nodes"].as_array().unwrap().iter().map(|n| n["name"].clone()).collect()
}

/// The validator's verdict on `files`: every one 0 errors, 0 warnings.
fn validate(files: &[PathBuf]) {
    let Some(modules) = std::env::var_os("SIDM_GLTF_VALIDATOR").filter(|v| !v.is_empty()) else {
        assert!(std::env::var_os("CI").is_none(), "CI is set but SIDM_GLTF_VALIDATOR is not");
        eprintln!("skipping the validator: SIDM_GLTF_VALIDATOR is not set");
        return;
    };
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scripts/validate-gltf.mjs");
    let o = Command::new("node").arg(script).arg(modules).args(files).output().expect("node");
    let out = String::from_utf8_lossy(&o.stdout);
    let summaries: Vec<&str> = out.lines().filter(|l| l.contains(": errors=")).collect();
    assert_eq!(summaries.len(), files.len(), "{out}");
    assert!(summaries.iter().all(|l| l.contains(": errors=0 warnings=0 ")), "{out}");
}

#[test]
fn issue_20_simplify_keeps_the_scene_and_reports_every_mesh() {
    let Some(input) = asset("ShapeCollection.glb") else { return };
    let dir = tempfile::tempdir().unwrap();
    let (out, report) = (dir.path().join("shapes.glb"), dir.path().join("r.json"));
    let o = sidm(&["simplify", s(&input), s(&out), "--ratio", "0.5", "--report", s(&report)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (a, b) = (doc(&input), doc(&out));
    assert_eq!(node_names(&a), node_names(&b));
    assert_eq!(a["nodes"], b["nodes"], "names, hierarchy, transforms");
    let r: serde_json::Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    let meshes = r["meshes"].as_array().unwrap();
    assert_eq!(meshes.len(), 6);
    for m in meshes {
        assert!(m["name"].is_string() && m["faces_in"].as_u64().unwrap() >= m["faces_out"].as_u64().unwrap());
        assert!(m["hausdorff_max"].as_f64().unwrap() < 0.05, "{m}");
    }
    assert!(r["output"]["faces"].as_u64().unwrap() < r["input"]["faces"].as_u64().unwrap());

    // a budget per mesh: every decimated mesh within it
    let o = sidm(&[
        "simplify",
        s(&input),
        s(&dir.path().join("b.glb")),
        "--budget",
        "0.05",
        "--report",
        s(&report),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    for m in r["meshes"].as_array().unwrap() {
        if let Some(x) = m["sidm"].as_f64() {
            assert!(x <= 0.05, "{m}");
        } else {
            assert!(m["kept"] == true, "{m}");
        }
    }
    validate(&[out, dir.path().join("b.glb")]);
}

#[test]
fn issue_20_attributes_compression_and_gltf_with_bin() {
    let dir = tempfile::tempdir().unwrap();
    let mut files = Vec::new();
    if let Some(knight) = asset("chr_knight.glb") {
        let out = dir.path().join("knight.gltf");
        let o = sidm(&["simplify", s(&knight), s(&out), "--ratio", "0.5", "--quiet"]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(dir.path().join("knight.bin").is_file(), ".gltf + .bin");
        let d = doc(&out);
        assert!(d["meshes"][0]["primitives"][0]["attributes"].get("COLOR_0").is_some(), "COLOR_0 kept");
        files.push(out);
    }
    for name in ["pirate.glb", "BoxMeshopt.glb"] {
        let Some(input) = asset(name) else { continue };
        let out = dir.path().join(format!("c-{name}"));
        let o = sidm(&["simplify", s(&input), s(&out), "--ratio", "0.3", "--compress", "--quiet"]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let d = doc(&out);
        let req = d["extensionsRequired"].as_array().unwrap();
        assert!(
            req.contains(&"EXT_meshopt_compression".into()) && req.contains(&"KHR_mesh_quantization".into())
        );
        // and it reads back (info decodes it)
        let o = sidm(&["info", s(&out), "--json"]);
        assert!(o.status.success(), "{}", stderr(&o));
        files.push(out);
    }
    // --compress needs a glTF OUT
    if let Some(input) = asset("pirate.glb") {
        let o = sidm(&["simplify", s(&input), s(&dir.path().join("x.obj")), "--compress"]);
        assert_bad_input(&o, "--compress");
    }
    validate(&files);
}

#[test]
fn issue_20_lod_keeps_the_node_tree_with_msft_lod_per_node() {
    let Some(input) = asset("ShapeCollection.glb") else { return };
    let dir = tempfile::tempdir().unwrap();
    let o = sidm(&[
        "lod",
        s(&input),
        "--budgets",
        "0.02,0.05",
        "--format",
        "glb",
        "--out-dir",
        s(dir.path()),
        "--batch",
        "0.1",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let a = doc(&input);
    let mut files = Vec::new();
    for k in 0..=2 {
        let p = dir.path().join(format!("ShapeCollection_lod{k}.glb"));
        assert_eq!(doc(&p)["nodes"], a["nodes"], "level {k}: the source's nodes");
        files.push(p);
    }
    let lods = dir.path().join("ShapeCollection_lods.glb");
    let d = doc(&lods);
    let n = a["nodes"].as_array().unwrap().len();
    let with_lods = (0..n).filter(|&i| d["nodes"][i]["extensions"]["MSFT_lod"]["ids"].is_array()).count();
    assert!(with_lods >= 1, "some node has coarser levels");
    for i in 0..n {
        assert_eq!(d["nodes"][i]["name"], a["nodes"][i]["name"]);
        assert_eq!(d["nodes"][i].get("translation"), a["nodes"][i].get("translation"));
        if let Some(ids) = d["nodes"][i]["extensions"]["MSFT_lod"]["ids"].as_array() {
            let cov = d["nodes"][i]["extras"]["MSFT_screencoverage"].as_array().unwrap();
            assert_eq!(cov.len(), ids.len() + 1);
        }
    }
    let j: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("ShapeCollection_lod.json")).unwrap()).unwrap();
    assert_eq!(j["meshes"].as_array().unwrap().len(), 6);
    assert_eq!(j["levels"].as_array().unwrap().len(), 3);
    files.push(lods);
    validate(&files);
}

/// A scene of cubes (salient entropy 0 each) under a budget: every mesh kept, noted.
#[test]
fn issue_20_degenerate_meshes_are_kept_in_budget_mode() {
    let Some(input) = asset("BoxVertexColors.glb") else { return };
    let dir = tempfile::tempdir().unwrap();
    let (out, report) = (dir.path().join("box.glb"), dir.path().join("r.json"));
    let o = sidm(&["simplify", s(&input), s(&out), "--budget", "0.05", "--report", s(&report), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("salient entropy is 0"), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    assert_eq!(r["meshes"][0]["kept"], true);
}

/// `--max-error E` alone on a scene (SPEC §5.7, §5.9): the stop rule per mesh, E a fraction
/// of the scene's world diagonal; the report gives the bound and each mesh's Hausdorff max;
/// `lod --max-error` holds it at every level of every mesh.
#[test]
fn issue_20_max_error_on_a_scene_simplify_and_lod() {
    let Some(input) = asset("ShapeCollection.glb") else { return };
    let dir = tempfile::tempdir().unwrap();
    let (out, report) = (dir.path().join("e.glb"), dir.path().join("e.json"));
    let o =
        sidm(&["simplify", s(&input), s(&out), "--max-error", "0.004", "--report", s(&report), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    assert_eq!(r["max_error"], 0.004);
    let mut decimated = 0;
    for m in r["meshes"].as_array().unwrap() {
        assert_eq!(m["max_error"], 0.004, "{m}");
        assert!(m["mesh_max_error"].as_f64().is_some(), "{m}");
        assert!(m["hausdorff_max"].as_f64().unwrap() <= 0.004 * (1.0 + 1e-9), "{m}");
        let (fi, fo) = (m["faces_in"].as_u64().unwrap(), m["faces_out"].as_u64().unwrap());
        if m["kept"] == false {
            decimated += 1;
            // stopped by the bound, not by the 1 % floor
            assert!(fo > fi / 100 + 2, "{m}");
        }
    }
    assert!(decimated > 0, "{r}");
    assert!(r["hausdorff_max"].as_f64().unwrap() <= 0.004 * (1.0 + 1e-9));

    let lod_dir = dir.path().join("lod");
    let o = sidm(&[
        "lod",
        s(&input),
        "--budgets",
        "0.05,0.2",
        "--format",
        "glb",
        "--out-dir",
        s(&lod_dir),
        "--batch",
        "0.1",
        "--max-error",
        "0.003",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value =
        serde_json::from_slice(&std::fs::read(lod_dir.join("ShapeCollection_lod.json")).unwrap()).unwrap();
    assert_eq!(j["max_error"], 0.003);
    for m in j["meshes"].as_array().unwrap() {
        assert_eq!(m["max_error"], 0.003, "{m}");
        for l in m["levels"].as_array().unwrap() {
            assert!(l["hausdorff_max"].as_f64().unwrap() <= 0.003 * (1.0 + 1e-9), "{m}");
        }
    }
    for l in j["levels"].as_array().unwrap() {
        assert!(l["hausdorff_max"].as_f64().unwrap() <= 0.003 * (1.0 + 1e-9), "{l}");
    }
    validate(&[out, lod_dir.join("ShapeCollection_lods.glb")]);
}

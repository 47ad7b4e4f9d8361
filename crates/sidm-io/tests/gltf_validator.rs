//! Our glTF/GLB output checked by the Khronos glTF-Validator (npm `gltf-validator`, run by
//! scripts/validate-gltf.mjs): 0 errors on sheen_cloth and human_neutral (UVs + normals),
//! a procedural two-material mesh, a textured one (file + embedded image), and 3-level
//! MSFT_lod chains (levels from sidm_qem::decimate at 50 % and 10 %).
//!
//! The validator is found through SIDM_GLTF_VALIDATOR (its node_modules folder, set by
//! .ci/run). Without it the test is skipped with a message, unless CI is set: then it fails.

mod common;

use common::validator::validator;

use sidm_io::{load_mesh, write_gltf_lods, write_mesh};
use sidm_mesh::Mesh;
use sidm_qem::{decimate, DecimateOptions};
use std::path::{Path, PathBuf};
use std::process::Command;

fn shared(name: &str) -> Option<PathBuf> {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/meshes")).join(name);
    if p.exists() {
        Some(p)
    } else {
        eprintln!("skipping {name}: {} not found (../shared/meshes is absent)", p.display());
        None
    }
}

/// Levels 100 %, 50 %, 10 % of `m`.
fn chain(m: &Mesh) -> Vec<Mesh> {
    let mut levels = vec![m.clone()];
    for ratio in [0.5, 0.1] {
        levels.push(decimate(m, &DecimateOptions { ratio, ..Default::default() }).unwrap().mesh);
    }
    levels
}

fn write_all(dir: &Path, stem: &str, m: &Mesh, lods: bool, files: &mut Vec<PathBuf>) {
    for ext in ["gltf", "glb"] {
        let p = dir.join(format!("{stem}.{ext}"));
        write_mesh(&p, m).unwrap();
        files.push(p);
    }
    if lods {
        let levels = chain(m);
        let refs: Vec<&Mesh> = levels.iter().collect();
        for ext in ["gltf", "glb"] {
            let p = dir.join(format!("{stem}-lod.{ext}"));
            write_gltf_lods(&p, &refs, &[0.5, 0.2, 0.05]).unwrap();
            files.push(p);
        }
    }
}

#[test]
fn khronos_validator_reports_no_errors() {
    let Some(modules) = validator() else { return };
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("src");
    let out = dir.path().join("out");
    std::fs::create_dir_all(&src).unwrap();
    std::fs::create_dir_all(&out).unwrap();
    let mut files = Vec::new();
    for (name, lods) in [("sheen_cloth.obj", false), ("human_neutral.obj", true)] {
        let Some(p) = shared(name) else { continue };
        let (m, _) = load_mesh(&p).unwrap();
        assert!(m.uv.is_some() && m.normals.is_some(), "{name}: UVs and normals expected");
        write_all(&out, name.trim_end_matches(".obj"), &m, lods, &mut files);
    }
    let names = sidm_mesh::MaterialSource::Names;
    write_all(&out, "two_material", &common::two_material(["red", "blue"], names), true, &mut files);
    write_all(&out, "textured", &common::textured(&src), true, &mut files);

    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scripts/validate-gltf.mjs");
    let run = Command::new("node")
        .arg(script)
        .arg(&modules)
        .args(&files)
        .output()
        .unwrap_or_else(|e| panic!("cannot run node (Node.js is needed for the validator): {e}"));
    let stdout = String::from_utf8_lossy(&run.stdout);
    let stderr = String::from_utf8_lossy(&run.stderr);
    let summaries: Vec<&str> = stdout.lines().filter(|l| l.contains(": errors=")).collect();
    eprint!("{stdout}");
    assert!(run.status.success(), "validator failed ({}):\n{stdout}\n{stderr}", run.status);
    assert_eq!(summaries.len(), files.len(), "one report per file expected:\n{stdout}\n{stderr}");
    assert!(summaries.iter().all(|s| s.contains(": errors=0 ")), "{stdout}");
}

/// Issue 20: every glTF of ../shared/assets and every fixture of `common/scenes.rs`,
/// written back as a scene (`.glb`, `.gltf` + `.bin`, plain and `--compress`ed) and as an
/// LOD chain per node (levels from sidm_qem::decimate at 50 % and 20 % for the meshes whose
/// streams the decimator carries; the others keep their one level): 0 errors and 0
/// warnings from the Khronos validator.
#[test]
fn issue_20_scene_outputs_have_no_errors_and_no_warnings() {
    use sidm_io::{read_gltf_scene, write_gltf_scene, write_gltf_scene_lods, SceneWriteOptions};
    if validator().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir_all(&out).unwrap();
    let mut files = Vec::new();
    for input in common::scenes::inputs(dir.path()) {
        let scene = read_gltf_scene(&input).unwrap();
        let stem = input.file_stem().unwrap().to_string_lossy().into_owned();
        let meshes: Vec<Option<&Mesh>> =
            scene.meshes.iter().map(|m| m.keep.is_none().then_some(&m.mesh)).collect();
        let cleaned: Vec<Option<Mesh>> = scene
            .meshes
            .iter()
            .map(|m| m.keep.is_none().then(|| sidm_mesh::clean(m.mesh.clone()).ok().map(|c| c.0)).flatten())
            .collect();
        let chains: Vec<Vec<Mesh>> = scene
            .meshes
            .iter()
            .zip(&cleaned)
            .map(|(sm, c)| match c {
                Some(c) if c.faces.len() >= 64 => {
                    let levels: Vec<Mesh> = [0.5, 0.2]
                        .iter()
                        .map(|&ratio| {
                            decimate(c, &DecimateOptions { ratio, ..Default::default() }).unwrap().mesh
                        })
                        .collect();
                    if levels.iter().all(|l| sm.missing_streams(l).is_empty()) {
                        std::iter::once(c.clone()).chain(levels).collect()
                    } else {
                        vec![c.clone()]
                    }
                }
                Some(c) => vec![c.clone()],
                None => Vec::new(),
            })
            .collect();
        let levels: Vec<Vec<&Mesh>> = chains.iter().map(|c| c.iter().collect()).collect();
        let coverage: Vec<Vec<f64>> = chains.iter().map(|c| [0.5, 0.2, 0.05][..c.len()].to_vec()).collect();
        for ext in ["glb", "gltf"] {
            for compress in [false, true] {
                let opts = SceneWriteOptions { compress };
                let tag = if compress { "-meshopt" } else { "" };
                let p = out.join(format!("{stem}{tag}.{ext}"));
                write_gltf_scene(&p, &scene, &meshes, &opts).unwrap_or_else(|e| panic!("{e}"));
                files.push(p);
                let p = out.join(format!("{stem}{tag}_lods.{ext}"));
                write_gltf_scene_lods(&p, &scene, &levels, &coverage, &opts)
                    .unwrap_or_else(|e| panic!("{e}"));
                files.push(p);
            }
        }
    }
    common::validator::assert_valid(&files);
}

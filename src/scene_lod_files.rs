//! `sidm lod IN.gltf|glb --format gltf|glb ...` (issue 20, SPEC §5.9): an LOD chain per mesh
//! of the scene ([`crate::lod_scene`]), every output the whole scene. Called by
//! [`crate::run_lod_job`] for a glTF input with a glTF format.
//!
//! ```text
//! chains := lod_scene(read_gltf_scene(IN), floor, budgets)      (one chain per mesh)
//! DIR/<stem>_lod0.<ext>      the scene as read (a mesh whose normal map lacks TANGENT
//!                            rebuilt, so that the writer generates them as for its levels)
//! DIR/<stem>_lod<k>.<ext>    each mesh replaced by its level k (a kept mesh: its source)
//! DIR/<stem>_lods.<ext>      the source's node tree; every node of a mesh with levels gets
//!                            them as MSFT_lod nodes, with MSFT_screencoverage (the hints of
//!                            lod_files over that mesh's distinct levels)
//! DIR/<stem>_lod.json        per level the scene's faces and worst SIDM and Hausdorff, and
//!                            per mesh its levels (the error bound and every Hausdorff a
//!                            fraction of the scene's world diagonal; `mesh_max_error` the
//!                            bound in the mesh's own terms)
//! ```

use crate::checkpoint::ms;
use crate::lod_plan::{screen_coverage, LodDone, LodJob, LodPlan};
use crate::{lod_scene, BudgetError, MeshChain};
use serde_json::{json, Value};
use sidm_io::{GltfScene, IoError, SceneWriteOptions};
use sidm_mesh::Mesh;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A glTF input written as glTF: its scene is kept (SPEC §5.9).
pub fn is_scene_job(path: &Path, plan: &LodPlan) -> bool {
    plan.format != crate::LodFormat::Obj
        && matches!(sidm_io::Format::from_path(path), Ok(sidm_io::Format::Gltf | sidm_io::Format::Glb))
}

pub(crate) fn run_scene_job(job: &LodJob, plan: &LodPlan) -> Result<LodDone, BudgetError> {
    let t0 = Instant::now();
    let scene = sidm_io::read_gltf_scene(&job.path)?;
    let load_ms = ms(t0);
    let total: usize = scene.meshes.iter().map(|m| m.mesh.faces.len()).sum();
    if total == 0 {
        return Err(BudgetError::Io(IoError::Parse {
            path: job.path.clone(),
            line: None,
            message: "the scene has no triangles".into(),
        }));
    }
    let mut floor = plan.floor.clone();
    if let Some(n) = floor.target_faces.take() {
        // --faces N is the scene's floor: shared out by face count
        floor.ratio = (n as f64 / total.max(1) as f64).clamp(f64::MIN_POSITIVE, 1.0);
    }
    let t = Instant::now();
    let chains = lod_scene(&scene, &floor, &plan.budgets, &plan.opts)?;
    let chain_ms = ms(t);
    let names: Vec<String> = (0..=plan.budgets.len()).map(|k| plan.level_name(&job.stem, k)).collect();
    let lods_name = plan.lods_name(&job.stem).expect("a glTF format");
    let t = Instant::now();
    let mut written: Vec<PathBuf> = Vec::new();
    let result = write_scene_files(plan, &scene, &chains, &names, &lods_name, &mut written);
    let write_ms = ms(t);
    let mut summary = summary_json(job, plan, &chains, total, &names);
    summary["lods_file"] = json!(lods_name);
    summary["time_ms"] = json!({ "load": load_ms, "chain": chain_ms, "write": write_ms, "total": ms(t0) });
    let result = result.and_then(|_| {
        let p = plan.out_dir.join(LodPlan::summary_name(&job.stem));
        written.push(p.clone());
        let text = serde_json::to_string_pretty(&summary).unwrap_or_default() + "\n";
        Ok(sidm_io::write_atomic(&p, text.as_bytes())?)
    });
    if let Err(e) = result {
        // never leave a partial set of outputs for a file that failed
        for p in &written {
            let _ = std::fs::remove_file(p);
            let _ = std::fs::remove_file(p.with_extension("bin"));
        }
        return Err(e);
    }
    let (faces, sidm) = level_totals(&chains, total, plan.budgets.len());
    Ok(LodDone { summary, faces, sidm, ms: ms(t0) })
}

/// DIR/<names[k]> (the scene with every mesh at level k) and DIR/<lods_name> (the MSFT_lod
/// file); every path it starts writing goes to `written`.
fn write_scene_files(
    plan: &LodPlan,
    scene: &GltfScene,
    chains: &[MeshChain],
    names: &[String],
    lods_name: &str,
    written: &mut Vec<PathBuf>,
) -> Result<(), BudgetError> {
    let level_meshes = |k: usize| -> Vec<Option<&Mesh>> {
        chains
            .iter()
            .zip(&scene.meshes)
            .map(|(c, sm)| match k {
                // the source as read, but with the MikkTSpace tangents of its levels
                0 if sm.lacks_tangents() => c.source.as_ref(),
                0 => None,
                k => c.levels[k - 1].mesh.as_ref(),
            })
            .collect()
    };
    // the _lods file: per mesh its source and its distinct levels
    let lods: Vec<(Vec<&Mesh>, Vec<f64>)> = chains.iter().map(distinct_levels).collect();
    let (lod_levels, coverage): (Vec<Vec<&Mesh>>, Vec<Vec<f64>>) = lods.into_iter().unzip();
    let opts = SceneWriteOptions { compress: plan.compress };
    std::fs::create_dir_all(&plan.out_dir).map_err(|e| IoError::Unwritable {
        path: plan.out_dir.clone(),
        message: format!("cannot create: {e}"),
    })?;
    for (k, name) in names.iter().enumerate() {
        let p = plan.out_dir.join(name);
        written.push(p.clone());
        sidm_io::write_gltf_scene(&p, scene, &level_meshes(k), &opts)?;
    }
    let p = plan.out_dir.join(lods_name);
    written.push(p.clone());
    sidm_io::write_gltf_scene_lods(&p, scene, &lod_levels, &coverage, &opts)?;
    Ok(())
}

/// Per level (0: the source) the scene's faces and whether every mesh reuses the level
/// before; per budget the worst SIDM of a mesh.
fn level_totals(chains: &[MeshChain], total: usize, n: usize) -> (Vec<(usize, bool)>, Vec<f64>) {
    let mut faces = vec![(total, false)];
    let mut sidm = Vec::with_capacity(n);
    for k in 0..n {
        let f: usize = chains.iter().map(|c| c.levels[k].faces).sum();
        faces.push((f, chains.iter().all(|c| c.levels[k].reused)));
        sidm.push(chains.iter().map(|c| c.levels[k].sidm).fold(0.0, f64::max));
    }
    (faces, sidm)
}

/// A mesh's source and its levels that are not reused, with their screen coverage hints;
/// nothing (the mesh as it is, no LODs) when no level differs from the source.
fn distinct_levels(c: &MeshChain) -> (Vec<&Mesh>, Vec<f64>) {
    let Some(source) = &c.source else { return (Vec::new(), Vec::new()) };
    let mut meshes = vec![source];
    meshes.extend(c.levels.iter().filter(|l| !l.reused).filter_map(|l| l.mesh.as_ref()));
    if meshes.len() == 1 {
        return (Vec::new(), Vec::new());
    }
    let faces: Vec<usize> = meshes.iter().map(|m| m.faces.len()).collect();
    (meshes, screen_coverage(&faces))
}

fn summary_json(job: &LodJob, plan: &LodPlan, chains: &[MeshChain], total: usize, names: &[String]) -> Value {
    let mut levels = vec![
        json!({ "level": 0, "budget": null, "faces": total, "sidm": 0.0, "hausdorff_max": 0.0, "file": names[0] }),
    ];
    for (k, &budget) in plan.budgets.iter().enumerate() {
        levels.push(json!({
            "level": k + 1,
            "budget": budget,
            "faces": chains.iter().map(|c| c.levels[k].faces).sum::<usize>(),
            "vertices": chains.iter().map(|c| c.levels[k].vertices).sum::<usize>(),
            "sidm": chains.iter().map(|c| c.levels[k].sidm).fold(0.0, f64::max),
            "hausdorff_max": chains.iter().map(|c| c.levels[k].hausdorff_max).fold(0.0, f64::max),
            "file": names[k + 1],
        }));
    }
    let meshes: Vec<Value> = chains
        .iter()
        .map(|c| {
            json!({
                "index": c.index,
                "name": c.name,
                "instances": c.instances,
                "faces": c.faces,
                "vertices": c.vertices,
                "h_source": c.h_source,
                "max_error": plan.opts.guard(),
                "mesh_max_error": c.mesh_max_error,
                "kept": c.source.is_none() || c.levels.iter().all(|l| l.reused),
                "levels": c.levels.iter().map(|l| json!({
                    "level": l.level, "budget": l.budget, "faces": l.faces, "vertices": l.vertices,
                    "sidm": l.sidm, "hausdorff_max": l.hausdorff_max, "hausdorff_mean": l.hausdorff_mean,
                    "hausdorff_rms": l.hausdorff_rms, "reused": l.reused,
                })).collect::<Vec<_>>(),
                "notes": c.notes,
            })
        })
        .collect();
    json!({
        "file": job.path.display().to_string(),
        "scene": true,
        "curvature": plan.opts.curvature.name(),
        "batch": plan.opts.batch,
        "patience": plan.opts.patience,
        "max_error": plan.opts.max_error,
        "estimates": plan.opts.estimates.name(),
        "format": plan.format.ext(),
        "compressed": plan.compress,
        "levels": levels,
        "meshes": meshes,
    })
}

//! LOD chains over files: what `sidm lod` does per input file (issue 6), shared by the CLI
//! and the Python bindings (`sidm.lod`, `python -m sidm.dask`, issue 21) so both write the
//! same files and the same summaries.
//!
//! ```text
//! jobs := inputs expanded (a directory: its mesh files, sorted by name, not recursive)
//! for each job (in parallel, each job's own work deterministic):
//!     load, clean; chain := lod_chain(mesh, floor, budgets)      (lod.rs)
//!     write DIR/<stem>_lod0.<ext> (the source) .. <stem>_lod<n>.<ext>
//!           DIR/<stem>_lods.gltf|glb (gltf/glb: every distinct level through MSFT_lod)
//!           DIR/<stem>_lod.json      (the per-level summary)
//!     a glTF input with --format gltf|glb: its scene kept, a chain per mesh (scene_lod_files.rs)
//! the batch's JSON: {files: [summaries], failed: [{file, error}], total_ms}
//! ```
//!
//! A failed job writes nothing (outputs written before a failed write are removed); its
//! error names the input file. Every output is written atomically (sidm-io).
//!
//! Screen coverage hints of the `_lods` file (`MSFT_screencoverage`, level k is drawn while
//! the object covers at least `c_k` of the screen height): `c_k = 0.5 · sqrt(F_k / F_0)`,
//! so every level is swapped for the next one where its triangles would be as dense on
//! screen as the source's at half the screen height; the coarsest level is drawn down to
//! `min(0.5 · sqrt(F_n / F_0), 0.01)`. Reused levels (no fewer faces than the previous one)
//! are left out of that file, whose hints must strictly decrease.

use crate::checkpoint::ms;
pub use crate::inputs::{load, DEMO};
pub use crate::lod_plan::{screen_coverage, LodDone, LodFormat, LodJob, LodPlan};
use crate::options::out_of_range;
use crate::{lod_chain, BudgetError, Checkpoint, LodChain};
use rayon::prelude::*;
use serde_json::{json, Value};
use sidm_io::IoError;
use sidm_mesh::Mesh;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Input extensions a directory is scanned for.
pub const MESH_EXTENSIONS: [&str; 5] = ["obj", "ply", "gltf", "glb", "stl"];

/// The inputs as jobs: `demo:`, files, and each directory's mesh files sorted by name.
/// Two inputs with the same stem would write the same outputs: an error.
pub fn lod_jobs(inputs: &[PathBuf]) -> Result<Vec<LodJob>, BudgetError> {
    let mut jobs = Vec::new();
    for input in inputs {
        if input.as_os_str() == DEMO {
            jobs.push(LodJob { path: input.clone(), stem: "demo".into() });
        } else if input.is_dir() {
            jobs.extend(directory_files(input)?.into_iter().map(|p| LodJob { stem: stem(&p), path: p }));
        } else {
            jobs.push(LodJob { path: input.clone(), stem: stem(input) });
        }
    }
    let mut seen = std::collections::BTreeMap::new();
    for j in &jobs {
        if let Some(other) = seen.insert(j.stem.clone(), &j.path) {
            return Err(BudgetError::BadOption(format!(
                "{} and {} would write the same outputs ({}_lod*)",
                other.display(),
                j.path.display(),
                j.stem
            )));
        }
    }
    Ok(jobs)
}

/// A directory's mesh files (by extension), sorted by name, not recursive.
fn directory_files(dir: &Path) -> Result<Vec<PathBuf>, BudgetError> {
    let unlistable = |e: std::io::Error| {
        BudgetError::Io(IoError::Parse {
            path: dir.to_path_buf(),
            line: None,
            message: format!("cannot list the directory: {e}"),
        })
    };
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(unlistable)? {
        let p = entry.map_err(unlistable)?.path();
        let ext = p.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
        if p.is_file() && ext.is_some_and(|e| MESH_EXTENSIONS.contains(&e.as_str())) {
            files.push(p);
        }
    }
    if files.is_empty() {
        return Err(BudgetError::Io(IoError::Parse {
            path: dir.to_path_buf(),
            line: None,
            message: "no .obj, .ply, .gltf, .glb or .stl file in the directory".into(),
        }));
    }
    files.sort_by(|a, b| a.file_name().cmp(&b.file_name()));
    Ok(files)
}

fn stem(p: &Path) -> String {
    p.file_stem().map_or_else(|| "mesh".into(), |s| s.to_string_lossy().into_owned())
}

/// Run `jobs` in parallel (rayon); `progress(job, level, Some(checkpoint))` sees every
/// evaluated checkpoint, `progress(job, 0, None)` a finished job. Results in job order.
pub fn run_lod_jobs(
    jobs: &[LodJob],
    plan: &LodPlan,
    progress: &(dyn Fn(&LodJob, usize, Option<&Checkpoint>) + Sync),
) -> Vec<Result<LodDone, BudgetError>> {
    jobs.par_iter()
        .map(|job| {
            let r = run_lod_job(job, plan, &mut |level, c| progress(job, level, Some(c)));
            progress(job, 0, None);
            r
        })
        .collect()
}

/// Load, build the chain, write every output of one input; the error names the input.
pub fn run_lod_job(
    job: &LodJob,
    plan: &LodPlan,
    progress: &mut dyn FnMut(usize, &Checkpoint),
) -> Result<LodDone, BudgetError> {
    if crate::scene_lod_files::is_scene_job(&job.path, plan) {
        // a glTF scene: a chain per mesh, the scene kept in every output
        return crate::scene_lod_files::run_scene_job(job, plan).map_err(|e| naming(e, &job.path));
    }
    if plan.compress {
        return Err(naming(
            out_of_range("compress", "needs a glTF input and the gltf or glb format".into()),
            &job.path,
        ));
    }
    let t0 = Instant::now();
    let source = load(&job.path).map_err(|e| naming(e, &job.path))?;
    let load_ms = ms(t0);
    let t = Instant::now();
    let chain = lod_chain(&source, &plan.floor, &plan.budgets, &plan.opts, progress)
        .map_err(|e| naming(e, &job.path))?;
    let chain_ms = ms(t);
    let t = Instant::now();
    let mut summary = summary_json(job, plan, &chain, &source);
    let written = write_outputs(job, plan, &source, &chain, &mut summary, |summary| {
        summary["time_ms"] = json!({
            "load": load_ms,
            "init": chain.init_ms,
            "chain": chain_ms,
            "write": ms(t),
            "total": ms(t0),
        });
    });
    if let Err(e) = written {
        return Err(naming(e, &job.path));
    }
    let mut faces = vec![(source.faces.len(), false)];
    faces.extend(chain.levels.iter().map(|l| (l.faces(), l.reused)));
    Ok(LodDone { summary, faces, sidm: chain.levels.iter().map(|l| l.sidm).collect(), ms: ms(t0) })
}

/// Make sure the one-line error names `path` (`{path}: {error}` unless it does already).
pub fn naming(e: BudgetError, path: &Path) -> BudgetError {
    if e.to_string().contains(&path.display().to_string()) {
        return e;
    }
    BudgetError::File { path: path.to_path_buf(), inner: Box::new(e) }
}

/// Write the levels, the `_lods` file and the summary (`finish` completes it first);
/// on failure remove what was written.
fn write_outputs(
    job: &LodJob,
    plan: &LodPlan,
    source: &Mesh,
    chain: &LodChain,
    summary: &mut Value,
    finish: impl FnOnce(&mut Value),
) -> Result<(), BudgetError> {
    let mut meshes: Vec<&Mesh> = vec![source];
    meshes.extend(chain.levels.iter().map(|l| &l.mesh));
    let distinct = distinct_levels(chain);
    let coverage = screen_coverage(&distinct.iter().map(|&k| meshes[k].faces.len()).collect::<Vec<_>>());
    let mut written: Vec<PathBuf> = Vec::new();
    let write = || -> Result<(), BudgetError> {
        std::fs::create_dir_all(&plan.out_dir).map_err(|e| IoError::Unwritable {
            path: plan.out_dir.clone(),
            message: format!("cannot create: {e}"),
        })?;
        for (k, mesh) in meshes.iter().enumerate() {
            let p = plan.out_dir.join(plan.level_name(&job.stem, k));
            written.push(p.clone());
            sidm_io::write_mesh(&p, mesh)?;
        }
        if let Some(name) = plan.lods_name(&job.stem) {
            let p = plan.out_dir.join(name);
            written.push(p.clone());
            let levels: Vec<&Mesh> = distinct.iter().map(|&k| meshes[k]).collect();
            sidm_io::write_gltf_lods(&p, &levels, &coverage)?;
        }
        finish(summary);
        let p = plan.out_dir.join(LodPlan::summary_name(&job.stem));
        written.push(p.clone());
        let text = serde_json::to_string_pretty(summary).unwrap_or_default() + "\n";
        Ok(sidm_io::write_atomic(&p, text.as_bytes())?)
    };
    let result = write();
    if result.is_err() {
        // Never leave a partial set of outputs for a file that failed.
        for p in &written {
            let _ = std::fs::remove_file(p);
            if plan.format == LodFormat::Gltf {
                let _ = std::fs::remove_file(p.with_extension("bin"));
            }
        }
    }
    result
}

/// The levels drawn by the `_lods` file: level 0 and every level that is not reused.
fn distinct_levels(chain: &LodChain) -> Vec<usize> {
    std::iter::once(0).chain(chain.levels.iter().filter(|l| !l.reused).map(|l| l.level)).collect()
}

/// The `_lod.json` object (without `time_ms`): level 0 is the source.
fn summary_json(job: &LodJob, plan: &LodPlan, chain: &LodChain, source: &Mesh) -> Value {
    let name = |k| plan.level_name(&job.stem, k);
    let mut levels = vec![json!({
        "level": 0,
        "budget": null,
        "faces": source.faces.len(),
        "vertices": source.positions.len(),
        "sidm": 0.0,
        "h_other": chain.h_source,
        "hausdorff_max": 0.0,
        "hausdorff_mean": 0.0,
        "hausdorff_rms": 0.0,
        "reused": false,
        "file": name(0),
    })];
    for l in &chain.levels {
        levels.push(json!({
            "level": l.level,
            "budget": l.budget,
            "faces": l.faces(),
            "vertices": l.vertices(),
            "sidm": l.sidm,
            "h_other": l.h_q,
            "hausdorff_max": l.hausdorff_max,
            "hausdorff_mean": l.hausdorff_mean,
            "hausdorff_rms": l.hausdorff_rms,
            "max_error": chain.max_error,
            "reused": l.reused,
            "file": name(l.level),
            "collapses": l.collapses,
            "stop": format!("{:?}", l.stop),
            "checkpoints": l.checkpoints.len(),
            "bisection_steps": l.bisection.len(),
        }));
    }
    let mut summary = json!({
        "file": job.path.display().to_string(),
        "h_source": chain.h_source,
        "bins": chain.bins,
        "curvature": plan.opts.curvature.name(),
        "batch": plan.opts.batch,
        "patience": plan.opts.patience,
        "floor_faces": chain.floor_faces,
        "max_error": chain.max_error,
        "estimates": plan.opts.estimates.name(),
        "format": plan.format.ext(),
        "levels": levels,
    });
    if let Some(name) = plan.lods_name(&job.stem) {
        let distinct = distinct_levels(chain);
        let faces: Vec<usize> = distinct
            .iter()
            .map(|&k| if k == 0 { source.faces.len() } else { chain.levels[k - 1].faces() })
            .collect();
        summary["lods_file"] = json!(name);
        summary["lods_levels"] = json!(distinct);
        summary["screen_coverage"] = json!(screen_coverage(&faces));
    }
    summary
}

/// The batch as `sidm lod --json` prints it: `{files, failed: [{file, error}], total_ms}`.
pub fn lod_batch_json<E: std::fmt::Display>(
    jobs: &[LodJob],
    results: &[Result<LodDone, E>],
    total_ms: f64,
) -> Value {
    let files: Vec<&Value> = results.iter().filter_map(|r| r.as_ref().ok()).map(|d| &d.summary).collect();
    let failed: Vec<Value> = jobs
        .iter()
        .zip(results)
        .filter_map(|(j, r)| {
            r.as_ref().err().map(|e| json!({ "file": j.path.display().to_string(), "error": e.to_string() }))
        })
        .collect();
    json!({ "files": files, "failed": failed, "total_ms": total_ms })
}

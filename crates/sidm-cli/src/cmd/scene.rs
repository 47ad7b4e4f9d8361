//! `sidm simplify IN.gltf|glb OUT.gltf|glb ...` (issue 20, SPEC §5.9): the scene kept, each
//! mesh decimated on its own ([`sidm::simplify_scene`]) and written back in place
//! ([`sidm_io::write_gltf_scene`]); `--compress` stores the new meshes with
//! EXT_meshopt_compression and KHR_mesh_quantization.
//!
//! ```text
//! scene := read_gltf_scene(IN)
//! target := --budget/--image-budget/--max-error (per mesh; --faces/--ratio a floor; the
//!           error bound a fraction of the scene's world diagonal, 0.01 beside a budget)
//!           | --faces N (the scene's total, shared by face count) | --ratio R (default 0.5)
//!           per mesh
//! result := simplify_scene(scene, target); write_gltf_scene(OUT, scene, result)
//! report: totals, time, and per mesh: name, faces in/out, SIDM, the bound asked and in the
//!         mesh's own terms, Hausdorff (of the scene diagonal), notes (kept meshes and why)
//! ```

use super::flags::Args;
use super::report::ms;
use crate::error::CliError;
use crate::load::{print_stdout, write_text};
use serde_json::{json, Value};
use sidm::report::decimation_json as stats_json;
use sidm::{simplify_scene, BudgetError, BudgetOptions, MeshOutcome, SceneOptions, SceneResult, SceneTarget};
use sidm_io::{Format, GltfScene, SceneWriteOptions};
use sidm_qem::DecimateOptions;
use std::path::Path;
use std::time::Instant;

/// True when `simplify IN OUT` keeps the scene: glTF in and glTF out.
pub fn is_scene(input: &Path, output: &Path) -> bool {
    let gltf = |p: &Path| matches!(Format::from_path(p), Ok(Format::Gltf | Format::Glb));
    gltf(input) && gltf(output)
}

pub fn run(args: &Args, opts: DecimateOptions) -> Result<(), CliError> {
    if args.plot.is_some() {
        return Err(CliError::Usage(
            "--plot draws one mesh's curve; a glTF scene has one per mesh (see --report)".into(),
        ));
    }
    let t0 = Instant::now();
    let scene = sidm_io::read_gltf_scene(&args.input)?;
    let load_ms = ms(t0);
    let total: usize = scene.meshes.iter().map(|m| m.mesh.faces.len()).sum();
    if total == 0 {
        return Err(CliError::Input(format!(
            "{}: the scene has no triangles to simplify",
            args.input.display()
        )));
    }
    let so = scene_options(args, opts, total)?;
    let t = Instant::now();
    let r = simplify_scene(&scene, &so).map_err(|e| budget_error(e, &args.input))?;
    let simplify_ms = ms(t);
    let t = Instant::now();
    sidm_io::write_gltf_scene(
        &args.output,
        &scene,
        &r.outputs(),
        &SceneWriteOptions { compress: args.compress },
    )?;
    let write_ms = ms(t);

    let notes = print_notes(&scene, &r);
    let faces_out: usize = r.meshes.iter().map(|m| m.faces_out).sum();
    let worst = r.meshes.iter().map(|m| m.hausdorff_max).fold(0.0, f64::max);
    if let Some(path) = &args.report {
        let max_error = match &so.target {
            SceneTarget::Budget(b) => b.guard(),
            _ => None,
        };
        let time_ms = json!({ "load": load_ms, "simplify": simplify_ms, "write": write_ms, "total": ms(t0) });
        let report = report_json(args, &scene, &r, max_error, time_ms, notes);
        write_text(path, &(serde_json::to_string_pretty(&report)? + "\n"))?;
    }
    if !args.quiet {
        let kept = r.meshes.iter().filter(|m| m.mesh.is_none()).count();
        print_stdout(&format!(
            "{}: {total} -> {faces_out} faces in {} meshes ({kept} kept as they are), max error {worst:.3e} of the scene diagonal, {:.0} ms\n",
            args.output.display(),
            r.meshes.len(),
            ms(t0)
        ))?;
    }
    Ok(())
}

/// The scene options of the flags: the target, and the decimator's floor (`--faces N` with a
/// budget is the scene's total, shared out by face count).
fn scene_options(args: &Args, opts: DecimateOptions, total: usize) -> Result<SceneOptions, CliError> {
    let target = scene_target(args, total)?;
    let mut decimate = DecimateOptions { target_faces: None, ..opts };
    if let (SceneTarget::Budget(_), Some(n)) = (&target, args.faces) {
        // the floor of --faces N is the scene's total too
        decimate.ratio = (n as f64 / total.max(1) as f64).clamp(f64::MIN_POSITIVE, 1.0);
    }
    Ok(SceneOptions {
        decimate,
        target,
        geometric: Default::default(),
        max_error_given: args.max_error.is_some(),
    })
}

/// The scene's and the meshes' notes, sorted and deduplicated, printed to stderr.
fn print_notes(scene: &GltfScene, r: &SceneResult) -> Vec<String> {
    let mut notes: Vec<String> = scene.notes.clone();
    for m in &r.meshes {
        notes.extend(
            m.notes.iter().filter(|n| !n.is_empty()).map(|n| format!("mesh {} '{}': {n}", m.index, m.name)),
        );
    }
    notes.sort();
    notes.dedup();
    for n in &notes {
        eprintln!("sidm: note: {n}");
    }
    notes
}

/// The `--report` JSON: input and output totals, the targets, the worst Hausdorff, per
/// mesh its outcome, the times and the notes.
fn report_json(
    args: &Args,
    scene: &GltfScene,
    r: &SceneResult,
    max_error: Option<f64>,
    time_ms: Value,
    notes: Vec<String>,
) -> Value {
    json!({
        "input": { "file": args.input.display().to_string(),
                   "faces": scene.meshes.iter().map(|m| m.mesh.faces.len()).sum::<usize>(),
                   "vertices": scene.meshes.iter().map(|m| m.mesh.positions.len()).sum::<usize>(),
                   "meshes": scene.meshes.len(), "nodes": scene.nodes.len() },
        "output": { "file": args.output.display().to_string(),
                    "faces": r.meshes.iter().map(|m| m.faces_out).sum::<usize>(),
                    "vertices": r.meshes.iter().map(|m| m.vertices_out).sum::<usize>(),
                    "compressed": args.compress },
        "diagonal": r.diagonal,
        "budget": args.budget,
        "image_budget": args.image_budget,
        "max_error": max_error,
        "hausdorff_max": r.meshes.iter().map(|m| m.hausdorff_max).fold(0.0, f64::max),
        "meshes": r.meshes.iter().map(mesh_json).collect::<Vec<_>>(),
        "time_ms": time_ms,
        "notes": notes,
    })
}

/// The target of the flags (SPEC §5.9).
fn scene_target(args: &Args, total: usize) -> Result<SceneTarget, CliError> {
    if args.searched() {
        let b = BudgetOptions {
            budget: args.budget,
            image_budget: args.image_budget,
            batch: args.batch,
            patience: args.patience,
            resolution: args.resolution,
            curvature: args.curvature,
            bins: args.bins,
            max_error: args.max_error.or(Some(sidm::DEFAULT_MAX_ERROR)),
            estimates: args.estimates.into(),
        };
        b.validate().map_err(|e| CliError::from_facade(e, None))?;
        return Ok(SceneTarget::Budget(b));
    }
    match args.faces {
        Some(n) if n >= total => Ok(SceneTarget::SceneFaces(total)),
        Some(n) => Ok(SceneTarget::SceneFaces(n)),
        None => Ok(SceneTarget::PerMesh),
    }
}

pub fn mesh_json(m: &MeshOutcome) -> Value {
    json!({
        "index": m.index,
        "name": m.name,
        "instances": m.instances,
        "faces_in": m.faces_in,
        "faces_out": m.faces_out,
        "vertices_in": m.vertices_in,
        "vertices_out": m.vertices_out,
        "kept": m.mesh.is_none(),
        "sidm": m.sidm,
        "h_source": m.h_source,
        "max_error": m.max_error,
        "mesh_max_error": m.mesh_max_error,
        "hausdorff_max": m.hausdorff_max,
        "hausdorff_mean": m.hausdorff_mean,
        "hausdorff_rms": m.hausdorff_rms,
        "checkpoints": m.checkpoints.iter().map(|c| json!({ "faces": c.faces, "sidm": c.sidm.filter(|s| s.is_finite()), "passed": c.passed })).collect::<Vec<_>>(),
        "decimation": m.stats.as_ref().map(stats_json),
        "notes": m.notes,
    })
}

/// The budget loop's errors, naming the file.
pub fn budget_error(e: BudgetError, path: &Path) -> CliError {
    let file = path.display();
    match e {
        BudgetError::BadOption(_) | BudgetError::OutOfRange { .. } => {
            CliError::Usage(format!("{file}: {}", crate::error::facade_message(&e)))
        }
        BudgetError::Saliency(_)
        | BudgetError::Render(_)
        | BudgetError::Spatial(_)
        | BudgetError::DegenerateSource => {
            CliError::Input(format!("{file}: {}", crate::error::facade_message(&e)))
        }
        e => CliError::Other(anyhow::Error::from(e).context(file.to_string())),
    }
}

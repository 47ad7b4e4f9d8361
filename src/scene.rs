//! Scenes (SPEC §5.9, issue 20): every mesh of a glTF scene decimated on its own, in its own
//! space, once however many nodes instance it; the errors reported against the scene.
//!
//! ```text
//! D := the scene's world-space bounding-box diagonal
//! par_iter(meshes) (each mesh's work is deterministic, so the result is too):
//!     kept as it is (noted): a mesh the reader cannot rebuild, or that cleaning empties
//!     mesh := clean(mesh)
//!     ratio R        -> decimate(mesh, ratio R)
//!     faces N        -> decimate(mesh, ratio N / F_scene)        (N shared by face count)
//!     budget B, image budget, error bound E (any of them; --faces/--ratio the floor)
//!                    -> simplify_to_budget(mesh, floor, B, E_mesh)  (SIDM against its source)
//!                       E_mesh := E * D / (diag(mesh) * stretch(instances))
//!                       source entropy 0 -> kept (noted), or the image budget alone,
//!                       or the error bound alone when one was asked for
//!     decimated: carried tangents dropped (the writer regenerates them, MikkTSpace)
//!     nothing removed: the source untouched, unless a normal-mapped primitive lacks
//!                      TANGENT (rebuilt as it is, so that the writer generates them)
//!     a stream the source had and the result lacks -> kept as it is (noted)
//!     hausdorff := two_sided_error(mesh, result) * diag(mesh) * stretch(instances) / D
//! lod: lod_chain(mesh, floor, budgets, E_mesh) per mesh, the same way
//! ```
//!
//! `stretch` is the largest singular value of the instances' world matrices, so the scene
//! error of a mesh bounds the world-space error of each of its instances. The error bound E
//! (SPEC §5.7) is a fraction of the scene's world diagonal D (§5.9): a mesh's own bound,
//! E_mesh, is a fraction of its own diagonal, so that its Hausdorff max in world space, over
//! D, is at most E (a mesh far smaller than the scene gets a loose bound, capped below 1 so
//! that it stays a bound).

use crate::{lod_chain, simplify_to_budget, BudgetError, BudgetOptions, Checkpoint, LodLevel, LodOptions};
use rayon::prelude::*;
use sidm_io::{GltfScene, SceneMesh};
use sidm_mesh::{Mesh, Semantic};
use sidm_qem::{DecimateOptions, DecimateStats};
use sidm_spatial::{two_sided_error, ErrorOptions};

/// How much of each mesh is kept.
#[derive(Debug, Clone, PartialEq)]
pub enum SceneTarget {
    /// The decimator's own target (`ratio` or `target_faces` of the options), per mesh.
    PerMesh,
    /// A face total for the whole scene, shared out in proportion to each mesh's faces.
    SceneFaces(usize),
    /// A perceptual budget, an error bound, or both, per mesh (the decimator's target is the
    /// floor). `max_error` is a fraction of the scene's world diagonal (see the module docs).
    Budget(BudgetOptions),
}

/// Options of [`simplify_scene`].
#[derive(Debug, Clone)]
pub struct SceneOptions {
    pub decimate: DecimateOptions,
    pub target: SceneTarget,
    /// Sampling of the two-sided Hausdorff error of each mesh.
    pub geometric: ErrorOptions,
    /// The budget's `max_error` was asked for (not the default guard): a mesh SIDM cannot
    /// measure (salient entropy 0) is then decimated by the error bound alone instead of
    /// kept (SPEC §5.9).
    pub max_error_given: bool,
}

/// What happened to one mesh.
#[derive(Debug, Clone)]
pub struct MeshOutcome {
    pub index: usize,
    pub name: String,
    /// Nodes instancing the mesh.
    pub instances: usize,
    pub faces_in: usize,
    pub vertices_in: usize,
    pub faces_out: usize,
    pub vertices_out: usize,
    /// The new mesh; `None`: the source is written back as it is.
    pub mesh: Option<Mesh>,
    /// SIDM against the source and the source's entropy (budget modes).
    pub sidm: Option<f64>,
    pub h_source: Option<f64>,
    /// The error bound asked (a fraction of the scene's diagonal) and what it is in the
    /// mesh's own terms (a fraction of its diagonal); `None`: no bound.
    pub max_error: Option<f64>,
    pub mesh_max_error: Option<f64>,
    /// Two-sided Hausdorff distance to the source (max, mean, RMS) as fractions of the
    /// scene's world-space diagonal, for the most stretched instance.
    pub hausdorff_max: f64,
    pub hausdorff_mean: f64,
    pub hausdorff_rms: f64,
    pub stats: Option<DecimateStats>,
    /// Why the mesh was kept or what was left out, one sentence each.
    pub notes: Vec<String>,
    /// The budget run's checkpoints (budget modes).
    pub checkpoints: Vec<Checkpoint>,
}

/// The result of [`simplify_scene`], one outcome per mesh of the scene, in file order.
#[derive(Debug, Clone)]
pub struct SceneResult {
    pub diagonal: f64,
    pub meshes: Vec<MeshOutcome>,
}

impl SceneResult {
    /// `meshes[m]` for [`sidm_io::write_gltf_scene`].
    pub fn outputs(&self) -> Vec<Option<&Mesh>> {
        self.meshes.iter().map(|m| m.mesh.as_ref()).collect()
    }
}

/// Decimate every mesh of `scene` (see the module docs).
pub fn simplify_scene(scene: &GltfScene, opts: &SceneOptions) -> Result<SceneResult, BudgetError> {
    let diagonal = scene.world_diagonal();
    let total: usize = scene.meshes.iter().filter(|m| m.keep.is_none()).map(|m| m.mesh.faces.len()).sum();
    let meshes = (0..scene.meshes.len())
        .into_par_iter()
        .map(|m| simplify_mesh(scene, m, opts, total, diagonal))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(SceneResult { diagonal, meshes })
}

/// The outcome of a mesh written back as it is.
fn unchanged(sm: &SceneMesh, note: Option<String>) -> MeshOutcome {
    MeshOutcome {
        index: sm.index,
        name: sm.name.clone(),
        instances: sm.instances.len(),
        faces_in: sm.mesh.faces.len(),
        vertices_in: sm.mesh.positions.len(),
        faces_out: sm.mesh.faces.len(),
        vertices_out: sm.mesh.positions.len(),
        mesh: None,
        sidm: None,
        h_source: None,
        max_error: None,
        mesh_max_error: None,
        hausdorff_max: 0.0,
        hausdorff_mean: 0.0,
        hausdorff_rms: 0.0,
        stats: None,
        notes: note.into_iter().collect(),
        checkpoints: Vec::new(),
    }
}

/// The cleaned mesh of `sm`, or why it is kept as it is.
fn cleaned(sm: &SceneMesh) -> Result<Mesh, String> {
    if let Some(k) = &sm.keep {
        return Err(format!("kept as it is: {k}"));
    }
    sidm_mesh::clean(sm.mesh.clone()).map(|(m, _)| m).map_err(|e| format!("kept as it is: {e}"))
}

fn simplify_mesh(
    scene: &GltfScene,
    m: usize,
    opts: &SceneOptions,
    total: usize,
    diagonal: f64,
) -> Result<MeshOutcome, BudgetError> {
    let sm = &scene.meshes[m];
    let mesh = match cleaned(sm) {
        Ok(mesh) => mesh,
        Err(note) => return Ok(unchanged(sm, Some(note))),
    };
    let mut out = unchanged(sm, None);
    out.faces_in = mesh.faces.len();
    out.vertices_in = mesh.positions.len();
    let (result, stats) = match &opts.target {
        SceneTarget::PerMesh => {
            let d = sidm_qem::decimate(&mesh, &opts.decimate)?;
            (d.mesh, d.stats)
        }
        SceneTarget::SceneFaces(n) => {
            let ratio = (*n as f64 / total.max(1) as f64).clamp(f64::MIN_POSITIVE, 1.0);
            let o = DecimateOptions { ratio, target_faces: None, ..opts.decimate.clone() };
            let d = sidm_qem::decimate(&mesh, &o)?;
            (d.mesh, d.stats)
        }
        SceneTarget::Budget(b) => {
            out.max_error = b.guard();
            out.mesh_max_error = mesh_bound(b.max_error, scene, m, &mesh, diagonal);
            let b = &BudgetOptions { max_error: out.mesh_max_error, ..b.clone() };
            let r = match simplify_to_budget(&mesh, &opts.decimate, b, &mut |_| {}) {
                Err(BudgetError::DegenerateSource) if b.image_budget.is_some() => {
                    out.notes
                        .push("salient entropy 0 (SIDM cannot measure it): the image budget alone".into());
                    let image_only = BudgetOptions { budget: None, ..b.clone() };
                    simplify_to_budget(&mesh, &opts.decimate, &image_only, &mut |_| {})?
                }
                Err(BudgetError::DegenerateSource) if opts.max_error_given && b.max_error.is_some() => {
                    out.notes
                        .push("salient entropy 0 (SIDM cannot measure it): the error bound alone".into());
                    let bound_only = BudgetOptions { budget: None, ..b.clone() };
                    simplify_to_budget(&mesh, &opts.decimate, &bound_only, &mut |_| {})?
                }
                Err(BudgetError::DegenerateSource) => {
                    out.notes
                        .push("kept as it is: its salient entropy is 0, so SIDM cannot measure it".into());
                    return Ok(out);
                }
                r => r?,
            };
            out.sidm = r.sidm;
            out.h_source = r.h_source;
            out.checkpoints = r.checkpoints;
            (r.mesh, r.stats)
        }
    };
    out.stats = Some(stats);
    if result.faces.len() >= mesh.faces.len() {
        if !sm.lacks_tangents() {
            // nothing removed: the source, untouched
            return Ok(out);
        }
        out.notes.push("nothing removed; rebuilt to write the tangents its normal map needs".into());
        return finish(scene, m, &mesh, mesh.clone(), &opts.geometric, diagonal, out);
    }
    finish(scene, m, &mesh, result, &opts.geometric, diagonal, out)
}

/// A decimated mesh checked against what the writer needs, and measured.
fn finish(
    scene: &GltfScene,
    m: usize,
    source: &Mesh,
    mut result: Mesh,
    geometric: &ErrorOptions,
    diagonal: f64,
    mut out: MeshOutcome,
) -> Result<MeshOutcome, BudgetError> {
    let sm = &scene.meshes[m];
    if sm.wants_tangents() {
        // tangents interpolated through collapses are no longer a tangent frame
        result.extra.retain(|a| a.semantic != Semantic::Tangent);
    }
    let missing = sm.missing_streams(&result);
    if !missing.is_empty() {
        out.notes.push(format!("kept as it is: the decimator did not carry {}", missing.join(", ")));
        return Ok(out);
    }
    let g = two_sided_error(source, &result, geometric)?;
    let scale = scene_scale(scene, m, source, diagonal);
    out.hausdorff_max = g.hausdorff_max * scale;
    out.hausdorff_mean = g.hausdorff_mean * scale;
    out.hausdorff_rms = g.hausdorff_rms * scale;
    out.faces_out = result.faces.len();
    out.vertices_out = result.positions.len();
    out.mesh = Some(result);
    Ok(out)
}

/// What a fraction of `mesh`'s own diagonal is as a fraction of the scene's (`diagonal`), for
/// the most stretched instance of mesh `m` (0 for an empty scene).
fn scene_scale(scene: &GltfScene, m: usize, mesh: &Mesh, diagonal: f64) -> f64 {
    if diagonal > 0.0 {
        mesh.diagonal() * scene.instance_stretch(m) / diagonal
    } else {
        0.0
    }
}

/// The bound of mesh `m` (a fraction of its own diagonal) for a scene bound `max_error` (a
/// fraction of the scene's): `E · D / (diag · stretch)`, capped just below 1 so that it
/// stays a bound; `None` without a bound (`None`, or 1 and more).
fn mesh_bound(
    max_error: Option<f64>,
    scene: &GltfScene,
    m: usize,
    mesh: &Mesh,
    diagonal: f64,
) -> Option<f64> {
    let e = max_error.filter(|&e| e < 1.0)?;
    let scale = scene_scale(scene, m, mesh, diagonal);
    if scale.is_nan() || scale <= 0.0 {
        // a point, or a scene of no extent: nothing to scale by
        return Some(e);
    }
    Some((e / scale).min(1.0 - f64::EPSILON))
}

/// One level of a mesh's chain in a scene.
#[derive(Debug, Clone)]
pub struct SceneLevel {
    /// 1-based (0 is the source).
    pub level: usize,
    pub budget: f64,
    pub faces: usize,
    pub vertices: usize,
    /// SIDM against the source (0 for a kept mesh).
    pub sidm: f64,
    /// Scene-diagonal fractions (see [`MeshOutcome::hausdorff_max`]).
    pub hausdorff_max: f64,
    pub hausdorff_mean: f64,
    pub hausdorff_rms: f64,
    /// No reduction below the previous level fits the budget (or the mesh is kept).
    pub reused: bool,
    /// `None`: the source (a kept mesh, or nothing passed).
    pub mesh: Option<Mesh>,
}

/// The chain of one mesh.
#[derive(Debug, Clone)]
pub struct MeshChain {
    pub index: usize,
    pub name: String,
    pub instances: usize,
    pub faces: usize,
    pub vertices: usize,
    /// The cleaned source (`None`: written back as it is; no level can replace it).
    pub source: Option<Mesh>,
    pub h_source: Option<f64>,
    /// The bound of every level in the mesh's own terms (see [`MeshOutcome::mesh_max_error`]).
    pub mesh_max_error: Option<f64>,
    pub levels: Vec<SceneLevel>,
    pub notes: Vec<String>,
}

/// The LOD chain of every mesh of `scene` for `budgets` (see [`lod_chain`]): per mesh its
/// own SIDM against its own source, and `opts.max_error` a fraction of the scene's world
/// diagonal (see the module docs); a mesh whose salient entropy is 0 keeps its source at
/// every level, noted.
pub fn lod_scene(
    scene: &GltfScene,
    floor: &DecimateOptions,
    budgets: &[f64],
    opts: &LodOptions,
) -> Result<Vec<MeshChain>, BudgetError> {
    let budgets = crate::sorted_budgets(budgets)?;
    let diagonal = scene.world_diagonal();
    (0..scene.meshes.len())
        .into_par_iter()
        .map(|m| lod_mesh(scene, m, floor, &budgets, opts, diagonal))
        .collect()
}

fn lod_mesh(
    scene: &GltfScene,
    m: usize,
    floor: &DecimateOptions,
    budgets: &[f64],
    opts: &LodOptions,
    diagonal: f64,
) -> Result<MeshChain, BudgetError> {
    let sm = &scene.meshes[m];
    let mesh = match cleaned(sm) {
        Ok(mesh) => mesh,
        Err(note) => return Ok(kept_chain(sm, budgets, None, note)),
    };
    let mesh_max_error = mesh_bound(opts.max_error, scene, m, &mesh, diagonal);
    let own = LodOptions { max_error: mesh_max_error, ..opts.clone() };
    let chain = match lod_chain(&mesh, floor, budgets, &own, &mut |_, _| {}) {
        Err(BudgetError::DegenerateSource) => {
            return Ok(kept_chain(
                sm,
                budgets,
                Some(mesh),
                "kept at every level: its salient entropy is 0, so SIDM cannot measure it".into(),
            ))
        }
        r => r?,
    };
    let mut out = kept_chain(sm, budgets, Some(mesh.clone()), String::new());
    out.notes.clear();
    out.h_source = Some(chain.h_source);
    out.mesh_max_error = mesh_max_error;
    fill_levels(scene, m, &mesh, chain.levels, &opts.geometric, diagonal, &mut out)?;
    show_reused_levels(&mut out.levels);
    Ok(out)
}

/// The chain of a mesh kept at every level (`source`: its cleaned mesh, `None` for the
/// mesh as read), with `note`.
fn kept_chain(sm: &SceneMesh, budgets: &[f64], source: Option<Mesh>, note: String) -> MeshChain {
    let faces = source.as_ref().map_or(sm.mesh.faces.len(), |s| s.faces.len());
    let vertices = source.as_ref().map_or(sm.mesh.positions.len(), |s| s.positions.len());
    let levels = budgets
        .iter()
        .enumerate()
        .map(|(i, &budget)| SceneLevel {
            level: i + 1,
            budget,
            faces,
            vertices,
            sidm: 0.0,
            hausdorff_max: 0.0,
            hausdorff_mean: 0.0,
            hausdorff_rms: 0.0,
            reused: true,
            mesh: None,
        })
        .collect();
    MeshChain {
        index: sm.index,
        name: sm.name.clone(),
        instances: sm.instances.len(),
        faces,
        vertices,
        source,
        h_source: None,
        mesh_max_error: None,
        levels,
        notes: vec![note],
    }
}

/// The chain's levels as scene levels: each new level finished for the scene (tangents,
/// the error against `mesh` as a scene-diagonal fraction); a level no smaller than the
/// source, or one the scene cannot take (noted), is reused.
fn fill_levels(
    scene: &GltfScene,
    m: usize,
    mesh: &Mesh,
    levels: Vec<LodLevel>,
    geometric: &ErrorOptions,
    diagonal: f64,
    out: &mut MeshChain,
) -> Result<(), BudgetError> {
    let sm = &scene.meshes[m];
    for (level, l) in out.levels.iter_mut().zip(levels) {
        level.reused = l.reused;
        level.sidm = l.sidm;
        if l.reused || l.mesh.faces.len() >= mesh.faces.len() {
            level.reused = true;
            continue;
        }
        let o = finish(scene, m, mesh, l.mesh, geometric, diagonal, unchanged(sm, None))?;
        if o.mesh.is_none() {
            out.notes.extend(o.notes.iter().map(|n| format!("level {}: {n}", level.level)));
            level.reused = true;
            continue;
        }
        level.faces = o.faces_out;
        level.vertices = o.vertices_out;
        level.hausdorff_max = o.hausdorff_max;
        level.hausdorff_mean = o.hausdorff_mean;
        level.hausdorff_rms = o.hausdorff_rms;
        level.mesh = o.mesh;
    }
    Ok(())
}

/// A level that is reused shows the previous level again.
fn show_reused_levels(levels: &mut [SceneLevel]) {
    for k in 1..levels.len() {
        if levels[k].reused {
            let prev = levels[k - 1].clone();
            levels[k] = SceneLevel { level: k + 1, budget: levels[k].budget, reused: true, ..prev };
        }
    }
}

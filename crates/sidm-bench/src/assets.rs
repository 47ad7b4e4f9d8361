//! The assets table (issue 19): real assets with their attributes, sidm against
//! meshoptimizer with attributes (`meshopt_attributes.rs`) and MeshLab's texture-aware
//! quadric edge collapse, side by side in one run.
//!
//! ```text
//! for file in files (glTF scenes merged into one mesh by the reader):
//!   source = load (SPEC §1 clean), with its attributes; geometry = its positions and faces
//!   for ratio in ratios, target = round(ratio · faces):
//!     sidm, meshopt-attributes (no error limit): reps runs each, time the call alone
//!     where they stop at different counts, the one that went further runs again at the
//!       other's count (rows "@N"), so that each comparison is at one face count
//!     meshopt-attributes within a 1 % error (target_error 0.01): the faces it reaches
//!     MeshLab texture filter (files with UVs): every target in one Python process
//!   every output: two-sided error against the geometry, UV-flipped faces (exact where the
//!     tool says where each face comes from, `uv_flips.rs`), new non-manifold edges,
//!     image error (1 - mean SSIM of 24 views, sidm-render)
//! ```

use crate::corpus::compact;
use crate::meshlab;
use crate::metrics::non_manifold_edges;
use crate::tool::{median, Outcome};
use crate::uv_flips::uv_flipped_faces;
use crate::{meshopt_attributes, sidm_tool};
use anyhow::{Context, Result};
use sidm_mesh::Mesh;
use sidm_qem::DecimateOptions;
use sidm_spatial::{two_sided_error, ErrorOptions, TriangleBvh};
use std::path::{Path, PathBuf};

/// What the assets run does.
#[derive(Debug, Clone)]
pub struct AssetConfig {
    pub files: Vec<PathBuf>,
    pub ratios: Vec<f64>,
    pub reps: usize,
    /// Python with pymeshlab for the MeshLab rows (skipped, with a note, when absent).
    pub python: Option<String>,
    pub error: ErrorOptions,
}

/// The issue's file list: every mesh file of `../shared/assets` and three textured scans.
pub fn default_files() -> Vec<PathBuf> {
    let root = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared"));
    let mut files: Vec<PathBuf> = std::fs::read_dir(root.join("assets"))
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    files.retain(|p| {
        matches!(p.extension().and_then(|e| e.to_str()), Some("obj" | "gltf" | "glb" | "ply" | "stl"))
    });
    files.sort();
    files.extend(
        ["human_neutral", "spot", "sheen_cloth"].map(|n| root.join("meshes").join(format!("{n}.obj"))),
    );
    files
}

impl Default for AssetConfig {
    fn default() -> Self {
        AssetConfig {
            files: default_files(),
            ratios: vec![0.5, 0.3, 0.1],
            reps: 3,
            python: Some("python3".into()),
            // Small assets: at least 200,000 samples a side, so the sampled max is stable.
            error: ErrorOptions { min_samples: 200_000, ..Default::default() },
        }
    }
}

/// One output, measured.
#[derive(Debug, Clone, serde::Serialize)]
pub struct AssetRow {
    pub file: String,
    pub ratio: f64,
    /// `sidm`, `meshopt-attributes`, `sidm@N` / `meshopt-attributes@N` (rerun at the other's
    /// count), `meshopt-attributes-1%`, `meshlab-texture`.
    pub tool: String,
    pub target_faces: usize,
    pub faces: usize,
    pub rms: f64,
    pub hausdorff_max: f64,
    /// Exact for sidm and meshoptimizer, by search for MeshLab (`uv_flips.rs`); None
    /// without UVs.
    pub uv_flipped: Option<usize>,
    pub new_non_manifold_edges: i64,
    pub image_error: f64,
    pub time_ms: f64,
}

/// Everything one assets run measured.
#[derive(Debug, Clone, Default)]
pub struct AssetReport {
    pub rows: Vec<AssetRow>,
    pub notes: Vec<String>,
    pub meshlab: Option<meshlab::Versions>,
    pub reps: usize,
}

/// A source asset and what every output is measured against.
struct Source {
    name: String,
    mesh: Mesh,
    geometry: Mesh,
    bvh: TriangleBvh,
    image: sidm_render::PreparedSource,
    non_manifold: i64,
}

impl Source {
    fn load(path: &Path) -> Result<Source> {
        let (mesh, _) = sidm_io::load_mesh(path).with_context(|| format!("loading {}", path.display()))?;
        let geometry = compact(&mesh);
        Ok(Source {
            name: path.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
            bvh: TriangleBvh::from_mesh(&geometry)?,
            image: sidm_render::PreparedSource::new(&mesh, &sidm_render::ImageOptions::default())?,
            non_manifold: non_manifold_edges(&geometry) as i64,
            geometry,
            mesh,
        })
    }

    fn measure(
        &self,
        ratio: f64,
        tool: String,
        target: usize,
        out: &Outcome,
        eo: &ErrorOptions,
    ) -> Result<AssetRow> {
        let m = &out.mesh;
        let e = two_sided_error(&self.geometry, &compact(m), eo)?;
        let uv_flipped = match (&self.mesh.uv, out.uv_flipped) {
            (None, _) => None,
            (Some(_), Some(n)) => Some(n),
            (Some(_), None) => Some(uv_flipped_faces(&self.mesh, &self.bvh, m)),
        };
        Ok(AssetRow {
            file: self.name.clone(),
            ratio,
            tool,
            target_faces: target,
            faces: m.faces.len(),
            rms: e.hausdorff_rms,
            hausdorff_max: e.hausdorff_max,
            uv_flipped,
            new_non_manifold_edges: non_manifold_edges(m) as i64 - self.non_manifold,
            image_error: self.image.compare(m)?.error(),
            time_ms: median(&out.times_ms),
        })
    }
}

/// The decimations of one file at one target, labelled.
fn decimations(s: &Source, target: usize, reps: usize) -> Result<Vec<(String, Outcome)>> {
    let sidm = |t: usize| {
        sidm_tool::run_options(
            &s.mesh,
            &DecimateOptions { target_faces: Some(t), ..Default::default() },
            reps,
        )
    };
    let mo = |t: usize, e: Option<f32>| meshopt_attributes::run(&s.mesh, t, e, reps);
    let (a, b) = (sidm(target)?, mo(target, None)?);
    let (fa, fb) = (a.mesh.faces.len(), b.mesh.faces.len());
    let mut out = vec![("sidm".to_string(), a), ("meshopt-attributes".to_string(), b)];
    if fa > fb + 1 {
        out.push((format!("meshopt-attributes@{fa}"), mo(fa, None)?));
    } else if fb > fa + 1 {
        out.push((format!("sidm@{fb}"), sidm(fb)?));
    }
    out.push(("meshopt-attributes-1%".to_string(), mo(target, Some(0.01))?));
    Ok(out)
}

/// Runs the assets table; `log` receives one line per step.
pub fn run(config: &AssetConfig, mut log: impl FnMut(&str)) -> Result<AssetReport> {
    let mut report = AssetReport { reps: config.reps, ..Default::default() };
    let python = config.python.as_deref().filter(|p| meshlab::available(p));
    if config.python.is_some() && python.is_none() {
        report.notes.push("pymeshlab not importable: the MeshLab rows are skipped".into());
    }
    for path in &config.files {
        log(&format!("{}: loading", path.display()));
        let s = match Source::load(path) {
            Ok(s) => s,
            Err(e) => {
                report.notes.push(format!("{}: skipped ({e:#})", path.display()));
                continue;
            }
        };
        let targets: Vec<usize> =
            config.ratios.iter().map(|r| ((r * s.mesh.faces.len() as f64).round() as usize).max(1)).collect();
        let mut meshlab_out = Vec::new();
        if let (Some(py), Some(_)) = (python, &s.mesh.uv) {
            log(&format!("{}: MeshLab texture filter", s.name));
            match meshlab::decimate_textured(py, &s.mesh, &targets, config.reps) {
                Ok((outs, v)) => {
                    report.meshlab = Some(v);
                    meshlab_out = outs;
                }
                Err(e) => report.notes.push(format!("MeshLab on {}: {e:#}", s.name)),
            }
        }
        for (i, (&ratio, &target)) in config.ratios.iter().zip(&targets).enumerate() {
            log(&format!("{}: {ratio}", s.name));
            let mut runs = decimations(&s, target, config.reps)?;
            if let Some(o) = meshlab_out.get(i) {
                runs.push(("meshlab-texture".to_string(), o.clone()));
            }
            for (tool, out) in runs {
                report.rows.push(s.measure(ratio, tool, target, &out, &config.error)?);
            }
        }
    }
    Ok(report)
}

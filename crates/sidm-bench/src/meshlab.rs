//! MeshLab through pymeshlab, as Python subprocesses running the scripts shipped in
//! `python/` (the library crates never see Python).
//!
//! ```text
//! decimate(source, jobs):  write source.raw and jobs.json to a temp dir
//!                          python3 meshlab_decimate.py source.raw jobs.json dir result.json
//!                          read result.json (times measured around the filter call only)
//!                          read dir/<job>.raw
//! ```
//!
//! Every filter parameter is passed explicitly on every call (SPEC §7: the filter
//! remembers the previous call's parameters within a process).

use crate::raw::{read_raw, write_raw};
use crate::tool::{Outcome, Tool};
use anyhow::{bail, Context, Result};
use serde::Deserialize;
use serde_json::{json, Value};
use sidm_mesh::Mesh;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Directory of the shipped Python scripts.
pub fn script_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/python"))
}

/// True when `python -c "import pymeshlab"` succeeds.
pub fn available(python: &str) -> bool {
    Command::new(python)
        .args(["-c", "import pymeshlab"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false)
}

/// pymeshlab's package version and banner (e.g. "PyMeshLab 2025.7.post1 based on
/// MeshLab 2025.07d").
#[derive(Debug, Clone, Default, Deserialize, serde::Serialize, PartialEq)]
pub struct Versions {
    pub pymeshlab: String,
    pub banner: String,
}

/// All parameters of `meshing_decimation_quadric_edge_collapse` for `tool`, explicit.
/// The face target is absolute (`targetperc = 0`).
pub fn filter_params(tool: Tool, target_faces: usize) -> Value {
    debug_assert!(tool.is_meshlab());
    let best = tool == Tool::MeshlabBest;
    json!({
        "targetfacenum": target_faces,
        "targetperc": 0.0,
        "qualitythr": 0.3,
        "preserveboundary": best,
        "boundaryweight": 1.0,
        "preservenormal": best,
        "preservetopology": false,
        "optimalplacement": true,
        "planarquadric": false,
        "planarweight": 0.001,
        "qualityweight": false,
        "autoclean": true,
        "selected": false,
    })
}

/// One MeshLab decimation request.
#[derive(Debug, Clone)]
pub struct Job {
    pub tool: Tool,
    pub target_faces: usize,
    pub reps: usize,
}

#[derive(Deserialize)]
struct JobResult {
    id: String,
    times_s: Vec<f64>,
    output: String,
}

#[derive(Deserialize)]
struct DecimateResult {
    versions: Versions,
    results: Vec<JobResult>,
}

/// A scratch directory removed on drop.
struct Scratch(PathBuf);

impl Scratch {
    fn new(tag: &str) -> Result<Self> {
        static COUNTER: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("sidm-bench-{tag}-{}-{n}", std::process::id()));
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        Ok(Scratch(dir))
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn run_script(python: &str, script: &str, args: &[&Path]) -> Result<()> {
    let out = Command::new(python)
        .arg(script_dir().join(script))
        .args(args)
        .current_dir(script_dir())
        // No __pycache__ inside the source tree.
        .env("PYTHONDONTWRITEBYTECODE", "1")
        .output()
        .with_context(|| format!("spawning {python}"))?;
    if !out.status.success() {
        bail!("{script} failed ({}): {}", out.status, String::from_utf8_lossy(&out.stderr).trim());
    }
    Ok(())
}

/// Runs `jobs` on `source` in one Python process; outcomes in job order.
pub fn decimate(python: &str, source: &Mesh, jobs: &[Job]) -> Result<(Vec<Outcome>, Versions)> {
    let dir = Scratch::new("meshlab")?;
    let input = dir.0.join("source.raw");
    write_raw(&input, source)?;
    let spec: Vec<Value> = jobs
        .iter()
        .enumerate()
        .map(|(i, j)| {
            json!({"id": format!("job{i}"), "reps": j.reps.max(1), "warmup": crate::tool::WARMUP,
                   "params": filter_params(j.tool, j.target_faces)})
        })
        .collect();
    let jobs_path = dir.0.join("jobs.json");
    std::fs::write(&jobs_path, serde_json::to_vec(&spec)?)?;
    let result_path = dir.0.join("result.json");
    run_script(python, "meshlab_decimate.py", &[&input, &jobs_path, &dir.0, &result_path])?;
    let result: DecimateResult = serde_json::from_slice(&std::fs::read(&result_path)?)
        .context("parsing meshlab_decimate.py output")?;
    let mut outcomes = Vec::with_capacity(jobs.len());
    for (i, r) in result.results.iter().enumerate() {
        if r.id != format!("job{i}") {
            bail!("meshlab_decimate.py returned job {} out of order", r.id);
        }
        outcomes.push(Outcome {
            mesh: read_raw(Path::new(&r.output))?,
            times_ms: r.times_s.iter().map(|t| t * 1e3).collect(),
            uv_flipped: None,
        });
    }
    if outcomes.len() != jobs.len() {
        bail!("meshlab_decimate.py returned {} of {} jobs", outcomes.len(), jobs.len());
    }
    Ok((outcomes, result.versions))
}

/// One direction of MeshLab's `get_hausdorff_distance` (absolute distances).
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
pub struct MeshlabOneSided {
    pub max: f64,
    pub mean: f64,
    #[serde(rename = "RMS")]
    pub rms: f64,
    pub n_samples: usize,
}

/// Both directions of MeshLab's Hausdorff distance between `a` and `b`.
#[derive(Debug, Clone, Deserialize)]
pub struct MeshlabHausdorff {
    pub a_to_b: MeshlabOneSided,
    pub b_to_a: MeshlabOneSided,
    pub versions: Versions,
}

/// MeshLab's Hausdorff distance with face samples only, explicit sample counts and
/// `maxdist` raised (SPEC §7).
pub fn hausdorff(
    python: &str,
    a: &Mesh,
    b: &Mesh,
    samples_a: usize,
    samples_b: usize,
) -> Result<MeshlabHausdorff> {
    let dir = Scratch::new("hausdorff")?;
    let (pa, pb) = (dir.0.join("a.raw"), dir.0.join("b.raw"));
    write_raw(&pa, a)?;
    write_raw(&pb, b)?;
    let (na, nb) = (PathBuf::from(samples_a.to_string()), PathBuf::from(samples_b.to_string()));
    let result_path = dir.0.join("result.json");
    run_script(python, "meshlab_hausdorff.py", &[&pa, &pb, &na, &nb, &result_path])?;
    serde_json::from_slice(&std::fs::read(&result_path)?).context("parsing meshlab_hausdorff.py output")
}

//! The comparison run (issue 3, "The comparison harness").
//!
//! ```text
//! for mesh in meshes:
//!   source = load, clean, drop unreferenced vertices, strip attributes
//!   MeshLab: one Python process, every (ratio, setting) job, reps each
//!   for ratio in ratios:
//!     target = round(ratio * faces)
//!     sidm, meshopt: reps runs each, time the call alone
//!     every output: two-sided error, flipped faces, non-manifold edges (same code)
//! ```
//!
//! Every job of every tool (MeshLab's too) starts with `tool::WARMUP` untimed calls.
//! Decimations run one at a time; the metrics (rayon) run after them, never while a
//! tool is being timed.

use crate::corpus::{load_source, Source};
use crate::meshlab::{self, Job, Versions};
use crate::metrics::{measure, Metrics};
use crate::tool::{median, Outcome, Tool};
use crate::{meshopt_tool, sidm_tool};
use anyhow::Result;
use sidm_qem::{DecimateOptions, Weld};
use sidm_spatial::ErrorOptions;
use std::path::PathBuf;

/// What to run.
#[derive(Debug, Clone)]
pub struct Config {
    pub meshes: Vec<String>,
    pub ratios: Vec<f64>,
    pub reps: usize,
    pub meshes_dir: PathBuf,
    pub tools: Vec<Tool>,
    pub python: String,
    pub error: ErrorOptions,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            meshes: crate::corpus::DEFAULT_MESHES.iter().map(|s| s.to_string()).collect(),
            ratios: vec![0.5, 0.1, 0.02],
            reps: 3,
            meshes_dir: default_meshes_dir(),
            tools: vec![
                Tool::Sidm,
                Tool::SidmNoFlipGuard,
                Tool::MeshlabDefault,
                Tool::MeshlabBest,
                Tool::Meshopt,
            ],
            python: "python3".to_string(),
            error: ErrorOptions::default(),
        }
    }
}

/// `../shared/meshes` relative to the workspace root.
pub fn default_meshes_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/meshes"))
}

/// A source mesh as reported.
#[derive(Debug, Clone, serde::Serialize)]
pub struct MeshRecord {
    pub name: String,
    pub vertices: usize,
    pub faces: usize,
    pub dropped_unreferenced_vertices: usize,
    pub diagonal: f64,
}

/// One (mesh, ratio, tool) result.
#[derive(Debug, Clone)]
pub struct RunRecord {
    pub mesh: String,
    pub ratio: f64,
    pub tool: Tool,
    pub target_faces: usize,
    pub times_ms: Vec<f64>,
    pub metrics: Metrics,
}

impl RunRecord {
    /// Median decimation time (ms).
    pub fn time_ms(&self) -> f64 {
        median(&self.times_ms)
    }
}

/// Everything one run measured.
#[derive(Debug, Clone, Default)]
pub struct Report {
    pub meshes: Vec<MeshRecord>,
    pub runs: Vec<RunRecord>,
    pub meshlab: Option<Versions>,
    pub notes: Vec<String>,
    pub reps: usize,
}

/// Face target of `ratio` on `faces` faces (at least 1).
pub fn target_faces(faces: usize, ratio: f64) -> usize {
    ((ratio * faces as f64).round() as usize).max(1)
}

/// Decimates `source` with a non-MeshLab `tool`.
pub fn run_tool(source: &Source, tool: Tool, target: usize, reps: usize) -> Result<Outcome> {
    match tool {
        Tool::Sidm => sidm_tool::run(&source.mesh, target, true, reps),
        Tool::SidmNoFlipGuard => sidm_tool::run(&source.mesh, target, false, reps),
        Tool::SidmWeld => {
            let opts =
                DecimateOptions { target_faces: Some(target), weld: Weld::Always, ..Default::default() };
            sidm_tool::run_options(&source.mesh, &opts, reps)
        }
        Tool::Meshopt => meshopt_tool::run(&source.mesh, target, reps),
        Tool::MeshlabDefault | Tool::MeshlabBest => {
            anyhow::bail!("MeshLab runs through meshlab::decimate")
        }
    }
}

/// Runs the comparison; `log` receives one line per step.
pub fn run(config: &Config, mut log: impl FnMut(&str)) -> Result<Report> {
    let mut report = Report { reps: config.reps, ..Default::default() };
    let want_meshlab: Vec<Tool> = config.tools.iter().copied().filter(|t| t.is_meshlab()).collect();
    let meshlab_ok = !want_meshlab.is_empty() && meshlab::available(&config.python);
    if !want_meshlab.is_empty() && !meshlab_ok {
        report.notes.push(format!("pymeshlab not importable by {}: MeshLab skipped", config.python));
    }
    for name in &config.meshes {
        let path = config.meshes_dir.join(format!("{name}.obj"));
        if !path.exists() {
            report.notes.push(format!("{} not found: {name} skipped", path.display()));
            continue;
        }
        log(&format!("{name}: loading"));
        let source = load_source(&config.meshes_dir, name)?;
        report.meshes.push(MeshRecord {
            name: name.clone(),
            vertices: source.mesh.positions.len(),
            faces: source.mesh.faces.len(),
            dropped_unreferenced_vertices: source.dropped_vertices,
            diagonal: source.mesh.diagonal(),
        });
        let mut outcomes = Vec::new();
        if meshlab_ok {
            outcomes = run_meshlab(config, &want_meshlab, name, &source, &mut report, &mut log);
        }
        outcomes.extend(run_other_tools(config, name, &source, &mut report, &mut log));
        measure_outcomes(config, name, &source, outcomes, &mut report, &mut log);
    }
    Ok(report)
}

/// A decimation to measure: (ratio, tool, face target, what the tool returned).
type Decimated = (f64, Tool, usize, Outcome);

/// Every MeshLab tool at every ratio, in one pymeshlab process (a failure is noted).
fn run_meshlab(
    config: &Config,
    want_meshlab: &[Tool],
    name: &str,
    source: &Source,
    report: &mut Report,
    log: &mut impl FnMut(&str),
) -> Vec<Decimated> {
    let faces = source.mesh.faces.len();
    let jobs: Vec<Job> = config
        .ratios
        .iter()
        .flat_map(|&r| {
            want_meshlab.iter().map(move |&tool| Job {
                tool,
                target_faces: target_faces(faces, r),
                reps: config.reps,
            })
        })
        .collect();
    log(&format!("{name}: MeshLab, {} jobs x {} reps", jobs.len(), config.reps));
    let mut outcomes = Vec::new();
    match meshlab::decimate(&config.python, &source.mesh, &jobs) {
        Ok((outs, versions)) => {
            report.meshlab = Some(versions);
            for (job, out) in jobs.iter().zip(outs) {
                let ratio = config.ratios[outcomes.len() / want_meshlab.len()];
                outcomes.push((ratio, job.tool, job.target_faces, out));
            }
        }
        Err(e) => report.notes.push(format!("MeshLab on {name}: {e:#}")),
    }
    outcomes
}

/// Every other tool at every ratio. A failing tool is reported, not fatal: the other rows
/// stay useful.
fn run_other_tools(
    config: &Config,
    name: &str,
    source: &Source,
    report: &mut Report,
    log: &mut impl FnMut(&str),
) -> Vec<Decimated> {
    let mut outcomes = Vec::new();
    for &ratio in &config.ratios {
        let target = target_faces(source.mesh.faces.len(), ratio);
        for &tool in config.tools.iter().filter(|t| !t.is_meshlab()) {
            log(&format!("{name}: {} at {ratio}", tool.name()));
            match run_tool(source, tool, target, config.reps) {
                Ok(out) => outcomes.push((ratio, tool, target, out)),
                Err(e) => report.notes.push(format!("{} on {name} at {ratio}: {e:#}", tool.name())),
            }
        }
    }
    outcomes
}

/// The error metrics of every outcome against the source, one run record each (a failed
/// measurement is noted).
fn measure_outcomes(
    config: &Config,
    name: &str,
    source: &Source,
    outcomes: Vec<Decimated>,
    report: &mut Report,
    log: &mut impl FnMut(&str),
) {
    for (ratio, tool, target, out) in outcomes {
        log(&format!("{name}: measuring {} at {ratio}", tool.name()));
        let metrics = match measure(source, &out.mesh, &config.error) {
            Ok(m) => m,
            Err(e) => {
                report.notes.push(format!("{} on {name} at {ratio}: {e:#}", tool.name()));
                continue;
            }
        };
        report.runs.push(RunRecord {
            mesh: name.to_owned(),
            ratio,
            tool,
            target_faces: target,
            times_ms: out.times_ms,
            metrics,
        });
    }
}

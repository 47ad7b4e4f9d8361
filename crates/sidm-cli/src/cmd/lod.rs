//! `sidm lod IN... --budgets B1,B2,... --out-dir DIR [--format obj|gltf|glb] [--max-error E]`
//! (SPEC §5, §5.7, §6; issue 6): an LOD chain per input mesh in one decimation pass
//! ([`sidm::lod_chain`]), level k being the largest reduction whose SIDM against the source
//! stays ≤ B_k and whose Hausdorff max to it stays ≤ E (default 0.01).
//!
//! ```text
//! jobs := inputs expanded (a directory: its mesh files, sorted by name, not recursive)
//! par_iter(jobs) (rayon; each job's own work is deterministic):
//!     load, clean; chain := lod_chain(mesh, floor, budgets)
//!     write DIR/<stem>_lod0.<ext> (the source) .. <stem>_lod<n>.<ext>
//!           DIR/<stem>_lods.gltf|glb (gltf/glb: every distinct level through MSFT_lod)
//!           DIR/<stem>_lod.json      (the per-level summary)
//! stdout: the summary table (or --json); stderr: one line per failed file
//! ```
//!
//! A glTF input with `--format gltf|glb` keeps its scene (`scene_lod.rs`, SPEC §5.9): a chain
//! per mesh, each level file the whole scene, the `_lods` file MSFT_lod per node.
//!
//! A failed file writes nothing (the outputs written before a failed write are removed);
//! the other files finish. Exit 0, or 1 if any file failed; a lone input keeps its own
//! error's code (2 for bad input).
//!
//! Screen coverage hints of the `_lods` file (`MSFT_screencoverage`, level k is drawn while
//! the object covers at least `c_k` of the screen height): `c_k = 0.5 · sqrt(F_k / F_0)`,
//! so every level is swapped for the next one where its triangles would be as dense on
//! screen as the source's at half the screen height; the coarsest level is drawn down to
//! `min(0.5 · sqrt(F_n / F_0), 0.01)`. Reused levels (no fewer faces than the previous one)
//! are left out of that file, whose hints must strictly decrease.

use super::budget::progress_bar;
use super::simplify::ms;
use crate::error::CliError;
use crate::load::{load_mesh, print_stdout, write_text, DEMO};
use indicatif::ProgressBar;
use rayon::prelude::*;
use serde_json::{json, Value};
use sidm::{lod_chain, sorted_budgets, BudgetError, DecimateOptions, LodChain, LodOptions, Mesh};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Output mesh format of `sidm lod`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum LodFormat {
    Obj,
    Gltf,
    Glb,
}

impl LodFormat {
    pub(super) fn ext(self) -> &'static str {
        match self {
            LodFormat::Obj => "obj",
            LodFormat::Gltf => "gltf",
            LodFormat::Glb => "glb",
        }
    }
}

/// Input extensions a directory is scanned for.
const MESH_EXTENSIONS: [&str; 5] = ["obj", "ply", "gltf", "glb", "stl"];

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Input meshes: files, directories (their .obj/.ply/.gltf/.glb/.stl files, sorted by
    /// name, not recursive) or `demo:`. Several files run in parallel
    #[arg(required = true, value_name = "IN")]
    pub inputs: Vec<PathBuf>,
    /// SIDM budgets, one level each (finite, >= 0, distinct; sorted increasingly)
    #[arg(
        long,
        value_name = "B1,B2,...",
        value_delimiter = ',',
        required = true,
        allow_negative_numbers = true
    )]
    pub budgets: Vec<f64>,
    /// Output directory (created if missing): <stem>_lod<k>.<ext>, <stem>_lod.json and,
    /// for gltf/glb, <stem>_lods.<ext> with every level through MSFT_lod
    #[arg(long, value_name = "DIR")]
    pub out_dir: PathBuf,
    /// Output mesh format
    #[arg(long, value_enum, default_value = "obj")]
    pub format: LodFormat,
    /// Floor: never go below N faces
    #[arg(long, value_name = "N", conflicts_with = "ratio")]
    pub faces: Option<usize>,
    /// Floor: never go below this fraction of the faces, in (0, 1] (default 0.01)
    #[arg(long, value_name = "R")]
    pub ratio: Option<f64>,
    /// Checkpoint every F of the input faces, in (0, 1)
    #[arg(long, value_name = "F", default_value_t = 0.05)]
    pub batch: f64,
    /// Checkpoints evaluated past the first one over a level's budget
    #[arg(long, value_name = "K", default_value_t = 1)]
    pub patience: usize,
    /// Bisection resolution in collapses (default: 1 % of the failing batch)
    #[arg(long, value_name = "C")]
    pub resolution: Option<usize>,
    /// Mean-curvature estimator of the saliency
    #[arg(long, value_name = "taubin|cotan", default_value = "taubin")]
    pub curvature: sidm::CurvatureKind,
    /// Entropy bin count (default: 2 % of the input's used vertices)
    #[arg(long, value_name = "N")]
    pub bins: Option<usize>,
    /// Error bound of every level: its two-sided Hausdorff max to the input, as a fraction
    /// of the input's bounding-box diagonal, in [0, 1] (1 turns it off)
    #[arg(long, value_name = "E", allow_negative_numbers = true, default_value_t = sidm::DEFAULT_MAX_ERROR)]
    pub max_error: f64,
    /// Estimate checkpoints and bisection probes (every level and the state just past it are
    /// exact either way), measure everything exactly (off), or also audit the estimates
    #[arg(long, value_enum, value_name = "on|off|audit", default_value = "on")]
    pub estimates: super::simplify::EstimatesArg,
    #[command(flatten)]
    pub decimation: super::simplify::DecimationFlags,
    /// gltf/glb of a glTF input: store the new meshes with EXT_meshopt_compression and
    /// KHR_mesh_quantization
    #[arg(long)]
    pub compress: bool,
    /// No progress bar and no summary table
    #[arg(long)]
    pub quiet: bool,
    /// Print the summaries as one JSON object on stdout instead of the table
    #[arg(long)]
    pub json: bool,
}

/// What is shared by every job.
pub(super) struct Plan {
    pub(super) budgets: Vec<f64>,
    pub(super) floor: DecimateOptions,
    pub(super) opts: LodOptions,
    pub(super) out_dir: PathBuf,
    pub(super) format: LodFormat,
    pub(super) compress: bool,
}

/// One input mesh.
pub(super) struct Job {
    pub(super) path: PathBuf,
    pub(super) stem: String,
}

/// A finished job: its summary (the `_lod.json` object) and the table row.
pub(super) struct Done {
    pub(super) summary: Value,
    pub(super) faces: Vec<(usize, bool)>,
    pub(super) sidm: Vec<f64>,
    pub(super) ms: f64,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let plan = plan(&args)?;
    let jobs = expand(&args.inputs)?;
    check_outputs(&jobs, &plan)?;
    let t0 = Instant::now();
    let bar = progress_bar(args.quiet, jobs.len() as u64, "files");
    let results: Vec<Result<Done, CliError>> = jobs
        .par_iter()
        .map(|job| {
            let r = run_job(job, &plan, bar.as_ref());
            if let Some(b) = &bar {
                b.inc(1);
            }
            r
        })
        .collect();
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    if jobs.len() == 1 {
        // A lone input keeps its own error (and exit code).
        let done = results.into_iter().next().expect("one job")?;
        return report(&args, &jobs, &[Ok(done)], t0);
    }
    report(&args, &jobs, &results, t0)?;
    let failed = results.iter().filter(|r| r.is_err()).count();
    if failed > 0 {
        return Err(CliError::Other(anyhow::anyhow!("{failed} of {} files failed", jobs.len())));
    }
    Ok(())
}

/// Options from the flags; any range error is a usage error (exit 2), before any work.
fn plan(args: &Args) -> Result<Plan, CliError> {
    let usage = |e: BudgetError| CliError::Usage(format!("--{e}"));
    let budgets = sorted_budgets(&args.budgets).map_err(usage)?;
    super::simplify::check_max_error(Some(args.max_error))?;
    let opts = LodOptions {
        batch: args.batch,
        patience: args.patience,
        resolution: args.resolution,
        curvature: args.curvature,
        bins: args.bins,
        max_error: Some(args.max_error),
        estimates: args.estimates.into(),
        ..Default::default()
    };
    opts.level(budgets[0]).validate().map_err(usage)?;
    let floor = super::simplify::checked_options(
        args.faces,
        args.ratio,
        sidm::DEFAULT_FLOOR_RATIO,
        &args.decimation,
    )?;
    if args.out_dir.exists() && !args.out_dir.is_dir() {
        return Err(CliError::Usage(format!("--out-dir {}: not a directory", args.out_dir.display())));
    }
    if args.compress && args.format == LodFormat::Obj {
        return Err(CliError::Usage("--compress writes glTF: add --format gltf or --format glb".into()));
    }
    Ok(Plan {
        budgets,
        floor,
        opts,
        out_dir: args.out_dir.clone(),
        format: args.format,
        compress: args.compress,
    })
}

/// The inputs as jobs: `demo:`, files, and each directory's mesh files sorted by name.
/// Two inputs with the same stem would write the same outputs: a usage error.
fn expand(inputs: &[PathBuf]) -> Result<Vec<Job>, CliError> {
    let mut jobs = Vec::new();
    for input in inputs {
        if input.as_os_str() == DEMO {
            jobs.push(Job { path: input.clone(), stem: "demo".into() });
        } else if input.is_dir() {
            let entries = std::fs::read_dir(input).map_err(|e| {
                CliError::Input(format!("{}: cannot list the directory: {e}", input.display()))
            })?;
            let mut files = Vec::new();
            for entry in entries {
                let p = entry
                    .map_err(|e| {
                        CliError::Input(format!("{}: cannot list the directory: {e}", input.display()))
                    })?
                    .path();
                let ext = p.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
                if p.is_file() && ext.is_some_and(|e| MESH_EXTENSIONS.contains(&e.as_str())) {
                    files.push(p);
                }
            }
            if files.is_empty() {
                return Err(CliError::Input(format!(
                    "{}: no .obj, .ply, .gltf, .glb or .stl file in the directory",
                    input.display()
                )));
            }
            files.sort_by(|a, b| a.file_name().cmp(&b.file_name()));
            jobs.extend(files.into_iter().map(|p| Job { stem: stem(&p), path: p }));
        } else {
            jobs.push(Job { path: input.clone(), stem: stem(input) });
        }
    }
    let mut seen = std::collections::BTreeMap::new();
    for j in &jobs {
        if let Some(other) = seen.insert(j.stem.clone(), &j.path) {
            return Err(CliError::Usage(format!(
                "{} and {} would write the same outputs ({}_lod*)",
                other.display(),
                j.path.display(),
                j.stem
            )));
        }
    }
    Ok(jobs)
}

/// No output of any job may replace an input of the run (`sidm lod dir --out-dir dir` run
/// a second time would read `m_lod0.obj` while `m.obj`'s chain replaces it): every name a
/// job can write (`STEM_lod0..=N`, `STEM_lods`, `STEM_lod.json`) against every input.
fn check_outputs(jobs: &[Job], plan: &Plan) -> Result<(), CliError> {
    let mut names: Vec<(String, PathBuf)> = Vec::new();
    for j in jobs {
        let flag = format!("the output of {}:", j.path.display());
        let files = (0..=plan.budgets.len())
            .map(|k| level_name(&j.stem, k, plan.format))
            .chain(lods_name(&j.stem, plan.format))
            .chain([summary_name(&j.stem)]);
        names.extend(files.map(|f| (flag.clone(), plan.out_dir.join(f))));
    }
    let inputs: Vec<&Path> = jobs.iter().map(|j| j.path.as_path()).collect();
    let outputs: Vec<(&str, &Path)> = names.iter().map(|(f, p)| (f.as_str(), p.as_path())).collect();
    crate::paths::check_outputs(&inputs, &outputs)
}

/// The file of level `k` (0 = the source) of the input with stem `stem`.
pub(super) fn level_name(stem: &str, k: usize, format: LodFormat) -> String {
    format!("{stem}_lod{k}.{}", format.ext())
}

/// The file with every distinct level (MSFT_lod), for glTF and GLB.
pub(super) fn lods_name(stem: &str, format: LodFormat) -> Option<String> {
    (format != LodFormat::Obj).then(|| format!("{stem}_lods.{}", format.ext()))
}

/// The per-level summary.
pub(super) fn summary_name(stem: &str) -> String {
    format!("{stem}_lod.json")
}

fn stem(p: &Path) -> String {
    p.file_stem().map_or_else(|| "mesh".into(), |s| s.to_string_lossy().into_owned())
}

/// Load, build the chain, write every output of one input.
fn run_job(job: &Job, plan: &Plan, bar: Option<&ProgressBar>) -> Result<Done, CliError> {
    if plan.format != LodFormat::Obj && super::scene::is_scene(&job.path, &job.path) {
        // a glTF scene: a chain per mesh, the scene kept in every output
        return super::scene_lod::run_job(job, plan);
    }
    if plan.compress {
        return Err(CliError::Usage(format!("{}: --compress needs a glTF input", job.path.display())));
    }
    let t0 = Instant::now();
    let loaded = load_mesh(&job.path).map_err(|e| names_file(e, &job.path))?;
    let load_ms = ms(t0);
    let n = plan.budgets.len();
    let mut on_checkpoint = |level: usize, c: &sidm::Checkpoint| {
        if let Some(b) = bar {
            let s = c.sidm.map_or(String::new(), |s| format!(", SIDM {s:.4}"));
            b.set_message(format!("{}: level {level}/{n}, {} faces{s}", job.stem, c.faces));
        }
    };
    let t = Instant::now();
    let chain = lod_chain(&loaded.mesh, &plan.floor, &plan.budgets, &plan.opts, &mut on_checkpoint)
        .map_err(|e| chain_error(e, &job.path))?;
    let chain_ms = ms(t);

    let t = Instant::now();
    let mut meshes: Vec<&Mesh> = vec![&loaded.mesh];
    meshes.extend(chain.levels.iter().map(|l| &l.mesh));
    let names: Vec<String> = (0..meshes.len()).map(|k| level_name(&job.stem, k, plan.format)).collect();
    // The levels drawn by the `_lods` file: level 0 and every level that is not reused.
    let distinct: Vec<usize> =
        std::iter::once(0).chain(chain.levels.iter().filter(|l| !l.reused).map(|l| l.level)).collect();
    let coverage = screen_coverage(&distinct.iter().map(|&k| meshes[k].faces.len()).collect::<Vec<_>>());
    let lods_name = lods_name(&job.stem, plan.format);
    let mut summary = summary_json(job, plan, &chain, &loaded.mesh, &names);
    if let Some(name) = &lods_name {
        summary["lods_file"] = json!(name);
        summary["lods_levels"] = json!(distinct);
        summary["screen_coverage"] = json!(coverage);
    }
    let mut written: Vec<PathBuf> = Vec::new();
    let write = |written: &mut Vec<PathBuf>, summary: &mut Value| -> Result<(), CliError> {
        std::fs::create_dir_all(&plan.out_dir)
            .map_err(|e| CliError::Input(format!("{}: cannot create: {e}", plan.out_dir.display())))?;
        for (mesh, name) in meshes.iter().zip(&names) {
            let p = plan.out_dir.join(name);
            written.push(p.clone());
            sidm_io::write_mesh(&p, mesh)?;
        }
        if let Some(name) = &lods_name {
            let p = plan.out_dir.join(name);
            written.push(p.clone());
            let levels: Vec<&Mesh> = distinct.iter().map(|&k| meshes[k]).collect();
            write_lods_file(&p, &levels, &coverage)?;
        }
        summary["time_ms"] = json!({
            "load": load_ms,
            "init": chain.init_ms,
            "chain": chain_ms,
            "write": ms(t),
            "total": ms(t0),
        });
        let p = plan.out_dir.join(summary_name(&job.stem));
        written.push(p.clone());
        write_text(&p, &(serde_json::to_string_pretty(summary)? + "\n"))
    };
    if let Err(e) = write(&mut written, &mut summary) {
        // Never leave a partial set of outputs for a file that failed.
        for p in &written {
            let _ = std::fs::remove_file(p);
            if plan.format == LodFormat::Gltf {
                let _ = std::fs::remove_file(p.with_extension("bin"));
            }
        }
        return Err(names_file(e, &job.path));
    }
    let mut faces = vec![(loaded.mesh.faces.len(), false)];
    faces.extend(chain.levels.iter().map(|l| (l.faces(), l.reused)));
    Ok(Done { summary, faces, sidm: chain.levels.iter().map(|l| l.sidm).collect(), ms: ms(t0) })
}

/// All levels in one glTF/GLB through MSFT_lod (`sidm_io::write_gltf_lods`).
fn write_lods_file(path: &Path, levels: &[&Mesh], coverage: &[f64]) -> Result<(), CliError> {
    Ok(sidm_io::write_gltf_lods(path, levels, coverage)?)
}

/// `c_k = 0.5 · sqrt(F_k / F_0)`, the last one at most 0.01 (see the module docs).
pub(super) fn screen_coverage(faces: &[usize]) -> Vec<f64> {
    let f0 = faces[0].max(1) as f64;
    let mut c: Vec<f64> = faces.iter().map(|&f| 0.5 * (f as f64 / f0).sqrt()).collect();
    if let Some(last) = c.last_mut() {
        *last = last.min(0.01);
    }
    c
}

/// The `_lod.json` object (without `time_ms`): level 0 is the source.
fn summary_json(job: &Job, plan: &Plan, chain: &LodChain, source: &Mesh, names: &[String]) -> Value {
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
        "file": names[0],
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
            "file": names[l.level],
            "collapses": l.collapses,
            "stop": format!("{:?}", l.stop),
            "checkpoints": l.checkpoints.len(),
            "bisection_steps": l.bisection.len(),
        }));
    }
    json!({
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
    })
}

/// The table (or JSON) on stdout and one stderr line per failed file, in input order.
fn report(
    args: &Args,
    jobs: &[Job],
    results: &[Result<Done, CliError>],
    t0: Instant,
) -> Result<(), CliError> {
    for r in results {
        if let Err(e) = r {
            eprintln!("sidm: error: {e}");
        }
    }
    if args.json {
        let files: Vec<&Value> = results.iter().filter_map(|r| r.as_ref().ok()).map(|d| &d.summary).collect();
        let failed: Vec<Value> = jobs
            .iter()
            .zip(results)
            .filter_map(|(j, r)| {
                r.as_ref()
                    .err()
                    .map(|e| json!({ "file": j.path.display().to_string(), "error": e.to_string() }))
            })
            .collect();
        let v = json!({ "files": files, "failed": failed, "total_ms": ms(t0) });
        return print_stdout(&(serde_json::to_string_pretty(&v)? + "\n"));
    }
    if args.quiet {
        return Ok(());
    }
    let mut rows = vec![["file".to_string(), "levels".into(), "faces".into(), "sidm".into(), "time".into()]];
    let mut any_reused = false;
    for (j, r) in jobs.iter().zip(results) {
        let name =
            j.path.file_name().map_or_else(|| j.path.display().to_string(), |n| n.to_string_lossy().into());
        match r {
            Ok(d) => {
                any_reused |= d.faces.iter().any(|f| f.1);
                let faces: Vec<String> = d
                    .faces
                    .iter()
                    .map(|&(f, reused)| format!("{f}{}", if reused { "*" } else { "" }))
                    .collect();
                let sidm: Vec<String> = d.sidm.iter().map(|s| format!("{s:.4}")).collect();
                rows.push([
                    name,
                    (d.faces.len() - 1).to_string(),
                    faces.join(" > "),
                    sidm.join(" "),
                    format!("{:.1} s", d.ms / 1e3),
                ]);
            }
            Err(_) => rows.push([name, "-".into(), "failed".into(), "-".into(), "-".into()]),
        }
    }
    let widths: Vec<usize> =
        (0..5).map(|c| rows.iter().map(|r| r[c].chars().count()).max().unwrap_or(0)).collect();
    let mut text = String::new();
    for r in &rows {
        let line: Vec<String> = r.iter().zip(&widths).map(|(s, w)| format!("{s:<w$}")).collect();
        text += line.join("  ").trim_end();
        text += "\n";
    }
    if any_reused {
        text += "* reused: no reduction below the previous level fits within that level's budget\n";
    }
    text += &format!("{} file(s) -> {}, {:.1} s\n", jobs.len(), args.out_dir.display(), ms(t0) / 1e3);
    print_stdout(&text)
}

/// The chain's errors, naming the file (as `simplify --budget` maps them).
pub(super) fn chain_error(e: BudgetError, path: &Path) -> CliError {
    let file = path.display();
    match e {
        BudgetError::BadOption(m) => CliError::Usage(format!("{file}: {m}")),
        BudgetError::DegenerateSource
        | BudgetError::Saliency(_)
        | BudgetError::Render(_)
        | BudgetError::Spatial(_) => CliError::Input(format!("{file}: {e}")),
        e => CliError::Other(anyhow::Error::from(e).context(file.to_string())),
    }
}

/// Make sure the one error line names the file.
pub(super) fn names_file(e: CliError, path: &Path) -> CliError {
    let file = path.display().to_string();
    match e {
        CliError::Usage(m) if !m.contains(&file) => CliError::Usage(format!("{file}: {m}")),
        CliError::Input(m) if !m.contains(&file) => CliError::Input(format!("{file}: {m}")),
        CliError::Other(e) if !format!("{e:#}").contains(&file) => CliError::Other(e.context(file)),
        e => e,
    }
}

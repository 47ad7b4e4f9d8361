//! `sidm lod IN... --budgets B1,B2,... --out-dir DIR [--format obj|gltf|glb] [--max-error E]`
//! (SPEC §5, §5.7, §6; issue 6): an LOD chain per input mesh in one decimation pass
//! ([`sidm::lod_chain`]), level k being the largest reduction whose SIDM against the source
//! stays ≤ B_k and whose Hausdorff max to it stays ≤ E (default 0.01).
//!
//! ```text
//! jobs := inputs expanded (sidm::lod_jobs); no output may name an input
//! sidm::run_lod_jobs(jobs) (rayon; each job: load, chain, write its files, its summary)
//! stdout: the summary table (or --json, sidm::lod_batch_json); stderr: one line per failed file
//! ```
//!
//! A glTF input with `--format gltf|glb` keeps its scene (a chain per mesh, each level file
//! the whole scene, the `_lods` file MSFT_lod per node; SPEC §5.9).
//!
//! What a job writes, and the screen-coverage hints of the `_lods` file, are
//! [`sidm::lod_files`]' (shared with the Python bindings). A failed file writes nothing; the
//! other files finish. Exit 0, or 1 if any file failed; a lone input keeps its own error's
//! code (2 for bad input).

use super::report::{ms, progress_bar};
use crate::error::CliError;
use crate::load::print_stdout;
use sidm::{lod_batch_json, lod_jobs, run_lod_jobs, BudgetError, LodDone, LodJob, LodOptions, LodPlan};
use std::path::PathBuf;
use std::time::Instant;

/// Output mesh format of `sidm lod`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum LodFormat {
    Obj,
    Gltf,
    Glb,
}

impl From<LodFormat> for sidm::LodFormat {
    fn from(f: LodFormat) -> Self {
        match f {
            LodFormat::Obj => sidm::LodFormat::Obj,
            LodFormat::Gltf => sidm::LodFormat::Gltf,
            LodFormat::Glb => sidm::LodFormat::Glb,
        }
    }
}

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
    /// Output mesh format (a glTF input with gltf/glb keeps its scene: a chain per mesh)
    #[arg(long, value_enum, default_value = "obj")]
    pub format: LodFormat,
    /// Write glTF outputs with EXT_meshopt_compression and quantized attributes (glTF input
    /// and --format gltf|glb)
    #[arg(long)]
    pub compress: bool,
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
    /// of the input's bounding-box diagonal (a glTF scene: per mesh, of the scene's
    /// world-space diagonal), in [0, 1] (1 turns it off)
    #[arg(long, value_name = "E", allow_negative_numbers = true, default_value_t = sidm::DEFAULT_MAX_ERROR)]
    pub max_error: f64,
    /// Estimate checkpoints and bisection probes (every level and the state just past it are
    /// exact either way), measure everything exactly (off), or also audit the estimates
    #[arg(long, value_enum, value_name = "on|off|audit", default_value = "on")]
    pub estimates: super::flags::EstimatesArg,
    #[command(flatten)]
    pub decimation: super::flags::DecimationFlags,
    /// No progress bar and no summary table
    #[arg(long)]
    pub quiet: bool,
    /// Print the summaries as one JSON object on stdout instead of the table
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let plan = plan(&args)?;
    let jobs = lod_jobs(&args.inputs).map_err(|e| CliError::from_facade(e, None))?;
    plan.check_outputs(&jobs).map_err(|e| CliError::Usage(e.to_string()))?;
    let t0 = Instant::now();
    let bar = progress_bar(args.quiet, jobs.len() as u64, "files");
    let n = plan.budgets.len();
    let progress = |job: &LodJob, level: usize, c: Option<&sidm::Checkpoint>| {
        let Some(b) = &bar else { return };
        match c {
            Some(c) => {
                let s = c.sidm.map_or(String::new(), |s| format!(", SIDM {s:.4}"));
                b.set_message(format!("{}: level {level}/{n}, {} faces{s}", job.stem, c.faces));
            }
            None => b.inc(1),
        }
    };
    let results: Vec<Result<LodDone, CliError>> = run_lod_jobs(&jobs, &plan, &progress)
        .into_iter()
        .map(|r| r.map_err(|e| CliError::from_facade(e, None)))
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

/// Options from the flags (the decimator's flags first, then budgets, loop options and
/// `--out-dir`); any range error is a usage error (exit 2), before any work.
fn plan(args: &Args) -> Result<LodPlan, CliError> {
    let usage = |e: BudgetError| CliError::from_facade(e, None);
    super::flags::check_max_error(Some(args.max_error))?;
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
    let floor =
        super::flags::checked_options(args.faces, args.ratio, sidm::DEFAULT_FLOOR_RATIO, &args.decimation)?;
    if args.compress && args.format == LodFormat::Obj {
        return Err(CliError::Usage("--compress writes glTF: add --format gltf or --format glb".into()));
    }
    let mut plan =
        LodPlan::new(&args.budgets, floor, opts, &args.out_dir, args.format.into()).map_err(usage)?;
    plan.compress = args.compress;
    Ok(plan)
}

/// The table (or JSON) on stdout and one stderr line per failed file, in input order.
fn report(
    args: &Args,
    jobs: &[LodJob],
    results: &[Result<LodDone, CliError>],
    t0: Instant,
) -> Result<(), CliError> {
    for r in results {
        if let Err(e) = r {
            eprintln!("sidm: error: {e}");
        }
    }
    if args.json {
        let v = lod_batch_json(jobs, results, ms(t0));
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

//! `sidm simplify IN OUT [--faces N | --ratio R] [--budget B] [--batch F] [--patience K]
//! [--resolution C] [--curvature taubin|cotan] [--bins N] [--preserve-boundary]
//! [--attribute-weight W] [--no-source-flip-guard] [--compress] [--report FILE.json]
//! [--plot FILE.svg] [--quiet]` (SPEC §5, §6).
//! Without a target or a budget it keeps 50 % of the faces, like MeshLab. A glTF input with
//! a glTF OUT keeps its scene and decimates each mesh on its own (`scene.rs`, SPEC §5.9).

use crate::error::CliError;
use crate::load::{load_mesh, print_stdout, write_text};
use serde_json::{json, Value};
use sidm_qem::{DecimateOptions, DecimateStats};
use std::path::PathBuf;
use std::time::Instant;

/// Decimator flags shared by `simplify` and `lod`.
#[derive(clap::Args, Debug)]
pub struct DecimationFlags {
    /// Freeze border vertices (they never move and are never removed)
    #[arg(long)]
    pub preserve_boundary: bool,
    /// Weight of the UV error in the collapse cost, relative to the geometric error
    /// (0 = geometry only; UV, normal and material seams are kept either way)
    #[arg(
        long,
        value_name = "W",
        allow_negative_numbers = true,
        default_value_t = DecimateOptions::default().attribute_weight
    )]
    pub attribute_weight: f64,
    /// Allow collapses that leave a face near a border facing away from the nearest
    /// source surface (the source-flip guard, on by default, refuses them; without it
    /// meshes with holes decimate faster)
    #[arg(long)]
    pub no_source_flip_guard: bool,
}

#[derive(clap::Args, Debug)]
#[command(group = clap::ArgGroup::new("perceptual").multiple(true))]
pub struct Args {
    /// Input mesh (.obj, .ply, .gltf, .glb; `demo:` for the built-in demo mesh)
    pub input: PathBuf,
    /// Output mesh; the format follows the extension. Written atomically.
    pub output: PathBuf,
    /// Keep exactly N faces (±1 where a border collapse removes one face)
    #[arg(long, value_name = "N", conflicts_with = "ratio")]
    pub faces: Option<usize>,
    /// Keep this fraction of the faces, in (0, 1] (default 0.5 without --faces/--budget)
    #[arg(long, value_name = "R")]
    pub ratio: Option<f64>,
    /// Perceptual budget: stop at the largest reduction whose SIDM against the input stays
    /// <= B (SPEC §5). --faces/--ratio then act as a floor (default floor: 1 % of the faces)
    #[arg(long, value_name = "B", allow_negative_numbers = true, group = "perceptual")]
    pub budget: Option<f64>,
    /// Image budget: stop at the largest reduction whose image error (1 - mean SSIM of
    /// shaded renders from 24 views, framed on the input) stays <= E; with --budget both hold
    #[arg(long, value_name = "E", allow_negative_numbers = true, group = "perceptual")]
    pub image_budget: Option<f64>,
    /// With a budget: checkpoint every F of the input faces, in (0, 1)
    #[arg(long, value_name = "F", default_value_t = 0.05, requires = "perceptual")]
    pub batch: f64,
    /// With a budget: checkpoints evaluated past the first one over the budget
    #[arg(long, value_name = "K", default_value_t = 1, requires = "perceptual")]
    pub patience: usize,
    /// With a budget: bisection resolution in collapses (default: 1 % of the failing batch)
    #[arg(long, value_name = "C", requires = "perceptual")]
    pub resolution: Option<usize>,
    /// With a budget: mean-curvature estimator of the saliency
    #[arg(long, value_name = "taubin|cotan", default_value = "taubin", requires = "perceptual")]
    pub curvature: sidm::CurvatureKind,
    /// With a budget: entropy bin count (default: 2 % of the input's used vertices)
    #[arg(long, value_name = "N", requires = "perceptual")]
    pub bins: Option<usize>,
    /// With a budget: plot SIDM against the fraction of faces removed (SVG)
    #[arg(long, value_name = "FILE.svg", requires = "perceptual")]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub decimation: DecimationFlags,
    /// glTF output: store the new meshes with EXT_meshopt_compression and
    /// KHR_mesh_quantization (octahedral normals, 16-bit exponential positions and UVs)
    #[arg(long)]
    pub compress: bool,
    /// Write a JSON report (counts, time per phase, error reached, rejections; for a glTF
    /// scene, one entry per mesh)
    #[arg(long, value_name = "FILE.json")]
    pub report: Option<PathBuf>,
    /// No summary line and no progress bar
    #[arg(long)]
    pub quiet: bool,
}

pub fn run(args: Args) -> Result<(), CliError> {
    // `simplify IN IN` replaces IN on success (asked for explicitly); a report or a plot
    // over the input, or over OUT or each other, is a mistake that would lose a file.
    let mut side = Vec::new();
    side.extend(args.report.as_deref().map(|p| ("--report", p)));
    side.extend(args.plot.as_deref().map(|p| ("--plot", p)));
    crate::paths::check_outputs(&[&args.input], &side)?;
    side.insert(0, ("OUT", args.output.as_path()));
    crate::paths::check_outputs(&[], &side)?;
    let opts = decimate_options(&args)?;
    if super::scene::is_scene(&args.input, &args.output) {
        return super::scene::run(&args, opts);
    }
    if args.compress {
        return Err(CliError::Usage("--compress needs a glTF input and a .gltf or .glb OUT".into()));
    }
    if args.budget.is_some() || args.image_budget.is_some() {
        return super::budget::run(&args, opts);
    }
    let t0 = Instant::now();
    let loaded = load_mesh(&args.input)?;
    let load_ms = ms(t0);
    let input = (loaded.mesh.positions.len(), loaded.mesh.faces.len());

    let t = Instant::now();
    let out = sidm_qem::decimate_owned(loaded.mesh, &opts).map_err(|e| CliError::Usage(e.to_string()))?;
    let decimate_ms = ms(t);

    let t = Instant::now();
    sidm_io::write_mesh(&args.output, &out.mesh)?;
    let write_ms = ms(t);

    let notes = notes(&out.stats);
    for n in &notes {
        eprintln!("sidm: note: {n}");
    }
    if let Some(path) = &args.report {
        let report = json!({
            "input": { "file": args.input.display().to_string(), "vertices": input.0, "faces": input.1 },
            "output": {
                "file": args.output.display().to_string(),
                "vertices": out.mesh.positions.len(),
                "faces": out.mesh.faces.len(),
            },
            "time_ms": {
                "load": load_ms,
                "init": out.stats.init_ms,
                "collapse": out.stats.collapse_ms,
                "decimate": decimate_ms,
                "write": write_ms,
                "total": ms(t0),
            },
            "decimation": stats_json(&out.stats),
            "notes": notes,
        });
        write_text(path, &(serde_json::to_string_pretty(&report)? + "\n"))?;
    }
    if !args.quiet {
        print_stdout(&format!(
            "{}: {} -> {} faces, {} -> {} vertices, max error {:.3e} of the diagonal, {:.0} ms\n",
            args.output.display(),
            input.1,
            out.mesh.faces.len(),
            input.0,
            out.mesh.positions.len(),
            out.stats.max_error,
            ms(t0)
        ))?;
    }
    Ok(())
}

/// The decimator's options from the flags; range errors are usage errors (exit 2).
pub fn decimate_options(args: &Args) -> Result<DecimateOptions, CliError> {
    let base = if args.budget.is_some() || args.image_budget.is_some() {
        sidm::DEFAULT_FLOOR_RATIO
    } else {
        DecimateOptions::default().ratio
    };
    checked_options(args.faces, args.ratio, base, &args.decimation)
}

/// Decimator options shared by `simplify` and `lod`: `--faces N` / `--ratio R` (a target or
/// a floor; `default_ratio` without either) and the [`DecimationFlags`], each range-checked
/// as a usage error.
pub fn checked_options(
    faces: Option<usize>,
    ratio: Option<f64>,
    default_ratio: f64,
    flags: &DecimationFlags,
) -> Result<DecimateOptions, CliError> {
    let DecimationFlags { preserve_boundary, attribute_weight, no_source_flip_guard } = *flags;
    if !(attribute_weight >= 0.0 && attribute_weight.is_finite()) {
        return Err(CliError::Usage(format!("--attribute-weight must be >= 0, got {attribute_weight}")));
    }
    let mut opts = DecimateOptions {
        preserve_boundary,
        attribute_weight,
        source_flip_guard: !no_source_flip_guard,
        ratio: default_ratio,
        ..Default::default()
    };
    if let Some(n) = faces {
        if n == 0 {
            return Err(CliError::Usage("--faces must be at least 1".into()));
        }
        opts.target_faces = Some(n);
    }
    if let Some(r) = ratio {
        if !(r > 0.0 && r <= 1.0) {
            return Err(CliError::Usage(format!("--ratio must be in (0, 1], got {r}")));
        }
        opts.ratio = r;
    }
    opts.validate().map_err(|e| CliError::Usage(e.to_string()))?;
    Ok(opts)
}

/// Decimation statistics as the report's `decimation` object.
pub fn stats_json(s: &DecimateStats) -> Value {
    json!({
        "target_faces": s.target_faces,
        "collapses": s.collapses,
        "reached_target": s.reached_target,
        "stop_reason": format!("{:?}", s.reason),
        "max_error": s.max_error,
        "rejections": {
            "link": s.rejections.link,
            "normal_turn": s.rejections.normal_turn,
            "fold": s.rejections.fold,
            "source_flip": s.rejections.source_flip,
            "quality": s.rejections.quality,
            "seam": s.rejections.seam,
            "uv_flip": s.rejections.uv_flip,
            "skin": s.rejections.skin,
        },
        "frozen_vertices": s.frozen_vertices,
        "non_manifold_vertices": s.non_manifold_vertices,
    })
}

/// Human-readable notes on how the run ended, when it is not the plain case.
pub fn notes(s: &DecimateStats) -> Vec<String> {
    use sidm_qem::StopReason::*;
    match s.reason {
        TargetAboveInput => vec![format!(
            "target {} faces is not below the input's {}: nothing to remove, output equals input",
            s.target_faces, s.input_faces
        )],
        NoValidCollapse => vec![format!(
            "stopped at {} faces, short of the target {}: every remaining collapse would break a guarantee \
             (link condition, normal turn, face quality) or touch a frozen vertex",
            s.output_faces, s.target_faces
        )],
        _ => vec![],
    }
}

pub fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

//! The flags of `sidm simplify` (its [`Args`]) and those `sidm lod` shares with it
//! ([`DecimationFlags`], `--estimates`, `--faces`/`--ratio` as a floor, `--max-error`), each
//! range-checked as a usage error (exit 2) before any work, the messages naming the flag.

use crate::error::CliError;
use sidm_qem::DecimateOptions;
use std::path::PathBuf;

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
    /// Let normal creases and seams whose sides (nearly) agree collapse, the attribute error
    /// in the cost (meshoptimizer's Permissive); UV charts, materials and groups stay
    /// protected
    #[arg(long)]
    pub permissive: bool,
    /// Remove whole parts (connected pieces) whose removal stays within the error bound
    /// (--max-error, default 0.01 of the diagonal) once collapses cost as much; small parts
    /// keep their shape until then (meshoptimizer's Prune)
    #[arg(long)]
    pub prune: bool,
}

/// The error bound `--prune` uses when none is given (fraction of the diagonal; the
/// budget modes' default `--max-error`).
pub const DEFAULT_PRUNE_ERROR: f64 = 0.01;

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
    /// Perceptual budget: stop at the largest reduction whose SIDM against the input (the
    /// change in salient information entropy) stays <= B, found by checkpoints every --batch
    /// of the faces, a rollback to the best passing one and a bisection inside the failing
    /// batch. --faces/--ratio then act as a floor (default floor: 1 % of the faces)
    #[arg(long, value_name = "B", allow_negative_numbers = true, group = "perceptual")]
    pub budget: Option<f64>,
    /// Image budget: stop at the largest reduction whose image error (1 - mean SSIM of
    /// shaded renders from 24 views, framed on the input) stays <= E; with --budget both hold
    #[arg(long, value_name = "E", allow_negative_numbers = true, group = "perceptual")]
    pub image_budget: Option<f64>,
    /// Error bound: the output's two-sided Hausdorff max to the input (as `compare
    /// --geometric` measures it), as a fraction of the input's bounding-box diagonal, in
    /// [0, 1]. Alone: stop at the largest reduction within it (--faces/--ratio a floor).
    /// Every budget holds one, default 0.01; 1 turns it off. A glTF scene: per mesh, as a
    /// fraction of the scene's world-space diagonal
    #[arg(long, value_name = "E", allow_negative_numbers = true, group = "perceptual")]
    pub max_error: Option<f64>,
    /// With a budget: checkpoint every F of the input faces, in (0, 1)
    #[arg(long, value_name = "F", default_value_t = 0.05, requires = "perceptual")]
    pub batch: f64,
    /// With a budget: checkpoints evaluated past the first one over the budget
    #[arg(long, value_name = "K", default_value_t = 1, requires = "perceptual")]
    pub patience: usize,
    /// With a budget: bisection resolution in collapses (default: 1 % of the failing batch)
    #[arg(long, value_name = "C", requires = "perceptual")]
    pub resolution: Option<usize>,
    /// With a budget: estimate checkpoints and bisection probes (the output and the state
    /// just past it are exact either way), measure everything exactly (off), or estimate
    /// and also measure every estimated state exactly for the report (audit)
    #[arg(long, value_enum, value_name = "on|off|audit", default_value = "on", requires = "perceptual")]
    pub estimates: EstimatesArg,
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

/// `--estimates` (SPEC §5.4).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum EstimatesArg {
    On,
    Off,
    Audit,
}

impl From<EstimatesArg> for sidm::Estimates {
    fn from(e: EstimatesArg) -> Self {
        match e {
            EstimatesArg::On => sidm::Estimates::On,
            EstimatesArg::Off => sidm::Estimates::Off,
            EstimatesArg::Audit => sidm::Estimates::Audit,
        }
    }
}

impl Args {
    /// A budget, an image budget or an error bound in force: the search of SPEC §5 (an
    /// error bound of 1 or more alone is no bound: plain decimation).
    pub fn searched(&self) -> bool {
        self.budget.is_some()
            || self.image_budget.is_some()
            || self.max_error.is_some_and(|e| e < 1.0 || e.is_nan())
    }
}

/// The facade's options from the flags, every range checked before any work (usage errors,
/// exit 2, messages naming the `--flag`).
pub fn options(args: &Args) -> Result<sidm::Options, CliError> {
    let base = if args.searched() { sidm::DEFAULT_FLOOR_RATIO } else { DecimateOptions::default().ratio };
    let checked = checked_options(args.faces, args.ratio, base, &args.decimation)?;
    let opts = sidm::Options {
        faces: args.faces,
        ratio: args.ratio,
        budget: args.budget,
        image_budget: args.image_budget,
        max_error: args.max_error,
        batch: args.batch,
        patience: args.patience,
        resolution: args.resolution,
        estimates: args.estimates.into(),
        curvature: args.curvature,
        bins: args.bins,
        decimate: DecimateOptions { target_faces: None, ratio: DecimateOptions::default().ratio, ..checked },
    };
    if let Some(b) = opts.budget_options() {
        b.validate().map_err(|e| CliError::from_facade(e, None))?;
    }
    opts.validate().map_err(|e| CliError::from_facade(e, None))?;
    Ok(opts)
}

/// `--max-error` in [0, 1] (1 = no bound), else a usage error before any work.
pub fn check_max_error(max_error: Option<f64>) -> Result<(), CliError> {
    match max_error {
        Some(e) if !(0.0..=1.0).contains(&e) => Err(CliError::Usage(format!(
            "--max-error must be a fraction of the diagonal in [0, 1] (1 = no bound), got {e}"
        ))),
        _ => Ok(()),
    }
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
    let DecimationFlags { preserve_boundary, attribute_weight, no_source_flip_guard, permissive, prune } =
        *flags;
    if !(attribute_weight >= 0.0 && attribute_weight.is_finite()) {
        return Err(CliError::Usage(format!("--attribute-weight must be >= 0, got {attribute_weight}")));
    }
    let mut opts = DecimateOptions {
        preserve_boundary,
        attribute_weight,
        source_flip_guard: !no_source_flip_guard,
        permissive,
        prune_error: prune.then_some(DEFAULT_PRUNE_ERROR),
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

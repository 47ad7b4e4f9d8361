//! `sidm compare SOURCE OTHER [--bins N] [--curvature taubin|cotan] [--fast] [--geometric]
//! [--image] [--json]` (SPEC §4, §6): the salient information entropies of both meshes and
//! SIDM = |1 - H_other / H_source|, with eps and the bin count N taken from the source;
//! `--geometric` adds the two-sided Hausdorff max / mean / RMS (fractions of the source's
//! diagonal), `--image` the image-space error over 24 views (issue 8).

use crate::error::CliError;
use crate::load::{load_mesh, print_stdout};
use sidm_saliency::{compare, CompareOptions, Comparison, CurvatureKind, SaliencyError, SaliencyMode};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The source (original) mesh
    pub source: PathBuf,
    /// The other (simplified) mesh
    pub other: PathBuf,
    /// Number of bins (default: max(1, round(2 % of the source's used vertices)))
    #[arg(long)]
    pub bins: Option<usize>,
    /// Mean-curvature estimator
    #[arg(long, default_value = "taubin")]
    pub curvature: CurvatureKind,
    /// Cell-aggregated Gaussian sums (approximate; for large meshes)
    #[arg(long)]
    pub fast: bool,
    /// Add the two-sided Hausdorff max / mean / RMS over samples of both surfaces
    #[arg(long)]
    pub geometric: bool,
    /// Add the image-space error: SSIM of shaded renders from 24 views framed on the source
    #[arg(long)]
    pub image: bool,
    /// Print one JSON object instead of text
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args) -> Result<(), CliError> {
    if args.bins == Some(0) {
        return Err(CliError::Usage("--bins must be at least 1".into()));
    }
    let source = load_mesh(&args.source)?.mesh;
    let other = load_mesh(&args.other)?.mesh;
    let opts = CompareOptions {
        curvature: args.curvature,
        bins: args.bins,
        mode: if args.fast { SaliencyMode::Fast } else { SaliencyMode::Exact },
    };
    let c = compare((&source.positions, &source.faces), (&other.positions, &other.faces), &opts).map_err(
        |e| {
            let why = match e {
                SaliencyError::ZeroSourceEntropy => {
                    "the source salient entropy is 0: SIDM is undefined (try more bins: --bins N)".into()
                }
                e => e.to_string(),
            };
            CliError::Input(format!("compare {} {}: {why}", args.source.display(), args.other.display()))
        },
    )?;
    let mut v = sidm::report::compare_json(&c, args.curvature);
    if args.geometric {
        let g = sidm_spatial::two_sided_error(&source, &other, &sidm_spatial::ErrorOptions::default())
            .map_err(|e| CliError::Input(format!("compare --geometric {}: {e}", args.other.display())))?;
        sidm::report::add_geometric(&mut v, &g);
    }
    if args.image {
        let e = sidm_render::image_error(&source, &other, &sidm_render::ImageOptions::default())
            .map_err(|e| CliError::Input(format!("compare --image {}: {e}", args.other.display())))?;
        sidm::report::add_image(&mut v, &e);
    }
    if args.json {
        print_stdout(&(serde_json::to_string_pretty(&v)? + "\n"))
    } else {
        let mut text = to_text(&c, args.curvature);
        for (k, x) in v.as_object().unwrap() {
            if k.starts_with("hausdorff") || k.starts_with("image") {
                text += &format!("{k:<24} {x}\n");
            }
        }
        print_stdout(&text)
    }
}

fn to_text(c: &Comparison, curvature: CurvatureKind) -> String {
    format!(
        "h_source   {}\nh_other    {}\nsidm       {}\nbins       {}\ndiagonal   {}\ncurvature  {}\n",
        c.h_source,
        c.h_other,
        c.sidm,
        c.bins,
        c.diagonal,
        curvature.name()
    )
}

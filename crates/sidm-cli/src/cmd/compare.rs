//! `sidm compare SOURCE OTHER [--bins N] [--curvature taubin|cotan] [--fast] [--json]`
//! (SPEC §4, §6): the salient information entropies of both meshes and
//! SIDM = |1 - H_other / H_source|, with eps and the bin count N taken from the source.

use crate::error::CliError;
use crate::load::{load_mesh, print_stdout};
use serde_json::json;
use sidm_saliency::{compare, CompareOptions, Comparison, CurvatureKind, SaliencyMode};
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
        |e| CliError::Input(format!("compare {} {}: {e}", args.source.display(), args.other.display())),
    )?;
    if args.json {
        print_stdout(&(serde_json::to_string_pretty(&to_json(&c, args.curvature))? + "\n"))
    } else {
        print_stdout(&to_text(&c, args.curvature))
    }
}

pub fn to_json(c: &Comparison, curvature: CurvatureKind) -> serde_json::Value {
    json!({
        "h_source": c.h_source,
        "h_other": c.h_other,
        "sidm": c.sidm,
        "bins": c.bins,
        "diagonal": c.diagonal,
        "curvature": curvature.name(),
    })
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

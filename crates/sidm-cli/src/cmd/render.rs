//! `sidm render IN [OTHER...] --out sheet.png`: a contact sheet of a source and its LODs,
//! rendered from a few views on the source's framing, each row labelled with its face
//! count and, for the others, SIDM and the image error against the source.

use crate::error::CliError;
use crate::load::load_mesh;
use sidm_render::{
    contact_sheet, orbit_views, save_png, ImageOptions, PreparedSource, RenderOptions, SheetOptions,
};
use sidm_saliency::{compare, CompareOptions, CurvatureKind};
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The source mesh (framing and the reference of every label)
    pub input: PathBuf,
    /// Simplified versions (LODs) of the source, one row each
    pub others: Vec<PathBuf>,
    /// The PNG to write
    #[arg(long, value_name = "FILE.png")]
    pub out: PathBuf,
    /// Views per row (around the vertical axis, 20° above the equator)
    #[arg(long, default_value_t = 4, value_name = "N")]
    pub views: usize,
    /// Tile size in pixels
    #[arg(long, default_value_t = 256, value_name = "PX")]
    pub size: u32,
    /// Curvature estimator of the SIDM in the labels
    #[arg(long, value_name = "taubin|cotan", default_value = "taubin")]
    pub curvature: CurvatureKind,
    /// Label rows with face counts only (no SIDM, no image error)
    #[arg(long)]
    pub no_metrics: bool,
}

pub fn run(args: Args) -> Result<(), CliError> {
    if args.views == 0 || args.views > 12 {
        return Err(CliError::Usage(format!("--views must be in 1..=12, got {}", args.views)));
    }
    if !(16..=2048).contains(&args.size) {
        return Err(CliError::Usage(format!("--size must be in 16..=2048, got {}", args.size)));
    }
    let mut inputs = vec![args.input.as_path()];
    inputs.extend(args.others.iter().map(PathBuf::as_path));
    crate::paths::check_outputs(&inputs, &[("--out", &args.out)])?;
    let source = load_mesh(&args.input)?.mesh;
    let others = args.others.iter().map(|p| load_mesh(p).map(|l| l.mesh)).collect::<Result<Vec<_>, _>>()?;
    let prepared = if args.no_metrics {
        None
    } else {
        Some(PreparedSource::new(&source, &ImageOptions::default()).map_err(|e| input_err(&args.input, e))?)
    };
    let copts = CompareOptions { curvature: args.curvature, ..Default::default() };
    let mut rows = vec![(&source, format!("{}  {} faces", name(&args.input), source.faces.len()))];
    for (mesh, path) in others.iter().zip(&args.others) {
        let mut label = format!("{}  {} faces", name(path), mesh.faces.len());
        if let Some(p) = &prepared {
            match compare((&source.positions, &source.faces), (&mesh.positions, &mesh.faces), &copts) {
                Ok(c) => label += &format!("  SIDM {:.4}", c.sidm),
                Err(e) => label += &format!("  SIDM - ({e})"),
            }
            let e = p.compare(mesh).map_err(|e| input_err(path, e))?;
            label += &format!("  IMG {:.2}%", 100.0 * e.error());
        }
        rows.push((mesh, label));
    }
    let framing = sidm_render::Framing::of(&source).map_err(|e| input_err(&args.input, e))?;
    let opts = SheetOptions {
        render: RenderOptions { width: args.size, height: args.size, ..Default::default() },
        ..Default::default()
    };
    let sheet = contact_sheet(&rows, &framing, &orbit_views(args.views), &opts)
        .map_err(|e| CliError::Other(e.into()))?;
    save_png(&sheet, &args.out).map_err(|e| CliError::Input(format!("{}: {e}", args.out.display())))?;
    Ok(())
}

fn name(p: &Path) -> String {
    p.file_name().map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into_owned())
}

fn input_err(p: &Path, e: sidm_render::RenderError) -> CliError {
    CliError::Input(format!("{}: {e}", p.display()))
}

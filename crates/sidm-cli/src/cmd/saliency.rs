//! `sidm saliency IN --out FILE.txt [--diag D] [--curvature taubin|cotan] [--fast]`
//! (SPEC §3, §6): one saliency value per input vertex, in file order, `nan` for vertices
//! without a face of non-zero area; `--out FILE.ply` writes the mesh with a heat-map vertex
//! colour instead (blue = low, red = high, grey = unreferenced).

use crate::error::CliError;
use crate::load::load_mesh;
use sidm_saliency::{saliency, CurvatureKind, SaliencyMode, SaliencyOptions};
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Input mesh (.obj, .ply, .gltf, .glb)
    pub input: PathBuf,
    /// Output: .txt (one value per vertex) or .ply (heat-map vertex colours)
    #[arg(long)]
    pub out: PathBuf,
    /// Bounding-box diagonal that sets eps = 0.003 * D (default: this mesh's used vertices;
    /// pass the source's when measuring a simplified mesh)
    #[arg(long, allow_negative_numbers = true)]
    pub diag: Option<f64>,
    /// Mean-curvature estimator
    #[arg(long, default_value = "taubin")]
    pub curvature: CurvatureKind,
    /// Cell-aggregated Gaussian sums (approximate; for large meshes)
    #[arg(long)]
    pub fast: bool,
}

pub fn run(args: Args) -> Result<(), CliError> {
    if let Some(d) = args.diag {
        if !(d.is_finite() && d > 0.0) {
            return Err(CliError::Usage(format!("--diag must be a positive number, got {d}")));
        }
    }
    let kind = OutKind::of(&args.out)?;
    crate::paths::check_outputs(&[&args.input], &[("--out", &args.out)])?;
    let loaded = load_mesh(&args.input)?;
    let mesh = &loaded.mesh;
    let opts = SaliencyOptions {
        curvature: args.curvature,
        diagonal: args.diag,
        mode: if args.fast { SaliencyMode::Fast } else { SaliencyMode::Exact },
    };
    let s = saliency(&mesh.positions, &mesh.faces, &opts)
        .map_err(|e| CliError::Input(format!("{}: {e}", args.input.display())))?;
    match kind {
        OutKind::Text => sidm_io::write_atomic(&args.out, format_values(&s.values).as_bytes())?,
        OutKind::Ply => sidm_io::write_ply_colored(
            &args.out,
            mesh,
            &heat_map(&s.values),
            &sidm_io::PlyOptions::default(),
        )?,
    }
    Ok(())
}

enum OutKind {
    Text,
    Ply,
}

impl OutKind {
    fn of(path: &Path) -> Result<OutKind, CliError> {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("ply") => Ok(OutKind::Ply),
            Some("obj" | "gltf" | "glb" | "stl") => Err(CliError::Usage(format!(
                "--out {}: saliency is written as .txt (values) or .ply (heat-map colours)",
                path.display()
            ))),
            _ => Ok(OutKind::Text),
        }
    }
}

/// One value per line, shortest round-trip decimal, `nan` for unused vertices.
pub fn format_values(values: &[f64]) -> String {
    let mut out = String::with_capacity(values.len() * 20);
    let mut buf = ryu::Buffer::new();
    for &v in values {
        if v.is_finite() {
            out.push_str(buf.format_finite(v));
        } else {
            out.push_str("nan");
        }
        out.push('\n');
    }
    out
}

/// Min–max normalised saliency through a blue–cyan–green–yellow–red ramp; grey for `NaN`.
pub fn heat_map(values: &[f64]) -> Vec<[u8; 3]> {
    let (lo, hi) = values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    const RAMP: [[f64; 3]; 5] =
        [[0.0, 0.0, 1.0], [0.0, 1.0, 1.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0], [1.0, 0.0, 0.0]];
    values
        .iter()
        .map(|&v| {
            if !v.is_finite() {
                return [128, 128, 128];
            }
            let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.0 };
            let x = t * (RAMP.len() - 1) as f64;
            let i = (x.floor() as usize).min(RAMP.len() - 2);
            let f = x - i as f64;
            let c = |k: usize| ((RAMP[i][k] * (1.0 - f) + RAMP[i + 1][k] * f) * 255.0).round() as u8;
            [c(0), c(1), c(2)]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_round_trip_and_nan_is_lowercase() {
        let v = [0.1 + 0.2, f64::NAN, 1e-300, 2.0];
        let text = format_values(&v);
        let back: Vec<f64> = text.lines().map(|l| l.parse().unwrap()).collect();
        assert_eq!(back[0], v[0]);
        assert!(back[1].is_nan());
        assert_eq!(text.lines().nth(1), Some("nan"));
        assert_eq!(&back[2..], &v[2..]);
    }

    #[test]
    fn heat_map_ends_are_blue_and_red() {
        let c = heat_map(&[0.0, 1.0, f64::NAN, 0.5]);
        assert_eq!(c[0], [0, 0, 255]);
        assert_eq!(c[1], [255, 0, 0]);
        assert_eq!(c[2], [128, 128, 128]);
        assert_eq!(c[3], [0, 255, 0]);
    }
}

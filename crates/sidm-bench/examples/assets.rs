//! sidm against meshoptimizer with attributes on real assets, one line per run.
//!
//! ```text
//! cargo run --release -p sidm-bench --example assets -- FILE... [--ratios 0.5,0.3,0.1]
//! ```
//!
//! Per file and ratio: sidm (attributes), sidm on the geometry alone, meshopt-attributes at
//! the same target (no error limit) and within a 1 % error. Where sidm and
//! meshopt-attributes stop at different counts, the one that went further is run again
//! at the other's count (rows `@`), so that every comparison is at one face count. Columns:
//! faces, two-sided RMS and Hausdorff max (fraction of the diagonal), UV-flipped faces
//! (exact, `uv_flips.rs`), new non-manifold edges, image error, decimation time.
//! `QEM_CREASE`, `QEM_NORMAL_WEIGHT`, `QEM_ATTRIBUTE_WEIGHT`, `QEM_MAX_TURN` override
//! sidm's options; `TOOLS=sidm,meshopt-attr` keeps only those rows.

use anyhow::{Context, Result};
use sidm_bench::corpus::compact;
use sidm_bench::metrics::non_manifold_edges;
use sidm_bench::tool::Outcome;
use sidm_bench::{meshopt_attributes, sidm_tool};
use sidm_mesh::Mesh;
use sidm_qem::DecimateOptions;
use sidm_spatial::{two_sided_error, ErrorOptions};
use std::path::PathBuf;

fn options(target: usize) -> DecimateOptions {
    let env = |k: &str, d: f64| std::env::var(k).ok().and_then(|v| v.parse().ok()).unwrap_or(d);
    let b = DecimateOptions::default();
    DecimateOptions {
        target_faces: Some(target),
        crease_angle_deg: env("QEM_CREASE", b.crease_angle_deg),
        normal_weight: env("QEM_NORMAL_WEIGHT", b.normal_weight),
        attribute_weight: env("QEM_ATTRIBUTE_WEIGHT", b.attribute_weight),
        max_normal_turn_deg: env("QEM_MAX_TURN", b.max_normal_turn_deg),
        attribute_max_normal_turn_deg: env("QEM_MAX_TURN", b.attribute_max_normal_turn_deg),
        ..b
    }
}

struct Row {
    tool: String,
    out: Outcome,
}

/// The runs of one file at one ratio.
fn runs(mesh: &Mesh, geometry: &Mesh, target: usize) -> Result<Vec<Row>> {
    let row = |tool: &str, out| Row { tool: tool.to_string(), out };
    let sidm = |m: &Mesh, t| sidm_tool::run_options(m, &options(t), 1);
    let mo = |t| meshopt_attributes::run(mesh, t, None, 1);
    let s = sidm(mesh, target)?;
    let m = mo(target)?;
    let (fs, fm) = (s.mesh.faces.len(), m.mesh.faces.len());
    let mut rows = vec![row("sidm", s), row("meshopt-attr", m)];
    if fs > fm + 1 {
        rows.push(row("meshopt-attr@", mo(fs)?));
    } else if fm > fs + 1 {
        rows.push(row("sidm@", sidm(mesh, fm)?));
    }
    rows.push(row("sidm-geometry", sidm(geometry, target)?));
    rows.push(row("meshopt-attr-1%", meshopt_attributes::run(mesh, target, Some(0.01), 1)?));
    Ok(rows)
}

fn main() -> Result<()> {
    let mut files = Vec::new();
    let mut ratios = vec![0.5, 0.3, 0.1];
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--ratios" {
            let v = args.next().context("--ratios needs a value")?;
            ratios = v.split(',').map(|x| x.parse()).collect::<Result<_, _>>()?;
        } else {
            files.push(PathBuf::from(a));
        }
    }
    let only: Option<Vec<String>> =
        std::env::var("TOOLS").ok().map(|t| t.split(',').map(String::from).collect());
    let eo = ErrorOptions { min_samples: 200_000, ..Default::default() };
    println!(
        "{:<20} {:>5} {:<16} {:>7} {:>9} {:>9} {:>5} {:>3} {:>7} {:>8}",
        "file", "ratio", "tool", "faces", "rms", "hmax", "uvflp", "nm", "image", "ms"
    );
    for file in &files {
        let (mesh, _) = sidm_io::load_mesh(file).with_context(|| format!("loading {}", file.display()))?;
        let geometry = compact(&mesh);
        let name = file.file_name().unwrap().to_string_lossy().to_string();
        let nm0 = non_manifold_edges(&geometry) as i64;
        let image = sidm_render::PreparedSource::new(&mesh, &sidm_render::ImageOptions::default())?;
        for &r in &ratios {
            let target = ((r * mesh.faces.len() as f64).round() as usize).max(1);
            for row in runs(&mesh, &geometry, target)? {
                if only.as_ref().is_some_and(|o| !o.iter().any(|x| *x == row.tool.trim_end_matches('@'))) {
                    continue;
                }
                let out = &row.out.mesh;
                let e = two_sided_error(&geometry, &compact(out), &eo)?;
                println!(
                    "{:<20} {:>5} {:<16} {:>7} {:>9.2e} {:>9.2e} {:>5} {:>3} {:>7.4} {:>8.1}",
                    name,
                    r,
                    row.tool,
                    out.faces.len(),
                    e.hausdorff_rms,
                    e.hausdorff_max,
                    row.out.uv_flipped.map_or("-".to_string(), |n| n.to_string()),
                    non_manifold_edges(out) as i64 - nm0,
                    image.compare(out)?.error(),
                    row.out.times_ms[0]
                );
            }
        }
    }
    Ok(())
}

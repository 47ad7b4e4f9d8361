//! sidm against meshoptimizer with attributes on real assets, one line per run.
//!
//! ```text
//! cargo run --release -p sidm-bench --example assets -- FILE... [--ratios 0.5,0.3,0.1]
//! ```
//!
//! Per file and ratio: sidm (attributes), sidm on the geometry alone, meshopt-attributes at
//! the same target (no error limit) and meshopt-attributes within a 1 % error; faces,
//! two-sided RMS and Hausdorff max (fraction of the diagonal), UV-flipped faces,
//! non-manifold edges, decimation time.

use anyhow::{Context, Result};
use sidm_bench::corpus::compact;
use sidm_bench::metrics::{non_manifold_edges, uv_flipped_faces};
use sidm_bench::{meshopt_attributes, sidm_tool};
use sidm_mesh::Mesh;
use sidm_spatial::{two_sided_error, ErrorOptions, TriangleBvh};
use std::path::PathBuf;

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
    let eo = ErrorOptions { min_samples: 200_000, ..Default::default() };
    println!(
        "{:<22} {:>5} {:<16} {:>7} {:>9} {:>9} {:>5} {:>3} {:>8}",
        "file", "ratio", "tool", "faces", "rms", "hmax", "uvflp", "nm", "ms"
    );
    for file in &files {
        let (mesh, _) = sidm_io::load_mesh(file).with_context(|| format!("loading {}", file.display()))?;
        let geometry = compact(&mesh);
        let bvh = TriangleBvh::from_mesh(&geometry)?;
        let name = file.file_name().unwrap().to_string_lossy().to_string();
        let nm0 = non_manifold_edges(&geometry);
        for &r in &ratios {
            let target = ((r * mesh.faces.len() as f64).round() as usize).max(1);
            let runs: Vec<(&str, Mesh, f64)> = vec![
                ("sidm", sidm_tool::run(&mesh, target, true, 1)?),
                ("sidm-geometry", sidm_tool::run(&geometry, target, true, 1)?),
                ("meshopt-attr", meshopt_attributes::run(&mesh, target, None, 1)?),
                ("meshopt-attr-1%", meshopt_attributes::run(&mesh, target, Some(0.01), 1)?),
            ]
            .into_iter()
            .map(|(n, o)| (n, o.mesh, o.times_ms[0]))
            .collect();
            for (tool, out, ms) in runs {
                let e = two_sided_error(&geometry, &compact(&out), &eo)?;
                println!(
                    "{:<22} {:>5} {:<16} {:>7} {:>9.2e} {:>9.2e} {:>5} {:>3} {:>8.1}",
                    name,
                    r,
                    tool,
                    out.faces.len(),
                    e.hausdorff_rms,
                    e.hausdorff_max,
                    uv_flipped_faces(&mesh, &bvh, &out),
                    non_manifold_edges(&out) as i64 - nm0 as i64,
                    ms
                );
            }
        }
    }
    Ok(())
}

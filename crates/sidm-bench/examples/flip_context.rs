//! What the source looks like around the faces the harness counts as flipped.
//!
//! ```text
//! cargo run --release -p sidm-bench --example flip_context -- dragon 0.1
//! ```
//!
//! Decimates `../shared/meshes/NAME.obj` (cleaned as in the harness) to RATIO with sidm
//! (with and without the source-flip guard), and with MeshLab's two settings when pymeshlab is importable; for every flagged face
//! (`sidm_spatial::flipped_face_ids`) it measures `sidm_spatial::source_agreement` within
//! half the face's longest edge, and prints how many flagged faces fall in each band:
//! below 0.4 the source around the face mostly faces the other way (the face is reversed),
//! 0.4–0.6 the source is two-layered there (a fold or a curled sheet: the nearest-face test
//! is a coin toss), above 0.6 the source mostly agrees with the face.

use anyhow::{bail, Context, Result};
use sidm_bench::harness::default_meshes_dir;
use sidm_bench::meshlab::{self, Job};
use sidm_bench::Tool;
use sidm_mesh::Mesh;
use sidm_spatial::{flipped_face_ids, source_agreement};

/// The search radius, in longest edges of the flagged face.
const RADIUS: f64 = 0.5;

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [name, ratio] = args.as_slice() else { bail!("usage: flip_context NAME RATIO") };
    let ratio: f64 = ratio.parse().context("RATIO")?;
    let source = sidm_bench::corpus::load_source(&default_meshes_dir(), name)?;
    let mesh = &source.mesh;
    let target = (ratio * mesh.faces.len() as f64).round() as usize;
    let opts = sidm_qem::DecimateOptions { target_faces: Some(target), ..Default::default() };
    let unguarded = sidm_qem::DecimateOptions { source_flip_guard: false, ..opts.clone() };
    let mut outputs: Vec<(&str, Mesh)> = vec![
        ("sidm", sidm_qem::decimate(mesh, &opts)?.mesh),
        ("sidm-no-flip-guard", sidm_qem::decimate(mesh, &unguarded)?.mesh),
    ];
    if meshlab::available("python3") {
        let jobs =
            [Tool::MeshlabDefault, Tool::MeshlabBest].map(|tool| Job { tool, target_faces: target, reps: 1 });
        let (outs, _) = meshlab::decimate("python3", mesh, &jobs)?;
        for (job, out) in jobs.iter().zip(outs) {
            outputs.push((job.tool.name(), out.mesh));
        }
    } else {
        println!("pymeshlab not importable by python3: sidm only");
    }
    println!("{name} at {ratio} ({target} faces), source within {RADIUS} x the flagged face's longest edge:");
    println!("| tool | flagged | reversed (< 0.4) | two-layered (0.4-0.6) | agreeing (> 0.6) |");
    println!("|---|---:|---:|---:|---:|");
    for (tool, out) in &outputs {
        let flagged = flipped_face_ids(mesh, &source.bvh, out);
        let mut bands = [0usize; 3];
        for &f in &flagged {
            let share = source_agreement(mesh, &source.bvh, out, f, RADIUS).unwrap_or(0.5);
            bands[usize::from(share >= 0.4) + usize::from(share > 0.6)] += 1;
        }
        println!("| {tool} | {} | {} | {} | {} |", flagged.len(), bands[0], bands[1], bands[2]);
    }
    Ok(())
}

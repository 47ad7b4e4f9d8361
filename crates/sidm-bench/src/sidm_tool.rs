//! sidm's decimator: `sidm_qem::decimate` with default options and an absolute face
//! target (with or without the source-flip guard), timed around the call alone (after
//! `tool::WARMUP` untimed calls).

use crate::tool::Outcome;
use anyhow::{Context, Result};
use sidm_mesh::Mesh;
use sidm_qem::{decimate, DecimateOptions};
use std::time::Instant;

/// Decimates `mesh` to `target_faces` faces, `reps` times.
pub fn run(mesh: &Mesh, target_faces: usize, source_flip_guard: bool, reps: usize) -> Result<Outcome> {
    let opts = DecimateOptions { target_faces: Some(target_faces), source_flip_guard, ..Default::default() };
    run_options(mesh, &opts, reps)
}

/// Decimates `mesh` with `opts`, `reps` times; UV flips counted against `face_birth`.
pub fn run_options(mesh: &Mesh, opts: &DecimateOptions, reps: usize) -> Result<Outcome> {
    let opts = opts.clone();
    let mut times_ms = Vec::with_capacity(reps);
    let mut out = None;
    for _ in 0..crate::tool::WARMUP {
        std::hint::black_box(decimate(mesh, &opts).context("sidm_qem::decimate")?);
    }
    for _ in 0..reps.max(1) {
        let t = Instant::now();
        let d = decimate(mesh, &opts).context("sidm_qem::decimate")?;
        times_ms.push(t.elapsed().as_secs_f64() * 1e3);
        out = Some(d);
    }
    let d = out.expect("at least one repetition");
    let uv_flipped =
        mesh.uv.as_ref().map(|_| crate::uv_flips::flipped_against_birth(mesh, &d.mesh, &d.face_birth));
    Ok(Outcome { mesh: d.mesh, times_ms, uv_flipped })
}

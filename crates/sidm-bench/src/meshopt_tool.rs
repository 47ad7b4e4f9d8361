//! meshoptimizer (`meshopt` crate 0.7): `meshopt::simplify` with no error limit
//! (`target_error = f32::MAX`, relative errors), so only the index target stops it.
//! Positions go in as f32 re-centred on the bounding-box centre; meshopt never moves
//! vertices, so the output indexes the original f64 positions.

use crate::tool::Outcome;
use anyhow::{Context, Result};
use meshopt::{SimplifyOptions, VertexDataAdapter};
use sidm_mesh::Mesh;
use std::time::Instant;

/// meshoptimizer's version as bundled by the `meshopt` crate.
pub const MESHOPT_CRATE_VERSION: &str = "0.7.0";

/// Simplifies `mesh` to about `target_faces` faces, `reps` times.
pub fn run(mesh: &Mesh, target_faces: usize, reps: usize) -> Result<Outcome> {
    let c = mesh.bbox().context("meshopt input has no faces")?.center();
    let verts: Vec<[f32; 3]> = mesh
        .positions
        .iter()
        .map(|p| [(p[0] - c[0]) as f32, (p[1] - c[1]) as f32, (p[2] - c[2]) as f32])
        .collect();
    let indices: Vec<u32> = mesh.faces.iter().flatten().copied().collect();
    let adapter = VertexDataAdapter::new(meshopt::typed_to_bytes(&verts), 12, 0)
        .map_err(|e| anyhow::anyhow!("meshopt vertex adapter: {e:?}"))?;
    let mut times_ms = Vec::with_capacity(reps);
    let mut out = Vec::new();
    for _ in 0..crate::tool::WARMUP {
        std::hint::black_box(meshopt::simplify(
            &indices,
            &adapter,
            3 * target_faces,
            f32::MAX,
            SimplifyOptions::None,
            None,
        ));
    }
    for _ in 0..reps.max(1) {
        let t = Instant::now();
        out = meshopt::simplify(&indices, &adapter, 3 * target_faces, f32::MAX, SimplifyOptions::None, None);
        times_ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let faces = out.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
    Ok(Outcome { mesh: Mesh::new(mesh.positions.clone(), faces), times_ms, uv_flipped: None })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reaches_the_target_on_a_torus() {
        let m = sidm_mesh::shapes::torus(1.0, 0.3, 64, 24); // 3072 faces
        let o = run(&m, 300, 2).unwrap();
        assert_eq!(o.times_ms.len(), 2);
        let n = o.mesh.faces.len();
        assert!((250..=300).contains(&n), "{n} faces");
    }
}

//! What the harness measures on every output, the same way for every tool: the
//! two-sided geometric error (sidm-spatial, SPEC §7), flipped faces (sidm-spatial's
//! definition) and non-manifold edges (edges with more than two incident faces).

use crate::corpus::{compact, Source};
use anyhow::{Context, Result};
use sidm_mesh::Mesh;
use sidm_spatial::{flipped_faces, two_sided_error, ErrorOptions, GeometricError};
use std::time::Instant;

/// Measurements of one output mesh.
#[derive(Debug, Clone)]
pub struct Metrics {
    pub error: GeometricError,
    pub flipped_faces: usize,
    pub non_manifold_edges: usize,
    pub output_vertices: usize,
    pub output_faces: usize,
    /// Wall time of the error computation per closest-point query (µs, all threads).
    pub us_per_query: f64,
}

/// Measures `output` against `source` (unreferenced output vertices dropped first).
pub fn measure(source: &Source, output: &Mesh, opts: &ErrorOptions) -> Result<Metrics> {
    let out = compact(output);
    let t = Instant::now();
    let error = two_sided_error(&source.mesh, &out, opts)
        .with_context(|| format!("geometric error on {}", source.name))?;
    let us_per_query = t.elapsed().as_secs_f64() * 1e6 / error.samples.max(1) as f64;
    Ok(Metrics {
        error,
        flipped_faces: flipped_faces(&source.mesh, &source.bvh, &out),
        non_manifold_edges: non_manifold_edges(&out),
        output_vertices: out.positions.len(),
        output_faces: out.faces.len(),
        us_per_query,
    })
}

/// Number of undirected edges with more than two incident faces.
pub fn non_manifold_edges(mesh: &Mesh) -> usize {
    let mut keys: Vec<u64> = mesh
        .faces
        .iter()
        .flat_map(|f| {
            [(f[0], f[1]), (f[1], f[2]), (f[2], f[0])]
                .map(|(a, b)| ((a.min(b) as u64) << 32) | a.max(b) as u64)
        })
        .collect();
    keys.sort_unstable();
    let mut count = 0;
    let mut i = 0;
    while i < keys.len() {
        let j = i + keys[i..].iter().take_while(|&&k| k == keys[i]).count();
        if j - i > 2 {
            count += 1;
        }
        i = j;
    }
    count
}

#[cfg(test)]
mod tests {
    use super::*;
    use sidm_mesh::shapes::{grid, torus};

    #[test]
    fn manifold_meshes_have_no_non_manifold_edges() {
        assert_eq!(non_manifold_edges(&torus(1.0, 0.3, 12, 6)), 0);
        assert_eq!(non_manifold_edges(&grid(3, 3, 1.0)), 0);
    }

    #[test]
    fn a_fin_makes_one_non_manifold_edge() {
        let mut m = grid(1, 1, 1.0); // faces [0,1,3] and [0,3,2]
        m.positions.push([0.5, 0.5, 1.0]);
        m.faces.push([0, 3, 4]);
        assert_eq!(non_manifold_edges(&m), 1);
    }
}

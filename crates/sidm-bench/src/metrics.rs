//! What the harness measures on every output, the same way for every tool: the
//! two-sided geometric error (sidm-spatial, SPEC §7), flipped faces (sidm-spatial's
//! definition) and non-manifold edges (edges with more than two incident faces).

use crate::corpus::{compact, Source};
use anyhow::{Context, Result};
use rayon::prelude::*;
use sidm_mesh::Mesh;
use sidm_spatial::{flipped_faces, two_sided_error, ErrorOptions, GeometricError, TriangleBvh};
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

/// Signed UV area of face `f` (None without UVs).
fn uv_area(mesh: &Mesh, f: usize) -> Option<f64> {
    let w = mesh.uv.as_ref()?;
    let [a, b, c] = [0, 1, 2].map(|k| w.corner(f, k));
    Some((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]))
}

/// UV-flipped faces of `output` against `source` (both with UVs; `source_bvh` over the
/// source's faces in its order): faces whose UV winding differs from the winding of the
/// source face nearest to their centroid, or whose UV triangle is flat where that source
/// face's is not. A source measured against itself counts 0. 0 without UVs.
pub fn uv_flipped_faces(source: &Mesh, source_bvh: &TriangleBvh, output: &Mesh) -> usize {
    if source.uv.is_none() || output.uv.is_none() {
        return 0;
    }
    (0..output.faces.len())
        .into_par_iter()
        .filter(|&f| {
            let t = output.faces[f].map(|v| output.positions[v as usize]);
            let c = [0, 1, 2].map(|k| (t[0][k] + t[1][k] + t[2][k]) / 3.0);
            let hit = source_bvh.closest_point(c);
            let s = uv_area(source, hit.face as usize).unwrap_or(0.0);
            let o = uv_area(output, f).unwrap_or(0.0);
            s != 0.0 && (o == 0.0 || (o > 0.0) != (s > 0.0))
        })
        .count()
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

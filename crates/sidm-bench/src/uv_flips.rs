//! UV-flipped faces: output faces whose UV winding differs from that of the source face
//! they come from, or whose UV triangle became flat where that face's is not. Counted
//! exactly where a tool's output says where each face comes from (sidm's `face_birth`;
//! meshoptimizer's faces index the source's vertices), and by a search otherwise
//! ([`uv_flipped_faces`], for MeshLab's output).

use rayon::prelude::*;
use sidm_mesh::Mesh;
use sidm_spatial::TriangleBvh;

/// Is output UV area `o` flipped against source UV area `s`?
#[inline]
pub fn flipped(s: f64, o: f64) -> bool {
    s != 0.0 && (o == 0.0 || (o > 0.0) != (s > 0.0))
}

/// UV-flipped faces of a decimation whose output face `j` is input face `face_birth[j]`.
pub fn flipped_against_birth(source: &Mesh, output: &Mesh, face_birth: &[u32]) -> usize {
    (0..output.faces.len())
        .filter(|&f| {
            flipped(uv_area(source, face_birth[f] as usize).unwrap_or(0.0), uv_area(output, f).unwrap_or(0.0))
        })
        .count()
}

/// Signed UV area of face `f` (None without UVs).
pub fn uv_area(mesh: &Mesh, f: usize) -> Option<f64> {
    let w = mesh.uv.as_ref()?;
    let [a, b, c] = [0, 1, 2].map(|k| w.corner(f, k));
    Some((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]))
}

/// UV-flipped faces of `output` against `source` (both with UVs; `source_bvh` over the
/// source's faces in its order; 0 without UVs): faces whose UV winding differs from that
/// of the source face they come from, or whose UV triangle is flat where that face's is
/// not. The source face is found without a correspondence (so every tool is measured the
/// same way): among the source faces within `max(longest edge, 2 d)` of the output face's
/// centroid (`d` its distance to the source), the one nearest to it in 3-D and UV space
/// together: UV distance to the UV centroid over the source's UV box diagonal plus 3-D
/// distance over the source's diagonal (ties: the lower index). The 3-D term keeps charts
/// that overlap in UV space (mirrored halves) apart, the UV term picks the chart the face
/// belongs to. A source measured against itself counts 0.
pub fn uv_flipped_faces(source: &Mesh, source_bvh: &TriangleBvh, output: &Mesh) -> usize {
    let (Some(suv), Some(ouv)) = (&source.uv, &output.uv) else { return 0 };
    let diag = source.diagonal().max(f64::MIN_POSITIVE);
    let (lo, hi) = suv.values.iter().fold(([f64::MAX; 2], [f64::MIN; 2]), |(lo, hi), x| {
        ([lo[0].min(x[0]), lo[1].min(x[1])], [hi[0].max(x[0]), hi[1].max(x[1])])
    });
    let uv_diag = ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2)).sqrt().max(f64::MIN_POSITIVE);
    (0..output.faces.len())
        .into_par_iter()
        .filter(|&f| {
            let t = output.faces[f].map(|v| output.positions[v as usize]);
            let c3 = [0, 1, 2].map(|k| (t[0][k] + t[1][k] + t[2][k]) / 3.0);
            let u = [0, 1, 2].map(|k| ouv.corner(f, k));
            let cu = [(u[0][0] + u[1][0] + u[2][0]) / 3.0, (u[0][1] + u[1][1] + u[2][1]) / 3.0, 0.0];
            let len2 = |a: [f64; 3], b: [f64; 3]| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>();
            let longest = len2(t[0], t[1]).max(len2(t[1], t[2])).max(len2(t[2], t[0])).sqrt();
            let near = source_bvh.closest_point(c3).distance_sq.sqrt();
            let mut best = (f64::INFINITY, u32::MAX);
            source_bvh.for_each_within(c3, longest.max(2.0 * near), |s, d3| {
                let w = [0, 1, 2].map(|k| {
                    let x = suv.corner(s as usize, k);
                    [x[0], x[1], 0.0]
                });
                let (_, du) = sidm_spatial::closest_point_on_triangle(cu, w[0], w[1], w[2]);
                let score = du.sqrt() / uv_diag + d3.sqrt() / diag;
                if (score, s) < best {
                    best = (score, s);
                }
            });
            if best.1 == u32::MAX {
                return false;
            }
            let s = uv_area(source, best.1 as usize).unwrap_or(0.0);
            let o = uv_area(output, f).unwrap_or(0.0);
            flipped(s, o)
        })
        .count()
}

//! Face and corner normals, and the shading normal both renderers compute from them.
//!
//! ```text
//! face normal   = unit((b - a) x (c - a)) in f64 from the original positions, as f32
//!                 (winding order; zero for a zero-area face)
//! corner table  = the mesh's normal wedges (unit), else per vertex the unit sum of its
//!                 faces' cross products (area-weighted, SPEC §2), summed in face order
//! shading(b)    = normalize(n0 b0 + n1 b1 + n2 b2)     // a zero corner uses the face normal
//!                 or the face normal where that sum is zero
//! normalize(m)   = m * (1 / sqrt((x x + y y) + z z)), zero unless that factor is finite, > 0
//! ```
//!
//! Every operation is spelt out in f32 in a fixed order (the order glam's SSE2 `Vec3A`
//! uses), so the rasteriser's vectorised shading pass reproduces it bit for bit.
//!
//! The ray caster ([`crate::Scene`]) and the rasteriser ([`crate::RasterScene`]) call the
//! same functions, so a pixel that both assign to the same face at the same barycentrics
//! gets the same normal bits.

use glam::{vec3a, Vec3A};
use rayon::prelude::*;
use sidm_mesh::vec3::sub;
use sidm_mesh::Mesh;

/// Which normal the normal image and the shading use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NormalMode {
    /// The geometric face normal (flat shading). The default: it shows facets, which is
    /// what simplification changes.
    #[default]
    Face,
    /// Barycentric interpolation of per-corner normals (smooth shading).
    Interpolated,
}

/// `a / |a|` as f32, or zero when `a` is zero or not finite.
pub(crate) fn unit_or_zero(a: [f64; 3]) -> Vec3A {
    let l = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    if l > 0.0 && l.is_finite() {
        vec3a((a[0] / l) as f32, (a[1] / l) as f32, (a[2] / l) as f32)
    } else {
        Vec3A::ZERO
    }
}

/// `(b - a) x (c - a)` of face `f` in f64 from the original positions (twice the area
/// vector; its direction is the winding normal).
pub(crate) fn cross_of(mesh: &Mesh, f: u32) -> [f64; 3] {
    let [a, b, c] = mesh.faces[f as usize].map(|v| mesh.positions[v as usize]);
    let (u, w) = (sub(b, a), sub(c, a));
    [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]]
}

/// The unit face normal of face `f` (zero for a zero-area face).
pub(crate) fn face_normal(mesh: &Mesh, f: u32) -> Vec3A {
    unit_or_zero(cross_of(mesh, f))
}

/// Vertex bands of [`vertex_normal_sums`], each filled by one task.
const VERTEX_BANDS: usize = 4;

/// Per vertex, the sum of the cross products of its faces (area-weighted normal,
/// unnormalised). Each band of vertices is summed by one task that walks all faces in
/// order, so every sum adds its terms in face order: the same bits as one sequential pass,
/// for any thread count.
pub(crate) fn vertex_normal_sums(mesh: &Mesh) -> Vec<[f64; 3]> {
    let n = mesh.positions.len();
    let mut acc = vec![[0.0f64; 3]; n];
    let band = n.div_ceil(VERTEX_BANDS).max(1);
    acc.par_chunks_mut(band).enumerate().for_each(|(b, out)| {
        let lo = b * band;
        let hi = lo + out.len();
        for (f, face) in mesh.faces.iter().enumerate() {
            if face.iter().all(|&v| (v as usize) < lo || (v as usize) >= hi) {
                continue;
            }
            let c = cross_of(mesh, f as u32);
            for &v in face {
                if let Some(a) = (v as usize).checked_sub(lo).and_then(|i| out.get_mut(i)) {
                    for k in 0..3 {
                        a[k] += c[k];
                    }
                }
            }
        }
    });
    acc
}

/// The normal wedges of `mesh` when they cover every face.
fn wedges(mesh: &Mesh) -> Option<&sidm_mesh::Wedges<3>> {
    mesh.normals.as_ref().filter(|w| w.corners.len() == mesh.faces.len())
}

/// For [`NormalMode::Interpolated`]: the table of unit corner normals (zero where
/// undefined) that [`corner_indices`] index, one per normal wedge or per vertex.
pub(crate) fn corner_table(mesh: &Mesh, mode: NormalMode) -> Option<Vec<Vec3A>> {
    match (mode, wedges(mesh)) {
        (NormalMode::Face, _) => None,
        (NormalMode::Interpolated, Some(w)) => Some(w.values.par_iter().map(|&n| unit_or_zero(n)).collect()),
        (NormalMode::Interpolated, None) => {
            Some(vertex_normal_sums(mesh).into_par_iter().map(unit_or_zero).collect())
        }
    }
}

/// Per corner of face `f`, the index of its normal in [`corner_table`] (zeros with face
/// normals).
pub(crate) fn corner_indices(mesh: &Mesh, mode: NormalMode, f: u32) -> [u32; 3] {
    match (mode, wedges(mesh)) {
        (NormalMode::Face, _) => [0; 3],
        (NormalMode::Interpolated, Some(w)) => w.corners[f as usize],
        (NormalMode::Interpolated, None) => mesh.faces[f as usize],
    }
}

/// The corner normals of a face blended at barycentrics `b` (unnormalised), each
/// component `(n0 b0 + n1 b1) + n2 b2`; a zero or missing corner uses the face normal.
#[inline]
pub(crate) fn blend(table: &[Vec3A], corners: [u32; 3], face_normal: Vec3A, b: [f32; 3]) -> [f32; 3] {
    let n = corners.map(|k| match table.get(k as usize) {
        Some(&n) if n != Vec3A::ZERO => n,
        _ => face_normal,
    });
    [0, 1, 2].map(|c| n[0][c] * b[0] + n[1][c] * b[1] + n[2][c] * b[2])
}

/// `m / |m|`, or `fallback` when `1 / |m|` is not finite or not positive (module doc).
#[inline(always)]
pub(crate) fn normalize_or(m: [f32; 3], fallback: [f32; 3]) -> [f32; 3] {
    let rcp = 1.0 / ((m[0] * m[0] + m[1] * m[1]) + m[2] * m[2]).sqrt();
    if rcp.is_finite() && rcp > 0.0 {
        m.map(|c| c * rcp)
    } else {
        fallback
    }
}

/// The shading normal at barycentrics `b` (weights of corners 0, 1, 2): the face normal
/// without a table, else the normalised blend of the corner normals (see the module doc).
#[inline]
pub(crate) fn shading_normal(
    table: Option<&[Vec3A]>,
    corners: [u32; 3],
    face_normal: Vec3A,
    b: [f32; 3],
) -> Vec3A {
    let Some(table) = table else { return face_normal };
    Vec3A::from(normalize_or(blend(table, corners, face_normal, b), face_normal.to_array()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertex_normal_sums_add_in_face_order() {
        // 37 * 23 = 851 vertices: bands of unequal size.
        let m = sidm_mesh::shapes::torus(1.0, 0.35, 37, 23);
        let mut want = vec![[0.0f64; 3]; m.positions.len()];
        for (f, face) in m.faces.iter().enumerate() {
            let c = cross_of(&m, f as u32);
            for &v in face {
                for k in 0..3 {
                    want[v as usize][k] += c[k];
                }
            }
        }
        assert_eq!(vertex_normal_sums(&m), want);
    }
}

//! The optional source-flip guard (`DecimateOptions::source_flip_guard`): a collapse may
//! not leave a face with a border corner whose normal opposes every source face nearest to
//! its centroid — the comparison harness's flip test (`sidm_spatial::flipped_faces`),
//! asked of each candidate face instead of the output.
//!
//! ```text
//! build (once, when the mesh has borders):
//!     near = source faces within RINGS vertex rings of a border vertex
//!     a triangle BVH over them (sidm-spatial, on obvhs), and their normals
//! check (face_check.rs, for a new face with ≥ 1 border corner):
//!     c = centroid; d = distance to the nearest face of near
//!     flipped if every non-degenerate face of near within d (1 + 1e-9) of c faces away
//! ```
//!
//! Only border faces are checked and only the source near the borders is searched: on
//! dragon the flagged faces sit on the rims of its holes (the harness counts 83 / 123 / 119
//! at 50 / 10 / 2 % without the guard). A source face farther than RINGS rings from every
//! border is not searched, so the test can miss a nearest face there; the harness stays
//! the judge.

use crate::corner_lists::CornerLists;
use crate::face_check::{cross, sub};
use sidm_spatial::{faces_away_from_nearest, TriangleBvh};

/// Vertex rings around the border whose faces the guard searches (dragon: 8.4 % of its
/// faces; 12 rings found the same faces).
pub(crate) const RINGS: usize = 8;

/// The source near its borders, for the guard.
pub(crate) struct SourceFlips {
    bvh: TriangleBvh,
    /// Unnormalised normals `(b-a)×(c-a)` of the BVH's faces (None: zero area).
    normals: Vec<Option<[f64; 3]>>,
    slack: f64,
}

impl std::fmt::Debug for SourceFlips {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SourceFlips").field("faces", &self.normals.len()).finish()
    }
}

impl SourceFlips {
    /// The locator over the faces of `faces` within [`RINGS`] rings of a vertex on a
    /// border edge; None when the mesh has no border.
    pub(crate) fn build(
        pos: &[[f64; 3]],
        faces: &[[u32; 3]],
        lists: &CornerLists,
        diag: f64,
    ) -> Option<Self> {
        let nv = pos.len();
        let mut near = vec![false; nv];
        let mut any = false;
        // A half-edge a -> b is on a border when no face of b holds b -> a.
        for f in faces {
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                let twin = lists.get(b).iter().any(|&c| {
                    let t = faces[(c / 3) as usize];
                    t[((c % 3 + 1) % 3) as usize] == a
                });
                if !twin {
                    near[a as usize] = true;
                    near[b as usize] = true;
                    any = true;
                }
            }
        }
        if !any {
            return None;
        }
        let mut front: Vec<u32> = (0..nv as u32).filter(|&v| near[v as usize]).collect();
        for _ in 0..RINGS {
            let mut next = Vec::new();
            for &v in &front {
                for &c in lists.get(v) {
                    for w in faces[(c / 3) as usize] {
                        if !near[w as usize] {
                            near[w as usize] = true;
                            next.push(w);
                        }
                    }
                }
            }
            front = next;
        }
        let kept: Vec<[u32; 3]> =
            faces.iter().copied().filter(|f| f.iter().any(|&v| near[v as usize])).collect();
        let bvh = TriangleBvh::new(pos, &kept).ok()?;
        let normals = kept
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|v| pos[v as usize]);
                (!sidm_mesh::is_zero_area(a, b, c)).then(|| cross(sub(b, a), sub(c, a)))
            })
            .collect();
        Some(SourceFlips { bvh, normals, slack: 1e-12 * diag })
    }

    /// Does the face `a, b, c` (source units, counter-clockwise) face away from every
    /// source face nearest to its centroid? False for a zero-area face.
    pub(crate) fn flipped(&self, a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> bool {
        if sidm_mesh::is_zero_area(a, b, c) {
            return false;
        }
        let n = cross(sub(b, a), sub(c, a));
        let centroid = [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0, (a[2] + b[2] + c[2]) / 3.0];
        faces_away_from_nearest(&self.bvh, centroid, n, self.slack, |t| self.normals[t as usize])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sidm_mesh::shapes::{grid, icosphere};

    fn locator(m: &sidm_mesh::Mesh) -> Option<SourceFlips> {
        SourceFlips::build(
            &m.positions,
            &m.faces,
            &CornerLists::build(&m.faces, m.positions.len()),
            m.diagonal(),
        )
    }

    #[test]
    fn a_face_against_the_source_is_flipped() {
        let src = grid(6, 6, 1.0); // the plane z = 0, normals +z
        let sf = locator(&src).expect("a grid has a border");
        let (a, b, c) = ([0.1, 0.1, 0.0], [0.4, 0.1, 0.0], [0.1, 0.4, 0.0]);
        assert!(!sf.flipped(a, b, c));
        assert!(sf.flipped(a, c, b));
        // Lifted off the plane, still judged by the nearest source faces.
        assert!(sf.flipped([0.1, 0.1, 0.2], [0.1, 0.4, 0.2], [0.4, 0.1, 0.2]));
        // Zero area: never flipped.
        assert!(!sf.flipped(a, a, b));
    }

    #[test]
    fn a_closed_mesh_has_no_locator() {
        assert!(locator(&icosphere(2, 1.0)).is_none());
    }

    #[test]
    fn the_locator_keeps_the_faces_near_the_border() {
        // 40 × 40 cells: the faces within RINGS rings of the square's border, not the middle.
        let src = grid(40, 40, 1.0);
        let sf = locator(&src).unwrap();
        let n = sf.normals.len();
        assert!(n > 0 && n < src.faces.len(), "{n} of {}", src.faces.len());
        let ring = (RINGS + 1) as f64 / 40.0;
        // A face in the middle is far from every kept face: the nearest kept one is near a border.
        let hit = sf.bvh.closest_point([0.5, 0.5, 0.0]);
        assert!(hit.distance_sq.sqrt() >= 0.5 - ring - 1e-9, "{}", hit.distance_sq.sqrt());
    }
}

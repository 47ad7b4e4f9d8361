//! The source-flip guard (`DecimateOptions::source_flip_guard`, on by default): a collapse may
//! not leave a face near a border of the source whose normal opposes every source face
//! nearest to its centroid — the comparison harness's flip test
//! (`sidm_spatial::flipped_faces`), asked of each face a collapse is about to leave.
//!
//! ```text
//! build (once, when the mesh has borders):
//!     ring(v) = vertex rings from the nearest border vertex (0 on a border)
//!     near = source faces with a corner of ring <= RINGS
//!     a triangle BVH over them (sidm-spatial, on obvhs), and their normals
//!     a vertex of ring <= GUARDED_RINGS is flagged NEAR (decimator.rs; a collapse keeps
//!     the flag of either end)
//! check (face_check.rs `source_flipped`, on a popped collapse about to be made, after
//! every other test and the priority check):
//!     for each face it leaves with a NEAR corner:
//!         c = centroid; d = distance to the nearest face of near
//!         flipped if every non-degenerate face of near within d (1 + 1e-9) of c faces away
//! ```
//!
//! Only faces near the borders are checked and only the source near them is searched: on
//! dragon the flagged faces sit on the rims of its holes, where the scan is often
//! two-layered (the harness counts 83 / 123 / 119 at 50 / 10 / 2 % without the guard). A
//! source face farther than RINGS rings from every border is not searched, so the test can
//! miss a nearest face there; the harness stays the judge.

use crate::corner_lists::CornerLists;
use rayon::prelude::*;
use sidm_mesh::vec3::{cross, sub};
use sidm_spatial::{faces_away_from_nearest, TriangleBvh};

/// Vertex rings around the border whose faces the guard searches (dragon: 35,110 of its
/// 871,414 faces; 3, 5 and 8 rings gave the same flagged faces).
pub(crate) const RINGS: u8 = 4;
/// Vertex rings around the border whose vertices make a face subject to the guard (0:
/// dragon keeps 1 / 1 / 3 flagged faces at 50 / 10 / 2 %; 1: 1 / 0 / 2; 2 and 4: 1 / 0 / 1
/// at 1.4 and 2.4 times the queries).
pub(crate) const GUARDED_RINGS: u8 = 1;

/// The source near its borders, for the guard.
pub(crate) struct SourceFlips {
    bvh: TriangleBvh,
    /// Unnormalised normals `(b-a)×(c-a)` of the BVH's faces (None: zero area).
    normals: Vec<Option<[f64; 3]>>,
    slack: f64,
    /// A cone holding every normal of the BVH's faces, when one narrower than a half-space
    /// does: unit axis and the sine of its half-angle.
    cone: Option<([f64; 3], f64)>,
    /// Source vertices within GUARDED_RINGS rings of a border.
    guarded: Vec<bool>,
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
        // v is on a border when a half-edge v -> a or a -> v of one of its faces has no
        // twin; both twins would be in faces of v, so the test reads v's own list.
        let mut ring: Vec<u8> = (0..nv as u32)
            .into_par_iter()
            .with_min_len(4096)
            .map_init(Vec::new, |fan: &mut Vec<(u32, u32)>, v| {
                fan.clear();
                fan.extend(lists.get(v).iter().map(|&c| {
                    let t = faces[(c / 3) as usize];
                    let k = (c % 3) as usize;
                    (t[(k + 1) % 3], t[(k + 2) % 3])
                }));
                let border = fan.iter().any(|&(next, prev)| {
                    !fan.iter().any(|h| h.1 == next) || !fan.iter().any(|h| h.0 == prev)
                });
                if border {
                    0
                } else {
                    u8::MAX
                }
            })
            .collect();
        let mut front: Vec<u32> = (0..nv as u32).filter(|&v| ring[v as usize] == 0).collect();
        if front.is_empty() {
            return None;
        }
        for r in 1..=RINGS.max(GUARDED_RINGS) {
            let mut next = Vec::new();
            for &v in &front {
                for &c in lists.get(v) {
                    for w in faces[(c / 3) as usize] {
                        if ring[w as usize] == u8::MAX {
                            ring[w as usize] = r;
                            next.push(w);
                        }
                    }
                }
            }
            front = next;
        }
        let kept: Vec<[u32; 3]> =
            faces.iter().copied().filter(|f| f.iter().any(|&v| ring[v as usize] <= RINGS)).collect();
        let bvh = TriangleBvh::new(pos, &kept).ok()?;
        let normals: Vec<Option<[f64; 3]>> = kept
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|v| pos[v as usize]);
                (!sidm_mesh::is_zero_area(a, b, c)).then(|| cross(sub(b, a), sub(c, a)))
            })
            .collect();
        let guarded = ring.iter().map(|&r| r <= GUARDED_RINGS).collect();
        let cone = normal_cone(&normals);
        Some(SourceFlips { bvh, normals, slack: 1e-12 * diag, cone, guarded })
    }

    /// Is source vertex `v` (an id of the input) within GUARDED_RINGS rings of a border?
    pub(crate) fn guarded(&self, v: u32) -> bool {
        self.guarded[v as usize]
    }

    /// Does the face `a, b, c` (source units, counter-clockwise) face away from every
    /// source face nearest to its centroid? False for a zero-area face.
    #[inline]
    pub(crate) fn flipped(&self, a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> bool {
        if sidm_mesh::is_zero_area(a, b, c) {
            return false;
        }
        let n = cross(sub(b, a), sub(c, a));
        if let Some((axis, sin_half)) = self.cone {
            // Within 90° − half of the axis: n agrees with every face of the BVH, no query
            // needed (mountain, a height field: its border's normals fit in 77.5°).
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            if n[0] * axis[0] + n[1] * axis[1] + n[2] * axis[2] > (sin_half + 1e-9) * len {
                return false;
            }
        }
        let centroid = [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0, (a[2] + b[2] + c[2]) / 3.0];
        faces_away_from_nearest(&self.bvh, centroid, n, self.slack, |t| self.normals[t as usize])
    }
}

/// The unit axis (the normalised sum of the unit normals) and the sine of the half-angle
/// of a cone holding every normal, when that half-angle is below 90° (else None).
fn normal_cone(normals: &[Option<[f64; 3]>]) -> Option<([f64; 3], f64)> {
    let unit = |n: [f64; 3]| {
        let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        [n[0] / l, n[1] / l, n[2] / l]
    };
    let mut sum = [0.0f64; 3];
    for n in normals.iter().flatten() {
        let u = unit(*n);
        for k in 0..3 {
            sum[k] += u[k];
        }
    }
    if sum == [0.0; 3] {
        return None;
    }
    let axis = unit(sum);
    let mut cos_half = 1.0f64;
    for n in normals.iter().flatten() {
        let u = unit(*n);
        cos_half = cos_half.min(u[0] * axis[0] + u[1] * axis[1] + u[2] * axis[2]);
    }
    (cos_half > 1e-6).then(|| (axis, (1.0 - cos_half * cos_half).max(0.0).sqrt()))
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
    fn the_guard_covers_the_border_and_one_ring() {
        let n = 10u32;
        let src = grid(n, n, 1.0);
        let sf = locator(&src).unwrap();
        for j in 0..=n {
            for i in 0..=n {
                let from_border = i.min(n - i).min(j).min(n - j);
                assert_eq!(
                    sf.guarded(j * (n + 1) + i),
                    from_border <= u32::from(GUARDED_RINGS),
                    "({i}, {j})"
                );
            }
        }
    }

    #[test]
    fn a_cone_holds_the_normals_when_they_fit_in_a_half_space() {
        let plane = grid(4, 4, 1.0);
        let normal = |m: &sidm_mesh::Mesh| -> Vec<Option<[f64; 3]>> {
            m.faces
                .iter()
                .map(|f| {
                    let [a, b, c] = f.map(|v| m.positions[v as usize]);
                    Some(cross(sub(b, a), sub(c, a)))
                })
                .collect()
        };
        let (axis, sin_half) = normal_cone(&normal(&plane)).unwrap();
        assert!((axis[2] - 1.0).abs() < 1e-12 && sin_half < 1e-6, "{axis:?} {sin_half}");
        // A height field's normals fit in a cone narrower than a half-space...
        let hill = sidm_mesh::shapes::height_field(8, 8, 1.0, |x, y| 0.3 * (x * 3.0).sin() * (y * 2.0).cos());
        let (_, s) = normal_cone(&normal(&hill)).unwrap();
        assert!(s > 0.1 && s < 1.0, "{s}");
        // ...a sphere's do not.
        assert!(normal_cone(&normal(&icosphere(2, 1.0))).is_none());
        // A face inside the cone agrees with every face of a hill's border: the cone test
        // answers without the BVH, and so does the query.
        let sf = locator(&hill).unwrap();
        let (a, b, c) = ([0.5, 0.5, 2.0], [0.6, 0.5, 2.0], [0.5, 0.6, 2.0]);
        assert!(!sf.flipped(a, b, c));
        assert!(sf.flipped(a, c, b));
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

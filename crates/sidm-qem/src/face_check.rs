//! Geometric validity of an edge collapse: every surviving face around the edge, with the
//! moved vertex at its new place, must not turn by more than `max_normal_turn_deg`
//! (flips are turns above 90°) and must not fall below `min_quality` (unless it was
//! already worse), where quality is `4√3·area / Σ edge²` (1 for an equilateral triangle).
//! A face with two or more border corners must also not face against the source its
//! corners stand for: each vertex carries the area-weighted normal of the source faces
//! merged into it (`Vert::n`), and the new face's normal must not have a negative dot
//! product with the sum over its corners. The turn test compares a face with its state
//! before the collapse, so on a hole's rim, where thin sheets curl, a face could turn
//! over in steps below the limit; the fold test compares it with the source.
//!
//! ```text
//! for m in {u, v}, for each face (m, a, b) of m not holding the other endpoint:
//!     n0 = (a - m) × (b - m),  n1 = (a - p) × (b - p)
//!     tiny = |p - m| <= 1e-3 · max(|a - m|, |b - m|)   (the face keeps its shape)
//!     if not tiny, n0 is not degenerate and angle(n0, n1) > max turn: reject (NormalTurn)
//!     if ≥ 2 of p, a, b on a border and n1 · (N_u + N_v + N_a + N_b) < 0: reject (Fold)
//!     q1 = quality(p, a, b); if not tiny, q1 < min_quality and q1 < quality(m, a, b): reject
//! return min q1 (for the soft penalty)
//! ```
//!
//! The source-flip guard (`source_flips.rs`, `source_flipped` below) is not part of this
//! test: it costs a BVH query per face, so the loop asks it only of a collapse that
//! passed everything else and is about to be made.
//!
//! Testing two border corners, not one and not every face, is measured in
//! docs/decisions/135-fold-test-at-borders.md (every face cost nefertiti's Hausdorff max).

use crate::candidate::Reject;
use crate::flags::{BORDER, NEAR};
use crate::state::Decimator;

/// The fold test applies to new faces with at least this many border corners.
const FOLD_BORDER_CORNERS: usize = 2;

/// A corner that moves by at most this fraction of the face's longest edge at it (squared
/// below) leaves the face's shape as it was: the turn and quality tests skip it. Only a
/// sliver can turn that way, and a sliver's normal is noise at that scale; without the
/// exemption the micro-edges of a scan (dragon: 897 edges under 1e-3 of the median, vertex
/// triples 1e-7 apart) survive, and one late collapse beside them leaves a vertex whose
/// curvature swamps the saliency normalisation (docs/decisions/070, "the cliff").
const TINY_MOVE2: f64 = 1e-6;

use sidm_mesh::vec3::{cross, dot, sub};

/// Squared quality `(4√3·area / Σ edge²)²` of the triangle with edge vectors `ea = a - m`,
/// `eb = b - m` and squared cross product length `n2` (squares: no root per face).
#[inline]
pub(crate) fn quality2(ea: [f64; 3], eb: [f64; 3], n2: f64) -> f64 {
    let ab = sub(eb, ea);
    let s = dot(ea, ea) + dot(eb, eb) + dot(ab, ab);
    if s > 0.0 {
        12.0 * n2 / (s * s)
    } else {
        0.0
    }
}

/// Is the angle between `n0` and `n1` larger than `acos(cos_max)`? In squares:
/// `n0·n1 < cos_max·|n0||n1|` without the roots (`n00 = |n0|²`, `n11 = |n1|²`).
#[inline]
fn turns_more(d01: f64, n00: f64, n11: f64, cos_max: f64) -> bool {
    let rhs = cos_max * cos_max * n00 * n11;
    if cos_max >= 0.0 {
        d01 < 0.0 || d01 * d01 < rhs
    } else {
        d01 < 0.0 && d01 * d01 > rhs
    }
}

impl Decimator {
    /// Checks the faces that survive the collapse of `u`–`v` with the merged vertex at `p`
    /// (local frame: both tests are invariant under the frame's translation and uniform
    /// scale); returns the smallest new quality.
    pub(crate) fn check_faces(&self, u: u32, v: u32, p: [f64; 3]) -> Result<f64, Reject> {
        let cos_max = self.cos_max_turn;
        let min_q2 = self.opts.min_quality * self.opts.min_quality;
        let mut q2_min = f64::INFINITY;
        let border = |x: u32| usize::from(self.vflags[x as usize] & BORDER != 0);
        let border_p = border(u).max(border(v));
        let region = |x: u32| self.vert[x as usize].n.map(f64::from);
        let (nu, nv) = (region(u), region(v));
        let n_p = [nu[0] + nv[0], nu[1] + nv[1], nu[2] + nv[2]];
        for (m, other) in [(u, v), (v, u)] {
            let pm = self.vert[m as usize].lp;
            let dm = sub(p, pm);
            let move2 = dot(dm, dm);
            for &c in self.lists.get(m) {
                let t = self.faces[(c / 3) as usize];
                let k = (c % 3) as usize;
                let (a, b) = (t[(k + 1) % 3], t[(k + 2) % 3]);
                if a == other || b == other {
                    continue;
                }
                let (pa, pb) = (self.vert[a as usize].lp, self.vert[b as usize].lp);
                let (ea0, eb0) = (sub(pa, pm), sub(pb, pm));
                let (ea1, eb1) = (sub(pa, p), sub(pb, p));
                let n0 = cross(ea0, eb0);
                let n1 = cross(ea1, eb1);
                let (n00, n11) = (dot(n0, n0), dot(n1, n1));
                let s0 = dot(ea0, ea0).max(dot(eb0, eb0));
                let tiny = move2 <= TINY_MOVE2 * s0;
                // |n0| > 1e-12·s0: the face was not degenerate, its normal means something.
                if !tiny && n00 > 1e-24 * s0 * s0 && turns_more(dot(n0, n1), n00, n11, cos_max) {
                    return Err(Reject::NormalTurn);
                }
                if border_p + border(a) + border(b) >= FOLD_BORDER_CORNERS {
                    let (na, nb) = (region(a), region(b));
                    let region = [n_p[0] + na[0] + nb[0], n_p[1] + na[1] + nb[1], n_p[2] + na[2] + nb[2]];
                    if dot(n1, region) < 0.0 {
                        return Err(Reject::Fold);
                    }
                }
                let q1 = quality2(ea1, eb1, n11);
                if !tiny && q1 < min_q2 && q1 < quality2(ea0, eb0, n00) {
                    return Err(Reject::Quality);
                }
                q2_min = q2_min.min(q1);
            }
        }
        Ok(q2_min.sqrt())
    }

    /// The source-flip guard (`source_flips.rs`) on the faces that survive the collapse of
    /// `removed` into `kept` at `position` (source units): does one with a corner near a
    /// border of the source face away from every source face nearest to its centroid?
    /// Asked only of a collapse about to be made (it costs a BVH query per face).
    pub(crate) fn source_flipped(&self, kept: u32, removed: u32, position: [f64; 3]) -> bool {
        let Some(sf) = self.source_flips.as_deref() else { return false };
        let near = |x: u32| self.vflags[x as usize] & NEAR != 0;
        let near_p = near(kept) || near(removed);
        for (m, other) in [(kept, removed), (removed, kept)] {
            for &c in self.lists.get(m) {
                let t = self.faces[(c / 3) as usize];
                let k = (c % 3) as usize;
                let (a, b) = (t[(k + 1) % 3], t[(k + 2) % 3]);
                if a == other || b == other || !(near_p || near(a) || near(b)) {
                    continue;
                }
                if sf.flipped(position, self.pos[a as usize], self.pos[b as usize]) {
                    return true;
                }
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::DecimateOptions;
    use sidm_mesh::shapes::{grid, icosphere};

    /// An edge `u`–`v` of `d` whose collapse to its midpoint leaves faces around it.
    fn edge_with_neighbours(d: &Decimator) -> (u32, u32, [f64; 3]) {
        for t in d.faces.iter() {
            let (u, v) = (t[0], t[1]);
            let survivors = [u, v].iter().map(|&m| d.lists.get(m).len()).sum::<usize>();
            if survivors > 4 {
                let (a, b) = (d.vert[u as usize].lp, d.vert[v as usize].lp);
                return (u, v, [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])]);
            }
        }
        panic!("no edge with neighbours");
    }

    #[test]
    fn border_faces_may_not_face_against_their_region() {
        // A one-cell-high strip: every vertex is on the border.
        let mut d = Decimator::new(&grid(4, 1, 1.0), &DecimateOptions::default()).unwrap();
        let (u, v, p) = edge_with_neighbours(&d);
        assert!(d.check_faces(u, v, p).is_ok());
        // The source the vertices stand for faces the other way: a fold.
        for x in d.vert.iter_mut() {
            x.n = x.n.map(|c| -c);
        }
        assert_eq!(d.check_faces(u, v, p), Err(Reject::Fold));
    }

    #[test]
    fn the_fold_test_leaves_closed_meshes_alone() {
        let mut d = Decimator::new(&icosphere(2, 1.0), &DecimateOptions::default()).unwrap();
        let (u, v, p) = edge_with_neighbours(&d);
        let before = d.check_faces(u, v, p);
        assert!(before.is_ok());
        for x in d.vert.iter_mut() {
            x.n = x.n.map(|c| -c);
        }
        assert_eq!(d.check_faces(u, v, p), before);
    }

    #[test]
    fn region_normals_add_up_through_collapses() {
        let m = grid(4, 4, 1.0);
        let mut d = Decimator::new(&m, &DecimateOptions::default()).unwrap();
        // Σ area · unit normal over every vertex = 3 × the grid's area along +z.
        let total = |d: &Decimator| {
            (0..d.vert.len())
                .filter(|&i| d.is_alive(i as u32))
                .map(|i| d.vert[i].n.map(f64::from))
                .fold([0.0; 3], |s, n| [s[0] + n[0], s[1] + n[1], s[2] + n[2]])
        };
        let t0 = total(&d);
        assert!(t0[0].abs() < 1e-6 * t0[2] && t0[1].abs() < 1e-6 * t0[2] && t0[2] > 0.0);
        let (u, v, p) = edge_with_neighbours(&d);
        let x = d.to_source(p);
        d.collapse(u, v, x);
        let t1 = total(&d);
        for k in 0..3 {
            assert!((t1[k] - t0[k]).abs() <= 1e-6 * t0[2], "{t0:?} -> {t1:?}");
        }
    }
}

//! Where the merged vertex of a collapse goes: the minimiser of the summed quadric
//! (Garland & Heckbert 1997, §4), solved robustly as in Lindstrom & Turk (1998) and
//! the SPEC §7 notes on MeshLab's spikes:
//!
//! ```text
//! m = (p_u + p_v) / 2                      # solve around the edge midpoint
//! r = -b - A·m
//! d = A⁺ r, A⁺ the truncated pseudo-inverse (eigenvalues < 1e-3·λ_max dropped)
//! x = m + d
//! if x leaves the edge's bounding box inflated by one edge length:
//!     x = the best of {m, p_u, p_v}        # fallback, never a spike
//! ```
//!
//! A well-conditioned `A` (provably `λ_min ≥ 1e-3 λ_max` from its determinant and trace)
//! takes the closed-form inverse; otherwise the eigenvalues come from a Newton solve of the
//! characteristic cubic and only the eigenvector(s) that decide the truncation are computed (rank 1:
//! the top one; rank 2: the dropped one, projected out). A cyclic Jacobi eigen-solver is
//! the reference (tests) and the fallback when an eigenvalue is not simple. All paths give
//! the same pseudo-inverse up to round-off.

use crate::quadric::Quadric;

/// Relative cut-off of the truncated pseudo-inverse.
pub const SINGULAR_CUTOFF: f64 = 1e-3;
/// The solution must stay within the edge's box inflated by this many edge lengths.
pub const BOX_INFLATION: f64 = 1.0;

/// Which endpoint, if any, may not move (a frozen border vertex).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pinned {
    None,
    U,
    V,
}

/// The chosen position and its quadric error `E(x)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    pub x: [f64; 3],
    pub error: f64,
}

/// Optimal placement for the collapse of the edge `pu`–`pv` under the summed quadric `q`.
#[inline]
pub fn place(q: &Quadric, pu: [f64; 3], pv: [f64; 3], pinned: Pinned) -> Placement {
    match pinned {
        Pinned::U => return Placement { x: pu, error: q.eval(pu) },
        Pinned::V => return Placement { x: pv, error: q.eval(pv) },
        Pinned::None => {}
    }
    let m = [0.5 * (pu[0] + pv[0]), 0.5 * (pu[1] + pv[1]), 0.5 * (pu[2] + pv[2])];
    let am = q.mul_a(m);
    let r = [-q.b[0] - am[0], -q.b[1] - am[1], -q.b[2] - am[2]];
    let d = pseudo_solve(&q.a, r);
    // The box is centred on m: |d_k| <= |pu_k - pv_k| / 2 + BOX_INFLATION·len, compared
    // squared (no square root); NaN fails every comparison and falls back.
    let e = [pu[0] - pv[0], pu[1] - pv[1], pu[2] - pv[2]];
    let len2 = BOX_INFLATION * BOX_INFLATION * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    let out = |k: usize| {
        let over = d[k].abs() - 0.5 * e[k].abs();
        !(over <= 0.0 || over * over <= len2)
    };
    if !(out(0) || out(1) || out(2)) {
        let x = [m[0] + d[0], m[1] + d[1], m[2] + d[2]];
        return Placement { x, error: q.eval(x) };
    }
    let mut best = Placement { x: m, error: q.eval(m) };
    for p in [pu, pv] {
        let e = q.eval(p);
        if e < best.error {
            best = Placement { x: p, error: e };
        }
    }
    best
}

/// The minimiser of `q` on the segment `pu`–`pv` (a seam edge's collapse, `seams.rs`):
/// `E(pu + t·(pv - pu))` is a parabola in `t`, fitted from its values at 0, ½ and 1 and
/// minimised over `[0, 1]`; the best of the three samples when it does not curve upward.
pub fn place_on_segment(q: &Quadric, pu: [f64; 3], pv: [f64; 3]) -> Placement {
    let at = |t: f64| [pu[0] + t * (pv[0] - pu[0]), pu[1] + t * (pv[1] - pu[1]), pu[2] + t * (pv[2] - pu[2])];
    let (e0, e1, em) = (q.eval(pu), q.eval(pv), q.eval(at(0.5)));
    let mut best = Placement { x: at(0.5), error: em };
    for (x, e) in [(pu, e0), (pv, e1)] {
        if e < best.error {
            best = Placement { x, error: e };
        }
    }
    // E(t) = α t² + β t + e0
    let alpha = 2.0 * (e1 + e0 - 2.0 * em);
    let beta = e1 - e0 - alpha;
    if alpha > 0.0 {
        let t = (-beta / (2.0 * alpha)).clamp(0.0, 1.0);
        let x = at(t);
        let e = q.eval(x);
        if e < best.error {
            best = Placement { x, error: e };
        }
    }
    best
}

/// `A⁺ r` for the symmetric positive semi-definite `a = [a00, a01, a02, a11, a12, a22]`.
pub fn pseudo_solve(a: &[f64; 6], r: [f64; 3]) -> [f64; 3] {
    let [a00, a01, a02, a11, a12, a22] = *a;
    let tr = a00 + a11 + a22;
    if tr.is_nan() || tr <= 0.0 {
        return [0.0; 3];
    }
    // Cofactors of the symmetric matrix.
    let c00 = a11 * a22 - a12 * a12;
    let c01 = a02 * a12 - a01 * a22;
    let c02 = a01 * a12 - a02 * a11;
    let det = a00 * c00 + a01 * c01 + a02 * c02;
    let c11 = a00 * a22 - a02 * a02;
    let c22 = a00 * a11 - a01 * a01;
    // λ1 ≤ tr, and λ3 = det/(λ1λ2) with λ1λ2 ≤ min(tr²/4, c₂), c₂ = c00 + c11 + c22 =
    // λ1λ2 + λ1λ3 + λ2λ3: either test proves λ3 ≥ 1e-3·λ1, so nothing would be truncated
    // (the second one holds for the common λ1 ≫ λ2 spectra of a curved surface). The
    // second needs c₂ well above its round-off (~1e-16·tr²): near rank 1, c₂ and det are
    // noise and could pass it.
    let c2 = c00 + c11 + c22;
    let proven = det >= 0.25 * SINGULAR_CUTOFF * tr * tr * tr
        || (c2 >= 1e-8 * tr * tr && det >= SINGULAR_CUTOFF * tr * c2);
    if det > 0.0 && proven {
        let c12 = a01 * a02 - a00 * a12;
        let inv = 1.0 / det;
        return [
            (c00 * r[0] + c01 * r[1] + c02 * r[2]) * inv,
            (c01 * r[0] + c11 * r[1] + c12 * r[2]) * inv,
            (c02 * r[0] + c12 * r[1] + c22 * r[2]) * inv,
        ];
    }
    let [l1, l2, l3] = eigenvalues(a);
    if l1.is_nan() || l1 <= 0.0 {
        return [0.0; 3];
    }
    let cut = SINGULAR_CUTOFF * l1;
    if l3 > cut {
        return solve_cofactor(a, r).unwrap_or_else(|| jacobi_solve(a, r));
    }
    if l2 > cut {
        // Drop e3: project it out of r and lift it in A, A + l1·e3e3ᵀ is well conditioned.
        let Some(e) = eigenvector(a, l3) else { return jacobi_solve(a, r) };
        let s = e[0] * r[0] + e[1] * r[1] + e[2] * r[2];
        let rr = [r[0] - s * e[0], r[1] - s * e[1], r[2] - s * e[2]];
        let lifted = [
            a00 + l1 * e[0] * e[0],
            a01 + l1 * e[0] * e[1],
            a02 + l1 * e[0] * e[2],
            a11 + l1 * e[1] * e[1],
            a12 + l1 * e[1] * e[2],
            a22 + l1 * e[2] * e[2],
        ];
        return solve_cofactor(&lifted, rr).unwrap_or_else(|| jacobi_solve(a, r));
    }
    let Some(e) = eigenvector(a, l1) else { return jacobi_solve(a, r) };
    let s = (e[0] * r[0] + e[1] * r[1] + e[2] * r[2]) / l1;
    [s * e[0], s * e[1], s * e[2]]
}

/// `A⁻¹ r` by cofactors (None when singular).
#[inline]
fn solve_cofactor(a: &[f64; 6], r: [f64; 3]) -> Option<[f64; 3]> {
    let [a00, a01, a02, a11, a12, a22] = *a;
    let c00 = a11 * a22 - a12 * a12;
    let c01 = a02 * a12 - a01 * a22;
    let c02 = a01 * a12 - a02 * a11;
    let det = a00 * c00 + a01 * c01 + a02 * c02;
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let c11 = a00 * a22 - a02 * a02;
    let c12 = a01 * a02 - a00 * a12;
    let c22 = a00 * a11 - a01 * a01;
    let inv = 1.0 / det;
    Some([
        (c00 * r[0] + c01 * r[1] + c02 * r[2]) * inv,
        (c01 * r[0] + c11 * r[1] + c12 * r[2]) * inv,
        (c02 * r[0] + c12 * r[1] + c22 * r[2]) * inv,
    ])
}

/// Eigenvalues of a symmetric positive semi-definite 3×3 matrix, descending. The largest
/// root of the characteristic polynomial `λ³ - tλ² + c₂λ - det` by Newton's method from
/// `t = trace` (monotone: the cubic is convex right of `t/3 ≤ λ₁`), the other two from
/// `λ₂ + λ₃ = t - λ₁`, `λ₂λ₃ = det/λ₁`. No transcendental calls (the trigonometric
/// closed form cost more than the rest of the placement).
pub fn eigenvalues(a: &[f64; 6]) -> [f64; 3] {
    let [a00, a01, a02, a11, a12, a22] = *a;
    let t = a00 + a11 + a22;
    let c2 = a00 * a11 + a00 * a22 + a11 * a22 - a01 * a01 - a02 * a02 - a12 * a12;
    let det = a00 * (a11 * a22 - a12 * a12) - a01 * (a01 * a22 - a12 * a02) + a02 * (a01 * a12 - a11 * a02);
    if t.is_nan() || t <= 0.0 {
        return [0.0; 3];
    }
    let mut l = t;
    for _ in 0..64 {
        let p = ((l - t) * l + c2) * l - det;
        let dp = (3.0 * l - 2.0 * t) * l + c2;
        if dp <= 0.0 || p <= 0.0 {
            break;
        }
        let step = p / dp;
        l -= step;
        if step <= 1e-15 * t {
            break;
        }
    }
    let l1 = l;
    let s = (t - l1).max(0.0);
    let pr = if l1 > 0.0 { (det / l1).max(0.0) } else { 0.0 };
    let disc = (s * s - 4.0 * pr).max(0.0);
    let l2 = 0.5 * (s + disc.sqrt());
    let l3 = if l2 > 0.0 { (pr / l2).min(l2) } else { 0.0 };
    [l1, l2.min(l1), l3]
}

/// Unit eigenvector of a simple eigenvalue `l`: the longest cross product of two rows of
/// `A - l·I` (None when all vanish, i.e. `l` is not simple).
fn eigenvector(a: &[f64; 6], l: f64) -> Option<[f64; 3]> {
    let r0 = [a[0] - l, a[1], a[2]];
    let r1 = [a[1], a[3] - l, a[4]];
    let r2 = [a[2], a[4], a[5] - l];
    let cr = |x: [f64; 3], y: [f64; 3]| {
        [x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]]
    };
    let n2 = |x: [f64; 3]| x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
    let mut best = cr(r0, r1);
    let mut bn = n2(best);
    for c in [cr(r0, r2), cr(r1, r2)] {
        let n = n2(c);
        if n > bn {
            best = c;
            bn = n;
        }
    }
    if bn.is_nan() || bn <= 0.0 || !bn.is_finite() {
        return None;
    }
    let s = 1.0 / bn.sqrt();
    Some([best[0] * s, best[1] * s, best[2] * s])
}

/// Reference path: `A⁺ r` from a Jacobi eigen-decomposition.
pub fn jacobi_solve(a: &[f64; 6], r: [f64; 3]) -> [f64; 3] {
    let (lambda, v) = jacobi_eigen(a);
    let lmax = lambda[0].abs().max(lambda[1].abs()).max(lambda[2].abs());
    let mut d = [0.0; 3];
    for i in 0..3 {
        if lambda[i] > SINGULAR_CUTOFF * lmax {
            let e = [v[0][i], v[1][i], v[2][i]];
            let s = (e[0] * r[0] + e[1] * r[1] + e[2] * r[2]) / lambda[i];
            for k in 0..3 {
                d[k] += s * e[k];
            }
        }
    }
    d
}

/// Eigenvalues and eigenvectors (columns of the returned matrix) of a symmetric 3×3 matrix,
/// by cyclic Jacobi rotations (Golub & Van Loan §8.5).
pub fn jacobi_eigen(a: &[f64; 6]) -> ([f64; 3], [[f64; 3]; 3]) {
    let mut m = [[a[0], a[1], a[2]], [a[1], a[3], a[4]], [a[2], a[4], a[5]]];
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _sweep in 0..32 {
        let off = m[0][1] * m[0][1] + m[0][2] * m[0][2] + m[1][2] * m[1][2];
        let diag = m[0][0] * m[0][0] + m[1][1] * m[1][1] + m[2][2] * m[2][2];
        if off <= 1e-30 * diag || off == 0.0 {
            break;
        }
        for (p, q) in [(0usize, 1usize), (0, 2), (1, 2)] {
            let apq = m[p][q];
            if apq == 0.0 {
                continue;
            }
            let theta = (m[q][q] - m[p][p]) / (2.0 * apq);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // m <- Jᵀ m J with the rotation in the (p, q) plane.
            for row in m.iter_mut() {
                let (mkp, mkq) = (row[p], row[q]);
                row[p] = c * mkp - s * mkq;
                row[q] = s * mkp + c * mkq;
            }
            let (rp, rq) = (m[p], m[q]);
            for k in 0..3 {
                m[p][k] = c * rp[k] - s * rq[k];
                m[q][k] = s * rp[k] + c * rq[k];
            }
            m[p][q] = 0.0;
            m[q][p] = 0.0;
            for row in v.iter_mut() {
                let vp = row[p];
                let vq = row[q];
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    ([m[0][0], m[1][1], m[2][2]], v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_matches_jacobi_on_random_psd_matrices() {
        let mut s = 7u64;
        let mut rnd = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for case in 0..3000 {
            // Sum of a few plane quadrics with nearly parallel normals: ranks 1 to 3.
            let mut a = [0.0; 6];
            let spread = [1e-4, 1e-2, 0.3, 1.0][case % 4];
            let base = [rnd(), rnd(), rnd() + 1.0];
            for _ in 0..(1 + case % 5) {
                let n = [base[0] + spread * rnd(), base[1] + spread * rnd(), base[2] + spread * rnd()];
                let w = 0.1 + rnd().abs();
                let q = Quadric::plane(n, 0.0, w);
                for (x, y) in a.iter_mut().zip(q.a) {
                    *x += y;
                }
            }
            let (l, _) = jacobi_eigen(&a);
            let mut l = l;
            l.sort_by(|x, y| y.total_cmp(x));
            let e = eigenvalues(&a);
            for k in 0..3 {
                assert!((l[k] - e[k]).abs() <= 1e-8 * l[0], "{case}: {l:?} vs {e:?}");
            }
            // Skip cases too close to the cut-off, where truncation is a coin flip.
            let near = |x: f64| (x / l[0] - SINGULAR_CUTOFF).abs() < 1e-4;
            if near(l[1]) || near(l[2]) {
                continue;
            }
            let r = [rnd(), rnd(), rnd()];
            let fast = pseudo_solve(&a, r);
            let slow = jacobi_solve(&a, r);
            let scale = slow.iter().map(|x| x.abs()).fold(1e-300, f64::max);
            for k in 0..3 {
                assert!((fast[k] - slow[k]).abs() <= 1e-7 * scale, "{case}: {fast:?} vs {slow:?}");
            }
        }
    }

    fn sym(a: &[f64; 6]) -> [[f64; 3]; 3] {
        [[a[0], a[1], a[2]], [a[1], a[3], a[4]], [a[2], a[4], a[5]]]
    }

    #[test]
    fn jacobi_reconstructs_the_matrix() {
        let a = [4.0, 1.0, -2.0, 3.0, 0.5, 5.0];
        let (l, v) = jacobi_eigen(&a);
        let m = sym(&a);
        for i in 0..3 {
            for j in 0..3 {
                let r: f64 = (0..3).map(|k| v[i][k] * l[k] * v[j][k]).sum();
                assert!((r - m[i][j]).abs() < 1e-12, "{i}{j}: {r} vs {}", m[i][j]);
            }
        }
    }

    #[test]
    fn both_solver_paths_agree_on_a_well_conditioned_system() {
        let a = [4.0, 1.0, -2.0, 3.0, 0.5, 5.0];
        let r = [1.0, -2.0, 0.5];
        let fast = pseudo_solve(&a, r);
        let slow = jacobi_solve(&a, r);
        for k in 0..3 {
            assert!((fast[k] - slow[k]).abs() < 1e-12);
        }
        let m = sym(&a);
        for i in 0..3 {
            let back: f64 = (0..3).map(|k| m[i][k] * fast[k]).sum();
            assert!((back - r[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn flat_region_keeps_the_midpoint_in_plane() {
        // Two coplanar faces: A has rank 1, the solution must stay at the midpoint's
        // tangential position (no spike) and on the plane z = 0.
        let mut q = Quadric::plane([0.0, 0.0, 1.0], 0.0, 1.0);
        q.add(&Quadric::plane([0.0, 0.0, 1.0], 0.0, 0.5));
        let p = place(&q, [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], Pinned::None);
        assert!((p.x[0] - 0.5).abs() < 1e-15 && p.x[1].abs() < 1e-15 && p.x[2].abs() < 1e-15);
        assert_eq!(p.error, 0.0);
    }

    #[test]
    fn crease_solution_lies_on_the_crease_line() {
        // Planes x = 0 and y = 0: rank 2, the crease is the z axis; around the midpoint
        // of an edge off the crease the solution drops onto it, keeping z of the midpoint.
        let mut q = Quadric::plane([1.0, 0.0, 0.0], 0.0, 1.0);
        q.add(&Quadric::plane([0.0, 1.0, 0.0], 0.0, 1.0));
        let p = place(&q, [0.1, 0.0, 0.0], [0.0, 0.1, 0.4], Pinned::None);
        assert!(p.x[0].abs() < 1e-14 && p.x[1].abs() < 1e-14);
        assert!((p.x[2] - 0.2).abs() < 1e-14);
    }

    #[test]
    fn far_solution_falls_back_to_a_candidate() {
        // Three planes meeting at (5, 0, 0), far from the short edge: the box catches it.
        let mut q = Quadric::plane([1.0, 0.0, 0.0], -5.0, 1.0);
        q.add(&Quadric::plane([0.0, 1.0, 0.0], 0.0, 1.0));
        q.add(&Quadric::plane([0.0, 0.0, 1.0], 0.0, 1.0));
        let pu = [0.0, 0.0, 0.0];
        let pv = [0.0, 0.01, 0.0];
        let p = place(&q, pu, pv, Pinned::None);
        assert!(p.x == pu || p.x == pv || p.x == [0.0, 0.005, 0.0]);
    }

    #[test]
    fn segment_placement_stays_on_the_segment() {
        // Planes x = 0.3 and y = 5: the free optimum is off the segment (0,0,0)-(1,0,0);
        // on the segment the best point is (0.3, 0, 0).
        let mut q = Quadric::plane([1.0, 0.0, 0.0], -0.3, 1.0);
        q.add(&Quadric::plane([0.0, 1.0, 0.0], -5.0, 1.0));
        let p = place_on_segment(&q, [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
        assert!((p.x[0] - 0.3).abs() < 1e-12 && p.x[1] == 0.0 && p.x[2] == 0.0, "{:?}", p.x);
        assert!((p.error - 25.0).abs() < 1e-9);
        // Minimum beyond an end: clamped to it.
        let q = Quadric::plane([1.0, 0.0, 0.0], -2.0, 1.0);
        let p = place_on_segment(&q, [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
        assert_eq!(p.x, [1.0, 0.0, 0.0]);
    }

    #[test]
    fn pinned_endpoint_does_not_move() {
        let q = Quadric::plane([0.0, 0.0, 1.0], 0.0, 1.0);
        let p = place(&q, [0.3, 0.0, 1.0], [0.0, 0.0, 0.0], Pinned::U);
        assert_eq!(p.x, [0.3, 0.0, 1.0]);
        assert_eq!(p.error, 1.0);
    }
}

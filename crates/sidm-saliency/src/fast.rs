//! Fast mode: the Gaussian sums with both sides aggregated into cells (SPEC §3 allows a
//! documented approximation; exact mode stays the default and is what the tests compare).
//!
//! ```text
//! for each scale s (sigma = SIGMA_MULTIPLES[s] eps, radius R = 2 sigma):
//!     neighbour cells of side FAST_CELL sigma: n, centroid c, SC = sum C,
//!         M1 = sum C (x - c), width = sqrt(12 * sum |x - c|^2 / (2 n))
//!     evaluation cells of side FAST_EVAL_CELL sigma: centroid e, members
//!     for each evaluation cell (rayon, fixed order):
//!         for each neighbour cell within reach:
//!             f    = clamp(1/2 + (R - |c - e|) / width, 0, 1)   (step for one vertex)
//!             w    = f exp(-|c - e|^2 / (2 sigma^2))
//!             num += w (SC - (c - e).M1 / sigma^2)          (first order in x - c)
//!             den += w n;   grad num, grad den at e (analytic, same terms)
//!         every member v: sums(v) = sums(e) + grad . (v - e)
//! ```
//!
//! A cell holding one vertex is exact on both sides, so coarse meshes and fine scales
//! lose nothing; the error comes from the coarse scales of dense meshes (cells straddling
//! the radius, and moving the evaluation point, which ignores the radius' boundary term).
//!
//! Measured against exact mode, Taubin, 2 threads (the table is in the crate docs):
//! saliency relative L2 3.5–5.3 % on the shared meshes, |ΔSIDM| against a MeshLab 10 %
//! copy 6e-5 (igea) to 9.7e-3 (dragon).

use crate::exp::{exp_lane, LANES};
use crate::grid::Grid;
use crate::kernel::SIGMA_MULTIPLES;
use rayon::prelude::*;

/// Cell side of the aggregation, as a fraction of sigma.
pub const FAST_CELL: f64 = 0.5;

/// Aggregated neighbours of one scale, sorted by the search grid.
struct Cells {
    grid: Grid,
    /// Padded like the grid arrays (`LANES` zeros).
    n: Vec<f64>,
    m1: [Vec<f64>; 3],
    /// Effective radial width of each cell, `sqrt(12 var)` with the in-plane variance
    /// `var = sum |x - c|^2 / (2 n)` (0 for a single vertex).
    width: Vec<f64>,
    /// Half the largest width: cells this far beyond the radius still count in part.
    max_half_width: f64,
}

/// Cell side of the evaluation points (the vertex side), as a fraction of sigma.
pub const FAST_EVAL_CELL: f64 = 0.5;

pub(crate) fn fast_sums(positions: &[[f64; 3]], curvature: &[f64], eps: f64) -> Vec<[f64; 16]> {
    let mut sums = vec![[0.0f64; 16]; positions.len()];
    let used: Vec<u32> = (0..positions.len() as u32).filter(|&v| curvature[v as usize].is_finite()).collect();
    if used.is_empty() {
        return sums;
    }
    for (s, &k) in SIGMA_MULTIPLES.iter().enumerate() {
        let sigma = k * eps;
        let cells = aggregate(positions, curvature, &used, FAST_CELL * sigma, 2.0 * sigma);
        let r2 = (2.0 * sigma) * (2.0 * sigma);
        let inv2s2 = 1.0 / (2.0 * sigma * sigma);
        let invs2 = 1.0 / (sigma * sigma);
        // Evaluation points: centroids of cells of side FAST_EVAL_CELL sigma; every vertex
        // takes its cell's sums moved to it to first order (exact where a cell holds one
        // vertex).
        let groups = group_by_cell(positions, &used, FAST_EVAL_CELL * sigma);
        let out: Vec<[f64; 8]> = groups
            .par_iter()
            .with_min_len(64)
            .map(|g| scale_sums(&cells, g.centroid, r2, inv2s2, invs2))
            .collect();
        for (g, o) in groups.iter().zip(out) {
            for &v in &g.members {
                let p = positions[v as usize];
                let d = [p[0] - g.centroid[0], p[1] - g.centroid[1], p[2] - g.centroid[2]];
                let gi = g_axes_to_mesh(&cells.grid, [o[2], o[3], o[4]]);
                let gd = g_axes_to_mesh(&cells.grid, [o[5], o[6], o[7]]);
                sums[v as usize][s] = o[0] + (gi[0] * d[0] + gi[1] * d[1] + gi[2] * d[2]);
                sums[v as usize][8 + s] = o[1] + (gd[0] * d[0] + gd[1] * d[1] + gd[2] * d[2]);
            }
        }
    }
    sums
}

/// A vector in grid axes back in mesh axes.
fn g_axes_to_mesh(grid: &Grid, v: [f64; 3]) -> [f64; 3] {
    let mut out = [0.0; 3];
    let axes = grid.axes();
    for k in 0..3 {
        out[axes[k]] = v[k];
    }
    out
}

struct Group {
    centroid: [f64; 3],
    members: Vec<u32>,
}

/// The used vertices grouped by cells of side `h` (cell-key order, members in id order).
fn group_by_cell(positions: &[[f64; 3]], used: &[u32], h: f64) -> Vec<Group> {
    let keyed = sorted_by_cell(positions, used, h);
    let mut out = Vec::new();
    let mut a = 0;
    while a < keyed.len() {
        let mut b = a + 1;
        while b < keyed.len() && keyed[b].0 == keyed[a].0 {
            b += 1;
        }
        let members: Vec<u32> = keyed[a..b].iter().map(|e| e.1).collect();
        let mut c = [0.0; 3];
        for &v in &members {
            for k in 0..3 {
                c[k] += positions[v as usize][k];
            }
        }
        let n = members.len() as f64;
        out.push(Group { centroid: [c[0] / n, c[1] / n, c[2] / n], members });
        a = b;
    }
    out
}

/// `(cell key, vertex)` sorted, for cells of side `h` anchored at the used bbox minimum.
fn sorted_by_cell(positions: &[[f64; 3]], used: &[u32], h: f64) -> Vec<([i64; 3], u32)> {
    let mut lo = [f64::INFINITY; 3];
    for &v in used {
        for k in 0..3 {
            lo[k] = lo[k].min(positions[v as usize][k]);
        }
    }
    // Saturating float-to-int casts: cells stay distinct up to 2^63 per axis.
    let key = |p: [f64; 3]| -> [i64; 3] { std::array::from_fn(|k| ((p[k] - lo[k]) / h).floor() as i64) };
    let mut keyed: Vec<([i64; 3], u32)> = used.iter().map(|&v| (key(positions[v as usize]), v)).collect();
    keyed.par_sort_unstable();
    keyed
}

fn aggregate(positions: &[[f64; 3]], curvature: &[f64], used: &[u32], h: f64, reach: f64) -> Cells {
    let keyed = sorted_by_cell(positions, used, h);
    let mut centroid = Vec::new();
    let mut sc = Vec::new();
    let mut n = Vec::new();
    let mut m1 = Vec::new();
    let mut width = Vec::new();
    let mut a = 0;
    while a < keyed.len() {
        let mut b = a + 1;
        while b < keyed.len() && keyed[b].0 == keyed[a].0 {
            b += 1;
        }
        let group = &keyed[a..b];
        let cnt = group.len() as f64;
        let mut c = [0.0; 3];
        let mut sumc = 0.0;
        for &(_, v) in group {
            let p = positions[v as usize];
            for k in 0..3 {
                c[k] += p[k];
            }
            sumc += curvature[v as usize];
        }
        let c = [c[0] / cnt, c[1] / cnt, c[2] / cnt];
        let mut m = [0.0; 3];
        let mut spread = 0.0;
        for &(_, v) in group {
            let p = positions[v as usize];
            let cv = curvature[v as usize];
            for k in 0..3 {
                m[k] += cv * (p[k] - c[k]);
                spread += (p[k] - c[k]) * (p[k] - c[k]);
            }
        }
        width.push((12.0 * spread / (2.0 * cnt)).sqrt());
        centroid.push(c);
        sc.push(sumc);
        n.push(cnt);
        m1.push(m);
        a = b;
    }
    let max_half_width = 0.5 * width.iter().fold(0.0f64, |m, &w| m.max(w));
    let grid = Grid::new(&centroid, &sc, reach + max_half_width);
    let pad = |f: &dyn Fn(usize) -> f64| -> Vec<f64> {
        let mut out: Vec<f64> = grid.order.iter().map(|&i| f(i as usize)).collect();
        out.resize(grid.order.len() + LANES, 0.0);
        out
    };
    let n = pad(&|i| n[i]);
    // M1 in grid axes, like the coordinates it is dotted with.
    let m1: Vec<[f64; 3]> = m1.iter().map(|&m| grid.to_grid_axes(m)).collect();
    let m1 = [pad(&|i| m1[i][0]), pad(&|i| m1[i][1]), pad(&|i| m1[i][2])];
    let width = pad(&|i| width[i]);
    Cells { grid, n, m1, width, max_half_width }
}

/// `[num, den, grad num (grid axes), grad den (grid axes)]` at `p`.
fn scale_sums(cells: &Cells, p: [f64; 3], r2: f64, inv2s2: f64, invs2: f64) -> [f64; 8] {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { scale_sums_avx2(cells, p, r2, inv2s2, invs2) };
        }
    }
    scale_sums_portable(cells, p, r2, inv2s2, invs2)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn scale_sums_avx2(cells: &Cells, p: [f64; 3], r2: f64, inv2s2: f64, invs2: f64) -> [f64; 8] {
    scale_sums_portable(cells, p, r2, inv2s2, invs2)
}

#[inline(always)]
fn scale_sums_portable(cells: &Cells, p: [f64; 3], r2: f64, inv2s2: f64, invs2: f64) -> [f64; 8] {
    let g = &cells.grid;
    let q = g.to_grid_axes(p);
    // num, den, grad num (3), grad den (3), per lane.
    let mut acc = [[0.0; LANES]; 8];
    let radius = r2.sqrt();
    let c = g.cell_coords(p);
    let d = g.dims;
    let span = |k: usize| c[k].saturating_sub(crate::grid::REACH)..=(c[k] + crate::grid::REACH).min(d[k] - 1);
    let (lo2, hi2) = (c[2].saturating_sub(crate::grid::REACH), (c[2] + crate::grid::REACH).min(d[2] - 1));
    for c0 in span(0) {
        for c1 in span(1) {
            let run = g.trim(g.run(c0, c1, lo2, hi2), c0, c1, q, radius + cells.max_half_width);
            let mut t = run.start;
            while t < run.end {
                let live = run.end - t;
                let mut d2 = [0.0; LANES];
                let mut dv = [[0.0; LANES]; 3];
                for k in 0..LANES {
                    let dx = g.xs[t + k] - q[0];
                    let dy = g.ys[t + k] - q[1];
                    let dz = g.zs[t + k] - q[2];
                    dv[0][k] = dx;
                    dv[1][k] = dy;
                    dv[2][k] = dz;
                    let x = dx * dx + dy * dy + dz * dz;
                    d2[k] = if k < live { x } else { f64::INFINITY };
                }
                for k in 0..LANES {
                    // A cell straddling the radius counts with the fraction of its width
                    // inside (linear coverage), a single vertex with a step (exact).
                    let dist = d2[k].sqrt();
                    let wd = cells.width[t + k];
                    let frac = if wd > 0.0 {
                        let f = 0.5 + (radius - dist) / wd;
                        if f > 1.0 {
                            1.0
                        } else if f > 0.0 {
                            f
                        } else {
                            0.0
                        }
                    } else if d2[k] < r2 {
                        1.0
                    } else {
                        0.0
                    };
                    let inside = frac > 0.0;
                    let arg = if inside { -(d2[k] * inv2s2) } else { 0.0 };
                    let e = exp_lane(arg);
                    let w = if inside { e * frac } else { 0.0 };
                    let (m0, m1, m2) = (cells.m1[0][t + k], cells.m1[1][t + k], cells.m1[2][t + k]);
                    let proj = dv[0][k] * m0 + dv[1][k] * m1 + dv[2][k] * m2;
                    // d/dv of w = w (c - v) / sigma^2; d/dv of -(c - v).M1 / sigma^2 = M1 / sigma^2.
                    let fnum = w * (g.cs[t + k] - proj * invs2);
                    let fden = w * cells.n[t + k];
                    acc[0][k] += fnum;
                    acc[1][k] += fden;
                    acc[2][k] += (fnum * dv[0][k] + w * m0) * invs2;
                    acc[3][k] += (fnum * dv[1][k] + w * m1) * invs2;
                    acc[4][k] += (fnum * dv[2][k] + w * m2) * invs2;
                    acc[5][k] += fden * dv[0][k] * invs2;
                    acc[6][k] += fden * dv[1][k] * invs2;
                    acc[7][k] += fden * dv[2][k] * invs2;
                }
                t += LANES;
            }
        }
    }
    let red = |a: [f64; LANES]| ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7]));
    std::array::from_fn(|i| red(acc[i]))
}

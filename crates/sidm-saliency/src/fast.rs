//! Fast mode: cell aggregates at the coarse scales of dense meshes, exact sums at the
//! rest (SPEC §3 allows a documented approximation; exact mode stays the default and is
//! what the tests compare).
//!
//! ```text
//! for s = 7 down to 0 (sigma = SIGMA_MULTIPLES[s] eps, radius R = 2 sigma):
//!     vertices in Morton order of cells of side h = FAST_CELL sigma (one sort)
//!     source cells: those cells; evaluation cells: cells of side 2h (contiguous runs)
//!     n_used < FAST_MIN_OCCUPANCY * source cells  ->  stop: scales 0..=s are exact
//!     per cell b: n, centroid c, SC = sum C, M1 = sum C d, S = sum d d^T, T = sum C d d^T
//!                 (d = x - c)
//!     for each evaluation cell a (rayon, fixed order), at its centroid e,
//!     for each source cell b within reach (8 lanes at a time):
//!         D = c_b - e,  w = exp(-|D|^2 / (2 sigma^2))
//!         f = clamp(1/2 + (R - |D|) / width, 0, 1),
//!             width = sqrt(12 (D^T S_b D / n_b + D^T S_a D / n_a) / |D|^2)
//!             (a step d2 < R^2 when both are single vertices: exact)
//!         num += f w (SC - D.M1 / sigma^2 - tr T / (2 sigma^2) + D^T T D / (2 sigma^4))
//!         den += f w (n  - tr S / (2 sigma^2) + D^T S D / (2 sigma^4))
//!         grad num, grad den at e: the derivatives of the same terms (and of f)
//!     every member v of a: sums_s(v) = sums_s(e) + grad . (v - e)
//! exact scales 0..k: the symmetric pass of gaussian_sums.rs with Kernel::truncated(k)
//!     (pairs closer than 2 sigma_{k-1} only, scales k.. not accumulated)
//! ```
//!
//! The second-order terms are the Taylor expansion of the Gaussian over a source cell's
//! spread (|d| <= 0.22 sigma at `FAST_CELL` = 1/4). `f` spreads a cell pair straddling the
//! radius over both cells' widths along `D`, and its derivative carries the boundary term
//! into the gradient. The error comes from the pairs straddling the radius and from the
//! linear move from e to v; measured against exact mode in the crate docs. A coarse mesh
//! (cells holding fewer than `FAST_MIN_OCCUPANCY` vertices even at 12 eps) is computed
//! exactly: aggregating gains nothing there. Each evaluation cell is one sequential sum
//! with a fixed lane order and no FMA, and the results are collected in cell order, so
//! the sums are bit-identical for any thread count and SIMD build.

use crate::exp::{exp_lane, LANES};
use crate::gaussian_sums::full_sums_with;
use crate::grid::{Grid, REACH};
use crate::kernel::{Kernel, SIGMA_MULTIPLES};
use rayon::prelude::*;

/// A scale is aggregated when its cells of side `FAST_CELL sigma` hold at least this many
/// used vertices on average; the finer scales (and every scale of a coarse mesh, where
/// aggregating gains nothing) are computed exactly.
pub const FAST_MIN_OCCUPANCY: f64 = 4.0;

/// Cell side of the coarse-scale aggregation (the neighbour side), as a fraction of sigma.
pub const FAST_CELL: f64 = 0.25;

/// Evaluation cells (the vertex side) are `2^EVAL_LEVELS` source cells wide.
const EVAL_LEVELS: u32 = 1;

/// Cell side of the evaluation points at the coarse scales (the vertex side), as a
/// fraction of sigma.
pub const FAST_EVAL_CELL: f64 = FAST_CELL * (1 << EVAL_LEVELS) as f64;

pub(crate) fn fast_sums(positions: &[[f64; 3]], curvature: &[f64], eps: f64) -> Vec<[f64; 16]> {
    let used = curvature.iter().filter(|c| c.is_finite()).count();
    let mut sums = vec![[0.0f64; 16]; positions.len()];
    // Coarsest first: the first scale whose cells are too sparse ends the aggregation.
    let mut exact = SIGMA_MULTIPLES.len();
    while exact > 0 && used > 0 {
        let s = exact - 1;
        let sigma = SIGMA_MULTIPLES[s] * eps;
        let Some((cells, groups, order)) = aggregate(positions, curvature, FAST_CELL * sigma) else { break };
        if (used as f64) < FAST_MIN_OCCUPANCY * cells.len() as f64 {
            break;
        }
        let out = evaluate(&cells, &groups, sigma);
        for (a, o) in groups.iter().zip(&out) {
            for &v in &order[a.members.clone()] {
                let p = positions[v as usize];
                let d = [p[0] - a.c[0], p[1] - a.c[1], p[2] - a.c[2]];
                let row = &mut sums[v as usize];
                row[s] = o[0] + ((o[2] * d[0] + o[3] * d[1]) + o[4] * d[2]);
                row[8 + s] = o[1] + ((o[5] * d[0] + o[6] * d[1]) + o[7] * d[2]);
            }
        }
        exact -= 1;
    }
    if exact > 0 {
        let fine = full_sums_with(positions, curvature, &Kernel::truncated(eps, exact));
        for (row, f) in sums.iter_mut().zip(&fine) {
            row[..exact].copy_from_slice(&f[..exact]);
            row[8..8 + exact].copy_from_slice(&f[8..8 + exact]);
        }
    }
    sums
}

/// One cell's aggregate (mesh axes). Symmetric 3x3 matrices as `[xx, yy, zz, xy, xz, yz]`.
#[derive(Clone)]
struct Cell {
    n: f64,
    c: [f64; 3],
    sc: f64,
    m1: [f64; 3],
    s: [f64; 6],
    t: [f64; 6],
    /// The cell's vertices: `order[members]` of [`aggregate`].
    members: std::ops::Range<usize>,
}

/// Spreads the low 21 bits of `x` to every third bit (Morton interleaving).
fn spread3(x: u64) -> u64 {
    let mut x = x & 0x1f_ffff;
    x = (x | (x << 32)) & 0x001f_0000_0000_ffff;
    x = (x | (x << 16)) & 0x001f_0000_ff00_00ff;
    x = (x | (x << 8)) & 0x100f_00f0_0f00_f00f;
    x = (x | (x << 4)) & 0x10c3_0c30_c30c_30c3;
    x = (x | (x << 2)) & 0x1249_2492_4924_9249;
    x
}

/// The used vertices in Morton order of cells of side `h` (anchored at the used bounding
/// box minimum), aggregated into those cells (the sources) and into the cells of side
/// `2^EVAL_LEVELS h` (the evaluation cells, contiguous in the same order), with the vertex
/// order both index with `members`.
fn aggregate(positions: &[[f64; 3]], curvature: &[f64], h: f64) -> Option<(Vec<Cell>, Vec<Cell>, Vec<u32>)> {
    let used = || (0..positions.len()).filter(|&v| curvature[v].is_finite());
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for v in used() {
        for k in 0..3 {
            lo[k] = lo[k].min(positions[v][k]);
            hi[k] = hi[k].max(positions[v][k]);
        }
    }
    // 21 bits per axis: a longer extent (a tiny eps, e.g. a bad --diag) is left to the
    // exact pass, whose grid handles it.
    if !(0..3).all(|k| (hi[k] - lo[k]) / h < (1u64 << 21) as f64) {
        return None;
    }
    let key = |p: [f64; 3]| -> u64 {
        let c = |k: usize| ((p[k] - lo[k]) / h).floor() as u64;
        (spread3(c(0)) << 2) | (spread3(c(1)) << 1) | spread3(c(2))
    };
    let mut keyed: Vec<(u64, u32)> = used().map(|v| (key(positions[v]), v as u32)).collect();
    keyed.par_sort_unstable();
    let runs = |shift: u32| {
        let mut ranges = Vec::new();
        let mut a = 0;
        while a < keyed.len() {
            let mut b = a + 1;
            while b < keyed.len() && keyed[b].0 >> shift == keyed[a].0 >> shift {
                b += 1;
            }
            ranges.push(a..b);
            a = b;
        }
        ranges
    };
    let (src, eval) = (runs(0), runs(3 * EVAL_LEVELS));
    let order: Vec<u32> = keyed.iter().map(|e| e.1).collect();
    let cells = |ranges: Vec<std::ops::Range<usize>>| -> Vec<Cell> {
        ranges.into_par_iter().with_min_len(256).map(|r| cell(positions, curvature, &order, r)).collect()
    };
    Some((cells(src), cells(eval), order))
}

/// The aggregate of vertices `order[r]`.
fn cell(positions: &[[f64; 3]], curvature: &[f64], order: &[u32], r: std::ops::Range<usize>) -> Cell {
    let members = &order[r.clone()];
    let n = members.len() as f64;
    let (mut c, mut sc) = ([0.0; 3], 0.0);
    for &v in members {
        let p = positions[v as usize];
        for k in 0..3 {
            c[k] += p[k];
        }
        sc += curvature[v as usize];
    }
    let c = c.map(|x| x / n);
    let (mut m1, mut s, mut t) = ([0.0; 3], [0.0; 6], [0.0; 6]);
    for &v in members {
        let p = positions[v as usize];
        let cv = curvature[v as usize];
        let d = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
        let dd = [d[0] * d[0], d[1] * d[1], d[2] * d[2], d[0] * d[1], d[0] * d[2], d[1] * d[2]];
        for k in 0..3 {
            m1[k] += cv * d[k];
        }
        for k in 0..6 {
            s[k] += dd[k];
            t[k] += cv * dd[k];
        }
    }
    Cell { n, c, sc, m1, s, t, members: r }
}

/// `D^T M D` for a symmetric `M` stored as `[xx, yy, zz, xy, xz, yz]`.
#[inline(always)]
fn quad(m: &[f64; 6], d: [f64; 3]) -> f64 {
    (m[0] * d[0] * d[0] + m[1] * d[1] * d[1] + m[2] * d[2] * d[2])
        + 2.0 * ((m[3] * d[0] * d[1] + m[4] * d[0] * d[2]) + m[5] * d[1] * d[2])
}

/// `M D` for a symmetric `M`.
#[inline(always)]
fn mat_vec(m: &[f64; 6], d: [f64; 3]) -> [f64; 3] {
    [
        (m[0] * d[0] + m[3] * d[1]) + m[4] * d[2],
        (m[3] * d[0] + m[1] * d[1]) + m[5] * d[2],
        (m[4] * d[0] + m[5] * d[1]) + m[2] * d[2],
    ]
}

/// The source cells of one scale in structure-of-arrays form, in the order of `grid`
/// (over their centroids), each array padded with `LANES` entries (`n = 1`, the rest 0,
/// so padded lanes stay finite; they are masked).
struct Sources {
    grid: Grid,
    n: Vec<f64>,
    /// `SC - tr T / (2 sigma^2)` and `n - tr S / (2 sigma^2)`.
    pn0: Vec<f64>,
    pd0: Vec<f64>,
    /// M1, S, T in grid axes.
    m1: [Vec<f64>; 3],
    s: [Vec<f64>; 6],
    t: [Vec<f64>; 6],
}

/// A symmetric matrix `[xx, yy, zz, xy, xz, yz]` (mesh axes) in the grid's axes.
fn sym_to_grid(m: &[f64; 6], axes: [usize; 3]) -> [f64; 6] {
    let at = |i: usize, j: usize| -> f64 {
        match (i.min(j), i.max(j)) {
            (0, 0) => m[0],
            (1, 1) => m[1],
            (2, 2) => m[2],
            (0, 1) => m[3],
            (0, 2) => m[4],
            _ => m[5],
        }
    };
    let (a, b, c) = (axes[0], axes[1], axes[2]);
    [at(a, a), at(b, b), at(c, c), at(a, b), at(a, c), at(b, c)]
}

fn sources(cells: &[Cell], sigma: f64, reach: f64) -> Sources {
    let centroids: Vec<[f64; 3]> = cells.iter().map(|b| b.c).collect();
    let zeros = vec![0.0; cells.len()];
    let grid = Grid::new(&centroids, &zeros, reach);
    let axes = grid.axes();
    let inv2s2 = 1.0 / (2.0 * sigma * sigma);
    let col = |f: &dyn Fn(&Cell) -> f64, pad: f64| -> Vec<f64> {
        let mut out: Vec<f64> = grid.order.iter().map(|&i| f(&cells[i as usize])).collect();
        out.resize(cells.len() + LANES, pad);
        out
    };
    let n = col(&|b| b.n, 1.0);
    let pn0 = col(&|b| b.sc - ((b.t[0] + b.t[1]) + b.t[2]) * inv2s2, 0.0);
    let pd0 = col(&|b| b.n - ((b.s[0] + b.s[1]) + b.s[2]) * inv2s2, 0.0);
    let m1 = std::array::from_fn(|k| col(&|b| b.m1[axes[k]], 0.0));
    let sym = |m: &dyn Fn(&Cell) -> [f64; 6]| -> [Vec<f64>; 6] {
        let rows: Vec<[f64; 6]> =
            grid.order.iter().map(|&i| sym_to_grid(&m(&cells[i as usize]), axes)).collect();
        std::array::from_fn(|k| {
            let mut out: Vec<f64> = rows.iter().map(|r| r[k]).collect();
            out.resize(cells.len() + LANES, 0.0);
            out
        })
    };
    let s = sym(&|b| b.s);
    let t = sym(&|b| b.t);
    Sources { grid, n, pn0, pd0, m1, s, t }
}

/// `[num, den, grad num, grad den]` (mesh axes) at the centroid of every evaluation cell
/// (`groups`), over the source `cells`, in group order.
fn evaluate(cells: &[Cell], groups: &[Cell], sigma: f64) -> Vec<[f64; 8]> {
    let radius = 2.0 * sigma;
    // Half the widest combined width (each width <= sqrt(12 tr S / n)): cells this far
    // beyond the radius still count in part.
    let spread = |cs: &[Cell]| cs.iter().map(|b| ((b.s[0] + b.s[1]) + b.s[2]) / b.n).fold(0.0, f64::max);
    let reach = radius + 0.5 * (12.0 * (spread(cells) + spread(groups))).sqrt();
    let src = sources(cells, sigma, reach);
    let axes = src.grid.axes();
    let mut out: Vec<[f64; 8]> = groups
        .par_iter()
        .with_min_len(64)
        .map(|a| {
            let g = cell_sums(&src, a, sigma, reach);
            let mut o = [g[0], g[1], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
            for k in 0..3 {
                o[2 + axes[k]] = g[2 + k];
                o[5 + axes[k]] = g[5 + k];
            }
            o
        })
        .collect();
    out.shrink_to_fit();
    out
}

fn cell_sums(src: &Sources, a: &Cell, sigma: f64, reach: f64) -> [f64; 8] {
    #[cfg(target_arch = "x86_64")]
    {
        if crate::kernel512::available() {
            // SAFETY: the CPU supports AVX-512F (checked just above).
            return unsafe { cell_sums_avx512(src, a, sigma, reach) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { cell_sums_avx2(src, a, sigma, reach) };
        }
    }
    cell_sums_portable(src, a, sigma, reach)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn cell_sums_avx512(src: &Sources, a: &Cell, sigma: f64, reach: f64) -> [f64; 8] {
    cell_sums_portable(src, a, sigma, reach)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn cell_sums_avx2(src: &Sources, a: &Cell, sigma: f64, reach: f64) -> [f64; 8] {
    cell_sums_portable(src, a, sigma, reach)
}

/// `[num, den, grad num, grad den]` (grid axes) at the centroid of cell `a`: the sum over
/// the source cells within reach, 8 lanes at a time (lane order fixed, no FMA, so every
/// build gives the same bits).
#[inline(always)]
fn cell_sums_portable(src: &Sources, a: &Cell, sigma: f64, reach: f64) -> [f64; 8] {
    let g = &src.grid;
    let e = g.to_grid_axes(a.c);
    // The eval cell's spread, per vertex, in grid axes.
    let sa = sym_to_grid(&a.s, g.axes()).map(|x| x / a.n);
    let radius = 2.0 * sigma;
    let r2 = radius * radius;
    let inv2s2 = 1.0 / (2.0 * sigma * sigma);
    let invs2 = 1.0 / (sigma * sigma);
    let invs4 = invs2 * invs2;
    let inv2s4 = 0.5 * invs4;
    let mut acc = [[0.0f64; LANES]; 8];
    // The runs of Grid::for_each_neighbour_run, written out so that the loop body is
    // compiled with the caller's target features.
    let c = g.cell_coords(a.c);
    let span = |k: usize| c[k].saturating_sub(REACH)..=(c[k] + REACH).min(g.dims[k] - 1);
    let (lo2, hi2) = (c[2].saturating_sub(REACH), (c[2] + REACH).min(g.dims[2] - 1));
    for run in span(0)
        .flat_map(|c0| span(1).map(move |c1| (c0, c1)))
        .map(|(c0, c1)| g.trim(g.run(c0, c1, lo2, hi2), c0, c1, e, reach))
    {
        let mut t = run.start;
        while t < run.end {
            let live = run.end - t;
            let lane = |v: &[f64]| -> [f64; LANES] { v[t..t + LANES].try_into().unwrap() };
            let (xs, ys, zs) = (lane(&g.xs), lane(&g.ys), lane(&g.zs));
            let (n, pn0, pd0) = (lane(&src.n), lane(&src.pn0), lane(&src.pd0));
            let m1 = [lane(&src.m1[0]), lane(&src.m1[1]), lane(&src.m1[2])];
            let s: [[f64; LANES]; 6] = std::array::from_fn(|k| lane(&src.s[k]));
            let tt: [[f64; LANES]; 6] = std::array::from_fn(|k| lane(&src.t[k]));
            for k in 0..LANES {
                let d = [xs[k] - e[0], ys[k] - e[1], zs[k] - e[2]];
                let d2 = (d[0] * d[0] + d[1] * d[1]) + d[2] * d[2];
                let sk = [s[0][k], s[1][k], s[2][k], s[3][k], s[4][k], s[5][k]];
                let tk = [tt[0][k], tt[1][k], tt[2][k], tt[3][k], tt[4][k], tt[5][k]];
                let dsd = quad(&sk, d);
                // Coverage of the radius, spread over both cells' widths along D (a step
                // when both are single vertices), and its derivative / D w.r.t. e
                // (branch-free selects).
                let var = dsd / n[k] + quad(&sa, d);
                let dist = d2.sqrt();
                let width = if d2 > 0.0 { (12.0 * var / d2).sqrt() } else { 0.0 };
                let ramp = 0.5 + (radius - dist) / width;
                let wide = width > 0.0;
                let fr = if ramp < 1.0 { ramp } else { 1.0 };
                let fr = if fr > 0.0 { fr } else { 0.0 };
                let slope = if ramp > 0.0 && ramp < 1.0 { 1.0 / (width * dist) } else { 0.0 };
                let step = if d2 < r2 { 1.0 } else { 0.0 };
                let f = if wide { fr } else { step };
                let df = if wide { slope } else { 0.0 };
                let f = if k < live { f } else { 0.0 };
                let df = if k < live { df } else { 0.0 };
                let w = exp_lane(-(d2 * inv2s2));
                let dm = (d[0] * m1[0][k] + d[1] * m1[1][k]) + d[2] * m1[2][k];
                let pn = (pn0[k] - dm * invs2) + quad(&tk, d) * inv2s4;
                let pd = pd0[k] + dsd * inv2s4;
                let fw = f * w;
                let gw = fw * invs2 + df * w;
                let td = mat_vec(&tk, d);
                let sd = mat_vec(&sk, d);
                acc[0][k] += fw * pn;
                acc[1][k] += fw * pd;
                for j in 0..3 {
                    // d/de: w' = w D / sigma^2, f' = df D, (D.M1)' = -M1, (D^T T D)' = -2 T D.
                    acc[2 + j][k] += gw * d[j] * pn + fw * (m1[j][k] * invs2 - td[j] * invs4);
                    acc[5 + j][k] += gw * d[j] * pd - fw * (sd[j] * invs4);
                }
            }
            t += LANES;
        }
    }
    let red = |a: [f64; LANES]| ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7]));
    std::array::from_fn(|i| red(acc[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A dense wavy sheet (spacing ~eps) with smooth signed curvature-like values and a
    /// few unused vertices: the coarse scales are aggregated, the fine ones exact.
    fn sheet() -> (Vec<[f64; 3]>, Vec<f64>, f64) {
        let n = 160;
        let mut s = 7u64;
        let mut next = || {
            s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut p = Vec::new();
        let mut c = Vec::new();
        for i in 0..n {
            for j in 0..n {
                let (x, y) = ((i as f64 + 0.3 * next()) / n as f64, (j as f64 + 0.3 * next()) / n as f64);
                p.push([x, y, 0.05 * (6.0 * x).sin() * (4.0 * y).cos()]);
                let v = p.len();
                c.push(if v % 211 == 3 { f64::NAN } else { (9.0 * x).sin() + (7.0 * y).cos() * x });
            }
        }
        (p, c, 1.0 / n as f64)
    }

    #[test]
    fn aggregated_scales_are_close_to_exact_and_fine_scales_exact() {
        let (p, c, eps) = sheet();
        let exact = crate::gaussian_sums::full_sums_with(&p, &c, &Kernel::new(eps));
        let fast = fast_sums(&p, &c, eps);
        let used: Vec<usize> = (0..p.len()).filter(|&v| c[v].is_finite()).collect();
        let mut aggregated = 0;
        for s in 0..8 {
            let g = |r: &[f64; 16]| r[s] / r[8 + s];
            let mean = used.iter().map(|&v| g(&exact[v])).sum::<f64>() / used.len() as f64;
            let (mut e2, mut n2) = (0.0, 0.0);
            for &v in &used {
                e2 += (g(&fast[v]) - g(&exact[v])).powi(2);
                n2 += (g(&exact[v]) - mean).powi(2);
            }
            let rel = (e2 / n2).sqrt();
            eprintln!("sigma {} eps: G relative L2 about the mean {rel:.3e}", SIGMA_MULTIPLES[s]);
            if rel > 1e-12 {
                aggregated += 1;
                assert!(rel < 0.03, "scale {s}: {rel}");
            }
        }
        // Cells of 1.25 eps hold ~1.6 vertices here, cells of 3 eps ~9: the finest scales
        // are exact, the coarsest aggregated.
        assert!((2..=5).contains(&aggregated), "{aggregated} scales aggregated");
        for v in (0..p.len()).filter(|&v| !c[v].is_finite()) {
            assert_eq!(fast[v], [0.0; 16]);
        }
    }

    #[test]
    fn fast_sums_do_not_depend_on_the_thread_count_or_the_simd_build() {
        let (p, c, eps) = sheet();
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| fast_sums(&p, &c, eps))
        };
        let bits = |x: &Vec<[f64; 16]>| x.iter().flat_map(|s| s.map(f64::to_bits)).collect::<Vec<_>>();
        let one = bits(&run(1));
        assert_eq!(one, bits(&run(2)));
        assert_eq!(one, bits(&run(3)));
        let sigma = 12.0 * eps;
        let (cells, groups, _) = aggregate(&p, &c, FAST_CELL * sigma).unwrap();
        let radius = 2.0 * sigma;
        let src = sources(&cells, sigma, radius * 1.5);
        for a in groups.iter().step_by(7) {
            let portable = cell_sums_portable(&src, a, sigma, radius * 1.5);
            assert_eq!(portable.map(f64::to_bits), cell_sums(&src, a, sigma, radius * 1.5).map(f64::to_bits));
        }
    }
}

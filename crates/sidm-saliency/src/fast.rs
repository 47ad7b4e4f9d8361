//! Fast mode: cell aggregates for the scales of dense meshes, exact sums for the rest
//! (SPEC §3 allows a documented approximation; exact mode stays the default and is what
//! the tests compare).
//!
//! ```text
//! chains: sigma, 2 sigma, 4 sigma share one Morton sort (2-4-8, 3-6-12, 5-10 eps): the
//!     used vertices keyed by cells of side FAST_CELL sigma_base (LSD radix sort); level
//!     k cells (side 2^k FAST_CELL sigma_base) are the runs of equal key >> 3k
//! for s = 7 down to 0 (sigma = SIGMA_MULTIPLES[s] eps, units of sigma below, R = 2):
//!     source cells: the chain's cells of side h = FAST_CELL sigma;
//!     evaluation cells: those of side 2h (the next level, contiguous runs)
//!     occupancy n_used / source cells < FAST_MIN_OCCUPANCY (12 eps),
//!         FAST_FINE_OCCUPANCY (10..4 eps), FAST_FINEST_OCCUPANCY (3, 2 eps)
//!         ->  stop: scales 0..=s are exact
//!     per cell b: n, centroid c, SC = sum C, M1 = sum C d, S = sum d d^T, tr T,
//!                 T = sum C d d^T (d = x - c)
//!     for each evaluation cell a (rayon, fixed order), at its centroid e, for each
//!     source cell b within reach of a (16 f32 lanes at a time):
//!         D = c_b - e,  w = exp(-|D|^2 / 2)
//!         var = D^T S_b D / n_b + D^T S_a D / n_a
//!         f = clamp(1/2 + (4 - |D|^2) / (2 sqrt(12 var)), 0, 1)
//!             (a step |D|^2 < 4 when both are single vertices: exact)
//!         num += f w (SC - tr T / 2 - D.M1 + (SC / n) D^T S D / 2)
//!         den += f w (n  - tr S / 2 + D^T S D / 2)
//!         grad num, grad den at e: the derivatives of the same terms (and of f)
//!     every member v of a: sums_s(v) = sums_s(e) + grad . (v - e)
//! exact scales 0..k: the symmetric pass of gaussian_sums.rs with Kernel::truncated(k)
//!     (pairs closer than 2 sigma_{k-1} only, scales k.. not accumulated)
//! ```
//!
//! The second-order terms are the Taylor expansion of the Gaussian over a source cell's
//! spread (|d| <= 0.29 sigma at `FAST_CELL` = 1/3), with `T` replaced by `(SC / n) S` in
//! the `D`-dependent term (its trace stays exact). `f` spreads a cell pair straddling the
//! radius over both cells' widths along `D` (the coverage of `|x - v| < R`, linearised in
//! `|D|^2` at the radius), and its derivative carries the boundary term into the
//! gradient. Source cells with `f = 0` for every pair are not visited: the reach of cell
//! `a` is the largest `|D|` with `f > 0`, from Frobenius bounds of both spreads. The
//! error comes from the pairs straddling the radius and from the linear move from e to v;
//! measured against exact mode in the crate docs.
//!
//! A coarse mesh (cells of 4 eps holding fewer than `FAST_MIN_OCCUPANCY` vertices) is
//! computed exactly: there fast mode is exact mode. On a dense one every scale taken out
//! of the exact pass shrinks that pass's radius (pair work ~ r^2); the mid scales are
//! aggregated while their cells stay well filled (`FAST_FINE_OCCUPANCY`), and the two
//! finest, whose cells hold few vertices even on the densest meshes, down to
//! `FAST_FINEST_OCCUPANCY` once everything coarser is aggregated.
//!
//! The cell sums run in f32 (their Taylor terms are approximate anyway): coordinates in
//! units of sigma relative to the sources' centre, an `exp` and a `1 / sqrt` built from
//! `+ - *` and bit operations only. Each evaluation cell is one sequential sum with a
//! fixed lane order and no FMA, reduced in f64 in a fixed order, and the results are
//! collected in cell order, so the cell sums are bit-identical for any thread count and
//! SIMD build (scales left exact go through the exact kernel, whose AVX-512 build equals
//! the others to rounding).

use crate::full_pass::{full_sums, full_sums_single};
use crate::grid::{Grid, REACH};
use crate::kernel::{Kernel, SIGMA_MULTIPLES};
use rayon::prelude::*;
use std::ops::Range;

/// The coarsest scale (12 eps) is aggregated when its cells of side `FAST_CELL sigma`
/// hold at least this many used vertices on average; otherwise the mesh is computed
/// exactly (aggregating a coarse mesh gains nothing).
pub const FAST_MIN_OCCUPANCY: f64 = 6.0;

/// Then each finer scale down to 4 eps is aggregated while its cells hold at least this
/// many used vertices on average. Sparser mid scales stay exact: on irregular meshes (QEM
/// copies) aggregating them costs accuracy (SIDM(dragon, dragon-30 %) off by 2.3e-3 at a
/// threshold of 1.5, by 3e-5 at 5).
pub const FAST_FINE_OCCUPANCY: f64 = 5.0;

/// Once every scale down to 4 eps is aggregated (the densest meshes), 3 and 2 eps are
/// aggregated too while their cells hold at least this many: the exact pass of those two
/// short scales alone would cost as much as the rest of fast mode.
pub const FAST_FINEST_OCCUPANCY: f64 = 1.5;

/// Cell side of the aggregation (the neighbour side), as a fraction of sigma.
pub const FAST_CELL: f64 = 1.0 / 3.0;

/// Evaluation cells (the vertex side) are `2^EVAL_LEVELS` source cells wide
/// (`FAST_CELL · 2^EVAL_LEVELS` of sigma).
const EVAL_LEVELS: u32 = 1;

/// Whether [`fast_sums`] aggregates any scale of this state: its cells of 4 eps hold on
/// average at least [`FAST_MIN_OCCUPANCY`] used vertices (the same cells as its chain's).
pub(crate) fn fast_mode_aggregates(positions: &[[f64; 3]], curvature: &[f64], eps: f64) -> bool {
    let (base, level) = chain_base(SIGMA_MULTIPLES.len() - 1);
    let h = FAST_CELL * SIGMA_MULTIPLES[base] * eps;
    let used: Vec<[f64; 3]> =
        positions.iter().zip(curvature).filter(|(_, c)| c.is_finite()).map(|(p, _)| *p).collect();
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in &used {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if used.is_empty() || !(0..3).all(|k| (hi[k] - lo[k]) / h < (1u64 << 21) as f64) {
        return false;
    }
    let mut keys: Vec<u64> = used
        .par_iter()
        .with_min_len(4096)
        .map(|p| {
            let c = |k: usize| ((p[k] - lo[k]) / h).floor() as u64 >> level;
            (c(0) << 42) | (c(1) << 21) | c(2)
        })
        .collect();
    keys.par_sort_unstable();
    keys.dedup();
    used.len() as f64 / keys.len() as f64 >= FAST_MIN_OCCUPANCY
}

/// Fast mode's sums; `single`: the scales left exact in single precision (`single.rs`,
/// [`crate::SaliencyMode::Estimate`]).
pub(crate) fn fast_sums(positions: &[[f64; 3]], curvature: &[f64], eps: f64, single: bool) -> Vec<[f64; 16]> {
    let used = curvature.iter().filter(|c| c.is_finite()).count();
    // One Morton sort per chain of scales sigma, 2 sigma, 4 sigma (their cells are
    // levels of one octree), built on first use; coarsest scale first.
    let mut chains: Vec<Option<Chain>> = (0..SIGMA_MULTIPLES.len()).map(|_| None).collect();
    let mut aggregated: Vec<Aggregated> = Vec::new();
    let mut exact = SIGMA_MULTIPLES.len();
    while exact > 0 && used > 0 {
        let s = exact - 1;
        let sigma = SIGMA_MULTIPLES[s] * eps;
        let (base, level) = chain_base(s);
        if chains[base].is_none() {
            chains[base] = Chain::new(positions, curvature, FAST_CELL * SIGMA_MULTIPLES[base] * eps);
        }
        let Some(chain) = chains[base].as_mut() else { break };
        let occupancy = used as f64 / chain.level(level).len() as f64;
        let threshold = match SIGMA_MULTIPLES[s] {
            m if m >= 12.0 => FAST_MIN_OCCUPANCY,
            m if m >= 4.0 => FAST_FINE_OCCUPANCY,
            _ => FAST_FINEST_OCCUPANCY,
        };
        if occupancy < threshold {
            break;
        }
        chain.level(level + EVAL_LEVELS);
        let (cells, groups) = (chain.cached(level), chain.cached(level + EVAL_LEVELS));
        let out = evaluate(cells, groups, sigma);
        // Chain position -> its evaluation cell, and per evaluation cell its centroid and
        // [num, den, grad num, grad den].
        let group_of: Vec<u32> = groups
            .par_iter()
            .enumerate()
            .with_min_len(256)
            .flat_map_iter(|(g, a)| std::iter::repeat_n(g as u32, a.members().len()))
            .collect();
        let at: Vec<([f64; 3], [f64; 8])> = groups.iter().map(|a| a.c).zip(out).collect();
        aggregated.push(Aggregated { s, base, group_of, at });
        // Coarser levels of this chain are done with (finer scales use finer levels).
        chain.levels.truncate(level as usize + 1);
        exact -= 1;
    }
    let mut sums = if exact > 0 && single {
        full_sums_single(positions, curvature, &Kernel::truncated(eps, exact), eps)
    } else if exact > 0 {
        full_sums(positions, curvature, &Kernel::truncated(eps, exact))
    } else {
        vec![[0.0f64; 16]; positions.len()]
    };
    if aggregated.is_empty() {
        return sums;
    }
    // Every member v of evaluation cell a: sums_s(v) = sums_s(e_a) + grad . (v - e_a).
    let slot_of: Vec<Option<Vec<u32>>> =
        chains.par_iter().map(|c| c.as_ref().map(|c| c.slots(positions.len()))).collect();
    sums.par_iter_mut().enumerate().with_min_len(1024).for_each(|(v, row)| {
        for agg in &aggregated {
            let j = slot_of[agg.base].as_ref().expect("built")[v];
            if j == u32::MAX {
                continue;
            }
            let (c, o) = &agg.at[agg.group_of[j as usize] as usize];
            let p = positions[v];
            let d = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
            row[agg.s] = o[0] + ((o[2] * d[0] + o[3] * d[1]) + o[4] * d[2]);
            row[8 + agg.s] = o[1] + ((o[5] * d[0] + o[6] * d[1]) + o[7] * d[2]);
        }
    });
    sums
}

/// One aggregated scale `s`, evaluated over the cells of chain `base`.
struct Aggregated {
    s: usize,
    base: usize,
    /// Chain position -> evaluation cell.
    group_of: Vec<u32>,
    /// Per evaluation cell: its centroid and `[num, den, grad num, grad den]` there.
    at: Vec<([f64; 3], [f64; 8])>,
}

/// The chain of scale `s` (the index of its finest member: sigma halved while it stays a
/// scale, so 4 and 8 eps chain to 2 eps, 6 and 12 to 3, 10 to 5) and its level in it.
fn chain_base(s: usize) -> (usize, u32) {
    let (mut base, mut level) = (s, 0);
    while let Some(b) = SIGMA_MULTIPLES.iter().position(|&m| m == SIGMA_MULTIPLES[base] / 2.0) {
        base = b;
        level += 1;
    }
    (base, level)
}

/// The used vertices in Morton order of cells of side `h` (anchored at the used bounding
/// box minimum), with positions and curvature gathered in that order; level `k` cells
/// (side `2^k h`) are runs of equal `key >> 3k`, built on first use.
struct Chain {
    keys: Vec<u64>,
    /// Chain position -> vertex id.
    order: Vec<u32>,
    pos: Vec<[f64; 3]>,
    cur: Vec<f64>,
    levels: Vec<Option<Vec<Cell>>>,
}

impl Chain {
    fn new(positions: &[[f64; 3]], curvature: &[f64], h: f64) -> Option<Chain> {
        let used: Vec<u32> =
            (0..positions.len() as u32).filter(|&v| curvature[v as usize].is_finite()).collect();
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for &v in &used {
            for k in 0..3 {
                lo[k] = lo[k].min(positions[v as usize][k]);
                hi[k] = hi[k].max(positions[v as usize][k]);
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
        let mut keyed: Vec<(u64, u32)> =
            used.par_iter().with_min_len(4096).map(|&v| (key(positions[v as usize]), v)).collect();
        radix_sort(&mut keyed);
        let keys = keyed.iter().map(|e| e.0).collect();
        let order: Vec<u32> = keyed.iter().map(|e| e.1).collect();
        let pos = order.par_iter().with_min_len(4096).map(|&v| positions[v as usize]).collect();
        let cur = order.par_iter().with_min_len(4096).map(|&v| curvature[v as usize]).collect();
        Some(Chain { keys, order, pos, cur, levels: Vec::new() })
    }

    /// The cells of level `k`, built on first use.
    fn level(&mut self, k: u32) -> &[Cell] {
        let k = k as usize;
        if self.levels.len() <= k {
            self.levels.resize(k + 1, None);
        }
        if self.levels[k].is_none() {
            let shift = 3 * k as u32;
            let mut ranges = Vec::new();
            let mut a = 0;
            while a < self.keys.len() {
                let key = self.keys[a] >> shift;
                let mut b = a + 1;
                while b < self.keys.len() && self.keys[b] >> shift == key {
                    b += 1;
                }
                ranges.push(a..b);
                a = b;
            }
            let (pos, cur) = (&self.pos, &self.cur);
            self.levels[k] =
                Some(ranges.into_par_iter().with_min_len(256).map(|r| cell(pos, cur, r)).collect());
        }
        self.levels[k].as_deref().unwrap()
    }

    /// The cells of a level already built by [`Chain::level`].
    fn cached(&self, k: u32) -> &[Cell] {
        self.levels[k as usize].as_deref().expect("level built")
    }

    /// Vertex id -> chain position (`u32::MAX` for unused vertices), for `n` vertices.
    fn slots(&self, n: usize) -> Vec<u32> {
        let mut slot = vec![u32::MAX; n];
        for (j, &v) in self.order.iter().enumerate() {
            slot[v as usize] = j as u32;
        }
        slot
    }
}

/// Sorts by key, stably (LSD radix, 11-bit digits over the bits in use): entries listed
/// by vertex id come out ordered by (key, id).
fn radix_sort(keyed: &mut Vec<(u64, u32)>) {
    const BITS: u32 = 11;
    let used_bits = 64 - keyed.iter().fold(0u64, |m, e| m | e.0).leading_zeros();
    let mut tmp = vec![(0u64, 0u32); keyed.len()];
    let mut shift = 0;
    while shift < used_bits {
        let digit = |e: &(u64, u32)| ((e.0 >> shift) & ((1 << BITS) - 1)) as usize;
        let mut start = vec![0usize; (1 << BITS) + 1];
        for e in keyed.iter() {
            start[digit(e) + 1] += 1;
        }
        for d in 0..1 << BITS {
            start[d + 1] += start[d];
        }
        for e in keyed.iter() {
            let d = digit(e);
            tmp[start[d]] = *e;
            start[d] += 1;
        }
        std::mem::swap(keyed, &mut tmp);
        shift += BITS;
    }
}

/// One cell's aggregate (mesh axes). Symmetric 3x3 matrices as `[xx, yy, zz, xy, xz, yz]`.
#[derive(Clone)]
struct Cell {
    n: f64,
    c: [f64; 3],
    sc: f64,
    m1: [f64; 3],
    s: [f64; 6],
    /// `tr T`.
    trt: f64,
    /// The cell's vertices: chain positions `members[0]..members[1]`.
    members: [u32; 2],
}

impl Cell {
    fn members(&self) -> Range<usize> {
        self.members[0] as usize..self.members[1] as usize
    }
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

/// The aggregate of the vertices at chain positions `r`.
fn cell(pos: &[[f64; 3]], cur: &[f64], r: Range<usize>) -> Cell {
    let (ps, cs) = (&pos[r.clone()], &cur[r.clone()]);
    let n = ps.len() as f64;
    let (mut c, mut sc) = ([0.0; 3], 0.0);
    for (p, &cv) in ps.iter().zip(cs) {
        for k in 0..3 {
            c[k] += p[k];
        }
        sc += cv;
    }
    let c = c.map(|x| x / n);
    let (mut m1, mut s, mut trt) = ([0.0; 3], [0.0; 6], 0.0);
    for (p, &cv) in ps.iter().zip(cs) {
        let d = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
        let dd = [d[0] * d[0], d[1] * d[1], d[2] * d[2], d[0] * d[1], d[0] * d[2], d[1] * d[2]];
        for k in 0..3 {
            m1[k] += cv * d[k];
        }
        for k in 0..6 {
            s[k] += dd[k];
        }
        trt += cv * ((dd[0] + dd[1]) + dd[2]);
    }
    Cell { n, c, sc, m1, s, trt, members: [r.start as u32, r.end as u32] }
}

/// Lane sums in a fixed order, in f64.
#[inline(always)]
fn red16(a: [f32; LANES32]) -> f64 {
    let a = a.map(f64::from);
    let q = |i: usize| (a[i] + a[i + 1]) + (a[i + 2] + a[i + 3]);
    (q(0) + q(4)) + (q(8) + q(12))
}

/// Lanes of the f32 cell kernel.
const LANES32: usize = 16;

/// The source cells of one scale in structure-of-arrays form (f32, grid axes, lengths in
/// units of sigma, coordinates relative to `centre`), in the order of `grid` (over their
/// centroids), each array padded with `LANES32` zeros (`1 / n = 0`, so padded lanes stay
/// finite; they are masked).
struct Sources {
    grid: Grid,
    centre: [f64; 3],
    x: [Vec<f32>; 3],
    inv_n: Vec<f32>,
    /// `SC - tr T / 2` and `n - tr S / 2`.
    pn0: Vec<f32>,
    pd0: Vec<f32>,
    /// M1 and S in grid axes; the mean curvature `SC / n`, which stands in for T's
    /// shape in the second-order terms (`T ~ (SC / n) S`; its trace is exact in `pn0`).
    m1: [Vec<f32>; 3],
    s: [Vec<f32>; 6],
    cbar: Vec<f32>,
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
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for c in &centroids {
        for k in 0..3 {
            lo[k] = lo[k].min(c[k]);
            hi[k] = hi[k].max(c[k]);
        }
    }
    let grid = Grid::new(&centroids, &zeros, reach);
    let axes = grid.axes();
    let centre: [f64; 3] = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]));
    let (inv_s, inv_s2) = (1.0 / sigma, 1.0 / (sigma * sigma));
    // One row per cell in grid order (x[3], 1/n, pn0, pd0, m1[3], s[6], SC / n), then
    // the columns.
    let rows: Vec<[f32; 16]> = grid
        .order
        .par_iter()
        .with_min_len(1024)
        .map(|&i| {
            let b = &cells[i as usize];
            let sg = sym_to_grid(&b.s, axes);
            let mut r = [0.0f64; 16];
            for k in 0..3 {
                r[k] = (b.c[axes[k]] - centre[axes[k]]) * inv_s;
                r[6 + k] = b.m1[axes[k]] * inv_s;
            }
            r[3] = 1.0 / b.n;
            r[4] = b.sc - 0.5 * b.trt * inv_s2;
            r[5] = b.n - 0.5 * ((b.s[0] + b.s[1]) + b.s[2]) * inv_s2;
            for k in 0..6 {
                r[9 + k] = sg[k] * inv_s2;
            }
            r[15] = b.sc / b.n;
            r.map(|x| x as f32)
        })
        .collect();
    let mut cols: Vec<Vec<f32>> = (0..16)
        .into_par_iter()
        .map(|k| {
            let mut out: Vec<f32> = Vec::with_capacity(rows.len() + LANES32);
            out.extend(rows.iter().map(|r| r[k]));
            out.resize(rows.len() + LANES32, 0.0);
            out
        })
        .collect();
    let mut take = |k: usize| std::mem::take(&mut cols[k]);
    let x = std::array::from_fn(&mut take);
    let (inv_n, pn0, pd0) = (take(3), take(4), take(5));
    let m1 = std::array::from_fn(|k| take(6 + k));
    let s = std::array::from_fn(|k| take(9 + k));
    let cbar = take(15);
    Sources { grid, centre, x, inv_n, pn0, pd0, m1, s, cbar }
}

/// `[num, den, grad num, grad den]` (mesh axes) at the centroid of every evaluation cell
/// (`groups`), over the source `cells`, in group order.
fn evaluate(cells: &[Cell], groups: &[Cell], sigma: f64) -> Vec<[f64; 8]> {
    // Half the widest width of a pair (width^2 <= 12 (|S_b| / n_b + |S_a| / n_a), |.| the
    // Frobenius norm, which bounds the largest eigenvalue): source cells farther than
    // the radius plus that from an evaluation cell have f = 0 and are skipped.
    let frob = |b: &Cell| {
        let m = b.s;
        ((m[0] * m[0] + m[1] * m[1] + m[2] * m[2]) + 2.0 * (m[3] * m[3] + m[4] * m[4] + m[5] * m[5])).sqrt()
            / b.n
    };
    let fb = cells.iter().map(frob).fold(0.0, f64::max);
    // f > 0 where d2 < 4 + q |D| (units of sigma, q = sqrt(12 (fb + fa))).
    let reach_of = |fa: f64| {
        let q = (12.0 * (fb + fa)).sqrt() / sigma;
        0.5 * (q + (q * q + 16.0).sqrt()) * sigma * (1.0 + 1e-6)
    };
    let reach = reach_of(groups.iter().map(frob).fold(0.0, f64::max));
    let src = sources(cells, sigma, reach);
    let axes = src.grid.axes();
    let mut out: Vec<[f64; 8]> = groups
        .par_iter()
        .with_min_len(64)
        .map(|a| {
            let g = cell_sums(&src, a, sigma, reach_of(frob(a)));
            // Back to mesh axes and lengths (the gradients are per sigma).
            let mut o = [g[0], g[1], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
            for k in 0..3 {
                o[2 + axes[k]] = g[2 + k] / sigma;
                o[5 + axes[k]] = g[5 + k] / sigma;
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

/// `D^T M D` for a symmetric `M` stored as `[xx, yy, zz, xy, xz, yz]`.
#[inline(always)]
fn quad32(m: [f32; 6], d: [f32; 3]) -> f32 {
    (m[0] * d[0] * d[0] + m[1] * d[1] * d[1] + m[2] * d[2] * d[2])
        + 2.0 * ((m[3] * d[0] * d[1] + m[4] * d[0] * d[2]) + m[5] * d[1] * d[2])
}

/// `M D` for a symmetric `M`.
#[inline(always)]
fn mat_vec32(m: [f32; 6], d: [f32; 3]) -> [f32; 3] {
    [
        (m[0] * d[0] + m[3] * d[1]) + m[4] * d[2],
        (m[3] * d[0] + m[1] * d[1]) + m[5] * d[2],
        (m[4] * d[0] + m[5] * d[1]) + m[2] * d[2],
    ]
}

/// `exp(x)` in f32 for `x <= 0` (clamped at -80): Cody-Waite reduction to
/// `|r| <= ln 2 / 2`, Taylor to degree 7 (truncation < 5e-9 relative), `2^n` from bits.
/// Only `+ - *` and bit operations: every build gives the same bits.
#[inline(always)]
fn exp32(x: f32) -> f32 {
    const MAGIC: f32 = 12_582_912.0; // 1.5 * 2^23
    const LN2_HI: f32 = 0.693_359_4; // 0x3f318000, exact in 9 bits
    const LN2_LO: f32 = -2.121_944_4e-4;
    let x = if x < -80.0 { -80.0 } else { x };
    let t = x * std::f32::consts::LOG2_E + MAGIC;
    let n = t - MAGIC;
    let r = (x - n * LN2_HI) - n * LN2_LO;
    let mut p = 1.0 / 5040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    let ni = t.to_bits().wrapping_sub(MAGIC.to_bits());
    p * f32::from_bits(ni.wrapping_add(127) << 23)
}

/// `1 / sqrt(x)` for normal `x > 0`, to ~5e-6 relative: the bit-pattern estimate and two
/// Newton steps (only `+ - *` and bit operations, so every build gives the same bits;
/// cheaper than a vector square root and division).
#[inline(always)]
fn rsqrt32(x: f32) -> f32 {
    let mut y = f32::from_bits(0x5f37_5a86u32.wrapping_sub(x.to_bits() >> 1));
    let hx = 0.5 * x;
    y = y * (1.5 - hx * y * y);
    y * (1.5 - hx * y * y)
}

/// `[num, den, grad num, grad den]` (grid axes, gradients per sigma) at the centroid of
/// cell `a`: the sum over the source cells within reach, 16 f32 lanes at a time, in
/// units of sigma (lane order fixed, no FMA, so every build gives the same bits).
#[inline(always)]
fn cell_sums_portable(src: &Sources, a: &Cell, sigma: f64, reach: f64) -> [f64; 8] {
    let g = &src.grid;
    let ax = g.axes();
    let e = std::array::from_fn::<f32, 3, _>(|k| ((a.c[ax[k]] - src.centre[ax[k]]) / sigma) as f32);
    // The eval cell's spread, per vertex, in grid axes and units of sigma.
    let sa = sym_to_grid(&a.s, ax).map(|x| (x / (a.n * sigma * sigma)) as f32);
    let mut acc = [[0.0f32; LANES32]; 8];
    // The runs of Grid::for_each_neighbour_run, written out so that the loop body is
    // compiled with the caller's target features.
    let c = g.cell_coords(a.c);
    let eg = g.to_grid_axes(a.c);
    let span = |k: usize| c[k].saturating_sub(REACH)..=(c[k] + REACH).min(g.dims[k] - 1);
    let (lo2, hi2) = (c[2].saturating_sub(REACH), (c[2] + REACH).min(g.dims[2] - 1));
    for run in span(0)
        .flat_map(|c0| span(1).map(move |c1| (c0, c1)))
        .map(|(c0, c1)| g.trim(g.run(c0, c1, lo2, hi2), c0, c1, eg, reach))
    {
        let mut t = run.start;
        while t < run.end {
            let live = run.end - t;
            let lane = |v: &[f32]| -> [f32; LANES32] { v[t..t + LANES32].try_into().unwrap() };
            let xs: [[f32; LANES32]; 3] = std::array::from_fn(|k| lane(&src.x[k]));
            let (inv_n, pn0, pd0) = (lane(&src.inv_n), lane(&src.pn0), lane(&src.pd0));
            let m1: [[f32; LANES32]; 3] = std::array::from_fn(|k| lane(&src.m1[k]));
            let s: [[f32; LANES32]; 6] = std::array::from_fn(|k| lane(&src.s[k]));
            let cbar = lane(&src.cbar);
            for k in 0..LANES32 {
                let d = [xs[0][k] - e[0], xs[1][k] - e[1], xs[2][k] - e[2]];
                let d2 = (d[0] * d[0] + d[1] * d[1]) + d[2] * d[2];
                let sk = [s[0][k], s[1][k], s[2][k], s[3][k], s[4][k], s[5][k]];
                let dsd = quad32(sk, d);
                // Coverage of the radius 2, spread over both cells' widths along D,
                // linearised in d2 at the radius: R - |D| ~ (4 - d2) / 4 and width
                // sqrt(12 var) / |D| ~ sqrt(12 var) / 2, so ramp = 1/2 + (4 - d2) /
                // (2 sqrt(12 var)) (a step when both are single vertices); its derivative
                // / D w.r.t. e is 1 / sqrt(12 var) (branch-free selects).
                let var = dsd * inv_n[k] + quad32(sa, d);
                let wide = var > 1e-20;
                let isv = rsqrt32(12.0 * if wide { var } else { 1.0 });
                let ramp = 0.5 + (4.0 - d2) * (0.5 * isv);
                let fr = if ramp < 1.0 { ramp } else { 1.0 };
                let fr = if fr > 0.0 { fr } else { 0.0 };
                let slope = if ramp > 0.0 && ramp < 1.0 { isv } else { 0.0 };
                let step = if d2 < 4.0 { 1.0 } else { 0.0 };
                let f = if wide { fr } else { step };
                let df = if wide { slope } else { 0.0 };
                let f = if k < live { f } else { 0.0 };
                let df = if k < live { df } else { 0.0 };
                let w = exp32(-0.5 * d2);
                let dm = (d[0] * m1[0][k] + d[1] * m1[1][k]) + d[2] * m1[2][k];
                let pn = (pn0[k] - dm) + (0.5 * cbar[k]) * dsd;
                let pd = pd0[k] + 0.5 * dsd;
                let fw = f * w;
                let gw = fw + df * w;
                let sd = mat_vec32(sk, d);
                let td = sd.map(|x| cbar[k] * x);
                acc[0][k] += fw * pn;
                acc[1][k] += fw * pd;
                for j in 0..3 {
                    // d/de: w' = w D, f' = df D, (D.M1)' = -M1, (D^T T D)' = -2 T D.
                    acc[2 + j][k] += gw * d[j] * pn + fw * (m1[j][k] - td[j]);
                    acc[5 + j][k] += gw * d[j] * pd - fw * sd[j];
                }
            }
            t += LANES32;
        }
    }
    std::array::from_fn(|i| red16(acc[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A dense wavy sheet (spacing 0.5 eps) with smooth signed curvature-like values and a
    /// few unused vertices (the last one too): dense enough that every scale is aggregated.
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
                c.push(if v % 211 == 3 || v == n * n {
                    f64::NAN
                } else {
                    (9.0 * x).sin() + (7.0 * y).cos() * x
                });
            }
        }
        (p, c, 1.0 / 80.0)
    }

    #[test]
    fn aggregated_scales_are_close_to_exact_mode() {
        let (p, c, eps) = sheet();
        let exact = full_sums(&p, &c, &Kernel::new(eps));
        let fast = fast_sums(&p, &c, eps, false);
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
                // Measured: 0.2 % at 2 eps to 3.3 % at 12 eps.
                assert!(rel < 0.05, "scale {s}: {rel}");
            }
        }
        // Cells of sigma / 3 hold ~4 (sigma / eps)^2 / 9 vertices here: ~7 at 4 eps
        // (>= FAST_FINE_OCCUPANCY), ~1.8 at 2 eps (>= FAST_FINEST_OCCUPANCY): every scale
        // is aggregated (the mixed case is tests/fast.rs, nefertiti).
        assert_eq!(aggregated, 8, "{aggregated} scales aggregated");
        for v in (0..p.len()).filter(|&v| !c[v].is_finite()) {
            assert_eq!(fast[v], [0.0; 16]);
        }
    }

    #[test]
    fn fast_sums_do_not_depend_on_the_thread_count_or_the_simd_build() {
        let (p, c, eps) = sheet();
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| fast_sums(&p, &c, eps, false))
        };
        let bits = |x: &Vec<[f64; 16]>| x.iter().flat_map(|s| s.map(f64::to_bits)).collect::<Vec<_>>();
        let one = bits(&run(1));
        assert_eq!(one, bits(&run(2)));
        assert_eq!(one, bits(&run(3)));
        // Every SIMD build of the cell sums gives the portable bits (scale 8 eps).
        let (base, level) = chain_base(5);
        let sigma = SIGMA_MULTIPLES[5] * eps;
        let mut chain = Chain::new(&p, &c, FAST_CELL * SIGMA_MULTIPLES[base] * eps).unwrap();
        chain.level(level);
        chain.level(level + EVAL_LEVELS);
        let (cells, groups) = (chain.cached(level), chain.cached(level + EVAL_LEVELS));
        let reach = 2.5 * sigma;
        let src = sources(cells, sigma, reach);
        for a in groups.iter().step_by(7) {
            let portable = cell_sums_portable(&src, a, sigma, reach).map(f64::to_bits);
            assert_eq!(portable, cell_sums(&src, a, sigma, reach).map(f64::to_bits));
            #[cfg(target_arch = "x86_64")]
            {
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: checked just above.
                    let avx2 = unsafe { cell_sums_avx2(&src, a, sigma, reach) };
                    assert_eq!(portable, avx2.map(f64::to_bits));
                }
            }
        }
    }

    #[test]
    fn radix_sort_orders_by_key_then_id() {
        let mut s = 11u64;
        let mut keyed: Vec<(u64, u32)> = (0..5000u32)
            .map(|v| {
                s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
                ((s >> 40) % 3000, v)
            })
            .collect();
        let mut expected = keyed.clone();
        expected.sort_unstable();
        radix_sort(&mut keyed);
        assert_eq!(keyed, expected);
        let mut empty = Vec::new();
        radix_sort(&mut empty);
        assert!(empty.is_empty());
    }
}

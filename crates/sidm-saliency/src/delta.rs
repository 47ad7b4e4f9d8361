//! The delta update of the Gaussian sums (SPEC §3 sums kept current between the
//! checkpoints of SPEC §5): subtract what the dirty vertices contributed, add what they
//! contribute now.
//!
//! ```text
//! for each dirty d (old x_o, C_o, used_o; new x_n, C_n, used_n):
//!     used_o and used_n and x_o == x_n:  num-only source (x_o, a = C_n - C_o)
//!     otherwise:  used_o: full source (x_o, a = -C_o, b = -1)
//!                 used_n: full source (x_n, a =  C_n, b = +1)
//! sources are binned into the cells of the target grid (the current used vertices)
//! for each chunk of 8 sorted targets of one cell (rayon over layers; lanes = targets):
//!     for each source within REACH cells (columns trimmed to the chunk's box, fixed order):
//!         w_s = weights(|x - source|^2)                   (same kernel as the full pass)
//!         delta num_s += a w_s;  delta den_s += b w_s     (den only for full sources)
//! sums(x) += delta(x)                   for every used x that kept its position
//! sums(x)  = gather over the mesh       for x that moved or became used
//! sums(x)  = 0                          for x that became unused
//! ```
//!
//! A vertex that only changed curvature receives its own num-only source at distance 0
//! (weight exactly 1): that is its self-term change `C_n - C_o`. Each target's delta is
//! one sequential sum in a fixed order, so the result does not depend on the thread
//! count. Errors do not compound: each update adds rounding of the order of one ulp of
//! the sums (tests/sums.rs runs many successive updates against a full computation).

use crate::grid::{Grid, REACH};
use crate::kernel::{source_lanes, Acc, Kernel, LANES, PORTABLE_FUSED};
use crate::single::{Kernel32, Lanes32};
use rayon::prelude::*;

/// The dirty vertices as signed point sources.
#[derive(Default)]
pub(crate) struct Sources {
    /// Sources that change numerators and denominators: position, `a`, `b`.
    pub(crate) full: Vec<([f64; 3], f64, f64)>,
    /// Sources that change numerators only (the vertex kept its position): position, `a`.
    pub(crate) num: Vec<([f64; 3], f64)>,
}

impl Sources {
    pub(crate) fn len(&self) -> usize {
        self.full.len() + self.num.len()
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The non-zero deltas `(vertex, [delta num_0..7, delta den_0..7])`, one list per grid
/// layer, each in sorted (grid) order: only the targets within reach of a source are
/// written, so no dense buffer is filled, concatenated and filtered.
pub(crate) type LayerDeltas = Vec<Vec<(u32, [f64; 16])>>;

/// The deltas of every target of `grid` that one of `sources` reaches.
pub(crate) fn deltas(grid: &Grid, kern: &Kernel, sources: &Sources) -> LayerDeltas {
    let src = SourceGrids::new(grid, sources);
    (0..grid.dims[0]).into_par_iter().map(|l| layer_deltas(grid, kern, &src, l)).collect()
}

/// [`deltas`] in single precision (`single.rs`; eps the scale unit of `kern`).
pub(crate) fn deltas_single(grid: &Grid, kern: &Kernel, sources: &Sources, eps: f64) -> LayerDeltas {
    let src = SourceGrids::new(grid, sources);
    let single = SingleLanes {
        targets: Lanes32::new(grid, eps),
        full: Lanes32::new(&src.full, eps),
        num: Lanes32::new(&src.num, eps),
        full_b: src.full_b.iter().map(|&b| b as f32).collect(),
        kern: Kernel32::of(kern, eps),
    };
    (0..grid.dims[0]).into_par_iter().map(|l| layer_deltas32(grid, kern, &src, &single, l)).collect()
}

/// Appends the rows of sorted targets `t..t + live` that are not all zero, from lane-major
/// accumulators (`lanes[s][k]`).
#[inline(always)]
fn push_rows(
    grid: &Grid,
    out: &mut Vec<(u32, [f64; 16])>,
    t: usize,
    live: usize,
    lanes: &[[f64; LANES]; 16],
) {
    for (k, &v) in grid.order[t..t + live].iter().enumerate() {
        let row: [f64; 16] = std::array::from_fn(|s| lanes[s][k]);
        if row.iter().any(|&x| x != 0.0) {
            out.push((v, row));
        }
    }
}

struct SourceGrids {
    full: Grid,
    /// Denominator coefficients in `full`'s sorted order (padded).
    full_b: Vec<f64>,
    num: Grid,
}

impl SourceGrids {
    /// The sources binned into the cells of the target grid.
    fn new(grid: &Grid, sources: &Sources) -> SourceGrids {
        let full_pos: Vec<[f64; 3]> = sources.full.iter().map(|s| s.0).collect();
        let full_a: Vec<f64> = sources.full.iter().map(|s| s.1).collect();
        let full = grid.same_cells(&full_pos, &full_a);
        let mut full_b: Vec<f64> = full.order.iter().map(|&i| sources.full[i as usize].2).collect();
        full_b.resize(full.order.len() + LANES, 0.0);
        let num_pos: Vec<[f64; 3]> = sources.num.iter().map(|s| s.0).collect();
        let num_a: Vec<f64> = sources.num.iter().map(|s| s.1).collect();
        let num = grid.same_cells(&num_pos, &num_a);
        SourceGrids { full, full_b, num }
    }
}

/// The f32 lanes of the targets and both source grids (same origin and unit).
struct SingleLanes {
    targets: Lanes32,
    full: Lanes32,
    num: Lanes32,
    full_b: Vec<f32>,
    kern: Kernel32,
}

/// Which source grid a source comes from.
#[derive(Clone, Copy, PartialEq)]
enum Which {
    Full,
    Num,
}

fn layer_deltas(grid: &Grid, kern: &Kernel, src: &SourceGrids, layer: usize) -> Vec<(u32, [f64; 16])> {
    #[cfg(target_arch = "x86_64")]
    {
        if crate::kernel512::available() {
            // SAFETY: the CPU supports AVX-512F (checked just above).
            return unsafe { layer_deltas_avx512(grid, kern, src, layer) };
        }
        if crate::kernel256::available() {
            // SAFETY: the CPU supports AVX2 and FMA (checked just above).
            return unsafe { layer_deltas_avx2(grid, kern, src, layer) };
        }
    }
    layer_deltas_portable::<PORTABLE_FUSED>(grid, kern, src, layer)
}

/// The deltas of the targets of one layer with one ISA's kernel: for each chunk of
/// `LANES` sorted targets of a cell, `source` adds source `j` of a source grid (a full
/// source also to the denominators) to the chunk's accumulators from `zero` and says
/// whether it reached a lane; `lanes` turns them into `[sum][lane]` rows.
#[inline(always)]
fn layer_deltas_with<A>(
    grid: &Grid,
    kern: &Kernel,
    src: &SourceGrids,
    layer: usize,
    zero: impl Fn() -> A,
    mut source: impl FnMut(&mut A, usize, usize, Which, usize) -> bool,
    lanes: impl Fn(&A) -> [[f64; LANES]; 16],
) -> Vec<(u32, [f64; 16])> {
    let mut out = Vec::new();
    let reach = kern.reach();
    let d = grid.dims;
    let span = |c: usize, k: usize| c.saturating_sub(REACH)..=(c + REACH).min(d[k] - 1);
    for c1 in 0..d[1] {
        for c2 in 0..d[2] {
            let cell = grid.run(layer, c1, c2, c2);
            let (lo2, hi2) = (c2.saturating_sub(REACH), (c2 + REACH).min(d[2] - 1));
            let mut t = cell.start;
            while t < cell.end {
                let live = (cell.end - t).min(LANES);
                let (lo, hi) = chunk_box(grid, t, live);
                let mut acc = zero();
                let mut any = false;
                for c0 in span(layer, 0) {
                    for cc1 in span(c1, 1) {
                        let r = src.full.trim_box(src.full.run(c0, cc1, lo2, hi2), c0, cc1, lo, hi, reach);
                        for j in r {
                            any |= source(&mut acc, t, live, Which::Full, j);
                        }
                        let r = src.num.trim_box(src.num.run(c0, cc1, lo2, hi2), c0, cc1, lo, hi, reach);
                        for j in r {
                            any |= source(&mut acc, t, live, Which::Num, j);
                        }
                    }
                }
                if any {
                    push_rows(grid, &mut out, t, live, &lanes(&acc));
                }
                t += LANES;
            }
        }
    }
    out
}

/// `layer_deltas_portable` with the AVX-512 kernel (the fused portable kernel's bits).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn layer_deltas_avx512(grid: &Grid, kern: &Kernel, src: &SourceGrids, layer: usize) -> Vec<(u32, [f64; 16])> {
    use crate::kernel512::{d2_lanes, weights, zero_acc, Acc512};
    use std::arch::x86_64::*;
    let source = |acc: &mut Acc512, t: usize, live: usize, which: Which, j: usize| {
        let (sg, b) = match which {
            Which::Full => (&src.full, Some(src.full_b[j])),
            Which::Num => (&src.num, None),
        };
        let d2 = d2_lanes(grid, t, live, [sg.xs[j], sg.ys[j], sg.zs[j]]);
        let Some((w, _)) = weights(kern, [d2]) else { return false };
        // Every scale (skipped ones add exact zeros): the lanes stay in registers.
        let a = _mm512_set1_pd(sg.cs[j]);
        for s in 0..8 {
            acc[s] = _mm512_fmadd_pd(a, w[s][0], acc[s]);
        }
        if let Some(b) = b {
            let b = _mm512_set1_pd(b);
            for s in 0..8 {
                acc[8 + s] = _mm512_fmadd_pd(b, w[s][0], acc[8 + s]);
            }
        }
        true
    };
    let lanes = |acc: &Acc512| {
        let mut lanes = [[0.0f64; LANES]; 16];
        for (l, a) in lanes.iter_mut().zip(acc) {
            // SAFETY: `l` holds 8 f64.
            unsafe { _mm512_storeu_pd(l.as_mut_ptr(), *a) };
        }
        lanes
    };
    layer_deltas_with(grid, kern, src, layer, || zero_acc(), source, lanes)
}

/// `layer_deltas_portable` with the AVX2 kernel (the fused portable kernel's bits).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn layer_deltas_avx2(grid: &Grid, kern: &Kernel, src: &SourceGrids, layer: usize) -> Vec<(u32, [f64; 16])> {
    use crate::kernel256::{delta_source, zero_acc, Acc256};
    use std::arch::x86_64::*;
    let source = |acc: &mut Acc256, t: usize, live: usize, which: Which, j: usize| {
        let (sg, b) = match which {
            Which::Full => (&src.full, Some(src.full_b[j])),
            Which::Num => (&src.num, None),
        };
        delta_source(grid, kern, t, live, [sg.xs[j], sg.ys[j], sg.zs[j]], sg.cs[j], b, acc)
    };
    let lanes = |acc: &Acc256| {
        let mut lanes = [[0.0f64; LANES]; 16];
        for (l, a) in lanes.iter_mut().zip(acc) {
            // SAFETY: `l` holds 8 f64.
            unsafe {
                _mm256_storeu_pd(l.as_mut_ptr(), a[0]);
                _mm256_storeu_pd(l.as_mut_ptr().add(4), a[1]);
            }
        }
        lanes
    };
    layer_deltas_with(grid, kern, src, layer, || zero_acc(), source, lanes)
}

/// Bounding box (grid axes) of sorted targets `t..t + live`.
#[inline(always)]
fn chunk_box(grid: &Grid, t: usize, live: usize) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for k in 0..live {
        let p = [grid.xs[t + k], grid.ys[t + k], grid.zs[t + k]];
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    (lo, hi)
}

#[inline(always)]
fn layer_deltas_portable<const F: bool>(
    grid: &Grid,
    kern: &Kernel,
    src: &SourceGrids,
    layer: usize,
) -> Vec<(u32, [f64; 16])> {
    let source = |acc: &mut Acc, t: usize, live: usize, which: Which, j: usize| {
        let (sg, b) = match which {
            Which::Full => (&src.full, Some(src.full_b[j])),
            Which::Num => (&src.num, None),
        };
        source_lanes::<f64, F>(grid, kern, t, live, [sg.xs[j], sg.ys[j], sg.zs[j]], sg.cs[j], b, acc)
    };
    layer_deltas_with(grid, kern, src, layer, || [[0.0; LANES]; 16], source, |acc: &Acc| *acc)
}

/// [`layer_deltas`] in single precision.
fn layer_deltas32(
    grid: &Grid,
    kern: &Kernel,
    src: &SourceGrids,
    single: &SingleLanes,
    layer: usize,
) -> Vec<(u32, [f64; 16])> {
    #[cfg(target_arch = "x86_64")]
    {
        if crate::kernel256::available() {
            // SAFETY: the CPU supports AVX2 and FMA (checked just above).
            return unsafe { layer_deltas32_avx2(grid, kern, src, single, layer) };
        }
    }
    layer_deltas32_portable::<PORTABLE_FUSED>(grid, kern, src, single, layer)
}

/// Source `j` of a source grid as an f32 point source: position, `a`, `b` (full sources).
#[inline(always)]
fn source32(single: &SingleLanes, which: Which, j: usize) -> ([f32; 3], f32, Option<f32>) {
    let (l, b) = match which {
        Which::Full => (&single.full, Some(single.full_b[j])),
        Which::Num => (&single.num, None),
    };
    ([l.xs[j], l.ys[j], l.zs[j]], l.cs[j], b)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn layer_deltas32_avx2(
    grid: &Grid,
    kern: &Kernel,
    src: &SourceGrids,
    single: &SingleLanes,
    layer: usize,
) -> Vec<(u32, [f64; 16])> {
    use crate::single256::{lanes, source_lanes, zero_acc, Acc8};
    let source = |acc: &mut Acc8, t: usize, live: usize, which: Which, j: usize| {
        let (q, a, b) = source32(single, which, j);
        source_lanes(&single.targets, &single.kern, t, live, q, a, b, acc)
    };
    let rows = |acc: &Acc8| lanes(acc).map(|r| r.map(f64::from));
    layer_deltas_with(grid, kern, src, layer, || zero_acc(), source, rows)
}

#[inline(always)]
fn layer_deltas32_portable<const F: bool>(
    grid: &Grid,
    kern: &Kernel,
    src: &SourceGrids,
    single: &SingleLanes,
    layer: usize,
) -> Vec<(u32, [f64; 16])> {
    let source = |acc: &mut Acc<f32>, t: usize, live: usize, which: Which, j: usize| {
        let (q, a, b) = source32(single, which, j);
        source_lanes::<f32, F>(&single.targets, &single.kern, t, live, q, a, b, acc)
    };
    let rows = |acc: &Acc<f32>| acc.map(|r| r.map(f64::from));
    layer_deltas_with(grid, kern, src, layer, || [[0.0f32; LANES]; 16], source, rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn simd_deltas_match_the_portable_ones() {
        let mut s = 99u64;
        let mut next = || {
            s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let p: Vec<[f64; 3]> = (0..5000).map(|_| [next(), next(), 0.05 * next()]).collect();
        let c: Vec<f64> = (0..p.len()).map(|_| next() - 0.5).collect();
        let kern = Kernel::new(0.01);
        let grid = Grid::new(&p, &c, kern.reach());
        let mut sources = Sources::default();
        for v in (0..p.len()).step_by(13) {
            sources.num.push((p[v], next() - 0.5));
        }
        for v in (5..p.len()).step_by(41) {
            sources.full.push((p[v], -c[v], -1.0));
            sources.full.push(([p[v][0] + 0.003, p[v][1], p[v][2]], c[v], 1.0));
        }
        let src = SourceGrids::new(&grid, &sources);
        // Rows by vertex (absent rows are zero).
        let dense = |rows: &[(u32, [f64; 16])]| {
            let mut m = vec![[0.0f64; 16]; p.len()];
            rows.iter().for_each(|&(v, r)| m[v as usize] = r);
            m
        };
        let mut nonzero = 0;
        let bits = |m: &[[f64; 16]]| m.iter().flat_map(|r| r.map(f64::to_bits)).collect::<Vec<_>>();
        for layer in 0..grid.dims[0] {
            let rows = layer_deltas_portable::<true>(&grid, &kern, &src, layer);
            assert!(rows.iter().all(|(_, r)| r.iter().any(|&x| x != 0.0)), "a zero row was kept");
            nonzero += rows.len();
            let a = dense(&rows);
            // Without FMA: equal to rounding, against each sum's largest value in the layer
            // (deltas may cancel).
            let b = dense(&layer_deltas_portable::<false>(&grid, &kern, &src, layer));
            for s in 0..16 {
                let top = a.iter().fold(0.0f64, |m, r| m.max(r[s].abs()));
                for (x, y) in a.iter().zip(&b) {
                    assert!((x[s] - y[s]).abs() <= 1e-12 * top, "layer {layer} sum {s}");
                }
            }
            #[cfg(target_arch = "x86_64")]
            {
                if crate::kernel256::available() {
                    // SAFETY: checked just above.
                    let b = dense(&unsafe { layer_deltas_avx2(&grid, &kern, &src, layer) });
                    assert!(bits(&a) == bits(&b), "AVX2, layer {layer}");
                }
                if crate::kernel512::available() {
                    // Its own weight chain: equal to rounding.
                    // SAFETY: checked just above.
                    let b = dense(&unsafe { layer_deltas_avx512(&grid, &kern, &src, layer) });
                    for s in 0..16 {
                        let top = a.iter().fold(0.0f64, |m, r| m.max(r[s].abs()));
                        for (x, y) in a.iter().zip(&b) {
                            assert!((x[s] - y[s]).abs() <= 1e-12 * top, "AVX-512, layer {layer} sum {s}");
                        }
                    }
                }
            }
        }
        assert!(nonzero > p.len() / 2, "only {nonzero} targets received a delta");
        // Single precision: close to the f64 deltas, its AVX2 build the fused portable bits.
        let eps = 0.01 / 0.003 * 0.003;
        let single = SingleLanes {
            targets: Lanes32::new(&grid, eps),
            full: Lanes32::new(&src.full, eps),
            num: Lanes32::new(&src.num, eps),
            full_b: src.full_b.iter().map(|&b| b as f32).collect(),
            kern: Kernel32::of(&kern, eps),
        };
        let (mut close, mut total) = (0, 0);
        for layer in 0..grid.dims[0] {
            let a = dense(&layer_deltas_portable::<true>(&grid, &kern, &src, layer));
            let rows = layer_deltas32_portable::<true>(&grid, &kern, &src, &single, layer);
            let b = dense(&rows);
            for s in 0..16 {
                let top = a.iter().fold(0.0f64, |m, r| m.max(r[s].abs()));
                for (x, y) in a.iter().zip(&b) {
                    total += 1;
                    close += usize::from((x[s] - y[s]).abs() <= 1e-5 * top);
                }
            }
            #[cfg(target_arch = "x86_64")]
            {
                if crate::kernel256::available() {
                    // SAFETY: checked just above.
                    let simd = dense(&unsafe { layer_deltas32_avx2(&grid, &kern, &src, &single, layer) });
                    assert!(bits(&simd) == bits(&b), "f32 AVX2, layer {layer}");
                }
            }
        }
        // All but the rare pairs on a radius (f32 distances) within 1e-5 of the scale.
        assert!(close as f64 > 0.999 * total as f64, "{close} of {total}");
    }
}

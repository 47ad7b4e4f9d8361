//! The symmetric full pass of the Gaussian sums (SPEC §3): each unordered pair once.
//!
//! ```text
//! grid   := cells of side 24 eps / REACH over the used vertices, sorted by cell
//! for each layer L of cells (rayon, in waves; one task and one buffer per layer):
//!     buf_L := zero sums for the vertices of layers L ..= L + REACH, in blocks of
//!              8 sorted vertices x 16 sums (1 KB in f64, 64-byte aligned)
//!     for each vertex i of L, for each forward run of i (grid.forward_runs, trimmed):
//!         symmetric_run  (chunks aligned to 8 sorted vertices, lanes outside the run
//!                         masked; i-side into lanes, j-side into one block)
//!     buf_L[i] += lanes of i + the self term (C_i, 1)
//! sums(v) := sum over the buffers holding v, in layer order (own layer last), in f64;
//!            layers merged in parallel, then gathered back to vertex order
//! ```
//!
//! The same driver runs the f64 kernels (exact mode: `kernel.rs`, `kernel256.rs`,
//! `kernel512.rs`) and the f32 ones (`single.rs`, `single256.rs`; f32 buffers). Each
//! buffer is filled by one sequential loop and merged in a fixed order, so the sums are
//! bit-identical for any thread count.

use crate::grid::{Grid, MAX_RUNS, REACH};
use crate::kernel::{reduce, slab_index, symmetric_run, Acc, Kernel, Slab, BLOCK, LANES, PORTABLE_FUSED};
use crate::real::Real;
use crate::single::{Kernel32, Lanes32};
#[cfg(target_arch = "x86_64")]
use crate::{kernel256, kernel512, single256};
use rayon::prelude::*;
use std::ops::Range;

/// The exact sums (f64) of every vertex with kernel `kern` (fast mode passes a truncated
/// one); zeros for unused vertices.
pub(crate) fn full_sums(positions: &[[f64; 3]], curvature: &[f64], kern: &Kernel) -> Vec<[f64; 16]> {
    let grid = Grid::new(positions, curvature, kern.reach());
    let sorted = sorted_sums(&grid, |layer| layer_sums(&grid, kern, layer));
    to_vertex_order(&grid, positions.len(), sorted)
}

/// [`full_sums`] in single precision (`single.rs`).
pub(crate) fn full_sums_single(
    positions: &[[f64; 3]],
    curvature: &[f64],
    kern: &Kernel,
    eps: f64,
) -> Vec<[f64; 16]> {
    let grid = Grid::new(positions, curvature, kern.reach());
    let (lanes, kern32) = (Lanes32::new(&grid, eps), Kernel32::of(kern, eps));
    let sorted = sorted_sums(&grid, |layer| layer_sums32(&grid, &lanes, &kern32, kern.reach(), layer));
    to_vertex_order(&grid, positions.len(), sorted)
}

/// Target memory of the layer buffers computed together.
const WAVE_BYTES: usize = 64 << 20;

/// The slab buffer of one layer (see `kernel::Slab`) over sorted vertices
/// `start..start + len`, from block base `base = start` rounded down to `LANES`; the
/// blocks are 64-byte aligned, so the AVX-512 kernel's accesses are aligned.
pub(crate) struct LayerBuf<T = f64> {
    layer: usize,
    base: usize,
    pub(crate) start: usize,
    pub(crate) len: usize,
    /// The blocks start at `data[off]` (64-byte aligned).
    off: usize,
    data: Vec<T>,
}

impl<T: Real> LayerBuf<T> {
    /// The zero buffer of layer `layer`: its vertices and those of the next `REACH` layers.
    fn new(grid: &Grid, layer: usize) -> LayerBuf<T> {
        let own = grid.layer(layer);
        let last = (layer + REACH).min(grid.dims[0] - 1);
        let end = grid.layer(last).end;
        let base = own.start / LANES * LANES;
        let size = std::mem::size_of::<T>();
        let data = vec![T::default(); (end - base).div_ceil(LANES) * BLOCK + 64 / size];
        let off = (data.as_ptr() as usize).wrapping_neg() % 64 / size;
        LayerBuf { layer, base, start: own.start, len: end - own.start, off, data }
    }

    fn slab(&mut self) -> Slab<'_, T> {
        Slab { base: self.base, data: &mut self.data[self.off..] }
    }

    /// Entry `s` (numerators `0..8`, denominators `8..16`) of sorted vertex `t`.
    #[inline]
    pub(crate) fn at(&mut self, s: usize, t: usize) -> &mut T {
        &mut self.data[self.off + slab_index(self.base, s, t)]
    }

    /// The block holding sorted vertex `t` (`BLOCK` values: 16 rows of `LANES`).
    #[inline]
    fn block(&self, t: usize) -> &[T] {
        let k = self.off + slab_index(self.base, 0, t / LANES * LANES);
        &self.data[k..k + BLOCK]
    }
}

/// The sums of the grid's sorted vertices from the layer buffers `layer_sums(layer)`.
fn sorted_sums<T: Real>(grid: &Grid, layer_sums: impl Fn(usize) -> LayerBuf<T> + Sync) -> Vec<[f64; 16]> {
    let mut sorted = vec![[0.0f64; 16]; grid.len()];
    let layers = grid.dims[0];
    // Waves bound the memory to a few layer buffers; a wave's size does not change any
    // value (each sorted vertex receives at most REACH + 1 buffer contributions, added in
    // layer order).
    // A layer buffer spans REACH + 1 layers of 16-value rows: keep a wave near 64 MB.
    let per_layer = (REACH + 1) * 16 * std::mem::size_of::<T>() * grid.len().div_ceil(layers.max(1));
    let wave = (WAVE_BYTES / per_layer.max(1)).max(2 * rayon::current_num_threads()).max(4);
    let mut pending: Vec<LayerBuf<T>> = Vec::new();
    let (mut next, mut merged) = (0, 0);
    while next < layers {
        let end = (next + wave).min(layers);
        let bufs: Vec<LayerBuf<T>> = (next..end).into_par_iter().map(&layer_sums).collect();
        pending.extend(bufs);
        // Layers < end have received every contribution once buffers up to `end - 1` exist.
        let done_below = if end == layers { layers } else { end.saturating_sub(REACH) };
        merge_layers(grid, &pending, &mut sorted, merged..done_below);
        merged = merged.max(done_below);
        // A buffer reaches REACH layers past its own; drop those no later layer needs.
        pending.retain(|b| b.layer + REACH >= merged);
        next = end;
    }
    sorted
}

/// Back to vertex order: a parallel gather through the inverse of the sort.
fn to_vertex_order(grid: &Grid, n: usize, sorted: Vec<[f64; 16]>) -> Vec<[f64; 16]> {
    let mut rank = vec![u32::MAX; n];
    for (t, &v) in grid.order.iter().enumerate() {
        rank[v as usize] = t as u32;
    }
    rank.par_iter()
        .with_min_len(4096)
        .map(|&t| if t == u32::MAX { [0.0f64; 16] } else { sorted[t as usize] })
        .collect()
}

/// The sums of the sorted vertices of `layers`, each from the buffers that reach it
/// (its own layer's and the `REACH` before), added in layer order from 0 (the order fixes
/// the bits). Layers run in parallel; a vertex's entries are read block by block.
fn merge_layers<T: Real>(
    grid: &Grid,
    pending: &[LayerBuf<T>],
    sorted: &mut [[f64; 16]],
    layers: Range<usize>,
) {
    if layers.is_empty() {
        return;
    }
    // Disjoint row slices, one per layer.
    let mut parts: Vec<(usize, &mut [[f64; 16]])> = Vec::with_capacity(layers.len());
    let first = grid.layer(layers.start).start;
    let mut rest = &mut sorted[first..];
    let mut at = first;
    for m in layers {
        let r = grid.layer(m);
        let (own, tail) = std::mem::take(&mut rest).split_at_mut(r.end - at);
        parts.push((m, own));
        rest = tail;
        at = r.end;
    }
    parts.into_par_iter().for_each(|(m, rows)| {
        // The buffers spanning layer m (its own and the REACH before), in layer order.
        let r = grid.layer(m);
        let from: Vec<&LayerBuf<T>> =
            pending.iter().filter(|b| b.start <= r.start && r.end <= b.start + b.len).collect();
        let start = r.start;
        for (k, row) in rows.iter_mut().enumerate() {
            let t = start + k;
            let lane = t % LANES;
            *row = [0.0; 16];
            for b in &from {
                let blk = b.block(t);
                for (s, out) in row.iter_mut().enumerate() {
                    *out += blk[s * LANES + lane].into();
                }
            }
        }
    });
}

/// The symmetric pass of one layer with one ISA's kernel: `run(i, r, slab, acc)` adds the
/// pairs of vertex `i` with forward run `r` to the slab and to `i`'s accumulators (from
/// `zero`), which `reduce` sums in a fixed lane order; then the self term.
#[inline(always)]
fn layer_sums_with<A, T: Real>(
    grid: &Grid,
    reach: f64,
    layer: usize,
    zero: impl Fn() -> A,
    mut run: impl FnMut(usize, Range<usize>, &mut Slab<T>, &mut A),
    reduce: impl Fn(&A) -> [f64; 16],
) -> LayerBuf<T> {
    let mut buf = LayerBuf::new(grid, layer);
    let mut runs: [Range<usize>; MAX_RUNS] = std::array::from_fn(|_| 0..0);
    for c1 in 0..grid.dims[1] {
        for c2 in 0..grid.dims[2] {
            for i in grid.run(layer, c1, c2, c2) {
                let mut acc = zero();
                let n = grid.forward_runs(i, [layer, c1, c2], reach, &mut runs);
                let mut slab = buf.slab();
                for r in &runs[..n] {
                    run(i, r.clone(), &mut slab, &mut acc);
                }
                let lanes = reduce(&acc);
                let ci = grid.cs[i];
                for s in 0..8 {
                    *buf.at(s, i) += T::of(lanes[s] + ci);
                    *buf.at(8 + s, i) += T::of(lanes[8 + s] + 1.0);
                }
            }
        }
    }
    buf
}

pub(crate) fn layer_sums(grid: &Grid, kern: &Kernel, layer: usize) -> LayerBuf {
    #[cfg(target_arch = "x86_64")]
    {
        if kernel512::available() {
            // SAFETY: the CPU supports AVX-512F (checked just above).
            return unsafe { layer_sums_avx512(grid, kern, layer) };
        }
        if kernel256::available() {
            // SAFETY: the CPU supports AVX2 and FMA (checked just above).
            return unsafe { layer_sums_avx2(grid, kern, layer) };
        }
    }
    layer_sums_portable::<PORTABLE_FUSED>(grid, kern, layer)
}

/// The symmetric pass of one layer with the AVX-512 kernel (its own weight chain: equal
/// to the portable kernel's sums to rounding).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
pub(crate) fn layer_sums_avx512(grid: &Grid, kern: &Kernel, layer: usize) -> LayerBuf {
    let run = |i, r, slab: &mut Slab, acc: &mut _| kernel512::symmetric_run(grid, kern, i, r, slab, acc);
    layer_sums_with(grid, kern.reach(), layer, || kernel512::zero_acc(), run, |a| kernel512::reduce512(a))
}

/// The symmetric pass of one layer with the AVX2 kernel (the fused portable kernel's
/// bits).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
pub(crate) fn layer_sums_avx2(grid: &Grid, kern: &Kernel, layer: usize) -> LayerBuf {
    let run = |i, r, slab: &mut Slab, acc: &mut _| kernel256::symmetric_run(grid, kern, i, r, slab, acc);
    layer_sums_with(grid, kern.reach(), layer, || kernel256::zero_acc(), run, |a| kernel256::reduce256(a))
}

#[inline(always)]
pub(crate) fn layer_sums_portable<const F: bool>(grid: &Grid, kern: &Kernel, layer: usize) -> LayerBuf {
    let run = |i, r, slab: &mut Slab, acc: &mut Acc| symmetric_run::<f64, F>(grid, kern, i, r, slab, acc);
    layer_sums_with(grid, kern.reach(), layer, || [[0.0; LANES]; 16], run, reduce)
}

/// [`layer_sums`] in single precision (runs trimmed to `reach`, the f64 kernel's).
pub(crate) fn layer_sums32(
    grid: &Grid,
    lanes: &Lanes32,
    kern: &Kernel32,
    reach: f64,
    layer: usize,
) -> LayerBuf<f32> {
    #[cfg(target_arch = "x86_64")]
    {
        if kernel256::available() {
            // SAFETY: the CPU supports AVX2 and FMA (checked just above).
            return unsafe { layer_sums32_avx2(grid, lanes, kern, reach, layer) };
        }
    }
    layer_sums32_portable::<PORTABLE_FUSED>(grid, lanes, kern, reach, layer)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
pub(crate) fn layer_sums32_avx2(
    grid: &Grid,
    lanes: &Lanes32,
    kern: &Kernel32,
    reach: f64,
    layer: usize,
) -> LayerBuf<f32> {
    let run =
        |i, r, slab: &mut Slab<f32>, acc: &mut _| single256::symmetric_run(lanes, kern, i, r, slab, acc);
    layer_sums_with(grid, reach, layer, || single256::zero_acc(), run, |a| single256::reduce(a))
}

#[inline(always)]
pub(crate) fn layer_sums32_portable<const F: bool>(
    grid: &Grid,
    lanes: &Lanes32,
    kern: &Kernel32,
    reach: f64,
    layer: usize,
) -> LayerBuf<f32> {
    let run = |i, r, slab: &mut Slab<f32>, acc: &mut Acc<f32>| {
        symmetric_run::<f32, F>(lanes, kern, i, r, slab, acc)
    };
    layer_sums_with(grid, reach, layer, || [[0.0; LANES]; 16], run, reduce)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic cloud on a wavy sheet with signed curvature-like values.
    fn cloud(n: usize) -> (Vec<[f64; 3]>, Vec<f64>) {
        let mut s = 12345u64;
        let mut next = || {
            s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let p: Vec<[f64; 3]> = (0..n)
            .map(|_| {
                let (x, y) = (next(), next());
                [x, y, 0.1 * (7.0 * x).sin() * (5.0 * y).cos() + 0.01 * next()]
            })
            .collect();
        let c = (0..n).map(|i| if i % 97 == 5 { f64::NAN } else { next() - 0.4 }).collect();
        (p, c)
    }

    /// `|a - b|` against `tol` times the scale of sums row `s`: the denominator itself, or
    /// for a numerator its denominator times `cmax` (numerators may cancel).
    fn close(a: &[f64; 16], b: &[f64; 16], cmax: f64, tol: f64) -> bool {
        (0..16).all(|s| {
            let scale = if s < 8 { b[8 + s].abs() * cmax } else { b[s].abs() };
            (a[s] - b[s]).abs() <= tol * scale.max(1e-300)
        })
    }

    #[test]
    fn simd_kernels_give_the_fused_portable_bits() {
        let (p, c) = cloud(6000);
        let cmax = c.iter().filter(|x| x.is_finite()).fold(0.0f64, |m, x| m.max(x.abs()));
        let bits = |rows: &[[f64; 16]]| rows.iter().flat_map(|r| r.map(f64::to_bits)).collect::<Vec<_>>();
        // The full kernel and the fast mode's truncated ones (short chain).
        for kern in [Kernel::new(0.01), Kernel::truncated(0.01, 3), Kernel::truncated(0.01, 5)] {
            let grid = Grid::new(&p, &c, kern.reach());
            let mut nonzero = 0;
            for layer in 0..grid.dims[0] {
                let rows = |mut b: LayerBuf| -> Vec<[f64; 16]> {
                    (b.start..b.start + b.len).map(|t| std::array::from_fn(|s| *b.at(s, t))).collect()
                };
                let fused = rows(layer_sums_portable::<true>(&grid, &kern, layer));
                nonzero += fused.iter().filter(|r| r[15] != 0.0).count();
                // Without FMA: equal to rounding.
                let split = rows(layer_sums_portable::<false>(&grid, &kern, layer));
                for (t, (x, y)) in split.iter().zip(&fused).enumerate() {
                    assert!(close(x, y, cmax, 1e-13), "{} scales, layer {layer}, +{t}", kern.scales);
                }
                #[cfg(target_arch = "x86_64")]
                {
                    if kernel256::available() {
                        // SAFETY: checked just above.
                        let avx2 = rows(unsafe { layer_sums_avx2(&grid, &kern, layer) });
                        assert!(bits(&avx2) == bits(&fused), "AVX2, {} scales, layer {layer}", kern.scales);
                    }
                    if kernel512::available() {
                        // SAFETY: checked just above.
                        let avx512 = rows(unsafe { layer_sums_avx512(&grid, &kern, layer) });
                        assert!(
                            bits(&avx512) == bits(&fused),
                            "AVX-512, {} scales, layer {layer}",
                            kern.scales
                        );
                    }
                }
            }
            assert!(nonzero > p.len() / 2, "{} scales: {nonzero} rows", kern.scales);
        }
        let kern = Kernel::new(0.01);
        let grid = Grid::new(&p, &c, kern.reach());
        for v in (0..p.len()).step_by(37) {
            let fused = crate::gather::gather_sums_portable::<true>(&grid, &kern, p[v]);
            let split = crate::gather::gather_sums_portable::<false>(&grid, &kern, p[v]);
            assert!(close(&split, &fused, cmax, 1e-13), "vertex {v}");
            let dispatched = crate::gather::gather_sums(&grid, &kern, p[v]);
            #[cfg(target_arch = "x86_64")]
            let (avx2, avx512) = (kernel256::available(), kernel512::available());
            #[cfg(not(target_arch = "x86_64"))]
            let (avx2, avx512) = (false, false);
            if avx512 {
                assert!(close(&dispatched, &fused, cmax, 1e-13), "vertex {v}");
            } else if PORTABLE_FUSED || avx2 {
                assert_eq!(dispatched.map(f64::to_bits), fused.map(f64::to_bits), "vertex {v}");
            }
        }
    }

    #[test]
    fn single_precision_is_close_and_its_simd_build_gives_the_fused_portable_bits() {
        let (p, c) = cloud(6000);
        let cmax = c.iter().filter(|x| x.is_finite()).fold(0.0f64, |m, x| m.max(x.abs()));
        let eps = 0.01;
        for kern in [Kernel::new(eps), Kernel::truncated(eps, 3), Kernel::truncated(eps, 5)] {
            let exact = full_sums(&p, &c, &kern);
            let single = full_sums_single(&p, &c, &kern, eps);
            let mut errs: Vec<f64> = exact
                .iter()
                .zip(&single)
                .filter(|(e, _)| e[15] != 0.0)
                .map(|(e, s)| {
                    (0..16).fold(0.0f64, |m, k| {
                        let scale = if k < 8 { e[8 + k] * cmax } else { e[k] };
                        m.max((e[k] - s[k]).abs() / scale.max(1e-300))
                    })
                })
                .collect();
            errs.sort_by(f64::total_cmp);
            let q = |f: f64| errs[((errs.len() - 1) as f64 * f) as usize];
            eprintln!(
                "{} scales: single vs exact relative median {:e}, 99 % {:e}, 99.9 % {:e}, max {:e}",
                kern.scales,
                q(0.5),
                q(0.99),
                q(0.999),
                q(1.0)
            );
            // A pair within ~1e-6 of a radius may fall on the other side (a jump of
            // exp(-2) in one weight): rare, so bounded by the quantiles.
            assert!(q(0.99) < 1e-5 && q(1.0) < 0.05, "{} scales", kern.scales);
            let grid = Grid::new(&p, &c, kern.reach());
            let (lanes, k32) = (Lanes32::new(&grid, eps), Kernel32::of(&kern, eps));
            let bits = |mut b: LayerBuf<f32>| -> Vec<u32> {
                (b.start..b.start + b.len)
                    .flat_map(|t| (0..16).map(move |s| (t, s)))
                    .map(|(t, s)| b.at(s, t).to_bits())
                    .collect()
            };
            for layer in 0..grid.dims[0] {
                let fused = bits(layer_sums32_portable::<true>(&grid, &lanes, &k32, kern.reach(), layer));
                #[cfg(target_arch = "x86_64")]
                {
                    if kernel256::available() {
                        // SAFETY: checked just above.
                        let avx2 =
                            bits(unsafe { layer_sums32_avx2(&grid, &lanes, &k32, kern.reach(), layer) });
                        assert!(avx2 == fused, "f32 AVX2, {} scales, layer {layer}", kern.scales);
                    }
                }
                let _ = fused;
            }
        }
    }
}

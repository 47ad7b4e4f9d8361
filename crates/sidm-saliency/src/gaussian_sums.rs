//! The per-vertex truncated Gaussian sums of SPEC §3, as updatable state.
//!
//! For every used vertex v and scale s (sigma_s = `SIGMA_MULTIPLES[s]` eps):
//! `num_s(v) = sum_{|x-v| < 2 sigma_s} C(x) w_s`, `den_s(v) = sum w_s` (v included), and
//! `G(v, sigma_s) = num_s / den_s`.
//!
//! Full computation (symmetric, each unordered pair once):
//!
//! ```text
//! grid   := cells of side 24 eps / REACH over the used vertices, sorted by cell
//! for each layer L of cells (rayon, in waves; one task and one buffer per layer):
//!     buf_L := zero sums for the vertices of layers L ..= L + REACH, in blocks of
//!              8 sorted vertices x 16 sums (1 KB, 64-byte aligned)
//!     for each vertex i of L, for each forward run of i (grid.forward_runs, trimmed):
//!         kernel::symmetric_run  (chunks aligned to 8 sorted vertices, lanes outside the
//!                                 run masked; i-side into lanes, j-side into one block)
//!     buf_L[i] += lanes of i + the self term (C_i, 1)
//! sums(v) := sum over the buffers holding v, in layer order (own layer last);
//!            layers merged in parallel, then gathered back to vertex order
//! ```
//!
//! Each buffer is filled by one sequential loop and merged in a fixed order, so the sums
//! are bit-identical for any thread count.
//!
//! Update ([`GaussianSums::update`]), a delta (`delta.rs`):
//!
//! ```text
//! for each dirty d: kept position, both used   -> num-only source (x, C_new - C_old)
//!                   otherwise                  -> full sources (x_old, -C_old, -1) if
//!                                                 used before, (x_new, C_new, +1) if now
//! work := full + 0.7 num-only + regathers;  work > n_used / 2  -> full computation
//! sums(x) += delta(x) for every used x   (gathered from the sources, fixed order)
//! sums(x)  = gather(x) for x that moved or became used;  0 for x that became unused
//! ```
//!
//! Each target's delta is one sequential sum, so the update is bit-identical for any
//! thread count; errors do not compound beyond ~1 ulp of the sums per update (tested
//! over 40 successive updates).

use crate::delta::{deltas, LayerDeltas, Sources};
use crate::fast::fast_sums;
use crate::grid::{Grid, MAX_RUNS, REACH};
use crate::kernel::{gather_run, reduce, symmetric_run, Acc, Kernel, Slab, BLOCK, LANES, PORTABLE_FUSED};
#[cfg(target_arch = "x86_64")]
use crate::{kernel256, kernel512};
use crate::{SaliencyError, SaliencyMode};
use rayon::prelude::*;
use std::ops::Range;

/// Per-vertex Gaussian numerators and denominators for the eight scales, with the
/// positions and curvatures they were computed from.
#[derive(Debug, Clone)]
pub struct GaussianSums {
    eps: f64,
    mode: SaliencyMode,
    positions: Vec<[f64; 3]>,
    curvature: Vec<f64>,
    /// `[num_0..num_7, den_0..den_7]` per vertex; zeros for unused vertices.
    sums: Vec<[f64; 16]>,
}

/// A prepared update ([`GaussianSums::prepare`]): the new positions and curvature and
/// either the full sums or what changes in the last ones.
#[derive(Debug, Clone)]
pub struct SumsUpdate {
    positions: Vec<[f64; 3]>,
    curvature: Vec<f64>,
    work: Work,
}

#[derive(Debug, Clone)]
enum Work {
    Full(Vec<[f64; 16]>),
    /// Rows to zero; deltas by vertex, per grid layer in sorted (grid) order; regathered
    /// rows.
    Partial {
        cleared: Vec<u32>,
        delta: LayerDeltas,
        regathered: Vec<(u32, [f64; 16])>,
        sources: usize,
    },
}

impl SumsUpdate {
    /// True when the update recomputes everything (it needs no last sums).
    pub fn is_full(&self) -> bool {
        matches!(self.work, Work::Full(_))
    }
}

/// What [`GaussianSums::update`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UpdateKind {
    /// A delta update (see `delta.rs`): `sources` signed point sources (the dirty
    /// vertices' old and new states), `adjusted` vertices received a delta, `recomputed`
    /// vertices (moved or newly used) were gathered from scratch.
    Partial { recomputed: usize, adjusted: usize, sources: usize },
    /// The affected set was large: everything was recomputed.
    Full,
}

impl GaussianSums {
    /// Computes the sums over the vertices with finite `curvature` (SPEC §1: `NaN` marks
    /// an unused vertex). `eps` is `0.003 * diag` of the *source* mesh.
    pub fn compute(positions: &[[f64; 3]], curvature: &[f64], eps: f64) -> Result<Self, SaliencyError> {
        Self::compute_with(positions, curvature, eps, SaliencyMode::Exact)
    }

    /// [`GaussianSums::compute`] in the given mode ([`SaliencyMode::Fast`] aggregates the
    /// neighbours into cells, see `fast.rs`).
    pub fn compute_with(
        positions: &[[f64; 3]],
        curvature: &[f64],
        eps: f64,
        mode: SaliencyMode,
    ) -> Result<Self, SaliencyError> {
        check(positions, curvature, eps)?;
        let mut state = GaussianSums {
            eps,
            mode,
            positions: positions.to_vec(),
            curvature: curvature.to_vec(),
            sums: Vec::new(),
        };
        state.sums = state.full(positions, curvature);
        Ok(state)
    }

    /// Brings the sums up to date with new `positions` and `curvature` (same length as
    /// before, same vertex numbering), where only the vertices in `dirty` changed: moved,
    /// became unused (`NaN` curvature), became used, or got a new curvature. Vertices not
    /// listed must be unchanged (checked in debug builds).
    ///
    /// In [`SaliencyMode::Fast`] every update is a full (fast) recomputation.
    ///
    /// The same as [`GaussianSums::prepare`] from this state's positions and curvature
    /// followed by [`GaussianSums::apply`].
    pub fn update(
        &mut self,
        positions: &[[f64; 3]],
        curvature: &[f64],
        dirty: &[u32],
    ) -> Result<UpdateKind, SaliencyError> {
        let u = GaussianSums::prepare(
            &self.positions,
            &self.curvature,
            self.eps,
            self.mode,
            positions,
            curvature,
            dirty,
        )?;
        Ok(self.apply(u))
    }

    /// The expensive part of an update from the state `(last_positions, last_curvature)`
    /// (the arrays a [`GaussianSums`] holds) to `(positions, curvature)`: the full
    /// recomputation, or the deltas and regathers, which need neither the last sums nor the
    /// state that holds them. [`GaussianSums::apply`] on the state with the last positions
    /// and curvature finishes it (cheap).
    pub fn prepare(
        last_positions: &[[f64; 3]],
        last_curvature: &[f64],
        eps: f64,
        mode: SaliencyMode,
        positions: &[[f64; 3]],
        curvature: &[f64],
        dirty: &[u32],
    ) -> Result<SumsUpdate, SaliencyError> {
        check(positions, curvature, eps)?;
        if positions.len() != last_positions.len() || last_curvature.len() != last_positions.len() {
            return Err(SaliencyError::LengthMismatch {
                what: "positions",
                got: positions.len(),
                expected: last_positions.len(),
            });
        }
        if let Some(&v) = dirty.iter().find(|&&v| v as usize >= positions.len()) {
            return Err(SaliencyError::LengthMismatch {
                what: "dirty vertex index",
                got: v as usize,
                expected: positions.len(),
            });
        }
        #[cfg(debug_assertions)]
        {
            let mut is_dirty = vec![false; positions.len()];
            dirty.iter().for_each(|&v| is_dirty[v as usize] = true);
            for v in 0..positions.len() {
                if !is_dirty[v] {
                    debug_assert_eq!(positions[v], last_positions[v], "vertex {v} moved but is not dirty");
                    debug_assert!(
                        curvature[v].to_bits() == last_curvature[v].to_bits(),
                        "vertex {v} changed curvature but is not dirty"
                    );
                }
            }
        }
        let fresh =
            |work: Work| SumsUpdate { positions: positions.to_vec(), curvature: curvature.to_vec(), work };
        let full = || match mode {
            SaliencyMode::Exact => full_sums(positions, curvature, eps),
            SaliencyMode::Fast => fast_sums(positions, curvature, eps),
        };
        if mode == SaliencyMode::Fast {
            return Ok(fresh(Work::Full(full())));
        }
        let kern = Kernel::new(eps);
        let used = curvature.iter().filter(|c| c.is_finite()).count();
        // Classify the dirty vertices (SPEC §3 sums, delta form; see delta.rs).
        let bits = |p: [f64; 3]| p.map(f64::to_bits);
        let mut seen = vec![false; positions.len()];
        let mut sources = Sources::default();
        let mut regather: Vec<u32> = Vec::new();
        let mut cleared: Vec<u32> = Vec::new();
        for &d in dirty {
            let v = d as usize;
            if std::mem::replace(&mut seen[v], true) {
                continue;
            }
            let (po, co, pn, cn) = (last_positions[v], last_curvature[v], positions[v], curvature[v]);
            let (was, is) = (co.is_finite(), cn.is_finite());
            let moved = bits(po) != bits(pn);
            if was && is && !moved {
                if co.to_bits() != cn.to_bits() {
                    sources.num.push((pn, cn - co));
                }
            } else {
                if was {
                    sources.full.push((po, -co, -1.0));
                }
                if is {
                    sources.full.push((pn, cn, 1.0));
                }
            }
            if !is {
                cleared.push(d);
            } else if !was || moved {
                regather.push(d);
            }
        }
        // Cost model in units of one full source's pair evaluations (see DELTA_LIMIT). A
        // listed vertex counts at least as a num-only source (the contract is by the size
        // of the dirty list).
        let listed = seen.iter().filter(|&&s| s).count() as f64;
        let work =
            (sources.full.len() as f64 + NUM_ONLY_COST * sources.num.len() as f64 + regather.len() as f64)
                .max(NUM_ONLY_COST * listed);
        if work > DELTA_LIMIT * used as f64 {
            return Ok(fresh(Work::Full(full())));
        }
        if used == 0 || (sources.is_empty() && regather.is_empty()) {
            return Ok(fresh(Work::Partial {
                cleared,
                delta: Vec::new(),
                regathered: Vec::new(),
                sources: 0,
            }));
        }
        let grid = Grid::new(positions, curvature, kern.reach());
        let delta = if sources.is_empty() { Vec::new() } else { deltas(&grid, &kern, &sources) };
        let fresh_rows: Vec<[f64; 16]> = regather
            .par_iter()
            .with_min_len(16)
            .map(|&v| gather_sums(&grid, &kern, positions[v as usize]))
            .collect();
        let regathered = regather.into_iter().zip(fresh_rows).collect();
        Ok(fresh(Work::Partial { cleared, delta, regathered, sources: sources.len() }))
    }

    /// Finishes a [`GaussianSums::prepare`]d update on the state it was prepared from
    /// (same positions and curvature; checked by length only): zero the cleared rows, add
    /// the deltas in sorted order, write the regathered rows. Bit for bit what
    /// [`GaussianSums::update`] gives.
    pub fn apply(&mut self, u: SumsUpdate) -> UpdateKind {
        debug_assert!(u.is_full() || u.positions.len() == self.positions.len(), "an update of another state");
        self.positions = u.positions;
        self.curvature = u.curvature;
        match u.work {
            Work::Full(sums) => {
                self.sums = sums;
                UpdateKind::Full
            }
            Work::Partial { cleared, delta, regathered, sources } => {
                for &v in &cleared {
                    self.sums[v as usize] = [0.0; 16];
                }
                let adjusted = delta.iter().map(Vec::len).sum();
                for (v, dv) in delta.into_iter().flatten() {
                    for (r, x) in self.sums[v as usize].iter_mut().zip(dv) {
                        *r += x;
                    }
                }
                let recomputed = regathered.len();
                for (v, row) in regathered {
                    self.sums[v as usize] = row;
                }
                UpdateKind::Partial { recomputed, adjusted, sources }
            }
        }
    }

    /// A state with no vertices: [`GaussianSums::prepare`]d updates need the last sums
    /// only when partial, so this is where a full one can be applied.
    pub fn empty(eps: f64, mode: SaliencyMode) -> Self {
        GaussianSums { eps, mode, positions: Vec::new(), curvature: Vec::new(), sums: Vec::new() }
    }

    fn full(&self, positions: &[[f64; 3]], curvature: &[f64]) -> Vec<[f64; 16]> {
        match self.mode {
            SaliencyMode::Exact => full_sums(positions, curvature, self.eps),
            SaliencyMode::Fast => fast_sums(positions, curvature, self.eps),
        }
    }

    /// The vertices whose position or curvature differs (bitwise) from the state's: the
    /// dirty set for [`GaussianSums::update`] when the caller recomputed the curvature of
    /// the whole mesh (cheap: O(n)) instead of tracking the touched 1-rings.
    pub fn changed(&self, positions: &[[f64; 3]], curvature: &[f64]) -> Vec<u32> {
        changed_vertices(&self.positions, &self.curvature, positions, curvature)
    }

    /// The mode the sums are computed in.
    pub fn mode(&self) -> SaliencyMode {
        self.mode
    }

    /// The scale unit eps the sums were computed with.
    pub fn eps(&self) -> f64 {
        self.eps
    }

    /// Number of vertices (used or not).
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True when there are no vertices.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// The positions the sums were computed from.
    pub fn positions(&self) -> &[[f64; 3]] {
        &self.positions
    }

    /// The curvature the sums were computed from (`NaN` = unused vertex).
    pub fn curvature(&self) -> &[f64] {
        &self.curvature
    }

    /// `[num_0..num_7, den_0..den_7]` of vertex `v` (zeros for an unused vertex).
    pub fn sums(&self, v: usize) -> [f64; 16] {
        self.sums[v]
    }

    /// `G(v, sigma_s) = num_s / den_s` for every vertex, `NaN` rows for unused vertices.
    pub fn gaussians(&self) -> Vec<[f64; 8]> {
        self.sums
            .par_iter()
            .with_min_len(4096)
            .zip(&self.curvature)
            .map(
                |(s, c)| {
                    if c.is_finite() {
                        std::array::from_fn(|k| s[k] / s[8 + k])
                    } else {
                        [f64::NAN; 8]
                    }
                },
            )
            .collect()
    }
}

fn check(positions: &[[f64; 3]], curvature: &[f64], eps: f64) -> Result<(), SaliencyError> {
    if !(eps.is_finite() && eps > 0.0) {
        return Err(SaliencyError::InvalidDiagonal { diagonal: eps / 0.003 });
    }
    if curvature.len() != positions.len() {
        return Err(SaliencyError::LengthMismatch {
            what: "curvature",
            got: curvature.len(),
            expected: positions.len(),
        });
    }
    Ok(())
}

/// The vertices whose position or curvature differs (bitwise) between two states of the
/// same vertex numbering (over the common length), ascending.
pub fn changed_vertices(
    last_positions: &[[f64; 3]],
    last_curvature: &[f64],
    positions: &[[f64; 3]],
    curvature: &[f64],
) -> Vec<u32> {
    let bits = |p: [f64; 3]| p.map(f64::to_bits);
    let n = last_positions.len().min(last_curvature.len()).min(positions.len()).min(curvature.len());
    (0..n)
        .into_par_iter()
        .with_min_len(4096)
        .filter(|&v| {
            bits(positions[v]) != bits(last_positions[v])
                || curvature[v].to_bits() != last_curvature[v].to_bits()
        })
        .map(|v| v as u32)
        .collect()
}

/// One-sided sums at point `p` over all used vertices of `grid` (p itself included if it
/// is one of them).
pub(crate) fn gather_sums(grid: &Grid, kern: &Kernel, p: [f64; 3]) -> [f64; 16] {
    #[cfg(target_arch = "x86_64")]
    {
        if kernel512::available() {
            // SAFETY: the CPU supports AVX-512F (checked just above).
            return unsafe { gather_sums_avx512(grid, kern, p) };
        }
        if kernel256::available() {
            // SAFETY: the CPU supports AVX2 and FMA (checked just above).
            return unsafe { gather_sums_avx2(grid, kern, p) };
        }
    }
    gather_sums_portable::<PORTABLE_FUSED>(grid, kern, p)
}

/// The neighbour runs of `p` fed to `run` (one ISA's gather kernel) into accumulators
/// from `zero`, reduced by `reduce`.
#[inline(always)]
fn gather_sums_with<A>(
    grid: &Grid,
    kern: &Kernel,
    p: [f64; 3],
    zero: impl Fn() -> A,
    mut run: impl FnMut([f64; 3], Range<usize>, &mut A),
    reduce: impl Fn(&A) -> [f64; 16],
) -> [f64; 16] {
    let q = grid.to_grid_axes(p);
    let mut acc = zero();
    grid.for_each_neighbour_run(grid.cell_coords(p), q, kern.reach(), |r| run(q, r, &mut acc));
    reduce(&acc)
}

#[inline(always)]
fn gather_sums_portable<const F: bool>(grid: &Grid, kern: &Kernel, p: [f64; 3]) -> [f64; 16] {
    let zero = || -> Acc { [[0.0; LANES]; 16] };
    gather_sums_with(grid, kern, p, zero, |q, r, acc| gather_run::<F>(grid, kern, q, r, acc), reduce)
}

/// Relative cost of a num-only source (one weight set, numerators only) against a full
/// source (numerators and denominators) or a from-scratch gather.
const NUM_ONLY_COST: f64 = 0.7;

/// A delta update is done when its work is at most this fraction of the used vertices
/// (a full pass costs about half a gather per vertex); above, a full computation.
const DELTA_LIMIT: f64 = 0.5;

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn gather_sums_avx512(grid: &Grid, kern: &Kernel, p: [f64; 3]) -> [f64; 16] {
    let run = |q, r, acc: &mut _| kernel512::gather_run(grid, kern, q, r, acc);
    gather_sums_with(grid, kern, p, || kernel512::zero_acc(), run, |a| kernel512::reduce512(a))
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn gather_sums_avx2(grid: &Grid, kern: &Kernel, p: [f64; 3]) -> [f64; 16] {
    let run = |q, r, acc: &mut _| kernel256::gather_run(grid, kern, q, r, acc);
    gather_sums_with(grid, kern, p, || kernel256::zero_acc(), run, |a| kernel256::reduce256(a))
}

/// Target memory of the layer buffers computed together.
const WAVE_BYTES: usize = 64 << 20;

/// The slab buffer of one layer (see `kernel::Slab`) over sorted vertices
/// `start..start + len`, from block base `base = start` rounded down to `LANES`; the
/// blocks are 64-byte aligned, so the AVX-512 kernel's accesses are aligned.
struct LayerBuf {
    layer: usize,
    base: usize,
    start: usize,
    len: usize,
    /// The blocks start at `data[off]` (64-byte aligned).
    off: usize,
    data: Vec<f64>,
}

impl LayerBuf {
    /// The zero buffer of layer `layer`: its vertices and those of the next `REACH` layers.
    fn new(grid: &Grid, layer: usize) -> LayerBuf {
        let own = grid.layer(layer);
        let last = (layer + REACH).min(grid.dims[0] - 1);
        let end = grid.layer(last).end;
        let base = own.start / LANES * LANES;
        let data = vec![0.0f64; (end - base).div_ceil(LANES) * BLOCK + LANES];
        let off = (data.as_ptr() as usize).wrapping_neg() % 64 / 8;
        LayerBuf { layer, base, start: own.start, len: end - own.start, off, data }
    }

    fn slab(&mut self) -> Slab<'_> {
        Slab { base: self.base, data: &mut self.data[self.off..] }
    }

    /// Entry `s` (numerators `0..8`, denominators `8..16`) of sorted vertex `t`.
    #[inline]
    fn at(&mut self, s: usize, t: usize) -> &mut f64 {
        &mut self.data[self.off + Slab::index(self.base, s, t)]
    }

    /// The block holding sorted vertex `t` (`BLOCK` values: 16 rows of `LANES`).
    #[inline]
    fn block(&self, t: usize) -> &[f64] {
        let k = self.off + Slab::index(self.base, 0, t / LANES * LANES);
        &self.data[k..k + BLOCK]
    }
}

fn full_sums(positions: &[[f64; 3]], curvature: &[f64], eps: f64) -> Vec<[f64; 16]> {
    full_sums_with(positions, curvature, &Kernel::new(eps))
}

/// The symmetric pass with a given kernel (fast mode passes a truncated one).
pub(crate) fn full_sums_with(positions: &[[f64; 3]], curvature: &[f64], kern: &Kernel) -> Vec<[f64; 16]> {
    let kern = *kern;
    let grid = Grid::new(positions, curvature, kern.reach());
    let mut sorted = vec![[0.0f64; 16]; grid.len()];
    let layers = grid.dims[0];
    // Waves bound the memory to a few layer buffers; a wave's size does not change any
    // value (each sorted vertex receives at most REACH + 1 buffer contributions, added in
    // layer order).
    // A layer buffer spans REACH + 1 layers of 128-byte rows: keep a wave near 64 MB.
    let per_layer = (REACH + 1) * 128 * grid.len().div_ceil(layers.max(1));
    let wave = (WAVE_BYTES / per_layer.max(1)).max(2 * rayon::current_num_threads()).max(4);
    let mut pending: Vec<LayerBuf> = Vec::new();
    let (mut next, mut merged) = (0, 0);
    while next < layers {
        let end = (next + wave).min(layers);
        let bufs: Vec<LayerBuf> = (next..end).into_par_iter().map(|l| layer_sums(&grid, &kern, l)).collect();
        pending.extend(bufs);
        // Layers < end have received every contribution once buffers up to `end - 1` exist.
        let done_below = if end == layers { layers } else { end.saturating_sub(REACH) };
        merge_layers(&grid, &pending, &mut sorted, merged..done_below);
        merged = merged.max(done_below);
        // A buffer reaches REACH layers past its own; drop those no later layer needs.
        pending.retain(|b| b.layer + REACH >= merged);
        next = end;
    }
    // Back to vertex order: a parallel gather through the inverse of the sort.
    let mut rank = vec![u32::MAX; positions.len()];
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
fn merge_layers(grid: &Grid, pending: &[LayerBuf], sorted: &mut [[f64; 16]], layers: Range<usize>) {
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
        let from: Vec<&LayerBuf> =
            pending.iter().filter(|b| b.start <= r.start && r.end <= b.start + b.len).collect();
        let start = r.start;
        for (k, row) in rows.iter_mut().enumerate() {
            let t = start + k;
            let lane = t % LANES;
            *row = [0.0; 16];
            for b in &from {
                let blk = b.block(t);
                for (s, out) in row.iter_mut().enumerate() {
                    *out += blk[s * LANES + lane];
                }
            }
        }
    });
}

fn layer_sums(grid: &Grid, kern: &Kernel, layer: usize) -> LayerBuf {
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

/// The symmetric pass of one layer with one ISA's kernel: `run(i, r, slab, acc)` adds the
/// pairs of vertex `i` with forward run `r` to the slab and to `i`'s accumulators (from
/// `zero`), which `reduce` sums in a fixed lane order; then the self term.
#[inline(always)]
fn layer_sums_with<A>(
    grid: &Grid,
    kern: &Kernel,
    layer: usize,
    zero: impl Fn() -> A,
    mut run: impl FnMut(usize, Range<usize>, &mut Slab, &mut A),
    reduce: impl Fn(&A) -> [f64; 16],
) -> LayerBuf {
    let mut buf = LayerBuf::new(grid, layer);
    let mut runs: [Range<usize>; MAX_RUNS] = std::array::from_fn(|_| 0..0);
    for c1 in 0..grid.dims[1] {
        for c2 in 0..grid.dims[2] {
            for i in grid.run(layer, c1, c2, c2) {
                let mut acc = zero();
                let n = grid.forward_runs(i, [layer, c1, c2], kern.reach(), &mut runs);
                let mut slab = buf.slab();
                for r in &runs[..n] {
                    run(i, r.clone(), &mut slab, &mut acc);
                }
                let lanes = reduce(&acc);
                let ci = grid.cs[i];
                for s in 0..8 {
                    *buf.at(s, i) += lanes[s] + ci;
                    *buf.at(8 + s, i) += lanes[8 + s] + 1.0;
                }
            }
        }
    }
    buf
}

/// The symmetric pass of one layer with the AVX-512 kernel (the fused portable kernel's
/// bits).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn layer_sums_avx512(grid: &Grid, kern: &Kernel, layer: usize) -> LayerBuf {
    let run = |i, r, slab: &mut Slab, acc: &mut _| kernel512::symmetric_run(grid, kern, i, r, slab, acc);
    layer_sums_with(grid, kern, layer, || kernel512::zero_acc(), run, |a| kernel512::reduce512(a))
}

/// The symmetric pass of one layer with the AVX2 kernel (the fused portable kernel's
/// bits).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn layer_sums_avx2(grid: &Grid, kern: &Kernel, layer: usize) -> LayerBuf {
    let run = |i, r, slab: &mut Slab, acc: &mut _| kernel256::symmetric_run(grid, kern, i, r, slab, acc);
    layer_sums_with(grid, kern, layer, || kernel256::zero_acc(), run, |a| kernel256::reduce256(a))
}

#[inline(always)]
fn layer_sums_portable<const F: bool>(grid: &Grid, kern: &Kernel, layer: usize) -> LayerBuf {
    let run = |i, r, slab: &mut Slab, acc: &mut Acc| symmetric_run::<F>(grid, kern, i, r, slab, acc);
    layer_sums_with(grid, kern, layer, || [[0.0; LANES]; 16], run, reduce)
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
            let fused = gather_sums_portable::<true>(&grid, &kern, p[v]);
            let split = gather_sums_portable::<false>(&grid, &kern, p[v]);
            assert!(close(&split, &fused, cmax, 1e-13), "vertex {v}");
            let dispatched = gather_sums(&grid, &kern, p[v]);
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
}

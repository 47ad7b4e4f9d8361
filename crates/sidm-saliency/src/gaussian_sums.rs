//! The per-vertex truncated Gaussian sums of SPEC §3, as updatable state.
//!
//! For every used vertex v and scale s (sigma_s = `SIGMA_MULTIPLES[s]` eps):
//! `num_s(v) = sum_{|x-v| < 2 sigma_s} C(x) w_s`, `den_s(v) = sum w_s` (v included), and
//! `G(v, sigma_s) = num_s / den_s`.
//!
//! Full computation: the symmetric pass of `full_pass.rs` (each unordered pair once),
//! in f64 (exact mode) or f32 (`single.rs`), or fast mode's aggregates (`fast.rs`).
//!
//! Update ([`GaussianSums::update`]), a delta (`delta.rs`):
//!
//! ```text
//! for each dirty d: kept position, both used   -> num-only source (x, C_new - C_old)
//!                   otherwise                  -> full sources (x_old, -C_old, -1) if
//!                                                 used before, (x_new, C_new, +1) if now
//! work := full + 0.7 num-only + regathers;  work > 3/8 n_used (f32: n_used / 2) -> full
//! sums(x) += delta(x) for every used x   (gathered from the sources, fixed order)
//! sums(x)  = gather(x) for x that moved or became used;  0 for x that became unused
//! ```
//!
//! Each target's delta is one sequential sum, so the update is bit-identical for any
//! thread count; errors do not compound beyond ~1 ulp of the sums per update (tested
//! over 40 successive updates).

use crate::delta::{deltas, deltas_single, LayerDeltas, Sources};
use crate::fast::{fast_mode_aggregates, fast_sums};
use crate::full_pass::{full_sums, full_sums_single};
use crate::gather::{gather_sums, gather_sums32};
use crate::grid::Grid;
use crate::kernel::Kernel;
use crate::single::{Kernel32, Lanes32};
use crate::{SaliencyError, SaliencyMode};
use rayon::prelude::*;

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
    /// In [`SaliencyMode::Fast`] every update is a full (fast) recomputation, and in
    /// [`SaliencyMode::Estimate`] every update of a state that fast mode aggregates;
    /// [`SaliencyMode::Single`] and the other estimated states update by f32 deltas.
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
        check_update(last_positions, last_curvature, eps, positions, curvature, dirty)?;
        let fresh =
            |work: Work| SumsUpdate { positions: positions.to_vec(), curvature: curvature.to_vec(), work };
        let full = || sums_in(mode, positions, curvature, eps);
        // Aggregated scales are recomputed in full (fast mode has no delta form).
        let single = match mode {
            SaliencyMode::Exact => false,
            SaliencyMode::Single => true,
            SaliencyMode::Fast => return Ok(fresh(Work::Full(full()))),
            SaliencyMode::Estimate if fast_mode_aggregates(positions, curvature, eps) => {
                return Ok(fresh(Work::Full(full())))
            }
            SaliencyMode::Estimate => true,
        };
        let used = curvature.iter().filter(|c| c.is_finite()).count();
        let dirt = classify_dirty(last_positions, last_curvature, positions, curvature, dirty);
        let limit = if single { SINGLE_DELTA_LIMIT } else { DELTA_LIMIT };
        if dirt.work() > limit * used as f64 {
            return Ok(fresh(Work::Full(full())));
        }
        if used == 0 || (dirt.sources.is_empty() && dirt.regather.is_empty()) {
            return Ok(fresh(Work::Partial {
                cleared: dirt.cleared,
                delta: Vec::new(),
                regathered: Vec::new(),
                sources: 0,
            }));
        }
        Ok(fresh(partial_work(dirt, positions, curvature, eps, single)))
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
        sums_in(self.mode, positions, curvature, self.eps)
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

/// The sums of every vertex computed from scratch in `mode`.
/// The dirty vertices of an update sorted into what the delta form needs (SPEC §3 sums,
/// see delta.rs): signed point sources, rows to regather, rows to zero.
struct Dirt {
    sources: Sources,
    regather: Vec<u32>,
    cleared: Vec<u32>,
    /// Distinct listed vertices.
    listed: usize,
}

impl Dirt {
    /// Cost model in units of one full source's pair evaluations (see DELTA_LIMIT). A
    /// listed vertex counts at least as a num-only source (the contract is by the size of
    /// the dirty list).
    fn work(&self) -> f64 {
        (self.sources.full.len() as f64
            + NUM_ONLY_COST * self.sources.num.len() as f64
            + self.regather.len() as f64)
            .max(NUM_ONLY_COST * self.listed as f64)
    }
}

/// The argument checks of [`GaussianSums::prepare`] (and, in debug builds, that the
/// vertices not listed as dirty did not change).
fn check_update(
    last_positions: &[[f64; 3]],
    last_curvature: &[f64],
    eps: f64,
    positions: &[[f64; 3]],
    curvature: &[f64],
    dirty: &[u32],
) -> Result<(), SaliencyError> {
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
    Ok(())
}

/// Sorts the dirty vertices (each once, in list order): a kept position used before and
/// after is a num-only source (if its curvature changed), anything else a removed and/or
/// an added full source; moved or newly used vertices are regathered, unused ones cleared.
fn classify_dirty(
    last_positions: &[[f64; 3]],
    last_curvature: &[f64],
    positions: &[[f64; 3]],
    curvature: &[f64],
    dirty: &[u32],
) -> Dirt {
    let bits = |p: [f64; 3]| p.map(f64::to_bits);
    let mut seen = vec![false; positions.len()];
    let mut dirt = Dirt { sources: Sources::default(), regather: Vec::new(), cleared: Vec::new(), listed: 0 };
    for &d in dirty {
        let v = d as usize;
        if std::mem::replace(&mut seen[v], true) {
            continue;
        }
        dirt.listed += 1;
        let (po, co, pn, cn) = (last_positions[v], last_curvature[v], positions[v], curvature[v]);
        let (was, is) = (co.is_finite(), cn.is_finite());
        let moved = bits(po) != bits(pn);
        if was && is && !moved {
            if co.to_bits() != cn.to_bits() {
                dirt.sources.num.push((pn, cn - co));
            }
        } else {
            if was {
                dirt.sources.full.push((po, -co, -1.0));
            }
            if is {
                dirt.sources.full.push((pn, cn, 1.0));
            }
        }
        if !is {
            dirt.cleared.push(d);
        } else if !was || moved {
            dirt.regather.push(d);
        }
    }
    dirt
}

/// The deltas of `dirt`'s sources on every used vertex and the regathered rows, in f64
/// or (`single`) f32.
fn partial_work(dirt: Dirt, positions: &[[f64; 3]], curvature: &[f64], eps: f64, single: bool) -> Work {
    let kern = Kernel::new(eps);
    let grid = Grid::new(positions, curvature, kern.reach());
    let sources = dirt.sources;
    let delta = match (sources.is_empty(), single) {
        (true, _) => Vec::new(),
        (false, false) => deltas(&grid, &kern, &sources),
        (false, true) => deltas_single(&grid, &kern, &sources, eps),
    };
    let lanes = single.then(|| (Lanes32::new(&grid, eps), Kernel32::of(&kern, eps)));
    let fresh_rows: Vec<[f64; 16]> = dirt
        .regather
        .par_iter()
        .with_min_len(16)
        .map(|&v| match &lanes {
            None => gather_sums(&grid, &kern, positions[v as usize]),
            Some((l, k32)) => gather_sums32(&grid, l, k32, kern.reach(), positions[v as usize]),
        })
        .collect();
    let regathered = dirt.regather.into_iter().zip(fresh_rows).collect();
    Work::Partial { cleared: dirt.cleared, delta, regathered, sources: sources.len() }
}

fn sums_in(mode: SaliencyMode, positions: &[[f64; 3]], curvature: &[f64], eps: f64) -> Vec<[f64; 16]> {
    match mode {
        SaliencyMode::Exact => full_sums(positions, curvature, &Kernel::new(eps)),
        SaliencyMode::Fast => fast_sums(positions, curvature, eps, false),
        SaliencyMode::Single => full_sums_single(positions, curvature, &Kernel::new(eps), eps),
        SaliencyMode::Estimate => fast_sums(positions, curvature, eps, true),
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

/// Relative cost of a num-only source (one weight set, numerators only) against a full
/// source (numerators and denominators) or a from-scratch gather.
const NUM_ONLY_COST: f64 = 0.7;

/// An exact delta update is done when its work is at most this fraction of the used
/// vertices; above, a full computation. On the sparse states the budget loop measures
/// exactly (human_neutral's, 3–5 vertices per 4 eps cell) deltas near half of it cost more
/// than the full pass, on fandisk's a quarter was too low (docs/decisions/041-delta-limit.md).
const DELTA_LIMIT: f64 = 0.375;

/// The same for single-precision deltas (the estimator's, on states fast mode does not
/// aggregate): the full pass costs about half a gather per vertex there, and a limit of a
/// quarter cost bunny's loop 1 % more instructions (041).
const SINGLE_DELTA_LIMIT: f64 = 0.5;

/// The number of unordered pairs of used vertices (finite `curvature`) closer than the
/// coarsest radius, 24 eps: the pairs the exact pass evaluates, each for up to eight
/// scales (the cost unit of the kernels' benchmarks, `examples/kernel_cost.rs`).
pub fn exact_pair_count(positions: &[[f64; 3]], curvature: &[f64], eps: f64) -> Result<u64, SaliencyError> {
    check(positions, curvature, eps)?;
    let kern = Kernel::new(eps);
    let grid = Grid::new(positions, curvature, kern.reach());
    let r2 = kern.r2[7];
    let count = (0..grid.dims[0])
        .into_par_iter()
        .map(|layer| {
            let mut runs: [std::ops::Range<usize>; crate::grid::MAX_RUNS] = std::array::from_fn(|_| 0..0);
            let mut n = 0u64;
            for c1 in 0..grid.dims[1] {
                for c2 in 0..grid.dims[2] {
                    for i in grid.run(layer, c1, c2, c2) {
                        let k = grid.forward_runs(i, [layer, c1, c2], kern.reach(), &mut runs);
                        let p = [grid.xs[i], grid.ys[i], grid.zs[i]];
                        for j in runs[..k].iter().flat_map(|r| r.clone()) {
                            let d = [grid.xs[j] - p[0], grid.ys[j] - p[1], grid.zs[j] - p[2]];
                            n += u64::from(d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < r2);
                        }
                    }
                }
            }
            n
        })
        .sum();
    Ok(count)
}

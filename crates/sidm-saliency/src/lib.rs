//! Mean curvature, Lee et al.'s multi-scale mesh saliency, the salient information
//! entropy and SIDM (Shi, Li, Niu: "A Perceptual Metric Based on Salient Information
//! Entropy for 3D Mesh Distortion", eqs. 1–10), exactly as `SPEC.md` §2–§4 defines them.
//!
//! ```text
//! mean_curvature(positions, faces, Taubin | Cotan)   SPEC §2   curvature.rs, taubin.rs, cotan.rs
//! GaussianSums::compute / update                     SPEC §3   gaussian_sums.rs, full_pass.rs,
//!                                                              delta.rs, gather.rs, grid.rs
//!     weights and pair loops                                   kernel.rs (portable), kernel256.rs
//!                                                              (AVX2), kernel512.rs (AVX-512),
//!                                                              single.rs, single256.rs (f32)
//! suppression (centre-surround, local maxima)        SPEC §3   suppression.rs
//! saliency(positions, faces, &SaliencyOptions)       SPEC §3   saliency.rs
//! salient_entropy(saliency, bins), sidm(h_p, h_q)    SPEC §4   entropy.rs
//! compare(source, other, &CompareOptions)            SPEC §4   compare.rs
//! ```
//!
//! Unused vertices (no face of non-zero area) carry `NaN` curvature and saliency and are
//! skipped by every statistic, including the diagonal that sets eps and the bin count.
//! All results are independent of the rayon thread count (bit-identical).
//!
//! # Incremental use (SPEC §5)
//!
//! [`GaussianSums`] is the state a budgeted decimator keeps between checkpoints:
//!
//! ```text
//! C     = mean_curvature(positions, faces, kind)          (NaN = unused)
//! sums  = GaussianSums::compute(positions, C, eps_source)
//! ... collapses move / remove vertices; recompute C on the touched 1-rings ...
//! sums.update(positions, C, dirty)      dirty = moved, removed, re-curved vertices
//!                                       (or dirty = sums.changed(positions, C))
//! S     = suppression_step(positions, faces, &sums.gaussians())
//! H_q   = salient_entropy(&S, bins_source)
//! ```
//!
//! `update` is a delta update (`delta.rs`): it subtracts the dirty vertices' old
//! contributions and adds their new ones (a vertex that only changed curvature changes
//! numerators only), regathers the vertices that moved, and zeroes the removed ones. It
//! matches a from-scratch computation to ~1e-15 relative after 40 successive random
//! updates (tests/sums.rs). It falls back to a full computation when its work (full
//! sources + 0.7 num-only sources + regathers) exceeds half the used vertices, a little
//! below the measured break-even. An exact delta cannot cost much less than a full pass:
//! each source sweeps its whole neighbourhood and the O(n) steps stay, which is why the
//! budget loop estimates instead (docs/decisions/142-incremental-floor.md).
//!
//! # Modes and kernels
//!
//! [`SaliencyMode::Exact`] is the definition to ~4e-15 (against an O(n²) brute force with
//! `f64::exp`, tests/sums.rs; every weight within 4e-15 of `f64::exp`, a unit test); it
//! reproduces the golden spot values to 2e-15. Cost: one symmetric pass over pairs closer
//! than 24 eps (cells of 12 eps, runs trimmed to the sphere by binary search, scales
//! skipped per chunk once out of reach; `full_pass.rs`). The kernels are chosen at run
//! time (`is_x86_feature_detected!`): AVX-512 (`kernel512.rs`), AVX2 + FMA (`kernel256.rs`,
//! two `__m256d` halves per chunk of 8, each skipped when out of reach) and portable
//! (`kernel.rs`). The AVX2 and portable kernels take the coarse weights from short series
//! of `B^25` and `B^36` (short dependency chains; docs/decisions/030-avx2-kernels.md); the
//! fused portable build (aarch64) gives the AVX2 bits, tested bit for bit; the x86_64
//! portable build (no FMA) and the AVX-512 kernel (its chain of squarings from one series)
//! equal them to rounding (~1e-15 relative, tested to 1e-13). Every build is bit-identical
//! for any thread count. Chunks are aligned to 8 sorted vertices and the j-side sums live
//! in 1 KB blocks of 8 vertices x 16 sums, so each chunk updates one aligned block.
//! [`SaliencyMode::Single`] runs the same pass with f32 coordinates and weights (8 lanes a
//! register, `single.rs`, `single256.rs`) and f64 sums, so SPEC §3's ties hold as in exact
//! mode; [`SaliencyMode::Estimate`] is fast mode with its exact scales in single precision,
//! the budget loop's estimator (SPEC §5.4; errors and times per shared mesh in
//! docs/decisions/031-estimator.md). Both update by deltas like exact mode (Estimate only
//! on states fast mode does not aggregate).
//! [`SaliencyMode::Fast`] (`fast.rs`) aggregates the scales of dense meshes into cells
//! of side `sigma / 3` ([`FAST_CELL`]). A mesh is dense when its cells at 12 eps (4 eps
//! wide) hold on average at least [`FAST_MIN_OCCUPANCY`] = 6 used vertices; then 12 eps
//! and every finer scale down to 4 eps whose cells hold at least [`FAST_FINE_OCCUPANCY`]
//! = 5 are aggregated, and, once all of those are, 3 and 2 eps while theirs hold at
//! least [`FAST_FINEST_OCCUPANCY`] = 1.5 (the exact pass of the two short scales alone
//! would cost as much as the rest); the other scales stay exact. An aggregated scale
//! evaluates its Gaussian sums at cells of side `2 sigma / 3` (centroid + gradient, moved
//! to each vertex) over cell aggregates of side `sigma / 3` (count, centroid, curvature
//! sum, first and second moments; second-order Taylor), with the radius cut spread over
//! the cells' widths, in 16-lane f32. Scales sigma, 2 sigma, 4 sigma share one Morton
//! sort (their cells are octree levels). A mesh that is coarse against eps (bunny, spot,
//! every 10 % copy here) is computed exactly: there fast mode is exact mode, to the bit
//! (tests/fast.rs, tests/sidm.rs).
//!
//! Fast mode is for large meshes: on a mesh that aggregates only its coarsest scales it is
//! no faster than the exact pass. Its times and its error against exact mode on the shared
//! meshes (and on dragon's QEM copies, which set the separate mid-scale threshold) are in
//! docs/decisions/143-fast-mode.md; `examples/saliency_time.rs MESH [exact|fast|cache]`
//! measures them.

mod compare;
mod cotan;
mod curvature;
mod delta;
mod entropy;
mod error;
mod face_ring;
mod fast;
mod full_pass;
mod gather;
mod gaussian_sums;
mod grid;
mod kernel;
mod kernel256;
mod kernel512;
mod mode;
mod neighbourhood;
mod real;
mod saliency;
mod single;
mod single256;
mod suppression;
mod taubin;

pub use compare::{compare, CompareOptions, Comparison};
pub use curvature::{
    mean_curvature, mean_curvature_in, mean_curvature_update, mean_curvature_update_in, CurvatureKind,
};
pub use entropy::{bin_count, entropy_of, salient_distribution, salient_entropy, sidm, SaliencyStats, JND_K};
pub use error::SaliencyError;
pub use fast::{FAST_CELL, FAST_FINEST_OCCUPANCY, FAST_FINE_OCCUPANCY, FAST_MIN_OCCUPANCY};
pub use gaussian_sums::{changed_vertices, exact_pair_count, GaussianSums, SumsUpdate, UpdateKind};
pub use kernel::SIGMA_MULTIPLES;
pub use mode::SaliencyMode;
pub use neighbourhood::Neighbourhood;
pub use saliency::{
    saliency, suppression_step, suppression_step_in, used_diagonal, Saliency, SaliencyOptions,
    EPS_PER_DIAGONAL,
};

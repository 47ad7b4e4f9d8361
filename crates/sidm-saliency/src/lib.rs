//! Mean curvature, Lee et al.'s multi-scale mesh saliency, the salient information
//! entropy and SIDM (Shi, Li, Niu: "A Perceptual Metric Based on Salient Information
//! Entropy for 3D Mesh Distortion", eqs. 1–10), exactly as `SPEC.md` §2–§4 defines them.
//!
//! ```text
//! mean_curvature(positions, faces, Taubin | Cotan)   SPEC §2   curvature.rs, taubin.rs, cotan.rs
//! GaussianSums::compute / update                     SPEC §3   gaussian_sums.rs, kernel.rs, grid.rs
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
//! sources + 0.7 num-only sources + regathers) exceeds half the used vertices; the
//! measured break-even is ~0.6.
//!
//! Measured (`cargo bench -p sidm --bench budget -- reevaluate`, 2 threads, load ~4.9
//! from other builds): one SIDM re-evaluation after a 1 % batch at 30 % reduction,
//! incremental against full: nefertiti 97 ms vs 167 ms, igea 269 ms vs 645 ms. The sums
//! alone: 25-30 % of a full pass. A 1 % batch makes ~14 % of the vertices sources
//! (500 collapses on nefertiti: 500 removed, 500 moved, 3,311 re-curved), each a
//! one-sided pass over its 24 eps ball, against n/2 symmetric ones for a full pass; so
//! about 2 x 14 % of the pair work is a floor for this exact scheme. Curvature and
//! suppression (O(n), same in both) are the rest.
//!
//! # Exact and fast mode
//!
//! [`SaliencyMode::Exact`] is the definition to ~4e-15 (against an O(n²) brute force with
//! `f64::exp`, tests/sums.rs); it reproduces the golden spot values to 2e-15. Cost: one
//! symmetric pass over pairs closer than 24 eps (cells of 12 eps, runs trimmed to the
//! sphere by binary search, scales skipped per 8-lane chunk once out of reach), in
//! AVX-512 intrinsics when the CPU has them (`kernel512.rs`, bit-identical to the portable
//! and AVX2 builds; about 1.4x faster than AVX2 here). igea 0.75-1.8 s and dragon 14.9 s on
//! 2 threads at load 2-5 (other builds running).
//! [`SaliencyMode::Fast`] (`fast.rs`) keeps the exact pass for the fine scales and, for
//! every coarse scale whose cells of side `sigma / 4` hold on average at least
//! [`FAST_MIN_OCCUPANCY`] = 4 used vertices, evaluates the Gaussian sums from cells of
//! side `sigma / 2` (centroid + gradient, moved to each vertex) over cell aggregates of
//! side `sigma / 4` (count, centroid, curvature sum, first and second moments), with the
//! radius cut spread over the cells' widths. A mesh that is coarse against eps (bunny,
//! spot, every 10 % copy here) is computed exactly: there fast mode is exact mode.
//!
//! Measured with `examples/saliency_time.rs MESH reps=3` (Taubin, RAYON_NUM_THREADS=2,
//! medians of 3; `saliency()` = curvature + sums + suppression) on the shared 2-vCPU
//! machine at load 9–13 from other builds, so wall times are pessimistic (about 0.4 of
//! a core per thread; user CPU is the steadier figure). The errors are fast against
//! exact: saliency relative L2 over the used vertices, the source entropy, and
//! SIDM(MESH, MESH-10%) with both meshes in each mode, MESH-10% = `sidm_qem::decimate`
//! to 10 % of the faces (defaults).
//!
//! | mesh | vertices | aggregated σ | exact wall / user | fast wall / user | rel. L2 | \|ΔH_source\| | \|ΔSIDM\| |
//! |---|---|---|---|---|---|---|---|
//! | spot | 2,930 | none | 0.003 s / 0.01 s | = exact | 0 | 0 | 0 |
//! | bunny | 35,947 | none | 0.40 s / 0.14 s | = exact | 0 | 0 | 0 |
//! | nefertiti | 49,971 | 12 ε | 0.67 s / 0.23 s | 0.58 s / 0.22 s | 1.0 % | 3.8e-3 | 6.0e-4 |
//! | igea | 134,345 | 8–12 ε | 2.76 s / 1.05 s | 1.62 s / 0.61 s | 1.1 % | 3.9e-3 | 5.5e-4 |
//! | dragon | 437,645 | 5–12 ε | 31.0 s / 12.4 s | 6.6 s / 2.3 s | 2.7 % | 2.6e-3 | 1.9e-4 |
//!
//! The previous fast mode (both sides in cells of `sigma / 2` at all scales), same
//! machine and load: dragon 7.3 s wall / 2.7–2.9 s user, relative L2 5.3 %, |ΔSIDM| 7.9e-3.
//! On dragon (one thread, `perf`), 33 % of fast mode is the exact pass of the three fine
//! scales (pairs within 8 eps, short weight chain), 20 % the cell sums, ~10 % sorting and
//! aggregating, ~10 % curvature and suppression. The 1 s dragon target is not shown on
//! this loaded machine (fast is 5.3x less CPU than exact there).
//!
//! The same command on the otherwise idle machine (2026-12-13 15:01, wall / user, medians
//! of 3): igea exact 0.631 s / 1.09 s, fast 0.494 s / 0.69 s (|ΔSIDM| 5.5e-4); dragon exact
//! 7.52 s / 12.7 s, fast 1.94 s / 2.68 s (|ΔSIDM| 1.9e-4). The 1 s fast-dragon target is
//! missed by 1.9x.

mod compare;
mod cotan;
mod curvature;
mod delta;
mod entropy;
mod error;
mod exp;
mod fast;
mod gaussian_sums;
mod grid;
mod kernel;
mod kernel512;
mod saliency;
mod suppression;
mod taubin;

pub use compare::{compare, CompareOptions, Comparison};
pub use curvature::{mean_curvature, mean_curvature_update, CurvatureKind};
pub use entropy::{bin_count, entropy_of, salient_distribution, salient_entropy, sidm, SaliencyStats, JND_K};
pub use error::SaliencyError;
pub use fast::{FAST_CELL, FAST_EVAL_CELL, FAST_MIN_OCCUPANCY};
pub use gaussian_sums::{GaussianSums, UpdateKind};
pub use kernel::SIGMA_MULTIPLES;
pub use saliency::{
    saliency, suppression_step, used_diagonal, Saliency, SaliencyMode, SaliencyOptions, EPS_PER_DIAGONAL,
};
pub use suppression::TIE;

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
//! Measured (`cargo bench -p sidm --bench budget -- reevaluate`, 2 threads, medians of 5,
//! 2026-12-13 17:31, nothing else running): one SIDM re-evaluation after a 1 % batch at
//! 30 % reduction, incremental against full: nefertiti 38 ms vs 58 ms (0.66), igea 118 ms
//! vs 216 ms (0.55). Single-thread profile of the incremental one on nefertiti: 30 % the
//! delta kernel, ~7 % suppression, ~4 % regathers, the rest curvature, the changed-set
//! scan and entropy. A 1 % batch makes ~9 % of the vertices sources (500 collapses on
//! nefertiti: 500 removed, 500 moved, 3,311 re-curved), each a one-sided pass over its
//! 24 eps ball, against n/2 symmetric ones for a full pass; so about 2 x 9 % of the pair
//! work is a floor for this exact scheme, and curvature and suppression (O(n), the same
//! in both) come on top: the issue's 15 % is below that floor. The FMA kernel made the
//! full pass 36 % cheaper and the delta pass less, so the ratios rose from 0.48 / 0.63.
//!
//! # Exact and fast mode
//!
//! [`SaliencyMode::Exact`] is the definition to ~4e-15 (against an O(n²) brute force with
//! `f64::exp`, tests/sums.rs; every weight within 4e-15 of `f64::exp`, a unit test); it
//! reproduces the golden spot values to 2e-15. Cost: one symmetric pass over pairs closer
//! than 24 eps (cells of 12 eps, runs trimmed to the sphere by binary search, scales
//! skipped per 8-lane chunk once out of reach), in AVX-512 intrinsics with FMA when the
//! CPU has them (`kernel512.rs`; equal to the portable and AVX2 builds to rounding, ~1e-15
//! relative, tested ≤ 1e-13; portable and AVX2 stay bit-identical to each other, and every
//! build is bit-identical for any thread count). Chunks are aligned to 8 sorted vertices
//! and the j-side sums live in 1 KB blocks of 8 vertices × 16 sums, so each chunk updates
//! one aligned block. igea: 0.62 s user on one thread (0.98 s before FMA and the blocks,
//! same loaded machine).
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
//! Measured with `examples/saliency_time.rs MESH [exact|fast] reps=5` (Taubin,
//! RAYON_NUM_THREADS=2, medians of 5, dragon exact of 3; `saliency()` = curvature + sums +
//! suppression) on the shared 2-vCPU machine on 2026-12-13 17:13–17:15 with nothing else
//! running. The errors are fast against exact (`saliency_time MESH cache`): saliency
//! relative L2 over the used vertices, the source entropy, and SIDM(MESH, MESH-10%) with
//! both meshes in each mode, MESH-10% = `sidm_qem::decimate` to 10 % of the faces
//! (defaults; exact in both modes).
//!
//! | mesh | vertices | aggregated σ | exact wall / user | fast wall / user | rel. L2 | \|ΔH_source\| | \|ΔSIDM\| |
//! |---|---|---|---|---|---|---|---|
//! | spot | 2,930 | none | < 0.01 s | = exact | 0 | 0 | 0 |
//! | bunny | 35,947 | none | 0.067 s / 0.10 s | = exact | 0 | 0 | 0 |
//! | nefertiti | 49,971 | 10–12 ε | 0.116 s / 0.16 s | 0.129 s / 0.17 s | 1.8 % | 7.6e-4 | 1.2e-4 |
//! | igea | 134,345 | 8–12 ε | 0.387 s / 0.64 s | 0.247 s / 0.35 s | 1.6 % | 1.2e-3 | 1.7e-4 |
//! | dragon | 437,645 | 2–12 ε (all) | 4.82 s / 8.27 s | 0.690 s / 0.98 s | 5.7 % | 3.4e-3 | 2.5e-4 |
//!
//! Fast mode is for large meshes: on nefertiti it aggregates two scales and is no faster
//! than the exact pass. The same table at load 3.8–4.1 (other builds running): nefertiti
//! exact 0.34 / fast 0.30 s, igea 1.02 / 0.49 s, dragon 14.3 / 1.04 s wall.
//! Dragon on one thread at that load: 1.09 s wall / 0.92 s user (the loaded machine gives
//! two threads nothing here). Against intermediate QEM copies of dragon (`sidm simplify
//! --ratio R`, dense enough to be aggregated too): |ΔSIDM(dragon, dragon-30 %)| 3.2e-5
//! (the copy aggregates 8–12 ε), |ΔSIDM(dragon, dragon-60 %)| 6.1e-4 (5–12 ε). Aggregating the mid
//! scales of such irregular copies down to 1.5 vertices per cell gave 2.3e-3 on the 30 %
//! copy, hence the separate mid-scale threshold. The previous fast mode (cells of
//! `sigma / 4`, f64 cell sums, aggregating while the cells held >= 4 vertices: nefertiti
//! 12 ε, igea 8–12 ε, dragon 5–12 ε), same command, idle machine: dragon fast 1.78–1.94 s
//! wall / 2.45–2.68 s user (2.33 s user at load 1 today), |ΔSIDM| nefertiti 6.0e-4, igea
//! 5.5e-4, dragon 1.9e-4, against dragon-30 % / 60 % 4.8e-4 / 2.8e-4. About 30 % of dragon
//! fast mode is now the cell sums (`fast::cell_sums_avx512`), the rest curvature,
//! suppression, sorting and aggregating.

mod compare;
mod cotan;
mod curvature;
mod delta;
mod entropy;
mod error;
mod fast;
mod full_pass;
mod gather;
mod gaussian_sums;
mod grid;
mod kernel;
mod kernel256;
mod kernel512;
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
pub use fast::{FAST_CELL, FAST_EVAL_CELL, FAST_FINEST_OCCUPANCY, FAST_FINE_OCCUPANCY, FAST_MIN_OCCUPANCY};
pub use gaussian_sums::{changed_vertices, GaussianSums, SumsUpdate, UpdateKind};
pub use kernel::SIGMA_MULTIPLES;
pub use neighbourhood::Neighbourhood;
pub use saliency::{
    saliency, suppression_step, suppression_step_in, used_diagonal, Saliency, SaliencyMode, SaliencyOptions,
    EPS_PER_DIAGONAL,
};
pub use suppression::TIE;

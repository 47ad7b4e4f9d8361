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
//! [`SaliencyMode::Fast`] aggregates both sides into cells of `sigma / 2` per scale
//! (`fast.rs`).
//!
//! Measured with `examples/saliency_time.rs MESH MESH-10%` (Taubin, RAYON_NUM_THREADS=2)
//! on the shared 2-core machine while 4–6 other builds ran (load 4–9), so wall times are
//! pessimistic; MESH-10% is MeshLab 2025.07's quadric decimation to 10 % (defaults). The
//! errors are fast against exact: saliency relative L2 over used vertices, the source
//! entropy, and SIDM(MESH, MESH-10%) with both meshes in fast mode.
//!
//! | mesh | vertices | exact sums | fast sums | rel. L2 | \|ΔH_source\| | \|ΔSIDM\| |
//! |---|---|---|---|---|---|---|
//! | bunny | 35,947 | 0.16 s | 0.46 s | 3.5 % | 9.3e-4 | 1.7e-3 |
//! | nefertiti | 49,971 | 0.33 s | 0.50 s | 5.1 % | 5.9e-3 | 1.8e-3 |
//! | igea | 134,345 | 1.66 s | 1.45 s | 4.6 % | 1.8e-2 | 6.1e-5 |
//! | dragon | 437,645 | 22–56 s | 1.85–2.1 s | 5.3 % | 1.3e-2 | 9.7e-3 |
//!
//! Single-thread time of the exact sums on igea: 1.65 s (the igea row had no second core
//! free either); `cargo bench` (whole `saliency`, 2 threads, loaded): igea exact 0.94 s,
//! fast 1.22 s; dragon fast 1.65 s. Fast mode pays off only on
//! dense meshes (igea and up) and misses |ΔSIDM| <= 0.002 on dragon, whose 10 % copy is
//! measured with 8,753 bins for 44k vertices (an entropy that small perturbations move).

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
pub use curvature::{mean_curvature, CurvatureKind};
pub use entropy::{bin_count, entropy_of, salient_distribution, salient_entropy, sidm, SaliencyStats, JND_K};
pub use error::SaliencyError;
pub use fast::{FAST_CELL, FAST_EVAL_CELL};
pub use gaussian_sums::{GaussianSums, UpdateKind};
pub use kernel::SIGMA_MULTIPLES;
pub use saliency::{
    saliency, suppression_step, used_diagonal, Saliency, SaliencyMode, SaliencyOptions, EPS_PER_DIAGONAL,
};
pub use suppression::TIE;

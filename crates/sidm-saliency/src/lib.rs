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
//! `update` recomputes, from scratch, the sums of every vertex within 24 eps of an old or
//! new dirty position (nothing is subtracted, so there is no drift); it falls back to a
//! full computation when that affects more than half the vertices.
//!
//! # Exact and fast mode
//!
//! [`SaliencyMode::Exact`] is the definition to ~4e-15 (against an O(n²) brute force with
//! `f64::exp`); it reproduces the golden spot values to 2e-15. [`SaliencyMode::Fast`]
//! aggregates both sides into cells of `sigma / 2` per scale (`fast.rs`). Measured on this
//! project's shared 2-core machine while it was loaded (so wall times are pessimistic),
//! Taubin, RAYON_NUM_THREADS=2, `examples/saliency_time.rs MESH MESH-10%`, where MESH-10%
//! is MeshLab's quadric decimation to 10 % (defaults):
//!
//! | mesh | vertices | exact sums | fast sums | saliency rel. L2 | \|ΔH\| source | \|ΔSIDM\| |
//! |---|---|---|---|---|---|---|
//! | bunny | 35,947 | 0.63 s | 0.87 s | 3.5 % | 6.9e-4 | 1.8e-3 |
//! | nefertiti | 49,971 | 1.06 s | 0.83 s | 5.1 % | 5.8e-3 | 2.4e-3 |
//! | igea | 134,345 | 5.4 s | 1.55 s | 4.6 % | 1.8e-2 | 1.0e-4 |
//! | dragon | 437,645 | DRAGON_EXACT | 4.5 s | DRAGON_L2 | DRAGON_DH | DRAGON_DSIDM |
//!
//! Fast mode pays off only on dense meshes; it does not reach the |ΔSIDM| <= 0.002 goal on
//! every mesh.

mod compare;
mod cotan;
mod curvature;
mod entropy;
mod error;
mod exp;
mod fast;
mod gaussian_sums;
mod grid;
mod kernel;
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

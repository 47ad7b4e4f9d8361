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
//! skipped by every statistic. All results are independent of the rayon thread count.

mod compare;
mod cotan;
mod curvature;
mod entropy;
mod error;
mod exp;
pub mod gaussian_sums;
mod grid;
mod kernel;
mod saliency;
mod suppression;
mod taubin;

pub use compare::{compare, CompareOptions, Comparison};
pub use curvature::{mean_curvature, CurvatureKind};
pub use entropy::{bin_count, entropy_of, salient_distribution, salient_entropy, sidm, SaliencyStats, JND_K};
pub use error::SaliencyError;
pub use gaussian_sums::{GaussianSums, UpdateKind};
pub use kernel::SIGMA_MULTIPLES;
pub use saliency::{
    saliency, suppression_step, used_diagonal, Saliency, SaliencyMode, SaliencyOptions, EPS_PER_DIAGONAL,
};
pub use suppression::TIE;

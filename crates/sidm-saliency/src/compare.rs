//! SIDM between a source mesh and another (simplified) mesh (the paper, eq. 10; SPEC §4).
//!
//! ```text
//! S_p   := saliency(source)                       eps from the source diagonal
//! S_q   := saliency(other, diagonal = source's)
//! N     := bins or max(1, floor(0.02 n_source + 0.5))
//! H_p   := salient_entropy(S_p, N);  H_q := salient_entropy(S_q, N)
//! SIDM  := |1 - H_q / H_p|
//! ```

use crate::entropy::{bin_count, salient_entropy, sidm};
use crate::mode::SaliencyMode;
use crate::saliency::{saliency, SaliencyOptions};
use crate::{CurvatureKind, SaliencyError};

/// Options of [`compare`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CompareOptions {
    pub curvature: CurvatureKind,
    /// Bin count override (`--bins`); `None` = from the source's used vertices.
    pub bins: Option<usize>,
    pub mode: SaliencyMode,
}

/// The result of [`compare`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Comparison {
    pub h_source: f64,
    pub h_other: f64,
    pub sidm: f64,
    pub bins: usize,
    /// The source diagonal (eps = 0.003 of it) used for both meshes.
    pub diagonal: f64,
}

/// SIDM of `other` against `source`, each given as positions and faces.
pub fn compare(
    source: (&[[f64; 3]], &[[u32; 3]]),
    other: (&[[f64; 3]], &[[u32; 3]]),
    opts: &CompareOptions,
) -> Result<Comparison, SaliencyError> {
    let sopts = SaliencyOptions { curvature: opts.curvature, diagonal: None, mode: opts.mode };
    let sp = saliency(source.0, source.1, &sopts)?;
    let bins = opts.bins.unwrap_or_else(|| bin_count(sp.used));
    if bins == 0 {
        return Err(SaliencyError::ZeroBins);
    }
    let h_source = salient_entropy(&sp.values, bins)?;
    if h_source == 0.0 {
        return Err(SaliencyError::ZeroSourceEntropy);
    }
    let sq = saliency(other.0, other.1, &SaliencyOptions { diagonal: Some(sp.diagonal), ..sopts })?;
    let h_other = salient_entropy(&sq.values, bins)?;
    Ok(Comparison { h_source, h_other, sidm: sidm(h_source, h_other)?, bins, diagonal: sp.diagonal })
}

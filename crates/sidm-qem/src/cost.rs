//! The cost terms every pass that prices a collapse shares: the queue key of a priority,
//! the edge-length tie-breaker, the RMS error a collapse reports.

use crate::quadric::Quadric;

/// The queue key of a priority (f32: monotone, so comparisons in the key domain agree).
/// Dropping more mantissa bits, so that near-equal costs tie and pop in corner order,
/// was measured: no speed-up.
#[inline]
pub(crate) fn queue_key(priority: f64) -> f32 {
    priority as f32
}

/// A collapse error above this (fraction of the diagonal) is counted in
/// `DecimateStats::large_collapses`: the default error bound of the budget modes.
pub(crate) const LARGE_COLLAPSE: f64 = 0.01;

/// Weight of the edge-length tie-breaker in the priority (local units, diagonal 1).
pub(crate) const LENGTH_TERM: f64 = 1e-15;

#[inline]
pub(crate) fn dist2(a: [f64; 3], b: [f64; 3]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)
}

/// `sqrt(E(x) / weight)`: RMS plane distance in local units (fraction of the diagonal).
#[inline]
pub(crate) fn rms_error(q: &Quadric, x: [f64; 3]) -> f64 {
    if q.weight > 0.0 {
        (q.eval(x) / q.weight).sqrt()
    } else {
        0.0
    }
}

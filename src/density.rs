//! Whether a state is dense enough for a bisection probe to be estimated (SPEC §5.4's
//! estimates are only worth making where they are cheaper than exact values; a probe's
//! exact alternative is an incremental update from the last probe).
//!
//! ```text
//! h     := FAST_CELL * 12 eps           (the cells of fast mode's coarsest scale, 4 eps)
//! cells := distinct cells of side h, from the live vertices' bounding-box corner,
//!          holding a live vertex        (a bitmap over the box: at most ~(1/4 eps)^3)
//! dense := live vertices / cells >= 4 FAST_MIN_OCCUPANCY
//! ```
//!
//! Measured occupancies of the shared meshes: dragon 45, igea 15, sheen_cloth 8.0,
//! nefertiti 7.3, mountain 4.9, human_neutral 4.7, bunny 4.5, spot 1.2, fandisk 1.1.
//!
//! This is the test `sidm_saliency`'s fast mode starts with (its public constants): well
//! above FAST_MIN_OCCUPANCY it aggregates all its scales, and the estimate costs a
//! fraction of any exact evaluation.

use sidm_qem::Decimator;
use sidm_saliency::{EPS_PER_DIAGONAL, FAST_CELL, FAST_MIN_OCCUPANCY};

/// Bisection probes are estimated only where fast mode is far cheaper than exact sums
/// (four times the threshold: dragon, 45 vertices per cell, not igea, 15): their
/// alternative is an incremental update from the last probe, a fraction of a batch away.
pub(crate) const PROBE_OCCUPANCY: f64 = 4.0 * FAST_MIN_OCCUPANCY;

/// `d`'s live vertices hold at least `threshold` per occupied cell of fast mode's
/// coarsest scale (module docs); `diagonal` is the source's (the one eps comes from).
pub(crate) fn dense(d: &Decimator, diagonal: f64, threshold: f64) -> bool {
    occupancy(d, diagonal) >= threshold
}

/// Live vertices per occupied cell of fast mode's coarsest scale (0 when there is none).
pub fn occupancy(d: &Decimator, diagonal: f64) -> f64 {
    let h = FAST_CELL * 12.0 * EPS_PER_DIAGONAL * diagonal;
    let positions = d.positions();
    let live: Vec<[f64; 3]> =
        (0..positions.len() as u32).filter(|&v| d.is_alive(v)).map(|v| positions[v as usize]).collect();
    match occupied_cells(&live, h) {
        Some(cells) if cells > 0 => live.len() as f64 / cells as f64,
        _ => 0.0,
    }
}

/// The number of cells of side `h` (from the points' bounding-box corner) holding a point;
/// `None` for a grid too fine to count (a degenerate `h`).
fn occupied_cells(points: &[[f64; 3]], h: f64) -> Option<usize> {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if points.is_empty() {
        return Some(0);
    }
    // Cells per axis in f64 first: a degenerate `h` (0, NaN) or a grid too fine is refused
    // before anything is converted or multiplied.
    const MAX_CELLS: f64 = (1u64 << 28) as f64;
    let spans: Vec<f64> = (0..3).map(|k| ((hi[k] - lo[k]) / h).floor() + 1.0).collect();
    if h.is_nan()
        || h <= 0.0
        || spans.iter().any(|s| !s.is_finite())
        || spans.iter().product::<f64>() > MAX_CELLS
    {
        return None;
    }
    let dims: Vec<usize> = spans.iter().map(|&s| s as usize).collect();
    let total: usize = dims.iter().product();
    let mut bits = vec![0u64; total.div_ceil(64)];
    for p in points {
        let c = |k: usize| (((p[k] - lo[k]) / h).floor() as usize).min(dims[k] - 1);
        let i = (c(0) * dims[1] + c(1)) * dims[2] + c(2);
        bits[i / 64] |= 1 << (i % 64);
    }
    Some(bits.iter().map(|w| w.count_ones() as usize).sum())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_are_counted_once() {
        let pts = [[0.0, 0.0, 0.0], [0.4, 0.4, 0.9], [1.5, 0.0, 0.0], [1.6, 0.1, 0.2], [3.0, 3.0, 3.0]];
        // Cells of side 1 from (0, 0, 0): (0,0,0) twice, (1,0,0) twice, (3,3,3).
        assert_eq!(occupied_cells(&pts, 1.0), Some(3));
        assert_eq!(occupied_cells(&[], 1.0), Some(0));
        assert_eq!(occupied_cells(&pts, 0.0), None);
    }

    #[test]
    fn a_fine_mesh_is_dense_and_its_decimated_copy_is_not() {
        // A 400x400 grid of unit side 1: eps = 0.003 * diagonal (566), cells of 4 eps = 6.8:
        // ~46 vertices per cell. At 1 % of the faces: ~0.5.
        let mesh = sidm_mesh::shapes::grid(400, 400, 400.0);
        let diagonal = mesh.diagonal();
        let mut d = Decimator::new(&mesh, &sidm_qem::DecimateOptions::default()).unwrap();
        assert!(dense(&d, diagonal, PROBE_OCCUPANCY));
        d.set_target(mesh.faces.len() / 100).unwrap();
        d.run(&mut sidm_qem::TargetOnly);
        assert!(!dense(&d, diagonal, FAST_MIN_OCCUPANCY));
    }
}

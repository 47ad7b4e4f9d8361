//! What the budget loop records about the states it measures (SPEC §5 step 8, §6 report
//! keys), why it stopped, and where the time went.

use std::time::Instant;

/// Where an evaluated state came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CheckpointKind {
    /// The source itself (SIDM 0 by definition).
    Source,
    /// A regular checkpoint every `batch` of the source faces.
    Batch,
    /// The state where the floor (or the guarantees) stopped the decimator.
    Final,
    /// A state evaluated by the bisection.
    Bisection,
}

/// The values of one measurement of a state, kept beside the ones a [`Checkpoint`] shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Values {
    pub sidm: Option<f64>,
    pub h_q: Option<f64>,
    pub hausdorff_max: Option<f64>,
    /// Every given bound holds by these values.
    pub passed: bool,
}

/// One evaluated state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Checkpoint {
    pub kind: CheckpointKind,
    pub faces: usize,
    pub vertices: usize,
    pub collapses: usize,
    /// Fraction of the source faces removed.
    pub removed: f64,
    /// SIDM against the source (infinite when the state's saliency is degenerate);
    /// `None` without a SIDM budget.
    pub sidm: Option<f64>,
    pub h_q: Option<f64>,
    /// 1 − mean SSIM against the source; `None` without an image budget.
    pub image_error: Option<f64>,
    /// Two-sided Hausdorff max to the source, fraction of its diagonal; `None` without an
    /// error bound.
    pub hausdorff_max: Option<f64>,
    /// Every given bound holds (the verdict the search took).
    pub passed: bool,
    /// `sidm`, `h_q` or `hausdorff_max` is an estimate (SPEC §5.4); `false`: exact.
    pub estimated: bool,
    /// When the values above are exact but the state was first judged by an estimate (the
    /// search re-measured it at the boundary): that estimate.
    pub estimate: Option<Values>,
    /// [`crate::Estimates::Audit`]: the exact values from scratch beside the estimates
    /// shown (they decided nothing).
    pub exact: Option<Values>,
    /// Vertices whose Gaussian sums changed in this (incremental) evaluation.
    pub changed: usize,
    pub full_recompute: bool,
}

impl Checkpoint {
    /// The values shown.
    pub fn values(&self) -> Values {
        Values { sidm: self.sidm, h_q: self.h_q, hausdorff_max: self.hausdorff_max, passed: self.passed }
    }
}

/// Why the run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BudgetStop {
    /// A budget was exceeded for `patience + 1` checkpoints in a row.
    BudgetExceeded,
    /// The floor (`--faces` / `--ratio`) was reached within the budget.
    FloorReached,
    /// The decimator could not go further without breaking a guarantee.
    NoValidCollapse,
}

/// Milliseconds per phase.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BudgetTimes {
    /// Source saliency, entropy, renders, the geometric source and the decimator's set-up.
    pub init: f64,
    /// The collapse loop, without the time it waited for a checkpoint's measurement
    /// (measurements overlap the next batch's collapses on another thread).
    pub collapse: f64,
    /// SIDM evaluations at checkpoints, summed (on worker threads; up to three overlap,
    /// so the sum can exceed the wall time of the chain).
    pub saliency: f64,
    /// Renders and SSIM at checkpoints.
    pub image: f64,
    /// Hausdorff measurements at checkpoints.
    pub geometric: f64,
    /// Replays and evaluations of the bisection.
    pub bisection: f64,
    /// Exact measurements at the boundary (the state past the chosen one, re-measured
    /// checkpoints) and the from-scratch check of the output.
    pub verify: f64,
}

/// Milliseconds since `t`: the unit of every `time_ms` key of the reports.
pub fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

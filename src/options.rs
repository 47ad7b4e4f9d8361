//! Options of the budget loop (SPEC §5): the budgets, the geometric bound of §5.7, the
//! checkpoint schedule and how checkpoints are measured (§5.4's estimates).

use crate::BudgetError;
use sidm_saliency::CurvatureKind;

/// Floor ratio used when a budget or an error bound comes without `--faces` / `--ratio`.
pub const DEFAULT_FLOOR_RATIO: f64 = 0.01;

/// The geometric bound every budget mode holds unless told otherwise (SPEC §5.7): the
/// output's two-sided Hausdorff max to the source, as a fraction of the source's bounding-box
/// diagonal. A bound of 1 (or more) is no bound.
pub const DEFAULT_MAX_ERROR: f64 = 0.01;

/// How the search measures the states it visits (SPEC §5.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Estimates {
    /// Checkpoints and bisection probes are estimated (SIDM in
    /// [`crate::ESTIMATE_MODE`], the Hausdorff max on fewer samples); the chosen output and
    /// the state just past it are measured exactly, and the search follows the exact
    /// values wherever they contradict the estimates.
    #[default]
    On,
    /// Every value is exact (SIDM by the incremental evaluator, the Hausdorff max on the
    /// full sampling): the loop as it was before estimates.
    Off,
    /// [`Estimates::On`], and every estimated state is also measured exactly from scratch
    /// ([`crate::Checkpoint::exact`]) without changing any verdict: the estimator's error
    /// along the search.
    Audit,
}

impl Estimates {
    /// Values are estimated (On or Audit).
    pub fn estimated(self) -> bool {
        self != Estimates::Off
    }

    pub fn name(self) -> &'static str {
        match self {
            Estimates::On => "on",
            Estimates::Off => "off",
            Estimates::Audit => "audit",
        }
    }
}

/// Options of [`crate::simplify_to_budget`] (the decimator's own options, with the floor,
/// are passed beside them).
#[derive(Debug, Clone, PartialEq)]
pub struct BudgetOptions {
    /// The SIDM budget B (≥ 0); `None`: SIDM is not measured.
    pub budget: Option<f64>,
    /// The image-error budget E (≥ 0) on 1 − mean SSIM over the views of
    /// [`sidm_render::ImageOptions`]; `None`: no image check.
    pub image_budget: Option<f64>,
    /// The geometric bound (SPEC §5.7), in [0, 1]: the output's two-sided Hausdorff max to
    /// the source ([`sidm_spatial::two_sided_error`] with its default sampling, what `sidm
    /// compare --geometric` reports), as a fraction of the source's bounding-box diagonal.
    /// With a budget it is a guard (default [`DEFAULT_MAX_ERROR`]); alone it is the stop
    /// rule (the largest reduction within it). `Some(1.0)` or `None`: no bound.
    pub max_error: Option<f64>,
    /// Checkpoint spacing as a fraction of the source face count, in (0, 1) (the paper's
    /// 5 % step).
    pub batch: f64,
    /// Checkpoints evaluated past the first one that exceeds B (a later one under B
    /// resumes the run).
    pub patience: usize,
    /// Bisection stops when the failing interval is this many collapses wide; `None`:
    /// 1 % of the failing batch's collapses (at least 1).
    pub resolution: Option<usize>,
    pub curvature: CurvatureKind,
    /// Bin count override; `None`: from the source (SPEC §4).
    pub bins: Option<usize>,
    /// How checkpoints and probes are measured (SPEC §5.4).
    pub estimates: Estimates,
}

impl Default for BudgetOptions {
    fn default() -> Self {
        BudgetOptions {
            budget: Some(0.05),
            image_budget: None,
            max_error: Some(DEFAULT_MAX_ERROR),
            batch: 0.05,
            patience: 1,
            resolution: None,
            curvature: CurvatureKind::Taubin,
            bins: None,
            estimates: Estimates::On,
        }
    }
}

impl BudgetOptions {
    pub fn validate(&self) -> Result<(), BudgetError> {
        check_max_error(self.max_error)?;
        if self.budget.is_none() && self.image_budget.is_none() && self.guard().is_none() {
            return Err(BudgetError::BadOption(
                "give a budget, an image budget or an error bound below 1 (or several)".into(),
            ));
        }
        for (option, b) in [("budget", self.budget), ("image_budget", self.image_budget)] {
            if let Some(b) = b {
                if !(b.is_finite() && b >= 0.0) {
                    return Err(out_of_range(option, format!("must be a finite number >= 0, got {b}")));
                }
            }
        }
        if !(self.batch > 0.0 && self.batch < 1.0) {
            return Err(out_of_range("batch", format!("must be in (0, 1), got {}", self.batch)));
        }
        if self.resolution == Some(0) {
            return Err(out_of_range("resolution", "must be at least 1 collapse".into()));
        }
        if self.bins == Some(0) {
            return Err(out_of_range("bins", "must be at least 1".into()));
        }
        Ok(())
    }

    /// The geometric bound in force: `max_error` below 1.
    pub fn guard(&self) -> Option<f64> {
        self.max_error.filter(|&e| e < 1.0)
    }
}

/// `max_error` must lie in [0, 1] (1 = no bound).
pub(crate) fn check_max_error(max_error: Option<f64>) -> Result<(), BudgetError> {
    match max_error {
        Some(e) if !(0.0..=1.0).contains(&e) => Err(out_of_range(
            "max_error",
            format!("must be a fraction of the diagonal in [0, 1] (1 = no bound), got {e}"),
        )),
        _ => Ok(()),
    }
}

/// [`BudgetError::OutOfRange`] of `option`.
pub(crate) fn out_of_range(option: &'static str, why: String) -> BudgetError {
    BudgetError::OutOfRange { option, why }
}

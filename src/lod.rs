//! LOD chains (issue 6; SPEC §5 applied once per budget, SPEC §6 `sidm lod`): one decimation
//! pass that stops at every budget of an increasing list, each level being the largest
//! reduction whose SIDM against the *source* stays within its budget.
//!
//! ```text
//! budgets := sorted(B_1 < B_2 < … < B_n)                 (duplicates, NaN, < 0: errors)
//! H_p := entropy of the source; start := the source         (once)
//! for k in 1..=n:
//!     found := search(start, budget B_k)                    (SPEC §5 steps 2–6, budget.rs:
//!                                                             checkpoints, patience,
//!                                                             bisection by replay)
//!     level_k := found.chosen (SIDM ≤ B_k and Hausdorff max ≤ E from scratch), or the
//!                start again (the level is "reused": no fewer faces than level k-1)
//!     level_k.hausdorff := two-sided error(source, level_k)  (sidm-spatial)
//!     start := level_k's snapshot (decimator + evaluator)   (never restart from the source)
//! ```
//!
//! Level k+1 continues from level k's decimator state, so the chain costs about one budgeted
//! run to the largest budget, plus the bisections; the collapses past level k that level
//! k's search tried and rolled back are redone from level k's state (a replayed state may
//! order later collapses differently, see [`sidm_qem::Decimator::replay`]). Checkpoints
//! fall every `batch` of the *source* faces counted from the level's start.

use crate::budget::beside_decimator;
use crate::checkpoint::{ms, BudgetStop, BudgetTimes, Checkpoint};
use crate::evaluator::SidmEvaluator;
use crate::measures::Measures;
use crate::options::{check_max_error, out_of_range, Estimates, DEFAULT_MAX_ERROR};
use crate::pipeline::Snapshot;
use crate::search::{Found, Search};
use crate::{BudgetError, BudgetOptions};
use sidm_mesh::Mesh;
use sidm_qem::DecimateOptions;
use sidm_saliency::CurvatureKind;
use sidm_spatial::{ErrorOptions, ErrorSource};
use std::sync::Arc;
use std::time::Instant;

/// Options of [`lod_chain`]: [`BudgetOptions`] without the budgets (one per level) and
/// without the image budget, plus the sampling of the geometric error.
#[derive(Debug, Clone, PartialEq)]
pub struct LodOptions {
    /// Checkpoint spacing as a fraction of the source face count, in (0, 1).
    pub batch: f64,
    /// Checkpoints evaluated past the first one over a level's budget.
    pub patience: usize,
    /// Bisection resolution in collapses; `None`: 1 % of the failing batch (at least 1).
    pub resolution: Option<usize>,
    pub curvature: CurvatureKind,
    /// Bin count override; `None`: from the source (SPEC §4).
    pub bins: Option<usize>,
    /// Sampling of the two-sided Hausdorff error of each level against the source.
    pub geometric: ErrorOptions,
    /// The geometric bound of every level (SPEC §5.7; see [`BudgetOptions::max_error`]):
    /// default [`DEFAULT_MAX_ERROR`]; 1 or `None`: no bound.
    pub max_error: Option<f64>,
    /// How checkpoints and probes are measured (SPEC §5.4).
    pub estimates: Estimates,
}

impl Default for LodOptions {
    fn default() -> Self {
        let b = BudgetOptions::default();
        LodOptions {
            batch: b.batch,
            patience: b.patience,
            resolution: b.resolution,
            curvature: b.curvature,
            bins: b.bins,
            geometric: ErrorOptions::default(),
            max_error: Some(DEFAULT_MAX_ERROR),
            estimates: b.estimates,
        }
    }
}

impl LodOptions {
    /// The budget options of one level.
    pub fn level(&self, budget: f64) -> BudgetOptions {
        BudgetOptions {
            budget: Some(budget),
            image_budget: None,
            max_error: self.max_error,
            batch: self.batch,
            patience: self.patience,
            resolution: self.resolution,
            curvature: self.curvature,
            bins: self.bins,
            estimates: self.estimates,
        }
    }

    /// The geometric bound in force: `max_error` below 1.
    pub fn guard(&self) -> Option<f64> {
        self.max_error.filter(|&e| e < 1.0)
    }
}

/// The budgets sorted increasingly; each must be finite and ≥ 0, and no two equal.
pub fn sorted_budgets(budgets: &[f64]) -> Result<Vec<f64>, BudgetError> {
    if budgets.is_empty() {
        return Err(BudgetError::BadOption("give at least one budget".into()));
    }
    if let Some(b) = budgets.iter().find(|b| !(b.is_finite() && **b >= 0.0)) {
        return Err(out_of_range("budgets", format!("must be finite numbers >= 0, got {b}")));
    }
    let mut sorted = budgets.to_vec();
    sorted.sort_by(f64::total_cmp);
    if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
        return Err(out_of_range("budgets", format!("contain {} twice", w[0])));
    }
    Ok(sorted)
}

/// One level of the chain.
#[derive(Debug, Clone)]
pub struct LodLevel {
    /// 1-based (level 0 is the source).
    pub level: usize,
    pub budget: f64,
    pub mesh: Mesh,
    /// `vertex_birth[i]`: the source vertex output vertex `i` is.
    pub vertex_birth: Vec<u32>,
    /// Collapses from the source to this level.
    pub collapses: usize,
    /// SIDM against the source, from scratch on `mesh` (≤ `budget`).
    pub sidm: f64,
    /// H of `mesh`, from scratch.
    pub h_q: f64,
    /// Two-sided Hausdorff distance to the source (max, mean, RMS), fractions of the source's
    /// bounding-box diagonal, on [`LodOptions::geometric`]'s sampling (the default one
    /// is what the error bound is held to).
    pub hausdorff_max: f64,
    pub hausdorff_mean: f64,
    pub hausdorff_rms: f64,
    /// The search found nothing below the previous level (or the source): this level is
    /// the previous one again.
    pub reused: bool,
    /// The search's start, batch checkpoints and final state, in order.
    pub checkpoints: Vec<Checkpoint>,
    /// The states this level's bisection evaluated.
    pub bisection: Vec<Checkpoint>,
    pub stop: BudgetStop,
    /// Milliseconds: `collapse`, `saliency`, `bisection`, `verify` (SIDM and Hausdorff).
    pub times: BudgetTimes,
}

impl LodLevel {
    pub fn faces(&self) -> usize {
        self.mesh.faces.len()
    }
    pub fn vertices(&self) -> usize {
        self.mesh.positions.len()
    }
}

/// The result of [`lod_chain`].
#[derive(Debug, Clone)]
pub struct LodChain {
    /// H of the source.
    pub h_source: f64,
    pub bins: usize,
    /// The decimator's floor (`--faces` / `--ratio`).
    pub floor_faces: usize,
    /// The geometric bound every level was held to (`None`: none; 1 is none either).
    pub max_error: Option<f64>,
    /// One level per budget, in increasing budget order; faces strictly decrease except
    /// where a level is `reused`.
    pub levels: Vec<LodLevel>,
    /// Source saliency, entropy and the decimator's set-up, ms.
    pub init_ms: f64,
}

/// Build the chain of `mesh` (cleaned) for `budgets` (sorted here; see [`sorted_budgets`])
/// in one decimation pass (see the module docs). `floor` holds the decimator's options; its
/// face target is the floor of every level. `progress(level, checkpoint)` sees every
/// evaluated checkpoint (level 1-based; 0 for the source).
pub fn lod_chain(
    mesh: &Mesh,
    floor: &DecimateOptions,
    budgets: &[f64],
    opts: &LodOptions,
    progress: &mut dyn FnMut(usize, &Checkpoint),
) -> Result<LodChain, BudgetError> {
    let budgets = sorted_budgets(budgets)?;
    check_max_error(opts.max_error)?;
    opts.level(budgets[0]).validate()?;
    let t0 = Instant::now();
    let source_faces = mesh.faces.len();
    let dec_opts = DecimateOptions { record_collapses: true, ..floor.clone() };
    let (evaluator, built) = beside_decimator(
        mesh,
        &dec_opts,
        || SidmEvaluator::new(mesh, opts.curvature, opts.bins),
        |d| (d, opts.guard().map(|_| ErrorSource::new(mesh).map(Arc::new)).transpose()),
    );
    let evaluator = evaluator?;
    let (h_source, bins) = (evaluator.h_p(), evaluator.bins());
    let (decimator, geometry) = built?;
    let budgets_0 = (Some(budgets[0]), None);
    let mut measures =
        Measures::new(Some(evaluator), None, geometry?, budgets_0, opts.guard(), opts.estimates);
    let floor_faces = decimator.target();
    let source_cp = measures.source_checkpoint(mesh);
    progress(0, &source_cp);
    let init_ms = ms(t0);

    let search = Search::new(opts.batch, opts.patience, opts.resolution, source_faces);
    let mut start = Snapshot { decimator, checkpoint: source_cp };
    let mut levels: Vec<LodLevel> = Vec::with_capacity(budgets.len());
    for (i, &budget) in budgets.iter().enumerate() {
        let level = i + 1;
        measures.budget = Some(budget);
        let found = search.run(start.clone(), None, measures, &mut |c| progress(level, c))?;
        let tv = Instant::now();
        let (m, chosen, mut lod) = level_of(mesh, (level, budget), found, &start, levels.last(), opts)?;
        measures = m;
        lod.times.verify += ms(tv);
        levels.push(lod);
        if !levels.last().is_some_and(|l| l.reused) {
            start = chosen;
        }
    }
    Ok(LodChain { h_source, bins, floor_faces, max_error: opts.max_error, levels, init_ms })
}

/// Level `level` (with its `budget`) from its search's result: the chosen state with its
/// geometric error against the source, or (nothing passed below `start`) the previous level
/// again, or the source. Returns the metrics and the state the next level starts from too.
fn level_of(
    mesh: &Mesh,
    (level, budget): (usize, f64),
    found: Found,
    start: &Snapshot,
    previous: Option<&LodLevel>,
    opts: &LodOptions,
) -> Result<(Measures, Snapshot, LodLevel), BudgetError> {
    let Found { chosen, measures, checkpoints, bisection, stop, times } = found;
    let h_source = measures.sidm.as_ref().map_or(0.0, |e| e.h_p());
    if chosen.checkpoint.collapses > start.checkpoint.collapses {
        let out = chosen.decimator.to_decimated();
        let g = match &measures.geometry {
            Some(source) => source.error(&out.mesh, &opts.geometric)?,
            None => sidm_spatial::two_sided_error(mesh, &out.mesh, &opts.geometric)?,
        };
        let lod = LodLevel {
            level,
            budget,
            collapses: chosen.checkpoint.collapses,
            sidm: chosen.checkpoint.sidm.unwrap_or(0.0),
            h_q: chosen.checkpoint.h_q.unwrap_or(h_source),
            hausdorff_max: g.hausdorff_max,
            hausdorff_mean: g.hausdorff_mean,
            hausdorff_rms: g.hausdorff_rms,
            reused: false,
            mesh: out.mesh,
            vertex_birth: out.vertex_birth,
            checkpoints,
            bisection,
            stop,
            times,
        };
        return Ok((measures, chosen, lod));
    }
    // Nothing passed below the start: this level is the previous one (or the source).
    let base = match previous {
        Some(prev) => LodLevel { level, budget, reused: true, ..prev.clone() },
        None => LodLevel {
            level,
            budget,
            mesh: mesh.clone(),
            vertex_birth: (0..mesh.positions.len() as u32).collect(),
            collapses: 0,
            sidm: 0.0,
            h_q: h_source,
            hausdorff_max: 0.0,
            hausdorff_mean: 0.0,
            hausdorff_rms: 0.0,
            reused: true,
            checkpoints: Vec::new(),
            bisection: Vec::new(),
            stop,
            times,
        },
    };
    Ok((measures, start.clone(), LodLevel { checkpoints, bisection, stop, times, ..base }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn asteroid() -> Mesh {
        sidm_mesh::clean(crate::shapes::asteroid(4)).unwrap().0
    }

    /// Level 1 is `simplify_to_budget` with B_1; later levels continue from it (more
    /// collapses, fewer faces), every level within its budget from scratch.
    #[test]
    fn issue_6_chain_continues_level_to_level() {
        let m = asteroid();
        let floor = DecimateOptions { ratio: 0.01, ..Default::default() };
        let opts = LodOptions { batch: 0.1, ..Default::default() };
        let mut seen = Vec::new();
        let chain = lod_chain(&m, &floor, &[0.08, 0.02], &opts, &mut |k, _| seen.push(k)).unwrap();
        assert_eq!(chain.levels.iter().map(|l| l.budget).collect::<Vec<_>>(), vec![0.02, 0.08]);
        assert!(seen.windows(2).all(|w| w[0] <= w[1]) && seen[0] == 0, "progress in level order");
        let single = BudgetOptions { budget: Some(0.02), batch: 0.1, ..Default::default() };
        let r = crate::simplify_to_budget(&m, &floor, &single, &mut |_| {}).unwrap();
        let l1 = &chain.levels[0];
        assert_eq!(l1.mesh, r.mesh);
        assert_eq!(Some(l1.sidm), r.sidm);
        assert_eq!(l1.checkpoints, r.checkpoints);
        let mut prev = (m.faces.len(), 0);
        for l in &chain.levels {
            assert!(l.sidm <= l.budget, "level {}: {} > {}", l.level, l.sidm, l.budget);
            assert!(l.reused || (l.faces() < prev.0 && l.collapses > prev.1), "level {}", l.level);
            assert!(l.hausdorff_max >= l.hausdorff_rms && l.hausdorff_rms > 0.0);
            // Each level's search starts where the previous level ended.
            assert_eq!(l.checkpoints[0].collapses, prev.1);
            prev = (l.faces(), l.collapses);
        }
    }

    /// A zero budget keeps the source; the next level still goes further.
    #[test]
    fn issue_6_zero_budget_reuses_the_source() {
        let m = asteroid();
        let floor = DecimateOptions { ratio: 0.05, ..Default::default() };
        let opts = LodOptions { batch: 0.1, ..Default::default() };
        let chain = lod_chain(&m, &floor, &[0.0, 1e9], &opts, &mut |_, _| {}).unwrap();
        let (l1, l2) = (&chain.levels[0], &chain.levels[1]);
        assert!(l1.reused && l1.faces() == m.faces.len() && l1.sidm == 0.0);
        assert!(!l2.reused && l2.faces() <= chain.floor_faces + 1 && l2.stop == BudgetStop::FloorReached);
        assert!(matches!(
            lod_chain(&m, &floor, &[0.1, 0.1], &opts, &mut |_, _| {}),
            Err(BudgetError::OutOfRange { option: "budgets", .. })
        ));
    }

    #[test]
    fn budgets_are_sorted_and_checked() {
        assert_eq!(sorted_budgets(&[0.1, 0.01, 0.03]).unwrap(), vec![0.01, 0.03, 0.1]);
        for bad in [&[0.1, 0.1][..], &[-0.01], &[f64::NAN], &[f64::INFINITY], &[]] {
            assert!(
                matches!(
                    sorted_budgets(bad),
                    Err(BudgetError::BadOption(_) | BudgetError::OutOfRange { .. })
                ),
                "{bad:?}"
            );
        }
    }
}

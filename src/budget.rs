//! The perceptual budget (SPEC §5): simplify while SIDM(source, current) stays ≤ B.
//!
//! ```text
//! H_p := entropy of the source                               (once)
//! run the decimator in its priority order, floor = --faces / --ratio (default 1 %)
//! every `batch` · F_source removed faces:                    (a checkpoint)
//!     SIDM := evaluator.evaluate(state)                      (incremental)
//!     SIDM ≤ B  → best := snapshot(state), fails := 0
//!     SIDM > B  → fails += 1; fails > patience → stop
//! floor reached → evaluate the final state too (it may lie between checkpoints)
//! failing segment := from best to the next evaluated state after it (which failed)
//! bisection on the number of replayed collapses k in that segment:
//!     lo := 0 (passes), hi := K (fails)
//!     while hi - lo > resolution: mid; replay from the lo state; SIDM ≤ B ? lo : hi
//! output := state(best + lo); SIDM re-evaluated from scratch on it, must be ≤ B
//! ```
//!
//! Snapshots are clones of the decimator and of the evaluator at the best passing
//! checkpoint; the decimator records its collapses, so any prefix after a snapshot is
//! replayed exactly ([`sidm_qem::Decimator::replay`]).

use crate::evaluator::{Evaluation, SidmEvaluator};
use crate::BudgetError;
use sidm_mesh::Mesh;
use sidm_qem::{Control, DecimateOptions, DecimateStats, Decimator, StateView, StopRule};
use sidm_saliency::{compare, CompareOptions, CurvatureKind, SaliencyMode};
use std::time::Instant;

/// Options of [`simplify_to_budget`] (the decimator's own options, with the floor, are
/// passed beside them).
#[derive(Debug, Clone, PartialEq)]
pub struct BudgetOptions {
    /// The SIDM budget B (≥ 0).
    pub budget: f64,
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
}

impl Default for BudgetOptions {
    fn default() -> Self {
        BudgetOptions {
            budget: 0.05,
            batch: 0.05,
            patience: 1,
            resolution: None,
            curvature: CurvatureKind::Taubin,
            bins: None,
        }
    }
}

/// Floor ratio used when `--budget` comes without `--faces` / `--ratio`.
pub const DEFAULT_FLOOR_RATIO: f64 = 0.01;

impl BudgetOptions {
    pub fn validate(&self) -> Result<(), BudgetError> {
        if !(self.budget.is_finite() && self.budget >= 0.0) {
            return Err(BudgetError::BadOption(format!("budget must be a finite number >= 0, got {}", self.budget)));
        }
        if !(self.batch > 0.0 && self.batch < 1.0) {
            return Err(BudgetError::BadOption(format!("batch must be in (0, 1), got {}", self.batch)));
        }
        if self.resolution == Some(0) {
            return Err(BudgetError::BadOption("resolution must be at least 1 collapse".into()));
        }
        if self.bins == Some(0) {
            return Err(BudgetError::BadOption("bins must be at least 1".into()));
        }
        Ok(())
    }
}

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

/// One evaluated state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Checkpoint {
    pub kind: CheckpointKind,
    pub faces: usize,
    pub vertices: usize,
    pub collapses: usize,
    /// Fraction of the source faces removed.
    pub removed: f64,
    pub sidm: f64,
    pub h_q: f64,
    pub passed: bool,
    /// Vertices whose Gaussian sums changed in this (incremental) evaluation.
    pub changed: usize,
    pub full_recompute: bool,
}

/// Why the run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BudgetStop {
    /// SIDM exceeded the budget for `patience + 1` checkpoints in a row.
    BudgetExceeded,
    /// The floor (`--faces` / `--ratio`) was reached within the budget.
    FloorReached,
    /// The decimator could not go further without breaking a guarantee.
    NoValidCollapse,
}

/// Milliseconds per phase.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BudgetTimes {
    /// Source saliency, entropy and the decimator's set-up.
    pub init: f64,
    /// Collapses (without the evaluations at checkpoints).
    pub collapse: f64,
    /// Incremental evaluations at checkpoints.
    pub saliency: f64,
    /// Replays and evaluations of the bisection.
    pub bisection: f64,
    /// From-scratch SIDM of the output.
    pub verify: f64,
}

/// The result of [`simplify_to_budget`].
#[derive(Debug, Clone)]
pub struct BudgetResult {
    pub mesh: Mesh,
    /// `vertex_birth[i]`: the source vertex output vertex `i` is.
    pub vertex_birth: Vec<u32>,
    pub stats: DecimateStats,
    pub budget: f64,
    pub h_source: f64,
    /// H of the output, from scratch.
    pub h_output: f64,
    /// SIDM of the output, from scratch (≤ budget).
    pub sidm: f64,
    pub bins: usize,
    /// The source, every batch checkpoint and the final state, in order.
    pub checkpoints: Vec<Checkpoint>,
    /// The states the bisection evaluated, in order.
    pub bisection: Vec<Checkpoint>,
    /// The state that was written.
    pub chosen: Checkpoint,
    pub stop: BudgetStop,
    pub floor_faces: usize,
    pub times: BudgetTimes,
}

/// A state that passed, kept for rollback.
#[derive(Clone)]
struct Snapshot {
    decimator: Decimator,
    eval: SidmEvaluator,
    checkpoint: Checkpoint,
}

struct SidmRule<'a> {
    every: usize,
    budget: f64,
    patience: usize,
    source_faces: usize,
    eval: SidmEvaluator,
    best: Snapshot,
    fails: usize,
    stopped: bool,
    checkpoints: Vec<Checkpoint>,
    error: Option<BudgetError>,
    saliency_ms: f64,
    progress: &'a mut dyn FnMut(&Checkpoint),
}

impl StopRule for SidmRule<'_> {
    fn checkpoint_every(&self) -> Option<usize> {
        Some(self.every)
    }

    fn at_checkpoint(&mut self, view: &StateView<'_>) -> Control {
        let t = Instant::now();
        let d = view.decimator();
        let ev = match self.eval.evaluate(d) {
            Ok(ev) => ev,
            Err(e) => {
                self.error = Some(e);
                return Control::Stop;
            }
        };
        let c = checkpoint(CheckpointKind::Batch, d, self.source_faces, &ev, self.budget);
        self.checkpoints.push(c);
        (self.progress)(&c);
        let control = if c.passed {
            self.fails = 0;
            let mut decimator = d.clone();
            decimator.reset_dirty();
            self.best = Snapshot { decimator, eval: self.eval.clone(), checkpoint: c };
            Control::Continue
        } else {
            self.fails += 1;
            if self.fails > self.patience {
                self.stopped = true;
                Control::Stop
            } else {
                Control::Continue
            }
        };
        self.saliency_ms += t.elapsed().as_secs_f64() * 1e3;
        control
    }
}

fn checkpoint(kind: CheckpointKind, d: &Decimator, source_faces: usize, ev: &Evaluation, budget: f64) -> Checkpoint {
    Checkpoint {
        kind,
        faces: d.face_count(),
        vertices: d.vertex_count(),
        collapses: d.collapses(),
        removed: 1.0 - d.face_count() as f64 / source_faces as f64,
        sidm: ev.sidm,
        h_q: ev.h_q,
        passed: ev.sidm <= budget,
        changed: ev.changed,
        full_recompute: ev.full,
    }
}

/// Simplify `mesh` (cleaned) to the largest reduction whose SIDM against it stays within
/// `opts.budget` (SPEC §5). `floor` holds the decimator's options; its face target is
/// the floor (without `target_faces`, `ratio` is used; callers pass
/// [`DEFAULT_FLOOR_RATIO`] when the user gave none). `progress` sees every evaluated
/// checkpoint as it happens.
pub fn simplify_to_budget(
    mesh: &Mesh,
    floor: &DecimateOptions,
    opts: &BudgetOptions,
    progress: &mut dyn FnMut(&Checkpoint),
) -> Result<BudgetResult, BudgetError> {
    opts.validate()?;
    let t0 = Instant::now();
    let source_faces = mesh.faces.len();
    let eval = SidmEvaluator::new(mesh, opts.curvature, opts.bins)?;
    let (h_p, bins) = (eval.h_p(), eval.bins());
    let dec_opts = DecimateOptions { record_collapses: true, ..floor.clone() };
    let decimator = Decimator::new(mesh, &dec_opts)?;
    let floor_faces = decimator.target();
    let source_cp = Checkpoint {
        kind: CheckpointKind::Source,
        faces: source_faces,
        vertices: decimator.vertex_count(),
        collapses: 0,
        removed: 0.0,
        sidm: 0.0,
        h_q: h_p,
        passed: true,
        changed: 0,
        full_recompute: true,
    };
    progress(&source_cp);
    let mut times = BudgetTimes { init: ms(t0), ..Default::default() };

    // The collapse loop with checkpoints.
    let t = Instant::now();
    let mut d = decimator.clone();
    let mut rule = SidmRule {
        every: ((opts.batch * source_faces as f64).ceil() as usize).max(1),
        budget: opts.budget,
        patience: opts.patience,
        source_faces,
        eval: eval.clone(),
        best: Snapshot { decimator, eval, checkpoint: source_cp },
        fails: 0,
        stopped: false,
        checkpoints: vec![source_cp],
        error: None,
        saliency_ms: 0.0,
        progress,
    };
    d.run(&mut rule);
    if let Some(e) = rule.error.take() {
        return Err(e);
    }
    times.saliency = rule.saliency_ms;
    let mut stop = if rule.stopped {
        BudgetStop::BudgetExceeded
    } else if d.stats().reached_target {
        BudgetStop::FloorReached
    } else {
        BudgetStop::NoValidCollapse
    };
    // The final state, when the decimator stopped between checkpoints.
    if !rule.stopped && d.collapses() > rule.checkpoints.last().map_or(0, |c| c.collapses) {
        let ts = Instant::now();
        let ev = rule.eval.evaluate(&d)?;
        let c = checkpoint(CheckpointKind::Final, &d, source_faces, &ev, opts.budget);
        rule.checkpoints.push(c);
        (rule.progress)(&c);
        if c.passed {
            let mut decimator = d.clone();
            decimator.reset_dirty();
            rule.best = Snapshot { decimator, eval: rule.eval.clone(), checkpoint: c };
        }
        times.saliency += ms(ts);
    }
    times.collapse = ms(t) - times.saliency;

    // Bisection inside the segment that failed after the best passing state.
    let tb = Instant::now();
    let best = rule.best.clone();
    let records = d.records();
    let after = rule.checkpoints.iter().find(|c| c.collapses > best.checkpoint.collapses).copied();
    let mut chosen = best.clone();
    let mut bisection = Vec::new();
    if let Some(fail) = after {
        if stop != BudgetStop::BudgetExceeded {
            // The floor was reached, but some state after the best one failed.
            stop = BudgetStop::BudgetExceeded;
        }
        let base = best.checkpoint.collapses;
        let width = fail.collapses - base;
        let resolution = opts.resolution.unwrap_or(((width as f64) * 0.01).ceil() as usize).max(1);
        let (mut lo, mut hi) = (0usize, width);
        while hi - lo > resolution {
            let mid = lo + (hi - lo) / 2;
            let mut state = chosen.clone();
            state.decimator.replay(&records[base + lo..base + mid])?;
            let ev = state.eval.evaluate(&state.decimator)?;
            let c = checkpoint(CheckpointKind::Bisection, &state.decimator, source_faces, &ev, opts.budget);
            bisection.push(c);
            if c.passed {
                lo = mid;
                state.checkpoint = c;
                chosen = state;
            } else {
                hi = mid;
            }
        }
    }
    times.bisection = ms(tb);

    // The output, verified from scratch.
    let tv = Instant::now();
    let (out, verified) = finish(mesh, &chosen, &best, opts, bins)?;
    times.verify = ms(tv);
    let (mesh_out, vertex_birth, stats, chosen_cp) = out;
    Ok(BudgetResult {
        mesh: mesh_out,
        vertex_birth,
        stats,
        budget: opts.budget,
        h_source: h_p,
        h_output: verified.h_other,
        sidm: verified.sidm,
        bins,
        checkpoints: rule.checkpoints,
        bisection,
        chosen: chosen_cp,
        stop,
        floor_faces,
        times,
    })
}

type Output = (Mesh, Vec<u32>, DecimateStats, Checkpoint);

/// Extract the chosen state and check its SIDM from scratch; if rounding put it over the
/// budget (the incremental and full sums agree to ~1e-13, so only a value within that of
/// B can), fall back to the best passing checkpoint, then to the source.
fn finish(
    source: &Mesh,
    chosen: &Snapshot,
    best: &Snapshot,
    opts: &BudgetOptions,
    bins: usize,
) -> Result<(Output, sidm_saliency::Comparison), BudgetError> {
    let copts = CompareOptions { curvature: opts.curvature, bins: Some(bins), mode: SaliencyMode::Exact };
    for snap in [chosen, best] {
        if snap.checkpoint.collapses == 0 {
            break;
        }
        let out = snap.decimator.to_decimated();
        let cmp = compare((&source.positions, &source.faces), (&out.mesh.positions, &out.mesh.faces), &copts)?;
        if cmp.sidm <= opts.budget {
            return Ok(((out.mesh, out.vertex_birth, out.stats, snap.checkpoint), cmp));
        }
    }
    // Nothing removed: the input itself (SIDM 0).
    let h = best.eval.h_p();
    let cmp = sidm_saliency::Comparison {
        h_source: h,
        h_other: h,
        sidm: 0.0,
        bins,
        diagonal: best.eval.diagonal(),
    };
    let mut stats = best.decimator.stats().clone();
    stats.output_faces = source.faces.len();
    stats.collapses = 0;
    let cp = Checkpoint {
        kind: CheckpointKind::Source,
        faces: source.faces.len(),
        vertices: source.positions.len(),
        collapses: 0,
        removed: 0.0,
        sidm: 0.0,
        h_q: h,
        passed: true,
        changed: 0,
        full_recompute: true,
    };
    Ok(((source.clone(), (0..source.positions.len() as u32).collect(), stats, cp), cmp))
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

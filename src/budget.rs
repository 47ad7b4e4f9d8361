//! The perceptual budget (SPEC §5): simplify while SIDM(source, current) stays ≤ B, and/or
//! (issue 8) while the image error 1 − mean SSIM stays ≤ E_img, and (§5.7) while the
//! two-sided Hausdorff max to the source stays ≤ E; every bound given must hold. An error
//! bound alone is a stop rule of its own (the largest reduction within it).
//!
//! ```text
//! H_p := entropy of the source (exact); render the source's views; its BVH   (once)
//! run the decimator in its priority order, floor = --faces / --ratio (default 1 %)
//! every `batch` · F_source removed faces:                    (a checkpoint)
//!     SIDM, H_max := estimates (SPEC §5.4; exact with estimates off)
//!     IMG  := 1 - mean SSIM(render(state), source's renders)  (24 views)
//!     pass  → best := snapshot(state), fails := 0
//!     fail  → fails += 1; fails > patience → stop
//! floor reached → evaluate the final state too (it may lie between checkpoints)
//! failing segment := from best to the next evaluated state after it (which failed,
//!                    exactly: if it passes exactly the run goes on from it)
//! bisection on the number of replayed collapses in that segment, down to the resolution
//! the state just past the boundary exact; the chosen one exact from scratch (where either
//!     contradicts its estimate, the bisection goes on from the exact value)
//! output := the chosen state: SIDM ≤ B, IMG ≤ E_img, H_max ≤ E, all from scratch
//! ```
//!
//! Snapshots are clones of the decimator at a checkpoint; the decimator records its
//! collapses, so any prefix after a snapshot is replayed exactly
//! ([`sidm_qem::Decimator::replay`]). Checkpoints are measured on worker threads while the
//! decimator collapses the next batches (`pipeline.rs`); the search around the boundary is
//! `search.rs`, the metrics `measures.rs`. Every value is independent of the overlap and of
//! the thread count, so the output is too.
//!
//! Everything from "run the decimator" to the output is [`Search::run`], which starts from
//! any passing snapshot: [`simplify_to_budget`] starts it from the source,
//! [`crate::lod_chain`] from the previous level of the chain (issue 6).

use crate::checkpoint::{ms, BudgetStop, BudgetTimes, Checkpoint};
use crate::evaluator::SidmEvaluator;
use crate::measures::Measures;
use crate::options::BudgetOptions;
use crate::pipeline::{overlap_allowed, Snapshot};
use crate::search::{Found, Search};
use crate::BudgetError;
use sidm_mesh::Mesh;
use sidm_qem::{DecimateOptions, DecimateStats, Decimator, StopReason};
use sidm_render::{ImageOptions, PreparedSource};
use sidm_spatial::ErrorSource;
use std::sync::Arc;
use std::time::Instant;

/// The result of [`simplify_to_budget`].
#[derive(Debug, Clone)]
pub struct BudgetResult {
    pub mesh: Mesh,
    /// `vertex_birth[i]`: the source vertex output vertex `i` is.
    pub vertex_birth: Vec<u32>,
    pub stats: DecimateStats,
    pub budget: Option<f64>,
    pub image_budget: Option<f64>,
    /// The geometric bound asked for (`None`: none; 1 is no bound either).
    pub max_error: Option<f64>,
    /// H of the source (with a SIDM budget).
    pub h_source: Option<f64>,
    /// H of the output, from scratch.
    pub h_output: Option<f64>,
    /// SIDM of the output, from scratch (≤ budget).
    pub sidm: Option<f64>,
    /// Image error of the output (≤ image budget).
    pub image_error: Option<f64>,
    /// Two-sided Hausdorff max of the output to the source, fraction of the source's
    /// diagonal, on the default sampling of [`sidm_spatial::two_sided_error`] (≤ the bound;
    /// `None` without one).
    pub hausdorff_max: Option<f64>,
    pub bins: Option<usize>,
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

/// Simplify `mesh` (cleaned) to the largest reduction within every bound of `opts`: SIDM
/// against it ≤ `opts.budget`, image error ≤ `opts.image_budget`, Hausdorff max ≤
/// `opts.max_error` (each when given; SPEC §5, §5.7). `floor` holds the decimator's
/// options; its face target is the floor (without `target_faces`, `ratio` is used; callers
/// pass [`crate::DEFAULT_FLOOR_RATIO`] when the user gave none). `progress` sees every
/// evaluated checkpoint as it happens.
pub fn simplify_to_budget(
    mesh: &Mesh,
    floor: &DecimateOptions,
    opts: &BudgetOptions,
    progress: &mut dyn FnMut(&Checkpoint),
) -> Result<BudgetResult, BudgetError> {
    simplify_with(mesh, floor, opts, progress, &|_| {})
}

/// [`simplify_to_budget`] with the metrics adjusted by `adjust` before the search (tests).
pub(crate) fn simplify_with(
    mesh: &Mesh,
    floor: &DecimateOptions,
    opts: &BudgetOptions,
    progress: &mut dyn FnMut(&Checkpoint),
    adjust: &dyn Fn(&mut Measures),
) -> Result<BudgetResult, BudgetError> {
    opts.validate()?;
    let t0 = Instant::now();
    let source_faces = mesh.faces.len();
    let dec_opts = DecimateOptions { record_collapses: true, ..floor.clone() };
    let search = Search::new(opts.batch, opts.patience, opts.resolution, source_faces);
    let ((sidm, image), built) = beside_decimator(
        mesh,
        &dec_opts,
        || {
            let sidm = opts.budget.map(|_| SidmEvaluator::new(mesh, opts.curvature, opts.bins)).transpose();
            let image = match opts.image_budget {
                Some(_) => PreparedSource::new(mesh, &ImageOptions::default()).map(|p| Some(Arc::new(p))),
                None => Ok(None),
            };
            (sidm, image)
        },
        |d| {
            // The first batch and the source's BVH while the source is measured (the
            // decimator's set-up is shorter).
            let ahead = search.ahead(&d);
            let geometry = opts.guard().map(|_| ErrorSource::new(mesh).map(Arc::new)).transpose();
            (d, ahead, geometry)
        },
    );
    let (sidm, image) = (sidm?, image?);
    let (decimator, ahead, geometry) = built?;
    let budgets = (opts.budget, opts.image_budget);
    let mut measures = Measures::new(sidm, image, geometry?, budgets, opts.guard(), opts.estimates);
    adjust(&mut measures);
    let h_p = measures.sidm.as_ref().map(|e| e.h_p());
    let bins = measures.sidm.as_ref().map(|e| e.bins());
    let floor_faces = decimator.target();
    let source_cp = measures.source_checkpoint(mesh);
    progress(&source_cp);
    let init = ms(t0);

    let start = Snapshot { decimator, checkpoint: source_cp };
    let found = search.run(start, Some(ahead), measures, progress)?;
    let mut times = found.times;
    times.init = init;
    let (mesh_out, vertex_birth, stats) = output(mesh, &found);
    Ok(BudgetResult {
        mesh: mesh_out,
        vertex_birth,
        stats,
        budget: opts.budget,
        image_budget: opts.image_budget,
        max_error: opts.max_error,
        h_source: h_p,
        h_output: found.chosen.checkpoint.h_q,
        sidm: found.chosen.checkpoint.sidm,
        image_error: found.chosen.checkpoint.image_error,
        hausdorff_max: found.chosen.checkpoint.hausdorff_max,
        bins,
        checkpoints: found.checkpoints,
        bisection: found.bisection,
        chosen: found.chosen.checkpoint,
        stop: found.stop,
        floor_faces,
        times,
    })
}

/// The chosen state as a mesh (the input itself when nothing was removed), its birth map
/// and the decimator's statistics with the search's stop reason.
fn output(source: &Mesh, found: &Found) -> (Mesh, Vec<u32>, DecimateStats) {
    let d = &found.chosen.decimator;
    let (mesh, birth, mut stats) = if d.collapses() == 0 {
        let mut stats = d.stats().clone();
        stats.output_faces = source.faces.len();
        stats.output_vertices = source.positions.len();
        stats.collapses = 0;
        (source.clone(), (0..source.positions.len() as u32).collect(), stats)
    } else {
        let out = d.to_decimated();
        (out.mesh, out.vertex_birth, out.stats)
    };
    // The output is a snapshot of a run that went on: its decimator's own reason says
    // nothing (a copy taken mid-run, or the first batch's stop); the search's does.
    stats.reason = match found.stop {
        BudgetStop::BudgetExceeded => StopReason::RuleStopped,
        BudgetStop::FloorReached => StopReason::TargetReached,
        BudgetStop::NoValidCollapse => StopReason::NoValidCollapse,
    };
    (mesh, birth, stats)
}

/// `Decimator::new(mesh, opts)`, then `then` on it, on a scoped thread while `source_work`
/// (the source's saliency, renders) runs on this one (in sequence inside a rayon worker);
/// both results are returned, so the caller reports errors in its own order.
pub(crate) fn beside_decimator<A: Send, R: Send>(
    mesh: &Mesh,
    opts: &DecimateOptions,
    source_work: impl FnOnce() -> A,
    then: impl FnOnce(Decimator) -> R + Send,
) -> (A, Result<R, sidm_qem::QemError>) {
    if !overlap_allowed() {
        let a = source_work();
        return (a, Decimator::new(mesh, opts).map(then));
    }
    std::thread::scope(|s| {
        let d = s.spawn(|| Decimator::new(mesh, opts).map(then));
        let a = source_work();
        (a, d.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic)))
    })
}

//! The perceptual budget (SPEC §5): simplify while SIDM(source, current) stays ≤ B, and/or
//! (issue 8) while the image error 1 − mean SSIM stays ≤ E; with both, both must hold.
//!
//! ```text
//! H_p := entropy of the source; render the source's views    (once)
//! run the decimator in its priority order, floor = --faces / --ratio (default 1 %)
//! every `batch` · F_source removed faces:                    (a checkpoint)
//!     SIDM := evaluator.evaluate(state)                      (incremental)
//!     IMG  := 1 - mean SSIM(render(state), source's renders)  (24 views)
//!     pass  → best := snapshot(state), fails := 0              (pass: SIDM ≤ B and IMG ≤ E)
//!     fail  → fails += 1; fails > patience → stop
//! floor reached → evaluate the final state too (it may lie between checkpoints)
//! failing segment := from best to the next evaluated state after it (which failed)
//! bisection on the number of replayed collapses k in that segment:
//!     lo := 0 (passes), hi := K (fails)
//!     while hi - lo > resolution: mid; replay from the lo state; SIDM ≤ B ? lo : hi
//! output := state(best + lo); SIDM re-evaluated from scratch on it, must be ≤ B
//! ```
//!
//! Snapshots are clones of the decimator at a checkpoint; the decimator records its
//! collapses, so any prefix after a snapshot is replayed exactly
//! ([`sidm_qem::Decimator::replay`]). There is one shared evaluator: it follows whichever
//! state it is given (a later checkpoint, or an earlier bisection state), see
//! `evaluator.rs`; a pipelined copy's evaluator replaces it once that copy's verdict is
//! taken.
//!
//! Pipelining: a checkpoint's snapshot is measured on a worker thread while the decimator
//! collapses the next batches; up to `MAX_IN_FLIGHT` checkpoints are measured at once.
//! While one is in flight, the next is measured by a blank copy of the metrics linked to
//! it ([`crate::evaluator::Link`]): it waits for its predecessor's curvature (published
//! first) and, for a partial update, its sums (published before the suppression), and
//! does the expensive part of its own update in between, so the serial parts of one
//! measurement fill the cores the others leave idle. Verdicts are taken one by one in
//! checkpoint order; measurements started after the verdict that ends the run are
//! discarded (as is the batch collapsed meanwhile). Every measurement is bit for bit the
//! one evaluator following the same states in order would make, so the output does not
//! depend on the overlap, the in-flight limit or the thread count.
//!
//! Everything from "run the decimator" to the bisection is [`Search::run`], which starts
//! from any passing snapshot: [`simplify_to_budget`] starts it from the source,
//! [`crate::lod_chain`] from the previous level of the chain (issue 6).

use crate::evaluator::{CurvatureState, Evaluation, Link, SidmEvaluator};
use crate::BudgetError;
use sidm_mesh::Mesh;
use sidm_qem::{
    Control, DecimateOptions, DecimateStats, Decimated, Decimator, FirstCheckpoint, StateView, StopReason,
    StopRule,
};
use sidm_render::{ImageOptions, PreparedSource};
use sidm_saliency::CurvatureKind;
use sidm_saliency::GaussianSums;
use std::sync::mpsc::{channel, Receiver};
use std::sync::Arc;
use std::time::Instant;

/// Options of [`simplify_to_budget`] (the decimator's own options, with the floor, are
/// passed beside them).
#[derive(Debug, Clone, PartialEq)]
pub struct BudgetOptions {
    /// The SIDM budget B (≥ 0); `None`: SIDM is not measured.
    pub budget: Option<f64>,
    /// The image-error budget E (≥ 0) on 1 − mean SSIM over the views of
    /// [`sidm_render::ImageOptions`]; `None`: no image check.
    pub image_budget: Option<f64>,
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
            budget: Some(0.05),
            image_budget: None,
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
        if self.budget.is_none() && self.image_budget.is_none() {
            return Err(BudgetError::BadOption("give a budget, an image budget or both".into()));
        }
        for (name, b) in [("budget", self.budget), ("image-budget", self.image_budget)] {
            if let Some(b) = b {
                if !(b.is_finite() && b >= 0.0) {
                    return Err(BudgetError::BadOption(format!(
                        "{name} must be a finite number >= 0, got {b}"
                    )));
                }
            }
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
    /// SIDM against the source (infinite when the state's saliency is degenerate);
    /// `None` without a SIDM budget.
    pub sidm: Option<f64>,
    pub h_q: Option<f64>,
    /// 1 − mean SSIM against the source; `None` without an image budget.
    pub image_error: Option<f64>,
    /// Every given budget holds.
    pub passed: bool,
    /// Vertices whose Gaussian sums changed in this (incremental) evaluation.
    pub changed: usize,
    pub full_recompute: bool,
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
    /// Source saliency, entropy and the decimator's set-up.
    pub init: f64,
    /// The collapse loop, without the time it waited for a checkpoint's measurement
    /// (measurements overlap the next batch's collapses on another thread).
    pub collapse: f64,
    /// SIDM evaluations at checkpoints, summed (on worker threads; up to three overlap,
    /// so the sum can exceed the wall time of the chain).
    pub saliency: f64,
    /// Renders and SSIM at checkpoints.
    pub image: f64,
    /// Replays and evaluations of the bisection.
    pub bisection: f64,
    /// From-scratch SIDM (and image error) of the output.
    pub verify: f64,
}

/// The result of [`simplify_to_budget`].
#[derive(Debug, Clone)]
pub struct BudgetResult {
    pub mesh: Mesh,
    /// `vertex_birth[i]`: the source vertex output vertex `i` is.
    pub vertex_birth: Vec<u32>,
    pub stats: DecimateStats,
    pub budget: Option<f64>,
    pub image_budget: Option<f64>,
    /// H of the source (with a SIDM budget).
    pub h_source: Option<f64>,
    /// H of the output, from scratch.
    pub h_output: Option<f64>,
    /// SIDM of the output, from scratch (≤ budget).
    pub sidm: Option<f64>,
    /// Image error of the output (≤ image budget).
    pub image_error: Option<f64>,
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

/// The metrics of one run: SIDM (incremental state) and/or the image error (the source's
/// renders, shared by every clone).
#[derive(Clone)]
pub(crate) struct Measures {
    pub(crate) sidm: Option<SidmEvaluator>,
    pub(crate) image: Option<Arc<PreparedSource>>,
    pub(crate) budget: Option<f64>,
    pub(crate) image_budget: Option<f64>,
}

/// What measuring one state found.
struct Measured {
    sidm: Option<Evaluation>,
    image: Option<f64>,
    saliency_ms: f64,
    image_ms: f64,
}

impl Measures {
    /// The same metrics without any measured state (see [`SidmEvaluator::blank`]).
    fn blank(&self) -> Measures {
        Measures {
            sidm: self.sidm.as_ref().map(SidmEvaluator::blank),
            image: self.image.clone(),
            budget: self.budget,
            image_budget: self.image_budget,
        }
    }

    /// The metrics of `d`'s state from scratch on the compacted mesh
    /// ([`SidmEvaluator::evaluate_compact`]; the metrics' state is left alone).
    fn measure_compact(&self, d: &Decimator) -> Result<Measured, BudgetError> {
        let t = Instant::now();
        let sidm = self.sidm.as_ref().map(|e| e.evaluate_compact(d)).transpose()?;
        self.with_image(d, sidm, ms(t))
    }

    /// The metrics of `d`'s state, in the pipeline ([`SidmEvaluator::evaluate_linked`]).
    fn measure_linked(&mut self, d: &Decimator, link: Link<'_>) -> Result<Measured, BudgetError> {
        let t = Instant::now();
        let sidm = self.sidm.as_mut().map(|e| e.evaluate_linked(d, link)).transpose()?;
        self.with_image(d, sidm, ms(t))
    }

    /// The SIDM part measured in `saliency_ms`, completed with the image error.
    fn with_image(
        &self,
        d: &Decimator,
        sidm: Option<Evaluation>,
        saliency_ms: f64,
    ) -> Result<Measured, BudgetError> {
        let t = Instant::now();
        let image = match &self.image {
            Some(p) => Some(p.compare(&d.to_mesh())?.error()),
            None => None,
        };
        Ok(Measured { sidm, image, saliency_ms, image_ms: ms(t) })
    }

    fn checkpoint(
        &self,
        kind: CheckpointKind,
        d: &Decimator,
        source_faces: usize,
        m: &Measured,
    ) -> Checkpoint {
        let sidm = m.sidm.map(|e| e.sidm);
        let passed = self.budget.zip(sidm).is_none_or(|(b, s)| s <= b)
            && self.image_budget.zip(m.image).is_none_or(|(b, e)| e <= b);
        Checkpoint {
            kind,
            faces: d.face_count(),
            vertices: d.vertex_count(),
            collapses: d.collapses(),
            removed: 1.0 - d.face_count() as f64 / source_faces as f64,
            sidm,
            h_q: m.sidm.map(|e| e.h_q),
            image_error: m.image,
            passed,
            changed: m.sidm.map_or(0, |e| e.changed),
            full_recompute: m.sidm.is_some_and(|e| e.full),
        }
    }
}

/// A state that passed, kept for rollback.
#[derive(Clone)]
pub(crate) struct Snapshot {
    pub(crate) decimator: Decimator,
    pub(crate) checkpoint: Checkpoint,
}

/// What measuring one checkpoint gives back: the metrics (moved in and back out), the
/// clone of the decimator they measured, and the result.
type JobResult = (Measures, Decimator, Result<Measured, BudgetError>);

/// One checkpoint's measurement: running on a worker thread, or already done.
enum Job {
    Thread(std::thread::JoinHandle<JobResult>),
    Done(Box<JobResult>),
}

impl Job {
    fn join(self) -> JobResult {
        match self {
            Job::Thread(h) => h.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic)),
            Job::Done(r) => *r,
        }
    }
}

/// A measurement in flight: from the shared metrics (they come back with the result), or
/// from a blank copy linked to the measurement before it (its metrics replace the shared
/// ones once its verdict is taken).
struct Pending {
    kind: CheckpointKind,
    job: Job,
    mode: Mode,
}

/// Which metrics measure a state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// The shared metrics, once every earlier verdict is taken.
    Shared,
    /// A blank copy linked to the measurement before it; its metrics become the shared ones.
    Linked,
    /// From scratch on the compacted mesh ([`SidmEvaluator::evaluate_compact`]), for a state
    /// with at most `1 / COMPACT_BELOW` of the source's vertices alive: independent of every
    /// other measurement, and the shared metrics stay where they are.
    Compact,
}

/// See [`Mode::Compact`]: nefertiti's checkpoints from 80 % removed on.
const COMPACT_BELOW: usize = 4;

/// A state measured from scratch on its compacted mesh ([`Mode::Compact`]).
fn is_small(d: &Decimator) -> bool {
    d.vertex_count() * COMPACT_BELOW <= d.positions().len()
}

/// Where the most recently started measurement publishes its state (see `Link`).
struct Published {
    curvature: Receiver<Arc<CurvatureState>>,
    sums: Receiver<Arc<GaussianSums>>,
}

/// Measurements running at once, at most; more than one only while the extra ones fit in
/// `EXTRA_SNAPSHOT_BYTES` (each holds a snapshot of the decimator and its evaluation's
/// arrays, about `EVALUATION_BYTES_PER_VERTEX` per source vertex, counted from what it
/// allocates: sums 128, Gaussians 64, normalised maps 40, positions 24, curvature and
/// saliency 16, face slots and scratch the rest). The limit changes when
/// verdicts are taken, never a measured value. Dragon `--budget 0.05`: three in flight,
/// peak RSS 833 → 1387 MB against one.
const MAX_IN_FLIGHT: usize = 3;
const EXTRA_SNAPSHOT_BYTES: usize = 1 << 30;
const EVALUATION_BYTES_PER_VERTEX: usize = 320;

/// The in-flight limit for measurements of `bytes` each.
fn in_flight_limit(bytes: usize) -> usize {
    (1 + EXTRA_SNAPSHOT_BYTES / bytes.max(1)).min(MAX_IN_FLIGHT)
}

/// Overlap work on a plain thread only when not called from a rayon worker: a worker
/// blocked waiting for a thread that needs the (busy) pool would deadlock it, e.g. the
/// files of `sidm lod` running in parallel. There the work runs in sequence.
fn overlap_allowed() -> bool {
    rayon::current_thread_index().is_none()
}

struct BudgetRule<'a> {
    every: usize,
    patience: usize,
    source_faces: usize,
    /// `None` while a [`Job`] holds them.
    measures: Option<Measures>,
    /// The metrics' constants, for blank copies (`measures` may be in flight).
    blank: Measures,
    /// Oldest first.
    pending: std::collections::VecDeque<Pending>,
    /// What the most recently started measurement publishes.
    published: Option<Published>,
    /// Measurements allowed in flight ([`in_flight_limit`]).
    in_flight: usize,
    best: Snapshot,
    fails: usize,
    stopped: bool,
    checkpoints: Vec<Checkpoint>,
    error: Option<BudgetError>,
    times: BudgetTimes,
    /// Time the collapse loop waited for a checkpoint's measurement, ms.
    waited: f64,
    progress: &'a mut dyn FnMut(&Checkpoint),
}

impl BudgetRule<'_> {
    /// Start measuring a snapshot (clone) of `d` on a worker thread; the decimator goes on
    /// meanwhile (inside a rayon worker: measured right here). A small state is measured
    /// from scratch on its compacted mesh ([`Mode::Compact`]); otherwise, with a
    /// measurement in flight (and `pipelined`), a blank copy of the metrics linked to it
    /// measures the state; otherwise the shared metrics do, once every pending verdict is
    /// taken.
    fn start(&mut self, kind: CheckpointKind, d: &Decimator, pipelined: bool) -> Result<(), BudgetError> {
        self.start_with(kind, d, None, pipelined)
    }

    /// [`BudgetRule::start`] with the snapshot made already (a copy of `d`) when given.
    fn start_with(
        &mut self,
        kind: CheckpointKind,
        d: &Decimator,
        snap: Option<Decimator>,
        pipelined: bool,
    ) -> Result<(), BudgetError> {
        let mode = if is_small(d) {
            Mode::Compact
        } else if pipelined && !self.pending.is_empty() {
            Mode::Linked
        } else {
            Mode::Shared
        };
        while !self.pending.is_empty() && (mode == Mode::Shared || self.pending.len() >= self.in_flight) {
            self.finish_one()?;
            if self.stopped {
                return Ok(());
            }
        }
        let mut snap = snap.unwrap_or_else(|| d.clone());
        snap.reset_dirty();
        let mut measures = if mode == Mode::Shared {
            self.measures.take().expect("every shared measurement finished")
        } else {
            self.blank.blank()
        };
        if mode == Mode::Compact {
            // Nothing to link to: a later state is at least as small.
            self.published = None;
            let job = move || {
                let m = measures.measure_compact(&snap);
                (measures, snap, m)
            };
            return self.spawn(kind, mode, job);
        }
        let (curvature_tx, curvature_rx) = channel();
        let (sums_tx, sums_rx) = channel();
        let last = if mode == Mode::Linked { self.published.take() } else { None };
        self.published = Some(Published { curvature: curvature_rx, sums: sums_rx });
        let job = move || {
            let (last_curvature, last_sums) = match last {
                Some(p) => (Some(p.curvature), Some(p.sums)),
                None => (None, None),
            };
            // A dropped sender (the measurement before failed): `None`, recomputed from
            // scratch. A dropped receiver (the next one was discarded): nobody to tell.
            let link = Link {
                last_curvature: Box::new(move || last_curvature.and_then(|r| r.recv().ok())),
                last_sums: Box::new(move || last_sums.and_then(|r| r.recv().ok())),
                publish_curvature: Some(Box::new(move |c| drop(curvature_tx.send(c)))),
                publish_sums: Some(Box::new(move |s| drop(sums_tx.send(s)))),
            };
            let m = measures.measure_linked(&snap, link);
            (measures, snap, m)
        };
        self.spawn(kind, mode, job)
    }

    /// Run `job` on a worker thread (inside a rayon worker: right here) and queue it.
    fn spawn(
        &mut self,
        kind: CheckpointKind,
        mode: Mode,
        job: impl FnOnce() -> JobResult + Send + 'static,
    ) -> Result<(), BudgetError> {
        let job = if overlap_allowed() {
            Job::Thread(std::thread::spawn(job))
        } else {
            // In sequence: the collapse loop waits for all of it.
            let t = Instant::now();
            let done = job();
            self.waited += ms(t);
            Job::Done(Box::new(done))
        };
        self.pending.push_back(Pending { kind, job, mode });
        Ok(())
    }

    /// Take every pending verdict, in order; after one that stops the run, the rest are
    /// discarded (the sequential loop would not have measured them).
    fn finish(&mut self) -> Result<(), BudgetError> {
        while !self.pending.is_empty() {
            if self.stopped {
                let t = Instant::now();
                for p in std::mem::take(&mut self.pending) {
                    // Only the oldest pending measurement can use the shared metrics.
                    debug_assert!(p.mode != Mode::Shared, "a shared measurement queued behind another");
                    // Discarded, errors too: the sequential loop would not have measured it.
                    let _ = p.job.join();
                }
                self.waited += ms(t);
                return Ok(());
            }
            self.finish_one()?;
        }
        Ok(())
    }

    /// Wait for the oldest pending measurement, record its checkpoint, keep its snapshot
    /// when it passes, count failures (SPEC §5 step 5).
    fn finish_one(&mut self) -> Result<(), BudgetError> {
        let Some(p) = self.pending.pop_front() else { return Ok(()) };
        let t = Instant::now();
        let (measures, snap, m) = p.job.join();
        self.waited += ms(t);
        let m = match m {
            Ok(m) => m,
            Err(e) => {
                if p.mode == Mode::Shared {
                    self.measures = Some(measures);
                }
                return Err(e);
            }
        };
        // A linked copy's metrics now follow the newest state measured; a compact
        // measurement leaves the shared ones where they are.
        if p.mode != Mode::Compact {
            self.measures = Some(measures);
        }
        self.times.saliency += m.saliency_ms;
        self.times.image += m.image_ms;
        let measures = self.measures.as_ref().expect("just put back");
        let c = measures.checkpoint(p.kind, &snap, self.source_faces, &m);
        self.checkpoints.push(c);
        (self.progress)(&c);
        if c.passed {
            self.fails = 0;
            self.best = Snapshot { decimator: snap, checkpoint: c };
        } else if p.kind == CheckpointKind::Batch {
            self.fails += 1;
            self.stopped = self.fails > self.patience;
        }
        Ok(())
    }
}

impl StopRule for BudgetRule<'_> {
    fn checkpoint_every(&self) -> Option<usize> {
        Some(self.every)
    }

    /// The verdicts that are due decide; this checkpoint's measurement starts and runs
    /// while the next batches collapse (a verdict that stops the run wastes them).
    fn at_checkpoint(&mut self, view: &StateView<'_>) -> Control {
        if let Err(e) = self.start(CheckpointKind::Batch, view.decimator(), true) {
            self.error = Some(e);
            return Control::Stop;
        }
        if self.stopped {
            return Control::Stop;
        }
        Control::Continue
    }
}

/// Simplify `mesh` (cleaned) to the largest reduction whose SIDM against it stays within
/// `opts.budget` and whose image error stays within `opts.image_budget` (each when given;
/// SPEC §5). `floor` holds the decimator's options; its face target is the floor (without
/// `target_faces`, `ratio` is used; callers pass [`DEFAULT_FLOOR_RATIO`] when the user gave
/// none). `progress` sees every evaluated checkpoint as it happens.
pub fn simplify_to_budget(
    mesh: &Mesh,
    floor: &DecimateOptions,
    opts: &BudgetOptions,
    progress: &mut dyn FnMut(&Checkpoint),
) -> Result<BudgetResult, BudgetError> {
    opts.validate()?;
    let t0 = Instant::now();
    let source_faces = mesh.faces.len();
    let dec_opts = DecimateOptions { record_collapses: true, ..floor.clone() };
    let search = Search {
        every: checkpoint_spacing(opts.batch, source_faces),
        patience: opts.patience,
        resolution: opts.resolution,
        source_faces,
    };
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
            // The first batch while the source is measured (the decimator's set-up is shorter).
            let ahead = search.ahead(&d);
            (d, ahead)
        },
    );
    let measures =
        Measures { sidm: sidm?, image: image?, budget: opts.budget, image_budget: opts.image_budget };
    let h_p = measures.sidm.as_ref().map(|e| e.h_p());
    let bins = measures.sidm.as_ref().map(|e| e.bins());
    let (decimator, ahead) = built?;
    let floor_faces = decimator.target();
    let source_cp = source_checkpoint(mesh, &measures);
    progress(&source_cp);
    let init = ms(t0);

    let start = Snapshot { decimator, checkpoint: source_cp };
    let found = search.run(start, Some(ahead), measures, progress)?;
    let mut times = found.times;
    times.init = init;

    // The output, verified from scratch.
    let tv = Instant::now();
    let (mesh_out, vertex_birth, mut stats, chosen_cp, verified) =
        finish(mesh, &found.chosen, &found.best, &found.measures, opts)?;
    // The output is a snapshot of a run that went on: its decimator's own reason says
    // nothing (a copy taken mid-run, or the first batch's stop); the search's does.
    stats.reason = match found.stop {
        BudgetStop::BudgetExceeded => StopReason::RuleStopped,
        BudgetStop::FloorReached => StopReason::TargetReached,
        BudgetStop::NoValidCollapse => StopReason::NoValidCollapse,
    };
    times.verify = ms(tv);
    Ok(BudgetResult {
        mesh: mesh_out,
        vertex_birth,
        stats,
        budget: opts.budget,
        image_budget: opts.image_budget,
        h_source: h_p,
        h_output: verified.h_output,
        sidm: verified.sidm,
        image_error: verified.image_error,
        bins,
        checkpoints: found.checkpoints,
        bisection: found.bisection,
        chosen: chosen_cp,
        stop: found.stop,
        floor_faces,
        times,
    })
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

/// The first batch, collapsed while the source is measured: the decimator stopped at the
/// first checkpoint (or at its target before one) and a copy of it to measure. The
/// checkpoints after it fall where one uninterrupted run puts them
/// ([`Decimator::run_scheduled`] from the source's face count); made by [`Search::ahead`].
pub(crate) struct Ahead {
    decimator: Decimator,
    first: Option<Decimator>,
    /// Time of those collapses and copies, ms.
    ms: f64,
}

/// Checkpoint spacing in removed faces: `batch` of the source faces, at least 1.
pub(crate) fn checkpoint_spacing(batch: f64, source_faces: usize) -> usize {
    ((batch * source_faces as f64).ceil() as usize).max(1)
}

/// The SPEC §5 search (steps 2–6) from one passing state: collapses with a checkpoint every
/// `every` removed faces, patience, then bisection inside the segment that failed after the
/// best passing state. The budgets are those of the start snapshot's [`Measures`].
pub(crate) struct Search {
    pub(crate) every: usize,
    pub(crate) patience: usize,
    pub(crate) resolution: Option<usize>,
    pub(crate) source_faces: usize,
}

/// What [`Search::run`] found.
pub(crate) struct Found {
    /// The largest passing reduction (best passing checkpoint + bisection).
    pub(crate) chosen: Snapshot,
    /// The best passing checkpoint (the fallback when `chosen` fails its from-scratch check).
    pub(crate) best: Snapshot,
    /// The metrics, following the last state they measured.
    pub(crate) measures: Measures,
    /// The start, every batch checkpoint and the final state, in order.
    pub(crate) checkpoints: Vec<Checkpoint>,
    pub(crate) bisection: Vec<Checkpoint>,
    pub(crate) stop: BudgetStop,
    /// `collapse`, `saliency`, `image` and `bisection` (the caller fills the rest).
    pub(crate) times: BudgetTimes,
}

impl Search {
    /// The first batch of a search from `source`, on this search's checkpoint spacing.
    pub(crate) fn ahead(&self, source: &Decimator) -> Ahead {
        let t = Instant::now();
        let mut decimator = source.clone();
        decimator.run_scheduled(&mut FirstCheckpoint(self.every), source.face_count());
        let first = (decimator.stats().reason == StopReason::RuleStopped).then(|| decimator.clone());
        Ahead { decimator, first, ms: ms(t) }
    }

    /// `ahead`: the first batch already collapsed from `start` ([`Search::ahead`]).
    pub(crate) fn run(
        &self,
        start: Snapshot,
        ahead: Option<Ahead>,
        measures: Measures,
        progress: &mut dyn FnMut(&Checkpoint),
    ) -> Result<Found, BudgetError> {
        // The collapse loop with checkpoints.
        let t = Instant::now();
        let origin = start.decimator.face_count();
        let (mut d, first, ahead_ms) = match ahead {
            Some(a) => (a.decimator, a.first, a.ms),
            None => (start.decimator.clone(), None, 0.0),
        };
        let mut rule = BudgetRule {
            every: self.every,
            patience: self.patience,
            source_faces: self.source_faces,
            blank: measures.blank(),
            measures: Some(measures),
            pending: std::collections::VecDeque::new(),
            published: None,
            in_flight: in_flight_limit(
                start.decimator.memory_bytes()
                    + EVALUATION_BYTES_PER_VERTEX * start.decimator.positions().len(),
            ),
            checkpoints: vec![start.checkpoint],
            best: start,
            fails: 0,
            stopped: false,
            error: None,
            times: BudgetTimes::default(),
            waited: 0.0,
            progress,
        };
        // The first checkpoint's measurement, when collapsed ahead, starts as
        // `at_checkpoint` would start it.
        let started = match first {
            Some(snap) => rule.start_with(CheckpointKind::Batch, &d, Some(snap), true),
            None => Ok(()),
        };
        match started {
            Ok(()) => {
                d.run_scheduled(&mut rule, origin);
            }
            Err(e) => rule.error = Some(e),
        }
        let last = rule.finish();
        if let Some(e) = rule.error.take() {
            return Err(e);
        }
        last?;
        let mut stop = if rule.stopped {
            BudgetStop::BudgetExceeded
        } else if d.stats().reached_target {
            BudgetStop::FloorReached
        } else {
            BudgetStop::NoValidCollapse
        };
        // The final state, when the decimator stopped between checkpoints.
        if !rule.stopped && d.collapses() > rule.checkpoints.last().map_or(0, |c| c.collapses) {
            rule.start(CheckpointKind::Final, &d, false)?;
            rule.finish()?;
        }
        let mut times = rule.times;
        times.collapse = ms(t) - rule.waited + ahead_ms;
        let mut measures = rule.measures.take().expect("no measurement pending");

        // Bisection inside the segment that failed after the best passing state.
        let tb = Instant::now();
        let best = rule.best;
        let records = d.records();
        let after = rule.checkpoints.iter().find(|c| c.collapses > best.checkpoint.collapses).copied();
        let mut chosen = best.clone();
        let mut bisection = Vec::new();
        if let Some(fail) = after {
            // Some state after the best one failed (even if the floor was reached later).
            stop = BudgetStop::BudgetExceeded;
            let base = best.checkpoint.collapses;
            let width = fail.collapses - base;
            let resolution = self.resolution.unwrap_or(((width as f64) * 0.01).ceil() as usize).max(1);
            let (mut lo, mut hi) = (0usize, width);
            while hi - lo > resolution {
                let mid = lo + (hi - lo) / 2;
                let mut state = chosen.clone();
                state.decimator.replay(&records[base + lo..base + mid])?;
                // A small state (the usual case, near the largest reductions) from scratch on
                // its compacted mesh; a larger one by the shared metrics.
                let m = if is_small(&state.decimator) {
                    measures.measure_compact(&state.decimator)?
                } else {
                    measures.measure_linked(&state.decimator, Link::none())?
                };
                let c =
                    measures.checkpoint(CheckpointKind::Bisection, &state.decimator, self.source_faces, &m);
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
        Ok(Found { chosen, best, measures, checkpoints: rule.checkpoints, bisection, stop, times })
    }
}

pub(crate) fn source_checkpoint(mesh: &Mesh, m: &Measures) -> Checkpoint {
    Checkpoint {
        kind: CheckpointKind::Source,
        faces: mesh.faces.len(),
        vertices: mesh.positions.len(),
        collapses: 0,
        removed: 0.0,
        sidm: m.sidm.as_ref().map(|_| 0.0),
        h_q: m.sidm.as_ref().map(|e| e.h_p()),
        image_error: m.image.as_ref().map(|_| 0.0),
        passed: true,
        changed: 0,
        full_recompute: true,
    }
}

/// The output's metrics measured from scratch.
pub(crate) struct Verified {
    pub(crate) sidm: Option<f64>,
    pub(crate) h_output: Option<f64>,
    pub(crate) image_error: Option<f64>,
}

/// Extract the chosen state and check it from scratch; if rounding put it over a budget
/// (the incremental and full sums agree to ~1e-13, so only a value within that of B can),
/// fall back to the best passing checkpoint, then to the source.
fn finish(
    source: &Mesh,
    chosen: &Snapshot,
    best: &Snapshot,
    measures: &Measures,
    opts: &BudgetOptions,
) -> Result<(Mesh, Vec<u32>, DecimateStats, Checkpoint, Verified), BudgetError> {
    if let Some((i, out, v)) = verify_first(&[chosen, best], 0, measures, opts)? {
        let snap = [chosen, best][i];
        return Ok((out.mesh, out.vertex_birth, out.stats, snap.checkpoint, v));
    }
    // Nothing removed: the input itself.
    let cp = source_checkpoint(source, measures);
    let mut stats = best.decimator.stats().clone();
    stats.output_faces = source.faces.len();
    stats.output_vertices = source.positions.len();
    stats.collapses = 0;
    let v = Verified { sidm: cp.sidm, h_output: cp.h_q, image_error: cp.image_error };
    Ok((source.clone(), (0..source.positions.len() as u32).collect(), stats, cp, v))
}

/// Check `candidates` from scratch, in order, against the budgets of `opts`; stop at the
/// first one with no more than `start_collapses` collapses (the start state, verified
/// before). Returns the index of the first that holds every budget, its compacted mesh and
/// its metrics, or `None`.
pub(crate) fn verify_first(
    candidates: &[&Snapshot],
    start_collapses: usize,
    m: &Measures,
    opts: &BudgetOptions,
) -> Result<Option<(usize, Decimated, Verified)>, BudgetError> {
    for (i, snap) in candidates.iter().enumerate() {
        if snap.checkpoint.collapses <= start_collapses {
            break;
        }
        let out = snap.decimator.to_decimated();
        // The output's saliency from scratch; H_p was computed from scratch at the start
        // (the same computation `compare` would repeat). A degenerate output (infinite
        // SIDM) fails the budget like any other.
        let cmp = match (&m.sidm, opts.budget) {
            (Some(e), Some(_)) => {
                let ev = e.evaluate_mesh(&out.mesh)?;
                Some((ev.sidm, ev.h_q))
            }
            _ => None,
        };
        let image = m.image.as_ref().map(|p| p.compare(&out.mesh).map(|e| e.error())).transpose()?;
        let ok = opts.budget.zip(cmp).is_none_or(|(b, (s, _))| s <= b)
            && opts.image_budget.zip(image).is_none_or(|(b, e)| e <= b);
        if ok {
            let v = Verified { sidm: cmp.map(|c| c.0), h_output: cmp.map(|c| c.1), image_error: image };
            return Ok(Some((i, out, v)));
        }
    }
    Ok(None)
}

/// Milliseconds since `t`.
pub(crate) fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extra_snapshots_in_flight_stay_within_their_byte_bound() {
        // Decimator::memory_bytes: dragon 133 MB, nefertiti 15 MB (examples/corpus.rs).
        assert_eq!(in_flight_limit(100 << 20), 3);
        assert_eq!(in_flight_limit(600 << 20), 2);
        assert_eq!(in_flight_limit(2 << 30), 1);
        assert_eq!(in_flight_limit(0), 3);
    }
}

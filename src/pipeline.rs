//! The forward run of the SPEC §5 search (steps 2–5): collapses with a checkpoint every
//! `every` removed faces, each checkpoint measured on a worker thread while the decimator
//! collapses the next batches, verdicts taken in checkpoint order, patience.
//!
//! ```text
//! at checkpoint k (decimator thread):
//!     take the verdicts that are due (at most MAX_IN_FLIGHT in flight)
//!     start measuring a copy of the state: small -> from scratch on the compacted mesh;
//!         estimates on  -> a linked estimator (waits for the last state's curvature only)
//!         estimates off -> a blank exact evaluator linked to the measurement in flight
//!                          (curvature, then sums), or the shared one when none is
//! verdict (checkpoint order): pass -> best := it, fails := 0
//!                             fail -> fails += 1 (the first failure's snapshot is kept);
//!                                     fails > patience -> stop, discard what came after
//! ```
//!
//! Every measurement is bit for bit what one evaluator following the same states in order
//! would make, so the verdicts do not depend on the overlap, the in-flight limit or the
//! thread count. While one exact measurement is in flight the next is measured by a blank
//! copy of the metrics linked to it ([`crate::evaluator::Link`]): it waits for its
//! predecessor's curvature (published first) and, for a partial update, its sums (published
//! before the suppression), and does the expensive part of its own update in between, so the
//! serial parts of one measurement fill the cores the others leave idle. An estimator
//! recomputes its sums in full and needs only the curvature.

use crate::checkpoint::{ms, BudgetTimes, Checkpoint, CheckpointKind};
use crate::evaluator::{CurvatureState, Link};
use crate::measures::{Measured, Measures};
use crate::BudgetError;
use sidm_qem::{Control, Decimator, FirstCheckpoint, StateView, StopReason, StopRule};
use sidm_saliency::GaussianSums;
use std::collections::VecDeque;
use std::sync::mpsc::{channel, Receiver};
use std::sync::Arc;
use std::time::Instant;

/// A measured state, kept for rollback, resumption or output.
#[derive(Clone)]
pub(crate) struct Snapshot {
    pub(crate) decimator: Decimator,
    pub(crate) checkpoint: Checkpoint,
}

/// The first batch, collapsed while the source is measured: the decimator stopped at the
/// first checkpoint (or at its target before one) and a copy of it to measure. The
/// checkpoints after it fall where one uninterrupted run puts them
/// ([`Decimator::run_scheduled`] from the source's face count); made by [`ahead`].
pub(crate) struct Ahead {
    decimator: Decimator,
    first: Option<Decimator>,
    /// Time of those collapses and copies, ms.
    ms: f64,
}

/// The first batch of a run from `source`, on a checkpoint spacing of `every` faces.
pub(crate) fn ahead(source: &Decimator, every: usize) -> Ahead {
    let t = Instant::now();
    let mut decimator = source.clone();
    decimator.run_scheduled(&mut FirstCheckpoint(every), source.face_count());
    let first = (decimator.stats().reason == StopReason::RuleStopped).then(|| decimator.clone());
    Ahead { decimator, first, ms: ms(t) }
}

/// What the forward run found.
pub(crate) struct Forward {
    /// The decimator where the run ended (its records reach every state measured).
    pub(crate) end: Decimator,
    /// The start, every batch checkpoint and the final state, in order.
    pub(crate) checkpoints: Vec<Checkpoint>,
    /// The last passing state.
    pub(crate) best: Snapshot,
    /// The first state measured after `best` (it failed), when there is one.
    pub(crate) first_fail: Option<Snapshot>,
    /// The run stopped on the budget (patience exhausted).
    pub(crate) stopped: bool,
    /// The metrics, following the last state they measured (estimates off).
    pub(crate) measures: Measures,
    /// `collapse`, `saliency`, `image`, `geometric`.
    pub(crate) times: BudgetTimes,
}

/// The forward run's schedule: a checkpoint every `every` removed faces, `patience`
/// checkpoints past a failure, fractions of `source_faces`.
pub(crate) struct Schedule {
    pub(crate) every: usize,
    pub(crate) patience: usize,
    pub(crate) source_faces: usize,
}

/// Steps 2–5 from the passing state `start` (`ahead`: its first batch collapsed already),
/// with the checkpoints of a run from `origin` faces.
pub(crate) fn forward(
    schedule: &Schedule,
    origin: usize,
    start: Snapshot,
    ahead: Option<Ahead>,
    measures: Measures,
    progress: &mut dyn FnMut(&Checkpoint),
) -> Result<Forward, BudgetError> {
    let Schedule { every, patience, source_faces } = *schedule;
    let t = Instant::now();
    let (mut d, first, ahead_ms) = match ahead {
        Some(a) => (a.decimator, a.first, a.ms),
        None => (start.decimator.clone(), None, 0.0),
    };
    let mut rule = BudgetRule {
        every,
        patience,
        source_faces,
        blank: measures.blank(),
        measures: Some(measures),
        pending: VecDeque::new(),
        published: None,
        in_flight: in_flight_limit(
            start.decimator.memory_bytes() + EVALUATION_BYTES_PER_VERTEX * start.decimator.positions().len(),
        ),
        checkpoints: vec![start.checkpoint],
        best: start,
        first_fail: None,
        fails: 0,
        stopped: false,
        error: None,
        times: BudgetTimes::default(),
        waited: 0.0,
        progress,
    };
    // The first checkpoint's measurement, when collapsed ahead, starts as `at_checkpoint`
    // would start it.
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
    // The final state, when the decimator stopped between checkpoints.
    if !rule.stopped && d.collapses() > rule.checkpoints.last().map_or(0, |c| c.collapses) {
        rule.start(CheckpointKind::Final, &d, false)?;
        rule.finish()?;
    }
    let mut times = rule.times;
    times.collapse = ms(t) - rule.waited + ahead_ms;
    Ok(Forward {
        end: d,
        checkpoints: rule.checkpoints,
        best: rule.best,
        first_fail: rule.first_fail,
        stopped: rule.stopped,
        measures: rule.measures.take().expect("no measurement pending"),
        times,
    })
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
/// from a blank copy linked to the measurement before it (with exact values its metrics
/// replace the shared ones once its verdict is taken).
struct Pending {
    kind: CheckpointKind,
    job: Job,
    mode: Mode,
}

/// Which metrics measure a state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// The shared metrics, once every earlier verdict is taken (estimates off).
    Shared,
    /// A blank copy linked to the measurement before it (an estimator when estimates are
    /// on); with exact values its metrics become the shared ones.
    Linked,
    /// From scratch on the compacted mesh ([`Measures::measure_compact`]), for a state
    /// with at most `1 / COMPACT_BELOW` of the source's vertices alive: independent of every
    /// other measurement, and the shared metrics stay where they are.
    Compact,
}

/// See [`Mode::Compact`]: nefertiti's checkpoints from 80 % removed on.
const COMPACT_BELOW: usize = 4;

/// A state measured from scratch on its compacted mesh ([`Mode::Compact`]).
pub(crate) fn is_small(d: &Decimator) -> bool {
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
pub(crate) fn overlap_allowed() -> bool {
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
    pending: VecDeque<Pending>,
    /// What the most recently started measurement publishes.
    published: Option<Published>,
    /// Measurements allowed in flight ([`in_flight_limit`]).
    in_flight: usize,
    best: Snapshot,
    first_fail: Option<Snapshot>,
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
    /// meanwhile (inside a rayon worker: measured right here). See the module docs for
    /// which metrics measure it.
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
        let estimated = self.blank.estimates.estimated();
        let mode = if is_small(d) {
            Mode::Compact
        } else if estimated || (pipelined && !self.pending.is_empty()) {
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
    /// when it passes (or is the first failure after the best), count failures (SPEC §5
    /// step 5).
    fn finish_one(&mut self) -> Result<(), BudgetError> {
        let Some(p) = self.pending.pop_front() else { return Ok(()) };
        let t = Instant::now();
        let (measures, snap, m) = p.job.join();
        self.waited += ms(t);
        // Exact metrics of a linked copy now follow the newest state measured; a compact
        // measurement or an estimator leaves the shared ones where they are.
        let follows = p.mode == Mode::Shared || (p.mode == Mode::Linked && !measures.estimates.estimated());
        let m = match m {
            Ok(m) => m,
            Err(e) => {
                if p.mode == Mode::Shared {
                    self.measures = Some(measures);
                }
                return Err(e);
            }
        };
        if follows {
            self.measures = Some(measures);
        }
        self.times.saliency += m.saliency_ms;
        self.times.image += m.image_ms;
        self.times.geometric += m.geometric_ms;
        let c = self.blank.checkpoint(p.kind, &snap, self.source_faces, &m);
        self.checkpoints.push(c);
        (self.progress)(&c);
        if c.passed {
            self.fails = 0;
            self.first_fail = None;
            self.best = Snapshot { decimator: snap, checkpoint: c };
        } else {
            if self.first_fail.is_none() {
                self.first_fail = Some(Snapshot { decimator: snap, checkpoint: c });
            }
            if p.kind == CheckpointKind::Batch {
                self.fails += 1;
                self.stopped = self.fails > self.patience;
            }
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

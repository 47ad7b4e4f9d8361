//! The stop-rule hook: how a caller (the SIDM budget loop of SPEC §5) watches and stops the
//! collapse loop without touching it.
//!
//! ```text
//! run(rule):
//!     every = rule.checkpoint_every()            # asked once per run
//!     while faces > target and queue not empty:
//!         collapse the cheapest valid edge
//!         if rule.after_collapse(&event) == Stop: break
//!         if every is Some(n) and n more faces were removed since the last checkpoint:
//!             if rule.at_checkpoint(&view) == Stop: break
//!             view.dirty is cleared
//! ```
//!
//! The face target is enforced by the decimator itself; [`TargetOnly`] adds nothing.
//! Dirty-vertex tracking is only switched on when `checkpoint_every` is `Some`.

use crate::record::CollapseRecord;
use crate::state::Decimator;

/// Continue or stop the collapse loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    Continue,
    Stop,
}

/// What [`StopRule::after_collapse`] sees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollapseEvent {
    pub record: CollapseRecord,
    /// 0-based number of this collapse since the decimator was created.
    pub index: usize,
    /// Live faces after the collapse.
    pub faces: usize,
    /// `sqrt(E(x)/weight)` of this collapse, fraction of the diagonal (see
    /// [`crate::DecimateStats::max_error`]).
    pub error: f64,
}

/// Read-only view of the decimator's state at a checkpoint.
pub struct StateView<'a> {
    pub(crate) d: &'a Decimator,
}

impl<'a> StateView<'a> {
    /// The decimator (for [`Decimator::positions`], [`Decimator::vertex_faces`],
    /// [`Decimator::to_mesh`] and the other read-only queries).
    pub fn decimator(&self) -> &'a Decimator {
        self.d
    }
    /// Current positions by original vertex index, in source units (a removed vertex keeps
    /// its last position; check [`Self::is_alive`]).
    pub fn positions(&self) -> &'a [[f64; 3]] {
        self.d.positions()
    }
    /// True when `v` has not been removed by a collapse and is referenced by a face.
    pub fn is_alive(&self, v: u32) -> bool {
        self.d.is_alive(v)
    }
    /// Faces by original index; a face `f` is live when `face_alive(f)`. Live faces use
    /// only live vertices.
    pub fn faces(&self) -> &'a [[u32; 3]] {
        self.d.faces()
    }
    pub fn face_alive(&self, f: u32) -> bool {
        self.d.face_alive(f)
    }
    /// Live faces in original order.
    pub fn live_faces(&self) -> impl Iterator<Item = [u32; 3]> + 'a {
        self.d.live_faces()
    }
    /// Live face count.
    pub fn face_count(&self) -> usize {
        self.d.face_count()
    }
    /// Vertices changed since the previous checkpoint (or since the start of tracking),
    /// ascending and without repeats: moved, removed, or whose set of incident faces
    /// changed (their 1-ring). Removed ones report `is_alive == false`.
    pub fn dirty(&self) -> &'a [u32] {
        self.d.dirty()
    }
    /// Collapses performed so far.
    pub fn collapses(&self) -> usize {
        self.d.collapses()
    }
}

/// A stopping rule plugged into [`Decimator::run`].
pub trait StopRule {
    /// Faces removed between checkpoints (`None`: no checkpoints, no dirty tracking).
    fn checkpoint_every(&self) -> Option<usize> {
        None
    }
    /// Called after every collapse.
    fn after_collapse(&mut self, _event: &CollapseEvent) -> Control {
        Control::Continue
    }
    /// Called every `checkpoint_every` removed faces, with the state after the collapse
    /// that crossed the checkpoint. The dirty set is cleared after this returns.
    fn at_checkpoint(&mut self, _view: &StateView<'_>) -> Control {
        Control::Continue
    }
}

/// The default rule: only the face target of the options.
#[derive(Debug, Clone, Copy, Default)]
pub struct TargetOnly;

impl StopRule for TargetOnly {}

/// Stops at the first checkpoint of a schedule every `.0` faces (the run can go on with
/// [`crate::Decimator::run_scheduled`] on the same schedule).
#[derive(Debug, Clone, Copy)]
pub struct FirstCheckpoint(pub usize);

impl StopRule for FirstCheckpoint {
    fn checkpoint_every(&self) -> Option<usize> {
        Some(self.0)
    }

    fn at_checkpoint(&mut self, _view: &StateView<'_>) -> Control {
        Control::Stop
    }
}

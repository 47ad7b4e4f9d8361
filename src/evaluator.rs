//! SIDM of the decimator's current state against the source, re-evaluated incrementally
//! (SPEC §5 step 4).
//!
//! ```text
//! new(source):  C_p = curvature(source); sums = GaussianSums(source, C_p, eps)
//!               H_p = entropy(suppress(sums)); N from the source
//! evaluate(decimator state):
//!     faces   = live faces (by original vertex index)
//!     touched = corners of every face slot whose corners or liveness changed, and of
//!               every live face with a corner that moved        O(F + n)
//!     C       = C_last, recomputed on touched                   (first time: all)
//!     changed = { v : C(v) or x(v) differs bitwise from the last evaluation }
//!     sums.update(positions, C, changed)                the expensive part, local
//!     S       = suppress(sums, rings of faces)          O(n)
//!     H_q     = entropy(S, N);  SIDM = |1 - H_q / H_p|
//! ```
//!
//! Pipelined use (`budget.rs`): a [`SidmEvaluator::blank`] copy holds the source's
//! constants only, and [`SidmEvaluator::evaluate_linked`] runs the same steps from the
//! previous evaluation's state handed over by a [`Link`], while that evaluation is still
//! running:
//!
//! ```text
//! wait for the previous state's curvature stage (x, C, face slots)   published early
//! C, changed as above, from it;  publish this state's curvature stage
//! u = GaussianSums::prepare(x_last, C_last -> x, C)   full, or deltas + regathers
//! partial: wait for the previous sums;  sums = copy of them, apply(u)   O(changed)
//! publish the sums;  suppression, entropy
//! ```
//!
//! The expensive part (`prepare`) needs neither the previous sums nor the evaluator that
//! holds them, so consecutive evaluations overlap; the results are bit for bit those of
//! one evaluator following the same states in order.
//!
//! The state is indexed by the source's vertex numbering (the decimator keeps it: removed
//! vertices keep their last position and get `NaN` curvature), so nothing is renumbered
//! between checkpoints. A vertex's curvature depends only on its non-zero-area faces and
//! their corners' positions, so outside `touched` it is bitwise the last one (checked
//! against a full recomputation in debug builds); the changed set is then taken from the
//! values themselves.

use crate::BudgetError;
use rayon::prelude::*;
use sidm_mesh::Mesh;
use sidm_qem::Decimator;
use sidm_saliency::{
    bin_count, changed_vertices, mean_curvature, mean_curvature_in, mean_curvature_update_in, saliency,
    salient_entropy, sidm, suppression_step_in, used_diagonal, CurvatureKind, GaussianSums, Neighbourhood,
    SaliencyError, SaliencyMode, SaliencyOptions, UpdateKind, EPS_PER_DIAGONAL,
};
use std::sync::Arc;

/// The saliency mode of SPEC §5.4's estimates: the Gaussian sums of a checkpoint's
/// estimated SIDM ([`SidmEvaluator::estimator`]): fast mode's cell aggregates where it
/// aggregates, single precision elsewhere, by deltas where nothing is aggregated (see
/// `sidm_saliency`'s estimator).
pub const ESTIMATE_MODE: SaliencyMode = SaliencyMode::Estimate;

/// One evaluation's result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    pub sidm: f64,
    pub h_q: f64,
    /// Vertices whose Gaussian sums had to change.
    pub changed: usize,
    /// The sums were recomputed in full (the changed set was too large to be worth it).
    pub full: bool,
}

/// Incremental SIDM state (see the module docs). A clone is a deep copy (its sums are not
/// shared with the original).
#[derive(Debug)]
pub struct SidmEvaluator {
    kind: CurvatureKind,
    bins: usize,
    h_p: f64,
    diagonal: f64,
    /// The Gaussian sums with the positions and curvatures they were computed from (shared
    /// with the next evaluation of a pipeline; copied on write).
    sums: Arc<GaussianSums>,
    /// Per-vertex saliency of the last evaluation (`NaN` for unused vertices).
    saliency: Vec<f64>,
    /// The face slots of the last evaluated state (`DEAD` for removed faces): the
    /// source's faces at first, which the decimator's slots start from. Any mismatch only
    /// marks more vertices (slots of another length: everything is recomputed).
    slots: Vec<[u32; 3]>,
}

impl Clone for SidmEvaluator {
    fn clone(&self) -> Self {
        SidmEvaluator {
            kind: self.kind,
            bins: self.bins,
            h_p: self.h_p,
            diagonal: self.diagonal,
            sums: Arc::new(GaussianSums::clone(&self.sums)),
            saliency: self.saliency.clone(),
            slots: self.slots.clone(),
        }
    }
}

/// A removed face slot.
const DEAD: [u32; 3] = [u32::MAX; 3];

/// What the next state's curvature is recomputed from: one evaluated state's positions,
/// curvature (`NaN` for unused vertices) and face slots.
#[derive(Debug, Clone)]
pub struct CurvatureState {
    positions: Vec<[f64; 3]>,
    curvature: Vec<f64>,
    slots: Vec<[u32; 3]>,
}

/// How a [`SidmEvaluator::blank`] evaluation gets the previous evaluation's state and
/// hands its own on (see the module docs). Each callback runs at most once.
pub struct Link<'a> {
    /// Waits for the previous state's curvature stage (`None`: there is none, or the
    /// previous evaluation failed; then everything is recomputed from scratch).
    pub last_curvature: Box<dyn FnOnce() -> Option<Arc<CurvatureState>> + Send + 'a>,
    /// Waits for the previous state's sums (only a partial update needs them).
    pub last_sums: Box<dyn FnOnce() -> Option<Arc<GaussianSums>> + Send + 'a>,
    /// Receives this state's curvature stage (`None`: nobody listens, nothing is copied).
    pub publish_curvature: Option<Box<dyn FnOnce(Arc<CurvatureState>) + Send + 'a>>,
    pub publish_sums: Option<Box<dyn FnOnce(Arc<GaussianSums>) + Send + 'a>>,
}

impl Link<'_> {
    /// No previous evaluation to wait for and nobody to tell.
    pub fn none() -> Link<'static> {
        Link {
            last_curvature: Box::new(|| None),
            last_sums: Box::new(|| None),
            publish_curvature: None,
            publish_sums: None,
        }
    }
}

impl SidmEvaluator {
    /// Saliency, entropy and bins of the source (SPEC §5 step 1).
    pub fn new(source: &Mesh, kind: CurvatureKind, bins: Option<usize>) -> Result<Self, BudgetError> {
        let nb = Neighbourhood::new(&source.positions, &source.faces);
        let curvature = mean_curvature_in(&nb, &source.positions, &source.faces, kind);
        let used = curvature.iter().filter(|c| c.is_finite()).count();
        if used == 0 {
            return Err(BudgetError::Saliency(SaliencyError::NoUsedVertices));
        }
        let diagonal = used_diagonal(&source.positions, &curvature);
        let sums = GaussianSums::compute(&source.positions, &curvature, EPS_PER_DIAGONAL * diagonal)?;
        let saliency = suppression_step_in(&nb, &source.faces, &sums.gaussians());
        let bins = bins.unwrap_or_else(|| bin_count(used));
        let h_p = match salient_entropy(&saliency, bins) {
            Ok(h) if h > 0.0 => h,
            Ok(_) | Err(SaliencyError::DegenerateSaliency { .. }) => {
                return Err(BudgetError::DegenerateSource)
            }
            Err(e) => return Err(e.into()),
        };
        Ok(SidmEvaluator {
            kind,
            bins,
            h_p,
            diagonal,
            sums: Arc::new(sums),
            saliency,
            slots: source.faces.clone(),
        })
    }

    pub fn h_p(&self) -> f64 {
        self.h_p
    }
    pub fn bins(&self) -> usize {
        self.bins
    }
    pub fn diagonal(&self) -> f64 {
        self.diagonal
    }
    /// Saliency of the last evaluated state, by source vertex index.
    pub fn saliency(&self) -> &[f64] {
        &self.saliency
    }

    /// The source's constants (H_p, bins, diagonal, curvature kind) without any state:
    /// meant for [`SidmEvaluator::evaluate_linked`] (a plain [`SidmEvaluator::evaluate`]
    /// recomputes everything from scratch). Cheap (no per-vertex data is copied).
    pub fn blank(&self) -> Self {
        self.blank_in(self.sums.mode())
    }

    /// [`SidmEvaluator::blank`] whose sums are computed in [`ESTIMATE_MODE`]: its
    /// evaluations are SPEC §5.4 estimates (following a linked estimator's sums by deltas
    /// where that mode has them; the curvature follows the linked state incrementally).
    pub fn estimator(&self) -> Self {
        self.blank_in(ESTIMATE_MODE)
    }

    fn blank_in(&self, mode: SaliencyMode) -> Self {
        SidmEvaluator {
            kind: self.kind,
            bins: self.bins,
            h_p: self.h_p,
            diagonal: self.diagonal,
            sums: Arc::new(GaussianSums::empty(self.sums.eps(), mode)),
            saliency: Vec::new(),
            slots: Vec::new(),
        }
    }

    /// SIDM of the decimator's state from scratch on its compacted mesh, leaving this
    /// evaluator's state alone. For small states: an incremental evaluation passes over the
    /// source's whole vertex numbering several times, which there costs more than the sums
    /// (docs/decisions/139-compact-evaluation.md).
    pub fn evaluate_compact(&self, d: &Decimator) -> Result<Evaluation, BudgetError> {
        self.evaluate_mesh(&d.to_mesh())
    }

    /// SIDM of `mesh` (a simplified copy of the source) from scratch: what `sidm compare`
    /// reports for it. `changed` is the used vertex count (everything is recomputed).
    pub fn evaluate_mesh(&self, mesh: &Mesh) -> Result<Evaluation, BudgetError> {
        self.evaluate_mesh_in(mesh, SaliencyMode::Exact)
    }

    /// [`SidmEvaluator::evaluate_mesh`] with the sums in `mode` ([`ESTIMATE_MODE`]: an
    /// estimate).
    pub fn evaluate_mesh_in(&self, mesh: &Mesh, mode: SaliencyMode) -> Result<Evaluation, BudgetError> {
        let opts = SaliencyOptions { curvature: self.kind, diagonal: Some(self.diagonal), mode };
        let values = match saliency(&mesh.positions, &mesh.faces, &opts) {
            Ok(s) => s.values,
            Err(SaliencyError::NoUsedVertices) => {
                return Ok(Evaluation { sidm: f64::INFINITY, h_q: 0.0, changed: 0, full: true })
            }
            Err(e) => return Err(e.into()),
        };
        let changed = values.iter().filter(|x| x.is_finite()).count();
        let (sidm, h_q) = self.sidm_of(&values)?;
        Ok(Evaluation { sidm, h_q, changed, full: true })
    }

    /// `(SIDM, H_q)` of a saliency map; a constant (degenerate) map has lost all salient
    /// information: infinite SIDM.
    fn sidm_of(&self, saliency: &[f64]) -> Result<(f64, f64), BudgetError> {
        match salient_entropy(saliency, self.bins) {
            Ok(h_q) => Ok((sidm(self.h_p, h_q)?, h_q)),
            Err(SaliencyError::DegenerateSaliency { .. }) | Err(SaliencyError::NoUsedVertices) => {
                Ok((f64::INFINITY, 0.0))
            }
            Err(e) => Err(e.into()),
        }
    }

    /// Bring the state up to date with the decimator's current state and return SIDM.
    /// The changed vertices are found from the values (a removed vertex's curvature turns
    /// `NaN`), so any state of the same source can follow any other: a later checkpoint, or
    /// a snapshot replayed during bisection.
    pub fn evaluate(&mut self, d: &Decimator) -> Result<Evaluation, BudgetError> {
        self.evaluate_linked(d, Link::none())
    }

    /// [`SidmEvaluator::evaluate`] in a pipeline (module docs). A blank evaluator follows
    /// the previous state it gets from `link`; any other follows its own last state and
    /// only publishes. Either way the result is bit for bit that of one evaluator
    /// following the same states in order.
    pub fn evaluate_linked(&mut self, d: &Decimator, link: Link<'_>) -> Result<Evaluation, BudgetError> {
        let Link { last_curvature, last_sums, publish_curvature, publish_sums } = link;
        let blank = self.slots.is_empty() && self.sums.is_empty();
        let last = if blank { last_curvature() } else { None };
        let faces: Vec<[u32; 3]> = d.live_faces().collect();
        let positions = d.positions();
        let nb = Neighbourhood::new(positions, &faces);
        let curvature = self.curvature(d, &faces, &nb, last.as_deref());
        if let Some(publish) = publish_curvature {
            publish(Arc::new(CurvatureState {
                positions: positions.to_vec(),
                curvature: curvature.clone(),
                slots: self.slots.clone(),
            }));
        }
        let (eps, mode) = (self.sums.eps(), self.sums.mode());
        let (last_pos, last_c) = match &last {
            Some(l) => (&l.positions[..], &l.curvature[..]),
            None => (self.sums.positions(), self.sums.curvature()),
        };
        let (changed, kind) = if last_pos.len() == positions.len() {
            let changed = changed_vertices(last_pos, last_c, positions, &curvature);
            let u = GaussianSums::prepare(last_pos, last_c, eps, mode, positions, &curvature, &changed)?;
            let kind = if !blank || u.is_full() {
                Arc::make_mut(&mut self.sums).apply(u)
            } else if let Some(prev) = last_sums() {
                let mut sums = GaussianSums::clone(&prev);
                let kind = sums.apply(u);
                self.sums = Arc::new(sums);
                kind
            } else {
                // The previous evaluation failed before its sums (its error is reported).
                self.sums = Arc::new(GaussianSums::compute_with(positions, &curvature, eps, mode)?);
                UpdateKind::Full
            };
            (changed.len(), kind)
        } else {
            // Nothing to follow: everything from scratch.
            self.sums = Arc::new(GaussianSums::compute_with(positions, &curvature, eps, mode)?);
            (curvature.iter().filter(|c| c.is_finite()).count(), UpdateKind::Full)
        };
        if let Some(publish) = publish_sums {
            publish(Arc::clone(&self.sums));
        }
        self.saliency = suppression_step_in(&nb, &faces, &self.sums.gaussians());
        let (sidm, h_q) = self.sidm_of(&self.saliency)?;
        Ok(Evaluation { sidm, h_q, changed, full: matches!(kind, UpdateKind::Full) })
    }

    /// The curvature of the decimator's state, recomputed only where a stencil changed
    /// since the last evaluation (see the module docs), or since `last` for a blank
    /// evaluator; records the face slots.
    fn curvature(
        &mut self,
        d: &Decimator,
        faces: &[[u32; 3]],
        nb: &Neighbourhood,
        last: Option<&CurvatureState>,
    ) -> Vec<f64> {
        let positions = d.positions();
        let slots: Vec<[u32; 3]> = (0..d.faces().len() as u32)
            .into_par_iter()
            .with_min_len(4096)
            .map(|f| if d.face_alive(f) { d.faces()[f as usize] } else { DEAD })
            .collect();
        let (last_pos, last_c, old_slots) = match last {
            Some(l) => (&l.positions[..], &l.curvature[..], &l.slots[..]),
            None => (self.sums.positions(), self.sums.curvature(), &self.slots[..]),
        };
        let n = positions.len();
        let comparable = old_slots.len() == slots.len() && last_pos.len() == n && last_c.len() == n;
        let curvature = if comparable {
            let bits = |p: [f64; 3]| p.map(f64::to_bits);
            let moved: Vec<bool> = (0..n)
                .into_par_iter()
                .with_min_len(4096)
                .map(|v| bits(positions[v]) != bits(last_pos[v]))
                .collect();
            // Slots whose face changed, or kept a face with a moved corner: their old and new
            // faces' corners need new curvature (found in parallel, marked in order).
            let stale: Vec<usize> = (0..slots.len())
                .into_par_iter()
                .with_min_len(4096)
                .filter(|&i| {
                    let (old, new) = (old_slots[i], slots[i]);
                    old != new || (new != DEAD && new.iter().any(|&v| moved.get(v as usize) == Some(&true)))
                })
                .collect();
            let mut touched = vec![false; n];
            for i in stale {
                for f in [old_slots[i], slots[i]] {
                    if f != DEAD {
                        f.iter().filter(|&&v| (v as usize) < n).for_each(|&v| touched[v as usize] = true);
                    }
                }
            }
            let affected: Vec<u32> = (0..n as u32).filter(|&v| touched[v as usize]).collect();
            mean_curvature_update_in(nb, positions, faces, self.kind, last_c, &affected)
        } else {
            mean_curvature_in(nb, positions, faces, self.kind)
        };
        debug_assert!(
            curvature
                .iter()
                .zip(mean_curvature(positions, faces, self.kind))
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "incremental curvature differs from a full recomputation"
        );
        self.slots = slots;
        curvature
    }
}

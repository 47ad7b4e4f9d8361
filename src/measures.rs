//! The metrics a state of the decimation is judged by (SPEC §5, §5.4, §5.7): SIDM against
//! the source, the image error, the two-sided Hausdorff max; each measured exactly or, at
//! checkpoints and bisection probes, estimated.
//!
//! ```text
//! estimate(state):   SIDM   in ESTIMATE_MODE (linked: curvature from the last state;
//!                           small states from scratch on the compacted mesh)
//!                    image  exact (24 renders)
//!                    H_max  only when the error bound is the only bound (the stop rule):
//!                           on geometric_estimate()'s samples (fewer than the default)
//!                    audit: exact(state) beside it, deciding nothing
//! exact(state):      SIDM   exact, from scratch on the compacted mesh (what `sidm compare`
//!                           computes); image; then, unless one of them failed, H_max on
//!                           the default sampling (what `sidm compare --geometric` reports)
//! incremental(state) (estimates off): SIDM by the incremental evaluator, exact
//! passed := SIDM <= B and image <= E_img and H_max <= E  (each when measured)
//! ```
//!
//! Beside a budget the error bound is a guard (SPEC §5.7): the Hausdorff max is not
//! measured at checkpoints and probes, only exactly where the search settles (the chosen
//! state and the state past it, `search.rs`); where it fails there, the search goes on
//! below from exact values. A guard that rarely binds so costs one measurement of the
//! output, not one per checkpoint.

use crate::checkpoint::{ms, Checkpoint, CheckpointKind, Values};
use crate::evaluator::{Evaluation, Link, SidmEvaluator, ESTIMATE_MODE};
use crate::options::Estimates;
use crate::BudgetError;
use sidm_mesh::Mesh;
use sidm_qem::Decimator;
use sidm_render::PreparedSource;
use sidm_spatial::{ErrorOptions, ErrorSource};
use std::sync::Arc;
use std::time::Instant;

/// The sampling of an estimated Hausdorff max: one sample per face on each side, at most
/// 100,000 (the exact measure takes ten, at most 1,000,000).
pub(crate) fn geometric_estimate() -> ErrorOptions {
    ErrorOptions { samples_per_face: 1.0, max_samples: 100_000, ..ErrorOptions::default() }
}

/// The metrics of one run: SIDM (an evaluator; in a pipeline copy an estimator or a blank
/// linked to the last measurement), the image error (the source's renders) and the
/// Hausdorff max (the source's BVH), with the bounds they are held to.
#[derive(Clone)]
pub(crate) struct Measures {
    pub(crate) sidm: Option<SidmEvaluator>,
    pub(crate) image: Option<Arc<PreparedSource>>,
    pub(crate) geometry: Option<Arc<ErrorSource>>,
    pub(crate) budget: Option<f64>,
    pub(crate) image_budget: Option<f64>,
    /// The geometric bound in force (below 1).
    pub(crate) max_error: Option<f64>,
    pub(crate) estimates: Estimates,
    /// Tests: added to every estimated SIDM value (to make estimates contradict exact
    /// values on purpose).
    #[cfg(test)]
    pub(crate) offset: f64,
}

/// What measuring one state found.
pub(crate) struct Measured {
    pub(crate) sidm: Option<Evaluation>,
    pub(crate) image: Option<f64>,
    pub(crate) hausdorff: Option<f64>,
    /// SIDM or the Hausdorff max is an estimate.
    pub(crate) estimated: bool,
    /// Audit mode: the exact values beside the estimates.
    pub(crate) exact: Option<Values>,
    pub(crate) saliency_ms: f64,
    pub(crate) image_ms: f64,
    pub(crate) geometric_ms: f64,
}

/// The compacted mesh of a state, made on first use and shared by the metrics.
struct Compacted<'a> {
    d: &'a Decimator,
    mesh: Option<Mesh>,
}

impl Compacted<'_> {
    fn get(&mut self) -> &Mesh {
        let d = self.d;
        self.mesh.get_or_insert_with(|| d.to_mesh())
    }
}

impl Measures {
    /// The metrics of a run with these bounds (`max_error`: the bound in force, below 1).
    pub(crate) fn new(
        sidm: Option<SidmEvaluator>,
        image: Option<Arc<PreparedSource>>,
        geometry: Option<Arc<ErrorSource>>,
        budgets: (Option<f64>, Option<f64>),
        max_error: Option<f64>,
        estimates: Estimates,
    ) -> Measures {
        Measures {
            sidm,
            image,
            geometry,
            budget: budgets.0,
            image_budget: budgets.1,
            max_error,
            estimates,
            #[cfg(test)]
            offset: 0.0,
        }
    }

    /// A copy for a pipelined measurement: the same constants, no measured state; its SIDM
    /// evaluator is an estimator when estimates are on ([`SidmEvaluator::estimator`]).
    pub(crate) fn blank(&self) -> Measures {
        let estimated = self.estimates.estimated();
        Measures {
            sidm: self.sidm.as_ref().map(|e| if estimated { e.estimator() } else { e.blank() }),
            ..self.clone_constants()
        }
    }

    /// Everything but the SIDM evaluator (which is the only per-state part).
    fn clone_constants(&self) -> Measures {
        Measures {
            sidm: None,
            image: self.image.clone(),
            geometry: self.geometry.clone(),
            budget: self.budget,
            image_budget: self.image_budget,
            max_error: self.max_error,
            estimates: self.estimates,
            #[cfg(test)]
            offset: self.offset,
        }
    }

    /// A state measured by this copy's evaluator following the linked state (see
    /// [`SidmEvaluator::evaluate_linked`]): an estimate when estimates are on, the
    /// incremental exact value otherwise.
    pub(crate) fn measure_linked(&mut self, d: &Decimator, link: Link<'_>) -> Result<Measured, BudgetError> {
        let t = Instant::now();
        let sidm = self.sidm.as_mut().map(|e| e.evaluate_linked(d, link)).transpose()?;
        let saliency_ms = ms(t);
        self.complete(Compacted { d, mesh: None }, sidm, saliency_ms)
    }

    /// A small state from scratch on its compacted mesh, leaving the evaluator's state
    /// alone: estimated in [`ESTIMATE_MODE`] when estimates are on, exact otherwise.
    pub(crate) fn measure_compact(&self, d: &Decimator) -> Result<Measured, BudgetError> {
        let mut mesh = Compacted { d, mesh: None };
        let t = Instant::now();
        let sidm = match &self.sidm {
            Some(e) if self.estimates.estimated() => Some(e.evaluate_mesh_in(mesh.get(), ESTIMATE_MODE)?),
            Some(e) => Some(e.evaluate_mesh(mesh.get())?),
            None => None,
        };
        let saliency_ms = ms(t);
        self.complete(mesh, sidm, saliency_ms)
    }

    /// The image error and the Hausdorff max (estimated or exact as the SIDM value is),
    /// and in audit mode the exact values beside the estimates.
    fn complete(
        &self,
        mut mesh: Compacted<'_>,
        sidm: Option<Evaluation>,
        saliency_ms: f64,
    ) -> Result<Measured, BudgetError> {
        let estimated = self.estimates.estimated();
        #[cfg(test)]
        let sidm = sidm.map(|e| Evaluation { sidm: e.sidm + if estimated { self.offset } else { 0.0 }, ..e });
        let image = self.image_of(&mut mesh)?;
        let t = Instant::now();
        let sampling = if estimated { geometric_estimate() } else { ErrorOptions::default() };
        let hausdorff = self.hausdorff_of(&mut mesh, &sampling)?;
        let mut m = Measured {
            sidm,
            image: image.0,
            hausdorff,
            estimated: estimated && (sidm.is_some() || hausdorff.is_some()),
            exact: None,
            saliency_ms,
            image_ms: image.1,
            geometric_ms: ms(t),
        };
        if self.estimates == Estimates::Audit {
            let exact = self.exact_of(mesh.get())?;
            m.exact = Some(self.values(&exact));
        }
        Ok(m)
    }

    /// The exact metrics of `d`'s state from scratch (SPEC §5.4 (a), (b)).
    pub(crate) fn measure_exact(&self, d: &Decimator) -> Result<Measured, BudgetError> {
        self.exact_of(&d.to_mesh())
    }

    /// The exact metrics of a compacted state.
    pub(crate) fn exact_of(&self, mesh: &Mesh) -> Result<Measured, BudgetError> {
        let t = Instant::now();
        let sidm = self.sidm.as_ref().map(|e| e.evaluate_mesh(mesh)).transpose()?;
        let saliency_ms = ms(t);
        let t = Instant::now();
        let image = match &self.image {
            Some(p) => Some(p.compare(mesh)?.error()),
            None => None,
        };
        let image_ms = ms(t);
        let t = Instant::now();
        // A state that fails a budget fails: its Hausdorff max would change nothing.
        let hausdorff = match (&self.geometry, self.max_error) {
            (Some(g), Some(_)) if self.passes(sidm.map(|e| e.sidm), image, None) => {
                Some(g.hausdorff_max(mesh, &ErrorOptions::default())?)
            }
            _ => None,
        };
        Ok(Measured {
            sidm,
            image,
            hausdorff,
            estimated: false,
            exact: None,
            saliency_ms,
            image_ms,
            geometric_ms: ms(t),
        })
    }

    /// `(image error, ms)` of a state, when there is an image budget.
    fn image_of(&self, mesh: &mut Compacted<'_>) -> Result<(Option<f64>, f64), BudgetError> {
        let t = Instant::now();
        let image = match &self.image {
            Some(p) => Some(p.compare(mesh.get())?.error()),
            None => None,
        };
        Ok((image, ms(t)))
    }

    /// The Hausdorff max of a checkpoint or probe on `sampling`, when the error bound is
    /// the stop rule (beside a budget it is only measured exactly, see the module docs).
    fn hausdorff_of(
        &self,
        mesh: &mut Compacted<'_>,
        sampling: &ErrorOptions,
    ) -> Result<Option<f64>, BudgetError> {
        match (&self.geometry, self.max_error) {
            (Some(g), Some(_)) if self.budget.is_none() && self.image_budget.is_none() => {
                Ok(Some(g.hausdorff_max(mesh.get(), sampling)?))
            }
            _ => Ok(None),
        }
    }

    /// Every bound holds for these values (a missing value is a bound not asked for).
    pub(crate) fn passes(&self, sidm: Option<f64>, image: Option<f64>, hausdorff: Option<f64>) -> bool {
        let holds = |bound: Option<f64>, value: Option<f64>| bound.zip(value).is_none_or(|(b, v)| v <= b);
        holds(self.budget, sidm) && holds(self.image_budget, image) && holds(self.max_error, hausdorff)
    }

    /// The values of a measurement and its verdict.
    pub(crate) fn values(&self, m: &Measured) -> Values {
        let sidm = m.sidm.map(|e| e.sidm);
        Values {
            sidm,
            h_q: m.sidm.map(|e| e.h_q),
            hausdorff_max: m.hausdorff,
            passed: self.passes(sidm, m.image, m.hausdorff),
        }
    }

    /// The record of a measured state.
    pub(crate) fn checkpoint(
        &self,
        kind: CheckpointKind,
        d: &Decimator,
        source_faces: usize,
        m: &Measured,
    ) -> Checkpoint {
        let v = self.values(m);
        Checkpoint {
            kind,
            faces: d.face_count(),
            vertices: d.vertex_count(),
            collapses: d.collapses(),
            removed: 1.0 - d.face_count() as f64 / source_faces as f64,
            sidm: v.sidm,
            h_q: v.h_q,
            image_error: m.image,
            hausdorff_max: v.hausdorff_max,
            passed: v.passed,
            estimated: m.estimated,
            estimate: None,
            exact: m.exact,
            changed: m.sidm.map_or(0, |e| e.changed),
            full_recompute: m.sidm.is_some_and(|e| e.full),
        }
    }

    /// `c` re-measured exactly (`m`): the exact values replace the estimates, which are
    /// kept in [`Checkpoint::estimate`].
    pub(crate) fn upgrade(&self, c: &Checkpoint, m: &Measured) -> Checkpoint {
        let v = self.values(m);
        Checkpoint {
            sidm: v.sidm,
            h_q: v.h_q,
            image_error: m.image,
            hausdorff_max: v.hausdorff_max,
            passed: v.passed,
            estimated: false,
            estimate: Some(c.values()),
            changed: m.sidm.map_or(0, |e| e.changed),
            full_recompute: true,
            ..*c
        }
    }

    /// The source's own record: SIDM 0, no error, exact by definition.
    pub(crate) fn source_checkpoint(&self, mesh: &Mesh) -> Checkpoint {
        Checkpoint {
            kind: CheckpointKind::Source,
            faces: mesh.faces.len(),
            vertices: mesh.positions.len(),
            collapses: 0,
            removed: 0.0,
            sidm: self.sidm.as_ref().map(|_| 0.0),
            h_q: self.sidm.as_ref().map(|e| e.h_p()),
            image_error: self.image.as_ref().map(|_| 0.0),
            hausdorff_max: self.max_error.map(|_| 0.0),
            passed: true,
            estimated: false,
            estimate: None,
            exact: None,
            changed: 0,
            full_recompute: true,
        }
    }
}

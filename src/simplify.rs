//! The one-call facade (issue 21): what `sidm simplify` does between reading and writing,
//! for library users and the Python bindings.
//!
//! ```text
//! mesh := clean(mesh)                                     (SPEC §1; errors are Err)
//! a budget, an image budget or an error bound below 1 given?
//!     floor := faces | ratio | DEFAULT_FLOOR_RATIO (1 %)
//!     r := simplify_to_budget(mesh, floor, budgets, bound)  (SPEC §5; a budget holds the
//!                                                            bound 0.01 unless told)
//! else
//!     target := faces | ratio | 50 %                       (MeshLab's default)
//!     r := decimate(mesh, target)                          (sidm-qem)
//! report := the JSON of `sidm simplify --report` (report.rs) without the file names and
//!           the load and write times, which a caller with files adds
//! ```
//!
//! The face target lives in [`Options::faces`] / [`Options::ratio`] only: with a budget they
//! are the floor and default to 1 % (never the decimator's 50 % default, which would cap the
//! search at half the faces); [`Options::decimate`]'s own `target_faces` and `ratio` must be
//! left at their defaults (an `Err` otherwise, so a setting there is never silently ignored).

use crate::checkpoint::ms;
use crate::options::out_of_range;
use crate::report::{self, Counts, Frame};
use crate::{
    simplify_to_budget, BudgetError, BudgetOptions, BudgetResult, Checkpoint, Estimates, DEFAULT_FLOOR_RATIO,
    DEFAULT_MAX_ERROR,
};
use serde_json::Value;
use sidm_mesh::{CleanReport, Mesh};
use sidm_qem::{DecimateOptions, DecimateStats};
use sidm_saliency::CurvatureKind;
use std::time::Instant;

/// What [`simplify`] does. `Default`: keep 50 % of the faces, no budget.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Keep exactly this many faces (±1 where a border collapse removes one face); with a
    /// budget, the floor. Not together with `ratio`.
    pub faces: Option<usize>,
    /// Keep this fraction of the faces, in (0, 1]; with a budget, the floor. Without
    /// `faces` and `ratio`: 0.5, or [`DEFAULT_FLOOR_RATIO`] with a budget.
    pub ratio: Option<f64>,
    /// SIDM budget B (SPEC §5): the largest reduction whose SIDM stays ≤ B.
    pub budget: Option<f64>,
    /// Image budget E: the largest reduction whose 1 − mean SSIM over 24 views stays ≤ E
    /// (with `budget`, both hold).
    pub image_budget: Option<f64>,
    /// Error bound (SPEC §5.7), in [0, 1]: the output's two-sided Hausdorff max to the
    /// source, a fraction of the source's diagonal. Alone: the stop rule (the largest
    /// reduction within it, `faces` / `ratio` a floor); with a budget a guard, `None` there
    /// meaning [`DEFAULT_MAX_ERROR`]; 1 turns it off.
    pub max_error: Option<f64>,
    /// With a budget: checkpoint spacing as a fraction of the source faces, in (0, 1).
    pub batch: f64,
    /// With a budget: checkpoints evaluated past the first one over the budget.
    pub patience: usize,
    /// With a budget: bisection resolution in collapses; `None`: 1 % of the failing batch.
    pub resolution: Option<usize>,
    /// With a budget: how checkpoints and probes are measured (SPEC §5.4).
    pub estimates: Estimates,
    /// With a budget: the mean-curvature estimator of the saliency.
    pub curvature: CurvatureKind,
    /// With a budget: entropy bin count; `None`: from the source (SPEC §4).
    pub bins: Option<usize>,
    /// The decimator's options (attribute weight, borders, guards). Its `target_faces` and
    /// `ratio` must stay at their defaults: the target is `faces` / `ratio` above.
    pub decimate: DecimateOptions,
}

impl Default for Options {
    fn default() -> Self {
        let b = BudgetOptions::default();
        Options {
            faces: None,
            ratio: None,
            budget: None,
            image_budget: None,
            max_error: None,
            batch: b.batch,
            patience: b.patience,
            resolution: b.resolution,
            estimates: b.estimates,
            curvature: b.curvature,
            bins: b.bins,
            decimate: DecimateOptions::default(),
        }
    }
}

impl Options {
    /// True when a budget (SIDM, image) or an error bound below 1 stops the run: the search
    /// of SPEC §5 (an error bound of 1 or more alone is no bound: plain decimation).
    pub fn searched(&self) -> bool {
        self.budget.is_some()
            || self.image_budget.is_some()
            || self.max_error.is_some_and(|e| e < 1.0 || e.is_nan())
    }

    /// Check every option; messages name the option as in this struct (the CLI checks
    /// its flags first and names them `--flag`).
    pub fn validate(&self) -> Result<(), BudgetError> {
        let bad = |m: String| Err(BudgetError::BadOption(m));
        if self.faces.is_some() && self.ratio.is_some() {
            return bad("give faces or ratio, not both".into());
        }
        if self.faces == Some(0) {
            return Err(out_of_range("faces", "must be at least 1".into()));
        }
        if let Some(r) = self.ratio {
            if !(r > 0.0 && r <= 1.0) {
                return Err(out_of_range("ratio", format!("must be in (0, 1], got {r}")));
            }
        }
        let d = DecimateOptions::default();
        if self.decimate.target_faces.is_some() || self.decimate.ratio != d.ratio {
            return bad("set the face target with faces or ratio, not in the decimator's options".into());
        }
        crate::options::check_max_error(self.max_error)?;
        self.decimate_options().validate()?;
        if let Some(b) = self.budget_options() {
            b.validate()?;
        }
        Ok(())
    }

    /// The decimator's options with the face target (or, with a budget, the floor).
    pub fn decimate_options(&self) -> DecimateOptions {
        let default_ratio =
            if self.searched() { DEFAULT_FLOOR_RATIO } else { DecimateOptions::default().ratio };
        DecimateOptions {
            target_faces: self.faces,
            ratio: self.ratio.unwrap_or(default_ratio),
            ..self.decimate.clone()
        }
    }

    /// The budget loop's options, with a budget or an error bound.
    pub fn budget_options(&self) -> Option<BudgetOptions> {
        let perceptual = self.budget.is_some() || self.image_budget.is_some();
        self.searched().then_some(BudgetOptions {
            budget: self.budget,
            image_budget: self.image_budget,
            // Every budget holds the default bound unless told otherwise (SPEC §5.7).
            max_error: self.max_error.or(perceptual.then_some(DEFAULT_MAX_ERROR)),
            estimates: self.estimates,
            batch: self.batch,
            patience: self.patience,
            resolution: self.resolution,
            curvature: self.curvature,
            bins: self.bins,
        })
    }
}

/// The result of [`simplify`].
#[derive(Debug, Clone)]
pub struct Simplified {
    /// The simplified mesh (live vertices in increasing source index, with its attributes).
    pub mesh: Mesh,
    /// `vertex_map[i]`: the source vertex (index into the input's positions) output vertex
    /// `i` is; it may have moved.
    pub vertex_map: Vec<u32>,
    /// The report `sidm simplify --report` writes, without `input.file`, `output.file`,
    /// `time_ms.load` and `time_ms.write` (`time_ms.total` is this call's).
    pub report: Value,
    /// How the run ended when it is not the plain case (also in `report.notes`).
    pub notes: Vec<String>,
    /// What cleaning dropped and counted.
    pub clean: CleanReport,
    pub stats: DecimateStats,
    /// With a budget: the search (checkpoints, bisection, the chosen state). Its `mesh` and
    /// `vertex_birth` are moved to [`Simplified::mesh`] and [`Simplified::vertex_map`]
    /// (left empty here).
    pub search: Option<BudgetResult>,
}

/// Clean a copy of `mesh` and simplify it by `opts` (see the module docs).
pub fn simplify(mesh: &Mesh, opts: &Options) -> Result<Simplified, BudgetError> {
    simplify_owned(mesh.clone(), opts, &mut |_| {})
}

/// [`simplify`] on a mesh the caller gives away (cleaned in place, no copy);
/// `progress` sees every evaluated checkpoint of a budgeted run.
pub fn simplify_owned(
    mesh: Mesh,
    opts: &Options,
    progress: &mut dyn FnMut(&Checkpoint),
) -> Result<Simplified, BudgetError> {
    opts.validate()?;
    let t0 = Instant::now();
    let (mesh, clean) = sidm_mesh::clean(mesh)?;
    let input = Counts { vertices: mesh.positions.len(), faces: mesh.faces.len() };
    let dec = opts.decimate_options();
    match opts.budget_options() {
        Some(b) => searched(mesh, input, clean, &dec, &b, progress, t0),
        None => plain(mesh, input, clean, &dec, opts.max_error, t0),
    }
}

fn plain(
    mesh: Mesh,
    input: Counts,
    clean: CleanReport,
    dec: &DecimateOptions,
    max_error: Option<f64>,
    t0: Instant,
) -> Result<Simplified, BudgetError> {
    let t = Instant::now();
    let out = sidm_qem::decimate_owned(mesh, dec)?;
    let decimate_ms = ms(t);
    let output = Counts { vertices: out.mesh.positions.len(), faces: out.mesh.faces.len() };
    let notes = report::notes(&out.stats);
    let frame = Frame { input, output, total_ms: ms(t0), notes: &notes };
    let report = report::plain_report(&frame, &out.stats, decimate_ms, max_error);
    Ok(Simplified {
        mesh: out.mesh,
        vertex_map: out.vertex_birth,
        report,
        notes,
        clean,
        stats: out.stats,
        search: None,
    })
}

fn searched(
    mesh: Mesh,
    input: Counts,
    clean: CleanReport,
    floor: &DecimateOptions,
    opts: &BudgetOptions,
    progress: &mut dyn FnMut(&Checkpoint),
    t0: Instant,
) -> Result<Simplified, BudgetError> {
    let mut r = simplify_to_budget(&mesh, floor, opts, progress)?;
    drop(mesh);
    let out = std::mem::take(&mut r.mesh);
    let vertex_map = std::mem::take(&mut r.vertex_birth);
    let output = Counts { vertices: out.positions.len(), faces: out.faces.len() };
    let notes = report::budget_notes(&r);
    let frame = Frame { input, output, total_ms: ms(t0), notes: &notes };
    let report = report::budget_report(&frame, &r, opts);
    Ok(Simplified { mesh: out, vertex_map, report, notes, clean, stats: r.stats.clone(), search: Some(r) })
}

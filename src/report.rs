//! The JSON of `sidm simplify --report` (SPEC §6), built in one place for the CLI and the
//! one-call facade ([`crate::simplify`]), so the two cannot drift. Key names are part of the
//! contract (README "JSON keys"); serde_json keeps object keys sorted, so a caller that adds
//! keys (the CLI: file names, load and write times) gets the same bytes as if they had
//! been built here.
//!
//! ```text
//! plain:  { input, output, time_ms: {init, collapse, decimate, total}, decimation, notes,
//!           max_error }
//! search: { input, output, budget, image_budget, max_error, h_source, h_output, sidm,
//!           image_error, hausdorff_max, estimates, bins, curvature, batch, patience,
//!           floor_faces, stop, chosen, checkpoints, bisection, time_ms: {init, collapse,
//!           saliency, image, geometric, bisection, verify, total}, decimation, notes }
//! ```

use crate::{BudgetOptions, BudgetResult, BudgetStop, Checkpoint, Values};
use serde_json::{json, Value};
use sidm_qem::DecimateStats;

/// Vertex and face counts of the input and the output (the report's `input` / `output`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Counts {
    pub(crate) vertices: usize,
    pub(crate) faces: usize,
}

impl Counts {
    fn json(self) -> Value {
        json!({ "vertices": self.vertices, "faces": self.faces })
    }
}

/// Decimation statistics as the report's `decimation` object.
pub fn decimation_json(s: &DecimateStats) -> Value {
    json!({
        "target_faces": s.target_faces,
        "collapses": s.collapses,
        "reached_target": s.reached_target,
        "stop_reason": format!("{:?}", s.reason),
        "max_error": s.max_error,
        "rejections": {
            "frozen": s.rejections.frozen,
            "link": s.rejections.link,
            "normal_turn": s.rejections.normal_turn,
            "fold": s.rejections.fold,
            "source_flip": s.rejections.source_flip,
            "quality": s.rejections.quality,
            "seam": s.rejections.seam,
            "uv_flip": s.rejections.uv_flip,
            "skin": s.rejections.skin,
            "small_part": s.rejections.small_part,
        },
        "blocked": {
            "frozen": s.blocked.frozen,
            "link": s.blocked.link,
            "normal_turn": s.blocked.normal_turn,
            "fold": s.blocked.fold,
            "source_flip": s.blocked.source_flip,
            "quality": s.blocked.quality,
            "seam": s.blocked.seam,
            "uv_flip": s.blocked.uv_flip,
            "skin": s.blocked.skin,
            "small_part": s.blocked.small_part,
        },
        "large_collapses": s.large_collapses,
        "pruned_parts": s.pruned_parts,
        "pruned_faces": s.pruned_faces,
        "welded_vertices": s.welded_vertices,
        "frozen_vertices": s.frozen_vertices,
        "non_manifold_vertices": s.non_manifold_vertices,
    })
}

/// Human-readable notes on how a decimation ended, when it is not the plain case.
pub fn notes(s: &DecimateStats) -> Vec<String> {
    use sidm_qem::StopReason::*;
    let mut out = match s.reason {
        TargetAboveInput => vec![format!(
            "target {} faces is not below the input's {}: nothing to remove, output equals input",
            s.target_faces, s.input_faces
        )],
        NoValidCollapse => vec![format!(
            "stopped at {} faces, short of the target {}: every remaining collapse would break a guarantee; {}",
            s.output_faces,
            s.target_faces,
            blocked_note(s)
        )],
        _ => vec![],
    };
    if s.large_collapses > 0 {
        out.push(format!(
            "{} collapses cost more than 1 % of the diagonal (the largest {:.1} %): the guarantees left only costly \
             collapses; --max-error bounds the error instead",
            s.large_collapses,
            100.0 * s.max_error
        ));
    }
    if s.pruned_parts > 0 {
        out.push(format!("{} parts removed whole ({} faces)", s.pruned_parts, s.pruned_faces));
    }
    out
}

/// Which guarantees refuse the edges left (`DecimateStats::blocked`), largest first.
fn blocked_note(s: &DecimateStats) -> String {
    let b = &s.blocked;
    let mut parts = vec![
        (b.seam, "attribute seams (UV, material, group, crease)"),
        (b.link, "the link condition (topology)"),
        (b.normal_turn, "the normal-turn limit"),
        (b.frozen, "a frozen or non-manifold vertex"),
        (b.fold, "the fold test at borders"),
        (b.source_flip, "the source-flip guard"),
        (b.quality, "the face-quality floor"),
        (b.uv_flip, "a UV flip"),
        (b.skin, "different dominant skin joints"),
        (b.small_part, "a small part's shape"),
    ];
    parts.retain(|p| p.0 > 0);
    parts.sort_by_key(|p| std::cmp::Reverse(p.0));
    let total: usize = parts.iter().map(|p| p.0).sum();
    let list: Vec<String> = parts.iter().map(|(n, what)| format!("{n} by {what}")).collect();
    let mut note = format!("of the {total} edges left, {}", list.join(", "));
    if b.seam > 0 {
        note.push_str(" (--permissive relaxes creases and near-continuous seams)");
    }
    note
}

/// The notes of a budgeted run: the decimator's, the floor when it was reached, and the
/// error bound when it stopped the reduction.
pub fn budget_notes(r: &BudgetResult) -> Vec<String> {
    let mut n = notes(&r.stats);
    if r.stop == BudgetStop::FloorReached {
        n.push(format!("the floor of {} faces was reached within the budget", r.floor_faces));
    }
    n.extend(guard_note(r));
    n
}

/// When the error bound, not a budget, stopped the search: the state just past the
/// output passed every budget but exceeded the bound.
fn guard_note(r: &BudgetResult) -> Option<String> {
    let e = r.max_error.filter(|&e| e < 1.0)?;
    if r.budget.is_none() && r.image_budget.is_none() {
        return None;
    }
    let past = r
        .checkpoints
        .iter()
        .chain(&r.bisection)
        .filter(|c| c.collapses > r.chosen.collapses && !c.estimated)
        .min_by_key(|c| c.collapses)?;
    let budgets_hold = r.budget.zip(past.sidm).is_none_or(|(b, s)| s <= b)
        && r.image_budget.zip(past.image_error).is_none_or(|(b, x)| x <= b);
    (budgets_hold && past.hausdorff_max.is_some_and(|h| h > e)).then(|| {
        format!(
            "the error bound stopped the reduction: {} faces are within the budget but their Hausdorff max {:.2e} exceeds --max-error {e}",
            past.faces,
            past.hausdorff_max.unwrap_or(f64::NAN)
        )
    })
}

/// A set of values beside the ones shown ([`Checkpoint::estimate`], [`Checkpoint::exact`]).
fn values_json(v: &Values) -> Value {
    json!({
        "sidm": v.sidm.filter(|s| s.is_finite()),
        "h_q": v.h_q,
        "hausdorff_max": v.hausdorff_max,
        "passed": v.passed,
    })
}

/// One evaluated state of a budgeted run (the report's `checkpoints`, `bisection`, `chosen`).
pub fn checkpoint_json(c: &Checkpoint) -> Value {
    json!({
        "kind": format!("{:?}", c.kind).to_lowercase(),
        "faces": c.faces,
        "vertices": c.vertices,
        "collapses": c.collapses,
        "removed": c.removed,
        // An infinite SIDM (degenerate saliency of a state) is written as null.
        "sidm": c.sidm.filter(|s| s.is_finite()),
        "h_q": c.h_q,
        "image_error": c.image_error,
        "hausdorff_max": c.hausdorff_max,
        "passed": c.passed,
        "estimated": c.estimated,
        "estimate": c.estimate.as_ref().map(values_json),
        "exact": c.exact.as_ref().map(values_json),
        "changed_vertices": c.changed,
        "full_recompute": c.full_recompute,
    })
}

/// What every report has besides its mode's keys: the counts, the notes, the call's time.
pub(crate) struct Frame<'a> {
    pub(crate) input: Counts,
    pub(crate) output: Counts,
    pub(crate) total_ms: f64,
    pub(crate) notes: &'a [String],
}

impl Frame<'_> {
    /// `{input, output, time_ms (with total), decimation, notes}`.
    fn json(&self, mut time_ms: Value, stats: &DecimateStats) -> Value {
        time_ms["total"] = json!(self.total_ms);
        json!({
            "input": self.input.json(),
            "output": self.output.json(),
            "time_ms": time_ms,
            "decimation": decimation_json(stats),
            "notes": self.notes,
        })
    }
}

/// The report of a plain decimation (`decimate_ms`: the decimation call; `max_error`: the
/// bound asked, 1 or more being none).
pub(crate) fn plain_report(
    frame: &Frame<'_>,
    stats: &DecimateStats,
    decimate_ms: f64,
    max_error: Option<f64>,
) -> Value {
    let time_ms = json!({ "init": stats.init_ms, "collapse": stats.collapse_ms, "decimate": decimate_ms });
    let mut v = frame.json(time_ms, stats);
    v["max_error"] = json!(max_error);
    v
}

/// The report of a budgeted run (`r.mesh` may already have been moved out: the frame has
/// the counts).
pub(crate) fn budget_report(frame: &Frame<'_>, r: &BudgetResult, opts: &BudgetOptions) -> Value {
    let time_ms = json!({
        "init": r.times.init,
        "collapse": r.times.collapse,
        "saliency": r.times.saliency,
        "image": r.times.image,
        "geometric": r.times.geometric,
        "bisection": r.times.bisection,
        "verify": r.times.verify,
    });
    let mut v = frame.json(time_ms, &r.stats);
    let keys = json!({
        "budget": r.budget,
        "image_budget": r.image_budget,
        "h_source": r.h_source,
        "h_output": r.h_output,
        "sidm": r.sidm,
        "image_error": r.image_error,
        "max_error": r.max_error,
        "hausdorff_max": r.hausdorff_max,
        "estimates": opts.estimates.name(),
        "bins": r.bins,
        "curvature": opts.curvature.name(),
        "batch": opts.batch,
        "patience": opts.patience,
        "floor_faces": r.floor_faces,
        "stop": format!("{:?}", r.stop),
        "chosen": checkpoint_json(&r.chosen),
        "checkpoints": r.checkpoints.iter().map(checkpoint_json).collect::<Vec<_>>(),
        "bisection": r.bisection.iter().map(checkpoint_json).collect::<Vec<_>>(),
    });
    if let (Some(o), Value::Object(k)) = (v.as_object_mut(), keys) {
        o.extend(k);
    }
    v
}

/// `sidm compare --json`: the entropies, SIDM and what they were measured with.
pub fn compare_json(c: &sidm_saliency::Comparison, curvature: sidm_saliency::CurvatureKind) -> Value {
    json!({
        "h_source": c.h_source,
        "h_other": c.h_other,
        "sidm": c.sidm,
        "bins": c.bins,
        "diagonal": c.diagonal,
        "curvature": curvature.name(),
    })
}

/// `compare --geometric`'s keys: two-sided Hausdorff max / mean / RMS (fractions of the
/// source's diagonal) and the sample count.
pub fn add_geometric(v: &mut Value, g: &sidm_spatial::GeometricError) {
    v["hausdorff_max"] = json!(g.hausdorff_max);
    v["hausdorff_mean"] = json!(g.hausdorff_mean);
    v["hausdorff_rms"] = json!(g.hausdorff_rms);
    v["geometric_samples"] = json!(g.samples);
}

/// `compare --image`'s keys: SSIM over the views, the image error and the worst view.
pub fn add_image(v: &mut Value, e: &sidm_render::ImageError) {
    v["image_ssim_mean"] = json!(e.ssim_mean);
    v["image_ssim_min"] = json!(e.ssim_min);
    v["image_error"] = json!(e.error());
    v["image_worst_view"] = json!(e.worst_view);
    v["image_worst_view_dir"] = json!(e.per_view[e.worst_view].dir);
    v["image_normal_diff_mean"] = json!(e.normal_diff_mean);
    v["image_views"] = json!(e.per_view.len());
}

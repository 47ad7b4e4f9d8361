//! `sidm simplify --budget B` / `--image-budget E` / `--max-error E`: the search of SPEC §5
//! (with issue 8's image-space rule and §5.7's error bound), its report, plot and progress
//! bar.

use super::simplify::{ms, notes, stats_json, Args};
use crate::error::CliError;
use crate::load::{load_mesh, print_stdout, write_text};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::{json, Value};
use sidm::{
    simplify_to_budget, BudgetError, BudgetOptions, BudgetResult, BudgetStop, Checkpoint, CheckpointKind,
    DecimateOptions, Values,
};
use std::io::IsTerminal;
use std::time::Instant;

pub fn run(args: &Args, floor: DecimateOptions) -> Result<(), CliError> {
    let perceptual = args.budget.is_some() || args.image_budget.is_some();
    let opts = BudgetOptions {
        budget: args.budget,
        image_budget: args.image_budget,
        // Every budget holds the default bound unless told otherwise (SPEC §5.7).
        max_error: args.max_error.or(perceptual.then_some(sidm::DEFAULT_MAX_ERROR)),
        batch: args.batch,
        patience: args.patience,
        resolution: args.resolution,
        curvature: args.curvature,
        bins: args.bins,
        estimates: args.estimates.into(),
    };
    opts.validate().map_err(|e| CliError::Usage(format!("--{e}")))?;
    let t0 = Instant::now();
    let loaded = load_mesh(&args.input)?;
    let load_ms = ms(t0);
    let input = (loaded.mesh.positions.len(), loaded.mesh.faces.len());

    let bar = progress_bar(args.quiet, (1.0 / opts.batch).ceil() as u64, "checkpoints");
    let mut on_checkpoint = |c: &Checkpoint| {
        if let Some(b) = &bar {
            if c.kind != CheckpointKind::Source {
                b.inc(1);
            }
            b.set_message(format!("{} faces{}", c.faces, metrics_text(c)));
        }
    };
    let r = simplify_to_budget(&loaded.mesh, &floor, &opts, &mut on_checkpoint).map_err(|e| match e {
        BudgetError::BadOption(m) => CliError::Usage(m),
        BudgetError::DegenerateSource => CliError::Input(format!("{}: {e}", args.input.display())),
        BudgetError::Saliency(e) => CliError::Input(format!("{}: {e}", args.input.display())),
        BudgetError::Render(e) => CliError::Input(format!("{}: {e}", args.input.display())),
        BudgetError::Spatial(e) => CliError::Input(format!("{}: {e}", args.input.display())),
        e => CliError::Other(e.into()),
    })?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }

    let t = Instant::now();
    sidm_io::write_mesh(&args.output, &r.mesh)?;
    let write_ms = ms(t);

    let mut notes = notes(&r.stats);
    if r.stop == BudgetStop::FloorReached {
        notes.push(format!("the floor of {} faces was reached within the budget", r.floor_faces));
    }
    notes.extend(guard_note(&r));
    for n in &notes {
        eprintln!("sidm: note: {n}");
    }
    if let Some(path) = &args.plot {
        let svg = super::plot::render_svg(&r, &super::plot::file_title(&args.input))
            .map_err(|e| CliError::Other(anyhow::anyhow!("plot: {e}")))?;
        write_text(path, &svg)?;
    }
    if let Some(path) = &args.report {
        let report = json!({
            "input": { "file": args.input.display().to_string(), "vertices": input.0, "faces": input.1 },
            "output": {
                "file": args.output.display().to_string(),
                "vertices": r.mesh.positions.len(),
                "faces": r.mesh.faces.len(),
            },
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
            "time_ms": {
                "load": load_ms,
                "init": r.times.init,
                "collapse": r.times.collapse,
                "saliency": r.times.saliency,
                "image": r.times.image,
                "geometric": r.times.geometric,
                "bisection": r.times.bisection,
                "verify": r.times.verify,
                "write": write_ms,
                "total": ms(t0),
            },
            "decimation": stats_json(&r.stats),
            "notes": notes,
        });
        write_text(path, &(serde_json::to_string_pretty(&report)? + "\n"))?;
    }
    if !args.quiet {
        let c = &r.chosen;
        let mut line = format!(
            "{}: {} -> {} faces ({:.1} % removed)",
            args.output.display(),
            input.1,
            r.mesh.faces.len(),
            100.0 * (1.0 - r.mesh.faces.len() as f64 / input.1 as f64)
        );
        if let (Some(s), Some(b)) = (r.sidm, r.budget) {
            line += &format!(", SIDM {s:.4} <= budget {b}");
            if let (Some(hp), Some(hq)) = (r.h_source, r.h_output) {
                line += &format!(" (H_p {hp:.4}, H_q {hq:.4})");
            }
        }
        if let (Some(e), Some(b)) = (r.image_error, r.image_budget) {
            line += &format!(", image error {e:.4} <= {b}");
        }
        if let (Some(h), Some(e)) = (r.hausdorff_max, r.max_error) {
            line += &format!(", Hausdorff max {h:.2e} <= {e}");
        }
        debug_assert_eq!(c.faces, r.mesh.faces.len());
        print_stdout(&format!("{line}, {:.0} ms\n", ms(t0)))?;
    }
    Ok(())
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

/// ", SIDM x, image y, Hausdorff z" for the metrics a checkpoint has.
fn metrics_text(c: &Checkpoint) -> String {
    let mut t = String::new();
    if let Some(s) = c.sidm {
        t += &format!(", SIDM {s:.4}");
    }
    if let Some(e) = c.image_error {
        t += &format!(", image {e:.4}");
    }
    if let Some(h) = c.hausdorff_max {
        t += &format!(", Hausdorff {h:.2e}");
    }
    t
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

fn checkpoint_json(c: &Checkpoint) -> Value {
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

/// A bar on stderr when it is a terminal (and not --quiet): `unit` done (checkpoints for
/// `simplify --budget`, files for `lod`) and a message (current faces, SIDM).
pub fn progress_bar(quiet: bool, len: u64, unit: &str) -> Option<ProgressBar> {
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let b = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    b.set_style(
        ProgressStyle::with_template(&format!(
            "{{spinner}} {unit} {{pos}}/{{len}} [{{bar:30}}] {{msg}} ({{elapsed}})"
        ))
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    Some(b)
}

//! `sidm simplify --budget B` / `--image-budget E`: the perceptual budget loop of SPEC §5
//! (and issue 8's image-space rule), its report, plot and progress bar.

use super::simplify::{ms, notes, stats_json, Args};
use crate::error::CliError;
use crate::load::{load_mesh, print_stdout, write_text};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::{json, Value};
use sidm::{
    simplify_to_budget, BudgetError, BudgetOptions, BudgetStop, Checkpoint, CheckpointKind, DecimateOptions,
};
use std::io::IsTerminal;
use std::time::Instant;

pub fn run(args: &Args, floor: DecimateOptions) -> Result<(), CliError> {
    let opts = BudgetOptions {
        budget: args.budget,
        image_budget: args.image_budget,
        batch: args.batch,
        patience: args.patience,
        resolution: args.resolution,
        curvature: args.curvature,
        bins: args.bins,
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
        debug_assert_eq!(c.faces, r.mesh.faces.len());
        print_stdout(&format!("{line}, {:.0} ms\n", ms(t0)))?;
    }
    Ok(())
}

/// ", SIDM x, image y" for the metrics a checkpoint has.
fn metrics_text(c: &Checkpoint) -> String {
    let mut t = String::new();
    if let Some(s) = c.sidm {
        t += &format!(", SIDM {s:.4}");
    }
    if let Some(e) = c.image_error {
        t += &format!(", image {e:.4}");
    }
    t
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
        "passed": c.passed,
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

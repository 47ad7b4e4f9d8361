//! `sidm simplify IN OUT [--faces N | --ratio R] [--budget B] [--image-budget E]
//! [--max-error E] [--batch F] [--patience K] [--resolution C] [--estimates on|off|audit]
//! [--curvature taubin|cotan] [--bins N] [--preserve-boundary] [--attribute-weight W]
//! [--no-source-flip-guard] [--permissive] [--prune] [--compress] [--report FILE.json]
//! [--plot FILE.svg] [--quiet]` (SPEC §5, §6).
//! Without a target, a budget or an error bound it keeps 50 % of the faces, like MeshLab.
//! A glTF input with a glTF OUT keeps its scene and decimates each mesh on its own
//! (`scene.rs`, SPEC §5.9).

use super::flags::{check_max_error, checked_options, options, Args};
use super::report::{metrics_text, ms, progress_bar, summary_line};
use crate::error::CliError;
use crate::load::{load_mesh, print_stdout, write_text};
use serde_json::json;
use sidm::{Checkpoint, CheckpointKind};
use sidm_qem::DecimateOptions;
use std::time::Instant;

pub fn run(args: Args) -> Result<(), CliError> {
    // `simplify IN IN` replaces IN on success (asked for explicitly); a report or a plot
    // over the input, or over OUT or each other, is a mistake that would lose a file.
    let mut side = Vec::new();
    side.extend(args.report.as_deref().map(|p| ("--report", p)));
    side.extend(args.plot.as_deref().map(|p| ("--plot", p)));
    crate::paths::check_outputs(&[&args.input], &side)?;
    side.insert(0, ("OUT", args.output.as_path()));
    crate::paths::check_outputs(&[], &side)?;
    check_max_error(args.max_error)?;
    if super::scene::is_scene(&args.input, &args.output) {
        let base = if args.searched() { sidm::DEFAULT_FLOOR_RATIO } else { DecimateOptions::default().ratio };
        let floor = checked_options(args.faces, args.ratio, base, &args.decimation)?;
        return super::scene::run(&args, floor);
    }
    if args.compress {
        return Err(CliError::Usage("--compress needs a glTF input and a .gltf or .glb OUT".into()));
    }
    let opts = options(&args)?;
    let t0 = Instant::now();
    let loaded = load_mesh(&args.input)?;
    let load_ms = ms(t0);
    let input = (loaded.mesh.positions.len(), loaded.mesh.faces.len());

    let batches = (1.0 / opts.batch).ceil() as u64;
    let bar = opts.searched().then(|| progress_bar(args.quiet, batches, "checkpoints")).flatten();
    let mut on_checkpoint = |c: &Checkpoint| {
        if let Some(b) = &bar {
            if c.kind != CheckpointKind::Source {
                b.inc(1);
            }
            b.set_message(format!("{} faces{}", c.faces, metrics_text(c)));
        }
    };
    let out = sidm::simplify_owned(loaded.mesh, &opts, &mut on_checkpoint)
        .map_err(|e| CliError::from_facade(e, Some(&args.input)))?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }

    let t = Instant::now();
    sidm_io::write_mesh(&args.output, &out.mesh)?;
    let write_ms = ms(t);

    for n in &out.notes {
        eprintln!("sidm: note: {n}");
    }
    if let (Some(path), Some(r)) = (&args.plot, &out.search) {
        let svg = super::plot::render_svg(r, &super::plot::file_title(&args.input))
            .map_err(|e| CliError::Other(anyhow::anyhow!("plot: {e}")))?;
        write_text(path, &svg)?;
    }
    if let Some(path) = &args.report {
        let mut report = out.report.clone();
        report["input"]["file"] = json!(args.input.display().to_string());
        report["output"]["file"] = json!(args.output.display().to_string());
        report["time_ms"]["load"] = json!(load_ms);
        report["time_ms"]["write"] = json!(write_ms);
        report["time_ms"]["total"] = json!(ms(t0));
        write_text(path, &(serde_json::to_string_pretty(&report)? + "\n"))?;
    }
    if !args.quiet {
        print_stdout(&(summary_line(&args.output, input, &out) + &format!(", {:.0} ms\n", ms(t0))))?;
    }
    Ok(())
}

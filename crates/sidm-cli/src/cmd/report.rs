//! What the CLI shows of a run (`simplify`, with or without a budget, and `lod`): the
//! progress bar on stderr, the summary line and the metrics reached on stdout, and the
//! milliseconds of the `time_ms` keys. The run, its notes and its `--report` JSON are the
//! facade's ([`sidm::simplify_owned`], [`sidm::report`]).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use sidm::{Checkpoint, Simplified};
use std::io::IsTerminal;
use std::path::Path;

pub use sidm::ms;

/// The stdout line of `simplify` without the time: counts, and with a budget the metrics
/// reached (`input`: vertices and faces of the cleaned input).
pub fn summary_line(output: &Path, input: (usize, usize), out: &Simplified) -> String {
    let faces = out.mesh.faces.len();
    let Some(r) = &out.search else {
        return format!(
            "{}: {} -> {} faces, {} -> {} vertices, max error {:.3e} of the diagonal",
            output.display(),
            input.1,
            faces,
            input.0,
            out.mesh.positions.len(),
            out.stats.max_error,
        );
    };
    let mut line = format!(
        "{}: {} -> {} faces ({:.1} % removed)",
        output.display(),
        input.1,
        faces,
        100.0 * (1.0 - faces as f64 / input.1 as f64)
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
    debug_assert_eq!(r.chosen.faces, faces);
    line
}

/// ", SIDM x, image y, Hausdorff z" for the metrics a checkpoint has.
pub fn metrics_text(c: &Checkpoint) -> String {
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

//! The JSON report and the Markdown table of a comparison run.
//!
//! Speed and error ratios are against MeshLab's better setting (lower two-sided RMS) on
//! the same mesh and ratio, measured in the same run.

use crate::harness::{Report, RunRecord};
use crate::meshopt_tool::MESHOPT_CRATE_VERSION;
use crate::tool::Tool;
use serde_json::{json, Value};
use std::fmt::Write;
use std::time::{SystemTime, UNIX_EPOCH};

/// Today's UTC date and time, `YYYY-MM-DD HH:MM UTC`.
pub fn utc_now() -> String {
    let secs = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs()) as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let (y, m, d) = civil_from_days(days);
    format!("{y:04}-{m:02}-{d:02} {:02}:{:02} UTC", rem / 3600, rem % 3600 / 60)
}

/// Howard Hinnant's `civil_from_days`: days since 1970-01-01 to (year, month, day).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

/// Versions of everything compared.
pub fn versions(report: &Report) -> Value {
    json!({
        "sidm": format!("{} (pre-commit)", env!("CARGO_PKG_VERSION")),
        "meshopt_crate": MESHOPT_CRATE_VERSION,
        "pymeshlab": report.meshlab.as_ref().map(|v| v.pymeshlab.clone()),
        "meshlab_banner": report.meshlab.as_ref().map(|v| v.banner.clone()),
    })
}

/// The better MeshLab run (lower two-sided RMS) for `mesh` at `ratio`.
pub fn meshlab_best<'a>(report: &'a Report, mesh: &str, ratio: f64) -> Option<&'a RunRecord> {
    report
        .runs
        .iter()
        .filter(|r| r.mesh == mesh && r.ratio == ratio && r.tool.is_meshlab())
        .min_by(|a, b| a.metrics.error.hausdorff_rms.total_cmp(&b.metrics.error.hausdorff_rms))
}

fn run_json(report: &Report, r: &RunRecord) -> Value {
    let e = &r.metrics.error;
    let side = |s: &sidm_spatial::OneSided| json!({"max": s.max, "mean": s.mean, "rms": s.rms, "samples": s.samples});
    let best = meshlab_best(report, &r.mesh, r.ratio);
    json!({
        "mesh": r.mesh,
        "ratio": r.ratio,
        "tool": r.tool.name(),
        "target_faces": r.target_faces,
        "output_faces": r.metrics.output_faces,
        "output_vertices": r.metrics.output_vertices,
        "time_ms": r.time_ms(),
        "times_ms": r.times_ms,
        "hausdorff_max": e.hausdorff_max,
        "hausdorff_mean": e.hausdorff_mean,
        "hausdorff_rms": e.hausdorff_rms,
        "a_to_b": side(&e.a_to_b),
        "b_to_a": side(&e.b_to_a),
        "samples": e.samples,
        "flipped_faces": r.metrics.flipped_faces,
        "non_manifold_edges": r.metrics.non_manifold_edges,
        "metric_us_per_query": r.metrics.us_per_query,
        "speedup_vs_meshlab_best": best.map(|b| b.time_ms() / r.time_ms()),
        "rms_vs_meshlab_best": best.map(|b| e.hausdorff_rms / b.metrics.error.hausdorff_rms),
    })
}

/// The whole report as one JSON object.
pub fn to_json(report: &Report, date: &str) -> Value {
    json!({
        "date": date,
        "threads": rayon::current_num_threads(),
        "reps": report.reps,
        "versions": versions(report),
        "error_definition": "two-sided, samples of both surfaces (10 per face, clamped to [1e3, 1e6] per side), distances over the source bbox diagonal; mean and rms pooled over both sides",
        "meshes": report.meshes,
        "runs": report.runs.iter().map(|r| run_json(report, r)).collect::<Vec<_>>(),
        "notes": report.notes,
    })
}

fn tool_order(t: Tool) -> usize {
    match t {
        Tool::Sidm => 0,
        Tool::SidmNoFlipGuard => 1,
        Tool::SidmWeld => 2,
        Tool::MeshlabDefault => 3,
        Tool::MeshlabBest => 4,
        Tool::Meshopt => 5,
    }
}

/// The Markdown tables, one per ratio.
pub fn to_markdown(report: &Report, date: &str) -> String {
    let mut s = String::new();
    let v = versions(report);
    let text = |k: &str| v[k].as_str().unwrap_or("n/a").to_string();
    let _ = writeln!(
        s,
        "Run: {date}, {} rayon threads, median of {} reps.",
        rayon::current_num_threads(),
        report.reps
    );
    let _ = writeln!(
        s,
        "Versions: sidm {}, meshopt crate {}, pymeshlab {} ({}).\n",
        text("sidm"),
        text("meshopt_crate"),
        text("pymeshlab"),
        text("meshlab_banner")
    );
    let _ = writeln!(
        s,
        "Errors are two-sided (samples of both surfaces), as fractions of the source bbox \
         diagonal; `×ML` columns are ratios against MeshLab's better setting on the same row \
         group (speed-up = MeshLab time / tool time; RMS ratio = tool RMS / MeshLab RMS).\n"
    );
    let mut ratios: Vec<f64> = report.runs.iter().map(|r| r.ratio).collect();
    ratios.sort_by(|a, b| b.total_cmp(a));
    ratios.dedup();
    for ratio in ratios {
        let _ = writeln!(s, "### {:.0} % of the faces\n", ratio * 100.0);
        let _ = writeln!(
            s,
            "| mesh | faces in | tool | faces out | time ms | speed-up ×ML | RMS | RMS ×ML | Hausdorff max | mean | flipped | non-manifold edges |"
        );
        let _ = writeln!(s, "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
        for m in &report.meshes {
            let mut rows: Vec<&RunRecord> =
                report.runs.iter().filter(|r| r.mesh == m.name && r.ratio == ratio).collect();
            rows.sort_by_key(|r| tool_order(r.tool));
            let best = meshlab_best(report, &m.name, ratio);
            for r in rows {
                let e = &r.metrics.error;
                let (speed, rms) = match best {
                    Some(b) => (
                        format!("{:.1}", b.time_ms() / r.time_ms()),
                        format!("{:.3}", e.hausdorff_rms / b.metrics.error.hausdorff_rms),
                    ),
                    None => ("n/a".into(), "n/a".into()),
                };
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {:.1} | {} | {:.2e} | {} | {:.2e} | {:.2e} | {} | {} |",
                    m.name,
                    m.faces,
                    r.tool.name(),
                    r.metrics.output_faces,
                    r.time_ms(),
                    speed,
                    e.hausdorff_rms,
                    rms,
                    e.hausdorff_max,
                    e.hausdorff_mean,
                    r.metrics.flipped_faces,
                    r.metrics.non_manifold_edges
                );
            }
        }
        s.push('\n');
    }
    for n in &report.notes {
        let _ = writeln!(s, "Note: {n}");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn civil_dates() {
        assert_eq!(civil_from_days(0), (1970, 1, 1));
        assert_eq!(civil_from_days(19_723), (2024, 1, 1));
        assert_eq!(civil_from_days(11_016), (2000, 2, 29));
    }
}

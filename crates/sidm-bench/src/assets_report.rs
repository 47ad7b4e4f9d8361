//! The assets table's JSON and Markdown, with the issue-19 criteria checked per file and
//! ratio: at one face count, sidm's two-sided RMS at most meshopt-attributes' and its
//! Hausdorff max at most 1.1× its max; sidm's faces at most 1.01× what meshoptimizer
//! reaches within a 1 % error; no UV-flipped face; no new non-manifold edge.

use crate::assets::{AssetReport, AssetRow};
use serde_json::{json, Value};
use std::fmt::Write;

/// The rows compared at one face count for `file` at `ratio`: (sidm, meshopt-attributes).
pub fn same_count<'a>(
    report: &'a AssetReport,
    file: &str,
    ratio: f64,
) -> Option<(&'a AssetRow, &'a AssetRow)> {
    let rows: Vec<&AssetRow> = report.rows.iter().filter(|r| r.file == file && r.ratio == ratio).collect();
    let find = |p: &dyn Fn(&str) -> bool| rows.iter().copied().find(|r| p(&r.tool));
    let sidm = find(&|t| t.starts_with("sidm@")).or_else(|| find(&|t| t == "sidm"))?;
    let mo =
        find(&|t| t.starts_with("meshopt-attributes@")).or_else(|| find(&|t| t == "meshopt-attributes"))?;
    Some((sidm, mo))
}

/// The criteria for `file` at `ratio`: (RMS, Hausdorff, faces, UV flips, non-manifold).
pub fn verdict(report: &AssetReport, file: &str, ratio: f64) -> Option<[bool; 5]> {
    let (s, m) = same_count(report, file, ratio)?;
    let find = |t: &str| report.rows.iter().find(|r| r.file == file && r.ratio == ratio && r.tool == t);
    let (sidm, one) = (find("sidm")?, find("meshopt-attributes-1%")?);
    Some([
        s.rms <= m.rms * (1.0 + 1e-9),
        s.hausdorff_max <= 1.1 * m.hausdorff_max,
        sidm.faces as f64 <= 1.01 * one.faces as f64,
        sidm.uv_flipped.unwrap_or(0) == 0,
        sidm.new_non_manifold_edges <= 0,
    ])
}

pub fn to_json(report: &AssetReport, date: &str) -> Value {
    json!({
        "date": date,
        "reps": report.reps,
        "meshlab": report.meshlab,
        "rows": report.rows,
        "notes": report.notes,
    })
}

fn mark(ok: bool) -> &'static str {
    if ok {
        "yes"
    } else {
        "**no**"
    }
}

/// Markdown: the criteria table, then every row per ratio.
pub fn to_markdown(report: &AssetReport, date: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Run: {date}, {} rayon threads, median of {} reps.",
        rayon::current_num_threads(),
        report.reps
    );
    if let Some(v) = &report.meshlab {
        let _ = writeln!(s, "MeshLab: {} ({}).", v.pymeshlab, v.banner);
    }
    let _ = writeln!(s, "\nCriteria (issue 19), sidm against meshopt-attributes at one face count:\n");
    let _ = writeln!(s, "| file | ratio | faces sidm / mo 1 % | RMS sidm / mo | max sidm / mo | RMS ≤ | max ≤ 1.1× | faces ≤ 1.01× | 0 UV flips | 0 new NM |");
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---|---|---|---|---|");
    let mut files: Vec<&str> = report.rows.iter().map(|r| r.file.as_str()).collect();
    files.dedup();
    let mut ratios: Vec<f64> = report.rows.iter().map(|r| r.ratio).collect();
    ratios.sort_by(|a, b| b.total_cmp(a));
    ratios.dedup();
    for f in &files {
        for &r in &ratios {
            let (Some((a, b)), Some(v)) = (same_count(report, f, r), verdict(report, f, r)) else { continue };
            let one = report
                .rows
                .iter()
                .find(|x| x.file == *f && x.ratio == r && x.tool == "meshopt-attributes-1%");
            let sidm = report.rows.iter().find(|x| x.file == *f && x.ratio == r && x.tool == "sidm");
            let _ = writeln!(
                s,
                "| {f} | {r} | {} / {} | {:.2e} / {:.2e} | {:.2e} / {:.2e} | {} | {} | {} | {} | {} |",
                sidm.map_or(0, |x| x.faces),
                one.map_or(0, |x| x.faces),
                a.rms,
                b.rms,
                a.hausdorff_max,
                b.hausdorff_max,
                mark(v[0]),
                mark(v[1]),
                mark(v[2]),
                mark(v[3]),
                mark(v[4]),
            );
        }
    }
    for &r in &ratios {
        let _ = writeln!(s, "\n### {} % of the faces\n", r * 100.0);
        let _ = writeln!(s, "| file | tool | target | faces | RMS | Hausdorff max | UV flipped | new NM edges | image error | time ms |");
        let _ = writeln!(s, "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|");
        for x in report.rows.iter().filter(|x| x.ratio == r) {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {:.2e} | {:.2e} | {} | {} | {:.4} | {:.1} |",
                x.file,
                x.tool,
                x.target_faces,
                x.faces,
                x.rms,
                x.hausdorff_max,
                x.uv_flipped.map_or("-".into(), |n| n.to_string()),
                x.new_non_manifold_edges,
                x.image_error,
                x.time_ms
            );
        }
    }
    for n in &report.notes {
        let _ = writeln!(s, "\nNote: {n}");
    }
    s
}

//! The curve of a budgeted run as an SVG (the paper's Figure 3): SIDM (without a SIDM
//! budget the image error, or with an error bound alone the Hausdorff max) against the
//! fraction of faces removed, one marker per evaluated state, the budget as a line and the
//! chosen state highlighted. Drawn with plotters' SVG backend (no font files needed).

use plotters::prelude::*;
use sidm::{BudgetResult, Checkpoint, CheckpointKind};
use std::path::Path;

/// Reads the plotted metric off a checkpoint.
type Metric = fn(&Checkpoint) -> Option<f64>;

pub fn render_svg(r: &BudgetResult, title: &str) -> Result<String, String> {
    // The metric on the y axis: SIDM when measured, else the image error.
    let (metric, budget, output, name): (Metric, f64, f64, &str) = match (r.budget, r.sidm) {
        (Some(b), Some(s)) => (|c| c.sidm, b, s, "SIDM"),
        _ if r.image_budget.is_some() => {
            (|c| c.image_error, r.image_budget.unwrap_or(0.0), r.image_error.unwrap_or(0.0), "image error")
        }
        _ => {
            (|c| c.hausdorff_max, r.max_error.unwrap_or(0.0), r.hausdorff_max.unwrap_or(0.0), "Hausdorff max")
        }
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (800, 500)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut pts: Vec<(f64, f64, bool)> = r
            .checkpoints
            .iter()
            .chain(&r.bisection)
            .filter_map(|c| metric(c).filter(|v| v.is_finite()).map(|v| (c, v)))
            .map(|(c, v)| (100.0 * c.removed, v, c.kind == CheckpointKind::Bisection))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let ymax = pts.iter().map(|p| p.1).fold(budget * 1.5, f64::max).max(1e-6) * 1.05;
        let xmax = pts.iter().map(|p| p.0).fold(10.0, f64::max).min(100.0);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..xmax, 0.0..ymax)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("faces removed (% of the source)")
            .y_desc(name)
            .draw()
            .map_err(|e| e.to_string())?;
        let batch: Vec<(f64, f64)> = r
            .checkpoints
            .iter()
            .filter_map(|c| metric(c).filter(|v| v.is_finite()).map(|v| (100.0 * c.removed, v)))
            .collect();
        chart
            .draw_series(LineSeries::new(batch.clone(), BLUE.stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label(format!("{name} at checkpoints"))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
        chart
            .draw_series(batch.iter().map(|&(x, y)| Circle::new((x, y), 4, BLUE.filled())))
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(pts.iter().filter(|p| p.2).map(|&(x, y, _)| Cross::new((x, y), 4, MAGENTA)))
            .map_err(|e| e.to_string())?
            .label("bisection")
            .legend(|(x, y)| Cross::new((x + 10, y), 4, MAGENTA));
        chart
            .draw_series(LineSeries::new(vec![(0.0, budget), (xmax, budget)], RED.stroke_width(1)))
            .map_err(|e| e.to_string())?
            .label(format!("budget {budget}"))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
        let c = r.chosen;
        chart
            .draw_series(std::iter::once(Circle::new((100.0 * c.removed, output), 7, GREEN.stroke_width(3))))
            .map_err(|e| e.to_string())?
            .label(format!("output: {} faces, {name} {output:.4}", c.faces))
            .legend(|(x, y)| Circle::new((x + 10, y), 5, GREEN.stroke_width(3)));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

pub fn file_title(p: &Path) -> String {
    p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| p.display().to_string())
}

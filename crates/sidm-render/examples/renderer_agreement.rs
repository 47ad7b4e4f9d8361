//! The image error of meshes against a source by both renderers (issue 22): the
//! rasteriser (the default) and the ray caster (the reference), with their times.
//!
//! ```text
//! cargo run --release -p sidm-render --example renderer_agreement -- SOURCE OTHER...
//! ```
//!
//! Prints one JSON object per line and OTHER: `other`, `raster` and `raycast` (1 − mean
//! SSIM), `delta` (raster − raycast), `raster_ssim_min` / `raycast_ssim_min`,
//! `raster_normal_diff` / `raycast_normal_diff`, and the wall milliseconds of one
//! `PreparedSource::compare` by each (`raster_ms`, `raycast_ms`). Meshes are read and
//! cleaned as the CLI reads them (sidm-io), so OBJ, PLY, glTF and STL all work.

use sidm_render::{ImageOptions, PreparedSource, RenderOptions, Renderer};
use std::path::Path;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 2 {
        eprintln!("usage: renderer_agreement SOURCE OTHER...");
        std::process::exit(2);
    }
    let load = |p: &str| match sidm_io::load_mesh(Path::new(p)) {
        Ok((m, _)) => m,
        Err(e) => {
            eprintln!("{p}: {e}");
            std::process::exit(2);
        }
    };
    let source = load(&args[0]);
    let prepare = |renderer| {
        let d = ImageOptions::default();
        let o = ImageOptions { render: RenderOptions { renderer, ..d.render }, ..d };
        PreparedSource::new(&source, &o).unwrap_or_else(|e| {
            eprintln!("{}: {e}", args[0]);
            std::process::exit(2);
        })
    };
    let (raster, raycast) = (prepare(Renderer::Raster), prepare(Renderer::RayCast));
    for path in &args[1..] {
        let other = load(path);
        let timed = |p: &PreparedSource| {
            let t = Instant::now();
            let e = p.compare(&other).unwrap_or_else(|e| {
                eprintln!("{path}: {e}");
                std::process::exit(2);
            });
            (e, t.elapsed().as_secs_f64() * 1e3)
        };
        let ((a, ta), (b, tb)) = (timed(&raster), timed(&raycast));
        println!(
            "{{\"other\": {path:?}, \"raster\": {}, \"raycast\": {}, \"delta\": {}, \"raster_ssim_min\": {}, \
             \"raycast_ssim_min\": {}, \"raster_normal_diff\": {}, \"raycast_normal_diff\": {}, \
             \"raster_ms\": {ta:.1}, \"raycast_ms\": {tb:.1}}}",
            a.error(),
            b.error(),
            a.error() - b.error(),
            a.ssim_min,
            b.ssim_min,
            a.normal_diff_mean,
            b.normal_diff_mean
        );
    }
}

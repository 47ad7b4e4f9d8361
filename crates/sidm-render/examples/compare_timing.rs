//! Time one stop-rule checkpoint, `PreparedSource::compare` (scene, 24 views at 256 px,
//! 24 SSIMs), by either renderer: the median and fastest wall time of REPS calls and the
//! process CPU seconds per call (all threads, from /proc/self/stat).
//!
//! ```text
//! cargo run --release -p sidm-render --example compare_timing -- SOURCE OTHER [REPS] [raster|raycast]
//! ```
//!
//! Meshes are read as the CLI reads them (sidm-io). `RAYON_NUM_THREADS=1` for one thread.

use sidm_render::{ImageOptions, PreparedSource, RenderOptions, Renderer};
use std::path::Path;
use std::time::Instant;

/// Process CPU time (user + system, all threads) in seconds, from /proc/self/stat.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split(' ').collect();
    Some((f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?) / 100.0)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let renderer = match args.get(3).map(String::as_str) {
        None | Some("raster") => Some(Renderer::Raster),
        Some("raycast") => Some(Renderer::RayCast),
        Some(_) => None,
    };
    let reps = args.get(2).map_or(Ok(10), |s| s.parse::<usize>());
    let (true, Ok(reps), Some(renderer)) = (args.len() >= 2, reps, renderer) else {
        eprintln!("usage: compare_timing SOURCE OTHER [REPS] [raster|raycast]");
        std::process::exit(2);
    };
    let load = |p: &str| {
        sidm_io::load_mesh(Path::new(p)).map(|(m, _)| m).unwrap_or_else(|e| {
            eprintln!("{p}: {e}");
            std::process::exit(2);
        })
    };
    let (source, other) = (load(&args[0]), load(&args[1]));
    let d = ImageOptions::default();
    let opts = ImageOptions { render: RenderOptions { renderer, ..d.render }, ..d };
    let prepared = PreparedSource::new(&source, &opts).expect("a cleaned mesh renders");
    let mut walls = Vec::with_capacity(reps);
    let mut error = 0.0;
    let cpu0 = cpu_seconds();
    for _ in 0..reps.max(1) {
        let t = Instant::now();
        error = prepared.compare(&other).expect("a cleaned mesh renders").error();
        walls.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let cpu = cpu0.zip(cpu_seconds()).map(|(a, b)| (b - a) * 1e3 / walls.len() as f64);
    walls.sort_by(f64::total_cmp);
    println!(
        "{renderer:?}: {} faces, image error {error:.6}, compare median {:.1} ms, fastest {:.1} ms wall, {} ms CPU per call",
        other.faces.len(),
        walls[walls.len() / 2],
        walls[0],
        cpu.map_or("n/a".into(), |c| format!("{c:.1}"))
    );
}

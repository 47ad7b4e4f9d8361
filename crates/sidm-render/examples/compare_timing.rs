//! Time stop-rule checkpoints, `PreparedSource::compare` (scene, 24 views at 256 px, 24
//! SSIMs), by either renderer: REPS rounds over the OTHER meshes in turn against one
//! prepared source, so each call follows a different mesh as in a stop rule (with one
//! OTHER, every call after the first repeats it: the best case of the rasteriser's reuse).
//! Prints the median and fastest wall time per call and the process CPU milliseconds per
//! call (all threads, from /proc/self/stat).
//!
//! ```text
//! cargo run --release -p sidm-render --example compare_timing -- [--raycast] [--reps N] SOURCE OTHER...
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

fn usage() -> ! {
    eprintln!("usage: compare_timing [--raycast] [--reps N] SOURCE OTHER...");
    std::process::exit(2);
}

fn main() {
    let mut args = std::env::args().skip(1).peekable();
    let (mut renderer, mut reps, mut paths) = (Renderer::Raster, 10usize, Vec::new());
    while let Some(a) = args.next() {
        match a.as_str() {
            "--raycast" => renderer = Renderer::RayCast,
            "--reps" => reps = args.next().and_then(|n| n.parse().ok()).unwrap_or_else(|| usage()),
            _ => paths.push(a),
        }
    }
    if paths.len() < 2 {
        usage();
    }
    let load = |p: &str| {
        sidm_io::load_mesh(Path::new(p)).map(|(m, _)| m).unwrap_or_else(|e| {
            eprintln!("{p}: {e}");
            std::process::exit(2);
        })
    };
    let source = load(&paths[0]);
    let others: Vec<_> = paths[1..].iter().map(|p| load(p)).collect();
    let d = ImageOptions::default();
    let opts = ImageOptions { render: RenderOptions { renderer, ..d.render }, ..d };
    let prepared = PreparedSource::new(&source, &opts).expect("a cleaned mesh renders");
    let mut walls = Vec::new();
    let cpu0 = cpu_seconds();
    for _ in 0..reps.max(1) {
        for other in &others {
            let t = Instant::now();
            prepared.compare(other).expect("a cleaned mesh renders");
            walls.push(t.elapsed().as_secs_f64() * 1e3);
        }
    }
    let cpu = cpu0.zip(cpu_seconds()).map(|(a, b)| (b - a) * 1e3 / walls.len() as f64);
    walls.sort_by(f64::total_cmp);
    println!(
        "{renderer:?}: {} meshes of {} faces, compare median {:.1} ms, fastest {:.1} ms wall, {} ms CPU per call",
        others.len(),
        others.iter().map(|m| m.faces.len().to_string()).collect::<Vec<_>>().join("/"),
        walls[walls.len() / 2],
        walls[0],
        cpu.map_or("n/a".into(), |c| format!("{c:.1}"))
    );
}

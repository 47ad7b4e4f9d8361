//! Wall time of the one-call facade `sidm::simplify` on a mesh already in memory (the
//! in-process anchor of the Python bindings' benchmark, `python/bench/simplify_timing.py`):
//!
//! ```text
//! cargo run --release --example simplify_timing -- ../shared/meshes/igea.obj 0.1 7
//! ```
//!
//! prints one JSON line: the median and every run in ms (one untimed warm-up first).

use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (path, ratio, reps) = match args.as_slice() {
        [_, p, r, n] => (p.clone(), r.parse().unwrap_or(0.1), n.parse().unwrap_or(7)),
        _ => {
            eprintln!("usage: simplify_timing MESH RATIO REPS");
            std::process::exit(2);
        }
    };
    let mesh = match sidm::io::load_mesh(std::path::Path::new(&path)) {
        Ok((m, _)) => m,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let opts = sidm::Options { ratio: Some(ratio), ..Default::default() };
    let run = || {
        let t = Instant::now();
        let out = sidm::simplify(&mesh, &opts).map(|s| s.mesh.faces.len());
        (t.elapsed().as_secs_f64() * 1e3, out)
    };
    let _ = run();
    let mut ms: Vec<f64> = Vec::new();
    let mut faces = 0;
    for _ in 0..reps {
        let (t, out) = run();
        match out {
            Ok(f) => faces = f,
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(1);
            }
        }
        ms.push(t);
    }
    let mut sorted = ms.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    println!("{{\"tool\": \"rust\", \"faces\": {faces}, \"median_ms\": {median:.2}, \"runs_ms\": {ms:?}}}");
}

//! The attribute path's cost, measured interleaved (issue 19: a mesh with normals and UVs
//! decimates in at most 1.3x the time of the same geometry without them). For each mesh and
//! thread count, `reps` rounds each run the plain geometry, then the same geometry with
//! generated smooth normals and a cube-map UV atlas (`common::with_generated_attributes`),
//! back to back, so that load from other processes hits both alike; it prints the medians
//! and the median of the per-round ratios, and the medians of `DecimateStats::init_ms` and
//! `collapse_ms` (setup against collapse loop).
//!
//! `cargo run --release -p sidm-qem --example attribute_speed -- 0.1 7 igea dragon`
//! (ratio, rounds, meshes; `THREADS=1,2` picks the rayon pool sizes).

#[path = "../tests/common/mod.rs"]
mod common;

use sidm_qem::{decimate, DecimateOptions};
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Wall milliseconds of one decimation, its face count, and its init and collapse times.
fn time_once(mesh: &sidm_mesh::Mesh, opts: &DecimateOptions) -> (f64, usize, [f64; 2]) {
    let t = Instant::now();
    let out = decimate(std::hint::black_box(mesh), opts).expect("decimation");
    let ms = t.elapsed().as_secs_f64() * 1e3;
    (ms, out.mesh.faces.len(), [out.stats.init_ms, out.stats.collapse_ms])
}

fn main() {
    let mut args = std::env::args().skip(1);
    let ratio: f64 = args.next().and_then(|r| r.parse().ok()).unwrap_or(0.1);
    let rounds: usize = args.next().and_then(|r| r.parse().ok()).unwrap_or(7).max(1);
    let names: Vec<String> = args.collect();
    let names = if names.is_empty() { vec!["igea".into(), "dragon".into()] } else { names };
    let threads: Vec<usize> = std::env::var("THREADS")
        .unwrap_or_else(|_| "1,2".into())
        .split(',')
        .filter_map(|t| t.trim().parse().ok())
        .collect();
    let opts = DecimateOptions { ratio, ..Default::default() };
    println!("| mesh | threads | faces in | plain ms (faces out) | attributes ms (faces out) | ratio of medians | median of round ratios | init ms plain / attr | collapse ms plain / attr |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for name in names {
        let Some(plain) = common::shared_mesh(&format!("{name}.obj")) else { continue };
        let attributed = common::with_generated_attributes(&plain);
        for &n in &threads {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(n).build().expect("pool");
            let (mut a, mut b, mut r) = (Vec::new(), Vec::new(), Vec::new());
            let mut phases: [Vec<f64>; 4] = Default::default();
            let (mut fa, mut fb) = (0, 0);
            for _ in 0..rounds {
                let (ta, ca, pa) = pool.install(|| time_once(&plain, &opts));
                let (tb, cb, pb) = pool.install(|| time_once(&attributed, &opts));
                (fa, fb) = (ca, cb);
                r.push(tb / ta);
                a.push(ta);
                b.push(tb);
                for (p, x) in phases.iter_mut().zip([pa[0], pb[0], pa[1], pb[1]]) {
                    p.push(x);
                }
            }
            let (ma, mb) = (median(a), median(b));
            let [ia, ib, ca, cb] = phases.map(median);
            println!(
                "| {name} | {n} | {} | {ma:.0} ({fa}) | {mb:.0} ({fb}) | {:.2} | {:.2} | {ia:.0} / {ib:.0} | {ca:.0} / {cb:.0} |",
                plain.faces.len(),
                mb / ma,
                median(r)
            );
        }
    }
}

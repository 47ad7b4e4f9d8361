//! Saliency benchmarks on the shared meshes (skipped when absent):
//! `cargo bench -p sidm-saliency --bench saliency` (RAYON_NUM_THREADS=2 for the 2-thread
//! figures; `-- sums` or `-- saliency` for one group).
//!
//! * `sums_*`: `GaussianSums::compute_with` alone, per mode, with a counter of (pair,
//!   sigma) evaluations (8 per unordered pair closer than 24 eps, `exact_pair_count`):
//!   divan's item/s is the inverse of the cost per evaluation (FIELD-NOTES quotes
//!   0.24–0.34 ns for the AVX-512 kernel on 2 threads).
//! * `saliency_*`: `saliency` end to end (curvature + sums + suppression) per mode.
//!
//! Modes: exact, fast, single (f32 weights), estimate (the budget loop's estimator).

use sidm_saliency::*;
use std::collections::HashMap;
use std::sync::{Mutex, OnceLock};

fn main() {
    divan::main();
}

const MESHES: [&str; 4] = ["bunny", "nefertiti", "igea", "dragon"];

/// A shared mesh with its curvature, eps and pair count, loaded once.
#[derive(Clone)]
struct Case {
    mesh: sidm_mesh::Mesh,
    curvature: Vec<f64>,
    eps: f64,
    evaluations: u64,
}

fn case(name: &str) -> Option<Case> {
    static CACHE: OnceLock<Mutex<HashMap<String, Option<Case>>>> = OnceLock::new();
    let cache = CACHE.get_or_init(Default::default);
    let mut cache = cache.lock().unwrap();
    cache
        .entry(name.to_string())
        .or_insert_with(|| {
            let path = format!("{}/../../../shared/meshes/{name}.obj", env!("CARGO_MANIFEST_DIR"));
            let mesh = match sidm_io::load_mesh(std::path::Path::new(&path)) {
                Ok((m, _)) => m,
                Err(e) => {
                    eprintln!("skipping {name}: {e}");
                    return None;
                }
            };
            let curvature = mean_curvature(&mesh.positions, &mesh.faces, CurvatureKind::Taubin);
            let eps = EPS_PER_DIAGONAL * used_diagonal(&mesh.positions, &curvature);
            let evaluations = 8 * exact_pair_count(&mesh.positions, &curvature, eps).unwrap();
            Some(Case { mesh, curvature, eps, evaluations })
        })
        .clone()
}

fn bench_sums(bencher: divan::Bencher, name: &str, mode: SaliencyMode) {
    let Some(c) = case(name) else { return };
    bencher.counter(divan::counter::ItemsCount::new(c.evaluations)).bench(|| {
        GaussianSums::compute_with(divan::black_box(&c.mesh.positions), &c.curvature, c.eps, mode).unwrap()
    });
}

fn bench_saliency(bencher: divan::Bencher, name: &str, mode: SaliencyMode) {
    let Some(c) = case(name) else { return };
    let opts = SaliencyOptions { mode, ..Default::default() };
    bencher.bench(|| saliency(divan::black_box(&c.mesh.positions), &c.mesh.faces, &opts).unwrap());
}

#[divan::bench(args = MESHES, sample_count = 3, sample_size = 1)]
fn sums_exact(bencher: divan::Bencher, name: &str) {
    bench_sums(bencher, name, SaliencyMode::Exact);
}

#[divan::bench(args = MESHES, sample_count = 3, sample_size = 1)]
fn sums_single(bencher: divan::Bencher, name: &str) {
    bench_sums(bencher, name, SaliencyMode::Single);
}

#[divan::bench(args = MESHES, sample_count = 3, sample_size = 1)]
fn sums_fast(bencher: divan::Bencher, name: &str) {
    bench_sums(bencher, name, SaliencyMode::Fast);
}

#[divan::bench(args = MESHES, sample_count = 3, sample_size = 1)]
fn sums_estimate(bencher: divan::Bencher, name: &str) {
    bench_sums(bencher, name, SaliencyMode::Estimate);
}

#[divan::bench(args = MESHES, sample_count = 3, sample_size = 1)]
fn saliency_exact(bencher: divan::Bencher, name: &str) {
    bench_saliency(bencher, name, SaliencyMode::Exact);
}

#[divan::bench(args = MESHES, sample_count = 3, sample_size = 1)]
fn saliency_fast(bencher: divan::Bencher, name: &str) {
    bench_saliency(bencher, name, SaliencyMode::Fast);
}

#[divan::bench(args = MESHES, sample_count = 3, sample_size = 1)]
fn saliency_estimate(bencher: divan::Bencher, name: &str) {
    bench_saliency(bencher, name, SaliencyMode::Estimate);
}

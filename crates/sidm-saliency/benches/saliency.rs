//! Saliency benchmarks on the shared meshes (skipped when absent):
//! `cargo bench -p sidm-saliency` (RAYON_NUM_THREADS=2 for the 2-thread figures).
//! Each measures curvature + Gaussian sums + suppression (`saliency`), exact and fast.

use sidm_saliency::{saliency, SaliencyMode, SaliencyOptions};
use std::collections::HashMap;
use std::sync::{Mutex, OnceLock};

fn main() {
    divan::main();
}

const MESHES: [&str; 4] = ["bunny", "nefertiti", "igea", "dragon"];

fn mesh(name: &str) -> Option<sidm_mesh::Mesh> {
    static CACHE: OnceLock<Mutex<HashMap<String, Option<sidm_mesh::Mesh>>>> = OnceLock::new();
    let cache = CACHE.get_or_init(Default::default);
    let mut cache = cache.lock().unwrap();
    cache
        .entry(name.to_string())
        .or_insert_with(|| {
            let path = format!("{}/../../../shared/meshes/{name}.obj", env!("CARGO_MANIFEST_DIR"));
            match sidm_io::load_mesh(std::path::Path::new(&path)) {
                Ok((m, _)) => Some(m),
                Err(e) => {
                    eprintln!("skipping {name}: {e}");
                    None
                }
            }
        })
        .clone()
}

fn bench_mode(bencher: divan::Bencher, name: &str, mode: SaliencyMode) {
    let Some(m) = mesh(name) else { return };
    let opts = SaliencyOptions { mode, ..Default::default() };
    bencher.bench(|| saliency(divan::black_box(&m.positions), &m.faces, &opts).unwrap());
}

#[divan::bench(args = MESHES, sample_count = 3, sample_size = 1)]
fn exact(bencher: divan::Bencher, name: &str) {
    bench_mode(bencher, name, SaliencyMode::Exact);
}

#[divan::bench(args = MESHES, sample_count = 3, sample_size = 1)]
fn fast(bencher: divan::Bencher, name: &str) {
    bench_mode(bencher, name, SaliencyMode::Fast);
}

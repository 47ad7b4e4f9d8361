//! Decimation throughput on the shared meshes at 10 % (skipped when absent), for 1 and 2
//! rayon threads. Run: `cargo bench -p sidm-qem --bench decimate`; throughput is reported
//! in input triangles per second.

#[path = "../tests/common/mod.rs"]
mod common;

use sidm_qem::{decimate, DecimateOptions};

fn main() {
    divan::main();
}

#[divan::bench(args = ["bunny.obj", "igea.obj", "dragon.obj"], consts = [1, 2], sample_count = 3, sample_size = 1)]
fn ten_percent<const THREADS: usize>(b: divan::Bencher, name: &str) {
    let Some(mesh) = common::shared_mesh(name) else { return };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(THREADS).build().unwrap();
    let opts = DecimateOptions { ratio: 0.1, ..Default::default() };
    b.counter(divan::counter::ItemsCount::new(mesh.faces.len()))
        .bench(|| pool.install(|| decimate(divan::black_box(&mesh), &opts).unwrap()));
}

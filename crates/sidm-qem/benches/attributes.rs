//! The attribute path's speed against the geometry alone (issue 19: a mesh with normals and
//! UVs should decimate in at most 1.3x the time of the same geometry without them): igea and
//! dragon at 10 %, plain and with generated smooth normals and a cube-map UV atlas
//! (`common::with_generated_attributes`), for 1 and 2 rayon threads. Run:
//! `cargo bench -p sidm-qem --bench attributes`; compare the `plain` and `attributes` rows.

#[path = "../tests/common/mod.rs"]
mod common;

use sidm_qem::{decimate, DecimateOptions};

fn main() {
    divan::main();
}

fn run(b: divan::Bencher, name: &str, threads: usize, attributes: bool) {
    let Some(mesh) = common::shared_mesh(name) else { return };
    let mesh = if attributes { common::with_generated_attributes(&mesh) } else { mesh };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let opts = DecimateOptions { ratio: 0.1, ..Default::default() };
    b.counter(divan::counter::ItemsCount::new(mesh.faces.len()))
        .bench(|| pool.install(|| decimate(divan::black_box(&mesh), &opts).unwrap()));
}

#[divan::bench(args = ["igea.obj", "dragon.obj"], consts = [1, 2], sample_count = 3, sample_size = 1)]
fn plain<const THREADS: usize>(b: divan::Bencher, name: &str) {
    run(b, name, THREADS, false);
}

#[divan::bench(args = ["igea.obj", "dragon.obj"], consts = [1, 2], sample_count = 3, sample_size = 1)]
fn attributes<const THREADS: usize>(b: divan::Bencher, name: &str) {
    run(b, name, THREADS, true);
}

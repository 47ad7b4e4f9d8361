//! Closest-point and radius queries on the demo mesh (81,920 faces) and a 1.3M-face
//! icosphere, one thread, query points jittered around the surface by 1 % of the radius.
//! `cargo bench -p sidm-spatial` — divan reports time per query.

use sidm_mesh::shapes::{demo, icosphere};
use sidm_mesh::Mesh;
use sidm_spatial::{sample_surface, SplitMix64, TriangleBvh};

fn main() {
    divan::main();
}

fn queries(mesh: &Mesh, n: usize) -> Vec<[f64; 3]> {
    let mut r = SplitMix64::new(11);
    sample_surface(&mesh.positions, &mesh.faces, n, 3)
        .unwrap()
        .into_iter()
        .map(|p| p.map(|x| x + 0.02 * (r.next_f64() - 0.5)))
        .collect()
}

fn bench_closest(bencher: divan::Bencher, mesh: Mesh) {
    let bvh = TriangleBvh::from_mesh(&mesh).unwrap();
    let pts = queries(&mesh, 4096);
    let mut i = 0;
    bencher.bench_local(|| {
        i = (i + 1) % pts.len();
        bvh.closest_point(divan::black_box(pts[i]))
    });
}

#[divan::bench(sample_count = 20, sample_size = 2000)]
fn closest_demo_82k(bencher: divan::Bencher) {
    bench_closest(bencher, demo());
}

#[divan::bench(sample_count = 20, sample_size = 2000)]
fn closest_icosphere_1m(bencher: divan::Bencher) {
    bench_closest(bencher, icosphere(8, 1.0));
}

#[divan::bench(sample_count = 20, sample_size = 2000)]
fn radius_demo_82k(bencher: divan::Bencher) {
    let mesh = demo();
    let bvh = TriangleBvh::from_mesh(&mesh).unwrap();
    let pts = queries(&mesh, 4096);
    let r = 0.003 * mesh.diagonal();
    let mut i = 0;
    bencher.bench_local(|| {
        i = (i + 1) % pts.len();
        let mut n = 0usize;
        bvh.for_each_within(divan::black_box(pts[i]), r, |_, _| n += 1);
        n
    });
}

#[divan::bench(sample_count = 5)]
fn build_icosphere_1m(bencher: divan::Bencher) {
    let mesh = icosphere(8, 1.0);
    bencher.bench_local(|| TriangleBvh::from_mesh(divan::black_box(&mesh)).unwrap());
}

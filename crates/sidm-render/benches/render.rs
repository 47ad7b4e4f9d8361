//! Issue 8 benchmark: 24 Fibonacci views at 256×256 of dragon.obj (871k triangles),
//! including the BVH build, plus the BVH build alone and the render alone. Target: the
//! whole under 1 s on the project's 2-core machine.
//!
//! `cargo bench -p sidm-render --bench render` (skips with a message without the mesh).
//!
//! Measured 2026-12-13 (before -> after the render2 pass: one cache line per triangle,
//! per-tile chunk culling, parallel split / validation / vertex normals, no global copies),
//! CPU seconds of all threads from `examples/render_timing.rs`, median of 5 runs, the
//! machine loaded by 5 other builds (load average 10-13 on 2 cores):
//!
//! | dragon, interpolated normals | 1 thread       | 2 threads      |
//! |------------------------------|----------------|----------------|
//! | scene (BVH) build            | 0.64 -> 0.61 s | 0.66 -> 0.66 s |
//! | 24 renders                   | 0.71 -> 0.66 s | 0.71 -> 0.65 s |
//! | total                        | 1.37 -> 1.30 s | 1.38 -> 1.34 s |
//!
//! Peak memory of that run (mesh included) 354 -> 242 MB. Images are bit-identical. Of the
//! build, ~0.45 s is obvhs (PLOC, reinsertion, BVH2 -> CWBVH conversion); tracing is bound
//! by memory latency (see `scene.rs`). With both cores free that is ~0.65 s of wall time
//! (CPU / 2; every phase is parallel but Framing::of and the top split level, ~20 ms).
//! The divan medians of this file under the same load are wall times of a third to half
//! a core: `with_bvh` 3.55 / 3.76 s before, 3.28 / 3.43 s after (two alternating runs).
//!
//! On the otherwise idle machine (2026-12-13 15:00, this bench, medians): `with_bvh` 652 ms
//! (fastest 611 ms), `render_only` 321 ms, `scene_build` 322 ms, `checkpoint_compare`
//! 711 ms: the 1 s target is met.

use sidm_mesh::Mesh;
use sidm_render::*;
use std::sync::OnceLock;

fn main() {
    divan::main();
}

const DRAGON: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/meshes/dragon.obj");

fn load(path: &str) -> Option<Mesh> {
    if !std::path::Path::new(path).exists() {
        eprintln!("skipping: {path} not found");
        return None;
    }
    let opts = tobj::LoadOptions { triangulate: true, ..Default::default() };
    let (models, _) = tobj::load_obj(path, &opts).expect("readable OBJ");
    let mut m = Mesh::default();
    for model in models {
        let base = m.positions.len() as u32;
        m.positions.extend(model.mesh.positions.chunks(3).map(|p| [p[0], p[1], p[2]]));
        m.faces.extend(model.mesh.indices.chunks(3).map(|f| [base + f[0], base + f[1], base + f[2]]));
    }
    Some(sidm_mesh::clean(m).expect("valid mesh").0)
}

fn dragon() -> Option<&'static Mesh> {
    static MESH: OnceLock<Option<Mesh>> = OnceLock::new();
    MESH.get_or_init(|| load(DRAGON)).as_ref()
}

fn opts() -> RenderOptions {
    ImageOptions::default().render
}

/// Framing + BVH build + 24 views at 256×256 (depth, normal, shade).
#[divan::bench(sample_count = 5)]
fn dragon_24_views_256_with_bvh(bencher: divan::Bencher) {
    let Some(m) = dragon() else { return };
    let views = fibonacci_views(24);
    bencher.bench(|| {
        let framing = Framing::of(m).unwrap();
        let scene = Scene::new(m, &framing, opts().normals).unwrap();
        render_views(&scene, &views, &opts()).unwrap()
    });
}

/// The BVH build (and normals) alone.
#[divan::bench(sample_count = 5)]
fn dragon_scene_build(bencher: divan::Bencher) {
    let Some(m) = dragon() else { return };
    let framing = Framing::of(m).unwrap();
    bencher.bench(|| Scene::new(m, &framing, opts().normals).unwrap());
}

/// The 24 renders alone.
#[divan::bench(sample_count = 5)]
fn dragon_24_views_256_render_only(bencher: divan::Bencher) {
    let Some(m) = dragon() else { return };
    let framing = Framing::of(m).unwrap();
    let scene = Scene::new(m, &framing, opts().normals).unwrap();
    let views = fibonacci_views(24);
    bencher.bench(|| render_views(&scene, &views, &opts()).unwrap());
}

/// One stop-rule checkpoint: compare the dragon against the prepared dragon (BVH build,
/// 24 renders and 24 SSIMs of the other mesh).
#[divan::bench(sample_count = 3)]
fn dragon_checkpoint_compare(bencher: divan::Bencher) {
    let Some(m) = dragon() else { return };
    let src = PreparedSource::new(m, &ImageOptions::default()).unwrap();
    bencher.bench(|| src.compare(m).unwrap());
}

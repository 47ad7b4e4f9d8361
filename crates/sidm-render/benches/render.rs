//! Renderer benchmarks (issues 8 and 22): the rasteriser (the default) and the ray caster
//! (the reference) on real meshes, each skipped with a message when its file is absent.
//!
//! ```text
//! cargo bench -p sidm-render --bench render                      # everything
//! cargo bench -p sidm-render --bench render -- raster            # one group
//! ```
//!
//! * `raster_*` / `raycast_*`: `one_view` (the first Fibonacci view, scene built outside),
//!   `views_24` (scene build + 24 views at 256 px: what `sidm render` and a source
//!   preparation cost), `error_24` (one stop-rule checkpoint: `PreparedSource::compare` of
//!   the 50 % and 55 % versions in turn against the prepared source: scene, 24 views, 24
//!   SSIMs; the rasteriser reuses what the other one showed), `error_24_cold` (the
//!   rasteriser with nothing to reuse).
//! * `dragon_*`: the issue 8 case, 24 views of dragon.obj (871k faces) with the scene.
//!
//! Meshes: nefertiti.obj (99,938 faces, ../shared/meshes), DamagedHelmet.glb (15,452
//! faces, normals, ../shared/assets), dragon.obj; the probes are `sidm_qem::decimate` to
//! 50 % and 55 % with default options. Results and how they were measured:
//! `benches/RESULTS.md` at the workspace root, section "Image rule".

use sidm_mesh::Mesh;
use sidm_render::*;
use std::path::Path;
use std::sync::OnceLock;

fn main() {
    divan::main();
}

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/");

/// A mesh as the CLI reads it (sidm-io, SPEC §1 cleaning), or `None` with a message.
fn load(rel: &str) -> Option<Mesh> {
    let path = format!("{SHARED}{rel}");
    if !Path::new(&path).exists() {
        eprintln!("skipping: {path} not found");
        return None;
    }
    Some(sidm_io::load_mesh(Path::new(&path)).expect("a readable shared mesh").0)
}

/// The source and its decimations to 50 % and 55 %: two consecutive stop-rule checkpoints.
struct Case {
    source: Mesh,
    probes: [Mesh; 2],
}

fn case(rel: &str) -> Option<Case> {
    let source = load(rel)?;
    let decimate = |ratio| {
        let opts = sidm_qem::DecimateOptions { ratio, ..Default::default() };
        sidm_qem::decimate(&source, &opts).expect("decimates").mesh
    };
    let probes = [decimate(0.5), decimate(0.55)];
    Some(Case { source, probes })
}

fn nefertiti() -> Option<&'static Case> {
    static C: OnceLock<Option<Case>> = OnceLock::new();
    C.get_or_init(|| case("meshes/nefertiti.obj")).as_ref()
}

fn helmet() -> Option<&'static Case> {
    static C: OnceLock<Option<Case>> = OnceLock::new();
    C.get_or_init(|| case("assets/DamagedHelmet.glb")).as_ref()
}

fn dragon() -> Option<&'static Mesh> {
    static M: OnceLock<Option<Mesh>> = OnceLock::new();
    M.get_or_init(|| load("meshes/dragon.obj")).as_ref()
}

const MESHES: [&str; 2] = ["nefertiti", "helmet"];

fn get(name: &str) -> Option<&'static Case> {
    match name {
        "nefertiti" => nefertiti(),
        _ => helmet(),
    }
}

fn opts(renderer: Renderer) -> ImageOptions {
    let d = ImageOptions::default();
    ImageOptions { render: RenderOptions { renderer, ..d.render }, ..d }
}

mod raster {
    use super::*;

    /// One view, the scene built outside.
    #[divan::bench(args = MESHES, sample_count = 20)]
    fn one_view(bencher: divan::Bencher, name: &str) {
        let Some(c) = get(name) else { return };
        let o = opts(Renderer::Raster).render;
        let framing = Framing::of(&c.source).unwrap();
        let scene = RasterScene::new(&c.source, &framing, o.normals).unwrap();
        let views = &fibonacci_views(24)[..1];
        bencher.bench(|| rasterize_views(&scene, views, &o).unwrap());
    }

    /// Scene + 24 views at 256 px.
    #[divan::bench(args = MESHES, sample_count = 10)]
    fn views_24(bencher: divan::Bencher, name: &str) {
        let Some(c) = get(name) else { return };
        let o = opts(Renderer::Raster).render;
        let framing = Framing::of(&c.source).unwrap();
        let views = fibonacci_views(24);
        bencher.bench(|| render_mesh(&c.source, &framing, &views, &o).unwrap());
    }

    /// One checkpoint: the 50 % and 55 % meshes in turn against the prepared source, so
    /// each call follows the other checkpoint (what the reuse across probes sees in a stop
    /// rule).
    #[divan::bench(args = MESHES, sample_count = 10)]
    fn error_24(bencher: divan::Bencher, name: &str) {
        let Some(c) = get(name) else { return };
        let src = PreparedSource::new(&c.source, &opts(Renderer::Raster)).unwrap();
        let turn = std::sync::atomic::AtomicUsize::new(0);
        bencher.bench(|| {
            let k = turn.fetch_xor(1, std::sync::atomic::Ordering::Relaxed);
            src.compare(&c.probes[k]).unwrap()
        });
    }

    /// One checkpoint with nothing to reuse: a new prepared source every call (its
    /// preparation outside the timing).
    #[divan::bench(args = MESHES, sample_count = 10)]
    fn error_24_cold(bencher: divan::Bencher, name: &str) {
        let Some(c) = get(name) else { return };
        bencher
            .with_inputs(|| PreparedSource::new(&c.source, &opts(Renderer::Raster)).unwrap())
            .bench_values(|src| src.compare(&c.probes[0]).unwrap());
    }

    /// The issue 8 case with the rasteriser.
    #[divan::bench(sample_count = 5)]
    fn dragon_views_24(bencher: divan::Bencher) {
        let Some(m) = dragon() else { return };
        let o = opts(Renderer::Raster).render;
        let views = fibonacci_views(24);
        bencher.bench(|| render_mesh(m, &Framing::of(m).unwrap(), &views, &o).unwrap());
    }
}

mod raycast {
    use super::*;

    /// One view, the BVH built outside.
    #[divan::bench(args = MESHES, sample_count = 10)]
    fn one_view(bencher: divan::Bencher, name: &str) {
        let Some(c) = get(name) else { return };
        let o = opts(Renderer::RayCast).render;
        let framing = Framing::of(&c.source).unwrap();
        let scene = Scene::new(&c.source, &framing, o.normals).unwrap();
        let views = &fibonacci_views(24)[..1];
        bencher.bench(|| render_views(&scene, views, &o).unwrap());
    }

    /// BVH build + 24 views at 256 px.
    #[divan::bench(args = MESHES, sample_count = 5)]
    fn views_24(bencher: divan::Bencher, name: &str) {
        let Some(c) = get(name) else { return };
        let o = opts(Renderer::RayCast).render;
        let framing = Framing::of(&c.source).unwrap();
        let views = fibonacci_views(24);
        bencher.bench(|| render_mesh(&c.source, &framing, &views, &o).unwrap());
    }

    /// One checkpoint by ray casting.
    #[divan::bench(args = MESHES, sample_count = 5)]
    fn error_24(bencher: divan::Bencher, name: &str) {
        let Some(c) = get(name) else { return };
        let src = PreparedSource::new(&c.source, &opts(Renderer::RayCast)).unwrap();
        bencher.bench(|| src.compare(&c.probes[0]).unwrap());
    }

    /// The issue 8 case: framing + BVH build + 24 views of dragon.
    #[divan::bench(sample_count = 5)]
    fn dragon_views_24(bencher: divan::Bencher) {
        let Some(m) = dragon() else { return };
        let o = opts(Renderer::RayCast).render;
        let views = fibonacci_views(24);
        bencher.bench(|| render_mesh(m, &Framing::of(m).unwrap(), &views, &o).unwrap());
    }
}

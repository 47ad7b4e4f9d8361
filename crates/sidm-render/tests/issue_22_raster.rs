//! Issue 22: the rasteriser gives the ray caster's images and image error, deterministic
//! for any thread count; on procedural meshes and one shared mesh (fandisk, skipped with a
//! message when ../shared/meshes is absent).

use sidm_mesh::{shapes, Mesh};
use sidm_render::*;

/// Metric options at `size` px with the given renderer.
fn opts(size: u32, renderer: Renderer) -> ImageOptions {
    let d = ImageOptions::default();
    ImageOptions { render: RenderOptions { width: size, height: size, renderer, ..d.render }, ..d }
}

/// The image error of `other` against `source` by both renderers.
fn both(source: &Mesh, other: &Mesh, size: u32) -> (ImageError, ImageError) {
    let e = |r| image_error(source, other, &opts(size, r)).unwrap();
    (e(Renderer::Raster), e(Renderer::RayCast))
}

/// Per pixel of `a` and `b` (same views): the fraction covered by exactly one of them, and
/// the fraction covered by both with a different face.
fn pixel_disagreement(a: &[ViewImages], b: &[ViewImages]) -> (f64, f64) {
    let (mut coverage, mut face, mut n) = (0usize, 0usize, 0usize);
    for (x, y) in a.iter().zip(b) {
        for (p, q) in x.pixels.iter().zip(&y.pixels) {
            n += 1;
            match (p.covered(), q.covered()) {
                (true, true) => face += usize::from(p.face != q.face),
                (false, false) => {}
                _ => coverage += 1,
            }
        }
    }
    (coverage as f64 / n as f64, face as f64 / n as f64)
}

fn render(m: &Mesh, framing: &Framing, renderer: Renderer, normals: NormalMode) -> Vec<ViewImages> {
    let o = RenderOptions { width: 96, height: 96, normals, renderer, ..Default::default() };
    render_mesh(m, framing, &fibonacci_views(12), &o).unwrap()
}

#[test]
fn issue_22_the_metric_and_the_pictures_default_to_the_rasteriser() {
    assert_eq!(ImageOptions::default().render.renderer, Renderer::Raster);
    assert_eq!(RenderOptions::default().renderer, Renderer::Raster);
    assert_eq!(SheetOptions::default().render.renderer, Renderer::Raster);
}

#[test]
fn issue_22_raster_and_ray_cast_images_agree_pixel_for_pixel_up_to_edges() {
    let meshes = [shapes::demo(), shapes::torus(1.0, 0.35, 48, 24), shapes::icosphere(2, 1.0)];
    for (k, m) in meshes.iter().enumerate() {
        let framing = Framing::of(m).unwrap();
        for normals in [NormalMode::Face, NormalMode::Interpolated] {
            let a = render(m, &framing, Renderer::Raster, normals);
            let b = render(m, &framing, Renderer::RayCast, normals);
            let (coverage, face) = pixel_disagreement(&a, &b);
            // Differences only where a centre lies within the 1/256-pixel snapping of an edge.
            assert!(coverage < 2e-3 && face < 5e-3, "mesh {k} {normals:?}: coverage {coverage}, face {face}");
            // Where both show the same face, the shade agrees to a quarter of a gray level and
            // the depth to f32 rounding (the ray caster works in f32).
            let mut worst = 0.0f32;
            for (x, y) in a.iter().zip(&b) {
                for (p, q) in x.pixels.iter().zip(&y.pixels).filter(|(p, q)| p.covered() && p.face == q.face)
                {
                    assert_eq!(p.backfacing, q.backfacing);
                    assert!((p.shade - q.shade).abs() < 1e-3, "mesh {k}: shade {} vs {}", p.shade, q.shade);
                    worst = worst.max((p.depth - q.depth).abs() / framing.radius as f32);
                }
            }
            assert!(worst < 1e-4, "mesh {k} {normals:?}: depth differs by {worst} radii");
        }
    }
}

#[test]
fn issue_22_image_errors_agree_within_0_002_on_procedural_meshes() {
    let fine = shapes::icosphere(4, 1.0);
    let cases = [
        (fine.clone(), shapes::icosphere(3, 1.0)),
        (fine.clone(), shapes::icosphere(2, 1.0)),
        (shapes::demo(), shapes::icosphere(3, 1.0)),
        (shapes::torus(1.0, 0.35, 96, 48), shapes::torus(1.0, 0.35, 24, 12)),
    ];
    for (k, (source, other)) in cases.iter().enumerate() {
        let (raster, raycast) = both(source, other, 128);
        let d = (raster.error() - raycast.error()).abs();
        assert!(d <= 0.002, "case {k}: raster {} ray cast {} (|d| {d})", raster.error(), raycast.error());
        assert!(raster.error() > 0.0, "case {k}: the meshes differ");
        assert!((raster.normal_diff_mean - raycast.normal_diff_mean).abs() < 0.01, "case {k}");
    }
}

#[test]
fn issue_22_a_closed_sphere_shows_no_background_inside_its_silhouette() {
    let sphere = shapes::icosphere(5, 1.0);
    let framing = Framing::new([0.0; 3], 1.0).unwrap();
    let o = RenderOptions { width: 160, height: 160, ..Default::default() };
    let images = render_mesh(&sphere, &framing, &fibonacci_views(8), &o).unwrap();
    let (sx, _) = o.half_extents();
    let px = 2.0 * sx / o.width as f64;
    for img in &images {
        for j in 0..o.height {
            for i in 0..o.width {
                let x = (2.0 * (i as f64 + 0.5) / o.width as f64 - 1.0) * sx;
                let y = (1.0 - 2.0 * (j as f64 + 0.5) / o.height as f64) * sx;
                let r = (x * x + y * y).sqrt();
                let p = &img.pixels[(j * o.width + i) as usize];
                if r < 1.0 - 2.0 * px {
                    assert!(p.covered(), "view {}: hole at ({i}, {j})", img.view.index);
                    assert!(!p.backfacing, "view {}: a back face wins at ({i}, {j})", img.view.index);
                } else if r > 1.0 {
                    assert!(!p.covered(), "view {}: hit outside the sphere at ({i}, {j})", img.view.index);
                }
            }
        }
    }
}

#[test]
fn issue_22_faces_far_off_the_image_render_as_by_ray_casting() {
    // A quad of two triangles whose far corners lie 10^5 framing radii away (outside the
    // rasteriser's guard band), framed on a small sphere in the middle.
    let mut m = shapes::icosphere(2, 0.2);
    let base = m.positions.len() as u32;
    let far = 1e5;
    m.positions.extend([[-far, -far, -0.5], [far, -far, -0.5], [far, far, -0.5], [-far, far, -0.5]]);
    m.faces.extend([[base, base + 1, base + 2], [base, base + 2, base + 3]]);
    let framing = Framing::of(&shapes::icosphere(2, 0.2)).unwrap();
    let views = [view_from_dir(0, [0.1, 0.2, 1.0])];
    let o = |renderer| RenderOptions { width: 64, height: 64, renderer, ..Default::default() };
    let a = render_mesh(&m, &framing, &views, &o(Renderer::Raster)).unwrap();
    let b = render_mesh(&m, &framing, &views, &o(Renderer::RayCast)).unwrap();
    assert!(a[0].pixels.iter().all(Pixel::covered), "the far quad fills the frame");
    let (coverage, face) = pixel_disagreement(&a, &b);
    assert!(coverage == 0.0 && face < 0.01, "coverage {coverage}, face {face}");
}

#[test]
fn issue_22_raster_images_and_errors_are_bit_identical_for_one_and_two_threads() {
    let source = shapes::demo();
    let other = shapes::icosphere(3, 1.0);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let o = opts(112, Renderer::Raster);
            let src = PreparedSource::new(&source, &o).unwrap();
            let framing = Framing::of(&source).unwrap();
            let flat = RenderOptions { normals: NormalMode::Face, ..o.render };
            let pictures = render_mesh(&other, &framing, &fibonacci_views(5), &flat).unwrap();
            (src.images().to_vec(), src.compare(&other).unwrap(), pictures)
        })
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.0, b.0);
    assert_eq!(a.1, b.1);
    assert_eq!(a.2, b.2);
    assert_eq!(a.1.error().to_bits(), b.1.error().to_bits());
}

#[test]
fn issue_22_real_mesh_fandisk_raster_and_ray_cast_errors_agree() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/meshes/fandisk.obj");
    if !std::path::Path::new(path).exists() {
        eprintln!("skipping: {path} not found");
        return;
    }
    let (source, _) = sidm_io::load_mesh(std::path::Path::new(path)).unwrap();
    for ratio in [0.5, 0.1] {
        let opts = sidm_qem::DecimateOptions { ratio, ..Default::default() };
        let other = sidm_qem::decimate(&source, &opts).unwrap().mesh;
        let (raster, raycast) = both(&source, &other, 256);
        let d = (raster.error() - raycast.error()).abs();
        assert!(d <= 0.002, "fandisk at {ratio}: raster {} ray cast {}", raster.error(), raycast.error());
        assert!(raster.error() > 1e-4, "a visible reduction");
        for (p, q) in raster.per_view.iter().zip(&raycast.per_view) {
            assert!((p.ssim - q.ssim).abs() < 0.005, "view {}: {} vs {}", p.view, p.ssim, q.ssim);
        }
    }
}

#[test]
fn issue_22_comparisons_reusing_the_last_probe_give_the_bits_of_fresh_ones() {
    // A sequence of probes like a stop rule's (coarser, finer, the same, the source, a
    // flipped copy, back again) against one prepared source, each checked against a
    // comparison by a new PreparedSource (nothing to reuse).
    let source = shapes::torus(1.0, 0.35, 64, 32);
    let decimated = |ratio| {
        let opts = sidm_qem::DecimateOptions { ratio, ..Default::default() };
        sidm_qem::decimate(&source, &opts).unwrap().mesh
    };
    let mut flipped = decimated(0.7);
    for f in flipped.faces.iter_mut().step_by(5) {
        f.swap(1, 2);
    }
    let probes = [
        decimated(0.9),
        decimated(0.7),
        decimated(0.8),
        decimated(0.8),
        source.clone(),
        flipped,
        decimated(0.7),
    ];
    for normals in [NormalMode::Interpolated, NormalMode::Face] {
        let mut o = opts(96, Renderer::Raster);
        o.render.normals = normals;
        let prepared = PreparedSource::new(&source, &o).unwrap();
        for (k, p) in probes.iter().enumerate() {
            let reused = prepared.compare(p).unwrap();
            let fresh = PreparedSource::new(&source, &o).unwrap().compare(p).unwrap();
            assert_eq!(reused, fresh, "probe {k} {normals:?}");
            assert_eq!(reused.error().to_bits(), fresh.error().to_bits());
        }
    }
}

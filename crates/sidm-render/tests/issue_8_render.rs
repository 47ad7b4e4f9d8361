//! Issue 8 acceptance tests of the renderer and the image metric, on procedural shapes
//! (and one small real mesh when ../shared/meshes is present).

use sidm_mesh::{shapes, Mesh};
use sidm_render::*;

/// Small images keep the suite fast; 128 px is enough to resolve the shapes used here.
fn opts(size: u32) -> ImageOptions {
    let d = ImageOptions::default();
    ImageOptions { render: RenderOptions { width: size, height: size, ..d.render }, ..d }
}

fn translated(m: &Mesh, t: [f64; 3]) -> Mesh {
    let mut m = m.clone();
    for p in m.positions.iter_mut() {
        *p = [p[0] + t[0], p[1] + t[1], p[2] + t[2]];
    }
    m
}

fn render_self(m: &Mesh, o: &RenderOptions, views: &[View]) -> Vec<ViewImages> {
    let framing = Framing::of(m).unwrap();
    render_views(&Scene::new(m, &framing, o.normals).unwrap(), views, o).unwrap()
}

#[test]
fn issue_8_mesh_against_itself_has_ssim_one_on_every_view() {
    let m = shapes::demo();
    let e = image_error(&m, &m, &opts(128)).unwrap();
    assert_eq!(e.per_view.len(), 24);
    for v in &e.per_view {
        assert_eq!(v.ssim, 1.0, "view {}", v.view);
        assert_eq!(v.ssim_object, 1.0, "view {}", v.view);
        assert_eq!(v.normal_diff_mean, 0.0);
        assert_eq!(v.coverage_mismatch, 0);
        assert!(v.covered_either > 128 * 128 / 2, "the demo fills most of the frame");
    }
    assert_eq!((e.ssim_mean, e.ssim_min, e.normal_diff_mean), (1.0, 1.0, 0.0));
}

#[test]
fn issue_8_translating_by_a_tenth_of_the_diagonal_before_framing_gives_the_same_images() {
    let fine = shapes::demo();
    let coarse = shapes::icosphere(3, 1.0);
    let diag = fine.diagonal();
    let t = [0.1 * diag * 0.6, 0.1 * diag * 0.8, 0.0];
    let (fine_t, coarse_t) = (translated(&fine, t), translated(&coarse, t));
    let o = opts(128);
    let views = fibonacci_views(24);

    // Framed on itself, the translated mesh gives the same images, pixel for pixel.
    let a = render_self(&fine, &o.render, &views);
    let b = render_self(&fine_t, &o.render, &views);
    for (x, y) in a.iter().zip(&b) {
        for (p, q) in x.pixels.iter().zip(&y.pixels) {
            assert_eq!((p.face, p.shade, p.normal), (q.face, q.shade, q.normal));
            assert!(p.depth == q.depth || (p.depth - q.depth).abs() <= 1e-5 * diag as f32);
        }
    }
    // Translating source and other together changes no error: the framing follows the source.
    let e = image_error(&fine, &coarse, &o).unwrap();
    let e_t = image_error(&fine_t, &coarse_t, &o).unwrap();
    assert_eq!(
        e.per_view.iter().map(|v| v.ssim).collect::<Vec<_>>(),
        e_t.per_view.iter().map(|v| v.ssim).collect::<Vec<_>>()
    );
    assert!((e.normal_diff_mean - e_t.normal_diff_mean).abs() < 1e-9);
    // ... while translating only the other mesh is seen as a displacement: the other is
    // rendered with the source's framing, not re-centred on its own.
    let moved = image_error(&fine, &fine_t, &o).unwrap();
    assert!(
        moved.ssim_mean < 0.9,
        "a mesh moved by 10 % of the diagonal must not look the same: {}",
        moved.ssim_mean
    );
    assert!(moved.per_view.iter().all(|v| v.coverage_mismatch > 0));
}

#[test]
fn issue_8_unit_sphere_depth_matches_analytic_depth() {
    let sphere = shapes::icosphere(6, 1.0);
    let f = Framing::of(&sphere).unwrap();
    assert!(f.center.iter().all(|c| c.abs() < 1e-12) && (f.radius - 1.0).abs() < 1e-12, "{f:?}");
    // The mesh lies between radius 1 - delta and 1 (vertices on the sphere, flat faces).
    let delta = sphere
        .faces
        .iter()
        .map(|&[a, b, c]| {
            let [a, b, c] = [a, b, c].map(|v| sphere.positions[v as usize]);
            let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let w = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
            let n = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]];
            let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            1.0 - (n[0] * a[0] + n[1] * a[1] + n[2] * a[2]).abs() / l
        })
        .fold(0.0f64, f64::max);
    assert!(delta < 1e-4, "sagitta {delta}");

    let o = RenderOptions { width: 200, height: 200, ..Default::default() };
    let exact = Framing::new([0.0; 3], 1.0).unwrap();
    let scene = Scene::new(&sphere, &exact, NormalMode::Face).unwrap();
    let views = fibonacci_views(6);
    let images = render_views(&scene, &views, &o).unwrap();
    let (sx, _) = o.half_extents();
    let px = 2.0 * sx / o.width as f64; // one pixel in framing units
    let analytic = |r: f64| 1.0 - (1.0 - r.min(1.0).powi(2)).sqrt();
    let mut interior_max = 0.0f64;
    for img in &images {
        for j in 0..o.height {
            for i in 0..o.width {
                let p = &img.pixels[(j * o.width + i) as usize];
                let x = (2.0 * (i as f64 + 0.5) / o.width as f64 - 1.0) * sx;
                let y = (1.0 - 2.0 * (j as f64 + 0.5) / o.height as f64) * sx;
                let r = (x * x + y * y).sqrt();
                if r < 1.0 - 2.0 * px {
                    assert!(p.covered(), "hole inside the disc at ({i}, {j})");
                } else if r > 1.0 {
                    assert!(!p.covered(), "hit outside the sphere at ({i}, {j})");
                }
                if !p.covered() {
                    continue;
                }
                let d = p.depth as f64;
                // Everywhere: the depth of a point at most one pixel away (monotone in r).
                let (lo, hi) = (analytic((r - px).max(0.0)), analytic(r + px));
                assert!(
                    d >= lo - 1e-5 && d <= hi + delta + 1e-5,
                    "pixel ({i}, {j}) r {r}: {d} not in [{lo}, {hi}]"
                );
                // Away from the silhouette: the analytic depth, up to the facets' sagitta.
                if r <= 0.9 {
                    let err = (d - analytic(r)).abs();
                    let tol = delta / ((1.0 - delta).powi(2) - r * r).sqrt() + 1e-5;
                    assert!(err <= tol, "pixel ({i}, {j}) r {r}: error {err} > {tol}");
                    interior_max = interior_max.max(err);
                }
            }
        }
    }
    assert!(interior_max < 2e-4, "interior depth error {interior_max}");
}

#[test]
fn issue_8_coarser_icosphere_scores_below_one_and_above_one_half() {
    let fine = shapes::icosphere(4, 1.0);
    let coarse = shapes::icosphere(2, 1.0);
    let e = image_error(&fine, &coarse, &opts(128)).unwrap();
    assert!(e.ssim_mean < 1.0 && e.ssim_mean > 0.5, "ssim mean {}", e.ssim_mean);
    assert!(e.ssim_min > 0.5 && e.ssim_min <= e.ssim_mean, "ssim min {}", e.ssim_min);
    // The sphere's disc touches all four sides: the object crop is the whole frame.
    assert_eq!(e.ssim_object_mean, e.ssim_mean);
    assert!(e.normal_diff_mean > 0.01, "facets of the coarse sphere tilt the normals");
    assert_eq!(e.per_view[e.worst_view].ssim, e.ssim_min);
    // Finer is closer: subdivision 3 beats subdivision 2.
    let closer = image_error(&fine, &shapes::icosphere(3, 1.0), &opts(128)).unwrap();
    assert!(closer.ssim_mean > e.ssim_mean && closer.normal_diff_mean < e.normal_diff_mean);
    // Flat shading shows the facets, so it scores the same pair lower (see ImageOptions).
    let mut flat = opts(128);
    flat.render.normals = NormalMode::Face;
    let f = image_error(&fine, &coarse, &flat).unwrap();
    assert!(f.ssim_mean < e.ssim_mean, "flat {} vs smooth {}", f.ssim_mean, e.ssim_mean);
}

#[test]
fn issue_8_images_are_bit_identical_for_one_and_two_threads() {
    let m = shapes::demo();
    let other = shapes::icosphere(3, 1.0);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let o = ImageOptions {
                render: RenderOptions {
                    width: 96,
                    height: 80,
                    normals: NormalMode::Interpolated,
                    ..Default::default()
                },
                views: 8,
            };
            let src = PreparedSource::new(&m, &o).unwrap();
            (src.images().to_vec(), src.compare(&other).unwrap())
        })
    };
    let (img1, err1) = run(1);
    let (img2, err2) = run(2);
    assert_eq!(img1, img2);
    assert_eq!(err1, err2);
}

#[test]
fn back_faces_are_shaded_two_sided_but_show_in_the_normals() {
    let m = shapes::icosphere(3, 1.0);
    let mut flipped = m.clone();
    for f in flipped.faces.iter_mut().step_by(7) {
        f.swap(1, 2);
    }
    // Face normals: with interpolated ones the flip would also bend the vertex normals.
    let mut o = opts(96);
    o.render.normals = NormalMode::Face;
    let e = image_error(&m, &flipped, &o).unwrap();
    assert!(e.per_view.iter().all(|v| v.ssim == 1.0), "two-sided shading hides the flip in the shade");
    assert!(e.per_view.iter().all(|v| v.backfacing_other > 0 && v.backfacing_source == 0));
    // About 1/7 of the pixels see a normal turned by pi.
    let expected = std::f64::consts::PI / 7.0;
    assert!((e.normal_diff_mean - expected).abs() < 0.25 * expected, "{} vs {expected}", e.normal_diff_mean);
}

#[test]
fn interpolated_normals_follow_the_sphere() {
    let sphere = shapes::icosphere(3, 1.0);
    let exact = Framing::new([0.0; 3], 1.0).unwrap();
    let views = fibonacci_views(3);
    // Mean angle between the rendered normal and the true sphere normal at the hit point.
    let mean_error = |mode| {
        let o = RenderOptions { width: 64, height: 64, normals: mode, ..Default::default() };
        let images = render_views(&Scene::new(&sphere, &exact, mode).unwrap(), &views, &o).unwrap();
        let (sx, _) = o.half_extents();
        let (mut sum, mut n) = (0.0f64, 0usize);
        for img in &images {
            for (k, p) in img.pixels.iter().enumerate().filter(|(_, p)| p.covered()) {
                let (i, j) = ((k % 64) as f64, (k / 64) as f64);
                let (x, y) = ((2.0 * (i + 0.5) / 64.0 - 1.0) * sx, (1.0 - 2.0 * (j + 0.5) / 64.0) * sx);
                let z = 1.0 - p.depth as f64; // the hit point's coordinate along dir
                let v = img.view;
                let h: Vec<f64> = (0..3).map(|c| x * v.right[c] + y * v.up[c] + z * v.dir[c]).collect();
                let hl = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
                let nrm = p.normal.map(f64::from);
                let len = (nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]).sqrt();
                assert!((len - 1.0).abs() < 1e-5, "normals are unit");
                let cos = (nrm[0] * h[0] + nrm[1] * h[1] + nrm[2] * h[2]) / hl;
                sum += cos.clamp(-1.0, 1.0).acos();
                n += 1;
            }
        }
        sum / n as f64
    };
    let (flat, smooth) = (mean_error(NormalMode::Face), mean_error(NormalMode::Interpolated));
    assert!(smooth < 0.5 * flat, "interpolated {smooth} vs face {flat}");
}

#[test]
fn bad_input_is_an_error() {
    let empty = Mesh::new(vec![[0.0; 3]; 3], vec![]);
    assert!(matches!(Framing::of(&empty), Err(RenderError::EmptyMesh)));
    let mut nan = shapes::icosphere(1, 1.0);
    nan.positions[3][1] = f64::NAN;
    assert!(matches!(Framing::of(&nan), Err(RenderError::NonFinite { vertex: 3 })));
    let point = Mesh::new(vec![[1.0; 3]; 3], vec![[0, 1, 2]]);
    assert!(matches!(Framing::of(&point), Err(RenderError::DegenerateFraming { .. })));
    let bad_index = Mesh::new(vec![[0.0; 3]; 3], vec![[0, 1, 7]]);
    assert!(matches!(Framing::of(&bad_index), Err(RenderError::IndexOutOfRange { face: 0, index: 7, .. })));
    let m = shapes::icosphere(1, 1.0);
    let zero_views = ImageOptions { views: 0, ..Default::default() };
    assert!(matches!(PreparedSource::new(&m, &zero_views), Err(RenderError::InvalidOption(_))));
    let zero_size = ImageOptions { render: RenderOptions { width: 0, ..Default::default() }, views: 4 };
    assert!(matches!(image_error(&m, &m, &zero_size), Err(RenderError::InvalidOption(_))));
    let src = PreparedSource::new(&m, &opts(32)).unwrap();
    assert!(matches!(src.compare(&empty), Err(RenderError::EmptyMesh)));
    assert!(matches!(compare_images(src.images(), &src.images()[1..]), Err(RenderError::InvalidOption(_))));
    let same = compare_images(src.images(), src.images()).unwrap();
    assert_eq!((same.ssim_mean, same.normal_diff_mean), (1.0, 0.0));
}

#[test]
fn contact_sheet_has_one_labelled_row_per_mesh_and_round_trips_through_png() {
    let src = shapes::demo();
    let lods = [shapes::icosphere(3, 1.0), shapes::icosphere(1, 1.0)];
    let framing = Framing::of(&src).unwrap();
    let views = orbit_views(3);
    let o = SheetOptions {
        render: RenderOptions { width: 64, height: 48, ..Default::default() },
        ..Default::default()
    };
    let rows: Vec<(&Mesh, String)> = vec![
        (&src, "SOURCE 81920 FACES".to_string()),
        (&lods[0], "1280 FACES SIDM=0.012".to_string()),
        (&lods[1], "80 faces 0.1%".to_string()),
    ];
    let sheet = contact_sheet(&rows, &framing, &views, &o).unwrap();
    let band = 7 * o.label_scale + 2 * PAD;
    assert_eq!(sheet.dimensions(), (PAD + 3 * (64 + PAD), PAD + 3 * (band + 48 + PAD)));
    for row in 0..3u32 {
        let top = PAD + row * (band + 48 + PAD);
        let text = (top..top + band).flat_map(|y| (0..sheet.width()).map(move |x| (x, y)));
        assert!(text.filter(|&(x, y)| sheet.get_pixel(x, y).0 == o.text).count() > 50, "row {row} label");
        // The middle of every tile shows the surface (not background).
        for col in 0..3u32 {
            let c = sheet.get_pixel(PAD + col * (64 + PAD) + 32, top + band + 24).0;
            assert_ne!(c, o.background, "tile ({row}, {col})");
        }
    }
    let path = std::env::temp_dir().join(format!("sidm-render-sheet-{}.png", std::process::id()));
    save_png(&sheet, &path).unwrap();
    let back = image::open(&path).unwrap().to_rgb8();
    std::fs::remove_file(&path).unwrap();
    assert_eq!(back, sheet);
    assert!(matches!(
        save_png(&sheet, std::path::Path::new("/nonexistent-dir/x.png")),
        Err(RenderError::Write { .. })
    ));
}

#[test]
fn real_mesh_fandisk_against_itself_and_a_coarse_stand_in() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/meshes/fandisk.obj");
    if !std::path::Path::new(path).exists() {
        eprintln!("skipping: {path} not found");
        return;
    }
    let (models, _) =
        tobj::load_obj(path, &tobj::LoadOptions { triangulate: true, ..Default::default() }).unwrap();
    let mut m = Mesh::default();
    for model in models {
        let base = m.positions.len() as u32;
        m.positions.extend(model.mesh.positions.chunks(3).map(|p| [p[0], p[1], p[2]]));
        m.faces.extend(model.mesh.indices.chunks(3).map(|f| [base + f[0], base + f[1], base + f[2]]));
    }
    let (m, _) = sidm_mesh::clean(m).unwrap();
    let o = opts(96);
    let e = image_error(&m, &m, &o).unwrap();
    assert_eq!((e.ssim_mean, e.ssim_min), (1.0, 1.0));
    // Every other face removed: holes everywhere, clearly visible.
    let holes = Mesh::new(m.positions.clone(), m.faces.iter().step_by(2).copied().collect());
    let h = image_error(&m, &holes, &o).unwrap();
    assert!(h.ssim_mean < 0.95 && h.per_view.iter().all(|v| v.coverage_mismatch > 0), "{}", h.ssim_mean);
}

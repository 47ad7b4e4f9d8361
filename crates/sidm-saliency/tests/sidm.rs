//! SPEC §3–§4: saliency on analytic shapes, entropy, SIDM and its invariances,
//! degenerate inputs, unreferenced vertices.

mod common;
use common::*;
use sidm_saliency::*;

fn compare_meshes(a: &TestMesh, b: &TestMesh, kind: CurvatureKind) -> Result<Comparison, SaliencyError> {
    let opts = CompareOptions { curvature: kind, ..Default::default() };
    compare((&a.positions, &a.faces), (&b.positions, &b.faces), &opts)
}

#[test]
fn gaussian_bump_on_a_plane_is_the_saliency_maximum() {
    // The bump is cut to exactly 0 far out, so the border is exactly flat (cotan's border
    // stencil is not a curvature estimate; on a flat border K.n = 0 gives H = 0).
    let bump = |x: f64, y: f64| {
        let z = 0.15 * (-((x - 0.2) * (x - 0.2) + (y + 0.1) * (y + 0.1)) / 0.02).exp();
        if z < 1e-9 {
            0.0
        } else {
            z
        }
    };
    let m = height_field(80, 2.0, bump);
    for kind in [CurvatureKind::Taubin, CurvatureKind::Cotan] {
        let s = saliency(&m.positions, &m.faces, &SaliencyOptions { curvature: kind, ..Default::default() })
            .unwrap();
        let (arg, _) =
            s.values
                .iter()
                .enumerate()
                .fold((0, f64::NEG_INFINITY), |best, (i, &v)| if v > best.1 { (i, v) } else { best });
        let p = m.positions[arg];
        let r = ((p[0] - 0.2).powi(2) + (p[1] + 0.1).powi(2)).sqrt();
        eprintln!("{}: max saliency at {p:?}, {r} from the bump centre", kind.name());
        assert!(r < 0.3, "{}: maximum at {p:?} is off the bump", kind.name());
    }
}

#[test]
fn sidm_of_a_mesh_with_itself_is_exactly_zero() {
    let Some(m) = load_obj(&shared_mesh("spot.obj")) else { return };
    for kind in [CurvatureKind::Taubin, CurvatureKind::Cotan] {
        let c = compare_meshes(&m, &m, kind).unwrap();
        assert_eq!(c.sidm, 0.0);
        assert_eq!(c.h_source, c.h_other);
        assert_eq!(c.bins, bin_count(m.positions.len()));
    }
}

#[test]
fn sidm_is_invariant_to_uniform_scaling_and_vertex_renumbering() {
    let Some(src) = load_obj(&shared_mesh("spot.obj")) else { return };
    let Some(half) = load_obj(&golden("spot-half.obj")) else { return };
    let base = compare_meshes(&src, &half, CurvatureKind::Taubin).unwrap();
    let scale = |m: &TestMesh, k: f64| TestMesh {
        positions: m.positions.iter().map(|p| p.map(|x| x * k)).collect(),
        faces: m.faces.clone(),
    };
    let scaled = compare_meshes(&scale(&src, 3.7), &scale(&half, 3.7), CurvatureKind::Taubin).unwrap();
    eprintln!("base {base:?}\nscaled {scaled:?}");
    assert!((scaled.sidm - base.sidm).abs() < 1e-9 * base.sidm.max(1e-3));
    assert!((scaled.h_source - base.h_source).abs() < 1e-9);
    // Renumber both meshes' vertices (reverse order) and rotate the faces' corners.
    let renumber = |m: &TestMesh| {
        let n = m.positions.len() as u32;
        TestMesh {
            positions: m.positions.iter().rev().copied().collect(),
            faces: m.faces.iter().rev().map(|f| [n - 1 - f[1], n - 1 - f[2], n - 1 - f[0]]).collect(),
        }
    };
    let renum = compare_meshes(&renumber(&src), &renumber(&half), CurvatureKind::Taubin).unwrap();
    assert!((renum.sidm - base.sidm).abs() < 1e-9 * base.sidm.max(1e-3), "{renum:?}");
    assert!((renum.h_other - base.h_other).abs() < 1e-9);
}

#[test]
fn uniform_distribution_has_entropy_ln_n() {
    for n in [1usize, 2, 7, 59, 1000] {
        let p = vec![1.0 / n as f64; n];
        assert!((entropy_of(&p) - (n as f64).ln()).abs() < 1e-12);
    }
    // 0 ln 0 = 0.
    assert_eq!(entropy_of(&[0.0, 1.0, 0.0]), 0.0);
}

#[test]
fn eq5_maps_min_to_zero_and_max_to_one() {
    let s = [0.3, 1.2, 0.7, 2.5, f64::NAN, 0.9];
    let st = SaliencyStats::new(&s).unwrap();
    assert_eq!(st.count, 5);
    assert_eq!((st.min, st.max), (0.3, 2.5));
    assert_eq!(st.normalise(st.min), 0.0);
    assert!((st.normalise(st.max) - 1.0).abs() < 1e-15);
    // Monotone, and the JND threshold is the image of 0.1 b (here below a: negative).
    assert!(st.normalise(0.7) < st.normalise(0.9));
    assert!(st.jnd() < 0.0);
}

#[test]
fn bin_count_rounds_two_percent() {
    assert_eq!(bin_count(0), 1);
    assert_eq!(bin_count(10), 1);
    assert_eq!(bin_count(2930), 59);
    assert_eq!(bin_count(34834), 697);
    assert_eq!(bin_count(75), 2); // 1.5 + 0.5 -> 2
}

#[test]
fn entropy_counts_mass_per_bin() {
    // Two values at the extremes: s' = 0 (below JND) and 1: all mass in the top bin.
    let p = salient_distribution(&[0.0, 1.0], 4).unwrap();
    assert_eq!(p, vec![0.0, 0.0, 0.0, 1.0]);
    assert_eq!(salient_entropy(&[0.0, 1.0], 4).unwrap(), 0.0);
    assert_eq!(salient_entropy(&[0.0, 1.0], 0), Err(SaliencyError::ZeroBins));
    assert_eq!(sidm(0.0, 1.0), Err(SaliencyError::ZeroSourceEntropy));
    assert_eq!(sidm(2.0, 5.0).unwrap(), 1.5); // raw value, may exceed 1
}

#[test]
fn perfect_sphere_is_degenerate_saliency() {
    // A coarse icosphere: every vertex is alone within 24 eps, so every G(v, sigma) = C(v)
    // and every centre-surround map is exactly 0.
    let m = icosphere(1, 1.0);
    let s = saliency(&m.positions, &m.faces, &SaliencyOptions::default()).unwrap();
    assert!(s.values.iter().all(|&v| v == 0.0));
    let err = salient_entropy(&s.values, 10).unwrap_err();
    assert!(matches!(err, SaliencyError::DegenerateSaliency { .. }));
    assert!(err.to_string().contains("degenerate saliency"), "{err}");
    let cmp = compare_meshes(&m, &m, CurvatureKind::Taubin).unwrap_err();
    assert!(cmp.to_string().contains("degenerate saliency"), "{cmp}");
}

#[test]
fn bad_input_is_an_error() {
    let m = icosphere(1, 1.0);
    let bad_face = vec![[0u32, 1, 999]];
    assert!(matches!(
        saliency(&m.positions, &bad_face, &SaliencyOptions::default()),
        Err(SaliencyError::IndexOutOfRange { .. })
    ));
    let flat = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
    assert_eq!(
        saliency(&flat, &[[0, 1, 2]], &SaliencyOptions::default()),
        Err(SaliencyError::NoUsedVertices)
    );
    // A tiny diagonal: every vertex is alone, every map 0; the grids stay small.
    for mode in [SaliencyMode::Exact, SaliencyMode::Fast] {
        let opts = SaliencyOptions { diagonal: Some(1e-12), mode, ..Default::default() };
        let s = saliency(&m.positions, &m.faces, &opts).unwrap();
        assert!(s.values.iter().all(|&v| v == 0.0), "{mode:?}");
    }
    let opts = SaliencyOptions { diagonal: Some(-1.0), ..Default::default() };
    assert!(matches!(saliency(&m.positions, &m.faces, &opts), Err(SaliencyError::InvalidDiagonal { .. })));
}

#[test]
fn bunny_unreferenced_vertices_are_skipped() {
    let Some(m) = load_obj(&shared_mesh("bunny.obj")) else { return };
    let s = saliency(&m.positions, &m.faces, &SaliencyOptions::default()).unwrap();
    let nan = s.values.iter().filter(|v| v.is_nan()).count();
    assert_eq!(nan, 1113);
    assert_eq!(s.used, m.positions.len() - 1113);
    assert!(s.values.iter().filter(|v| v.is_finite()).all(|&v| v >= 0.0));
    let h = salient_entropy(&s.values, bin_count(s.used)).unwrap();
    assert!(h.is_finite() && h > 0.0);
}

#[test]
fn fast_mode_is_close_to_exact_mode() {
    let Some(m) = load_obj(&shared_mesh("spot.obj")) else { return };
    let exact = saliency(&m.positions, &m.faces, &SaliencyOptions::default()).unwrap();
    let fast =
        saliency(&m.positions, &m.faces, &SaliencyOptions { mode: SaliencyMode::Fast, ..Default::default() })
            .unwrap();
    let (rel, dh) = fast_vs_exact(&fast, &exact);
    eprintln!("spot fast vs exact: saliency relative L2 {rel:e}, |dH| {dh:e}");
    assert!(rel < 0.1, "{rel}");
    assert!(dh < 0.02, "{dh}");
    // spot is coarse against eps (its cells of 4 eps, the 12 eps scale's, hold fewer than
    // FAST_MIN_OCCUPANCY vertices): fast mode computes it exactly, to the bit.
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&fast.values), bits(&exact.values));
}

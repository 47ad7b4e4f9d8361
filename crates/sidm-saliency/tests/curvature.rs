//! SPEC §2: analytic answers for both estimators.

mod common;
use common::*;
use sidm_saliency::*;

const KINDS: [CurvatureKind; 2] = [CurvatureKind::Taubin, CurvatureKind::Cotan];

#[test]
fn fine_sphere_has_mean_curvature_one_over_r() {
    let r = 2.5;
    let m = icosphere(5, r);
    for kind in KINDS {
        let h = mean_curvature(&m.positions, &m.faces, kind);
        let worst = h.iter().map(|&h| (h * r - 1.0).abs()).fold(0.0f64, f64::max);
        eprintln!("{}: max |H r - 1| = {worst:e}", kind.name());
        assert!(worst < 1e-2, "{}: max |H r - 1| = {worst:e}", kind.name());
    }
}

#[test]
fn inverted_sphere_is_negative() {
    let mut m = icosphere(3, 1.0);
    for f in &mut m.faces {
        f.swap(1, 2);
    }
    for kind in KINDS {
        let h = mean_curvature(&m.positions, &m.faces, kind);
        assert!(h.iter().all(|&h| h < -0.9), "{}: concave must be negative", kind.name());
    }
}

#[test]
fn plane_has_zero_mean_curvature_everywhere() {
    let m = height_field(12, 3.0, |_, _| 0.0);
    for kind in KINDS {
        let h = mean_curvature(&m.positions, &m.faces, kind);
        assert_eq!(h.len(), m.positions.len());
        assert!(h.iter().all(|&h| h == 0.0), "{}: {h:?}", kind.name());
    }
}

#[test]
fn unreferenced_and_zero_area_only_vertices_are_nan() {
    // Two triangles; vertex 4 is unreferenced, vertex 5 only in a zero-area face.
    let positions = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.2],
        [5.0, 5.0, 5.0],
        [2.0, 0.0, 0.0],
    ];
    let faces = vec![[0, 1, 2], [1, 3, 2], [0, 1, 5]];
    for kind in KINDS {
        let h = mean_curvature(&positions, &faces, kind);
        assert!(h[4].is_nan() && h[5].is_nan(), "{}: {h:?}", kind.name());
        assert!(h[..4].iter().all(|h| h.is_finite()));
    }
}

#[test]
fn estimator_names_round_trip() {
    for kind in KINDS {
        assert_eq!(kind.name().parse::<CurvatureKind>().unwrap(), kind);
    }
    assert!("mean".parse::<CurvatureKind>().is_err());
    assert_eq!(CurvatureKind::default(), CurvatureKind::Taubin);
}

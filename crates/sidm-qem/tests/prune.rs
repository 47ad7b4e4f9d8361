//! Issue 19: `DecimateOptions::prune_error` lets small parts go whole (meshoptimizer's
//! Prune): parts close to the rest of the surface go once the collapses cost as much, a
//! part far from everything never does, and nothing is pruned by default.

use sidm_mesh::{shapes, Mesh};
use sidm_qem::{decimate, DecimateOptions, Decimator, TargetOnly};

/// A 40 × 40 height field of side 1 with `n` small closed boxes (side 0.01) resting 0.002
/// above it, and one box 0.5 above it (far from everything).
fn panel_with_buttons(n: usize) -> Mesh {
    let mut m = shapes::height_field(40, 40, 1.0, |x, y| 0.02 * (4.0 * x).sin() * (3.0 * y).cos());
    let add_box = |m: &mut Mesh, c: [f64; 3], s: f64| {
        let cube = shapes::uv_cube();
        let base = m.positions.len() as u32;
        m.positions
            .extend(cube.positions.iter().map(|p| [c[0] + s * p[0], c[1] + s * p[1], c[2] + s * p[2]]));
        m.faces.extend(cube.faces.iter().map(|t| t.map(|v| v + base)));
    };
    let h = |x: f64, y: f64| 0.02 * (4.0 * x).sin() * (3.0 * y).cos();
    for i in 0..n {
        let (x, y) = (0.1 + 0.8 * (i % 4) as f64 / 3.0, 0.1 + 0.8 * (i / 4) as f64 / 3.0);
        add_box(&mut m, [x, y, h(x, y) + 0.007], 0.01);
    }
    add_box(&mut m, [0.5, 0.5, 0.5], 0.01);
    m
}

#[test]
fn issue_19_prune_removes_the_buttons_but_not_the_far_box() {
    let m = panel_with_buttons(8);
    let far_faces = m.faces.len() - 12..m.faces.len();
    // A target the panel and the far box cannot reach: every button goes, whole.
    let opts = DecimateOptions { ratio: 0.001, prune_error: Some(0.01), ..Default::default() };
    let out = decimate(&m, &opts).unwrap();
    assert_eq!(out.stats.pruned_parts, 8, "{:?}", out.stats);
    assert_eq!(out.stats.pruned_faces, 8 * 12);
    // The far box cannot be pruned: it is decimated like the panel, never removed.
    let far = out.face_birth.iter().filter(|&&f| far_faces.contains(&(f as usize))).count();
    assert!(far >= 4, "{far} faces of the far box left");
    // At a reachable target only as many go as needed, and the others keep their 12 faces.
    let some = decimate(&m, &DecimateOptions { ratio: 0.02, ..opts.clone() }).unwrap();
    let pruned = some.stats.pruned_parts;
    assert!((1..8).contains(&pruned), "{:?}", some.stats);
    assert!(some.stats.rejections.small_part > 0);
    let buttons = 40 * 40 * 2..m.faces.len() - 12;
    let button_faces = some.face_birth.iter().filter(|&&f| buttons.contains(&(f as usize))).count();
    assert_eq!(button_faces, (8 - pruned) * 12);
    // Without pruning nothing is removed, and the boxes are decimated like the rest.
    let kept = decimate(&m, &DecimateOptions { prune_error: None, ..opts.clone() }).unwrap();
    assert_eq!((kept.stats.pruned_parts, kept.stats.rejections.small_part), (0, 0));
}

#[test]
fn issue_19_pruning_replays_exactly() {
    let m = panel_with_buttons(8);
    let opts = DecimateOptions {
        ratio: 0.02,
        prune_error: Some(0.01),
        record_collapses: true,
        ..Default::default()
    };
    let mut d = Decimator::new(&m, &opts).unwrap();
    let snapshot = d.clone();
    d.run(&mut TargetOnly);
    assert!(d.stats().pruned_parts > 0);
    let mut r = snapshot;
    r.replay(d.records()).unwrap();
    assert_eq!(r.to_mesh(), d.to_mesh());
}

#[test]
fn issue_19_bad_prune_errors_are_refused() {
    let m = panel_with_buttons(1);
    for e in [-1.0, f64::NAN, f64::INFINITY] {
        assert!(decimate(&m, &DecimateOptions { prune_error: Some(e), ..Default::default() }).is_err());
    }
}

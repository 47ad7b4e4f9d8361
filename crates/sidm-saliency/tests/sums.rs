//! SPEC §3 Gaussian sums: exact mode against an O(n^2) brute force with `f64::exp`,
//! thread-count independence, and incremental updates against recomputation.

mod common;
use common::*;
use sidm_saliency::*;

/// The definition, literally: every pair, `f64::exp`, strict `<` on squared distance.
fn brute_force(positions: &[[f64; 3]], c: &[f64], eps: f64) -> Vec<[f64; 16]> {
    let n = positions.len();
    let mut out = vec![[0.0; 16]; n];
    for v in 0..n {
        if !c[v].is_finite() {
            continue;
        }
        for x in 0..n {
            if !c[x].is_finite() {
                continue;
            }
            let d = [0, 1, 2].map(|k| positions[x][k] - positions[v][k]);
            let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            for (s, &k) in SIGMA_MULTIPLES.iter().enumerate() {
                let sigma = k * eps;
                if d2 < (2.0 * sigma) * (2.0 * sigma) {
                    let w = (-d2 / (2.0 * sigma * sigma)).exp();
                    out[v][s] += c[x] * w;
                    out[v][8 + s] += w;
                }
            }
        }
    }
    out
}

fn max_rel(a: &GaussianSums, b: &[[f64; 16]]) -> f64 {
    let mut worst = 0.0f64;
    for (v, want) in b.iter().enumerate() {
        let got = a.sums(v);
        for s in 0..8 {
            // numerators relative to sum |C| w (they may cancel), denominators plain.
            let scale_num = want[8 + s] * 20.0;
            worst = worst.max((got[s] - want[s]).abs() / scale_num.max(1e-300));
            worst = worst.max((got[8 + s] - want[8 + s]).abs() / want[8 + s].max(1e-300));
        }
    }
    worst
}

fn spot_with_curvature() -> Option<(TestMesh, Vec<f64>, f64)> {
    let m = load_obj(&shared_mesh("spot.obj"))?;
    let c = mean_curvature(&m.positions, &m.faces, CurvatureKind::Taubin);
    let eps = EPS_PER_DIAGONAL * used_diagonal(&m.positions, &c);
    Some((m, c, eps))
}

#[test]
fn exact_mode_equals_brute_force() {
    let Some((m, c, eps)) = spot_with_curvature() else { return };
    // The real eps, and a 4x larger one (every vertex sees hundreds of neighbours).
    for e in [eps, 4.0 * eps] {
        let sums = GaussianSums::compute(&m.positions, &c, e).unwrap();
        let err = max_rel(&sums, &brute_force(&m.positions, &c, e));
        eprintln!("eps {e}: max relative error {err:e}");
        assert!(err < 1e-13, "eps {e}: {err:e}");
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let Some((m, c, eps)) = spot_with_curvature() else { return };
    let run = |threads: usize, mode: SaliencyMode| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let s = GaussianSums::compute_with(&m.positions, &c, 3.0 * eps, mode).unwrap();
            (0..m.positions.len()).map(|v| s.sums(v)).collect::<Vec<_>>()
        })
    };
    for mode in [SaliencyMode::Exact, SaliencyMode::Fast] {
        let (a, b, c3) = (run(1, mode), run(2, mode), run(3, mode));
        let bits = |x: &Vec<[f64; 16]>| x.iter().flat_map(|s| s.map(f64::to_bits)).collect::<Vec<_>>();
        assert_eq!(bits(&a), bits(&b), "{mode:?}");
        assert_eq!(bits(&a), bits(&c3), "{mode:?}");
    }
}

#[test]
fn update_of_a_changed_subset_equals_recomputation() {
    let Some((m, c, eps)) = spot_with_curvature() else { return };
    let mut state = GaussianSums::compute(&m.positions, &c, eps).unwrap();
    let mut positions = m.positions.clone();
    let mut curv = c.clone();
    // A cluster of vertices near vertex 0: some move, one disappears, one is re-curved.
    let p0 = positions[0];
    let mut near: Vec<u32> = (0..positions.len() as u32)
        .filter(|&v| {
            let p = positions[v as usize];
            let d2: f64 = (0..3).map(|k| (p[k] - p0[k]) * (p[k] - p0[k])).sum();
            d2 < (15.0 * eps) * (15.0 * eps)
        })
        .collect();
    near.truncate(12);
    assert!(near.len() >= 4, "need a few vertices near vertex 0");
    for (i, &v) in near.iter().enumerate() {
        let v = v as usize;
        match i % 4 {
            0 => curv[v] = f64::NAN,
            1 => curv[v] *= 1.5,
            _ => positions[v] = [positions[v][0] + 0.7 * eps, positions[v][1] - 0.3 * eps, positions[v][2]],
        }
    }
    let mut found = state.changed(&positions, &curv);
    let mut want_dirty = near.clone();
    found.sort_unstable();
    want_dirty.sort_unstable();
    assert_eq!(found, want_dirty);
    let kind = state.update(&positions, &curv, &near).unwrap();
    assert!(matches!(kind, UpdateKind::Partial { .. }), "{kind:?}");
    let fresh = GaussianSums::compute(&positions, &curv, eps).unwrap();
    let want: Vec<[f64; 16]> = (0..positions.len()).map(|v| fresh.sums(v)).collect();
    let err = max_rel(&state, &want);
    eprintln!("update {kind:?}: max relative error {err:e}");
    assert!(err < 1e-9, "{err:e}");
    let (ga, gb) = (state.gaussians(), fresh.gaussians());
    for (a, b) in ga.iter().zip(&gb) {
        for s in 0..8 {
            assert!(a[s].is_nan() == b[s].is_nan());
            if a[s].is_finite() {
                assert!((a[s] - b[s]).abs() <= 1e-9 * b[s].abs().max(1e-3));
            }
        }
    }
    // A second update (vertex 0 comes back) still matches, and a large dirty set goes full.
    let mut back = curv.clone();
    back[near[0] as usize] = c[near[0] as usize];
    state.update(&positions, &back, &near[..1]).unwrap();
    let fresh = GaussianSums::compute(&positions, &back, eps).unwrap();
    let want: Vec<[f64; 16]> = (0..positions.len()).map(|v| fresh.sums(v)).collect();
    assert!(max_rel(&state, &want) < 1e-9);
    let all: Vec<u32> = (0..positions.len() as u32).collect();
    assert_eq!(state.update(&positions, &back, &all).unwrap(), UpdateKind::Full);
}

#[test]
fn update_rejects_mismatched_lengths() {
    let Some((m, c, eps)) = spot_with_curvature() else { return };
    let mut state = GaussianSums::compute(&m.positions, &c, eps).unwrap();
    assert!(state.update(&m.positions[1..], &c[1..], &[]).is_err());
    assert!(state.update(&m.positions, &c, &[u32::MAX]).is_err());
    assert!(GaussianSums::compute(&m.positions, &c, 0.0).is_err());
}

/// A small deterministic generator (tests must not depend on a crate's RNG stream).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn many_successive_delta_updates_stay_equal_to_recomputation() {
    let Some((m, c, eps)) = spot_with_curvature() else { return };
    let n = m.positions.len();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut state = GaussianSums::compute(&m.positions, &c, eps).unwrap();
            let (mut positions, mut curv) = (m.positions.clone(), c.clone());
            let mut rng = Lcg(7);
            let mut worst = 0.0f64;
            for round in 0..40 {
                // ~2 % of the vertices: re-curved (most), moved, removed, or brought back.
                let mut dirty = Vec::new();
                for _ in 0..n / 50 {
                    let v = ((rng.next() * n as f64) as usize).min(n - 1);
                    let r = rng.next();
                    if !curv[v].is_finite() {
                        curv[v] = c[v];
                    } else if r < 0.7 {
                        curv[v] *= 1.0 + 0.2 * (rng.next() - 0.5);
                    } else if r < 0.9 {
                        let k = (rng.next() * 3.0) as usize % 3;
                        positions[v][k] += (rng.next() - 0.5) * 2.0 * eps;
                        curv[v] += 0.1 * (rng.next() - 0.5);
                    } else {
                        curv[v] = f64::NAN;
                    }
                    dirty.push(v as u32);
                }
                let kind = state.update(&positions, &curv, &dirty).unwrap();
                assert!(matches!(kind, UpdateKind::Partial { .. }), "round {round}: {kind:?}");
                let fresh = GaussianSums::compute(&positions, &curv, eps).unwrap();
                let want: Vec<[f64; 16]> = (0..n).map(|v| fresh.sums(v)).collect();
                let err = max_rel(&state, &want);
                worst = worst.max(err);
                assert!(err < 1e-9, "round {round}: {err:e}");
            }
            eprintln!("{threads} threads: worst relative error over 40 delta updates {worst:e}");
            assert!(worst < 1e-12, "drift {worst:e}");
            (0..n).map(|v| state.sums(v).map(f64::to_bits)).collect::<Vec<_>>()
        })
    };
    assert_eq!(run(1), run(2), "delta updates depend on the thread count");
}

#[test]
fn single_and_estimate_modes_track_exact_mode_and_update_by_deltas() {
    let Some((m, c, eps)) = spot_with_curvature() else { return };
    let n = m.positions.len();
    let exact = GaussianSums::compute(&m.positions, &c, eps).unwrap();
    let want: Vec<[f64; 16]> = (0..n).map(|v| exact.sums(v)).collect();
    for mode in [SaliencyMode::Single, SaliencyMode::Estimate] {
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                let s = GaussianSums::compute_with(&m.positions, &c, eps, mode).unwrap();
                (0..n).map(|v| s.sums(v).map(f64::to_bits)).collect::<Vec<_>>()
            })
        };
        assert_eq!(run(1), run(2), "{mode:?} depends on the thread count");
        let mut state = GaussianSums::compute_with(&m.positions, &c, eps, mode).unwrap();
        let err = max_rel(&state, &want);
        eprintln!("{mode:?} against exact mode: max relative error {err:e}");
        // f32 sums (measured 3.3e-6).
        assert!(err < 1e-4, "{mode:?}: {err:e}");
        // Delta updates (spot is coarse: no scale aggregated) against a fresh computation.
        let (mut positions, mut curv) = (m.positions.clone(), c.clone());
        let mut rng = Lcg(11);
        for round in 0..10 {
            let mut dirty = Vec::new();
            for _ in 0..n / 50 {
                let v = ((rng.next() * n as f64) as usize).min(n - 1);
                if rng.next() < 0.7 {
                    curv[v] *= 1.0 + 0.2 * (rng.next() - 0.5);
                } else {
                    positions[v][0] += (rng.next() - 0.5) * 2.0 * eps;
                }
                dirty.push(v as u32);
            }
            let kind = state.update(&positions, &curv, &dirty).unwrap();
            assert!(matches!(kind, UpdateKind::Partial { .. }), "{mode:?} round {round}: {kind:?}");
            let fresh = GaussianSums::compute_with(&positions, &curv, eps, mode).unwrap();
            let fresh: Vec<[f64; 16]> = (0..n).map(|v| fresh.sums(v)).collect();
            let err = max_rel(&state, &fresh);
            // A pair within ~1e-6 of a radius may fall on the other side in one of them.
            assert!(err < 2e-2, "{mode:?} round {round}: {err:e}");
        }
    }
}

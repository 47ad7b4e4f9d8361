//! The perceptual budget loop (SPEC §5) on procedural meshes: incremental SIDM equals a
//! from-scratch computation, the output honours the budget, the edge cases of issue 5,
//! and determinism across thread counts.

use sidm::{
    shapes, simplify_to_budget, BudgetError, BudgetOptions, BudgetStop, CheckpointKind, Control,
    CurvatureKind, CurvatureState, DecimateOptions, Decimator, Link, Mesh, SidmEvaluator, StateView,
    StopRule,
};
use sidm_saliency::{compare, saliency, CompareOptions, GaussianSums, SaliencyMode, SaliencyOptions};
use std::sync::{Arc, Mutex};

fn asteroid() -> Mesh {
    sidm_mesh::clean(shapes::asteroid(4)).unwrap().0
}

fn floor(ratio: f64) -> DecimateOptions {
    DecimateOptions { ratio, ..Default::default() }
}

/// At every checkpoint: the incremental saliency equals a from-scratch computation on
/// the compacted mesh (relative 1e-9), and so do H_q and SIDM.
struct CheckIncremental {
    source: Mesh,
    eval: SidmEvaluator,
    checked: usize,
    partial: usize,
}

impl StopRule for CheckIncremental {
    fn checkpoint_every(&self) -> Option<usize> {
        Some(self.source.faces.len() / 25)
    }
    fn at_checkpoint(&mut self, view: &StateView<'_>) -> Control {
        let d = view.decimator();
        let ev = self.eval.evaluate(d).unwrap();
        self.partial += usize::from(!ev.full);
        let out = d.to_decimated();
        let opts = SaliencyOptions {
            curvature: CurvatureKind::Taubin,
            diagonal: Some(self.eval.diagonal()),
            mode: SaliencyMode::Exact,
        };
        let fresh = saliency(&out.mesh.positions, &out.mesh.faces, &opts).unwrap();
        let inc = self.eval.saliency();
        let scale = fresh.values.iter().filter(|x| x.is_finite()).fold(0.0f64, |m, x| m.max(x.abs()));
        for (i, &src) in out.vertex_birth.iter().enumerate() {
            let (a, b) = (fresh.values[i], inc[src as usize]);
            assert_eq!(a.is_nan(), b.is_nan(), "vertex {src}: used in one and not the other");
            if a.is_finite() {
                assert!((a - b).abs() <= 1e-9 * scale, "vertex {src}: from scratch {a}, incremental {b}");
            }
        }
        let cmp = compare(
            (&self.source.positions, &self.source.faces),
            (&out.mesh.positions, &out.mesh.faces),
            &CompareOptions {
                curvature: CurvatureKind::Taubin,
                bins: Some(self.eval.bins()),
                mode: SaliencyMode::Exact,
            },
        )
        .unwrap();
        assert!((cmp.h_other - ev.h_q).abs() <= 1e-9 * cmp.h_other, "H_q {} vs {}", cmp.h_other, ev.h_q);
        assert!((cmp.sidm - ev.sidm).abs() <= 1e-9, "SIDM {} vs {}", cmp.sidm, ev.sidm);
        self.checked += 1;
        Control::Continue
    }
}

#[test]
fn issue_5_incremental_state_equals_from_scratch_after_every_batch() {
    let source = asteroid();
    let eval = SidmEvaluator::new(&source, CurvatureKind::Taubin, None).unwrap();
    let mut rule = CheckIncremental { source: source.clone(), eval, checked: 0, partial: 0 };
    let mut d = Decimator::new(&source, &floor(0.1)).unwrap();
    d.run(&mut rule);
    assert!(rule.checked >= 20, "checkpoints checked: {}", rule.checked);
}

/// At every checkpoint the shared evaluator follows the states in order; a blank copy
/// linked to the previous checkpoint's published state, and a blank copy alone, measure
/// the same state.
struct LinkedAgrees {
    eval: SidmEvaluator,
    /// What the shared evaluator published at the previous checkpoint.
    last: Option<(Arc<CurvatureState>, Arc<GaussianSums>)>,
    every: usize,
    checked: usize,
    full: usize,
}

impl StopRule for LinkedAgrees {
    fn checkpoint_every(&self) -> Option<usize> {
        Some(self.every)
    }
    fn at_checkpoint(&mut self, view: &StateView<'_>) -> Control {
        let d = view.decimator();
        let (curvature, sums) = (Arc::new(Mutex::new(None)), Arc::new(Mutex::new(None)));
        let (c2, s2) = (Arc::clone(&curvature), Arc::clone(&sums));
        let publish = Link {
            last_curvature: Box::new(|| None),
            last_sums: Box::new(|| None),
            publish_curvature: Some(Box::new(move |c| *c2.lock().unwrap() = Some(c))),
            publish_sums: Some(Box::new(move |s| *s2.lock().unwrap() = Some(s))),
        };
        let shared = self.eval.evaluate_linked(d, publish).unwrap();
        let bits = |s: &[f64]| s.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        if let Some((c, s)) = self.last.take() {
            // Linked: bit for bit the shared evaluator's result, partial updates included.
            let mut linked = self.eval.blank();
            let link = Link {
                last_curvature: Box::new(move || Some(c)),
                last_sums: Box::new(move || Some(s)),
                publish_curvature: None,
                publish_sums: None,
            };
            let via = linked.evaluate_linked(d, link).unwrap();
            assert_eq!(via.sidm.to_bits(), shared.sidm.to_bits());
            assert_eq!(via.h_q.to_bits(), shared.h_q.to_bits());
            assert_eq!((via.changed, via.full), (shared.changed, shared.full));
            assert_eq!(bits(linked.saliency()), bits(self.eval.saliency()));
        }
        // Alone: everything from scratch, equal to a full update of the shared evaluator.
        let mut blank = self.eval.blank();
        let alone = blank.evaluate(d).unwrap();
        assert!(alone.full);
        // From scratch on the compacted mesh (the bisection's probes): the same to rounding.
        let compact = self.eval.evaluate_compact(d).unwrap();
        assert!(
            compact.full && (compact.sidm - alone.sidm).abs() <= 1e-12,
            "{} vs {}",
            compact.sidm,
            alone.sidm
        );
        assert_eq!(compact.changed, d.vertex_count());
        if shared.full {
            self.full += 1;
            assert_eq!(
                (alone.sidm.to_bits(), alone.h_q.to_bits()),
                (shared.sidm.to_bits(), shared.h_q.to_bits())
            );
            assert_eq!(bits(blank.saliency()), bits(self.eval.saliency()));
        } else {
            assert!((shared.sidm - alone.sidm).abs() <= 1e-9, "{} vs {}", shared.sidm, alone.sidm);
        }
        let c = curvature.lock().unwrap().take().expect("curvature published");
        let s = sums.lock().unwrap().take().expect("sums published");
        self.last = Some((c, s));
        self.checked += 1;
        Control::Continue
    }
}

#[test]
fn issue_5_a_linked_evaluator_measures_like_the_one_that_follows_every_state() {
    let source = asteroid();
    let eval = SidmEvaluator::new(&source, CurvatureKind::Taubin, None).unwrap();
    // A checkpoint every 2.5 % of the faces: incremental and full updates both occur.
    let mut rule = LinkedAgrees { eval, last: None, every: source.faces.len() / 40, checked: 0, full: 0 };
    let mut d = Decimator::new(&source, &floor(0.05)).unwrap();
    d.run(&mut rule);
    let partial = rule.checked - rule.full;
    assert!(
        rule.checked >= 30 && rule.full >= 1 && partial >= 1,
        "checked {}, full {}",
        rule.checked,
        rule.full
    );
}

#[test]
fn issue_5_output_honours_the_budget_and_a_later_checkpoint_fails() {
    let m = asteroid();
    let opts = BudgetOptions { budget: Some(0.05), ..Default::default() };
    let r = simplify_to_budget(&m, &floor(0.01), &opts, &mut |_| {}).unwrap();
    let sidm = r.sidm.unwrap();
    assert!(sidm <= 0.05, "output SIDM {sidm}");
    assert!(r.mesh.faces.len() < m.faces.len());
    // Verified again here, from scratch, on the output mesh.
    let cmp = compare(
        (&m.positions, &m.faces),
        (&r.mesh.positions, &r.mesh.faces),
        &CompareOptions { bins: r.bins, ..Default::default() },
    )
    .unwrap();
    assert!((cmp.sidm - sidm).abs() < 1e-12 && cmp.sidm <= 0.05);
    // Either a checkpoint past the chosen state exceeds the budget, or the floor was reached.
    let later_fail = r.checkpoints.iter().chain(&r.bisection).any(|c| c.faces < r.chosen.faces && !c.passed);
    assert!(later_fail || r.stop == BudgetStop::FloorReached, "{:?}", r.stop);
    assert_eq!(r.checkpoints[0].kind, CheckpointKind::Source);
    assert_eq!(r.chosen.faces, r.mesh.faces.len());
}

#[test]
fn issue_5_budget_zero_returns_the_input_unchanged() {
    let m = asteroid();
    let opts = BudgetOptions { budget: Some(0.0), ..Default::default() };
    let r = simplify_to_budget(&m, &floor(0.01), &opts, &mut |_| {}).unwrap();
    assert_eq!(r.mesh, m);
    assert_eq!(r.sidm, Some(0.0));
}

#[test]
fn issue_5_huge_budget_stops_at_the_floor() {
    let m = asteroid();
    let opts = BudgetOptions { budget: Some(1e9), ..Default::default() };
    let r = simplify_to_budget(&m, &floor(0.2), &opts, &mut |_| {}).unwrap();
    assert_eq!(r.stop, BudgetStop::FloorReached);
    let target = (0.2 * m.faces.len() as f64).round() as usize;
    assert!(r.mesh.faces.len().abs_diff(target) <= 1, "{} faces for a floor of {target}", r.mesh.faces.len());
}

#[test]
fn issue_5_bad_budget_options_are_errors() {
    let m = asteroid();
    for budget in [-0.1, f64::NAN, f64::INFINITY] {
        let opts = BudgetOptions { budget: Some(budget), ..Default::default() };
        assert!(matches!(
            simplify_to_budget(&m, &floor(0.5), &opts, &mut |_| {}),
            Err(BudgetError::OutOfRange { .. })
        ));
    }
    let opts = BudgetOptions { batch: 0.0, ..Default::default() };
    assert!(matches!(
        simplify_to_budget(&m, &floor(0.5), &opts, &mut |_| {}),
        Err(BudgetError::OutOfRange { .. })
    ));
    let opts = BudgetOptions { budget: None, image_budget: None, max_error: None, ..Default::default() };
    assert!(matches!(
        simplify_to_budget(&m, &floor(0.5), &opts, &mut |_| {}),
        Err(BudgetError::BadOption(_))
    ));
}

#[test]
fn issue_5_same_result_for_one_and_two_threads() {
    let m = asteroid();
    let opts = BudgetOptions { budget: Some(0.03), batch: 0.1, ..Default::default() };
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| simplify_to_budget(&m, &floor(0.05), &opts, &mut |_| {}).unwrap())
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.mesh, b.mesh);
    assert_eq!(a.checkpoints, b.checkpoints);
    assert_eq!(a.bisection, b.bisection);
    assert_eq!(a.sidm.map(f64::to_bits), b.sidm.map(f64::to_bits));
}

/// Issue 8: the image budget through the same loop, alone and together with SIDM.
#[test]
fn issue_8_image_budget_alone_and_with_sidm() {
    let m = asteroid();
    let image_only = BudgetOptions { budget: None, image_budget: Some(0.02), ..Default::default() };
    let r = simplify_to_budget(&m, &floor(0.01), &image_only, &mut |_| {}).unwrap();
    let e = r.image_error.unwrap();
    assert!(e <= 0.02 && r.sidm.is_none() && r.mesh.faces.len() < m.faces.len(), "image error {e}");
    // Measured again from scratch.
    let again = sidm_render::image_error(&m, &r.mesh, &sidm_render::ImageOptions::default()).unwrap().error();
    assert_eq!(again, e);
    assert!(r.checkpoints.iter().all(|c| c.sidm.is_none() && c.image_error.is_some()));
    let both = BudgetOptions { budget: Some(0.05), image_budget: Some(0.02), ..Default::default() };
    let r2 = simplify_to_budget(&m, &floor(0.01), &both, &mut |_| {}).unwrap();
    assert!(r2.sidm.unwrap() <= 0.05 && r2.image_error.unwrap() <= 0.02);
    // Both must hold: never further than the image rule alone allows.
    assert!(r2.mesh.faces.len() >= r.mesh.faces.len(), "{} vs {}", r2.mesh.faces.len(), r.mesh.faces.len());
}

/// Issue 19 / SPEC §5.7: the error bound alone is a stop rule; beside a budget it is a
/// guard; verified on the output with the default sampling (`sidm compare --geometric`).
#[test]
fn issue_19_max_error_is_a_stop_rule_and_a_guard() {
    let m = asteroid();
    let geometric = |r: &sidm::BudgetResult| {
        sidm_spatial::two_sided_error(&m, &r.mesh, &sidm_spatial::ErrorOptions::default())
            .unwrap()
            .hausdorff_max
    };
    // Without any bound in force the budget runs to the floor.
    let loose = BudgetOptions { budget: Some(1e9), max_error: Some(1.0), ..Default::default() };
    let free = simplify_to_budget(&m, &floor(0.05), &loose, &mut |_| {}).unwrap();
    assert_eq!(free.stop, BudgetStop::FloorReached);
    assert!(free.hausdorff_max.is_none() && free.checkpoints.iter().all(|c| c.hausdorff_max.is_none()));
    let bound = geometric(&free) / 3.0;
    for (budget, name) in [(None, "stop rule"), (Some(1e9), "guard")] {
        let opts = BudgetOptions { budget, max_error: Some(bound), ..Default::default() };
        let r = simplify_to_budget(&m, &floor(0.05), &opts, &mut |_| {}).unwrap();
        let h = r.hausdorff_max.unwrap();
        assert_eq!(h.to_bits(), geometric(&r).to_bits(), "{name}: the reported value is the default measure");
        assert!(h <= bound && r.mesh.faces.len() > free.mesh.faces.len(), "{name}: {h} vs {bound}");
        assert!(r.mesh.faces.len() < m.faces.len() / 2, "{name}: {} faces", r.mesh.faces.len());
        assert_eq!(r.stop, BudgetStop::BudgetExceeded);
        // The first state measured past the output is exact and exceeds the bound.
        let past = r.checkpoints.iter().chain(&r.bisection).filter(|c| c.collapses > r.chosen.collapses);
        let past = past.min_by_key(|c| c.collapses).unwrap();
        assert!(!past.estimated && past.hausdorff_max.is_some_and(|h| h > bound), "{name}: {past:?}");
        assert_eq!(r.sidm.is_some(), budget.is_some());
    }
    // A floor above the bound's reach: the floor.
    let opts = BudgetOptions { budget: None, max_error: Some(bound), ..Default::default() };
    let r = simplify_to_budget(&m, &floor(0.8), &opts, &mut |_| {}).unwrap();
    assert_eq!(r.stop, BudgetStop::FloorReached);
    assert!(r.hausdorff_max.unwrap() <= bound);
}

#[test]
fn issue_19_bad_max_error_is_an_error() {
    let m = asteroid();
    for e in [-0.1, f64::NAN, 1.5, f64::INFINITY] {
        for budget in [None, Some(0.05)] {
            let opts = BudgetOptions { budget, max_error: Some(e), ..Default::default() };
            let r = simplify_to_budget(&m, &floor(0.5), &opts, &mut |_| {});
            assert!(matches!(r, Err(BudgetError::OutOfRange { option: "max_error", .. })), "{e} {budget:?}");
        }
        let lod = sidm::LodOptions { max_error: Some(e), ..Default::default() };
        assert!(matches!(
            sidm::lod_chain(&m, &floor(0.5), &[0.05], &lod, &mut |_, _| {}),
            Err(BudgetError::OutOfRange { option: "max_error", .. })
        ));
    }
    // An error bound of 1 alone bounds nothing: not a stop rule.
    let opts = BudgetOptions { budget: None, max_error: Some(1.0), ..Default::default() };
    assert!(matches!(
        simplify_to_budget(&m, &floor(0.5), &opts, &mut |_| {}),
        Err(BudgetError::BadOption(_))
    ));
}

/// Every level of a chain holds the error bound.
#[test]
fn issue_19_lod_levels_hold_the_error_bound() {
    let m = asteroid();
    let free = sidm::LodOptions { max_error: Some(1.0), ..Default::default() };
    let chain = sidm::lod_chain(&m, &floor(0.05), &[0.01, 1e9], &free, &mut |_, _| {}).unwrap();
    let bound = chain.levels[1].hausdorff_max / 2.0;
    let opts = sidm::LodOptions { max_error: Some(bound), ..Default::default() };
    let guarded = sidm::lod_chain(&m, &floor(0.05), &[0.01, 1e9], &opts, &mut |_, _| {}).unwrap();
    assert_eq!(guarded.max_error, Some(bound));
    for l in &guarded.levels {
        assert!(l.hausdorff_max <= bound, "level {}: {} > {bound}", l.level, l.hausdorff_max);
    }
    assert!(guarded.levels[1].faces() > chain.levels[1].faces());
}

/// A bumpy height field dense enough for fast mode (about 17 vertices per cell of 4 eps):
/// its checkpoints are estimated.
fn dense_field() -> Mesh {
    let f = |x: f64, y: f64| {
        0.04 * (9.0 * x).sin() * (7.0 * y).cos()
            + 0.08 * (-((x - 0.3).powi(2) + (y - 0.6).powi(2)) * 30.0).exp()
            + 0.015 * (31.0 * x + 17.0 * y).sin()
    };
    sidm_mesh::clean(shapes::height_field(240, 240, 1.0, f)).unwrap().0
}

/// Issue 22 (SPEC §5.4): on a dense mesh checkpoints are estimated; audit mode measures
/// every estimated state exactly too without changing any verdict, the estimates are close,
/// and the output is exact, within the budget, with an exact failure just past it.
#[test]
fn issue_22_estimates_on_a_dense_mesh_audited() {
    let m = dense_field();
    let on = BudgetOptions { budget: Some(0.05), ..Default::default() };
    let audit = BudgetOptions { estimates: sidm::Estimates::Audit, ..on.clone() };
    let (a, b) = (
        simplify_to_budget(&m, &floor(0.02), &on, &mut |_| {}).unwrap(),
        simplify_to_budget(&m, &floor(0.02), &audit, &mut |_| {}).unwrap(),
    );
    assert_eq!(a.mesh, b.mesh);
    let path = |r: &sidm::BudgetResult| {
        r.checkpoints
            .iter()
            .chain(&r.bisection)
            .map(|c| (c.collapses, c.passed, c.estimated))
            .collect::<Vec<_>>()
    };
    assert_eq!(path(&a), path(&b));
    let estimated: Vec<_> = b.checkpoints.iter().chain(&b.bisection).filter(|c| c.estimated).collect();
    assert!(estimated.len() >= 3, "{:#?}", b.checkpoints);
    for c in &estimated {
        let exact = c.exact.expect("audited");
        let (e, x) = (c.sidm.unwrap(), exact.sidm.unwrap());
        assert!((e - x).abs() <= 5e-3, "estimate {e} vs exact {x} at {} faces", c.faces);
    }
    assert!(!a.chosen.estimated && a.sidm.unwrap() <= 0.05);
    let cmp = compare(
        (&m.positions, &m.faces),
        (&a.mesh.positions, &a.mesh.faces),
        &CompareOptions { bins: a.bins, ..Default::default() },
    )
    .unwrap();
    assert_eq!(Some(cmp.sidm), a.sidm);
    let past = a.checkpoints.iter().chain(&a.bisection).filter(|c| c.collapses > a.chosen.collapses);
    if let Some(p) = past.min_by_key(|c| c.collapses) {
        assert!(!p.estimated && !p.passed, "{p:?}");
    }
}

/// Issue 19: a guard that binds where the budget does not is searched for like a budget
/// (bisection on exact values with the Hausdorff max), not crawled towards.
#[test]
fn issue_19_a_binding_guard_is_bisected() {
    let m = asteroid();
    let loose = BudgetOptions { budget: Some(0.5), max_error: Some(1.0), ..Default::default() };
    let free = simplify_to_budget(&m, &floor(0.05), &loose, &mut |_| {}).unwrap();
    let bound = free.chosen.hausdorff_max.unwrap_or_else(|| {
        sidm_spatial::two_sided_error(&m, &free.mesh, &sidm_spatial::ErrorOptions::default())
            .unwrap()
            .hausdorff_max
    }) / 4.0;
    let opts = BudgetOptions { budget: Some(0.5), max_error: Some(bound), ..Default::default() };
    let r = simplify_to_budget(&m, &floor(0.05), &opts, &mut |_| {}).unwrap();
    assert!(r.hausdorff_max.unwrap() <= bound && r.sidm.unwrap() <= 0.5);
    assert!(r.mesh.faces.len() > free.mesh.faces.len());
    let measured = r.checkpoints.iter().chain(&r.bisection).filter(|c| c.hausdorff_max.is_some()).count();
    assert!(
        r.bisection.len() <= 40 && measured <= 25,
        "{} probes, {measured} Hausdorff measurements",
        r.bisection.len()
    );
    let past = r.checkpoints.iter().chain(&r.bisection).filter(|c| c.collapses > r.chosen.collapses);
    let past = past.min_by_key(|c| c.collapses).unwrap();
    assert!(!past.estimated && !past.passed, "{past:?}");
}

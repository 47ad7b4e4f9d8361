//! The perceptual budget loop (issue 5): end-to-end `--budget 0.05` on nefertiti and igea,
//! and one incremental SIDM re-evaluation after a 1 % batch against a full evaluation of
//! the same state. Skips the meshes when ../shared is absent.
//!
//! `cargo bench --bench budget` (set RAYON_NUM_THREADS to pin the thread count).

use divan::Bencher;
use sidm::{
    simplify_to_budget, BudgetOptions, DecimateOptions, Decimator, SidmEvaluator, DEFAULT_FLOOR_RATIO,
};
use sidm_mesh::Mesh;
use sidm_saliency::{saliency, salient_entropy, CurvatureKind, SaliencyOptions};
use std::path::Path;

fn main() {
    divan::main();
}

fn load(name: &str) -> Option<Mesh> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/meshes").join(name);
    if !p.exists() {
        eprintln!("skipping {name}: ../shared/meshes is absent");
        return None;
    }
    Some(sidm_io::load_mesh(&p).expect("load").0)
}

#[divan::bench(args = ["nefertiti.obj", "igea.obj"], sample_count = 3, sample_size = 1)]
fn budget_end_to_end(bencher: Bencher, name: &str) {
    let Some(mesh) = load(name) else { return };
    let floor = DecimateOptions { ratio: DEFAULT_FLOOR_RATIO, ..Default::default() };
    let opts = BudgetOptions { budget: Some(0.05), ..Default::default() };
    let r = simplify_to_budget(&mesh, &floor, &opts, &mut |_| {}).unwrap();
    let t = r.times;
    eprintln!(
        "{name}: {} -> {} faces, SIDM {:.4}; phases ms: init {:.0}, collapse {:.0}, saliency {:.0} ({} checkpoints), \
         bisection {:.0} ({} evaluations), verify {:.0}",
        mesh.faces.len(),
        r.mesh.faces.len(),
        r.sidm.unwrap_or(f64::NAN),
        t.init,
        t.collapse,
        t.saliency,
        r.checkpoints.len() - 1,
        t.bisection,
        r.bisection.len(),
        t.verify
    );
    bencher.bench(|| simplify_to_budget(&mesh, &floor, &opts, &mut |_| {}).unwrap());
}

/// The state after 30 % of the faces were removed, and the same state after one more
/// 1 % batch.
fn states(mesh: &Mesh) -> (Decimator, SidmEvaluator, Decimator) {
    let f = mesh.faces.len();
    let mut d =
        Decimator::new(mesh, &DecimateOptions { target_faces: Some(f * 70 / 100), ..Default::default() })
            .unwrap();
    d.run(&mut sidm::TargetOnly);
    let mut eval = SidmEvaluator::new(mesh, CurvatureKind::Taubin, None).unwrap();
    eval.evaluate(&d).unwrap();
    let mut next = d.clone();
    next.set_target(f * 69 / 100).unwrap();
    next.run(&mut sidm::TargetOnly);
    (d, eval, next)
}

#[divan::bench(args = ["nefertiti.obj", "igea.obj"], sample_count = 5, sample_size = 1)]
fn reevaluate_incremental_after_1pct(bencher: Bencher, name: &str) {
    let Some(mesh) = load(name) else { return };
    let (_, eval, next) = states(&mesh);
    bencher.with_inputs(|| eval.clone()).bench_local_values(|mut e| e.evaluate(&next).unwrap());
}

#[divan::bench(args = ["nefertiti.obj", "igea.obj"], sample_count = 5, sample_size = 1)]
fn reevaluate_full_after_1pct(bencher: Bencher, name: &str) {
    let Some(mesh) = load(name) else { return };
    let (_, eval, next) = states(&mesh);
    let out = next.to_mesh();
    let opts = SaliencyOptions { diagonal: Some(eval.diagonal()), ..Default::default() };
    bencher.bench(|| {
        let s = saliency(&out.positions, &out.faces, &opts).unwrap();
        salient_entropy(&s.values, eval.bins()).unwrap()
    });
}

//! The budget loop end to end (SPEC §5, with §5.4's estimates and §5.7's default error
//! bound), in process: `--budget 0.05` on nefertiti, bunny, igea and dragon, and the image
//! rule (`--image-budget 0.01`) on nefertiti and DamagedHelmet; plus one SIDM
//! re-evaluation after a 1 % batch (incremental, full, and the estimate) on nefertiti and
//! igea. Each end-to-end case first prints one run's phases (source saliency and set-up,
//! collapses, checkpoint measurements, bisection, exact checks) and its counts of estimated
//! and exact evaluations. Skips the meshes when ../shared is absent.
//!
//! `cargo bench --bench budget` (set RAYON_NUM_THREADS to pin the thread count; `--
//! budget_end_to_end` runs only those cases).

use divan::Bencher;
use sidm::{
    simplify_to_budget, BudgetOptions, BudgetResult, DecimateOptions, Decimator, SidmEvaluator,
    DEFAULT_FLOOR_RATIO,
};
use sidm_mesh::Mesh;
use sidm_saliency::{saliency, salient_entropy, CurvatureKind, SaliencyOptions};
use std::path::Path;

fn main() {
    divan::main();
}

fn load(dir: &str, name: &str) -> Option<Mesh> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared").join(dir).join(name);
    if !p.exists() {
        eprintln!("skipping {name}: {} is absent", p.display());
        return None;
    }
    Some(sidm_io::load_mesh(&p).expect("load").0)
}

fn floor() -> DecimateOptions {
    DecimateOptions { ratio: DEFAULT_FLOOR_RATIO, ..Default::default() }
}

/// One run's phases and counts, on stderr.
fn print_phases(name: &str, mesh: &Mesh, r: &BudgetResult) {
    let t = r.times;
    let all = || r.checkpoints.iter().chain(&r.bisection).skip(1);
    let estimated = all().filter(|c| c.estimated).count();
    let re_measured = all().filter(|c| c.estimate.is_some()).count();
    eprintln!(
        "{name}: {} -> {} faces, SIDM {:.4}, image {:.4}, Hausdorff {:.2e}; ms: source+setup {:.0}, collapse {:.0}, \
         checkpoints: saliency {:.0} + image {:.0} + geometric {:.0} ({} states), bisection {:.0} ({} probes), exact checks {:.0}; \
         {estimated} estimated, {re_measured} re-measured exactly, {} exact",
        mesh.faces.len(),
        r.mesh.faces.len(),
        r.sidm.unwrap_or(f64::NAN),
        r.image_error.unwrap_or(f64::NAN),
        r.hausdorff_max.unwrap_or(f64::NAN),
        t.init,
        t.collapse,
        t.saliency,
        t.image,
        t.geometric,
        r.checkpoints.len() - 1,
        t.bisection,
        r.bisection.len(),
        t.verify,
        all().filter(|c| !c.estimated && c.estimate.is_none()).count(),
    );
}

fn end_to_end(bencher: Bencher, dir: &str, name: &str, opts: BudgetOptions) {
    let Some(mesh) = load(dir, name) else { return };
    let r = simplify_to_budget(&mesh, &floor(), &opts, &mut |_| {}).unwrap();
    print_phases(name, &mesh, &r);
    bencher.bench(|| simplify_to_budget(&mesh, &floor(), &opts, &mut |_| {}).unwrap());
}

#[divan::bench(args = ["nefertiti.obj", "bunny.obj", "igea.obj"], sample_count = 3, sample_size = 1)]
fn budget_end_to_end(bencher: Bencher, name: &str) {
    end_to_end(bencher, "meshes", name, BudgetOptions { budget: Some(0.05), ..Default::default() });
}

#[divan::bench(sample_count = 1, sample_size = 1)]
fn budget_end_to_end_dragon(bencher: Bencher) {
    end_to_end(bencher, "meshes", "dragon.obj", BudgetOptions { budget: Some(0.05), ..Default::default() });
}

#[divan::bench(args = ["meshes/nefertiti.obj", "assets/DamagedHelmet.glb"], sample_count = 2, sample_size = 1)]
fn image_budget_end_to_end(bencher: Bencher, path: &str) {
    let (dir, name) = path.split_once('/').expect("dir/name");
    let opts = BudgetOptions { budget: None, image_budget: Some(0.01), ..Default::default() };
    end_to_end(bencher, dir, name, opts);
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
    let Some(mesh) = load("meshes", name) else { return };
    let (_, eval, next) = states(&mesh);
    bencher.with_inputs(|| eval.clone()).bench_local_values(|mut e| e.evaluate(&next).unwrap());
}

#[divan::bench(args = ["nefertiti.obj", "igea.obj"], sample_count = 5, sample_size = 1)]
fn reevaluate_full_after_1pct(bencher: Bencher, name: &str) {
    let Some(mesh) = load("meshes", name) else { return };
    let (_, eval, next) = states(&mesh);
    let out = next.to_mesh();
    let opts = SaliencyOptions { diagonal: Some(eval.diagonal()), ..Default::default() };
    bencher.bench(|| {
        let s = saliency(&out.positions, &out.faces, &opts).unwrap();
        salient_entropy(&s.values, eval.bins()).unwrap()
    });
}

/// The estimate a checkpoint gets ([`sidm::ESTIMATE_MODE`] from scratch on the state).
#[divan::bench(args = ["nefertiti.obj", "igea.obj"], sample_count = 5, sample_size = 1)]
fn estimate_after_1pct(bencher: Bencher, name: &str) {
    let Some(mesh) = load("meshes", name) else { return };
    let (_, eval, next) = states(&mesh);
    let out = next.to_mesh();
    bencher.bench(|| eval.evaluate_mesh_in(&out, sidm::ESTIMATE_MODE).unwrap());
}

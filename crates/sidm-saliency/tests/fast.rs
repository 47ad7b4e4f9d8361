//! Fast mode (`SaliencyMode::Fast`, fast.rs) on the shared meshes: a coarse mesh is exact
//! mode to the bit, a dense one is close to exact mode and independent of the thread
//! count.

mod common;

use common::{fast_vs_exact, load_obj, shared_mesh};
use sidm_saliency::*;

fn run(m: &common::TestMesh, mode: SaliencyMode) -> Saliency {
    saliency(&m.positions, &m.faces, &SaliencyOptions { mode, ..Default::default() }).unwrap()
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn bunny_is_coarse_so_fast_mode_is_exact_mode() {
    // Cells of 4 eps hold 4.5 used vertices on average (< FAST_MIN_OCCUPANCY = 6).
    let Some(m) = load_obj(&shared_mesh("bunny.obj")) else { return };
    assert_eq!(bits(&run(&m, SaliencyMode::Fast).values), bits(&run(&m, SaliencyMode::Exact).values));
}

#[test]
fn nefertiti_fast_mode_is_close_to_exact_mode_for_any_thread_count() {
    // Dense against eps: sigma = 10 and 12 eps are aggregated, 2..8 eps exact.
    let Some(m) = load_obj(&shared_mesh("nefertiti.obj")) else { return };
    let exact = run(&m, SaliencyMode::Exact);
    let in_pool = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| run(&m, SaliencyMode::Fast))
    };
    let fast = in_pool(2);
    assert_eq!(bits(&fast.values), bits(&in_pool(1).values));
    let (rel, dh) = fast_vs_exact(&fast, &exact);
    eprintln!("nefertiti fast vs exact: saliency relative L2 {rel:.3e}, |dH| {dh:.2e}");
    // Measured: relative L2 1.8e-2, |dH| 7.6e-4.
    assert!(rel > 1e-6, "aggregated scales differ from exact mode: {rel}");
    assert!(rel < 0.1, "{rel}");
    assert!(dh < 5e-3, "{dh}");
}

//! SIDM estimates against exact SIDM on QEM copies (SPEC §5.4: the estimator's error,
//! documented per shared mesh in docs/decisions/031-estimator.md):
//! `cargo run --release -p sidm-saliency --example estimator_accuracy -- MESH... [ratios=0.9,0.7,0.5,0.3,0.1]`
//! (threads from RAYON_NUM_THREADS).
//!
//! For each mesh and each ratio: the copy `sidm_qem::decimate(MESH, ratio)` (defaults),
//! then SIDM(MESH, copy) with both meshes in each mode (exact, single, estimate, fast;
//! eps and bins from the source, as `compare`), the time of the copy's saliency per mode
//! (median of `reps`, wall), and |SIDM_mode - SIDM_exact|.

use sidm_saliency::*;
use std::path::Path;
use std::time::Instant;

const MODES: [SaliencyMode; 4] =
    [SaliencyMode::Exact, SaliencyMode::Single, SaliencyMode::Estimate, SaliencyMode::Fast];

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Saliency of `m` in `mode` (eps from `diagonal`) and its median wall time over `reps`.
fn timed(m: &sidm_mesh::Mesh, mode: SaliencyMode, diagonal: Option<f64>, reps: usize) -> (Saliency, f64) {
    let opts = SaliencyOptions { mode, diagonal, ..Default::default() };
    let mut times = Vec::new();
    let mut out = None;
    for _ in 0..reps {
        let t = Instant::now();
        out = Some(saliency(&m.positions, &m.faces, &opts).expect("saliency"));
        times.push(t.elapsed().as_secs_f64());
    }
    (out.expect("reps >= 1"), median(times))
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let ratios: Vec<f64> = args
        .iter()
        .find_map(|a| a.strip_prefix("ratios="))
        .unwrap_or("0.9,0.7,0.5,0.3,0.1")
        .split(',')
        .map(|r| r.parse().expect("ratios=R,R,..."))
        .collect();
    let reps = args.iter().find_map(|a| a.strip_prefix("reps=")).map_or(1, |r| r.parse().expect("reps=N"));
    let meshes: Vec<&String> = args.iter().filter(|a| !a.contains('=')).collect();
    println!(
        "{} threads; modes {MODES:?}; times: the copy's saliency, median of {reps}",
        rayon::current_num_threads()
    );
    println!("mesh | ratio | faces | SIDM exact | |d| single | |d| estimate | |d| fast | t exact | t single | t estimate | t fast");
    for path in meshes {
        let source = sidm_io::load_mesh(Path::new(path)).expect("load").0;
        let name = Path::new(path).file_stem().and_then(|s| s.to_str()).unwrap_or("mesh");
        // The source in each mode: its entropy and diagonal.
        let src: Vec<(f64, f64, usize)> = MODES
            .iter()
            .map(|&mode| {
                let (s, _) = timed(&source, mode, None, 1);
                let bins = bin_count(s.used);
                (salient_entropy(&s.values, bins).expect("H_p"), s.diagonal, bins)
            })
            .collect();
        for &ratio in &ratios {
            let opts = sidm_qem::DecimateOptions { ratio, ..Default::default() };
            let copy = sidm_qem::decimate(&source, &opts).expect("decimate").mesh;
            let mut sidms = Vec::new();
            let mut times = Vec::new();
            for (k, &mode) in MODES.iter().enumerate() {
                let (h_p, diagonal, bins) = src[k];
                let (s, t) = timed(&copy, mode, Some(diagonal), reps);
                let h_q = salient_entropy(&s.values, bins).expect("H_q");
                sidms.push(sidm(h_p, h_q).expect("SIDM"));
                times.push(t);
            }
            let d = |k: usize| (sidms[k] - sidms[0]).abs();
            println!(
                "{name} | {ratio} | {} | {:.6} | {:.2e} | {:.2e} | {:.2e} | {:.3} | {:.3} | {:.3} | {:.3}",
                copy.faces.len(),
                sidms[0],
                d(1),
                d(2),
                d(3),
                times[0],
                times[1],
                times[2],
                times[3]
            );
        }
    }
}

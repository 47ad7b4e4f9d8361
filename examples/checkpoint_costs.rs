//! What one checkpoint costs by each way of measuring it, at the states of a budgeted run:
//! the incremental exact evaluator following the states in order, the estimate
//! (`ESTIMATE_MODE` from scratch on the compacted mesh, and an estimator following no
//! state), and the exact value from scratch; with the state's occupancy (`sidm::density`)
//! and the values. User CPU seconds of this process (run with `RAYON_NUM_THREADS=1` to
//! compare work, not overlap).
//!
//! ```text
//! RAYON_NUM_THREADS=1 cargo run --release --example checkpoint_costs -- MESH [FRACTION ...]
//! ```
//!
//! Fractions of the faces kept (default 0.95 0.9 0.85 0.8 0.75 0.7 0.6 0.5), decimated in
//! that order by one decimator.

use sidm::{CurvatureKind, DecimateOptions, Decimator, SidmEvaluator, TargetOnly, ESTIMATE_MODE};
use std::path::Path;

/// User CPU seconds of this process (Linux `/proc/self/stat`, 100 ticks per second).
fn user_cpu() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit_once(')').map(|(_, r)| r).unwrap_or("");
    after.split_whitespace().nth(11).and_then(|t| t.parse::<f64>().ok()).unwrap_or(f64::NAN) / 100.0
}

/// `f()` and the user CPU seconds it took.
fn timed<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t = user_cpu();
    let r = f();
    (r, user_cpu() - t)
}

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!("usage: checkpoint_costs MESH [FRACTION ...]");
        std::process::exit(2);
    };
    let mut fractions: Vec<f64> = args.map(|a| a.parse().expect("a fraction")).collect();
    if fractions.is_empty() {
        fractions = vec![0.95, 0.9, 0.85, 0.8, 0.75, 0.7, 0.6, 0.5];
    }
    let mesh = sidm_io::load_mesh(Path::new(&path)).expect("load").0;
    let faces = mesh.faces.len();
    let source = SidmEvaluator::new(&mesh, CurvatureKind::Taubin, None).expect("source saliency");
    let mut following = source.clone();
    let mut d = Decimator::new(&mesh, &DecimateOptions::default()).expect("decimator");
    println!("| kept | occupancy | incremental s (full?) | estimate, compacted s | estimate, unlinked s | exact s | SIDM exact | estimate |");
    println!("|---:|---:|---|---:|---:|---:|---:|---:|");
    for f in fractions {
        d.set_target((faces as f64 * f) as usize).expect("target");
        d.run(&mut TargetOnly);
        let occupancy = sidm::density::occupancy(&d, source.diagonal());
        let compacted = d.to_mesh();
        let (inc, t_inc) = timed(|| following.evaluate(&d).expect("incremental"));
        let (est, t_est) = timed(|| source.evaluate_mesh_in(&compacted, ESTIMATE_MODE).expect("estimate"));
        let (_, t_unlinked) = timed(|| source.estimator().evaluate(&d).expect("estimator"));
        let (exact, t_exact) = timed(|| source.evaluate_mesh(&compacted).expect("exact"));
        println!(
            "| {f} | {occupancy:.1} | {t_inc:.2} ({}) | {t_est:.2} | {t_unlinked:.2} | {t_exact:.2} | {:.5} | {:.5} |",
            if inc.full { "full" } else { "partial" },
            exact.sidm,
            est.sidm
        );
    }
}

//! Times the saliency stages and measures fast mode against exact mode:
//! `cargo run --release -p sidm-saliency --example saliency_time -- MESH [SIMPLIFIED] [fast|exact]`
//! (threads from RAYON_NUM_THREADS; `fast` or `exact` runs only that mode).

use sidm_saliency::*;
use std::time::Instant;

fn load(path: &str) -> sidm_mesh::Mesh {
    sidm_io::load_mesh(std::path::Path::new(path)).expect("load").0
}

fn run(mesh: &sidm_mesh::Mesh, mode: SaliencyMode, name: &str) -> Vec<f64> {
    let t = Instant::now();
    let c = mean_curvature(&mesh.positions, &mesh.faces, CurvatureKind::Taubin);
    let t_curv = t.elapsed();
    let eps = EPS_PER_DIAGONAL * used_diagonal(&mesh.positions, &c);
    let t = Instant::now();
    let sums = GaussianSums::compute_with(&mesh.positions, &c, eps, mode).unwrap();
    let t_sums = t.elapsed();
    let t = Instant::now();
    let s = suppression_step(&mesh.positions, &mesh.faces, &sums.gaussians());
    let t_sup = t.elapsed();
    println!(
        "{name}: {} vertices, {} threads, {mode:?}: curvature {:.3} s, sums {:.3} s, suppression {:.3} s",
        mesh.positions.len(),
        rayon::current_num_threads(),
        t_curv.as_secs_f64(),
        t_sums.as_secs_f64(),
        t_sup.as_secs_f64()
    );
    s
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let fast_only = args.iter().any(|a| a == "fast");
    let exact_only = args.iter().any(|a| a == "exact");
    let paths: Vec<&String> = args.iter().filter(|a| *a != "fast" && *a != "exact").collect();
    let mesh = load(paths[0]);
    if exact_only {
        run(&mesh, SaliencyMode::Exact, paths[0]);
        return;
    }
    let fast = run(&mesh, SaliencyMode::Fast, paths[0]);
    if fast_only {
        return;
    }
    let exact = run(&mesh, SaliencyMode::Exact, paths[0]);
    let (mut e2, mut n2) = (0.0, 0.0);
    for (a, b) in fast.iter().zip(&exact).filter(|(a, _)| a.is_finite()) {
        e2 += (a - b) * (a - b);
        n2 += b * b;
    }
    let n = exact.iter().filter(|x| x.is_finite()).count();
    let bins = bin_count(n);
    let (hf, he) = (salient_entropy(&fast, bins).unwrap(), salient_entropy(&exact, bins).unwrap());
    println!("saliency relative L2 {:.3e}, H exact {he:.6}, H fast {hf:.6}", (e2 / n2).sqrt());
    if let Some(other) = paths.get(1) {
        let o = load(other);
        let mut sidms = Vec::new();
        for mode in [SaliencyMode::Exact, SaliencyMode::Fast] {
            let t = Instant::now();
            let c = compare(
                (&mesh.positions, &mesh.faces),
                (&o.positions, &o.faces),
                &CompareOptions { mode, ..Default::default() },
            )
            .unwrap();
            println!("{mode:?} compare: {c:?} in {:.3} s", t.elapsed().as_secs_f64());
            sidms.push(c.sidm);
        }
        println!("|dSIDM| = {:.3e}", (sidms[0] - sidms[1]).abs());
    }
}

//! Times the saliency stages on one mesh: `cargo run --release -p sidm-saliency --example
//! saliency_time -- MESH [exact|fast]` (threads from RAYON_NUM_THREADS).

use sidm_saliency::*;
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().expect("usage: saliency_time MESH [exact|fast]");
    let mode = match args.next().as_deref() {
        Some("fast") => unimplemented!(),
        _ => SaliencyMode::Exact,
    };
    let (mesh, _) = sidm_io::load_mesh(std::path::Path::new(&path)).expect("load");
    let t = Instant::now();
    let c = mean_curvature(&mesh.positions, &mesh.faces, CurvatureKind::Taubin);
    let t_curv = t.elapsed();
    let eps = EPS_PER_DIAGONAL * used_diagonal(&mesh.positions, &c);
    let t = Instant::now();
    let sums = GaussianSums::compute(&mesh.positions, &c, eps).unwrap();
    let t_sums = t.elapsed();
    sidm_saliency::gaussian_sums::report();
    let t = Instant::now();
    let s = suppression_step(&mesh.positions, &mesh.faces, &sums.gaussians());
    let t_sup = t.elapsed();
    let h = salient_entropy(&s, bin_count(c.iter().filter(|x| x.is_finite()).count())).unwrap();
    println!(
        "{path}: {} vertices, {} threads, {mode:?}: curvature {:.3} s, sums {:.3} s, suppression {:.3} s, H = {h}",
        mesh.positions.len(),
        rayon::current_num_threads(),
        t_curv.as_secs_f64(),
        t_sums.as_secs_f64(),
        t_sup.as_secs_f64()
    );
}

// TEMPORARY probe (perf helper), delete before commit.
use sidm_qem::{DecimateOptions, Decimator};
use sidm_saliency::*;
use std::path::Path;
use std::time::Instant;
fn main() {
    for name in std::env::args().skip(1) {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/meshes").join(&name);
        let mesh = sidm_io::load_mesh(&p).unwrap().0;
        let f = mesh.faces.len();
        let mut d = Decimator::new(
            &mesh,
            &DecimateOptions { target_faces: Some(f * 70 / 100), ..Default::default() },
        )
        .unwrap();
        d.run(&mut sidm_qem::TargetOnly);
        let faces: Vec<[u32; 3]> = d.live_faces().collect();
        let pos0 = d.positions().to_vec();
        let c0 = mean_curvature(&pos0, &faces, CurvatureKind::Taubin);
        let eps = EPS_PER_DIAGONAL
            * used_diagonal(
                &mesh.positions,
                &mean_curvature(&mesh.positions, &mesh.faces, CurvatureKind::Taubin),
            );
        let state = GaussianSums::compute(&pos0, &c0, eps).unwrap();
        let mut next = d.clone();
        next.set_target(f * 69 / 100).unwrap();
        next.run(&mut sidm_qem::TargetOnly);
        for _ in 0..3 {
            let mut st = state.clone();
            let t = Instant::now();
            let faces1: Vec<[u32; 3]> = next.live_faces().collect();
            let pos1 = next.positions();
            let t_faces = t.elapsed().as_secs_f64() * 1e3;
            let t = Instant::now();
            let c1 = mean_curvature(pos1, &faces1, CurvatureKind::Taubin);
            let t_curv = t.elapsed().as_secs_f64() * 1e3;
            let t = Instant::now();
            let ch = st.changed(pos1, &c1);
            let t_ch = t.elapsed().as_secs_f64() * 1e3;
            let t = Instant::now();
            let kind = st.update(pos1, &c1, &ch).unwrap();
            let t_up = t.elapsed().as_secs_f64() * 1e3;
            let t = Instant::now();
            let g = st.gaussians();
            let t_g = t.elapsed().as_secs_f64() * 1e3;
            let t = Instant::now();
            let s = suppression_step(pos1, &faces1, &g);
            let t_s = t.elapsed().as_secs_f64() * 1e3;
            let t = Instant::now();
            let h = salient_entropy(&s, 300).unwrap();
            let t_h = t.elapsed().as_secs_f64() * 1e3;
            let t = Instant::now();
            let _full = GaussianSums::compute(pos1, &c1, eps).unwrap();
            let t_full = t.elapsed().as_secs_f64() * 1e3;
            println!("{name}: {kind:?} ms: faces {t_faces:.1} curv {t_curv:.1} changed {t_ch:.1} update {t_up:.1} gauss {t_g:.1} suppress {t_s:.1} entropy {t_h:.1} | full sums {t_full:.1} h {h:.3}");
        }
    }
}

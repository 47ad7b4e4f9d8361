// TEMPORARY probe (perf helper), delete before commit.
use sidm::{DecimateOptions, Decimator};
use sidm_saliency::{mean_curvature, CurvatureKind};
use std::path::Path;
fn main() {
    for name in std::env::args().skip(1) {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/meshes").join(&name);
        let mesh = sidm_io::load_mesh(&p).unwrap().0;
        let f = mesh.faces.len();
        let mut d = Decimator::new(&mesh, &DecimateOptions { target_faces: Some(f * 70 / 100), ..Default::default() }).unwrap();
        d.run(&mut sidm::TargetOnly);
        let faces: Vec<[u32; 3]> = d.live_faces().collect();
        let pos0 = d.positions().to_vec();
        let c0 = mean_curvature(&pos0, &faces, CurvatureKind::Taubin);
        let mut next = d.clone();
        next.set_target(f * 69 / 100).unwrap();
        next.run(&mut sidm::TargetOnly);
        let faces1: Vec<[u32; 3]> = next.live_faces().collect();
        let pos1 = next.positions();
        let c1 = mean_curvature(pos1, &faces1, CurvatureKind::Taubin);
        let used = c1.iter().filter(|c| c.is_finite()).count();
        let (mut moved, mut removed, mut recurved, mut tiny) = (0, 0, 0, 0);
        let cmax = c0.iter().filter(|c| c.is_finite()).fold(0.0f64, |m, c| m.max(c.abs()));
        for v in 0..pos1.len() {
            let mv = pos0[v] != pos1[v];
            if c1[v].is_nan() && c0[v].is_finite() { removed += 1; }
            else if mv { moved += 1; }
            else if c0[v].to_bits() != c1[v].to_bits() {
                recurved += 1;
                if (c0[v] - c1[v]).abs() < 1e-12 * cmax { tiny += 1; }
            }
        }
        println!("{name}: used {used} moved {moved} removed {removed} recurved {recurved} (tiny {tiny})");
    }
}

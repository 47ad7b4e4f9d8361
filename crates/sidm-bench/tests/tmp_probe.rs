use sidm_bench::corpus::{compact, load_source};
use sidm_bench::harness::{default_meshes_dir, run_tool, target_faces};
use sidm_bench::Tool;

#[test]
#[ignore]
fn probe() {
    let s = load_source(&default_meshes_dir(), "dragon").unwrap();
    let diag = s.mesh.diagonal();
    println!("source nm edges {}", sidm_bench::metrics::non_manifold_edges(&s.mesh));
    let out = compact(&run_tool(&s, Tool::Sidm, target_faces(s.mesh.faces.len(), 0.1), 1).unwrap().mesh);
    let mut flipped = Vec::new();
    for (i, f) in out.faces.iter().enumerate() {
        let one = sidm_mesh::Mesh::new(out.positions.clone(), vec![*f]);
        let _ = i;
        if sidm_spatial::flipped_faces(&s.mesh, &s.bvh, &one) == 1 {
            let [a, b, c] = f.map(|v| out.positions[v as usize]);
            let cen = [(a[0]+b[0]+c[0])/3.0,(a[1]+b[1]+c[1])/3.0,(a[2]+b[2]+c[2])/3.0];
            let h = s.bvh.closest_point(cen);
            let e = |p: [f64;3], q: [f64;3]| ((p[0]-q[0]).powi(2)+(p[1]-q[1]).powi(2)+(p[2]-q[2]).powi(2)).sqrt();
            let len = e(a,b).max(e(b,c)).max(e(c,a));
            // distance from each vertex to the source
            let dv: Vec<f64> = [a,b,c].iter().map(|p| s.bvh.closest_point(*p).distance_sq.sqrt()/diag).collect();
            flipped.push((h.distance_sq.sqrt() / diag, len / diag, dv));
        }
    }
    println!("{} flipped", flipped.len());
    for f in flipped.iter().take(40) { println!("{:.2e} edge {:.2e} verts {:.1e} {:.1e} {:.1e}", f.0, f.1, f.2[0], f.2[1], f.2[2]); }
}

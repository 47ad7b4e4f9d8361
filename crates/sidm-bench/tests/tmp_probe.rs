use sidm_bench::corpus::{compact, load_source};
use sidm_bench::harness::{default_meshes_dir, run_tool, target_faces};
use sidm_bench::Tool;

fn n(m: &sidm_mesh::Mesh, f: [u32; 3]) -> [f64; 3] {
    let [a, b, c] = f.map(|v| m.positions[v as usize]);
    let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let w = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 { a[0] * b[0] + a[1] * b[1] + a[2] * b[2] }

#[test]
#[ignore]
fn probe() {
    for (name, tool) in [("dragon", Tool::Sidm), ("nefertiti", Tool::Sidm)] {
    let s = load_source(&default_meshes_dir(), name).unwrap();
    let out = compact(&run_tool(&s, tool, target_faces(s.mesh.faces.len(), 0.1), 1).unwrap().mesh);
    let (mut flagged, mut local_agrees, mut src_fold) = (0, 0, 0);
    for f in &out.faces {
        let nf = n(&out, *f);
        if dot(nf, nf) == 0.0 { continue; }
        let [a, b, c] = f.map(|v| out.positions[v as usize]);
        let cen = [(a[0]+b[0]+c[0])/3.0,(a[1]+b[1]+c[1])/3.0,(a[2]+b[2]+c[2])/3.0];
        let h = s.bvh.closest_point(cen);
        let d = h.distance_sq.sqrt();
        let mut agrees = false;
        s.bvh.for_each_within(cen, d * (1.0 + 1e-9) + 1e-12 * s.mesh.diagonal(), |t, _| {
            if dot(nf, n(&s.mesh, s.mesh.faces[t as usize])) >= 0.0 { agrees = true; }
        });
        if agrees { continue; }
        flagged += 1;
        // local source normal: area-weighted over source faces within the face's longest edge
        let e = |p: [f64;3], q: [f64;3]| ((p[0]-q[0]).powi(2)+(p[1]-q[1]).powi(2)+(p[2]-q[2]).powi(2)).sqrt();
        let r = e(a,b).max(e(b,c)).max(e(c,a));
        let mut avg = [0.0; 3];
        s.bvh.for_each_within(cen, r, |t, _| { let m = n(&s.mesh, s.mesh.faces[t as usize]); for k in 0..3 { avg[k] += m[k]; } });
        if dot(avg, nf) > 0.0 { local_agrees += 1; }
        // is the closest source face itself folded w.r.t. the local average?
        if dot(avg, n(&s.mesh, s.mesh.faces[h.face as usize])) < 0.0 { src_fold += 1; }
    }
    println!("{name}: flagged {flagged}, of which local source normal (radius = longest edge) agrees with the output face: {local_agrees}, closest source face opposes its local average: {src_fold}");
    }
}

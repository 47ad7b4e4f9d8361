//! How far apart the normals of a vertex are where the source splits them: per vertex with
//! more than one normal value, the largest angle between two of them, as a histogram.
//!
//! ```text
//! cargo run --release -p sidm-bench --example normal_splits -- FILE...
//! ```

use anyhow::Result;

fn main() -> Result<()> {
    for file in std::env::args().skip(1) {
        let (mesh, _) = sidm_io::load_mesh(std::path::Path::new(&file))?;
        let Some(nw) = &mesh.normals else {
            println!("{file}: no normals");
            continue;
        };
        let mut per: Vec<Vec<[f64; 3]>> = vec![Vec::new(); mesh.positions.len()];
        for (f, t) in mesh.faces.iter().enumerate() {
            for (k, &v) in t.iter().enumerate() {
                let n = nw.corner(f, k);
                if !per[v as usize].contains(&n) {
                    per[v as usize].push(n);
                }
            }
        }
        let bins = [1.0, 5.0, 10.0, 20.0, 30.0, 45.0, 60.0, 90.0, 180.1];
        let mut hist = vec![0usize; bins.len()];
        let mut split = 0;
        for ns in &per {
            if ns.len() < 2 {
                continue;
            }
            split += 1;
            let mut worst: f64 = 0.0;
            for i in 0..ns.len() {
                for j in i + 1..ns.len() {
                    let (a, b) = (ns[i], ns[j]);
                    let la = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
                    let lb = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
                    let c = ((a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (la * lb)).clamp(-1.0, 1.0);
                    worst = worst.max(c.acos().to_degrees());
                }
            }
            let b = bins.iter().position(|&x| worst < x).unwrap_or(bins.len() - 1);
            hist[b] += 1;
        }
        println!(
            "{file}: {} vertices, {split} with split normals; largest angle below {bins:?}: {hist:?}",
            mesh.positions.len()
        );
    }
    Ok(())
}

//! Where a decimation's Hausdorff max is: the worst samples of both directions, and what
//! the output vertices near them were in the source (seam keys, border).
//!
//! ```text
//! cargo run --release -p sidm-bench --example worst_spot -- FILE RATIO [N]
//! ```

use anyhow::{bail, Result};
use sidm_bench::corpus::compact;
use sidm_mesh::{Mesh, Topology};
use sidm_qem::{decimate, DecimateOptions};
use sidm_spatial::{SurfaceSampler, TriangleBvh};

thread_local!(static FROM_FACE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) });

fn worst(from: &Mesh, to: &TriangleBvh, n: usize) -> Vec<(f64, [f64; 3], u32)> {
    let s = SurfaceSampler::new(&from.positions, &from.faces, 7).unwrap();
    let mut v: Vec<(f64, [f64; 3], u32)> = (0..n)
        .map(|i| {
            let (p, f) = s.point(i, n);
            let h = to.closest_point(p);
            (h.distance_sq.sqrt(), p, if FROM_FACE.with(|x| x.get()) { f } else { h.face })
        })
        .collect();
    v.sort_by(|a, b| b.0.total_cmp(&a.0));
    v.truncate(5);
    v
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (file, ratio) = match args.as_slice() {
        [f, r] => (f, r.parse::<f64>()?),
        _ => bail!("usage: worst_spot FILE RATIO"),
    };
    let (mesh, _) = sidm_io::load_mesh(std::path::Path::new(file))?;
    let geometry = compact(&mesh);
    let d = decimate(&mesh, &DecimateOptions { ratio, ..Default::default() })?;
    let out = compact(&d.mesh);
    let diag = geometry.diagonal();
    let (bs, bo) = (TriangleBvh::from_mesh(&geometry)?, TriangleBvh::from_mesh(&out)?);
    let k = sidm_bench::corpus::keys_per_vertex(&mesh, false);
    let border = Topology::new(&mesh).boundary_vertices(mesh.positions.len());
    let w1 = worst(&geometry, &bo, 300_000);
    FROM_FACE.with(|x| x.set(true));
    let w2 = worst(&out, &bs, 300_000);
    for (dir, w) in [("source->output", w1), ("output->source", w2)] {
        for (dist, p, face) in w {
            print!("{dir}: {:.3e} at {:?}", dist / diag, p.map(|x| (x * 1000.0).round() / 1000.0));
            {
                let t = d.mesh.faces[face as usize];
                let info: Vec<String> = t
                    .iter()
                    .map(|&v| {
                        let b = d.vertex_birth[v as usize] as usize;
                        let q = d.mesh.positions[v as usize];
                        let moved = ((0..3).map(|i| (q[i] - mesh.positions[b][i]).powi(2)).sum::<f64>())
                            .sqrt()
                            / diag;
                        let off = bs.closest_point(q).distance_sq.sqrt() / diag;
                        format!(
                            "v{b}(keys {}, border {}, moved {moved:.1e}, off {off:.1e})",
                            k[b],
                            u8::from(border[b])
                        )
                    })
                    .collect();
                print!(" output face {face} (birth {}): {}", d.face_birth[face as usize], info.join(" "));
            }
            println!();
        }
    }
    Ok(())
}

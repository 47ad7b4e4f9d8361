//! How the coincident positions of a mesh weld: per merged vertex, whether it is manifold
//! afterwards (one fan) and whether its copies were border vertices.
//!
//! ```text
//! cargo run --release -p sidm-bench --example weld_check -- FILE...
//! ```

use anyhow::Result;
use sidm_mesh::{weld_coincident, welded_geometry, Topology};

fn main() -> Result<()> {
    for file in std::env::args().skip(1) {
        let (mesh, _) = sidm_io::load_mesh(std::path::Path::new(&file))?;
        let before = Topology::new(&mesh);
        let border0 = before.boundary_vertices(mesh.positions.len());
        let mut faces = mesh.faces.clone();
        weld_coincident(&mesh.positions, &mut faces);
        let (welded, w) = welded_geometry(&mesh);
        let after = Topology::new(&welded);
        // Canonical vertices that absorbed another one.
        let mut canon = vec![false; mesh.positions.len()];
        let mut all_border = vec![true; mesh.positions.len()];
        for (t0, t1) in mesh.faces.iter().zip(&faces) {
            for k in 0..3 {
                if t0[k] != t1[k] {
                    canon[t1[k] as usize] = true;
                    all_border[t1[k] as usize] &= border0[t0[k] as usize] && border0[t1[k] as usize];
                }
            }
        }
        let merged: Vec<u32> = (0..mesh.positions.len() as u32).filter(|&v| canon[v as usize]).collect();
        let pinched = merged.iter().filter(|&&v| after.fan_count(&welded, v) > 1).count();
        let borders = merged.iter().filter(|&&v| all_border[v as usize]).count();
        println!(
            "{file}: {} merged into {} vertices ({} of them from border copies), {} dead faces; \
             after: {} pinched (several fans), non-manifold edges {} -> {}, border edges {} -> {}, components {} -> {}",
            w.merged_vertices,
            merged.len(),
            borders,
            w.dead_faces.len(),
            pinched,
            before.non_manifold_edge_count(),
            after.non_manifold_edge_count(),
            before.boundary_edge_count(),
            after.boundary_edge_count(),
            before.components().0,
            after.components().0
        );
    }
    Ok(())
}

//! Resource bound (issue 7; a benchmark, not a test): a procedural mesh of exactly
//! 10,000,000 triangles decimated to 1 %, printing the time of each phase. Measure the peak
//! memory around it:
//!
//! ```sh
//! cargo build --release --example ten_million
//! /usr/bin/time -v target/release/examples/ten_million [OUT.obj|.ply|.glb]
//! ```
//!
//! ```text
//! mesh  = torus(2500 x 2000 segments) = 10M faces, 5M vertices, its tube displaced by
//!         ripples (so the quadrics see curvature at several scales, no flat regions)
//! clean(mesh)                           # SPEC §1, what `sidm simplify` does on load
//! decimate(mesh, ratio 0.01)            # 100,000 faces
//! optionally write OUT                  # atomic, like the CLI
//! ```

use sidm::DecimateOptions;
use std::time::Instant;

/// A torus around the z axis with a rippled tube: `2 * nu * nv` faces.
fn rippled_torus(nu: u32, nv: u32) -> sidm_mesh::Mesh {
    let (major, minor) = (1.0, 0.35);
    let mut m = sidm_mesh::shapes::torus(major, minor, nu, nv);
    for p in &mut m.positions {
        let u = p[1].atan2(p[0]);
        let c = [major * u.cos(), major * u.sin(), 0.0];
        let d = [p[0] - c[0], p[1] - c[1], p[2]];
        let v = p[2].atan2((p[0] * p[0] + p[1] * p[1]).sqrt() - major); // angle around the tube
        let s =
            1.0 + 0.08 * (7.0 * u).sin() * (3.0 * v).cos() + 0.01 * (61.0 * u).sin() * (17.0 * v + 0.3).sin();
        *p = [c[0] + s * d[0], c[1] + s * d[1], s * d[2]];
    }
    m
}

fn main() {
    let out = std::env::args().nth(1);
    let t = Instant::now();
    let mesh = rippled_torus(2500, 2000);
    println!(
        "build: {} faces, {} vertices in {:.2} s",
        mesh.faces.len(),
        mesh.positions.len(),
        t.elapsed().as_secs_f64()
    );
    let t = Instant::now();
    let (mesh, report) = sidm_mesh::clean(mesh).expect("the procedural mesh is valid");
    println!(
        "clean: {:.2} s ({} dropped)",
        t.elapsed().as_secs_f64(),
        report.duplicate_faces + report.repeated_index_faces
    );
    let t = Instant::now();
    let opts = DecimateOptions { ratio: 0.01, ..Default::default() };
    let d = sidm::decimate(&mesh, &opts).expect("decimate");
    println!(
        "decimate to 1 %: {} -> {} faces ({} collapses, reached target: {}) in {:.2} s",
        mesh.faces.len(),
        d.mesh.faces.len(),
        d.stats.collapses,
        d.stats.reached_target,
        t.elapsed().as_secs_f64()
    );
    drop(mesh);
    if let Some(path) = out {
        let t = Instant::now();
        sidm_io::write_mesh(std::path::Path::new(&path), &d.mesh).expect("write");
        println!("write {path}: {:.2} s", t.elapsed().as_secs_f64());
    }
}

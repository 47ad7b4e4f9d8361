//! Decimate the shared meshes at a ratio and print counts, process CPU time, throughput
//! and the decimator's memory: `cargo run --release -p sidm-qem --example corpus -- 0.1
//! bunny igea dragon` (RAYON_NUM_THREADS=1 for single-thread numbers). With
//! `QEM_OUT_DIR=dir` the outputs are written there as OBJ (for an external error check);
//! `QEM_BOUNDARY_WEIGHT`, `QEM_PRESERVE_BOUNDARY`, `QEM_NORMAL_WEIGHT`, `QEM_ATTRIBUTE_WEIGHT`, `QEM_MAX_TURN`, `QEM_MIN_QUALITY`, `QEM_QUALITY_THRESHOLD`
//! override the options (for tuning); `QEM_NEAREST_FLIPS=1` also counts flips against the
//! nearest input face (brute force, small meshes); `QEM_ATTRIBUTES=1` decimates the mesh with
//! generated normals and a UV atlas (`common::with_generated_attributes`).

#[path = "../tests/common/mod.rs"]
mod common;

use sidm_qem::{DecimateOptions, Decimator, TargetOnly};

/// User + system CPU seconds of this process (all threads), from /proc.
fn cpu_seconds() -> f64 {
    let Ok(s) = std::fs::read_to_string("/proc/self/stat") else { return f64::NAN };
    let rest = &s[s.rfind(')').map_or(0, |i| i + 2)..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|x| x.parse::<f64>().ok()).unwrap_or(f64::NAN);
    (tick(11) + tick(12)) / 100.0
}

fn main() {
    let mut args = std::env::args().skip(1);
    let ratio: f64 = args.next().and_then(|r| r.parse().ok()).unwrap_or(0.1);
    let names: Vec<String> = args.collect();
    let names = if names.is_empty() { vec!["bunny".into(), "igea".into(), "dragon".into()] } else { names };
    for name in names {
        let Some(mesh) = common::shared_mesh(&format!("{name}.obj")) else { continue };
        let mesh = if std::env::var("QEM_ATTRIBUTES").is_ok() {
            common::with_generated_attributes(&mesh)
        } else {
            mesh
        };
        let env = |k: &str, d: f64| std::env::var(k).ok().and_then(|v| v.parse().ok()).unwrap_or(d);
        let base = DecimateOptions::default();
        let opts = DecimateOptions {
            ratio,
            boundary_weight: env("QEM_BOUNDARY_WEIGHT", base.boundary_weight),
            max_normal_turn_deg: env("QEM_MAX_TURN", base.max_normal_turn_deg),
            min_quality: env("QEM_MIN_QUALITY", base.min_quality),
            quality_threshold: env("QEM_QUALITY_THRESHOLD", base.quality_threshold),
            normal_weight: env("QEM_NORMAL_WEIGHT", base.normal_weight),
            attribute_weight: env("QEM_ATTRIBUTE_WEIGHT", base.attribute_weight),
            preserve_boundary: std::env::var("QEM_PRESERVE_BOUNDARY").is_ok(),
            ..base
        };
        let (c0, t0) = (cpu_seconds(), std::time::Instant::now());
        let mut d = Decimator::new(&mesh, &opts).unwrap();
        let (c1, t1) = (cpu_seconds(), std::time::Instant::now());
        d.run(&mut TargetOnly);
        let (c2, t2) = (cpu_seconds(), std::time::Instant::now());
        let out = d.to_decimated();
        let s = &out.stats;
        let mtri = |secs: f64| mesh.faces.len() as f64 / secs / 1e6;
        println!(
            "{name}: {} -> {} faces, {} flipped | cpu init {:.3}s collapse {:.3}s total {:.3}s = {:.2} M tri/s | wall {:.3}s = {:.2} M tri/s | mem {:.1} MB | pops {} rekeys {} rejections {:?} max_error {:.2e} {:?}",
            s.input_faces,
            s.output_faces,
            common::flipped_faces(&mesh, &out),
            c1 - c0,
            c2 - c1,
            c2 - c0,
            mtri(c2 - c0),
            (t2 - t0).as_secs_f64(),
            mtri((t2 - t0).as_secs_f64()),
            d.memory_bytes() as f64 / 1e6,
            s.pops,
            s.rekeys,
            s.rejections,
            s.max_error,
            s.reason,
        );
        let _ = t1;
        if std::env::var("QEM_NEAREST_FLIPS").is_ok() {
            println!(
                "  flipped vs nearest input face: {}",
                common::flipped_vs_nearest_face(&mesh, &out.mesh)
            );
            // Other tools' outputs of the same mesh, e.g. QEM_OTHER=/tmp/ml_NAME.obj.
            if let Ok(pattern) = std::env::var("QEM_OTHER") {
                if let Some(other) = common::obj_file(&pattern.replace("NAME", &name)) {
                    let f = common::flipped_vs_nearest_face(&mesh, &other);
                    println!("  {pattern}: {} faces, flipped vs nearest: {f}", other.faces.len());
                }
            }
        }
        if let Ok(dir) = std::env::var("QEM_OUT_DIR") {
            let mut text = String::new();
            for p in &out.mesh.positions {
                text += &format!("v {} {} {}\n", p[0], p[1], p[2]);
            }
            for f in &out.mesh.faces {
                text += &format!("f {} {} {}\n", f[0] + 1, f[1] + 1, f[2] + 1);
            }
            std::fs::write(format!("{dir}/{name}.obj"), text).unwrap();
        }
    }
}

//! Time the issue 8 benchmark case phase by phase: framing, scene build (BVH for the ray
//! caster, vertices and normals for the rasteriser), and the renders of `K` Fibonacci
//! views at `N`×`N` with the metric's options (interpolated normals), printed per phase as wall-clock seconds and as process CPU seconds (user +
//! system of all threads, from /proc/self/stat, 10 ms ticks; "n/a" off Linux). On a shared
//! machine the CPU seconds are the steadier number.
//!
//! ```text
//! cargo run --release -p sidm-render --example render_timing -- [MESH] [K] [N] [REPS] [raster|raycast]
//! ```
//!
//! Defaults: ../shared/meshes/dragon.obj, 24 views, 256 px, 1 repetition (with more, the
//! fastest repetition of each phase is printed), the rasteriser. MESH is read as the CLI
//! reads it (sidm-io: OBJ, PLY, glTF, STL). Measure CPU time around it with
//! `/usr/bin/time -f '%e s %U user'`; `RAYON_NUM_THREADS=1` for one thread.

use sidm_mesh::Mesh;
use sidm_render::*;
use std::time::Instant;

const DRAGON: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/meshes/dragon.obj");

fn load(path: &str) -> Result<Mesh, String> {
    sidm_io::load_mesh(std::path::Path::new(path)).map(|(m, _)| m).map_err(|e| format!("{path}: {e}"))
}

/// Process CPU time (user + system, all threads) in seconds, from /proc/self/stat.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split(' ').collect();
    let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args.first().map(String::as_str).unwrap_or(DRAGON);
    if !std::path::Path::new(path).exists() {
        eprintln!("skipping: {path} not found");
        return;
    }
    let parse = |i: usize, default: usize| args.get(i).map_or(Ok(default), |s| s.parse::<usize>());
    let renderer = match args.get(4).map(String::as_str) {
        None | Some("raster") => Some(Renderer::Raster),
        Some("raycast") => Some(Renderer::RayCast),
        Some(_) => None,
    };
    let (Ok(k), Ok(n), Ok(reps), Some(renderer)) = (parse(1, 24), parse(2, 256), parse(3, 1), renderer)
    else {
        eprintln!("usage: render_timing [MESH] [VIEWS] [PIXELS] [REPS] [raster|raycast]");
        std::process::exit(2);
    };
    let mesh = match load(path) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let d = ImageOptions::default();
    let opts = RenderOptions { width: n as u32, height: n as u32, renderer, ..d.render };
    let views = fibonacci_views(k);
    let stamp = || (Instant::now(), cpu_seconds());
    let phase = |a: &(Instant, Option<f64>), b: &(Instant, Option<f64>)| {
        ((b.0 - a.0).as_secs_f64(), a.1.zip(b.1).map(|(x, y)| y - x))
    };
    // Per phase (framing, scene, render, total): the fastest (wall, CPU) over the repetitions.
    let mut best = [(f64::INFINITY, None::<f64>); 4];
    let mut covered = 0;
    for _ in 0..reps.max(1) {
        let s0 = stamp();
        let framing = Framing::of(&mesh).expect("a cleaned mesh frames");
        let s1 = stamp();
        let (s2, images) = match renderer {
            Renderer::Raster => {
                let scene = RasterScene::new(&mesh, &framing, opts.normals).expect("a cleaned mesh builds");
                (stamp(), rasterize_views(&scene, &views, &opts).expect("valid options"))
            }
            Renderer::RayCast => {
                let scene = Scene::new(&mesh, &framing, opts.normals).expect("a cleaned mesh builds");
                (stamp(), render_views(&scene, &views, &opts).expect("valid options"))
            }
        };
        let s3 = stamp();
        covered = images.iter().map(ViewImages::covered_pixels).sum();
        let times = [phase(&s0, &s1), phase(&s1, &s2), phase(&s2, &s3), phase(&s0, &s3)];
        for (b, t) in best.iter_mut().zip(times) {
            b.0 = b.0.min(t.0);
            b.1 = match (b.1, t.1) {
                (Some(x), Some(y)) => Some(x.min(y)),
                (x, y) => x.or(y),
            };
        }
    }
    let show = |(wall, cpu): (f64, Option<f64>)| {
        let cpu = cpu.map_or("n/a".to_string(), |c| format!("{c:.2}"));
        format!("{wall:.3} s wall / {cpu} s CPU")
    };
    println!("{} faces, {k} views at {n} px, {covered} covered pixels", mesh.faces.len());
    println!("framing {}", show(best[0]));
    println!("scene   {}", show(best[1]));
    println!("render  {}", show(best[2]));
    println!("total   {}", show(best[3]));
}

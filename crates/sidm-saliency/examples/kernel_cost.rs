//! The cost of one (pair, sigma) evaluation of the exact Gaussian sums (SPEC §3):
//! `cargo run --release -p sidm-saliency --example kernel_cost -- MESH... [reps=N] [mode=exact|fast|single|estimate]`
//! (threads from RAYON_NUM_THREADS).
//!
//! For each mesh: curvature (Taubin) and eps as `saliency` computes them, then
//! `GaussianSums::compute_with` `reps` times. Prints the median wall and process CPU time
//! of the sums, the unordered pairs closer than the reach (24 eps, counted once by a plain
//! grid here, independently of the kernel) and the time per (pair, sigma) evaluation,
//! `time / (8 pairs)`: the figure FIELD-NOTES quotes for the AVX-512 kernel. The CPU model
//! and its SIMD flags come from `/proc/cpuinfo`.

use sidm_saliency::*;
use std::path::Path;
use std::time::Instant;

/// Process CPU seconds (user + system; Linux `/proc/self/stat`, 100 ticks per second).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit_once(')').map(|(_, r)| r).unwrap_or("");
    let field = |k: usize| after.split_whitespace().nth(k).and_then(|t| t.parse::<f64>().ok());
    match (field(11), field(12)) {
        (Some(u), Some(s)) => (u + s) / 100.0,
        _ => f64::NAN,
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The CPU model and the SIMD flags the kernels dispatch on.
fn cpu() -> String {
    let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let model = info
        .lines()
        .find_map(|l| l.strip_prefix("model name"))
        .map_or("?", |l| l.trim_start_matches([' ', '\t', ':']));
    let flags: Vec<&str> = info
        .lines()
        .find_map(|l| l.strip_prefix("flags"))
        .map(|l| l.split_whitespace().filter(|f| ["avx2", "fma", "avx512f"].contains(f)).collect())
        .unwrap_or_default();
    format!("{model} ({})", if flags.is_empty() { "no AVX2".to_string() } else { flags.join(" ") })
}

/// Unordered pairs of used vertices closer than `r` (strict), on a grid of side `r`.
fn pairs_within(positions: &[[f64; 3]], curvature: &[f64], r: f64) -> u64 {
    let used: Vec<[f64; 3]> =
        positions.iter().zip(curvature).filter(|(_, c)| c.is_finite()).map(|(p, _)| *p).collect();
    let key = |p: &[f64; 3]| p.map(|x| (x / r).floor() as i64);
    let mut cells: std::collections::HashMap<[i64; 3], Vec<usize>> = Default::default();
    for (i, p) in used.iter().enumerate() {
        cells.entry(key(p)).or_default().push(i);
    }
    let mut count = 0u64;
    for (i, p) in used.iter().enumerate() {
        let c = key(p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(list) = cells.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) else { continue };
                    for &j in list.iter().filter(|&&j| j > i) {
                        let q = used[j];
                        let d = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
                        count += u64::from(d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < r * r);
                    }
                }
            }
        }
    }
    count
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let reps = args.iter().find_map(|a| a.strip_prefix("reps=")).map_or(3, |r| r.parse().expect("reps=N"));
    let mode = match args.iter().find_map(|a| a.strip_prefix("mode=")).unwrap_or("exact") {
        "exact" => SaliencyMode::Exact,
        "fast" => SaliencyMode::Fast,
        "single" => SaliencyMode::Single,
        "estimate" => SaliencyMode::Estimate,
        m => panic!("mode={m}: exact, fast, single or estimate"),
    };
    let meshes: Vec<&String> = args.iter().filter(|a| !a.contains('=')).collect();
    if meshes.is_empty() {
        eprintln!("usage: kernel_cost MESH... [reps=N] [mode=exact|fast|single|estimate]");
        std::process::exit(2);
    }
    println!("{}; {} threads; {mode:?}", cpu(), rayon::current_num_threads());
    for path in meshes {
        let mesh = sidm_io::load_mesh(Path::new(path)).expect("load").0;
        let c = mean_curvature(&mesh.positions, &mesh.faces, CurvatureKind::Taubin);
        let eps = EPS_PER_DIAGONAL * used_diagonal(&mesh.positions, &c);
        let pairs = pairs_within(&mesh.positions, &c, 24.0 * eps);
        let (mut walls, mut cpus) = (Vec::new(), Vec::new());
        for _ in 0..reps {
            let (t, u) = (Instant::now(), cpu_seconds());
            let sums = GaussianSums::compute_with(&mesh.positions, &c, eps, mode).expect("sums");
            walls.push(t.elapsed().as_secs_f64());
            cpus.push(cpu_seconds() - u);
            std::hint::black_box(sums);
        }
        let (wall, cpu) = (median(walls), median(cpus));
        let evals = 8.0 * pairs as f64;
        let name = Path::new(path).file_stem().and_then(|s| s.to_str()).unwrap_or("mesh");
        println!(
            "{name}: {} used vertices, {pairs} pairs within 24 eps ({:.0} per vertex); sums median of {reps}: \
             {wall:.3} s wall, {cpu:.3} s CPU; {:.3} ns wall, {:.3} ns CPU per (pair, sigma)",
            c.iter().filter(|x| x.is_finite()).count(),
            2.0 * pairs as f64 / c.iter().filter(|x| x.is_finite()).count() as f64,
            wall / evals * 1e9,
            cpu / evals * 1e9,
        );
    }
}

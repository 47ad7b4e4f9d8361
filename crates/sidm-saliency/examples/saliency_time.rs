//! Times the saliency stages and measures fast mode against exact mode:
//! `cargo run --release -p sidm-saliency --example saliency_time -- MESH [OTHER] [fast|exact] [reps=N]`
//! (threads from RAYON_NUM_THREADS; `fast` or `exact` times only that mode).
//!
//! Without OTHER the "other" mesh is `sidm_qem::decimate` of MESH to 10 % of its faces
//! (cached as `$TMPDIR/sidm-saliency-time/NAME-qem10.obj`, outside the repository).
//! Prints per mode the median wall and user-CPU time of `saliency` over `reps` runs
//! (curvature + sums + suppression) and the load average after them, then saliency
//! relative L2 of fast against exact over the used vertices, |ΔH_source| and
//! |ΔSIDM(MESH, OTHER)| with both meshes in each mode. `cache` keeps the exact results in
//! `$TMPDIR/sidm-saliency-time` (keyed by the mesh names).

use sidm_saliency::*;
use std::path::{Path, PathBuf};
use std::time::Instant;

fn load(path: &Path) -> sidm_mesh::Mesh {
    sidm_io::load_mesh(path).expect("load").0
}

/// User CPU seconds of this process (Linux `/proc/self/stat`, 100 ticks per second).
fn user_cpu() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit_once(')').map(|(_, r)| r).unwrap_or("");
    // Fields after the command name: state is field 3, utime field 14.
    after.split_whitespace().nth(11).and_then(|t| t.parse::<f64>().ok()).unwrap_or(f64::NAN) / 100.0
}

/// The 1-minute load average (Linux `/proc/loadavg`): other processes on the machine.
fn load_average() -> String {
    let text = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    text.split_whitespace().next().unwrap_or("?").to_string()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The 10 % QEM copy of `path`, decimated once and cached.
fn other_mesh(path: &Path, mesh: &sidm_mesh::Mesh) -> sidm_mesh::Mesh {
    let dir = std::env::temp_dir().join("sidm-saliency-time");
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("mesh");
    let cached: PathBuf = dir.join(format!("{stem}-qem10.obj"));
    if cached.exists() {
        return load(&cached);
    }
    let opts = sidm_qem::DecimateOptions { ratio: 0.1, ..Default::default() };
    let out = sidm_qem::decimate(mesh, &opts).expect("decimate").mesh;
    std::fs::create_dir_all(&dir).expect("cache dir");
    sidm_io::write_mesh(&cached, &out).expect("write cache");
    out
}

/// Exact saliency values cached by `cache` (outside the repository).
fn cached_exact(key: &str, compute: impl FnOnce() -> Vec<f64>) -> Vec<f64> {
    let path = std::env::temp_dir().join("sidm-saliency-time").join(format!("{key}-exact.bin"));
    if let Ok(bytes) = std::fs::read(&path) {
        return bytes.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().unwrap())).collect();
    }
    let v = compute();
    let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
    std::fs::create_dir_all(path.parent().unwrap()).expect("cache dir");
    std::fs::write(&path, bytes).expect("write cache");
    v
}

fn run(
    mesh: &sidm_mesh::Mesh,
    mode: SaliencyMode,
    diagonal: Option<f64>,
    reps: usize,
    name: &str,
) -> Saliency {
    let opts = SaliencyOptions { mode, diagonal, ..Default::default() };
    let (mut walls, mut users) = (Vec::new(), Vec::new());
    let mut out = None;
    for _ in 0..reps {
        let (t, u) = (Instant::now(), user_cpu());
        out = Some(saliency(&mesh.positions, &mesh.faces, &opts).expect("saliency"));
        walls.push(t.elapsed().as_secs_f64());
        users.push(user_cpu() - u);
    }
    println!(
        "{name}: {} vertices, {} threads, {mode:?}: saliency median {:.3} s wall, {:.2} s user ({reps} runs, load {})",
        mesh.positions.len(),
        rayon::current_num_threads(),
        median(walls),
        median(users),
        load_average(),
    );
    out.expect("reps >= 1")
}

/// Per scale: relative L2 of fast against exact of G(v, sigma) - mean G, and of the
/// denominators, with the time of each mode's sums.
fn scale_errors(mesh: &sidm_mesh::Mesh) {
    let c = mean_curvature(&mesh.positions, &mesh.faces, CurvatureKind::Taubin);
    let eps = EPS_PER_DIAGONAL * used_diagonal(&mesh.positions, &c);
    let mut all = Vec::new();
    for mode in [SaliencyMode::Exact, SaliencyMode::Fast] {
        let (t, u) = (Instant::now(), user_cpu());
        let sums = GaussianSums::compute_with(&mesh.positions, &c, eps, mode).unwrap();
        println!("{mode:?} sums {:.3} s wall {:.2} s user", t.elapsed().as_secs_f64(), user_cpu() - u);
        all.push(sums);
    }
    let used: Vec<usize> = (0..c.len()).filter(|&v| c[v].is_finite()).collect();
    let (ge, gf) = (all[0].gaussians(), all[1].gaussians());
    for s in 0..8 {
        let mean = used.iter().map(|&v| ge[v][s]).sum::<f64>() / used.len() as f64;
        let (mut e2, mut n2, mut d2, mut dn2) = (0.0, 0.0, 0.0, 0.0);
        for &v in &used {
            e2 += (gf[v][s] - ge[v][s]).powi(2);
            n2 += (ge[v][s] - mean).powi(2);
            let (de, df) = (all[0].sums(v)[8 + s], all[1].sums(v)[8 + s]);
            d2 += (df - de).powi(2);
            dn2 += de * de;
        }
        println!(
            "sigma {:>2} eps: G rel L2 (about its mean) {:.3e}, den rel L2 {:.3e}",
            SIGMA_MULTIPLES[s],
            (e2 / n2).sqrt(),
            (d2 / dn2).sqrt()
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let flag = |f: &str| args.iter().any(|a| a == f);
    let (fast_only, exact_only, cache) = (flag("fast"), flag("exact"), flag("cache"));
    let reps = args.iter().find_map(|a| a.strip_prefix("reps=")).map_or(1, |r| r.parse().expect("reps=N"));
    let paths: Vec<&String> = args
        .iter()
        .filter(|a| !["fast", "exact", "cache", "scales"].contains(&a.as_str()) && !a.starts_with("reps="))
        .collect();
    let Some(first) = paths.first() else {
        eprintln!("usage: saliency_time MESH [OTHER] [fast|exact] [cache] [reps=N]");
        std::process::exit(2);
    };
    let path = Path::new(first.as_str());
    let mesh = load(path);
    if exact_only || fast_only {
        let mode = if exact_only { SaliencyMode::Exact } else { SaliencyMode::Fast };
        run(&mesh, mode, None, reps, first);
        return;
    }
    if flag("scales") {
        scale_errors(&mesh);
        return;
    }
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("mesh").to_string();
    let fast = run(&mesh, SaliencyMode::Fast, None, reps, first);
    let exact_values = if cache {
        cached_exact(&stem, || run(&mesh, SaliencyMode::Exact, None, reps, first).values)
    } else {
        run(&mesh, SaliencyMode::Exact, None, reps, first).values
    };
    let (mut e2, mut n2) = (0.0, 0.0);
    for (a, b) in fast.values.iter().zip(&exact_values).filter(|(a, _)| a.is_finite()) {
        e2 += (a - b) * (a - b);
        n2 += b * b;
    }
    let bins = bin_count(fast.used);
    let he = salient_entropy(&exact_values, bins).unwrap();
    let hf = salient_entropy(&fast.values, bins).unwrap();
    println!(
        "saliency relative L2 {:.3e}, H exact {he:.6}, H fast {hf:.6}, |dH_source| {:.2e}",
        (e2 / n2).sqrt(),
        (he - hf).abs()
    );
    let (other, other_key) = match paths.get(1) {
        Some(p) => {
            let p = Path::new(p.as_str());
            let name = p.file_stem().and_then(|s| s.to_str()).unwrap_or("other");
            (load(p), format!("{stem}-vs-{name}"))
        }
        None => (other_mesh(path, &mesh), format!("{stem}-qem10")),
    };
    let diag = Some(fast.diagonal);
    let oname = format!("{stem}-other");
    let other_fast = run(&other, SaliencyMode::Fast, diag, 1, &oname).values;
    let other_exact = if cache {
        cached_exact(&other_key, || run(&other, SaliencyMode::Exact, diag, 1, &oname).values)
    } else {
        run(&other, SaliencyMode::Exact, diag, 1, &oname).values
    };
    let (hqe, hqf) =
        (salient_entropy(&other_exact, bins).unwrap(), salient_entropy(&other_fast, bins).unwrap());
    let (se, sf) = (sidm(he, hqe).unwrap(), sidm(hf, hqf).unwrap());
    println!(
        "bins {bins}: H_other exact {hqe:.6} fast {hqf:.6}; SIDM exact {se:.6} fast {sf:.6}; |dSIDM| = {:.3e}",
        (se - sf).abs()
    );
}

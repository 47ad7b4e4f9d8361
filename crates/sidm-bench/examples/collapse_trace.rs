//! Where a decimation's collapse errors grow: the error of every collapse of a run with
//! the file's attributes and of one on its geometry alone, side by side at the same face
//! counts, and the largest collapses of the first run with what their endpoints were in
//! the source.
//!
//! ```text
//! cargo run --release -p sidm-bench --example collapse_trace -- FILE RATIO [TOP]
//! ```

use anyhow::{bail, Context, Result};
use sidm_bench::corpus::compact;
use sidm_mesh::{Mesh, Topology};
use sidm_qem::{CollapseEvent, Control, DecimateOptions, Decimator, StopRule};
use std::collections::HashMap;

#[derive(Default)]
struct Trace(Vec<CollapseEvent>);

impl StopRule for Trace {
    fn after_collapse(&mut self, e: &CollapseEvent) -> Control {
        self.0.push(*e);
        Control::Continue
    }
}

fn run(mesh: &Mesh, ratio: f64) -> Result<(Vec<CollapseEvent>, sidm_qem::DecimateStats, Mesh)> {
    let env = |k: &str, d: f64| std::env::var(k).ok().and_then(|v| v.parse().ok()).unwrap_or(d);
    let base = DecimateOptions::default();
    let opts = DecimateOptions {
        ratio,
        max_normal_turn_deg: env("QEM_MAX_TURN", base.max_normal_turn_deg),
        attribute_max_normal_turn_deg: env("QEM_MAX_TURN", base.attribute_max_normal_turn_deg),
        attribute_weight: env("QEM_ATTRIBUTE_WEIGHT", base.attribute_weight),
        ..base
    };
    let mut d = Decimator::new(mesh, &opts)?;
    let mut t = Trace::default();
    d.run(&mut t);
    Ok((t.0, d.stats().clone(), d.to_mesh()))
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (file, ratio, top) = match args.as_slice() {
        [f, r] => (f, r.parse::<f64>()?, 20),
        [f, r, t] => (f, r.parse::<f64>()?, t.parse::<usize>()?),
        _ => bail!("usage: collapse_trace FILE RATIO [TOP]"),
    };
    let (mut mesh, _) = sidm_io::load_mesh(std::path::Path::new(file)).context("loading")?;
    if std::env::var("STRIP_NORMALS").is_ok() {
        mesh.normals = None;
    }
    if std::env::var("STRIP_UV").is_ok() {
        mesh.uv = None;
    }
    if std::env::var("STRIP_MATERIALS").is_ok() {
        mesh.materials = None;
    }
    let geometry = compact(&mesh);
    let (ta, sa, ma) = run(&mesh, ratio)?;
    let (tg, sg, mg) = run(&geometry, ratio)?;
    let eo = sidm_spatial::ErrorOptions { min_samples: 200_000, ..Default::default() };
    for (name, m) in [("attributes", &ma), ("geometry", &mg)] {
        let e = sidm_spatial::two_sided_error(&geometry, &compact(m), &eo)?;
        println!(
            "{name}: {} faces, RMS {:.3e}, Hausdorff max {:.3e}",
            m.faces.len(),
            e.hausdorff_rms,
            e.hausdorff_max
        );
    }
    println!("attributes: {} collapses, reason {:?}, rejections {:?}", ta.len(), sa.reason, sa.rejections);
    println!("geometry:   {} collapses, reason {:?}, rejections {:?}", tg.len(), sg.reason, sg.rejections);
    let nf = mesh.faces.len();
    let at = |t: &[CollapseEvent], faces: usize| {
        let upto: Vec<f64> = t.iter().take_while(|e| e.faces >= faces).map(|e| e.error).collect();
        let max = upto.iter().copied().fold(0.0, f64::max);
        (upto.last().copied().unwrap_or(0.0), max)
    };
    println!("{:>6} {:>10} {:>10} {:>10} {:>10}", "faces", "attr last", "attr max", "geom last", "geom max");
    for p in [0.9, 0.8, 0.7, 0.6, 0.5, 0.45, 0.4, 0.35, 0.3, 0.25, 0.2, 0.15, 0.1] {
        let f = (p * nf as f64) as usize;
        let (a, am) = at(&ta, f);
        let (g, gm) = at(&tg, f);
        println!("{f:>6} {a:>10.2e} {am:>10.2e} {g:>10.2e} {gm:>10.2e}");
    }
    let k = sidm_bench::corpus::keys_per_vertex(&mesh, true);
    let mut hist = [0usize; 4];
    for &n in &k {
        hist[n.min(3)] += 1;
    }
    println!("vertices by key count (0, 1, 2, 3+): {hist:?}");
    let topo = Topology::new(&mesh);
    let (ncomp, comp) = topo.components();
    let mut comp_faces: HashMap<u32, usize> = HashMap::new();
    for &c in comp.iter() {
        *comp_faces.entry(c).or_default() += 1;
    }
    println!("{ncomp} components");
    let vcomp = |v: u32| {
        let f = mesh.faces.iter().position(|t| t.contains(&v)).unwrap();
        comp[f]
    };
    let border = topo.boundary_vertices(mesh.positions.len());
    let mut idx: Vec<usize> = (0..ta.len()).collect();
    idx.sort_by(|&a, &b| ta[b].error.total_cmp(&ta[a].error));
    let diag = mesh.diagonal();
    println!(
        "{:>6} {:>6} {:>9} {:>7}/{:<7} {:>5}/{:<5} {:>3}/{:<3} {:>6} {:>8} {:>8}",
        "index", "faces", "error", "kept", "removed", "keysk", "keysr", "bk", "br", "comp", "edge", "moved"
    );
    for &i in idx.iter().take(top) {
        let e = &ta[i];
        let (kv, rv) = (e.record.kept, e.record.removed);
        let p = |v: u32| mesh.positions[v as usize];
        let d = |a: [f64; 3], b: [f64; 3]| {
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt() / diag
        };
        let c = vcomp(kv);
        println!(
            "{:>6} {:>6} {:>9.2e} {:>7}/{:<7} {:>5}/{:<5} {:>3}/{:<3} {:>6} {:>8.2e} {:>8.2e}",
            e.index,
            e.faces,
            e.error,
            kv,
            rv,
            k[kv as usize],
            k[rv as usize],
            u8::from(border[kv as usize]),
            u8::from(border[rv as usize]),
            comp_faces[&c],
            d(p(kv), p(rv)),
            d(p(kv), e.record.position),
        );
    }
    Ok(())
}

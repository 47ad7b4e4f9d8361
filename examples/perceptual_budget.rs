//! Simplify to a perceptual budget with the library API and print the SIDM curve.
//!
//! ```sh
//! cargo run --release --example perceptual_budget               # the built-in demo mesh
//! cargo run --release --example perceptual_budget -- bunny.obj 0.03
//! ```

use sidm::{simplify_to_budget, BudgetOptions, CheckpointKind, DecimateOptions, DEFAULT_FLOOR_RATIO};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mesh = match args.first() {
        Some(path) => sidm_io::load_mesh(std::path::Path::new(path))?.0,
        None => sidm_mesh::clean(sidm::shapes::demo())?.0,
    };
    let budget: f64 = args.get(1).map(|b| b.parse()).transpose()?.unwrap_or(0.05);
    let floor = DecimateOptions { ratio: DEFAULT_FLOOR_RATIO, ..Default::default() };
    let opts = BudgetOptions { budget: Some(budget), ..Default::default() };

    println!("{:>10} {:>8} {:>10} {:>9}  kind", "faces", "removed", "SIDM", "H_q");
    let r = simplify_to_budget(&mesh, &floor, &opts, &mut |c| {
        println!(
            "{:>10} {:>7.1}% {:>10.5} {:>9.4}  {:?}{}",
            c.faces,
            100.0 * c.removed,
            c.sidm.unwrap_or(f64::NAN),
            c.h_q.unwrap_or(f64::NAN),
            c.kind,
            if c.passed { "" } else { "  (over budget)" }
        );
    })?;
    for c in r.bisection.iter().filter(|c| c.kind == CheckpointKind::Bisection) {
        let (s, h) = (c.sidm.unwrap_or(f64::NAN), c.h_q.unwrap_or(f64::NAN));
        println!("{:>10} {:>7.1}% {:>10.5} {:>9.4}  bisection", c.faces, 100.0 * c.removed, s, h);
    }
    println!(
        "\n{} -> {} faces, SIDM {:.5} <= {budget} (H_p {:.4}, {} bins), stop: {:?}",
        mesh.faces.len(),
        r.mesh.faces.len(),
        r.sidm.unwrap_or(f64::NAN),
        r.h_source.unwrap_or(f64::NAN),
        r.bins.unwrap_or(0),
        r.stop
    );
    println!(
        "time: init {:.0} ms, collapse {:.0} ms, saliency {:.0} ms, bisection {:.0} ms, verify {:.0} ms",
        r.times.init, r.times.collapse, r.times.saliency, r.times.bisection, r.times.verify
    );
    Ok(())
}

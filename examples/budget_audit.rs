//! The estimator of SPEC §5.4 along the search, audited: every mesh runs the budget loop
//! twice, with estimates audited (each estimated state also measured exactly from scratch,
//! deciding nothing) and with every value exact, and prints per mesh the largest
//! |estimate − exact| along the search and whether both loops chose the same output.
//!
//! ```text
//! cargo run --release --example budget_audit -- [--budget B] [--max-error E] [MESH ...]
//! ```
//!
//! Without meshes: the nine shared meshes (`../shared/meshes`). `--max-error E` audits the
//! error bound as a stop rule instead (`--budget` is then ignored). Prints a markdown table
//! (the rows of `docs/decisions/070-estimates-in-the-loop.md` and `benches/RESULTS.md`).

use sidm::{simplify_to_budget, BudgetOptions, BudgetResult, Checkpoint, DecimateOptions, Estimates};
use std::path::{Path, PathBuf};
use std::time::Instant;

const MESHES: [&str; 9] = [
    "spot.obj",
    "fandisk.obj",
    "human_neutral.obj",
    "mountain.obj",
    "bunny.obj",
    "nefertiti.obj",
    "sheen_cloth.obj",
    "igea.obj",
    "dragon.obj",
];

fn main() {
    let mut args = std::env::args().skip(1);
    let (mut budget, mut max_error, mut meshes) = (0.05, None, Vec::new());
    while let Some(a) = args.next() {
        match a.as_str() {
            "--budget" => budget = args.next().and_then(|v| v.parse().ok()).expect("--budget B"),
            "--max-error" => max_error = args.next().and_then(|v| v.parse().ok()),
            _ => meshes.push(PathBuf::from(a)),
        }
    }
    if meshes.is_empty() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/meshes");
        if !dir.exists() {
            eprintln!("skipping: {} is absent", dir.display());
            return;
        }
        meshes = MESHES.iter().map(|m| dir.join(m)).collect();
    }
    let what = match max_error {
        Some(e) => format!("--max-error {e}"),
        None => format!("--budget {budget}"),
    };
    println!("| mesh ({what}) | states estimated | max \\|est − exact\\| | at faces | wrong verdicts | output (estimated loop) | output (exact loop) | same | time est / exact |");
    println!("|---|---:|---:|---:|---:|---|---|---|---|");
    for path in &meshes {
        let mesh = sidm_io::load_mesh(path).expect("load").0;
        let opts = match max_error {
            Some(e) => BudgetOptions { budget: None, max_error: Some(e), ..Default::default() },
            None => BudgetOptions { budget: Some(budget), ..Default::default() },
        };
        let floor = DecimateOptions { ratio: sidm::DEFAULT_FLOOR_RATIO, ..Default::default() };
        let run = |estimates| {
            let t = Instant::now();
            let o = BudgetOptions { estimates, ..opts.clone() };
            let r = simplify_to_budget(&mesh, &floor, &o, &mut |_| {}).expect("budget loop");
            (r, t.elapsed().as_secs_f64())
        };
        let (audited, t_audit) = run(Estimates::Audit);
        let (exact, t_exact) = run(Estimates::Off);
        let (on, t_on) = run(Estimates::On);
        assert_eq!(on.mesh, audited.mesh, "the audit changes no verdict");
        row(path, &audited, &on, &exact, max_error.is_some(), (t_on, t_exact));
        eprintln!("{}: audited in {t_audit:.1} s", path.display());
    }
}

/// The value audited: SIDM, or the Hausdorff max for the stop rule.
fn value(c: &Checkpoint, geometric: bool) -> Option<f64> {
    if geometric {
        c.hausdorff_max
    } else {
        c.sidm
    }
}

fn row(
    path: &Path,
    audited: &BudgetResult,
    on: &BudgetResult,
    exact: &BudgetResult,
    geometric: bool,
    t: (f64, f64),
) {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let all = || audited.checkpoints.iter().chain(&audited.bisection);
    let (mut n, mut wrong, mut worst) = (0, 0, (0.0f64, 0usize));
    for c in all() {
        // An estimate, beside its exact value (audited), or re-measured at the boundary.
        if !c.estimated && c.estimate.is_none() {
            continue;
        }
        let pair = match (c.exact, c.estimate) {
            (Some(x), _) => value(c, geometric)
                .zip(if geometric { x.hausdorff_max } else { x.sidm })
                .map(|p| (p, c.passed != x.passed)),
            (None, Some(e)) => (if geometric { e.hausdorff_max } else { e.sidm })
                .zip(value(c, geometric))
                .map(|p| (p, c.passed != e.passed)),
            _ => None,
        };
        if let Some(((est, ex), disagree)) = pair {
            n += 1;
            wrong += usize::from(disagree);
            if est.is_finite() && ex.is_finite() && (est - ex).abs() > worst.0 {
                worst = ((est - ex).abs(), c.faces);
            }
        }
    }
    let out = |r: &BudgetResult| {
        let v = if geometric { r.hausdorff_max } else { r.sidm };
        format!("{} faces, {:.5}", r.mesh.faces.len(), v.unwrap_or(f64::NAN))
    };
    let same = if on.mesh == exact.mesh {
        "yes".to_string()
    } else {
        format!("no ({:+} faces)", on.mesh.faces.len() as i64 - exact.mesh.faces.len() as i64)
    };
    println!(
        "| {name} | {n} | {:.2e} | {} | {wrong} | {} | {} | {same} | {:.2} / {:.2} s |",
        worst.0,
        worst.1,
        out(on),
        out(exact),
        t.0,
        t.1
    );
}

//! Issue 3: sidm against MeshLab on bunny and fandisk at 10 %, with the error computed
//! by sidm-spatial and cross-checked once against MeshLab's own Hausdorff filter.
//!
//! Needs `python3` with pymeshlab: without it the tests skip with a message, unless the
//! `CI` environment variable is set (CI installs pymeshlab, so there it is a failure).

use sidm_bench::corpus::{load_source, Source};
use sidm_bench::harness::{default_meshes_dir, run_tool, target_faces};
use sidm_bench::meshlab::{self, Job};
use sidm_bench::metrics::measure;
use sidm_bench::Tool;
use sidm_spatial::{two_sided_error, ErrorOptions};

const PYTHON: &str = "python3";

/// True when pymeshlab is usable; panics on CI when it is not.
fn pymeshlab_or_skip(test: &str) -> bool {
    if meshlab::available(PYTHON) {
        return true;
    }
    if std::env::var_os("CI").is_some() {
        panic!("{test}: `{PYTHON} -c \"import pymeshlab\"` failed, and CI must have pymeshlab");
    }
    eprintln!("{test}: skipped, pymeshlab is not importable by {PYTHON}");
    false
}

fn source_or_skip(test: &str, name: &str) -> Option<Source> {
    let dir = default_meshes_dir();
    if !dir.join(format!("{name}.obj")).exists() {
        eprintln!("{test}: skipped, {}/{name}.obj is absent", dir.display());
        return None;
    }
    Some(load_source(&dir, name).expect("loading a shared mesh"))
}

#[test]
fn issue_3_sidm_beats_meshlab_at_10_percent() {
    let test = "issue_3_sidm_beats_meshlab_at_10_percent";
    if !pymeshlab_or_skip(test) {
        return;
    }
    let opts = ErrorOptions::default();
    let mut failures = Vec::new();
    for name in ["bunny", "fandisk"] {
        let Some(source) = source_or_skip(test, name) else { continue };
        let target = target_faces(source.mesh.faces.len(), 0.1);
        let jobs: Vec<Job> = [Tool::MeshlabDefault, Tool::MeshlabBest]
            .into_iter()
            .map(|tool| Job { tool, target_faces: target, reps: 1 })
            .collect();
        let (outs, _) = meshlab::decimate(PYTHON, &source.mesh, &jobs).unwrap();
        let meshlab_rms = outs
            .iter()
            .map(|o| measure(&source, &o.mesh, &opts).unwrap().error.hausdorff_rms)
            .fold(f64::INFINITY, f64::min);
        let sidm = run_tool(&source, Tool::Sidm, target, 1).unwrap();
        let m = measure(&source, &sidm.mesh, &opts).unwrap();
        eprintln!(
            "{name} @10%: sidm RMS {:.3e} (max {:.3e}, {} flipped, {} non-manifold edges), \
             MeshLab best RMS {meshlab_rms:.3e}",
            m.error.hausdorff_rms, m.error.hausdorff_max, m.flipped_faces, m.non_manifold_edges
        );
        if m.error.hausdorff_rms > meshlab_rms {
            failures.push(format!(
                "{name}: sidm RMS {:.4e} > MeshLab's best {meshlab_rms:.4e}",
                m.error.hausdorff_rms
            ));
        }
        if m.flipped_faces != 0 {
            failures.push(format!("{name}: sidm has {} flipped faces", m.flipped_faces));
        }
        if m.non_manifold_edges != 0 {
            failures.push(format!("{name}: sidm has {} non-manifold edges", m.non_manifold_edges));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("; "));
}

#[test]
fn bvh_error_agrees_with_meshlab_hausdorff() {
    let test = "bvh_error_agrees_with_meshlab_hausdorff";
    if !pymeshlab_or_skip(test) {
        return;
    }
    let Some(source) = source_or_skip(test, "fandisk") else { return };
    // A decimated mesh with visible error: meshoptimizer at 10 % (no Python needed for it).
    let out = run_tool(&source, Tool::Meshopt, target_faces(source.mesh.faces.len(), 0.1), 1).unwrap();
    let out = sidm_bench::corpus::compact(&out.mesh);
    let n = 200_000;
    let opts = ErrorOptions { samples_a: Some(n), samples_b: Some(n), ..Default::default() };
    let ours = two_sided_error(&source.mesh, &out, &opts).unwrap();
    let theirs = meshlab::hausdorff(PYTHON, &source.mesh, &out, n, n).unwrap();
    let diag = ours.diagonal;
    let close = |what: &str, a: f64, b: f64, tol: f64| {
        let rel = (a - b).abs() / b;
        eprintln!("{what}: sidm-spatial {a:.5e}, MeshLab {b:.5e} (rel. diff {rel:.4})");
        assert!(rel <= tol, "{what}: {a:.5e} vs MeshLab {b:.5e}");
    };
    for (what, mine, ml) in
        [("source->output", ours.a_to_b, theirs.a_to_b), ("output->source", ours.b_to_a, theirs.b_to_a)]
    {
        assert!(ml.n_samples >= n / 2, "MeshLab took {} samples", ml.n_samples);
        close(&format!("{what} RMS"), mine.rms * diag, ml.rms, 0.05);
        close(&format!("{what} mean"), mine.mean * diag, ml.mean, 0.05);
        close(&format!("{what} max"), mine.max * diag, ml.max, 0.05);
    }
}

//! Issue 19 regressions on the shared real assets, against meshoptimizer with attributes
//! (the `meshopt` crate, as gltfpack calls it: `meshopt_attributes.rs`), both measured by
//! the harness's two-sided error. Skipped with a message when `../shared` is absent.

use sidm_bench::corpus::compact;
use sidm_bench::{meshopt_attributes, sidm_tool};
use sidm_mesh::Mesh;
use sidm_qem::DecimateOptions;
use sidm_spatial::{two_sided_error, ErrorOptions};

fn asset(name: &str) -> Option<Mesh> {
    let path =
        std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/assets/")).join(name);
    if !path.exists() {
        eprintln!("skipping: {} not found", path.display());
        return None;
    }
    Some(sidm_io::load_mesh(&path).expect("asset loads").0)
}

#[test]
fn issue_19_damaged_helmet_at_28_percent_is_not_shredded() {
    let Some(mesh) = asset("DamagedHelmet.glb") else { return };
    let target = (0.28 * mesh.faces.len() as f64).round() as usize;
    let opts = DecimateOptions { target_faces: Some(target), ..Default::default() };
    let sidm = sidm_tool::run_options(&mesh, &opts, 1).unwrap();
    let faces = sidm.mesh.faces.len();
    assert!(faces <= target + 1, "sidm stopped at {faces} faces (target {target})");
    let mo = meshopt_attributes::run(&mesh, faces, None, 1).unwrap();
    let geometry = compact(&mesh);
    let eo = ErrorOptions { min_samples: 200_000, ..Default::default() };
    let es = two_sided_error(&geometry, &compact(&sidm.mesh), &eo).unwrap();
    let em = two_sided_error(&geometry, &compact(&mo.mesh), &eo).unwrap();
    eprintln!(
        "DamagedHelmet at {faces} faces: sidm RMS {:.3e} max {:.3e}; meshopt-attributes ({} faces) RMS {:.3e} max {:.3e}",
        es.hausdorff_rms,
        es.hausdorff_max,
        mo.mesh.faces.len(),
        em.hausdorff_rms,
        em.hausdorff_max
    );
    assert!(es.hausdorff_max <= 1.5 * em.hausdorff_max, "{es:?} against {em:?}");
    assert!(es.hausdorff_rms <= em.hausdorff_rms, "{es:?} against {em:?}");
    assert_eq!(sidm.uv_flipped, Some(0));
}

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

/// Border loops and components of `mesh` with coincident positions welded.
fn welded_topology(mesh: &Mesh) -> (usize, usize, usize) {
    let mut faces = mesh.faces.clone();
    let w = sidm_mesh::weld_coincident(&mesh.positions, &mut faces);
    let live: Vec<[u32; 3]> = faces
        .iter()
        .enumerate()
        .filter(|(f, _)| w.dead_faces.binary_search(&(*f as u32)).is_err())
        .map(|(_, t)| *t)
        .collect();
    let m = Mesh::new(mesh.positions.clone(), live);
    let topo = sidm_mesh::Topology::new(&m);
    (topo.boundary_loops(&m).len(), topo.components().0, w.merged_vertices)
}

#[test]
fn issue_19_pirate_obj_seams_are_welded_and_never_open() {
    let Some(mesh) = asset("pirate.obj") else { return };
    let (loops, components, merged) = welded_topology(&mesh);
    assert!(merged > 0, "pirate.obj repeats positions at its seams");
    for ratio in [0.5, 0.3, 0.1] {
        let opts = DecimateOptions { ratio, ..Default::default() };
        let out = sidm_qem::decimate(&mesh, &opts).unwrap();
        assert_eq!(out.stats.welded_vertices, merged);
        let (out_loops, out_components, out_merged) = welded_topology(&out.mesh);
        eprintln!(
            "pirate at {ratio}: {} faces, border loops {loops} -> {out_loops}, components {components} -> {out_components}",
            out.mesh.faces.len()
        );
        // The output holds one vertex per position, and no seam opened into a crack.
        assert_eq!(out_merged, 0);
        assert_eq!((out_loops, out_components), (loops, components));
    }
}

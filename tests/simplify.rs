//! Issue 21: the one-call facade `sidm::simplify` — the same result as the pieces it joins,
//! the floor default of a budgeted run, its report, and bad options and meshes as `Err`.

use sidm::{shapes, simplify, simplify_owned, BudgetError, DecimateOptions, Options};

fn asteroid() -> sidm::Mesh {
    shapes::asteroid(4)
}

#[test]
fn issue_21_plain_simplify_equals_decimate_of_the_cleaned_mesh() {
    let mesh = asteroid();
    let opts = Options { ratio: Some(0.2), ..Default::default() };
    let out = simplify(&mesh, &opts).unwrap();
    let (clean, _) = sidm_mesh::clean(mesh.clone()).unwrap();
    let want = sidm::decimate(&clean, &DecimateOptions { ratio: 0.2, ..Default::default() }).unwrap();
    assert_eq!(out.mesh, want.mesh);
    assert_eq!(out.vertex_map, want.vertex_birth);
    assert!(out.search.is_none());
    // the vertex map points at the source vertex each output vertex is
    for &v in &out.vertex_map {
        assert!((v as usize) < mesh.positions.len());
    }
    let r = &out.report;
    assert_eq!(r["input"]["faces"], clean.faces.len());
    assert_eq!(r["output"]["faces"], out.mesh.faces.len());
    assert_eq!(r["decimation"]["target_faces"], want.stats.target_faces);
    for k in ["init", "collapse", "decimate", "total"] {
        assert!(r["time_ms"][k].as_f64().is_some(), "time_ms.{k}");
    }
    assert!(r["input"].get("file").is_none());
    // Default: 50 % of the faces, like the CLI.
    let half = simplify(&mesh, &Options::default()).unwrap();
    assert_eq!(half.stats.target_faces, (clean.faces.len() as f64 * 0.5).round() as usize);
}

/// Without faces/ratio the budget's floor is 1 %, not the decimator's 50 %: on a mesh
/// whose SIDM stays low far past half the faces, the facade goes past 50 %.
#[test]
fn issue_21_budget_floor_defaults_to_one_percent() {
    let mesh = asteroid();
    let opts = Options { budget: Some(0.5), max_error: Some(1.0), ..Default::default() };
    let out = simplify(&mesh, &opts).unwrap();
    let search = out.search.as_ref().unwrap();
    let faces = sidm_mesh::clean(mesh).unwrap().0.faces.len();
    assert_eq!(search.floor_faces, (faces as f64 * sidm::DEFAULT_FLOOR_RATIO).round() as usize);
    assert!(out.mesh.faces.len() < faces / 2, "{} of {faces}", out.mesh.faces.len());
    assert!(search.mesh.faces.is_empty() && search.vertex_birth.is_empty());
    assert_eq!(out.report["sidm"].as_f64(), search.sidm);
    assert!(out.report["sidm"].as_f64().unwrap() <= 0.5);
    assert_eq!(out.report["floor_faces"], search.floor_faces);
    assert_eq!(out.report["checkpoints"].as_array().unwrap().len(), search.checkpoints.len());
}

/// An error bound alone is a stop rule (SPEC §5.7), its floor 1 %; with a budget the bound
/// defaults to 0.01; 1 or more alone is plain decimation.
#[test]
fn issue_21_max_error_alone_and_as_the_default_guard() {
    let mesh = asteroid();
    let alone = simplify(&mesh, &Options { max_error: Some(0.005), ..Default::default() }).unwrap();
    let search = alone.search.as_ref().unwrap();
    assert_eq!(search.max_error, Some(0.005));
    assert!(alone.report["hausdorff_max"].as_f64().unwrap() <= 0.005);
    assert_eq!(alone.report["max_error"], 0.005);
    let guarded = simplify(&mesh, &Options { budget: Some(0.5), ..Default::default() }).unwrap();
    assert_eq!(guarded.report["max_error"], sidm::DEFAULT_MAX_ERROR);
    let off = simplify(&mesh, &Options { max_error: Some(1.0), ..Default::default() }).unwrap();
    assert!(off.search.is_none());
    assert_eq!(off.report["max_error"], 1.0);
}

#[test]
fn issue_21_owned_and_borrowed_calls_agree() {
    let mesh = asteroid();
    let opts = Options { faces: Some(300), budget: Some(0.02), ..Default::default() };
    let a = simplify(&mesh, &opts).unwrap();
    let mut seen = 0;
    let b = simplify_owned(mesh, &opts, &mut |_| seen += 1).unwrap();
    assert_eq!(a.mesh, b.mesh);
    assert_eq!(a.vertex_map, b.vertex_map);
    assert_eq!(seen, b.search.as_ref().unwrap().checkpoints.len());
}

#[test]
fn issue_21_bad_options_and_meshes_are_errors() {
    let mesh = asteroid();
    let bad = |opts: Options| match simplify(&mesh, &opts) {
        Err(e @ (BudgetError::BadOption(_) | BudgetError::OutOfRange { .. })) => e.to_string(),
        Err(e) => panic!("expected a bad option, got {e}"),
        Ok(_) => panic!("expected an error"),
    };
    assert!(bad(Options { faces: Some(10), ratio: Some(0.5), ..Default::default() }).contains("not both"));
    assert!(bad(Options { faces: Some(0), ..Default::default() }).contains("at least 1"));
    assert!(bad(Options { ratio: Some(1.5), ..Default::default() }).contains("(0, 1]"));
    assert!(bad(Options { budget: Some(-1.0), ..Default::default() }).contains("budget"));
    let trap =
        Options { decimate: DecimateOptions { ratio: 0.1, ..Default::default() }, ..Default::default() };
    assert!(bad(trap).contains("faces or ratio"));
    assert!(bad(Options { max_error: Some(2.0), ..Default::default() }).contains("max_error"));

    let mut nan = mesh.clone();
    nan.positions[3][1] = f64::NAN;
    let e = simplify(&nan, &Options::default()).unwrap_err();
    assert!(matches!(e, BudgetError::Mesh(_)), "{e}");
    assert_eq!(e.to_string(), "vertex 3 has a non-finite coordinate (NaN)");
    let mut out_of_range = mesh.clone();
    out_of_range.faces[0][2] = 1_000_000;
    assert!(matches!(simplify(&out_of_range, &Options::default()), Err(BudgetError::Mesh(_))));
    let empty = sidm::Mesh::new(vec![[0.0; 3]; 3], vec![]);
    assert_eq!(simplify(&empty, &Options::default()).unwrap_err().to_string(), "the mesh has no triangles");
}

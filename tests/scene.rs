//! Issue 20, SPEC §5.9: every mesh of a glTF scene decimated on its own
//! ([`sidm::simplify_scene`], [`sidm::lod_scene`]), on the shared assets and the fixtures of
//! sidm-io's tests (skinned and animated, morph targets, instanced over two scenes).

#[path = "../crates/sidm-io/tests/common/mod.rs"]
mod common;

use sidm::{
    lod_scene, simplify_scene, BudgetOptions, DecimateOptions, LodOptions, SceneOptions, SceneTarget,
};
use sidm_io::{
    read_gltf_scene, read_mesh, write_gltf_scene, write_gltf_scene_lods, GltfScene, SceneWriteOptions,
};
use sidm_mesh::{Mesh, Semantic};
use sidm_spatial::{two_sided_error, ErrorOptions};
use std::path::{Path, PathBuf};

fn ratio(r: f64) -> SceneOptions {
    SceneOptions {
        decimate: DecimateOptions { ratio: r, ..Default::default() },
        target: SceneTarget::PerMesh,
        geometric: ErrorOptions::default(),
        max_error_given: false,
    }
}

fn asset(name: &str) -> Option<PathBuf> {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets")).join(name);
    if p.exists() {
        Some(p)
    } else {
        eprintln!("skipping {name}: ../shared/assets is absent");
        None
    }
}

/// The world-space two-sided Hausdorff distance between two files' flattened scenes, in
/// scene units.
fn world_error(a: &Path, b: &Path) -> f64 {
    let (ma, mb) = (read_mesh(a).unwrap(), read_mesh(b).unwrap());
    let (ma, mb) = (sidm_mesh::clean(ma).unwrap().0, sidm_mesh::clean(mb).unwrap().0);
    two_sided_error(&ma, &mb, &ErrorOptions::default()).unwrap().hausdorff_max * ma.diagonal()
}

fn same_nodes(a: &GltfScene, b: &GltfScene, what: &str) {
    assert_eq!(a.nodes, b.nodes, "{what}: nodes");
    for key in ["scenes", "scene", "skins", "cameras", "materials"] {
        assert_eq!(a.json().get(key).is_some(), b.json().get(key).is_some(), "{what}: {key}");
    }
    let channels = |s: &GltfScene| -> Vec<serde_json::Value> {
        s.json()["animations"].as_array().into_iter().flatten().map(|a| a["channels"].clone()).collect()
    };
    assert_eq!(channels(a), channels(b), "{what}: animation channels");
    assert_eq!(
        a.json()["skins"].get(0).map(|s| &s["joints"]),
        b.json()["skins"].get(0).map(|s| &s["joints"])
    );
}

/// `--ratio 0.5`: structure kept, every mesh with fewer faces, and the world-space error
/// within the decimation's own (per-mesh Hausdorff, scaled by the instances' stretch).
#[test]
fn issue_20_ratio_half_stays_within_the_decimation_error_in_world_space() {
    let dir = tempfile::tempdir().unwrap();
    for input in common::scenes::inputs(dir.path()) {
        let scene = read_gltf_scene(&input).unwrap();
        let r = simplify_scene(&scene, &ratio(0.5)).unwrap();
        let what = input.display().to_string();
        let out = dir.path().join(format!("{}-half.glb", input.file_stem().unwrap().to_string_lossy()));
        write_gltf_scene(&out, &scene, &r.outputs(), &SceneWriteOptions::default()).unwrap();
        let back = read_gltf_scene(&out).unwrap();
        same_nodes(&scene, &back, &what);
        let worst = r.meshes.iter().map(|m| m.hausdorff_max).fold(0.0, f64::max);
        let decimated = r.meshes.iter().filter(|m| m.mesh.is_some()).count();
        eprintln!("{what}: {decimated} of {} meshes decimated, worst Hausdorff {worst:.2e}", r.meshes.len());
        for m in &r.meshes {
            if m.mesh.is_some() {
                assert!(m.faces_out < m.faces_in, "{what} {}: {} -> {}", m.name, m.faces_in, m.faces_out);
                assert!(
                    m.hausdorff_max > 0.0 && m.hausdorff_max < 0.1,
                    "{what} {}: {}",
                    m.name,
                    m.hausdorff_max
                );
            } else {
                assert!(
                    !m.notes.is_empty() || m.faces_out == m.faces_in,
                    "{what} {}: kept without a reason",
                    m.name
                );
            }
        }
        // sampled twice (different samples): a little slack on the bound
        let w = world_error(&input, &out);
        assert!(
            w <= 1.25 * worst * r.diagonal + 1e-9 * r.diagonal,
            "{what}: world error {w} > {worst} x {}",
            r.diagonal
        );
    }
}

/// `--ratio 1`: nothing removed, world-space positions equal (the meshes are written back).
#[test]
fn issue_20_ratio_one_keeps_every_position() {
    let dir = tempfile::tempdir().unwrap();
    for input in common::scenes::inputs(dir.path()) {
        let scene = read_gltf_scene(&input).unwrap();
        let r = simplify_scene(&scene, &ratio(1.0)).unwrap();
        // written back, or rebuilt as it is to write the tangents its normal map needs
        assert!(r.meshes.iter().all(|m| m.faces_out == m.faces_in));
        for m in r.meshes.iter().filter(|m| m.mesh.is_some()) {
            assert!(
                scene.meshes[m.index].lacks_tangents() && m.hausdorff_max <= 1e-9,
                "{}: {}",
                m.name,
                m.hausdorff_max
            );
        }
        let out = dir.path().join("one.gltf");
        write_gltf_scene(&out, &scene, &r.outputs(), &SceneWriteOptions::default()).unwrap();
        let (a, b) = (read_mesh(&input).unwrap(), read_mesh(&out).unwrap());
        assert_eq!(a.faces.len(), b.faces.len());
        let mut pa = a.positions.clone();
        let mut pb = b.positions.clone();
        pa.sort_by(|x, y| x.partial_cmp(y).unwrap());
        pb.sort_by(|x, y| x.partial_cmp(y).unwrap());
        assert_eq!(pa.len(), pb.len());
        for (x, y) in pa.iter().zip(&pb) {
            assert!((0..3).all(|k| (x[k] - y[k]).abs() <= 1e-6), "{}: {x:?} vs {y:?}", input.display());
        }
    }
}

#[test]
fn issue_20_chr_knight_keeps_color_0_and_meshopt_inputs_simplify() {
    for (name, stream) in
        [("chr_knight.glb", Some(Semantic::Color(0))), ("pirate.glb", None), ("BoxMeshopt.glb", None)]
    {
        let Some(p) = asset(name) else { continue };
        let scene = read_gltf_scene(&p).unwrap();
        let r = simplify_scene(&scene, &ratio(0.5)).unwrap();
        let m = &r.meshes[0];
        if name == "BoxMeshopt.glb" {
            // a cube: every collapse would break a corner; read, and written back as it is
            assert_eq!(m.faces_in, 12, "{name}");
            continue;
        }
        let out = m.mesh.as_ref().unwrap_or_else(|| panic!("{name}: not decimated: {:?}", m.notes));
        assert!(m.faces_out < m.faces_in, "{name}");
        if let Some(s) = &stream {
            let c = out.attribute(s).unwrap_or_else(|| panic!("{name}: {s:?} lost"));
            assert_eq!(c.corners.len(), out.faces.len());
        }
        let dir = tempfile::tempdir().unwrap();
        let o = dir.path().join(name);
        write_gltf_scene(&o, &scene, &r.outputs(), &SceneWriteOptions::default()).unwrap();
        let back = read_gltf_scene(&o).unwrap();
        if let Some(s) = &stream {
            assert!(back.meshes[0].mesh.attribute(s).is_some(), "{name}: {s:?} written");
        }
    }
}

/// `--faces N`: the scene's total, shared by face count; an instanced mesh is decimated once.
#[test]
fn issue_20_scene_faces_are_shared_and_instances_decimated_once() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("inst.glb");
    std::fs::write(&p, common::scenes::instanced_scenes()).unwrap();
    let scene = read_gltf_scene(&p).unwrap();
    assert_eq!(scene.meshes[0].instances.len(), 3);
    let total: usize = scene.meshes.iter().map(|m| m.mesh.faces.len()).sum();
    let opts = SceneOptions { target: SceneTarget::SceneFaces(total / 4), ..ratio(0.5) };
    let r = simplify_scene(&scene, &opts).unwrap();
    let out: usize = r.meshes.iter().map(|m| m.faces_out).sum();
    assert!(out.abs_diff(total / 4) <= 8, "{out} faces for a total of {}", total / 4);
    for m in &r.meshes {
        let share = m.faces_in as f64 * 0.25;
        assert!((m.faces_out as f64 - share).abs() <= 4.0, "{}: {} of {}", m.name, m.faces_out, m.faces_in);
    }
    assert_eq!(r.meshes[0].instances, 3);
    let o = dir.path().join("inst-out.glb");
    write_gltf_scene(&o, &scene, &r.outputs(), &SceneWriteOptions::default()).unwrap();
    let back = read_gltf_scene(&o).unwrap();
    assert_eq!(back.meshes.len(), 2, "one mesh per source mesh, however many instances");
    assert_eq!(back.meshes[0].instances, vec![1, 2, 3]);
}

/// A budget per mesh: a mesh whose salient entropy is 0 (a cube) is kept, noted.
#[test]
fn issue_20_budget_per_mesh_keeps_a_degenerate_mesh_with_a_note() {
    let Some(p) = asset("BoxVertexColors.glb") else { return };
    let scene = read_gltf_scene(&p).unwrap();
    let b = BudgetOptions { budget: Some(0.05), ..Default::default() };
    let opts = SceneOptions { target: SceneTarget::Budget(b), ..ratio(sidm::DEFAULT_FLOOR_RATIO) };
    let r = simplify_scene(&scene, &opts).unwrap();
    assert!(r.meshes[0].mesh.is_none());
    assert!(r.meshes[0].notes.iter().any(|n| n.contains("salient entropy is 0")), "{:?}", r.meshes[0].notes);
}

/// SPEC §5.9: a mesh of salient entropy 0 (a flat 16 x 16 grid) under a budget is kept,
/// unless an error bound was asked for: then the bound alone decimates it, and holds.
#[test]
fn issue_20_an_asked_error_bound_applies_to_a_mesh_sidm_cannot_measure() {
    let mut d = common::scenes::Doc::new();
    let (p, _, _, idx) = common::scenes::grid(16, 16, 1.0, 1.0, |_, _| 0.0);
    let pos = d.floats(&p, "VEC3", true, Some(34962));
    let ind = d.ints(&idx, "SCALAR", common::scenes::U16, false, false);
    let m = d.mesh(serde_json::json!({ "name": "flat", "primitives": [{ "attributes": { "POSITION": pos }, "indices": ind }] }));
    d.node(serde_json::json!({ "name": "floor", "mesh": m }));
    d.json["scenes"] = serde_json::json!([{ "nodes": [0] }]);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("flat.glb");
    std::fs::write(&path, d.glb()).unwrap();
    let scene = read_gltf_scene(&path).unwrap();
    let b = BudgetOptions { budget: Some(0.05), max_error: Some(0.01), ..Default::default() };
    let mut opts = SceneOptions { target: SceneTarget::Budget(b), ..ratio(sidm::DEFAULT_FLOOR_RATIO) };
    let kept = simplify_scene(&scene, &opts).unwrap();
    assert!(kept.meshes[0].mesh.is_none(), "the default guard alone keeps it");
    opts.max_error_given = true;
    let r = simplify_scene(&scene, &opts).unwrap();
    let o = &r.meshes[0];
    assert!(o.notes.iter().any(|n| n.contains("the error bound alone")), "{:?}", o.notes);
    assert!(o.faces_out < o.faces_in / 4, "{} -> {}", o.faces_in, o.faces_out);
    assert!(o.hausdorff_max <= 0.01, "{}", o.hausdorff_max);
}

/// The same scene gives byte-identical files on one thread and on two.
#[test]
fn issue_20_scene_output_does_not_depend_on_the_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let inputs = common::scenes::inputs(dir.path());
    let run = |threads: usize, input: &Path, out: &Path| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let scene = read_gltf_scene(input).unwrap();
            let r = simplify_scene(&scene, &ratio(0.3)).unwrap();
            write_gltf_scene(out, &scene, &r.outputs(), &SceneWriteOptions::default()).unwrap();
        });
        std::fs::read(out).unwrap()
    };
    for input in inputs.iter().filter(|p| !p.to_string_lossy().contains("many-cubes")) {
        let (a, b) = (dir.path().join("t1.glb"), dir.path().join("t2.glb"));
        assert!(run(1, input, &a) == run(2, input, &b), "{}", input.display());
    }
}

/// An LOD chain per mesh: level k of every mesh within its budget; the `_lods` file keeps
/// the node tree and gives every mesh node MSFT_lod.
#[test]
fn issue_20_lod_chain_per_mesh_and_per_node() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("morph.glb");
    std::fs::write(&p, common::scenes::morph_targets()).unwrap();
    let mut inputs = vec![p];
    inputs.extend(asset("ShapeCollection.glb"));
    for input in inputs {
        let scene = read_gltf_scene(&input).unwrap();
        let floor = DecimateOptions { ratio: 0.05, ..Default::default() };
        let opts = LodOptions { batch: 0.1, ..Default::default() };
        let chains = lod_scene(&scene, &floor, &[0.05, 0.01], &opts).unwrap();
        assert_eq!(chains.len(), scene.meshes.len());
        let mut levels: Vec<Vec<&Mesh>> = Vec::new();
        let mut coverage = Vec::new();
        for c in &chains {
            for l in &c.levels {
                assert!(l.sidm <= l.budget, "{}: level {} SIDM {} > {}", c.name, l.level, l.sidm, l.budget);
            }
            let distinct: Vec<&Mesh> =
                c.levels.iter().filter(|l| !l.reused).filter_map(|l| l.mesh.as_ref()).collect();
            match (&c.source, distinct.is_empty()) {
                (Some(s), false) => {
                    levels.push(std::iter::once(s).chain(distinct).collect());
                    let n = levels.last().unwrap().len();
                    coverage.push([0.5, 0.2, 0.05][..n].to_vec());
                }
                _ => {
                    levels.push(Vec::new());
                    coverage.push(Vec::new());
                }
            }
        }
        let out = dir.path().join("lods.glb");
        write_gltf_scene_lods(&out, &scene, &levels, &coverage, &SceneWriteOptions::default()).unwrap();
        let back = read_gltf_scene(&out).unwrap();
        let n = scene.nodes.len();
        assert_eq!(&back.nodes[..n], &scene.nodes[..], "the source's nodes come first, unchanged");
        for (i, node) in scene.nodes.iter().enumerate() {
            let Some(m) = node.mesh else { continue };
            let ids = &back.json()["nodes"][i]["extensions"]["MSFT_lod"]["ids"];
            assert_eq!(ids.as_array().map_or(0, Vec::len), levels[m].len().saturating_sub(1), "node {i}");
            for id in ids.as_array().into_iter().flatten() {
                let id = id.as_u64().unwrap() as usize;
                assert!(back.nodes[id].parent.is_none(), "a LOD node is outside the scene graph");
                for key in ["matrix", "translation", "rotation", "scale", "skin", "weights"] {
                    assert_eq!(
                        back.json()["nodes"][id].get(key),
                        scene.json()["nodes"][i].get(key),
                        "LOD node {id}: {key}"
                    );
                }
            }
        }
        assert!(
            back.json()["extensionsUsed"].as_array().is_some_and(|a| a.contains(&"MSFT_lod".into()))
                || levels.iter().all(Vec::is_empty)
        );
    }
}

/// The instanced fixture (one mesh instanced by three nodes, one of them scaled 2x by its
/// matrix) and ShapeCollection.glb.
fn bound_inputs(dir: &Path) -> Vec<PathBuf> {
    let p = dir.join("inst.glb");
    std::fs::write(&p, common::scenes::instanced_scenes()).unwrap();
    std::iter::once(p).chain(asset("ShapeCollection.glb")).collect()
}

/// E · D / (diag · stretch), computed here from the scene (SPEC §5.9).
fn own_bound(scene: &GltfScene, m: usize, e: f64) -> f64 {
    let mesh = sidm_mesh::clean(scene.meshes[m].mesh.clone()).unwrap().0;
    e * scene.world_diagonal() / (mesh.diagonal() * scene.instance_stretch(m))
}

/// `--max-error E` alone on a scene: the stop rule per mesh, E a fraction of the scene's world
/// diagonal; each mesh's world-space Hausdorff max (its most stretched instance) is <= E, and
/// the flattened written scene is within E of the source in world space.
#[test]
fn issue_20_max_error_is_a_fraction_of_the_scene_diagonal() {
    let dir = tempfile::tempdir().unwrap();
    let e = 0.004;
    for input in bound_inputs(dir.path()) {
        let scene = read_gltf_scene(&input).unwrap();
        let b = BudgetOptions { budget: None, max_error: Some(e), ..Default::default() };
        let opts = SceneOptions { target: SceneTarget::Budget(b), ..ratio(sidm::DEFAULT_FLOOR_RATIO) };
        let r = simplify_scene(&scene, &opts).unwrap();
        let what = input.display().to_string();
        let mut decimated = 0;
        for m in &r.meshes {
            assert_eq!(m.max_error, Some(e), "{what} {}", m.name);
            let own = own_bound(&scene, m.index, e);
            let asked = m.mesh_max_error.unwrap();
            assert!(
                (asked - own.min(1.0 - f64::EPSILON)).abs() <= 1e-12 * own,
                "{what} {}: {asked} vs {own}",
                m.name
            );
            assert!(m.hausdorff_max <= e * (1.0 + 1e-9), "{what} {}: {} > {e}", m.name, m.hausdorff_max);
            if m.mesh.is_some() {
                decimated += 1;
                // the bound stops the run, not the 1 % floor
                assert!(
                    m.faces_out > m.faces_in / 100 + 2,
                    "{what} {}: {} of {}",
                    m.name,
                    m.faces_out,
                    m.faces_in
                );
            }
        }
        assert!(decimated > 0, "{what}: nothing decimated");
        let out = dir.path().join("bounded.glb");
        write_gltf_scene(&out, &scene, &r.outputs(), &SceneWriteOptions::default()).unwrap();
        same_nodes(&scene, &read_gltf_scene(&out).unwrap(), &what);
        let w = world_error(&input, &out) / r.diagonal;
        assert!(w <= 1.25 * e, "{what}: world error {w} of the scene diagonal > {e}");
    }
    // the scaled instance makes the tile's bound tighter than its share of the scene
    let scene = read_gltf_scene(&dir.path().join("inst.glb")).unwrap();
    assert!(scene.instance_stretch(0) > 1.9, "the fixture scales an instance by 2");
}

/// A SIDM budget with the default guard: both hold per mesh, the guard against the scene.
#[test]
fn issue_20_budget_and_guard_per_mesh() {
    let dir = tempfile::tempdir().unwrap();
    for input in bound_inputs(dir.path()) {
        let scene = read_gltf_scene(&input).unwrap();
        let b = BudgetOptions { budget: Some(0.05), batch: 0.1, ..Default::default() };
        let opts = SceneOptions { target: SceneTarget::Budget(b), ..ratio(sidm::DEFAULT_FLOOR_RATIO) };
        let r = simplify_scene(&scene, &opts).unwrap();
        for m in r.meshes.iter().filter(|m| m.mesh.is_some()) {
            assert!(m.sidm.unwrap() <= 0.05, "{}: SIDM {:?}", m.name, m.sidm);
            assert_eq!(m.max_error, Some(sidm::DEFAULT_MAX_ERROR));
            assert!(
                m.hausdorff_max <= sidm::DEFAULT_MAX_ERROR * (1.0 + 1e-9),
                "{}: {}",
                m.name,
                m.hausdorff_max
            );
        }
    }
}

/// `lod --max-error E` on a scene: every level of every mesh within E of the scene diagonal.
#[test]
fn issue_20_lod_levels_hold_the_scene_error_bound() {
    let dir = tempfile::tempdir().unwrap();
    let e = 0.003;
    for input in bound_inputs(dir.path()) {
        let scene = read_gltf_scene(&input).unwrap();
        let floor = DecimateOptions { ratio: 0.02, ..Default::default() };
        let opts = LodOptions { batch: 0.1, max_error: Some(e), ..Default::default() };
        let chains = lod_scene(&scene, &floor, &[0.05, 0.2], &opts).unwrap();
        for c in &chains {
            if c.h_source.is_some() {
                let own = own_bound(&scene, c.index, e).min(1.0 - f64::EPSILON);
                assert!((c.mesh_max_error.unwrap() - own).abs() <= 1e-12 * own, "{}", c.name);
            }
            for l in &c.levels {
                assert!(
                    l.hausdorff_max <= e * (1.0 + 1e-9),
                    "{} level {}: {} > {e}",
                    c.name,
                    l.level,
                    l.hausdorff_max
                );
            }
        }
    }
}

/// What `sidm simplify` and `sidm lod` write for every input (the shared assets and the
/// fixtures): `--ratio 0.5` plain and `--compress`, and the LOD chain of
/// [`sidm::lod_files::run_lod_job`] (every level file and the `_lods` file); the Khronos
/// validator reports 0 errors and 0 warnings on each (when SIDM_GLTF_VALIDATOR is set).
#[test]
fn issue_20_pipeline_outputs_pass_the_validator() {
    use sidm::lod_files::{run_lod_job, LodJob, LodPlan};
    if common::validator::validator().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut files = Vec::new();
    for input in common::scenes::inputs(dir.path()) {
        let scene = read_gltf_scene(&input).unwrap();
        let stem = input.file_stem().unwrap().to_string_lossy().into_owned();
        let r = simplify_scene(&scene, &ratio(0.5)).unwrap();
        std::fs::create_dir_all(&out).unwrap();
        for (compress, ext) in [(false, "glb"), (true, "gltf")] {
            let p = out.join(format!("{stem}-half-{compress}.{ext}"));
            write_gltf_scene(&p, &scene, &r.outputs(), &SceneWriteOptions { compress }).unwrap();
            files.push(p);
        }
        let floor = DecimateOptions { ratio: 0.05, ..Default::default() };
        let opts = LodOptions { batch: 0.1, ..Default::default() };
        let format = if stem.contains("many-cubes") { sidm::LodFormat::Gltf } else { sidm::LodFormat::Glb };
        let plan = LodPlan::new(&[0.02, 0.1], floor, opts, &out.join("lod"), format).unwrap();
        let job = LodJob { path: input.clone(), stem: stem.clone() };
        run_lod_job(&job, &plan, &mut |_, _| {}).unwrap_or_else(|e| panic!("{}: {e}", input.display()));
        files.extend(plan.outputs(&stem).into_iter().filter(|p| !p.to_string_lossy().ends_with(".json")));
    }
    common::validator::assert_valid(&files);
}

//! A scene read by [`crate::read_gltf_scene`] written back with lighter meshes (issue 20):
//! everything but the rebuilt meshes' triangle primitives is the source's.
//!
//! ```text
//! doc = the source JSON; rebuilt = the meshes given a new Mesh
//! accessors kept = those referenced from outside the rebuilt triangle primitives
//!     (other primitives, skins, animation samplers, EXT_mesh_gpu_instancing), or all of
//!     them when the file uses an extension that might reference accessors elsewhere
//! bufferViews kept = those of the kept accessors and every other "bufferView" reference
//!     (images, extensions); their bytes (meshopt-decoded) copied into one new buffer
//! rebuilt mesh: each triangle primitive = its slot's faces (gltf_primitive.rs), keeping
//!     the source primitive's material, extras and extensions; points and lines as they were
//! LODs: level k of mesh m = a new mesh; every node of m gets sibling nodes (same transform,
//!     skin and weights, no parent: outside the scene graph) listed in its MSFT_lod.ids,
//!     and extras.MSFT_screencoverage
//! references remapped; images' relative URIs made relative to the output folder
//! extensionsUsed/Required: meshopt removed (the data is decoded), quantization and Draco
//!     removed when nothing uses them any more, MSFT_lod added with LODs
//! .glb: one BIN chunk; .gltf: <stem>.bin beside it (both written atomically)
//! ```
//!
//! Nodes are never renumbered (LOD nodes come after them), so names, hierarchy, local
//! transforms, animation channels and skins are the source's, byte for byte in the JSON.

use crate::gltf_bin::Bin;
use crate::gltf_primitive::{attribute_name, encode_primitive, PrimitiveSpec};
use crate::gltf_scene::{GltfScene, SceneMesh};
use crate::gltf_write::{percent_encode, relative_uri};
use crate::{Format, IoError};
use sidm_mesh::{Mesh, Semantic};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

type Json = serde_json::Value;

/// Options of [`write_gltf_scene`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SceneWriteOptions {
    /// Store the rebuilt meshes' vertex and index data with EXT_meshopt_compression and
    /// KHR_mesh_quantization (`meshopt_encode.rs`).
    pub compress: bool,
}

/// Write `scene` to `path` (`.glb`, or `.gltf` + `<stem>.bin`) with `meshes[m]` in place of
/// mesh `m` (`None`: the source mesh, unchanged). Every file is written atomically.
pub fn write_gltf_scene(
    path: &Path,
    scene: &GltfScene,
    meshes: &[Option<&Mesh>],
    opts: &SceneWriteOptions,
) -> Result<(), IoError> {
    let levels: Vec<Vec<&Mesh>> = meshes.iter().map(|m| m.iter().copied().collect()).collect();
    let coverage = vec![Vec::new(); meshes.len()];
    write_gltf_scene_lods(path, scene, &levels, &coverage, opts)
}

/// [`write_gltf_scene`] with an LOD chain per mesh: `levels[m][0]` replaces mesh `m`
/// (empty: unchanged, no LODs) and `levels[m][k]`, k >= 1, is its level k, reached through
/// MSFT_lod from every node of mesh `m`; `coverage[m]` is the MSFT_screencoverage hint of
/// each level of mesh `m` (one per level, strictly decreasing, positive; ignored for a
/// single level).
pub fn write_gltf_scene_lods(
    path: &Path,
    scene: &GltfScene,
    levels: &[Vec<&Mesh>],
    coverage: &[Vec<f64>],
    opts: &SceneWriteOptions,
) -> Result<(), IoError> {
    let bad = |message: String| IoError::Unwritable { path: path.to_path_buf(), message };
    let format = Format::from_path(path)?;
    if !matches!(format, Format::Gltf | Format::Glb) {
        return Err(bad("a glTF scene is written as .gltf or .glb".into()));
    }
    if levels.len() != scene.meshes.len() || coverage.len() != scene.meshes.len() {
        return Err(bad(format!("{} meshes given for a scene of {}", levels.len(), scene.meshes.len())));
    }
    for (m, l) in levels.iter().enumerate() {
        for mesh in l {
            crate::check_writable(path, mesh)?;
        }
        check_coverage(&coverage[m], l.len()).map_err(|e| bad(format!("mesh {m}: {e}")))?;
    }
    let out_dir = path.parent().unwrap_or(Path::new(""));
    let (doc, bin) = encode_scene(scene, levels, coverage, out_dir, opts).map_err(bad)?;
    match format {
        Format::Glb => {
            let json = serde_json::to_vec(&doc).map_err(|e| bad(e.to_string()))?;
            crate::write_atomic(path, &crate::gltf_write::glb(&json, &bin))
        }
        _ => {
            let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
            let bin_name = format!("{stem}.bin");
            let mut doc = doc;
            doc["buffers"][0]["uri"] = percent_encode(&bin_name).into();
            let json = serde_json::to_vec(&doc).map_err(|e| bad(e.to_string()))?;
            crate::write_atomic(&path.with_file_name(&bin_name), &bin)?;
            crate::write_atomic(path, &json)
        }
    }
}

fn check_coverage(c: &[f64], levels: usize) -> Result<(), String> {
    if levels <= 1 {
        return Ok(());
    }
    if c.len() != levels {
        return Err(format!("{} screen coverage values for {levels} levels", c.len()));
    }
    if let Some(x) = c.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
        return Err(format!("screen coverage {x} is not a positive finite number"));
    }
    if let Some(w) = c.windows(2).find(|w| w[1] >= w[0]) {
        return Err(format!("screen coverage must decrease from level to level ({} then {})", w[0], w[1]));
    }
    Ok(())
}

impl SceneMesh {
    /// The streams a primitive of this mesh had that `out` lacks (glTF names, e.g.
    /// `COLOR_0`, `TEXCOORD_0`, `target 0 POSITION`): writing `out` in its place would
    /// drop them, so [`write_gltf_scene`] refuses it. TANGENT is missing only when it
    /// cannot be generated (no normals or no UVs of the normal map's set).
    pub fn missing_streams(&self, out: &Mesh) -> Vec<String> {
        let mut missing = BTreeSet::new();
        for s in &self.slots {
            if s.uv && out.uv.is_none() {
                missing.insert("TEXCOORD_0".to_string());
            }
            if s.normal && out.normals.is_none() {
                missing.insert("NORMAL".to_string());
            }
            for sem in s.streams.iter().filter(|sem| out.attribute(sem).is_none()) {
                if *sem == Semantic::Tangent && self.can_generate_tangents(out) {
                    continue;
                }
                missing.insert(stream_label(sem));
            }
        }
        missing.into_iter().collect()
    }

    /// True when a primitive has TANGENT or a material with a normal map (whose tangents a
    /// viewer would otherwise generate at run time, non-portably): the writer then writes
    /// TANGENT, generated with MikkTSpace when the mesh has no Tangent stream.
    pub fn wants_tangents(&self) -> bool {
        self.slots
            .iter()
            .any(|s| s.streams.contains(&Semantic::Tangent) || s.normal_map.is_some() && s.normal)
    }

    /// True when a primitive's material has a normal map and the primitive has normals but
    /// no TANGENT: written back as it is, a viewer generates tangents at run time (the
    /// validator warns), and they may differ from the MikkTSpace ones of its decimated
    /// levels; rebuilt, the writer generates them.
    pub fn lacks_tangents(&self) -> bool {
        self.slots
            .iter()
            .any(|s| s.normal_map.is_some() && s.normal && !s.streams.contains(&Semantic::Tangent))
    }

    /// The UV set tangents are generated for: the normal map's (0 without one).
    pub fn tangent_uv_set(&self) -> u32 {
        self.slots.iter().find_map(|s| s.normal_map).unwrap_or(0)
    }

    fn can_generate_tangents(&self, out: &Mesh) -> bool {
        out.normals.is_some()
            && match self.tangent_uv_set() {
                0 => out.uv.is_some(),
                n => out.attribute(&Semantic::TexCoord(n)).is_some(),
            }
    }
}

fn stream_label(s: &Semantic) -> String {
    match attribute_name(s) {
        (name, None) => name,
        (name, Some(t)) => format!("target {t} {name}"),
    }
}

/// Extensions that reference accessors only where this writer looks (or not at all): a
/// file that uses another one keeps every accessor.
fn known_extension(name: &str) -> bool {
    const PREFIXES: &[&str] =
        &["KHR_materials_", "KHR_texture_", "EXT_texture_", "KHR_lights_", "EXT_lights_"];
    const NAMES: &[&str] = &[
        "KHR_mesh_quantization",
        "EXT_meshopt_compression",
        "KHR_meshopt_compression",
        "KHR_draco_mesh_compression",
        "EXT_mesh_gpu_instancing",
        "KHR_animation_pointer",
        "KHR_xmp_json_ld",
        "MSFT_lod",
        "MSFT_texture_dds",
    ];
    PREFIXES.iter().any(|p| name.starts_with(p)) || NAMES.contains(&name)
}

fn encode_scene(
    scene: &GltfScene,
    levels: &[Vec<&Mesh>],
    coverage: &[Vec<f64>],
    out_dir: &Path,
    opts: &SceneWriteOptions,
) -> Result<(Json, Vec<u8>), String> {
    check_rebuildable(scene, levels)?;
    let mut doc = scene.json.clone();
    let rebuilt: Vec<bool> =
        levels.iter().zip(&scene.meshes).map(|(l, m)| !l.is_empty() && m.keep.is_none()).collect();
    let source_prims = take_source_primitives(scene, &rebuilt, &mut doc);
    let conservative = uses_unknown_extension(&doc);
    let mut kept_accessors = prune_accessors(&mut doc, conservative);
    let keep_views = prune_views(&mut doc, &mut kept_accessors, scene.views.len(), conservative);

    let mut bin = Bin::default();
    let views_json = doc["bufferViews"].as_array().cloned().unwrap_or_default();
    for &v in &keep_views {
        bin.copy_view(&views_json[v], &scene.views[v]);
    }
    bin.accessors = kept_accessors;

    for (m, sm) in scene.meshes.iter().enumerate().filter(|(m, _)| rebuilt[*m]) {
        let prims = rebuild_primitives(
            sm,
            levels[m][0],
            &source_prims[m],
            &doc["meshes"][m]["primitives"],
            &mut bin,
        )?;
        doc["meshes"][m]["primitives"] = Json::Array(prims);
    }
    add_lods(scene, levels, coverage, &source_prims, &rebuilt, &mut doc, &mut bin)?;
    if opts.compress {
        crate::meshopt_encode::compress(&doc, &mut bin, keep_views.len())?;
    }
    finish_document(scene, &mut doc, bin.views, bin.accessors, bin.data.len(), out_dir, opts);
    Ok((doc, bin.data))
}

/// Every mesh given new levels can be rebuilt, and each new level carries every attribute
/// stream its source has.
fn check_rebuildable(scene: &GltfScene, levels: &[Vec<&Mesh>]) -> Result<(), String> {
    for (m, sm) in scene.meshes.iter().enumerate() {
        if !levels[m].is_empty() && sm.keep.is_some() {
            return Err(format!(
                "mesh {m} '{}' cannot be rebuilt: {}",
                sm.name,
                sm.keep.as_deref().unwrap_or("")
            ));
        }
        for (k, out) in levels[m].iter().enumerate() {
            let missing = sm.missing_streams(out);
            if !missing.is_empty() {
                return Err(format!(
                    "mesh {m} '{}' level {k}: the new mesh has no {} (the source has): it would be dropped",
                    sm.name,
                    missing.join(", ")
                ));
            }
        }
    }
    Ok(())
}

/// The rebuilt meshes' source primitives, taken out of the document (points and lines
/// stay, to be remapped with everything else); empty for the other meshes.
fn take_source_primitives(scene: &GltfScene, rebuilt: &[bool], doc: &mut Json) -> Vec<Vec<Json>> {
    let mut source_prims: Vec<Vec<Json>> = vec![Vec::new(); scene.meshes.len()];
    for (m, sm) in scene.meshes.iter().enumerate().filter(|(m, _)| rebuilt[*m]) {
        let prims = doc["meshes"][m]["primitives"].as_array().cloned().unwrap_or_default();
        let kept: Vec<Json> = sm.skipped.iter().map(|&(p, _)| prims[p].clone()).collect();
        source_prims[m] = prims;
        doc["meshes"][m]["primitives"] = Json::Array(kept);
    }
    source_prims
}

/// Does the document use an extension outside [`known_extension`] (then every accessor and
/// buffer view is kept)?
fn uses_unknown_extension(doc: &Json) -> bool {
    doc["extensionsUsed"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(Json::as_str)
        .any(|e| !known_extension(e))
}

/// Drop the accessors nothing references any more (none when `conservative`), renumber the
/// references; the kept accessor objects, in order.
fn prune_accessors(doc: &mut Json, conservative: bool) -> Vec<Json> {
    let n_acc = doc["accessors"].as_array().map_or(0, Vec::len);
    let keep_acc: Vec<usize> = if conservative {
        (0..n_acc).collect()
    } else {
        let mut used = BTreeSet::new();
        accessor_refs(doc, &mut |r| {
            if let Some(i) = r.as_u64() {
                used.insert(i as usize);
            }
        });
        used.into_iter().filter(|&i| i < n_acc).collect()
    };
    let acc_map = remap_table(&keep_acc, n_acc);
    accessor_refs(doc, &mut |r| remap(r, &acc_map));
    let accessors_json = doc["accessors"].as_array().cloned().unwrap_or_default();
    keep_acc.iter().map(|&i| accessors_json[i].clone()).collect()
}

/// The buffer views of the kept accessors and of every other reference (all `n_views` when
/// `conservative`), references renumbered; the kept source view indices, in order.
fn prune_views(
    doc: &mut Json,
    kept_accessors: &mut [Json],
    n_views: usize,
    conservative: bool,
) -> Vec<usize> {
    let keep_views: Vec<usize> = if conservative {
        (0..n_views).collect()
    } else {
        let mut used = BTreeSet::new();
        for a in kept_accessors.iter_mut() {
            view_refs(a, &mut |r| {
                if let Some(i) = r.as_u64() {
                    used.insert(i as usize);
                }
            });
        }
        other_view_refs(doc, &mut |r| {
            if let Some(i) = r.as_u64() {
                used.insert(i as usize);
            }
        });
        used.into_iter().filter(|&i| i < n_views).collect()
    };
    let view_map = remap_table(&keep_views, n_views);
    for a in kept_accessors.iter_mut() {
        view_refs(a, &mut |r| remap(r, &view_map));
    }
    other_view_refs(doc, &mut |r| remap(r, &view_map));
    keep_views
}

/// The items of the array `v[key]` (none when missing: indexing would insert a null).
fn items_mut<'a>(v: &'a mut Json, key: &str) -> impl Iterator<Item = &'a mut Json> {
    v.get_mut(key).and_then(Json::as_array_mut).into_iter().flatten()
}

/// The entries of the object `v[key]`.
fn entries_mut<'a>(v: &'a mut Json, key: &str) -> impl Iterator<Item = (&'a String, &'a mut Json)> {
    v.get_mut(key).and_then(Json::as_object_mut).into_iter().flatten()
}

/// `old -> new` for the kept indices (`u64::MAX` for the dropped ones).
fn remap_table(keep: &[usize], n: usize) -> Vec<u64> {
    let mut t = vec![u64::MAX; n];
    for (new, &old) in keep.iter().enumerate() {
        t[old] = new as u64;
    }
    t
}

fn remap(r: &mut Json, table: &[u64]) {
    if let Some(i) = r.as_u64() {
        if let Some(&n) = table.get(i as usize) {
            *r = n.into();
        }
    }
}

/// Every accessor reference of the document outside the rebuilt triangle primitives
/// (already taken out): primitives, skins, animation samplers, GPU instancing.
fn accessor_refs(doc: &mut Json, f: &mut dyn FnMut(&mut Json)) {
    for mesh in items_mut(doc, "meshes") {
        for p in items_mut(mesh, "primitives") {
            primitive_accessor_refs(p, f);
        }
    }
    for skin in items_mut(doc, "skins") {
        if let Some(r) = skin.get_mut("inverseBindMatrices") {
            f(r);
        }
    }
    for anim in items_mut(doc, "animations") {
        for s in items_mut(anim, "samplers") {
            for k in ["input", "output"] {
                if let Some(r) = s.get_mut(k) {
                    f(r);
                }
            }
        }
    }
    for node in items_mut(doc, "nodes") {
        let inst = node.pointer_mut("/extensions/EXT_mesh_gpu_instancing/attributes");
        for (_, r) in inst.and_then(Json::as_object_mut).into_iter().flatten() {
            f(r);
        }
    }
}

fn primitive_accessor_refs(p: &mut Json, f: &mut dyn FnMut(&mut Json)) {
    for (_, r) in entries_mut(p, "attributes") {
        f(r);
    }
    if let Some(r) = p.get_mut("indices") {
        f(r);
    }
    for t in items_mut(p, "targets") {
        for (_, r) in t.as_object_mut().into_iter().flatten() {
            f(r);
        }
    }
}

/// The bufferView references of one accessor (its own and its sparse storage's).
fn view_refs(a: &mut Json, f: &mut dyn FnMut(&mut Json)) {
    if let Some(r) = a.get_mut("bufferView") {
        f(r);
    }
    for part in ["indices", "values"] {
        if let Some(r) = a.pointer_mut(&format!("/sparse/{part}/bufferView")) {
            f(r);
        }
    }
}

/// Every `"bufferView": N` of the document outside `accessors` and `bufferViews` (images,
/// extensions).
fn other_view_refs(doc: &mut Json, f: &mut dyn FnMut(&mut Json)) {
    fn walk(v: &mut Json, f: &mut dyn FnMut(&mut Json)) {
        match v {
            Json::Object(o) => {
                for (k, x) in o.iter_mut() {
                    if k == "bufferView" && x.is_u64() {
                        f(x);
                    } else {
                        walk(x, f);
                    }
                }
            }
            Json::Array(a) => a.iter_mut().for_each(|x| walk(x, f)),
            _ => {}
        }
    }
    if let Some(o) = doc.as_object_mut() {
        for (k, v) in o.iter_mut() {
            if k != "accessors" && k != "bufferViews" {
                walk(v, f);
            }
        }
    }
}

/// The primitives of a rebuilt mesh, in the source's order: each triangle primitive from
/// `out`'s faces of its slot (dropped when the slot lost every face), the others as they
/// are (`kept`, already remapped).
fn rebuild_primitives(
    sm: &SceneMesh,
    out: &Mesh,
    source: &[Json],
    kept: &Json,
    bin: &mut Bin,
) -> Result<Vec<Json>, String> {
    let mut kept = kept.as_array().cloned().unwrap_or_default().into_iter();
    let tangents = match out.attribute(&Semantic::Tangent) {
        Some(t) => Some(t.clone()),
        None if sm.wants_tangents() => crate::generate_tangents(out, sm.tangent_uv_set()),
        None => None,
    };
    let targets = sm
        .slots
        .iter()
        .flat_map(|s| &s.streams)
        .filter_map(|s| attribute_name(s).1)
        .map(|t| t + 1)
        .max()
        .unwrap_or(0);
    let mut prims = Vec::with_capacity(source.len());
    for (p, src) in source.iter().enumerate() {
        let Some(s) = sm.slots.iter().position(|s| s.prim == p) else {
            if let Some(k) = kept.next() {
                prims.push(k);
            }
            continue;
        };
        let slot = &sm.slots[s];
        let faces: Vec<usize> = (0..out.faces.len())
            .filter(|&f| out.materials.as_ref().is_none_or(|mm| mm.face.get(f) == Some(&(s as u32))))
            .collect();
        if faces.is_empty() {
            continue;
        }
        let stream = |sem: &Semantic| match sem {
            Semantic::Tangent => tangents.as_ref(),
            s => out.attribute(s),
        };
        let mut streams: Vec<&sidm_mesh::Attribute> = slot.streams.iter().filter_map(stream).collect();
        if !slot.streams.contains(&Semantic::Tangent) && slot.normal && slot.normal_map.is_some() {
            streams.extend(tangents.as_ref());
        }
        let spec = PrimitiveSpec { mesh: out, faces, uv: slot.uv, normal: slot.normal, streams, targets };
        let e = encode_primitive(&spec, bin);
        let mut prim = src.clone();
        if let Some(o) = prim.as_object_mut() {
            for k in ["attributes", "indices", "targets", "mode"] {
                o.remove(k);
            }
            if let Some(ext) = o.get_mut("extensions").and_then(Json::as_object_mut) {
                ext.remove(crate::gltf_source::DRACO);
            }
            if o.get("extensions").and_then(Json::as_object).is_some_and(|e| e.is_empty()) {
                o.remove("extensions");
            }
            o.insert("attributes".into(), Json::Object(e.attributes));
            o.insert("indices".into(), e.indices.into());
            if targets > 0 {
                o.insert("targets".into(), Json::Array(e.targets));
            }
        }
        prims.push(prim);
    }
    if prims.is_empty() {
        return Err(format!("mesh {} '{}': the new mesh has no faces", sm.index, sm.name));
    }
    Ok(prims)
}

/// New meshes for the coarser levels and, for every node of a mesh with levels, its LOD
/// nodes and MSFT_lod.
fn add_lods(
    scene: &GltfScene,
    levels: &[Vec<&Mesh>],
    coverage: &[Vec<f64>],
    source_prims: &[Vec<Json>],
    rebuilt: &[bool],
    doc: &mut Json,
    bin: &mut Bin,
) -> Result<(), String> {
    let lod_meshes = add_lod_meshes(scene, levels, source_prims, rebuilt, doc, bin)?;
    if lod_meshes.iter().all(Vec::is_empty) {
        return Ok(());
    }
    add_lod_nodes(doc, &lod_meshes, coverage)?;
    let used = doc
        .as_object_mut()
        .ok_or("the document is not a JSON object")?
        .entry("extensionsUsed")
        .or_insert_with(|| serde_json::json!([]));
    if let Some(a) = used.as_array_mut() {
        if !a.iter().any(|e| e == "MSFT_lod") {
            a.push("MSFT_lod".into());
        }
    }
    Ok(())
}

/// Append a mesh `<name>_LOD<k>` per coarser level of each rebuilt mesh (its points and
/// lines kept); per source mesh, the new meshes' indices.
fn add_lod_meshes(
    scene: &GltfScene,
    levels: &[Vec<&Mesh>],
    source_prims: &[Vec<Json>],
    rebuilt: &[bool],
    doc: &mut Json,
    bin: &mut Bin,
) -> Result<Vec<Vec<usize>>, String> {
    let mut lod_meshes: Vec<Vec<usize>> = vec![Vec::new(); scene.meshes.len()];
    for (m, sm) in scene.meshes.iter().enumerate().filter(|(m, _)| rebuilt[*m]) {
        let base = doc["meshes"][m].clone();
        // the points and lines of the level-0 mesh, remapped already
        let others: Vec<Json> = base["primitives"]
            .as_array()
            .into_iter()
            .flatten()
            .filter(|p| p.get("mode").and_then(Json::as_u64).is_some_and(|md| md < 4))
            .cloned()
            .collect();
        for (k, out) in levels[m].iter().enumerate().skip(1) {
            let prims = rebuild_primitives(sm, out, &source_prims[m], &Json::Array(others.clone()), bin)?;
            let mut mesh = base.clone();
            mesh["primitives"] = Json::Array(prims);
            mesh["name"] = format!("{}_LOD{k}", sm.name).into();
            let meshes = doc["meshes"].as_array_mut().ok_or("the document has no meshes array")?;
            meshes.push(mesh);
            lod_meshes[m].push(meshes.len() - 1);
        }
    }
    Ok(lod_meshes)
}

/// For every node of a mesh with levels: a sibling node per level (same transform and
/// skin, appended after the existing nodes), its `MSFT_lod` ids and
/// `extras.MSFT_screencoverage`.
fn add_lod_nodes(doc: &mut Json, lod_meshes: &[Vec<usize>], coverage: &[Vec<f64>]) -> Result<(), String> {
    let mut nodes = doc["nodes"].as_array().cloned().unwrap_or_default();
    let mut new_nodes = Vec::new();
    let mut next = nodes.len();
    for (n, node) in nodes.iter_mut().enumerate() {
        let Some(m) = node.get("mesh").and_then(Json::as_u64).map(|m| m as usize) else { continue };
        if lod_meshes.get(m).is_none_or(Vec::is_empty) {
            continue;
        }
        let mut ids = Vec::new();
        for (k, &mesh) in lod_meshes[m].iter().enumerate() {
            let mut lod = serde_json::Map::new();
            let name =
                node.get("name").and_then(Json::as_str).map_or_else(|| format!("node_{n}"), str::to_owned);
            lod.insert("name".into(), format!("{name}_LOD{}", k + 1).into());
            lod.insert("mesh".into(), mesh.into());
            for key in ["skin", "weights", "matrix", "translation", "rotation", "scale"] {
                if let Some(v) = node.get(key) {
                    lod.insert(key.into(), v.clone());
                }
            }
            new_nodes.push(Json::Object(lod));
            ids.push(next);
            next += 1;
        }
        let o = node.as_object_mut().ok_or("a node is not a JSON object")?;
        let ext = o.entry("extensions").or_insert_with(|| serde_json::json!({}));
        ext["MSFT_lod"] = serde_json::json!({ "ids": ids });
        let extras = o.entry("extras").or_insert_with(|| serde_json::json!({}));
        if !extras.is_object() {
            return Err(format!(
                "node {n} has extras that are not an object: MSFT_screencoverage cannot be added"
            ));
        }
        extras["MSFT_screencoverage"] = serde_json::json!(coverage[m]);
    }
    nodes.extend(new_nodes);
    doc["nodes"] = Json::Array(nodes);
    Ok(())
}

/// Buffers, views, accessors, image URIs and the extension lists of the written document.
fn finish_document(
    scene: &GltfScene,
    doc: &mut Json,
    views: Vec<Json>,
    accessors: Vec<Json>,
    bin_len: usize,
    out_dir: &Path,
    opts: &SceneWriteOptions,
) {
    let mut buffers = vec![serde_json::json!({ "byteLength": bin_len })];
    if opts.compress {
        buffers.extend(crate::meshopt_encode::fallback_buffer(&views));
    }
    doc["buffers"] = Json::Array(buffers);
    doc["bufferViews"] = Json::Array(views);
    doc["accessors"] = Json::Array(accessors);
    relative_images(scene, doc, out_dir);
    let uses_draco = doc["meshes"]
        .as_array()
        .into_iter()
        .flatten()
        .flat_map(|m| m["primitives"].as_array().into_iter().flatten())
        .any(|p| p.pointer(&format!("/extensions/{}", crate::gltf_source::DRACO)).is_some());
    let quantized = opts.compress || crate::meshopt_encode::uses_quantization(doc);
    let drop = |e: &str| {
        (!opts.compress && (e == crate::gltf_source::MESHOPT || e == "KHR_meshopt_compression"))
            || (!quantized && e == "KHR_mesh_quantization")
            || (!uses_draco && e == crate::gltf_source::DRACO)
    };
    for key in ["extensionsUsed", "extensionsRequired"] {
        let mut list: Vec<String> = doc[key]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(Json::as_str)
            .filter(|e| !drop(e))
            .map(str::to_owned)
            .collect();
        if opts.compress {
            for e in [crate::gltf_source::MESHOPT, "KHR_mesh_quantization"] {
                if !list.iter().any(|x| x == e) {
                    list.push(e.into());
                }
            }
        }
        match doc.as_object_mut() {
            Some(o) if list.is_empty() => {
                o.remove(key);
            }
            Some(o) => {
                o.insert(key.into(), list.into());
            }
            None => {}
        }
    }
}

/// Image URIs that are relative paths, made relative to the output folder.
fn relative_images(scene: &GltfScene, doc: &mut Json, out_dir: &Path) {
    let src_dir = scene.path.parent().unwrap_or(Path::new(""));
    let abs = |p: &Path| -> PathBuf {
        let p = if p.as_os_str().is_empty() { Path::new(".") } else { p };
        std::fs::canonicalize(p).or_else(|_| std::path::absolute(p)).unwrap_or_else(|_| p.to_path_buf())
    };
    let (from, to_dir) = (abs(out_dir), abs(src_dir));
    if from == to_dir {
        return;
    }
    for image in items_mut(doc, "images") {
        let Some(uri) = image.get("uri").and_then(Json::as_str) else { continue };
        if uri.starts_with("data:") || uri.contains("://") {
            continue;
        }
        let file = to_dir.join(crate::gltf_source::percent_decode(uri));
        image["uri"] = relative_uri(&from, &file).into();
    }
}

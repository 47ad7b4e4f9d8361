//! glTF 2.0 writer: the buffer/accessor/material encoding shared by [`crate::write_mesh`]
//! (`.glb`, or `.gltf` with the buffer as a base64 data URI so the output stays one file)
//! and [`crate::write_gltf_lods`] (several meshes, `.glb` or `.gltf` + sibling `.bin`).
//!
//! ```text
//! for each mesh added (one glTF mesh each):
//!     for each face corner, in face order:
//!         key = (position, uv, normal) indices -> glTF vertex (new on first sight)
//!     BIN += POSITION f32x3 | NORMAL f32x3 | TEXCOORD_0 f32x2      (shared by its primitives)
//!     for each material slot s (or once, without materials):
//!         BIN += indices u32 of the faces of slot s, in face order -> TRIANGLES primitive,
//!                "material": output index of slot s (slots with no face: no primitive)
//! materials: glTF source -> the source material objects as read, minus texture references
//!            no written UV set maps (no UVs, or texCoord >= 1); OBJ/names -> {"name"}
//! textures, samplers: the source arrays as read; images: data-URI bytes moved into BIN
//!     (bufferView + mimeType), file paths rewritten relative to the output folder
//! extensionsUsed = extensions named inside the material tables + the caller's (MSFT_lod)
//! GLB: "glTF" v2 header, JSON chunk padded with spaces, BIN chunk padded with zeros
//! ```
//!
//! Wedges are un-welded into glTF vertices (a seam vertex is written once per distinct
//! attribute combination); the reader welds them back. Positions, normals and UVs are
//! stored as f32 (normals re-normalized); unreferenced vertices are not written. The
//! primitives of one mesh share its vertex accessors (a vertex on a material boundary is
//! written once), so reading the file back gives the same positions in the same order.

use sidm_mesh::{MaterialSource, Materials, Mesh};
use std::collections::{BTreeSet, HashMap};
use std::path::{Component, Path, PathBuf};

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;

type Json = serde_json::Value;

/// Where the binary buffer goes.
pub(crate) enum Container<'a> {
    /// One `.glb` file: JSON chunk + BIN chunk.
    Glb,
    /// One `.gltf` file, the buffer as a base64 data URI.
    DataUri,
    /// A `.gltf` file whose buffer is the file `uri` next to it (written by the caller).
    External { uri: &'a str },
}

/// An encoded document: the main file and, for [`Container::External`], the buffer file.
pub(crate) struct Encoded {
    pub main: Vec<u8>,
    pub bin: Option<Vec<u8>>,
}

/// Encode one mesh as a `.glb` (`glb`) or a single-file `.gltf`; `out_dir` is the folder
/// the file will be written to (image paths are made relative to it).
pub(crate) fn encode_gltf(mesh: &Mesh, glb: bool, out_dir: &Path) -> Result<Vec<u8>, String> {
    let mut doc = DocBuilder::new(out_dir);
    let m = doc.add_mesh(mesh)?;
    let nodes = vec![serde_json::json!({ "mesh": m })];
    let container = if glb { Container::Glb } else { Container::DataUri };
    Ok(doc.finish(nodes, vec![0], &[], container)?.main)
}

/// Builds one glTF document from meshes: buffers, accessors, meshes, materials.
pub(crate) struct DocBuilder<'a> {
    out_dir: PathBuf,
    bin: Vec<u8>,
    views: Vec<Json>,
    accessors: Vec<Json>,
    meshes: Vec<Json>,
    materials: Vec<Json>,
    /// Material tables already emitted and the output index of their slot 0 (meshes of an
    /// LOD chain share their materials).
    tables: Vec<(&'a Materials, bool, usize)>,
    /// The source `textures`, `images`, `samplers` arrays (one glTF source per document).
    texture_tables: Option<[Json; 3]>,
}

impl<'a> DocBuilder<'a> {
    pub fn new(out_dir: &Path) -> Self {
        let dir = if out_dir.as_os_str().is_empty() { Path::new(".") } else { out_dir };
        let out_dir = std::fs::canonicalize(dir).unwrap_or_else(|_| absolute(dir));
        DocBuilder {
            out_dir,
            bin: Vec::new(),
            views: Vec::new(),
            accessors: Vec::new(),
            meshes: Vec::new(),
            materials: Vec::new(),
            tables: Vec::new(),
            texture_tables: None,
        }
    }

    /// Add `mesh` as a new glTF mesh (one primitive per used material slot); its index.
    pub fn add_mesh(&mut self, mesh: &'a Mesh) -> Result<usize, String> {
        if mesh.faces.is_empty() {
            return Err("the mesh has no triangles; glTF needs at least one".into());
        }
        let (verts, indices) = unweld_corners(mesh);
        let attributes = self.write_attributes(mesh, &verts);
        let groups = self.group_by_material(mesh, indices)?;
        let primitives = self.write_primitives(&attributes, groups);
        self.meshes.push(serde_json::json!({ "primitives": primitives }));
        Ok(self.meshes.len() - 1)
    }

    /// BIN += POSITION (with min/max), NORMAL (re-normalized), TEXCOORD_0 of `verts`; the
    /// `attributes` object the mesh's primitives share.
    fn write_attributes(&mut self, mesh: &Mesh, verts: &[[u32; 3]]) -> serde_json::Map<String, Json> {
        let n = verts.len();
        let mut attributes = serde_json::Map::new();
        let start = self.bin.len();
        let (lo, hi) = self.write_positions(mesh, verts);
        let view = self.view(start, Some(ARRAY_BUFFER));
        attributes.insert(
            "POSITION".into(),
            self.accessor(serde_json::json!({
                "bufferView": view, "componentType": FLOAT, "count": n, "type": "VEC3",
                "min": lo.map(|x| x as f64), "max": hi.map(|x| x as f64),
            }))
            .into(),
        );
        if let Some(w) = mesh.normals.as_ref() {
            let start = self.bin.len();
            for v in verts {
                let x = w.values[v[2] as usize];
                let len = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
                let x = if len > 0.0 { x.map(|c| c / len) } else { x };
                for c in x {
                    self.bin.extend_from_slice(&(c as f32).to_le_bytes());
                }
            }
            attributes.insert("NORMAL".into(), self.float_accessor(start, n, "VEC3").into());
        }
        if let Some(w) = mesh.uv.as_ref() {
            let start = self.bin.len();
            for v in verts {
                for c in w.values[v[1] as usize] {
                    self.bin.extend_from_slice(&(c as f32).to_le_bytes());
                }
            }
            attributes.insert("TEXCOORD_0".into(), self.float_accessor(start, n, "VEC2").into());
        }
        attributes
    }

    /// BIN += the f32 positions of `verts`; their bounding box.
    fn write_positions(&mut self, mesh: &Mesh, verts: &[[u32; 3]]) -> ([f32; 3], [f32; 3]) {
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for v in verts {
            let p = mesh.positions[v[0] as usize].map(|x| x as f32);
            for c in 0..3 {
                lo[c] = lo[c].min(p[c]);
                hi[c] = hi[c].max(p[c]);
                self.bin.extend_from_slice(&p[c].to_le_bytes());
            }
        }
        (lo, hi)
    }

    /// A vertex-attribute view over BIN from `start` and its FLOAT accessor of `n` `ty`s.
    fn float_accessor(&mut self, start: usize, n: usize, ty: &str) -> usize {
        let view = self.view(start, Some(ARRAY_BUFFER));
        self.accessor(serde_json::json!({
            "bufferView": view, "componentType": FLOAT, "count": n, "type": ty,
        }))
    }

    /// The faces split by material slot, in mesh order (one group without materials); each
    /// group's output material index. Emits the material table.
    fn group_by_material(
        &mut self,
        mesh: &'a Mesh,
        indices: Vec<[u32; 3]>,
    ) -> Result<MaterialGroups, String> {
        let Some(m) = &mesh.materials else {
            return Ok(vec![(None, indices)]);
        };
        if m.face.len() != mesh.faces.len() {
            return Err(format!(
                "the material stream has {} entries for {} faces",
                m.face.len(),
                mesh.faces.len()
            ));
        }
        if let Some(&s) = m.face.iter().find(|&&s| s as usize >= m.names.len()) {
            return Err(format!("a face uses material slot {s} of {}", m.names.len()));
        }
        let base = self.add_materials(m, mesh.uv.is_some())?;
        let mut per_slot = vec![Vec::new(); m.names.len()];
        for (tri, &s) in indices.iter().zip(&m.face) {
            per_slot[s as usize].push(*tri);
        }
        Ok(per_slot
            .into_iter()
            .enumerate()
            .filter(|(_, t)| !t.is_empty())
            .map(|(s, t)| (Some(base + s), t))
            .collect())
    }

    /// BIN += the u32 indices of each group; one TRIANGLES primitive per group.
    fn write_primitives(
        &mut self,
        attributes: &serde_json::Map<String, Json>,
        groups: MaterialGroups,
    ) -> Vec<Json> {
        let mut primitives = Vec::with_capacity(groups.len());
        for (material, tris) in groups {
            let start = self.bin.len();
            for i in tris.iter().flatten() {
                self.bin.extend_from_slice(&i.to_le_bytes());
            }
            let view = self.view(start, Some(ELEMENT_ARRAY_BUFFER));
            let a = self.accessor(serde_json::json!({
                "bufferView": view, "componentType": UNSIGNED_INT, "count": tris.len() * 3, "type": "SCALAR",
            }));
            let mut p = serde_json::json!({ "attributes": attributes, "indices": a, "mode": 4 });
            if let Some(m) = material {
                p["material"] = m.into();
            }
            primitives.push(p);
        }
        primitives
    }

    /// Emit the materials of `m` (or find them already emitted); the index of slot 0.
    fn add_materials(&mut self, m: &'a Materials, has_uv: bool) -> Result<usize, String> {
        if let Some(&(_, _, base)) =
            self.tables.iter().find(|(t, uv, _)| t.names == m.names && t.source == m.source && *uv == has_uv)
        {
            return Ok(base);
        }
        let base = self.materials.len();
        for (s, name) in m.names.iter().enumerate() {
            let object = match &m.source {
                MaterialSource::Gltf { materials, .. } if s < materials.len() => {
                    let v: Json = serde_json::from_str(&materials[s])
                        .map_err(|e| format!("material slot {s}: invalid glTF material JSON: {e}"))?;
                    if !v.is_object() {
                        return Err(format!("material slot {s}: the glTF material is not a JSON object"));
                    }
                    let mut v = v;
                    drop_unmapped_textures(&mut v, has_uv);
                    v
                }
                _ => serde_json::json!({ "name": name }),
            };
            self.materials.push(object);
        }
        if let MaterialSource::Gltf { textures, images, samplers, .. } = &m.source {
            let parse = |what: &str, s: &str| -> Result<Json, String> {
                if s.trim().is_empty() {
                    return Ok(Json::Array(Vec::new()));
                }
                let v: Json =
                    serde_json::from_str(s).map_err(|e| format!("invalid glTF {what} JSON: {e}"))?;
                if v.is_array() {
                    Ok(v)
                } else {
                    Err(format!("the glTF {what} table is not a JSON array"))
                }
            };
            let tables =
                [parse("textures", textures)?, parse("images", images)?, parse("samplers", samplers)?];
            let empty = |t: &[Json; 3]| t.iter().all(|a| a.as_array().is_some_and(|a| a.is_empty()));
            match &self.texture_tables {
                Some(have) if !empty(&tables) && !empty(have) && *have != tables => {
                    return Err(
                        "the meshes carry different glTF texture tables; one file holds one set".into()
                    )
                }
                Some(have) if !empty(have) => {}
                _ => self.texture_tables = Some(tables),
            }
        }
        self.tables.push((m, has_uv, base));
        Ok(base)
    }

    /// The finished file(s): `nodes` as given, the default scene holding `roots`.
    pub fn finish(
        mut self,
        nodes: Vec<Json>,
        roots: Vec<usize>,
        extensions: &[&str],
        container: Container<'_>,
    ) -> Result<Encoded, String> {
        let [textures, mut images, samplers] = self
            .texture_tables
            .take()
            .unwrap_or_else(|| [Json::Array(Vec::new()), Json::Array(Vec::new()), Json::Array(Vec::new())]);
        if let Some(list) = images.as_array_mut() {
            for (i, image) in list.iter_mut().enumerate() {
                self.place_image(i, image)?;
            }
        }
        let mut used: BTreeSet<String> = extensions.iter().map(|s| s.to_string()).collect();
        for t in [&Json::Array(self.materials.clone()), &textures, &images, &samplers] {
            collect_extensions(t, &mut used);
        }
        if self.bin.len() > u32::MAX as usize - 1024 {
            return Err(format!("the binary buffer ({} bytes) is too large for glTF", self.bin.len()));
        }
        let mut buffer = serde_json::json!({ "byteLength": self.bin.len() });
        match container {
            Container::Glb => {}
            Container::DataUri => {
                buffer["uri"] =
                    format!("data:application/octet-stream;base64,{}", crate::base64::encode(&self.bin))
                        .into();
            }
            Container::External { uri } => buffer["uri"] = uri.into(),
        }
        let mut doc = serde_json::json!({
            "asset": { "version": "2.0", "generator": "sidm" },
            "scene": 0,
            "scenes": [{ "nodes": roots }],
            "nodes": nodes,
            "meshes": self.meshes,
            "buffers": [buffer],
            "bufferViews": self.views,
            "accessors": self.accessors,
        });
        let mut put = |key: &str, v: Json| {
            if v.as_array().is_some_and(|a| !a.is_empty()) {
                doc[key] = v;
            }
        };
        put("materials", Json::Array(self.materials));
        put("textures", textures);
        put("images", images);
        put("samplers", samplers);
        put("extensionsUsed", Json::Array(used.into_iter().map(Json::from).collect()));
        let json = serde_json::to_vec(&doc).map_err(|e| e.to_string())?;
        match container {
            Container::Glb => Ok(Encoded { main: glb(&json, &self.bin), bin: None }),
            Container::DataUri => Ok(Encoded { main: json, bin: None }),
            Container::External { .. } => Ok(Encoded { main: json, bin: Some(self.bin) }),
        }
    }

    /// Image `i` of the source: embedded bytes (a data URI, how the reader keeps bufferView
    /// images) move into BIN; a file path is made relative to the output folder.
    fn place_image(&mut self, i: usize, image: &mut Json) -> Result<(), String> {
        let Some(uri) = image.get("uri").and_then(|u| u.as_str()).map(str::to_owned) else {
            return Ok(());
        };
        let obj = image.as_object_mut().ok_or_else(|| format!("image {i} is not a JSON object"))?;
        if let Some(rest) = uri.strip_prefix("data:") {
            let (mime, payload) = rest
                .split_once(";base64,")
                .ok_or_else(|| format!("image {i}: only base64 data URIs are supported"))?;
            let bytes = crate::base64::decode(payload)
                .ok_or_else(|| format!("image {i}: invalid base64 data URI"))?;
            let start = self.bin.len();
            self.bin.extend_from_slice(&bytes);
            let view = self.view(start, None);
            self.bin.resize(self.bin.len().next_multiple_of(4), 0);
            obj.remove("uri");
            obj.insert("bufferView".into(), view.into());
            let mime = if mime.is_empty() { "image/png" } else { mime };
            obj.insert("mimeType".into(), mime.into());
        } else if Path::new(&uri).is_absolute() {
            obj.insert("uri".into(), relative_uri(&self.out_dir, Path::new(&uri)).into());
        }
        Ok(())
    }

    fn view(&mut self, start: usize, target: Option<u32>) -> usize {
        let mut v =
            serde_json::json!({ "buffer": 0, "byteOffset": start, "byteLength": self.bin.len() - start });
        if let Some(t) = target {
            v["target"] = t.into();
        }
        self.views.push(v);
        self.views.len() - 1
    }

    fn accessor(&mut self, a: Json) -> usize {
        self.accessors.push(a);
        self.accessors.len() - 1
    }
}

/// Faces of one output material (`None`: the mesh has no materials), as glTF vertex indices.
type MaterialGroups = Vec<(Option<usize>, Vec<[u32; 3]>)>;

/// Un-weld: one glTF vertex per distinct (position, uv, normal) corner, numbered on first
/// sight in face order; the vertices' keys and the faces as glTF vertex indices.
fn unweld_corners(mesh: &Mesh) -> (Vec<[u32; 3]>, Vec<[u32; 3]>) {
    let uv = mesh.uv.as_ref();
    let nrm = mesh.normals.as_ref();
    let mut map: HashMap<[u32; 3], u32> = HashMap::with_capacity(mesh.positions.len());
    let mut verts: Vec<[u32; 3]> = Vec::with_capacity(mesh.positions.len());
    let mut indices: Vec<[u32; 3]> = Vec::with_capacity(mesh.faces.len());
    for (f, face) in mesh.faces.iter().enumerate() {
        let mut tri = [0; 3];
        for (k, &v) in face.iter().enumerate() {
            let key = [v, uv.map_or(0, |w| w.corners[f][k]), nrm.map_or(0, |w| w.corners[f][k])];
            let next = verts.len() as u32;
            tri[k] = *map.entry(key).or_insert_with(|| {
                verts.push(key);
                next
            });
        }
        indices.push(tri);
    }
    (verts, indices)
}

/// GLB container (glTF 2.0 §4.4): header, JSON chunk (space padded), BIN chunk (zero padded).
pub(crate) fn glb(json: &[u8], bin: &[u8]) -> Vec<u8> {
    let pad = |len: usize| (4 - len % 4) % 4;
    let json_len = json.len() + pad(json.len());
    let bin_len = bin.len() + pad(bin.len());
    let total = 12 + 8 + json_len + 8 + bin_len;
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json_len as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(json);
    out.resize(out.len() + pad(json.len()), b' ');
    out.extend_from_slice(&(bin_len as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(bin);
    out.resize(out.len() + pad(bin.len()), 0);
    debug_assert_eq!(out.len(), total);
    out
}

/// Remove the texture references of a material that no written UV set maps: all of them
/// when the mesh has no UVs, else those with `texCoord` >= 1 (only TEXCOORD_0 is written).
/// A texture reference is an object with an `index`, under a key ending in `Texture`.
fn drop_unmapped_textures(v: &mut Json, has_uv: bool) {
    match v {
        Json::Object(o) => {
            o.retain(|k, x| {
                let is_texture = k.ends_with("Texture") && x.get("index").is_some();
                let tex_coord = x.get("texCoord").and_then(|t| t.as_u64()).unwrap_or(0);
                !(is_texture && (!has_uv || tex_coord > 0))
            });
            o.values_mut().for_each(|x| drop_unmapped_textures(x, has_uv));
        }
        Json::Array(a) => a.iter_mut().for_each(|x| drop_unmapped_textures(x, has_uv)),
        _ => {}
    }
}

/// Every key of every `"extensions"` object inside `v`.
fn collect_extensions(v: &Json, out: &mut BTreeSet<String>) {
    match v {
        Json::Object(o) => {
            for (k, x) in o {
                if k == "extensions" {
                    if let Some(e) = x.as_object() {
                        out.extend(e.keys().cloned());
                    }
                }
                collect_extensions(x, out);
            }
        }
        Json::Array(a) => a.iter().for_each(|x| collect_extensions(x, out)),
        _ => {}
    }
}

fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}

/// A percent-encoded relative URI from the folder `from` to the file `to` (both absolute);
/// a `file://` URI when they share no root (another drive).
pub(crate) fn relative_uri(from: &Path, to: &Path) -> String {
    let a: Vec<Component> = from.components().collect();
    let b: Vec<Component> = to.components().collect();
    let common = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
    let roots = |c: &[Component]| c.iter().take_while(|c| !matches!(c, Component::Normal(_))).count();
    if common < roots(&a).max(roots(&b)) {
        let s: String = to.to_string_lossy().replace('\\', "/");
        return format!("file://{}{}", if s.starts_with('/') { "" } else { "/" }, percent_encode(&s));
    }
    let mut parts: Vec<String> = vec!["..".into(); a.len() - common];
    parts.extend(b[common..].iter().map(|c| percent_encode(&c.as_os_str().to_string_lossy())));
    parts.join("/")
}

/// RFC 3986 percent-encoding of everything but unreserved characters and `/`.
pub(crate) fn percent_encode(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for b in s.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gltf_read::read_gltf;
    use sidm_mesh::Wedges;

    /// Two triangles sharing an edge whose UVs differ across it (a seam).
    fn seam_quad() -> Mesh {
        Mesh {
            positions: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
                [5.0, 5.0, 5.0],
            ],
            faces: vec![[0, 1, 2], [0, 2, 3]],
            uv: Some(Wedges {
                values: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.5, 0.5], [0.25, 0.75], [0.0, 1.0]],
                corners: vec![[0, 1, 2], [3, 4, 5]],
            }),
            normals: Some(Wedges { values: vec![[0.0, 0.0, 1.0]], corners: vec![[0, 0, 0]; 2] }),
            materials: None,
            ..Default::default()
        }
    }

    #[test]
    fn glb_and_gltf_round_trip_and_reweld() {
        let m = seam_quad();
        for glb in [true, false] {
            let bytes = encode_gltf(&m, glb, Path::new(".")).unwrap();
            if glb {
                assert_eq!(&bytes[..4], b"glTF");
                assert_eq!(bytes.len() % 4, 0);
            }
            let (back, notes) = read_gltf(Path::new("t.glb"), &bytes).unwrap();
            assert!(notes.is_empty(), "{notes:?}");
            // the unreferenced vertex 4 is dropped, the seam is welded back to 4 positions
            assert_eq!(back.positions, m.positions[..4].to_vec());
            assert_eq!(back.faces, m.faces);
            assert_eq!(back.uv, m.uv);
            assert_eq!(back.normals, m.normals);
        }
    }

    #[test]
    fn empty_mesh_is_refused() {
        assert!(encode_gltf(&Mesh::default(), true, Path::new(".")).is_err());
    }

    #[test]
    fn one_primitive_per_used_slot_sharing_the_vertices() {
        let mut m = seam_quad();
        m.materials = Some(Materials {
            names: vec!["a".into(), "unused".into(), "b".into()],
            face: vec![2, 0],
            source: MaterialSource::Names,
        });
        let bytes = encode_gltf(&m, false, Path::new(".")).unwrap();
        let v: Json = serde_json::from_slice(&bytes).unwrap();
        let prims = v["meshes"][0]["primitives"].as_array().unwrap();
        assert_eq!(prims.len(), 2);
        assert_eq!(prims[0]["material"], 0);
        assert_eq!(prims[1]["material"], 2);
        assert_eq!(prims[0]["attributes"], prims[1]["attributes"]);
        assert_eq!(v["materials"][2]["name"], "b");
        assert!(v.get("extensionsUsed").is_none());
    }

    #[test]
    fn textures_without_uvs_are_dropped() {
        let mut v = serde_json::json!({
            "name": "m",
            "normalTexture": { "index": 0, "texCoord": 1 },
            "pbrMetallicRoughness": { "baseColorTexture": { "index": 1 }, "baseColorFactor": [1, 0, 0, 1] },
        });
        let mut with_uv = v.clone();
        drop_unmapped_textures(&mut with_uv, true);
        assert!(with_uv.get("normalTexture").is_none());
        assert_eq!(with_uv["pbrMetallicRoughness"]["baseColorTexture"]["index"], 1);
        drop_unmapped_textures(&mut v, false);
        assert_eq!(
            v,
            serde_json::json!({ "name": "m", "pbrMetallicRoughness": { "baseColorFactor": [1, 0, 0, 1] } })
        );
    }

    #[test]
    fn relative_uris() {
        let r = relative_uri(Path::new("/a/b/out"), Path::new("/a/b/src/tex dir/c.png"));
        assert_eq!(r, "../src/tex%20dir/c.png");
        assert_eq!(relative_uri(Path::new("/a"), Path::new("/a/c.png")), "c.png");
        assert_eq!(percent_encode("é#"), "%C3%A9%23");
    }
}

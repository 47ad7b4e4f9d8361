//! glTF 2.0 read as ONE mesh in world space (`sidm info`, `compare`, `saliency`, `render`,
//! and `simplify` to a format without scenes): the scene of `gltf_scene.rs`, flattened.
//!
//! ```text
//! scene = read_gltf_scene(file)                   (every check, meshopt, quantization)
//! for each node of the default scene (else scene 0; no scene: every mesh, identity),
//!     depth first, world = the node's model matrix:
//!     for each face of its mesh (primitive order; points and lines were skipped, noted):
//!         p = world * position; n = normalize(inverse-transpose(world) * normal); uv as is
//!         det(world) < 0 -> winding flipped
//!         corner -> position welded when bit-identical (after the transform), so glTF's
//!         per-vertex seams become wedges, not open borders; UV and normal values welded too
//!         face -> material slot of its primitive's material (slots in first-use order)
//! if any primitive has a material: Materials { names, face, MaterialSource::Gltf }
//! ```
//!
//! Several primitives, meshes and nodes are merged into ONE mesh (positions welded across
//! them, so a material boundary is a seam of the material stream, which the decimator keeps,
//! not an open border). Each slot keeps its source material object as JSON text (slot
//! `default` = `{}` for primitives without a material); the `textures` and `samplers`
//! arrays are kept as they are, `images` with each relative URI resolved to an absolute
//! path and each embedded image (bufferView, GLB) turned into a base64 data URI, so the
//! writer can re-emit them from any output folder.
//!
//! UVs are kept as stored (glTF's origin is the top-left corner: v is *not* flipped to the
//! OBJ convention). A mesh instanced by several nodes contributes one copy per instance.
//! A stream (UV, normal) that only some primitives give is dropped with a note; further
//! streams (colours, joints, morph targets) are not merged (the scene path keeps them).
//! The welding is the scene reader's own builder ([`crate::welded_mesh`]), fed one
//! world-space instance at a time.

use crate::gltf_scene::{GltfScene, SceneMesh};
use crate::gltf_transform::{det3, identity, normal_matrix, transform_normal, transform_point, M4};
use crate::welded_mesh::WeldedMesh;
use crate::IoError;
use sidm_mesh::{MaterialSource, Materials, Mesh};
use std::path::Path;

pub(crate) fn read_gltf(path: &Path, bytes: &[u8]) -> Result<(Mesh, Vec<String>), IoError> {
    let scene = crate::gltf_scene::read_gltf_scene_bytes(path, bytes)?;
    let mut notes = Vec::new();
    let mut out = Builder::default();
    let json = &scene.json;
    let roots: Option<Vec<usize>> = match json.get("scene").and_then(|s| s.as_u64()) {
        Some(s) => Some(scene_roots(json, s as usize)),
        None if json["scenes"].as_array().is_some_and(|a| !a.is_empty()) => Some(scene_roots(json, 0)),
        None => None,
    };
    match roots {
        Some(roots) => {
            for r in roots {
                visit(&scene, r, 0, &mut out, &mut notes).map_err(|m| IoError::parse(path, None, m))?;
            }
        }
        None => {
            notes.push("no scene: every mesh read with the identity transform".into());
            for m in &scene.meshes {
                out.add_mesh(m, &identity(), &mut notes);
            }
        }
    }
    let materials = out.materials(path, &scene)?;
    let mut mesh = out.finish(&mut notes);
    mesh.materials = materials;
    Ok((mesh, notes))
}

fn scene_roots(json: &serde_json::Value, s: usize) -> Vec<usize> {
    json["scenes"][s]["nodes"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|n| n.as_u64())
        .map(|n| n as usize)
        .collect()
}

fn visit(
    scene: &GltfScene,
    n: usize,
    depth: usize,
    out: &mut Builder,
    notes: &mut Vec<String>,
) -> Result<(), String> {
    if depth > 256 {
        return Err("node hierarchy deeper than 256 levels (a cycle?)".into());
    }
    let node = &scene.nodes[n];
    if let Some(m) = node.mesh {
        out.add_mesh(&scene.meshes[m], &node.world, notes);
    }
    let children = scene.json["nodes"][n]["children"].as_array().cloned().unwrap_or_default();
    for c in children.iter().filter_map(|c| c.as_u64()) {
        visit(scene, c as usize, depth + 1, out, notes)?;
    }
    Ok(())
}

#[derive(Default)]
struct Builder {
    /// The instances' faces, welded; `face_slot` indexes `slots`.
    mesh: WeldedMesh,
    /// Primitives read, with and without each stream.
    prims: usize,
    prims_uv: usize,
    prims_normal: usize,
    /// Source material index of each slot, in first-use order (None: no material).
    slots: Vec<Option<usize>>,
}

impl Builder {
    fn slot(&mut self, material: Option<usize>) -> u32 {
        match self.slots.iter().position(|&s| s == material) {
            Some(i) => i as u32,
            None => {
                self.slots.push(material);
                self.slots.len() as u32 - 1
            }
        }
    }

    /// One instance of `m` under the model matrix `world`.
    fn add_mesh(&mut self, m: &SceneMesh, world: &M4, notes: &mut Vec<String>) {
        for (p, mode) in &m.skipped {
            notes.push(format!("mesh {} primitive {p}: mode {mode:?} skipped (triangles only)", m.index));
        }
        let mesh = &m.mesh;
        let flip = det3(world) < 0.0;
        let is_identity = *world == identity();
        let normal_m = normal_matrix(world);
        let vmap = self.mesh.weld_positions(
            mesh.positions.len(),
            mesh.positions.iter().map(|&p| if is_identity { p } else { transform_point(world, p) }),
        );
        let uvmap = mesh.uv.as_ref().map(|w| self.mesh.weld_uvs(w.values.len(), w.values.iter().copied()));
        let nmap = mesh.normals.as_ref().map(|w| {
            self.mesh.weld_normals(
                w.values.len(),
                w.values.iter().map(|&n| if is_identity { n } else { transform_normal(&normal_m, n) }),
            )
        });
        let slot_of: Vec<u32> = m.slots.iter().map(|s| self.slot(s.material)).collect();
        for s in &m.slots {
            self.prims += 1;
            self.prims_uv += s.uv as usize;
            self.prims_normal += s.normal as usize;
        }
        for (f, face) in mesh.faces.iter().enumerate() {
            let s = mesh.materials.as_ref().map_or(0, |mm| mm.face[f] as usize);
            self.mesh.face_slot.push(slot_of[s]);
            let order = if flip { [0, 2, 1] } else { [0, 1, 2] };
            self.mesh.faces.push(order.map(|k| vmap[face[k] as usize]));
            if let (Some(map), Some(w)) = (&uvmap, &mesh.uv) {
                self.mesh.uv_corners.push(order.map(|k| map[w.corners[f][k] as usize]));
            }
            if let (Some(map), Some(w)) = (&nmap, &mesh.normals) {
                self.mesh.normal_corners.push(order.map(|k| map[w.corners[f][k] as usize]));
            }
        }
    }

    /// The material slots, or None when no primitive read has a material.
    fn materials(&self, path: &Path, scene: &GltfScene) -> Result<Option<Materials>, IoError> {
        if self.slots.iter().all(|s| s.is_none()) {
            return Ok(None);
        }
        let fail = |m: String| IoError::parse(path, None, m);
        let raw = &scene.json;
        let mut names = Vec::with_capacity(self.slots.len());
        let mut objects = Vec::with_capacity(self.slots.len());
        for s in &self.slots {
            let (name, object) = match s {
                None => ("default".to_string(), serde_json::json!({})),
                Some(i) => {
                    let o = raw["materials"][i].clone();
                    let name = o["name"].as_str().map_or_else(|| format!("material_{i}"), str::to_owned);
                    (name, o)
                }
            };
            names.push(name);
            objects.push(object.to_string());
        }
        let table = |key: &str| raw.get(key).cloned().unwrap_or_else(|| serde_json::json!([]));
        let mut images = table("images");
        let dir = path.parent().unwrap_or(Path::new(""));
        for (i, image) in images.as_array_mut().into_iter().flatten().enumerate() {
            let Some(obj) = image.as_object_mut() else { continue };
            if let Some(uri) = obj.get("uri").and_then(|u| u.as_str()) {
                if uri.starts_with("data:") || uri.contains("://") {
                    continue;
                }
                let file = dir.join(crate::gltf_source::percent_decode(uri));
                let file =
                    std::fs::canonicalize(&file).or_else(|_| std::path::absolute(&file)).unwrap_or(file);
                obj.insert("uri".into(), file.to_string_lossy().into_owned().into());
            } else if let Some(v) = obj.get("bufferView").and_then(|v| v.as_u64()) {
                let data = scene
                    .views
                    .get(v as usize)
                    .ok_or_else(|| fail(format!("image {i} refers to a missing bufferView {v}")))?;
                let mime = obj.get("mimeType").and_then(|m| m.as_str()).unwrap_or("image/png").to_owned();
                let uri = format!("data:{mime};base64,{}", crate::base64::encode(data));
                obj.remove("bufferView");
                obj.insert("uri".into(), uri.into());
            }
        }
        Ok(Some(Materials {
            names,
            face: self.mesh.face_slot.clone(),
            source: MaterialSource::Gltf {
                materials: objects,
                textures: table("textures").to_string(),
                images: images.to_string(),
                samplers: table("samplers").to_string(),
            },
        }))
    }

    /// The mesh; a stream only some primitives have is dropped, noted.
    fn finish(self, notes: &mut Vec<String>) -> Mesh {
        let stream = |name: &str, have: usize, notes: &mut Vec<String>| {
            if have > 0 && have < self.prims {
                notes.push(format!("{name} dropped: only {have} of {} primitives have them", self.prims));
            }
            have > 0 && have == self.prims
        };
        let keep_uv = stream("UVs", self.prims_uv, notes);
        let keep_normals = stream("normals", self.prims_normal, notes);
        let w = self.mesh.finish();
        Mesh {
            positions: w.positions,
            faces: w.faces,
            uv: w.uv.filter(|_| keep_uv),
            normals: w.normals.filter(|_| keep_normals),
            ..Default::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A .gltf of `m` whose JSON is edited by `edit`.
    fn edited(m: &Mesh, edit: impl FnOnce(&mut serde_json::Value)) -> Vec<u8> {
        let bytes = crate::gltf_write::encode_gltf(m, false, Path::new(".")).unwrap();
        let mut v: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
        edit(&mut v);
        serde_json::to_vec(&v).unwrap()
    }

    fn tri() -> Mesh {
        Mesh::new(vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], vec![[0, 1, 2]])
    }

    #[test]
    fn node_transforms_instances_and_mirrors() {
        let bytes = edited(&tri(), |v| {
            v["nodes"] = serde_json::json!([
                { "children": [1, 2], "translation": [10.0, 20.0, 30.0] },
                { "mesh": 0 },
                { "mesh": 0, "scale": [-1.0, 1.0, 1.0] }
            ]);
        });
        let (m, notes) = read_gltf(Path::new("t.gltf"), &bytes).unwrap();
        assert!(notes.is_empty(), "{notes:?}");
        assert_eq!(
            m.positions,
            vec![[10.0, 20.0, 30.0], [11.0, 20.0, 30.0], [10.0, 21.0, 30.0], [9.0, 20.0, 30.0]]
        );
        // the mirrored instance keeps its outward orientation: winding flipped
        assert_eq!(m.faces, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn non_triangle_primitives_are_skipped_with_a_note() {
        let bytes = edited(&tri(), |v| {
            let p = v["meshes"][0]["primitives"][0].clone();
            let mut lines = p.clone();
            lines["mode"] = 1.into();
            v["meshes"][0]["primitives"] = serde_json::json!([lines, p]);
        });
        let (m, notes) = read_gltf(Path::new("t.gltf"), &bytes).unwrap();
        assert_eq!(m.faces.len(), 1);
        assert_eq!(notes.len(), 1);
        assert!(notes[0].contains("mode Lines skipped"), "{notes:?}");
    }

    #[test]
    fn compressed_primitive_without_fallback_is_unsupported() {
        let bytes = edited(&tri(), |v| {
            v["extensionsUsed"] = serde_json::json!(["KHR_draco_mesh_compression"]);
            v["accessors"][0].as_object_mut().unwrap().remove("bufferView");
        });
        let e = read_gltf(Path::new("d.gltf"), &bytes).unwrap_err();
        assert!(matches!(e, IoError::UnsupportedExtension { .. }), "{e}");
        let bytes = edited(&tri(), |v| {
            v["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 7.into();
        });
        let e = read_gltf(Path::new("d.gltf"), &bytes).unwrap_err();
        assert!(e.to_string().contains("POSITION refers to accessor 7"), "{e}");
    }

    #[test]
    fn required_draco_is_an_unsupported_extension_error_naming_the_file() {
        let name = crate::gltf_source::DRACO;
        let bytes = edited(&tri(), |v| {
            v["extensionsUsed"] = serde_json::json!([name]);
            v["extensionsRequired"] = serde_json::json!([name]);
        });
        let e = read_gltf(Path::new("dir/c.gltf"), &bytes).unwrap_err();
        assert!(matches!(&e, IoError::UnsupportedExtension { name: n, .. } if n == name), "{e}");
        assert_eq!(
            e.to_string(),
            format!("dir/c.gltf: unsupported glTF extension {name} (no maintained decoder; decompress the file first)")
        );
        // meshopt and quantization are decoded: required but unused, the file reads
        for name in ["EXT_meshopt_compression", "KHR_mesh_quantization"] {
            let bytes = edited(&tri(), |v| {
                v["extensionsUsed"] = serde_json::json!([name]);
                v["extensionsRequired"] = serde_json::json!([name]);
            });
            assert_eq!(read_gltf(Path::new("c.gltf"), &bytes).unwrap().0.faces.len(), 1, "{name}");
        }
    }
}

//! glTF 2.0 reader (`.gltf` with external or data-URI buffers, `.glb`), Khronos glTF 2.0
//! specification §3.6 (buffers, accessors), §3.7 (meshes), §3.5 (nodes and transforms).
//!
//! ```text
//! doc = gltf::Gltf::from_slice_without_validation(bytes)     // JSON (+ GLB BIN chunk)
//! extensionsRequired has Draco / meshopt            -> Err(UnsupportedExtension)
//! validate doc (other required extensions are about materials and textures: ignored)
//! buffers = GLB blob | data: URI (base64) | file next to the .gltf
//! for each node of the default scene (else scene 0; no scene: every mesh, identity),
//!     depth first, world = parent * local (f64; TRS composed in f64):
//!     for each primitive of its mesh:
//!         mode POINTS / LINES* -> skipped, noted; TRIANGLE_STRIP / _FAN -> triangle list
//!         p = world * POSITION; n = normalize(inverse-transpose(world) * NORMAL); uv = TEXCOORD_0
//!         indices (or 0..count) -> triangles; det(world) < 0 -> winding flipped
//!         corner -> position welded when bit-identical (after the transform), so glTF's
//!         per-vertex seams become wedges, not open borders; UV and normal values welded too
//!         face -> material slot of the primitive's material (slots in first-use order)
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
//! A stream (UV, normal) that only some primitives give is dropped with a note. Accessors
//! are decoded here (every component type, normalized integers, strides, sparse), with all
//! offsets bounds-checked against the bytes present, so a lying file is an error, never a
//! panic or a huge allocation.

use crate::weld::Welder;
use crate::IoError;
use gltf::accessor::{DataType, Dimensions};
use sidm_mesh::{MaterialSource, Materials, Mesh, Wedges};
use std::path::Path;

/// Extensions whose geometry we cannot decode.
const UNSUPPORTED: &[&str] =
    &["KHR_draco_mesh_compression", "EXT_meshopt_compression", "KHR_meshopt_compression"];

type M4 = [[f64; 4]; 4]; // column-major, m[col][row]

pub(crate) fn read_gltf(path: &Path, bytes: &[u8]) -> Result<(Mesh, Vec<String>), IoError> {
    let fail = |m: String| IoError::parse(path, None, m);
    if bytes.is_empty() {
        return Err(fail("file is empty".into()));
    }
    let invalid = |e: gltf::Error| {
        let m = e.to_string();
        fail(format!("invalid glTF: {}", m.strip_prefix("invalid glTF: ").unwrap_or(&m)))
    };
    let gltf::Gltf { document, blob } = gltf::Gltf::from_slice_without_validation(bytes).map_err(invalid)?;
    let mut json = document.into_json();
    if let Some(name) = json.extensions_required.iter().find(|e| UNSUPPORTED.contains(&e.as_str())) {
        return Err(IoError::UnsupportedExtension { path: path.to_path_buf(), name: name.clone() });
    }
    let compressed_used = json.extensions_used.iter().find(|e| UNSUPPORTED.contains(&e.as_str())).cloned();
    json.extensions_required.clear();
    // gltf-json 1.4.1's validation indexes the POSITION accessor without a bounds check
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let pos = gltf::json::validation::Checked::Valid(gltf::Semantic::Positions);
            if let Some(i) = prim.attributes.get(&pos).filter(|i| i.value() >= json.accessors.len()) {
                return Err(fail(format!(
                    "mesh {m} primitive {p}: POSITION refers to accessor {}, but there are only {}",
                    i.value(),
                    json.accessors.len()
                )));
            }
        }
    }
    let document = gltf::Document::from_json(json).map_err(|e| match &compressed_used {
        // a compressed primitive without an uncompressed fallback has accessors without data
        Some(name) => IoError::UnsupportedExtension { path: path.to_path_buf(), name: name.clone() },
        None => invalid(e),
    })?;

    let buffers = load_buffers(path, &document, blob)?;
    let mut out = Builder::default();
    let mut notes = Vec::new();
    let scene = document.default_scene().or_else(|| document.scenes().next());
    let r = match scene {
        Some(scene) => {
            scene.nodes().try_for_each(|n| visit(&n, &identity(), 0, &buffers, &mut out, &mut notes))
        }
        None => {
            notes.push("no scene: every mesh read with the identity transform".into());
            document.meshes().try_for_each(|m| add_mesh(&m, &identity(), &buffers, &mut out, &mut notes))
        }
    };
    r.map_err(|m| match (&compressed_used, m.contains("has no data")) {
        (Some(name), true) => IoError::UnsupportedExtension { path: path.to_path_buf(), name: name.clone() },
        _ => fail(m),
    })?;
    let materials = out.materials(path, bytes, &document, &buffers)?;
    let mut mesh = out.finish(&mut notes);
    mesh.materials = materials;
    Ok((mesh, notes))
}

#[derive(Default)]
struct Builder {
    positions: Option<Welder<3>>,
    uv: Option<Welder<2>>,
    normals: Option<Welder<3>>,
    faces: Vec<[u32; 3]>,
    uv_corners: Vec<[u32; 3]>,
    normal_corners: Vec<[u32; 3]>,
    /// Primitives read, with and without each stream.
    prims: usize,
    prims_uv: usize,
    prims_normal: usize,
    /// Source material index of each slot, in first-use order (None: no material).
    slots: Vec<Option<usize>>,
    /// Slot of each face.
    face_slot: Vec<u32>,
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

    /// The material slots, or None when no primitive read has a material.
    fn materials(
        &self,
        path: &Path,
        bytes: &[u8],
        doc: &gltf::Document,
        buffers: &[Vec<u8>],
    ) -> Result<Option<Materials>, IoError> {
        if self.slots.iter().all(|s| s.is_none()) {
            return Ok(None);
        }
        let fail = |m: String| IoError::parse(path, None, m);
        let raw: serde_json::Value = if bytes.starts_with(b"glTF") {
            let glb = gltf::binary::Glb::from_slice(bytes).map_err(|e| fail(format!("invalid GLB: {e}")))?;
            serde_json::from_slice(&glb.json)
        } else {
            serde_json::from_slice(bytes)
        }
        .map_err(|e| fail(format!("invalid glTF JSON: {e}")))?;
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
                let file = dir.join(percent_decode(uri));
                let file =
                    std::fs::canonicalize(&file).or_else(|_| std::path::absolute(&file)).unwrap_or(file);
                obj.insert("uri".into(), file.to_string_lossy().into_owned().into());
            } else if let Some(v) = obj.get("bufferView").and_then(|v| v.as_u64()) {
                let view = doc
                    .views()
                    .nth(v as usize)
                    .ok_or_else(|| fail(format!("image {i} refers to a missing bufferView {v}")))?;
                let data = view_bytes(&view, buffers).map_err(|e| fail(format!("image {i}: {e}")))?;
                let mime = obj.get("mimeType").and_then(|m| m.as_str()).unwrap_or("image/png").to_owned();
                let uri = format!("data:{mime};base64,{}", crate::base64::encode(data));
                obj.remove("bufferView");
                obj.insert("uri".into(), uri.into());
            }
        }
        Ok(Some(Materials {
            names,
            face: self.face_slot.clone(),
            source: MaterialSource::Gltf {
                materials: objects,
                textures: table("textures").to_string(),
                images: images.to_string(),
                samplers: table("samplers").to_string(),
            },
        }))
    }

    fn finish(self, notes: &mut Vec<String>) -> Mesh {
        let positions = self.positions.map_or(Vec::new(), |w| w.values);
        let stream = |name: &str, have: usize, notes: &mut Vec<String>| {
            if have > 0 && have < self.prims {
                notes.push(format!("{name} dropped: only {have} of {} primitives have them", self.prims));
            }
            have > 0 && have == self.prims
        };
        let uv = if stream("UVs", self.prims_uv, notes) {
            Some(Wedges { values: self.uv.map_or(Vec::new(), |w| w.values), corners: self.uv_corners })
        } else {
            None
        };
        let normals = if stream("normals", self.prims_normal, notes) {
            Some(Wedges {
                values: self.normals.map_or(Vec::new(), |w| w.values),
                corners: self.normal_corners,
            })
        } else {
            None
        };
        Mesh { positions, faces: self.faces, uv, normals, ..Default::default() }
    }
}

fn visit(
    node: &gltf::Node<'_>,
    parent: &M4,
    depth: usize,
    buffers: &[Vec<u8>],
    out: &mut Builder,
    notes: &mut Vec<String>,
) -> Result<(), String> {
    if depth > 256 {
        return Err("node hierarchy deeper than 256 levels (a cycle?)".into());
    }
    let world = mul(parent, &local(node.transform()));
    if let Some(mesh) = node.mesh() {
        add_mesh(&mesh, &world, buffers, out, notes)?;
    }
    node.children().try_for_each(|c| visit(&c, &world, depth + 1, buffers, out, notes))
}

fn add_mesh(
    mesh: &gltf::Mesh<'_>,
    world: &M4,
    buffers: &[Vec<u8>],
    out: &mut Builder,
    notes: &mut Vec<String>,
) -> Result<(), String> {
    let normal_m = normal_matrix(world);
    let flip = det3(world) < 0.0;
    let is_identity = *world == identity();
    for prim in mesh.primitives() {
        let at = || format!("mesh {} primitive {}", mesh.index(), prim.index());
        use gltf::mesh::Mode;
        let mode = prim.mode();
        if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
            notes.push(format!("{}: mode {mode:?} skipped (triangles only)", at()));
            continue;
        }
        let Some(pos_acc) = prim.get(&gltf::Semantic::Positions) else {
            notes.push(format!("{}: no POSITION, skipped", at()));
            continue;
        };
        let pos = read_accessor(&pos_acc, buffers, 3).map_err(|e| format!("{}: POSITION {e}", at()))?;
        let count = pos.len() / 3;
        let read_opt = |sem: gltf::Semantic, dims: usize| -> Result<Option<Vec<f64>>, String> {
            match prim.get(&sem) {
                None => Ok(None),
                Some(a) => {
                    let v = read_accessor(&a, buffers, dims).map_err(|e| format!("{}: {sem:?} {e}", at()))?;
                    if v.len() / dims != count {
                        return Err(format!(
                            "{}: {sem:?} has {} values for {count} vertices",
                            at(),
                            v.len() / dims
                        ));
                    }
                    Ok(Some(v))
                }
            }
        };
        let nrm = read_opt(gltf::Semantic::Normals, 3)?;
        let uv = read_opt(gltf::Semantic::TexCoords(0), 2)?;
        let indices: Vec<u32> = match prim.indices() {
            Some(a) => {
                let v = read_accessor(&a, buffers, 1).map_err(|e| format!("{}: indices {e}", at()))?;
                let mut idx = Vec::with_capacity(v.len());
                for x in v {
                    if !(x >= 0.0 && x < count as f64) {
                        return Err(format!("{}: index {x} out of range ({count} vertices)", at()));
                    }
                    idx.push(x as u32);
                }
                idx
            }
            None => (0..count as u32).collect(),
        };
        let triangles = to_triangles(mode, &indices);
        if mode == Mode::Triangles && indices.len() % 3 != 0 {
            notes.push(format!("{}: {} trailing indices ignored", at(), indices.len() % 3));
        }

        // weld this primitive's vertices
        let pw = out.positions.get_or_insert_with(|| Welder::with_capacity(count));
        let mut vmap = Vec::with_capacity(count);
        for p in pos.chunks_exact(3) {
            let mut p = [p[0], p[1], p[2]];
            if !is_identity {
                p = transform_point(world, p);
            }
            if !p.iter().all(|x| x.is_finite()) {
                return Err(format!("{}: vertex {} has a non-finite coordinate", at(), vmap.len()));
            }
            vmap.push(pw.insert(p));
        }
        let uvmap: Option<Vec<u32>> = uv.map(|uv| {
            let w = out.uv.get_or_insert_with(|| Welder::with_capacity(count));
            uv.chunks_exact(2).map(|t| w.insert([t[0], t[1]])).collect()
        });
        let nmap: Option<Vec<u32>> = nrm.map(|n| {
            let w = out.normals.get_or_insert_with(|| Welder::with_capacity(count));
            n.chunks_exact(3)
                .map(|n| {
                    let n = if is_identity {
                        [n[0], n[1], n[2]]
                    } else {
                        transform_normal(&normal_m, [n[0], n[1], n[2]])
                    };
                    w.insert(n)
                })
                .collect()
        });
        let slot = out.slot(prim.material().index());
        out.face_slot.extend(std::iter::repeat_n(slot, triangles.len()));
        out.prims += 1;
        out.prims_uv += uvmap.is_some() as usize;
        out.prims_normal += nmap.is_some() as usize;
        for &t in &triangles {
            let t = if flip { [t[0], t[2], t[1]] } else { t };
            out.faces.push(t.map(|i| vmap[i as usize]));
            if let Some(m) = &uvmap {
                out.uv_corners.push(t.map(|i| m[i as usize]));
            }
            if let Some(m) = &nmap {
                out.normal_corners.push(t.map(|i| m[i as usize]));
            }
        }
    }
    Ok(())
}

/// Triangle list of a primitive (glTF 2.0 §3.7.2.1): strips alternate their winding,
/// `p_i = (v_i, v_{i+1+i%2}, v_{i+2-i%2})`; fans are `p_i = (v_{i+1}, v_{i+2}, v_0)`.
fn to_triangles(mode: gltf::mesh::Mode, idx: &[u32]) -> Vec<[u32; 3]> {
    use gltf::mesh::Mode;
    match mode {
        Mode::TriangleStrip => (0..idx.len().saturating_sub(2))
            .map(|i| [idx[i], idx[i + 1 + i % 2], idx[i + 2 - i % 2]])
            .collect(),
        Mode::TriangleFan => {
            (0..idx.len().saturating_sub(2)).map(|i| [idx[i + 1], idx[i + 2], idx[0]]).collect()
        }
        _ => idx.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
    }
}

fn load_buffers(path: &Path, doc: &gltf::Document, blob: Option<Vec<u8>>) -> Result<Vec<Vec<u8>>, IoError> {
    let fail = |m: String| IoError::parse(path, None, m);
    let mut blob = blob;
    let mut out = Vec::new();
    for buffer in doc.buffers() {
        let i = buffer.index();
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => blob.take().ok_or_else(|| {
                fail(format!("buffer {i} refers to a GLB BIN chunk the file does not have"))
            })?,
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                let payload = uri
                    .split_once(";base64,")
                    .map(|(_, p)| p)
                    .ok_or_else(|| fail(format!("buffer {i}: only base64 data URIs are supported")))?;
                crate::base64::decode(payload)
                    .ok_or_else(|| fail(format!("buffer {i}: invalid base64 data URI")))?
            }
            gltf::buffer::Source::Uri(uri) => {
                let rel = percent_decode(uri);
                let file = path.parent().unwrap_or(Path::new("")).join(&rel);
                // at most byteLength bytes: a URI naming /dev/zero or a huge file must not
                // fill the memory (issue 7)
                read_at_most(&file, buffer.length() as u64)
                    .map_err(|e| fail(format!("buffer {i}: cannot read '{}': {e}", file.display())))?
            }
        };
        if data.len() < buffer.length() {
            return Err(fail(format!(
                "truncated buffer {i}: byteLength is {} but only {} bytes are present",
                buffer.length(),
                data.len()
            )));
        }
        out.push(data);
    }
    Ok(out)
}

/// The first `limit` bytes of the regular file `file` (all of it when shorter), without
/// trusting `limit` for the allocation; a device, FIFO or directory is refused.
fn read_at_most(file: &Path, limit: u64) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    if !std::fs::metadata(file)?.is_file() {
        // checked before opening: opening a FIFO would block
        return Err(std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a regular file"));
    }
    let mut out = Vec::new();
    std::fs::File::open(file)?.take(limit).read_to_end(&mut out)?;
    Ok(out)
}

fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let hex = |c: u8| (c as char).to_digit(16);
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Decode an accessor into `count * dims` f64 values (`dims` must match its type).
fn read_accessor(acc: &gltf::Accessor<'_>, buffers: &[Vec<u8>], dims: usize) -> Result<Vec<f64>, String> {
    let n_dims = match acc.dimensions() {
        Dimensions::Scalar => 1,
        Dimensions::Vec2 => 2,
        Dimensions::Vec3 => 3,
        Dimensions::Vec4 => 4,
        d => return Err(format!("accessor {} has type {d:?}", acc.index())),
    };
    if n_dims != dims {
        return Err(format!("accessor {} has {n_dims} components, expected {dims}", acc.index()));
    }
    let ct = acc.data_type();
    let count = acc.count();
    let mut out = match acc.view() {
        Some(view) => {
            let data = view_bytes(&view, buffers)?;
            decode(data, acc.offset(), view.stride(), count, dims, ct, acc.normalized())
                .map_err(|e| format!("accessor {}: {e}", acc.index()))?
        }
        None if acc.sparse().is_some() => {
            // all zeros, then the sparse values; refuse a count no file of this size can mean
            let total = count.checked_mul(dims).ok_or("accessor count overflows")?;
            if total > buffers.iter().map(|b| b.len()).sum::<usize>().saturating_mul(8) + 1024 {
                return Err(format!("accessor {}: count {count} is larger than the file", acc.index()));
            }
            vec![0.0; total]
        }
        None => return Err(format!("accessor {} has no data (no bufferView)", acc.index())),
    };
    if let Some(sparse) = acc.sparse() {
        let sc = sparse.count();
        let iv = sparse.indices().view();
        let it = match sparse.indices().index_type() {
            gltf::accessor::sparse::IndexType::U8 => DataType::U8,
            gltf::accessor::sparse::IndexType::U16 => DataType::U16,
            gltf::accessor::sparse::IndexType::U32 => DataType::U32,
        };
        let idx = decode(view_bytes(&iv, buffers)?, sparse.indices().offset(), None, sc, 1, it, false)
            .map_err(|e| format!("accessor {} sparse indices: {e}", acc.index()))?;
        let vv = sparse.values().view();
        let vals =
            decode(view_bytes(&vv, buffers)?, sparse.values().offset(), None, sc, dims, ct, acc.normalized())
                .map_err(|e| format!("accessor {} sparse values: {e}", acc.index()))?;
        for (k, &i) in idx.iter().enumerate() {
            let i = i as usize;
            if i >= count {
                return Err(format!("accessor {}: sparse index {i} out of range", acc.index()));
            }
            out[i * dims..(i + 1) * dims].copy_from_slice(&vals[k * dims..(k + 1) * dims]);
        }
    }
    Ok(out)
}

fn view_bytes<'b>(view: &gltf::buffer::View<'_>, buffers: &'b [Vec<u8>]) -> Result<&'b [u8], String> {
    let data = buffers.get(view.buffer().index()).ok_or("bufferView refers to a missing buffer")?;
    let end = view.offset().checked_add(view.length()).ok_or("bufferView range overflows")?;
    data.get(view.offset()..end)
        .ok_or_else(|| format!("bufferView {} reaches past the end of its buffer", view.index()))
}

fn decode(
    data: &[u8],
    offset: usize,
    stride: Option<usize>,
    count: usize,
    dims: usize,
    ct: DataType,
    normalized: bool,
) -> Result<Vec<f64>, String> {
    let size = ct.size();
    let elem = size * dims;
    let stride = stride.unwrap_or(elem);
    if stride < elem {
        return Err(format!("byteStride {stride} is smaller than the element ({elem} bytes)"));
    }
    if count == 0 {
        return Ok(Vec::new());
    }
    let need = (count as u64 - 1)
        .checked_mul(stride as u64)
        .and_then(|x| x.checked_add(elem as u64 + offset as u64))
        .ok_or("accessor range overflows")?;
    if need > data.len() as u64 {
        return Err(format!(
            "needs {need} bytes but its bufferView has {} (truncated or lying file)",
            data.len()
        ));
    }
    let mut out = Vec::with_capacity(count * dims);
    for i in 0..count {
        let base = offset + i * stride;
        for c in 0..dims {
            let o = base + c * size;
            let b = &data[o..o + size];
            let x = match ct {
                DataType::I8 => {
                    let v = b[0] as i8 as f64;
                    if normalized {
                        (v / 127.0).max(-1.0)
                    } else {
                        v
                    }
                }
                DataType::U8 => {
                    let v = b[0] as f64;
                    if normalized {
                        v / 255.0
                    } else {
                        v
                    }
                }
                DataType::I16 => {
                    let v = i16::from_le_bytes([b[0], b[1]]) as f64;
                    if normalized {
                        (v / 32767.0).max(-1.0)
                    } else {
                        v
                    }
                }
                DataType::U16 => {
                    let v = u16::from_le_bytes([b[0], b[1]]) as f64;
                    if normalized {
                        v / 65535.0
                    } else {
                        v
                    }
                }
                DataType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                DataType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            };
            out.push(x);
        }
    }
    Ok(out)
}

fn identity() -> M4 {
    let mut m = [[0.0; 4]; 4];
    for (i, c) in m.iter_mut().enumerate() {
        c[i] = 1.0;
    }
    m
}

fn mul(a: &M4, b: &M4) -> M4 {
    let mut m = [[0.0; 4]; 4];
    for (c, col) in m.iter_mut().enumerate() {
        for (r, x) in col.iter_mut().enumerate() {
            *x = (0..4).map(|k| a[k][r] * b[c][k]).sum();
        }
    }
    m
}

/// The node's local matrix; TRS composed in f64 (T * R * S).
fn local(t: gltf::scene::Transform) -> M4 {
    match t {
        gltf::scene::Transform::Matrix { matrix } => matrix.map(|c| c.map(|x| x as f64)),
        gltf::scene::Transform::Decomposed { translation: tr, rotation: q, scale: s } => {
            let [x, y, z, w] = q.map(|v| v as f64);
            let n = (x * x + y * y + z * z + w * w).sqrt();
            let (x, y, z, w) = if n > 0.0 { (x / n, y / n, z / n, w / n) } else { (0.0, 0.0, 0.0, 1.0) };
            let r = [
                [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + z * w), 2.0 * (x * z - y * w)],
                [2.0 * (x * y - z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z + x * w)],
                [2.0 * (x * z + y * w), 2.0 * (y * z - x * w), 1.0 - 2.0 * (x * x + y * y)],
            ];
            let mut m = identity();
            for c in 0..3 {
                for row in 0..3 {
                    m[c][row] = r[c][row] * s[c] as f64;
                }
                m[3][c] = tr[c] as f64;
            }
            m
        }
    }
}

fn transform_point(m: &M4, p: [f64; 3]) -> [f64; 3] {
    let mut o = [0.0; 3];
    for (r, x) in o.iter_mut().enumerate() {
        *x = m[0][r] * p[0] + m[1][r] * p[1] + m[2][r] * p[2] + m[3][r];
    }
    o
}

fn det3(m: &M4) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[2][1] * m[1][2]) - m[1][0] * (m[0][1] * m[2][2] - m[2][1] * m[0][2])
        + m[2][0] * (m[0][1] * m[1][2] - m[1][1] * m[0][2])
}

/// Cofactor matrix of the upper 3x3 (= det * inverse-transpose; the scale is normalized away).
fn normal_matrix(m: &M4) -> [[f64; 3]; 3] {
    let a = |c: usize, r: usize| m[c][r];
    let mut n = [[0.0; 3]; 3]; // n[row][col]
    for (r, row) in n.iter_mut().enumerate() {
        for (c, x) in row.iter_mut().enumerate() {
            let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
            let (c1, c2) = ((c + 1) % 3, (c + 2) % 3);
            *x = a(c1, r1) * a(c2, r2) - a(c2, r1) * a(c1, r2);
        }
    }
    n
}

fn transform_normal(n: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    let o = [0, 1, 2].map(|r| n[r][0] * v[0] + n[r][1] * v[1] + n[r][2] * v[2]);
    let len = (o[0] * o[0] + o[1] * o[1] + o[2] * o[2]).sqrt();
    if len > 0.0 {
        o.map(|x| x / len)
    } else {
        o
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trs_and_normals() {
        // rotation of 90 degrees about z, scale 2, translation (1, 0, 0)
        let h = std::f32::consts::FRAC_1_SQRT_2;
        let m = local(gltf::scene::Transform::Decomposed {
            translation: [1.0, 0.0, 0.0],
            rotation: [0.0, 0.0, h, h],
            scale: [2.0, 2.0, 2.0],
        });
        let p = transform_point(&m, [1.0, 0.0, 0.0]);
        assert!((p[0] - 1.0).abs() < 1e-6 && (p[1] - 2.0).abs() < 1e-6 && p[2].abs() < 1e-12, "{p:?}");
        let n = transform_normal(&normal_matrix(&m), [1.0, 0.0, 0.0]);
        assert!(n[0].abs() < 1e-6 && (n[1] - 1.0).abs() < 1e-6, "{n:?}");
        // a mirror has a negative determinant, non-uniform scale keeps normals perpendicular
        let mut s = identity();
        s[0][0] = -1.0;
        assert!(det3(&s) < 0.0);
        s[0][0] = 4.0;
        let n = transform_normal(&normal_matrix(&s), [1.0, 1.0, 0.0]);
        let t = transform_point(&s, [1.0, -1.0, 0.0]); // a tangent stays perpendicular
        assert!((n[0] * t[0] + n[1] * t[1]).abs() < 1e-12);
    }

    #[test]
    fn decode_handles_strides_and_normalized() {
        let data = [255u8, 0, 9, 9, 128, 127, 9, 9];
        let v = decode(&data, 0, Some(4), 2, 2, DataType::U8, true).unwrap();
        assert_eq!(v, vec![1.0, 0.0, 128.0 / 255.0, 127.0 / 255.0]);
        assert!(decode(&data, 0, Some(4), 3, 2, DataType::U8, true).is_err());
        assert!(decode(&data, 0, Some(1), 1, 2, DataType::U8, true).is_err());
        assert!(decode(&data, 0, None, usize::MAX, 2, DataType::U8, true).is_err());
    }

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
    fn required_draco_or_meshopt_is_an_unsupported_extension_error_naming_the_file() {
        for name in UNSUPPORTED {
            let bytes = edited(&tri(), |v| {
                v["extensionsUsed"] = serde_json::json!([name]);
                v["extensionsRequired"] = serde_json::json!([name]);
            });
            let e = read_gltf(Path::new("dir/c.gltf"), &bytes).unwrap_err();
            assert!(matches!(&e, IoError::UnsupportedExtension { name: n, .. } if n == name), "{e}");
            assert_eq!(
                e.to_string(),
                format!("dir/c.gltf: unsupported glTF extension {name} (decompress the file first)")
            );
        }
    }

    #[test]
    fn strips_and_fans() {
        use gltf::mesh::Mode;
        let idx = [0, 1, 2, 3, 4];
        assert_eq!(to_triangles(Mode::TriangleStrip, &idx), vec![[0, 1, 2], [1, 3, 2], [2, 3, 4]]);
        assert_eq!(to_triangles(Mode::TriangleFan, &idx), vec![[1, 2, 0], [2, 3, 0], [3, 4, 0]]);
        assert!(to_triangles(Mode::TriangleFan, &idx[..2]).is_empty());
        assert_eq!(to_triangles(Mode::Triangles, &idx), vec![[0, 1, 2]]);
    }

    #[test]
    fn percent_decoding() {
        assert_eq!(percent_decode("my%20mesh.bin"), "my mesh.bin");
        assert_eq!(percent_decode("a%2"), "a%2");
    }
}

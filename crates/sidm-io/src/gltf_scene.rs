//! A glTF 2.0 scene kept whole for decimation (issue 20): the JSON document as read, plus
//! one [`Mesh`] per glTF mesh in that mesh's own space, so the writer
//! (`gltf_scene_write.rs`) can put lighter meshes back into the same scene.
//!
//! ```text
//! src = open(file)                         (gltf_source.rs: JSON, validation, bufferViews)
//! nodes: parent of each node (one at most), world = world(parent) * local   (f64)
//! for each glTF mesh m:
//!     for each primitive p:
//!         not triangles (points, lines)       -> left in the file as it is
//!         an extension that may depend on the vertices (not KHR_materials_variants,
//!         not KHR_draco_mesh_compression's uncompressed fallback) -> m kept as it is
//!         triangles -> slot s = p: faces (strips and fans as lists), corners:
//!             POSITION welded by value across m's primitives (seams, not borders)
//!             NORMAL -> normals, TEXCOORD_0 -> uv, COLOR_n, TEXCOORD_n>=1, TANGENT,
//!             JOINTS_n / WEIGHTS_n, _CUSTOM, targets[t].POSITION|NORMAL|TANGENT
//!             -> Mesh::extra streams (Semantic), each welded by value
//!             a stream another primitive of m has but p lacks: its neutral value
//!     faces -> material slot (one per triangle primitive; a boundary is a seam)
//!     JOINTS_n of m < joint count of the skin of every node instancing m, else Err
//! ```
//!
//! Values are dequantized (KHR_mesh_quantization: normalized integers to floats, plain
//! integers as they are; the dequantizing transform stays in the node, so a mesh's own
//! space is the quantized grid). A stream keeps the encoding of its source (COLOR_0 as
//! normalized u8 comes back as normalized u8) where glTF's core allows it for that
//! semantic, else f32. Nothing here drops data silently: a mesh sidm cannot rebuild is
//! marked `keep` with the reason, and written back byte for byte.

use crate::gltf_accessor::{dims_of, read_accessor};
use crate::gltf_source::Source;
use crate::gltf_transform::{identity, local, mul, stretch, transform_point, M4};
use crate::weld::Welder;
use crate::welded_mesh::{Welded, WeldedMesh};
use crate::IoError;
use gltf::accessor::DataType;
use sidm_mesh::{Attribute, Encoding, Materials, Mesh, Semantic};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// A glTF file read as a scene: [`read_gltf_scene`].
#[derive(Debug, Clone)]
pub struct GltfScene {
    /// The file read (external images are resolved against its folder).
    pub path: PathBuf,
    /// One entry per glTF mesh, in file order.
    pub meshes: Vec<SceneMesh>,
    /// One entry per glTF node, in file order.
    pub nodes: Vec<SceneNode>,
    /// What the reader left as it is, one sentence each.
    pub notes: Vec<String>,
    pub(crate) json: serde_json::Value,
    pub(crate) doc: gltf::Document,
    pub(crate) views: Vec<Vec<u8>>,
}

/// One glTF mesh.
#[derive(Debug, Clone)]
pub struct SceneMesh {
    /// Index in the file's `meshes`.
    pub index: usize,
    /// The mesh's name, or `mesh_<index>`.
    pub name: String,
    /// Every triangle primitive of the mesh, in the mesh's own space (not cleaned; faces
    /// in primitive order; `materials` has one slot per primitive when there are several).
    pub mesh: Mesh,
    /// Why the mesh cannot be rebuilt (it is written back as it is), if so.
    pub keep: Option<String>,
    /// The nodes that instance the mesh.
    pub instances: Vec<usize>,
    pub(crate) slots: Vec<Slot>,
    /// Primitives that are not triangles (left in the file as they are), with their mode.
    pub(crate) skipped: Vec<(usize, gltf::mesh::Mode)>,
}

/// One node.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneNode {
    pub name: Option<String>,
    pub mesh: Option<usize>,
    pub parent: Option<usize>,
    /// Model matrix (column-major), the product of the local transforms from the root.
    pub world: M4,
}

/// A triangle primitive of a mesh: what it had, so the writer writes the same attributes.
#[derive(Debug, Clone)]
pub(crate) struct Slot {
    /// Index in the glTF mesh's `primitives`.
    pub prim: usize,
    pub material: Option<usize>,
    pub uv: bool,
    pub normal: bool,
    /// The further streams of the primitive (morph deltas included), in its order.
    pub streams: Vec<Semantic>,
    /// The UV set of its material's normal map, if it has one.
    pub normal_map: Option<u32>,
}

/// Read a `.gltf` / `.glb` as a scene (see the module docs). Errors name the file and the
/// mesh, primitive or accessor at fault.
pub fn read_gltf_scene(path: &Path) -> Result<GltfScene, IoError> {
    let bytes = crate::read_bytes(path)?;
    read_gltf_scene_bytes(path, &bytes)
}

/// [`read_gltf_scene`] of bytes already in memory (`path` names the file in errors and is
/// the folder external buffers are relative to).
pub fn read_gltf_scene_bytes(path: &Path, bytes: &[u8]) -> Result<GltfScene, IoError> {
    let src = crate::gltf_source::open(path, bytes)?;
    let fail = |m: String| IoError::parse(path, None, m);
    let nodes = read_nodes(&src.doc).map_err(fail)?;
    let mut notes = Vec::new();
    let mut meshes = Vec::with_capacity(src.doc.meshes().len());
    for m in src.doc.meshes() {
        let instances: Vec<usize> =
            nodes.iter().enumerate().filter(|(_, n)| n.mesh == Some(m.index())).map(|(i, _)| i).collect();
        let mut sm = read_mesh(&src, &m, joint_limit(&src, &instances), &mut notes).map_err(fail)?;
        sm.instances = instances;
        meshes.push(sm);
    }
    Ok(GltfScene {
        path: path.to_path_buf(),
        meshes,
        nodes,
        notes,
        json: src.json,
        doc: src.doc,
        views: src.views,
    })
}

impl GltfScene {
    /// Bounding-box diagonal of every mesh instance in world space (0 without any).
    pub fn world_diagonal(&self) -> f64 {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for m in &self.meshes {
            let used = m.mesh.used_vertices();
            for &n in &m.instances {
                let w = &self.nodes[n].world;
                for (p, _) in m.mesh.positions.iter().zip(&used).filter(|(_, &u)| u) {
                    let q = transform_point(w, *p);
                    for k in 0..3 {
                        lo[k] = lo[k].min(q[k]);
                        hi[k] = hi[k].max(q[k]);
                    }
                }
            }
        }
        if lo[0] > hi[0] {
            return 0.0;
        }
        ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2) + (hi[2] - lo[2]).powi(2)).sqrt()
    }

    /// How far the instances of mesh `m` stretch its own space at most (the largest
    /// singular value over their world matrices; 1 for a mesh no node instances): a
    /// distance `d` in the mesh is at most `d * stretch` in the world.
    pub fn instance_stretch(&self, m: usize) -> f64 {
        let s = self.meshes[m].instances.iter().map(|&n| stretch(&self.nodes[n].world)).fold(0.0, f64::max);
        if self.meshes[m].instances.is_empty() {
            1.0
        } else {
            s
        }
    }

    /// The file's JSON document (read only).
    pub fn json(&self) -> &serde_json::Value {
        &self.json
    }

    /// The values of accessor `index` (every component type decoded to f64, sparse
    /// substituted), `None` past the last accessor.
    pub fn accessor_values(&self, index: usize) -> Option<Result<Vec<f64>, String>> {
        let acc = self.doc.accessors().nth(index)?;
        let dims = match acc.dimensions() {
            gltf::accessor::Dimensions::Mat2 => 4,
            gltf::accessor::Dimensions::Mat3 => 9,
            gltf::accessor::Dimensions::Mat4 => 16,
            _ => dims_of(&acc).unwrap_or(1),
        };
        Some(crate::gltf_accessor::read_accessor_any(&acc, &self.views, dims))
    }
}

/// Parents from the `children` lists (one parent at most), world matrices from the roots.
fn read_nodes(doc: &gltf::Document) -> Result<Vec<SceneNode>, String> {
    let n = doc.nodes().len();
    let mut parent: Vec<Option<usize>> = vec![None; n];
    for node in doc.nodes() {
        for c in node.children() {
            if let Some(p) = parent[c.index()] {
                return Err(format!(
                    "node {} is a child of nodes {p} and {} (one parent at most)",
                    c.index(),
                    node.index()
                ));
            }
            parent[c.index()] = Some(node.index());
        }
    }
    let locals: Vec<M4> = doc.nodes().map(|n| local(n.transform())).collect();
    let mut world: Vec<Option<M4>> = vec![None; n];
    for i in 0..n {
        // walk up to a node whose world is known (or a root), then down again
        let mut chain = vec![i];
        while let Some(p) = parent[*chain.last().expect("non-empty")] {
            if world[p].is_some() {
                break;
            }
            chain.push(p);
            if chain.len() > 256 {
                return Err("node hierarchy deeper than 256 levels (a cycle?)".into());
            }
        }
        for &k in chain.iter().rev() {
            if world[k].is_none() {
                let up = parent[k].and_then(|p| world[p]).unwrap_or_else(identity);
                world[k] = Some(mul(&up, &locals[k]));
            }
        }
    }
    Ok(doc
        .nodes()
        .map(|node| SceneNode {
            name: node.name().map(str::to_owned),
            mesh: node.mesh().map(|m| m.index()),
            parent: parent[node.index()],
            world: world[node.index()].unwrap_or_else(identity),
        })
        .collect())
}

/// Primitive extensions that do not depend on the vertices (a rebuilt primitive keeps
/// them), and the one whose data is an alternative encoding (dropped when rebuilt: the
/// uncompressed fallback is what was read).
const PRIMITIVE_EXTENSIONS_KEPT: &[&str] = &["KHR_materials_variants"];
const PRIMITIVE_EXTENSIONS_DROPPED: &[&str] = &[crate::gltf_source::DRACO];

/// The skin with the fewest joints among the instances of a mesh: (node, skin, joints).
type JointLimit = Option<(usize, usize, usize)>;

fn joint_limit(src: &Source, instances: &[usize]) -> JointLimit {
    instances
        .iter()
        .filter_map(|&n| {
            src.doc.nodes().nth(n).and_then(|node| node.skin()).map(|s| (n, s.index(), s.joints().len()))
        })
        .min_by_key(|l| l.2)
}

fn read_mesh(
    src: &Source,
    m: &gltf::Mesh<'_>,
    joints: JointLimit,
    notes: &mut Vec<String>,
) -> Result<SceneMesh, String> {
    let name = m.name().map_or_else(|| format!("mesh_{}", m.index()), str::to_owned);
    let mut b = MeshBuilder::default();
    let mut keep = None;
    let mut skipped = Vec::new();
    for prim in m.primitives() {
        let at = format!("mesh {} primitive {}", m.index(), prim.index());
        use gltf::mesh::Mode;
        let mode = prim.mode();
        if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
            notes.push(format!("{at}: mode {mode:?} left as it is (triangles only)"));
            skipped.push((prim.index(), mode));
            continue;
        }
        let raw = &src.json["meshes"][m.index()]["primitives"][prim.index()];
        if let Some(e) = raw["extensions"].as_object().and_then(|e| {
            e.keys().find(|k| {
                !PRIMITIVE_EXTENSIONS_KEPT.contains(&k.as_str())
                    && !PRIMITIVE_EXTENSIONS_DROPPED.contains(&k.as_str())
            })
        }) {
            keep.get_or_insert_with(|| {
                format!("{at} has the extension {e}, which may depend on its vertices")
            });
        }
        if let Some(reason) = b.add_primitive(src, &prim, &at, joints)? {
            keep.get_or_insert(reason);
        }
    }
    if b.slots.is_empty() {
        keep.get_or_insert_with(|| "no triangle primitive".into());
    }
    if let Some(k) = &keep {
        notes.push(format!("mesh {} '{name}' is written back as it is: {k}", m.index()));
    }
    let (mesh, slots) = b.finish();
    Ok(SceneMesh { index: m.index(), name, mesh, keep, instances: Vec::new(), slots, skipped })
}

/// A further stream being built: values welded by bits, one corner triple per face.
struct Stream {
    semantic: Semantic,
    encoding: Option<Encoding>,
    dim: usize,
    index: HashMap<Vec<u64>, u32>,
    values: Vec<f64>,
    corners: Vec<[u32; 3]>,
}

impl Stream {
    fn insert(&mut self, v: &[f64]) -> u32 {
        let key: Vec<u64> = v.iter().map(|&x| if x == 0.0 { 0 } else { x.to_bits() }).collect();
        let next = (self.values.len() / self.dim) as u32;
        let values = &mut self.values;
        *self.index.entry(key).or_insert_with(|| {
            values.extend_from_slice(v);
            next
        })
    }
}

/// The value a primitive without the stream gets: no colour change, no extra UV, a unit
/// tangent, joint 0 with weight 1, no morph delta.
fn neutral(semantic: &Semantic, dim: usize) -> Vec<f64> {
    let mut v = vec![0.0; dim];
    match semantic {
        Semantic::Color(_) => v.iter_mut().for_each(|x| *x = 1.0),
        Semantic::Tangent => {
            v[0] = 1.0;
            v[dim - 1] = 1.0;
        }
        Semantic::Weights(_) => v[0] = 1.0,
        _ => {}
    }
    v
}

#[derive(Default)]
struct MeshBuilder {
    /// The primitives' faces, welded; `face_slot` indexes `slots`.
    mesh: WeldedMesh,
    streams: Vec<Stream>,
    slots: Vec<Slot>,
}

/// The per-vertex values of one primitive, by stream.
struct PrimData {
    positions: Vec<f64>,
    uv: Option<Vec<f64>>,
    normals: Option<Vec<f64>>,
    /// (semantic, encoding, dim, values)
    streams: Vec<(Semantic, Encoding, usize, Vec<f64>)>,
}

impl MeshBuilder {
    /// Add one triangle primitive; `Some(reason)` when the mesh cannot be rebuilt.
    fn add_primitive(
        &mut self,
        src: &Source,
        prim: &gltf::Primitive<'_>,
        at: &str,
        joints: JointLimit,
    ) -> Result<Option<String>, String> {
        let Some(pos_acc) = prim.get(&gltf::Semantic::Positions) else {
            return Ok(Some(format!("{at} has no POSITION")));
        };
        if !allowed(&gltf::Semantic::Positions, pos_acc.data_type(), pos_acc.normalized(), false) {
            return Err(format!(
                "{at}: POSITION accessor {} has componentType {:?} (not allowed for POSITION, even with KHR_mesh_quantization)",
                pos_acc.index(),
                pos_acc.data_type()
            ));
        }
        let positions = read_accessor(&pos_acc, &src.views, 3).map_err(|e| format!("{at}: POSITION {e}"))?;
        let count = positions.len() / 3;
        let (data, reason) = read_prim_data(src, prim, at, positions, count, joints)?;
        let indices: Vec<u32> = match prim.indices() {
            Some(a) => {
                let v = read_accessor(&a, &src.views, 1).map_err(|e| format!("{at}: indices {e}"))?;
                let mut idx = Vec::with_capacity(v.len());
                for x in v {
                    if !(x >= 0.0 && x < count as f64) {
                        return Err(format!("{at}: index {x} out of range ({count} vertices)"));
                    }
                    idx.push(x as u32);
                }
                idx
            }
            None => (0..count as u32).collect(),
        };
        let triangles = to_triangles(prim.mode(), &indices);
        self.push(prim, data, &triangles, at)?;
        Ok(reason)
    }

    /// Weld the primitive's values and append its faces as a new slot.
    fn push(
        &mut self,
        prim: &gltf::Primitive<'_>,
        d: PrimData,
        triangles: &[[u32; 3]],
        at: &str,
    ) -> Result<(), String> {
        let before = self.mesh.faces.len();
        if let Some(v) = d.positions.chunks_exact(3).position(|p| !p.iter().all(|x| x.is_finite())) {
            return Err(format!("{at}: vertex {v} has a non-finite coordinate"));
        }
        let w = &mut self.mesh;
        let vmap =
            w.weld_positions(d.positions.len() / 3, d.positions.chunks_exact(3).map(|p| [p[0], p[1], p[2]]));
        let uvmap = d.uv.as_ref().map(|uv| w.weld_uvs(0, uv.chunks_exact(2).map(|t| [t[0], t[1]])));
        let nmap =
            d.normals.as_ref().map(|n| w.weld_normals(0, n.chunks_exact(3).map(|t| [t[0], t[1], t[2]])));
        let slot = self.slots.len() as u32;
        for &t in triangles {
            w.faces.push(t.map(|i| vmap[i as usize]));
            w.face_slot.push(slot);
        }
        let added = triangles.len();
        fill(&mut w.uv_corners, before, added, &uvmap, triangles, &mut w.uv, [0.0, 0.0]);
        fill(&mut w.normal_corners, before, added, &nmap, triangles, &mut w.normals, [0.0, 0.0, 1.0]);
        let mut names = Vec::with_capacity(d.streams.len());
        for (semantic, encoding, dim, values) in &d.streams {
            let s = self.stream(semantic, *dim, before);
            s.encoding = Some(match s.encoding {
                Some(e) if e != *encoding => Encoding::F32,
                _ => *encoding,
            });
            let map: Vec<u32> =
                values.chunks_exact(*dim).map(|v| s.insert(&pad(v, s.dim, semantic))).collect();
            s.corners.extend(triangles.iter().map(|t| t.map(|i| map[i as usize])));
            names.push(semantic.clone());
        }
        for s in &mut self.streams {
            if s.corners.len() < self.mesh.faces.len() {
                let n = s.insert(&neutral(&s.semantic, s.dim));
                s.corners.resize(self.mesh.faces.len(), [n; 3]);
            }
        }
        self.slots.push(Slot {
            prim: prim.index(),
            material: prim.material().index(),
            uv: d.uv.is_some(),
            normal: d.normals.is_some(),
            streams: names,
            normal_map: prim.material().normal_texture().map(|t| t.tex_coord()),
        });
        Ok(())
    }

    /// The stream of `semantic` (new: neutral values for the `before` faces already read).
    fn stream(&mut self, semantic: &Semantic, dim: usize, before: usize) -> &mut Stream {
        let i = match self.streams.iter().position(|s| &s.semantic == semantic) {
            Some(i) => i,
            None => {
                let mut s = Stream {
                    semantic: semantic.clone(),
                    encoding: None,
                    dim,
                    index: HashMap::new(),
                    values: Vec::new(),
                    corners: Vec::new(),
                };
                if before > 0 {
                    let n = s.insert(&neutral(semantic, dim));
                    s.corners.resize(before, [n; 3]);
                }
                self.streams.push(s);
                self.streams.len() - 1
            }
        };
        let s = &mut self.streams[i];
        if dim > s.dim {
            // a VEC4 colour after VEC3 ones: alpha 1 for the earlier values
            let old = std::mem::take(&mut s.values);
            let n = old.len() / s.dim;
            s.index.clear();
            let from = s.dim;
            s.dim = dim;
            for k in 0..n {
                let v = pad(&old[k * from..(k + 1) * from], dim, semantic);
                s.insert(&v);
            }
        }
        s
    }

    fn finish(self) -> (Mesh, Vec<Slot>) {
        let n = self.mesh.faces.len();
        let Welded { positions, faces, uv, normals, face_slot } = self.mesh.finish();
        let materials = (self.slots.len() > 1).then(|| Materials {
            names: self.slots.iter().map(|s| format!("primitive_{}", s.prim)).collect(),
            face: face_slot,
            source: sidm_mesh::MaterialSource::Names,
        });
        let extra = self
            .streams
            .into_iter()
            .map(|s| Attribute {
                semantic: s.semantic,
                encoding: s.encoding.unwrap_or_default(),
                dim: s.dim,
                values: s.values,
                corners: s.corners,
            })
            .collect();
        debug_assert!(uv.as_ref().is_none_or(|w| w.corners.len() == n));
        (Mesh { positions, faces, uv, normals, materials, groups: None, extra }, self.slots)
    }
}

/// `v` widened to `dim` channels (a colour's alpha: 1).
fn pad(v: &[f64], dim: usize, semantic: &Semantic) -> Vec<f64> {
    let mut out = v.to_vec();
    let fill = if matches!(semantic, Semantic::Color(_)) { 1.0 } else { 0.0 };
    out.resize(dim, fill);
    out
}

/// Corners of a wedge stream for the `added` faces after `before`: from the primitive's
/// map, or the neutral value for a primitive without the stream (and earlier faces without
/// it when the stream first appears).
fn fill<const N: usize>(
    corners: &mut Vec<[u32; 3]>,
    before: usize,
    added: usize,
    map: &Option<Vec<u32>>,
    triangles: &[[u32; 3]],
    welder: &mut Option<Welder<N>>,
    neutral: [f64; N],
) {
    match map {
        Some(m) => {
            if corners.len() < before {
                let w = welder.get_or_insert_with(|| Welder::with_capacity(0));
                let n = w.insert(neutral);
                corners.resize(before, [n; 3]);
            }
            corners.extend(triangles.iter().map(|t| t.map(|i| m[i as usize])));
        }
        None => {
            if let Some(w) = welder.as_mut() {
                let n = w.insert(neutral);
                corners.resize(before + added, [n; 3]);
            }
        }
    }
}

/// What an accessor's component type becomes in a stream: the source's encoding where
/// core glTF allows it for the semantic, else f32.
fn encoding(semantic: &Semantic, ct: DataType, normalized: bool) -> Encoding {
    let e = match (ct, normalized) {
        (DataType::U8, true) => Encoding::U8Norm,
        (DataType::U16, true) => Encoding::U16Norm,
        (DataType::I8, true) => Encoding::I8Norm,
        (DataType::I16, true) => Encoding::I16Norm,
        (DataType::U8, false) => Encoding::U8,
        (DataType::U16, false) => Encoding::U16,
        _ => Encoding::F32,
    };
    let core = match semantic {
        Semantic::Color(_) | Semantic::TexCoord(_) | Semantic::Weights(_) => {
            matches!(e, Encoding::U8Norm | Encoding::U16Norm)
        }
        Semantic::Joints(_) => matches!(e, Encoding::U8 | Encoding::U16),
        Semantic::Custom(_) => true,
        _ => false,
    };
    if core {
        e
    } else {
        Encoding::F32
    }
}

/// Component types glTF 2.0 and KHR_mesh_quantization allow for an attribute.
fn allowed(semantic: &gltf::Semantic, ct: DataType, normalized: bool, morph: bool) -> bool {
    use gltf::Semantic as S;
    use DataType::*;
    match semantic {
        S::Positions | S::Normals | S::Tangents if morph => ct == F32 || matches!(ct, I8 | I16),
        S::Positions => ct == F32 || matches!(ct, I8 | U8 | I16 | U16),
        S::Normals | S::Tangents => ct == F32 || (normalized && matches!(ct, I8 | I16)),
        S::TexCoords(_) => ct == F32 || matches!(ct, I8 | U8 | I16 | U16),
        S::Colors(_) | S::Weights(_) => ct == F32 || (normalized && matches!(ct, U8 | U16)),
        S::Joints(_) => !normalized && matches!(ct, U8 | U16),
        S::Extras(_) => true,
    }
}

fn to_semantic(s: &gltf::Semantic) -> Option<Semantic> {
    use gltf::Semantic as S;
    Some(match s {
        S::Positions | S::Normals | S::TexCoords(0) => return None,
        S::Tangents => Semantic::Tangent,
        S::Colors(n) => Semantic::Color(*n),
        S::TexCoords(n) => Semantic::TexCoord(*n),
        S::Joints(n) => Semantic::Joints(*n),
        S::Weights(n) => Semantic::Weights(*n),
        S::Extras(name) => Semantic::Custom(format!("_{name}")),
    })
}

/// Every attribute of the primitive but POSITION, checked and decoded, and a reason to keep
/// the mesh as it is when an attribute cannot be a [`Mesh`] stream (it is left out).
fn read_prim_data(
    src: &Source,
    prim: &gltf::Primitive<'_>,
    at: &str,
    positions: Vec<f64>,
    count: usize,
    joints: JointLimit,
) -> Result<(PrimData, Option<String>), String> {
    let mut reason = None;
    let mut d = PrimData { positions, uv: None, normals: None, streams: Vec::new() };
    for (s, acc) in prim.attributes() {
        let name = s.to_string();
        check_component_type(&s, &acc, at, &name, false)?;
        if s == gltf::Semantic::Positions {
            continue;
        }
        let Some(dims) = dims_of(&acc) else {
            reason.get_or_insert_with(|| format!("{at}: {name} has the matrix type {:?}", acc.dimensions()));
            continue;
        };
        let dims = stream_dims(&s, dims);
        let v = read_vertex_values(src, &acc, at, &name, dims, count)?;
        if let (gltf::Semantic::Joints(_), Some((node, skin, n))) = (&s, joints) {
            if let Some(&j) = v.iter().find(|&&j| j >= n as f64) {
                return Err(format!(
                    "{at}: {name} accessor {} refers to joint {j}, but skin {skin} of node {node} has {n} joints",
                    acc.index()
                ));
            }
        }
        match to_semantic(&s) {
            None if s == gltf::Semantic::Normals => d.normals = Some(v),
            None => d.uv = Some(v),
            Some(sem) => {
                let enc = encoding(&sem, acc.data_type(), acc.normalized());
                d.streams.push((sem, enc, dims, v));
            }
        }
    }
    read_morph_targets(src, prim, at, count, &mut d.streams)?;
    Ok((d, reason))
}

/// The morph targets' POSITION, NORMAL and TANGENT displacements as f32 streams.
fn read_morph_targets(
    src: &Source,
    prim: &gltf::Primitive<'_>,
    at: &str,
    count: usize,
    streams: &mut Vec<(Semantic, Encoding, usize, Vec<f64>)>,
) -> Result<(), String> {
    for (t, target) in prim.morph_targets().enumerate() {
        let t = t as u32;
        let parts = [
            (target.positions(), gltf::Semantic::Positions, Semantic::MorphPosition(t)),
            (target.normals(), gltf::Semantic::Normals, Semantic::MorphNormal(t)),
            (target.tangents(), gltf::Semantic::Tangents, Semantic::MorphTangent(t)),
        ];
        for (acc, s, sem) in parts {
            let Some(acc) = acc else { continue };
            let name = format!("target {t} {}", s.to_string());
            check_component_type(&s, &acc, at, &name, true)?;
            let v = read_vertex_values(src, &acc, at, &name, 3, count)?;
            streams.push((sem, Encoding::F32, 3, v));
        }
    }
    Ok(())
}

/// The components per vertex a stream of semantic `s` is read with, from an accessor of
/// `dims` components (colors keep 3 or 4, custom attributes their own).
fn stream_dims(s: &gltf::Semantic, dims: usize) -> usize {
    match s {
        gltf::Semantic::Normals => 3,
        gltf::Semantic::Tangents | gltf::Semantic::Joints(_) | gltf::Semantic::Weights(_) => 4,
        gltf::Semantic::TexCoords(_) => 2,
        gltf::Semantic::Colors(_) if dims == 3 || dims == 4 => dims,
        gltf::Semantic::Colors(_) => 4,
        gltf::Semantic::Extras(_) | gltf::Semantic::Positions => dims,
    }
}

/// The accessor's values as `dims` f64 per vertex: `count` vertices, all finite.
fn read_vertex_values(
    src: &Source,
    acc: &gltf::Accessor<'_>,
    at: &str,
    name: &str,
    dims: usize,
    count: usize,
) -> Result<Vec<f64>, String> {
    let v = read_accessor(acc, &src.views, dims).map_err(|e| format!("{at}: {name} {e}"))?;
    if v.len() / dims != count {
        return Err(format!(
            "{at}: {name} accessor {} has {} values for {count} vertices",
            acc.index(),
            v.len() / dims
        ));
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(format!("{at}: {name} accessor {} has a non-finite value ({x})", acc.index()));
    }
    Ok(v)
}

/// The accessor's componentType is allowed for semantic `s` (with KHR_mesh_quantization;
/// `morph`: in a morph target).
fn check_component_type(
    s: &gltf::Semantic,
    acc: &gltf::Accessor<'_>,
    at: &str,
    name: &str,
    morph: bool,
) -> Result<(), String> {
    if allowed(s, acc.data_type(), acc.normalized(), morph) {
        return Ok(());
    }
    Err(format!(
        "{at}: {name} accessor {} has componentType {:?}{} (not allowed for {name}, even with KHR_mesh_quantization)",
        acc.index(),
        acc.data_type(),
        if acc.normalized() { " normalized" } else { "" }
    ))
}

/// Triangle list of a primitive (glTF 2.0 §3.7.2.1): strips alternate their winding,
/// `p_i = (v_i, v_{i+1+i%2}, v_{i+2-i%2})`; fans are `p_i = (v_{i+1}, v_{i+2}, v_0)`.
pub(crate) fn to_triangles(mode: gltf::mesh::Mode, idx: &[u32]) -> Vec<[u32; 3]> {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_fans() {
        use gltf::mesh::Mode;
        let idx = [0, 1, 2, 3, 4];
        assert_eq!(to_triangles(Mode::TriangleStrip, &idx), vec![[0, 1, 2], [1, 3, 2], [2, 3, 4]]);
        assert_eq!(to_triangles(Mode::TriangleFan, &idx), vec![[1, 2, 0], [2, 3, 0], [3, 4, 0]]);
        assert!(to_triangles(Mode::TriangleFan, &idx[..2]).is_empty());
        assert_eq!(to_triangles(Mode::Triangles, &idx), vec![[0, 1, 2]]);
    }
}

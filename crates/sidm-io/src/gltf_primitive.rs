//! One rebuilt glTF triangle primitive: the faces of one material slot of a [`Mesh`],
//! un-welded into glTF vertices and encoded as accessors (glTF 2.0 §3.6.2, §3.7.2).
//!
//! ```text
//! for each face of the slot, each corner: key = (position, uv?, normal?, stream values...)
//!     -> glTF vertex (new on first sight), in face order
//! POSITION f32 (min, max) | NORMAL f32 unit | TEXCOORD_0 f32 | each further stream in its
//! encoding (f32, normalized u8/u16, u8/u16 joints): COLOR clamped to [0, 1], TANGENT xyz
//! unit and w = ±1, WEIGHTS summing to 1 (after quantizing, the largest takes the rest)
//! targets[t] = { POSITION (min, max), NORMAL, TANGENT } deltas as the source had them
//! indices u16 (u32 from 65,536 vertices); every element padded to 4 bytes (byteStride)
//! ```

use crate::gltf_bin::{Bin, ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER};
use sidm_mesh::{Attribute, Encoding, Mesh, Semantic};
use std::collections::HashMap;

type Json = serde_json::Value;

const U8: u32 = 5121;
const U16: u32 = 5123;
const U32: u32 = 5125;
const F32: u32 = 5126;

/// The glTF attribute name of a stream, and the morph target it belongs to.
pub(crate) fn attribute_name(s: &Semantic) -> (String, Option<u32>) {
    match s {
        Semantic::Color(n) => (format!("COLOR_{n}"), None),
        Semantic::TexCoord(n) => (format!("TEXCOORD_{n}"), None),
        Semantic::Tangent => ("TANGENT".into(), None),
        Semantic::Joints(n) => (format!("JOINTS_{n}"), None),
        Semantic::Weights(n) => (format!("WEIGHTS_{n}"), None),
        Semantic::MorphPosition(t) => ("POSITION".into(), Some(*t)),
        Semantic::MorphNormal(t) => ("NORMAL".into(), Some(*t)),
        Semantic::MorphTangent(t) => ("TANGENT".into(), Some(*t)),
        Semantic::Custom(name) => (name.clone(), None),
    }
}

/// What one primitive writes.
pub(crate) struct PrimitiveSpec<'a> {
    pub mesh: &'a Mesh,
    /// The faces of the primitive, in order.
    pub faces: Vec<usize>,
    pub uv: bool,
    pub normal: bool,
    /// The further streams, each present in `mesh.extra`.
    pub streams: Vec<&'a Attribute>,
    /// Morph targets of the mesh (the primitive writes this many, empty ones included).
    pub targets: u32,
}

/// The primitive's `attributes`, `indices` and `targets` (accessor indices into `bin`).
pub(crate) struct Encoded {
    pub attributes: serde_json::Map<String, Json>,
    pub indices: usize,
    pub targets: Vec<Json>,
}

/// Encode the primitive's accessors into `bin`.
pub(crate) fn encode_primitive(spec: &PrimitiveSpec<'_>, bin: &mut Bin) -> Encoded {
    let m = spec.mesh;
    let (verts, tris) = unweld(spec);
    let mut attributes = serde_json::Map::new();
    let positions: Vec<f64> = verts.iter().flat_map(|v| m.positions[v[0] as usize]).collect();
    attributes.insert("POSITION".into(), float_accessor(bin, &positions, 3, true).into());
    let mut slot = 1;
    if spec.uv {
        let w = m.uv.as_ref().expect("checked by the caller");
        let v: Vec<f64> = verts.iter().flat_map(|k| w.values[k[slot] as usize]).collect();
        attributes.insert("TEXCOORD_0".into(), float_accessor(bin, &v, 2, false).into());
        slot += 1;
    }
    if spec.normal {
        let w = m.normals.as_ref().expect("checked by the caller");
        let v: Vec<f64> = verts.iter().flat_map(|k| unit(w.values[k[slot] as usize])).collect();
        attributes.insert("NORMAL".into(), float_accessor(bin, &v, 3, false).into());
        slot += 1;
    }
    let mut targets = vec![serde_json::Map::new(); spec.targets as usize];
    let values: Vec<Vec<f64>> = spec
        .streams
        .iter()
        .enumerate()
        .map(|(i, a)| {
            let mut v: Vec<f64> = verts.iter().flat_map(|k| a.value(k[slot + i] as usize).to_vec()).collect();
            prepare(&a.semantic, a.dim, &mut v);
            v
        })
        .collect();
    for (i, a) in spec.streams.iter().enumerate() {
        let mut v = values[i].clone();
        if let Semantic::Joints(n) = a.semantic {
            // a joint whose weight is zero is joint 0 (validators flag any other)
            if let Some(w) = spec.streams.iter().position(|b| b.semantic == Semantic::Weights(n)) {
                zero_unweighted(&mut v, &values[w], spec.streams[w]);
            }
        }
        let (name, target) = attribute_name(&a.semantic);
        let index = match target {
            Some(_) => float_accessor(bin, &v, a.dim, matches!(a.semantic, Semantic::MorphPosition(_))),
            None => stream_accessor(bin, a, &v),
        };
        match target {
            Some(t) => {
                targets[t as usize].insert(name, index.into());
            }
            None => {
                attributes.insert(name, index.into());
            }
        }
    }
    let indices = index_accessor(bin, &tris, verts.len());
    Encoded { attributes, indices, targets: targets.into_iter().map(Json::Object).collect() }
}

/// glTF vertices (the key of each: position, then one value index per written stream) and
/// the triangles over them.
fn unweld(spec: &PrimitiveSpec<'_>) -> (Vec<Vec<u32>>, Vec<[u32; 3]>) {
    let m = spec.mesh;
    let mut map: HashMap<Vec<u32>, u32> = HashMap::with_capacity(spec.faces.len());
    let mut verts: Vec<Vec<u32>> = Vec::with_capacity(spec.faces.len());
    let mut tris = Vec::with_capacity(spec.faces.len());
    for &f in &spec.faces {
        let mut tri = [0u32; 3];
        for (k, t) in tri.iter_mut().enumerate() {
            let mut key = vec![m.faces[f][k]];
            if spec.uv {
                key.push(m.uv.as_ref().map_or(0, |w| w.corners[f][k]));
            }
            if spec.normal {
                key.push(m.normals.as_ref().map_or(0, |w| w.corners[f][k]));
            }
            key.extend(spec.streams.iter().map(|a| a.corners[f][k]));
            let next = verts.len() as u32;
            *t = *map.entry(key).or_insert_with_key(|key| {
                verts.push(key.clone());
                next
            });
        }
        tris.push(tri);
    }
    (verts, tris)
}

/// Joint indices set to 0 where their weight is stored as zero.
fn zero_unweighted(joints: &mut [f64], weights: &[f64], w: &Attribute) {
    let step = match w.encoding {
        Encoding::U8Norm => 0.5 / 255.0,
        Encoding::U16Norm => 0.5 / 65535.0,
        _ => 0.0,
    };
    for (j, x) in joints.iter_mut().zip(weights) {
        if *x <= step {
            *j = 0.0;
        }
    }
}

fn unit(n: [f64; 3]) -> [f64; 3] {
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    if len > 0.0 {
        n.map(|x| x / len)
    } else {
        [0.0, 0.0, 1.0]
    }
}

/// Values as glTF wants them for the semantic: colours in [0, 1], unit tangents with w = ±1,
/// weights summing to 1.
fn prepare(semantic: &Semantic, dim: usize, v: &mut [f64]) {
    match semantic {
        Semantic::Color(_) => v.iter_mut().for_each(|x| *x = x.clamp(0.0, 1.0)),
        Semantic::Tangent if dim == 4 => {
            for t in v.chunks_exact_mut(4) {
                let u = unit([t[0], t[1], t[2]]);
                let u = if u == [0.0, 0.0, 1.0] && t[2] == 0.0 { [1.0, 0.0, 0.0] } else { u };
                t[..3].copy_from_slice(&u);
                t[3] = if t[3] < 0.0 { -1.0 } else { 1.0 };
            }
        }
        Semantic::Weights(_) => {
            for w in v.chunks_exact_mut(dim) {
                w.iter_mut().for_each(|x| *x = x.max(0.0));
                let sum: f64 = w.iter().sum();
                if sum > 0.0 {
                    w.iter_mut().for_each(|x| *x /= sum);
                } else {
                    w[0] = 1.0;
                }
            }
        }
        _ => {}
    }
}

/// An f32 accessor of `dim` components; `min_max` adds the bounds (POSITION needs them).
fn float_accessor(bin: &mut Bin, v: &[f64], dim: usize, min_max: bool) -> usize {
    let f: Vec<f32> = v.iter().map(|&x| x as f32).collect();
    let mut bytes = Vec::with_capacity(f.len() * 4);
    for x in &f {
        bytes.extend_from_slice(&x.to_le_bytes());
    }
    let count = f.len() / dim;
    let view = bin.view(&bytes, Some(ARRAY_BUFFER), None);
    let mut a = serde_json::json!({ "bufferView": view, "componentType": F32, "count": count, "type": type_name(dim) });
    if min_max && count > 0 {
        let (mut lo, mut hi) = (vec![f32::INFINITY; dim], vec![f32::NEG_INFINITY; dim]);
        for e in f.chunks_exact(dim) {
            for k in 0..dim {
                lo[k] = lo[k].min(e[k]);
                hi[k] = hi[k].max(e[k]);
            }
        }
        a["min"] = lo.iter().map(|&x| x as f64).collect::<Vec<_>>().into();
        a["max"] = hi.iter().map(|&x| x as f64).collect::<Vec<_>>().into();
    }
    bin.accessor(a)
}

/// A further stream's accessor in its encoding.
fn stream_accessor(bin: &mut Bin, a: &Attribute, v: &[f64]) -> usize {
    let (ct, size, normalized) = match a.encoding {
        Encoding::F32 | Encoding::I8Norm | Encoding::I16Norm => return float_accessor(bin, v, a.dim, false),
        Encoding::U8Norm => (U8, 1, true),
        Encoding::U16Norm => (U16, 2, true),
        Encoding::U8 => (U8, 1, false),
        Encoding::U16 => (U16, 2, false),
    };
    let max = if size == 1 { 255.0 } else { 65535.0 };
    let count = v.len() / a.dim;
    let mut q: Vec<u32> = v
        .iter()
        .map(|&x| {
            if normalized {
                (x.clamp(0.0, 1.0) * max).round() as u32
            } else {
                x.clamp(0.0, max).round() as u32
            }
        })
        .collect();
    if normalized && matches!(a.semantic, Semantic::Weights(_)) {
        // quantized weights must still sum to exactly `max`: the largest takes the rest
        for w in q.chunks_exact_mut(a.dim) {
            let sum: u32 = w.iter().sum();
            let k = (0..w.len()).max_by_key(|&k| (w[k], std::cmp::Reverse(k))).unwrap_or(0);
            w[k] = (w[k] as i64 + max as i64 - sum as i64).max(0) as u32;
        }
    }
    let elem = size * a.dim;
    let stride = elem.next_multiple_of(4);
    let mut bytes = vec![0u8; count * stride];
    for (i, e) in q.chunks_exact(a.dim).enumerate() {
        for (k, &x) in e.iter().enumerate() {
            let at = i * stride + k * size;
            if size == 1 {
                bytes[at] = x as u8;
            } else {
                bytes[at..at + 2].copy_from_slice(&(x as u16).to_le_bytes());
            }
        }
    }
    let view = bin.view(&bytes, Some(ARRAY_BUFFER), (stride != elem).then_some(stride));
    let mut acc = serde_json::json!({ "bufferView": view, "componentType": ct, "count": count, "type": type_name(a.dim) });
    if normalized {
        acc["normalized"] = true.into();
    }
    bin.accessor(acc)
}

fn index_accessor(bin: &mut Bin, tris: &[[u32; 3]], vertices: usize) -> usize {
    let wide = vertices > u16::MAX as usize;
    let mut bytes = Vec::with_capacity(tris.len() * 3 * if wide { 4 } else { 2 });
    for &i in tris.iter().flatten() {
        if wide {
            bytes.extend_from_slice(&i.to_le_bytes());
        } else {
            bytes.extend_from_slice(&(i as u16).to_le_bytes());
        }
    }
    let view = bin.view(&bytes, Some(ELEMENT_ARRAY_BUFFER), None);
    bin.accessor(serde_json::json!({
        "bufferView": view, "componentType": if wide { U32 } else { U16 }, "count": tris.len() * 3, "type": "SCALAR",
    }))
}

fn type_name(dim: usize) -> &'static str {
    match dim {
        1 => "SCALAR",
        2 => "VEC2",
        3 => "VEC3",
        _ => "VEC4",
    }
}

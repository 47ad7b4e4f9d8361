//! `--compress`: the rebuilt meshes' bufferViews stored with EXT_meshopt_compression, their
//! normals and tangents quantized with KHR_mesh_quantization (meshoptimizer's encoders in
//! the `meshopt` crate; the layout gltfpack writes).
//!
//! ```text
//! for each bufferView written for the new meshes (after the source views kept as they are):
//!     POSITION, TEXCOORD_n (f32)  -> EXPONENTIAL filter, 16-bit mantissa, exponent shared per
//!                                    component (a fixed-point grid: error <= 2^-16 of the
//!                                    largest |coordinate| on each axis); min/max from the
//!                                    decoded values
//!     NORMAL -> i8 normalized, OCTAHEDRAL filter (8 bits); TANGENT likewise, w kept
//!     COLOR, JOINTS, WEIGHTS, morph deltas, custom -> as they are (lossless)
//!     indices -> mode TRIANGLES (index codec); vertex data -> mode ATTRIBUTES (codec v0)
//!     compressed bytes -> buffer 0; the view itself -> buffer 1 (fallback: true, no data)
//! extensionsUsed and extensionsRequired += EXT_meshopt_compression, KHR_mesh_quantization
//! ```

use crate::gltf_bin::{Bin, ARRAY_BUFFER};
use std::collections::HashMap;

type Json = serde_json::Value;

const I8: u64 = 5120;
const F32: u64 = 5126;
const U16: u64 = 5123;

/// Compress views `first..` of `bin` (the new geometry) in place.
pub(crate) fn compress(doc: &Json, bin: &mut Bin, first: usize) -> Result<(), String> {
    let roles = attribute_roles(doc);
    let cut = bin.views[..first]
        .iter()
        .map(|v| (v["byteOffset"].as_u64().unwrap_or(0) + v["byteLength"].as_u64().unwrap_or(0)) as usize)
        .max()
        .unwrap_or(0);
    let old = std::mem::take(&mut bin.data);
    bin.data = old[..cut].to_vec();
    let mut fallback = 0usize;
    // the accessor of each new view (one each)
    let mut accessor_of: HashMap<usize, usize> = HashMap::new();
    for (i, a) in bin.accessors.iter().enumerate() {
        if let Some(v) = a["bufferView"].as_u64() {
            accessor_of.insert(v as usize, i);
        }
    }
    for v in first..bin.views.len() {
        let view = bin.views[v].clone();
        let offset = view["byteOffset"].as_u64().unwrap_or(0) as usize;
        let len = view["byteLength"].as_u64().unwrap_or(0) as usize;
        let bytes = old[offset..offset + len].to_vec();
        let a = *accessor_of.get(&v).ok_or_else(|| format!("bufferView {v} has no accessor"))?;
        let role = roles.get(&a).map(String::as_str).unwrap_or("");
        let is_index = view["target"].as_u64() != Some(ARRAY_BUFFER as u64);
        let (bytes, stride, mode, filter) = if is_index {
            let stride = if bin.accessors[a]["componentType"].as_u64() == Some(U16) { 2 } else { 4 };
            (bytes, stride, "TRIANGLES", None)
        } else {
            let stride =
                view["byteStride"].as_u64().map_or_else(|| element_size(&bin.accessors[a]), |s| s as usize);
            quantize(role, bytes, stride, &mut bin.accessors[a])
        };
        let encoded = match mode {
            "TRIANGLES" => {
                let idx: Vec<u32> = if stride == 2 {
                    bytes.chunks_exact(2).map(|b| u16::from_le_bytes([b[0], b[1]]) as u32).collect()
                } else {
                    bytes
                        .chunks_exact(4)
                        .map(|b| u32::from_le_bytes(b.try_into().expect("4 bytes")))
                        .collect()
                };
                let n = idx.iter().max().map_or(0, |&m| m as usize + 1);
                meshopt::encode_index_buffer(&idx, n)
            }
            _ => crate::meshopt_words::encode_attributes(&bytes, stride),
        }
        .map_err(|e| format!("meshopt cannot encode bufferView {v}: {e}"))?;
        while bin.data.len() % 4 != 0 {
            bin.data.push(0);
        }
        let mut ext = serde_json::json!({
            "buffer": 0, "byteOffset": bin.data.len(), "byteLength": encoded.len(), "byteStride": stride,
            "mode": mode, "count": bytes.len() / stride,
        });
        if let Some(f) = filter {
            ext["filter"] = f.into();
        }
        bin.data.extend_from_slice(&encoded);
        let mut new_view = serde_json::json!({
            "buffer": 1, "byteOffset": fallback, "byteLength": bytes.len(),
            "extensions": { (crate::gltf_source::MESHOPT): ext },
        });
        if let Some(t) = view.get("target") {
            new_view["target"] = t.clone();
        }
        if !is_index {
            new_view["byteStride"] = stride.into();
        }
        fallback += bytes.len().next_multiple_of(4);
        bin.views[v] = new_view;
    }
    Ok(())
}

/// The meshopt fallback buffer the compressed views live in (no data), if any.
pub(crate) fn fallback_buffer(views: &[Json]) -> Option<Json> {
    let len = views
        .iter()
        .filter(|v| v["buffer"].as_u64() == Some(1))
        .map(|v| {
            (v["byteOffset"].as_u64().unwrap_or(0) + v["byteLength"].as_u64().unwrap_or(0))
                .next_multiple_of(4)
        })
        .max()?;
    Some(
        serde_json::json!({ "byteLength": len, "extensions": { (crate::gltf_source::MESHOPT): { "fallback": true } } }),
    )
}

/// Every attribute of every primitive: (name, in a morph target, accessor index).
pub(crate) fn mesh_attributes(doc: &Json) -> Vec<(String, bool, usize)> {
    let mut out = Vec::new();
    let prims = doc["meshes"]
        .as_array()
        .into_iter()
        .flatten()
        .flat_map(|m| m["primitives"].as_array().into_iter().flatten());
    for p in prims {
        let targets = p["targets"].as_array().into_iter().flatten().map(|t| (t, true));
        for (set, morph) in std::iter::once((&p["attributes"], false)).chain(targets) {
            for (name, i) in set.as_object().into_iter().flatten() {
                if let Some(i) = i.as_u64() {
                    out.push((name.clone(), morph, i as usize));
                }
            }
        }
    }
    out
}

/// True when some mesh attribute has a component type only KHR_mesh_quantization allows.
pub(crate) fn uses_quantization(doc: &Json) -> bool {
    mesh_attributes(doc).iter().any(|(name, morph, i)| {
        let Some(a) = doc["accessors"].get(*i) else { return false };
        let ct = a["componentType"].as_u64().unwrap_or(F32);
        let norm = a["normalized"].as_bool().unwrap_or(false);
        let core = if *morph || matches!(name.as_str(), "POSITION" | "NORMAL" | "TANGENT") {
            ct == F32
        } else if name.starts_with("TEXCOORD_") || name.starts_with("COLOR_") || name.starts_with("WEIGHTS_")
        {
            ct == F32 || (norm && matches!(ct, 5121 | 5123))
        } else {
            true
        };
        !core
    })
}

/// Accessor index -> the attribute name it holds in some primitive (`target POSITION` etc.
/// for morph targets).
fn attribute_roles(doc: &Json) -> HashMap<usize, String> {
    mesh_attributes(doc)
        .into_iter()
        .map(|(name, morph, i)| (i, if morph { format!("target {name}") } else { name }))
        .collect()
}

fn element_size(a: &Json) -> usize {
    let size = match a["componentType"].as_u64() {
        Some(5120 | 5121) => 1,
        Some(5122 | 5123) => 2,
        _ => 4,
    };
    let dims = match a["type"].as_str() {
        Some("VEC2") => 2,
        Some("VEC3") => 3,
        Some("VEC4") => 4,
        _ => 1,
    };
    (size * dims as usize).next_multiple_of(4)
}

fn f32s(bytes: &[u8]) -> Vec<f32> {
    bytes.chunks_exact(4).map(|b| f32::from_le_bytes(b.try_into().expect("4 bytes"))).collect()
}

/// The bytes of a vertex view as stored (quantized and filtered for its role), its stride,
/// mode and filter; the accessor is changed to match (component type, min/max).
fn quantize(
    role: &str,
    bytes: Vec<u8>,
    stride: usize,
    a: &mut Json,
) -> (Vec<u8>, usize, &'static str, Option<&'static str>) {
    let is_f32 = a["componentType"].as_u64() == Some(F32);
    match role {
        "NORMAL" | "TANGENT" if is_f32 => {
            let dim = if role == "NORMAL" { 3 } else { 4 };
            let v = f32s(&bytes);
            let data: Vec<[f32; 4]> =
                v.chunks_exact(dim).map(|c| [c[0], c[1], c[2], if dim == 4 { c[3] } else { 0.0 }]).collect();
            let oct: Vec<[i8; 4]> = meshopt::encode_filter_oct(&data, 8);
            a["componentType"] = I8.into();
            a["normalized"] = true.into();
            (oct.iter().flatten().map(|&x| x as u8).collect(), 4, "ATTRIBUTES", Some("OCTAHEDRAL"))
        }
        _ if is_f32 && (role == "POSITION" || role.starts_with("TEXCOORD_")) => {
            let dim = if role == "POSITION" { 3 } else { 2 };
            let v = f32s(&bytes);
            let data: Vec<f32> = v.chunks_exact(dim).flat_map(|c| c.to_vec()).collect();
            let mut enc: Vec<[u32; 1]> = match dim {
                3 => exp::<3>(&data),
                _ => exp::<2>(&data),
            };
            let out: Vec<u8> = enc.iter().flatten().flat_map(|w| w.to_le_bytes()).collect();
            // the values a decoder gets back, for POSITION's min/max
            meshopt::decode_filter_exp::<1>(&mut enc);
            let back: Vec<f32> = enc.iter().map(|w| f32::from_bits(w[0])).collect();
            if role == "POSITION" {
                let mut lo = [f32::INFINITY; 3];
                let mut hi = [f32::NEG_INFINITY; 3];
                for p in back.chunks_exact(3) {
                    for k in 0..3 {
                        lo[k] = lo[k].min(p[k]);
                        hi[k] = hi[k].max(p[k]);
                    }
                }
                a["min"] = lo.map(f64::from).to_vec().into();
                a["max"] = hi.map(f64::from).to_vec().into();
            }
            (out, 4 * dim, "ATTRIBUTES", Some("EXPONENTIAL"))
        }
        _ => (bytes, stride, "ATTRIBUTES", None),
    }
}

/// EXPONENTIAL filter of `data` (`N` components per vertex), 16-bit mantissa, one exponent
/// per component.
fn exp<const N: usize>(data: &[f32]) -> Vec<[u32; 1]> {
    let v: Vec<[f32; N]> = data.chunks_exact(N).map(|c| std::array::from_fn(|k| c[k])).collect();
    let e = meshopt::encode_filter_exp(&v, 16, meshopt::EncodeExpMode::SharedComponent);
    e.iter().flatten().map(|&w| [w]).collect()
}

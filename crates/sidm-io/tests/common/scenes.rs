//! glTF scene fixtures built in code (issue 20): skinned and animated, morph targets,
//! instanced meshes over several scenes with a matrix node, every kind of vertex stream.
//! Each is a `.glb` (JSON + BIN) written by [`Doc::glb`].
#![allow(dead_code)]

use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// A glTF document under construction: one buffer, one view per accessor.
#[derive(Default)]
pub struct Doc {
    pub json: Value,
    pub bin: Vec<u8>,
}

pub const F32: u32 = 5126;
pub const U8: u32 = 5121;
pub const U16: u32 = 5123;

impl Doc {
    pub fn new() -> Doc {
        Doc {
            json: json!({ "asset": { "version": "2.0", "generator": "sidm fixtures" },
                          "accessors": [], "bufferViews": [], "meshes": [], "nodes": [] }),
            bin: Vec::new(),
        }
    }

    fn view(&mut self, bytes: &[u8], stride: Option<usize>, target: Option<u32>) -> usize {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        let mut v = json!({ "buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len() });
        if let Some(s) = stride {
            v["byteStride"] = s.into();
        }
        if let Some(t) = target {
            v["target"] = t.into();
        }
        self.bin.extend_from_slice(bytes);
        push(&mut self.json["bufferViews"], v)
    }

    /// An f32 accessor of `ty` (SCALAR, VEC2..4, MAT4); `min_max` for POSITION.
    pub fn floats(&mut self, v: &[f32], ty: &str, min_max: bool, target: Option<u32>) -> usize {
        let dim = dims(ty);
        let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
        let view = self.view(&bytes, None, target);
        let mut a = json!({ "bufferView": view, "componentType": F32, "count": v.len() / dim, "type": ty });
        if min_max {
            let lo: Vec<f32> = (0..dim)
                .map(|k| v.iter().skip(k).step_by(dim).copied().fold(f32::INFINITY, f32::min))
                .collect();
            let hi: Vec<f32> = (0..dim)
                .map(|k| v.iter().skip(k).step_by(dim).copied().fold(f32::NEG_INFINITY, f32::max))
                .collect();
            a["min"] = json!(lo);
            a["max"] = json!(hi);
        }
        push(&mut self.json["accessors"], a)
    }

    /// An integer accessor (u8 or u16 components), padded to 4-byte elements for vertices.
    pub fn ints(&mut self, v: &[u32], ty: &str, ct: u32, normalized: bool, vertex: bool) -> usize {
        let dim = dims(ty);
        let size = if ct == U8 { 1 } else { 2 };
        let elem = size * dim;
        let stride = if vertex { elem.next_multiple_of(4) } else { elem };
        let n = v.len() / dim;
        let mut bytes = vec![0u8; n * stride];
        for (i, e) in v.chunks_exact(dim).enumerate() {
            for (k, &x) in e.iter().enumerate() {
                let at = i * stride + k * size;
                if size == 1 {
                    bytes[at] = x as u8;
                } else {
                    bytes[at..at + 2].copy_from_slice(&(x as u16).to_le_bytes());
                }
            }
        }
        let target = if vertex { 34962 } else { 34963 };
        let view = self.view(&bytes, (vertex && stride != elem).then_some(stride), Some(target));
        let mut a = json!({ "bufferView": view, "componentType": ct, "count": n, "type": ty });
        if normalized {
            a["normalized"] = true.into();
        }
        push(&mut self.json["accessors"], a)
    }

    pub fn mesh(&mut self, m: Value) -> usize {
        push(&mut self.json["meshes"], m)
    }

    pub fn node(&mut self, n: Value) -> usize {
        push(&mut self.json["nodes"], n)
    }

    pub fn glb(mut self) -> Vec<u8> {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        self.json["buffers"] = json!([{ "byteLength": self.bin.len() }]);
        let mut j = serde_json::to_vec(&self.json).unwrap();
        while j.len() % 4 != 0 {
            j.push(b' ');
        }
        let total = 12 + 8 + j.len() + 8 + self.bin.len();
        let mut out = b"glTF".to_vec();
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(j.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&j);
        out.extend_from_slice(&(self.bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&self.bin);
        out
    }
}

fn push(a: &mut Value, v: Value) -> usize {
    let a = a.as_array_mut().expect("an array");
    a.push(v);
    a.len() - 1
}

fn dims(ty: &str) -> usize {
    match ty {
        "SCALAR" => 1,
        "VEC2" => 2,
        "VEC3" => 3,
        "VEC4" => 4,
        "MAT4" => 16,
        t => panic!("type {t}"),
    }
}

/// A `nx` by `ny` grid in the xy plane over [0, w] x [0, h], z from `f`: positions, normals
/// (numerical), UVs, triangle indices.
pub fn grid(
    nx: u32,
    ny: u32,
    w: f32,
    h: f32,
    f: impl Fn(f32, f32) -> f32,
) -> (Vec<f32>, Vec<f32>, Vec<f32>, Vec<u32>) {
    let (mut p, mut n, mut t, mut idx) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for j in 0..=ny {
        for i in 0..=nx {
            let (u, v) = (i as f32 / nx as f32, j as f32 / ny as f32);
            let (x, y) = (u * w, v * h);
            let z = f(x, y);
            p.extend([x, y, z]);
            let e = 1e-3;
            let (dx, dy) = ((f(x + e, y) - f(x - e, y)) / (2.0 * e), (f(x, y + e) - f(x, y - e)) / (2.0 * e));
            let l = (dx * dx + dy * dy + 1.0).sqrt();
            n.extend([-dx / l, -dy / l, 1.0 / l]);
            t.extend([u, 1.0 - v]);
        }
    }
    for j in 0..ny {
        for i in 0..nx {
            let a = j * (nx + 1) + i;
            idx.extend([a, a + 1, a + nx + 2, a, a + nx + 2, a + nx + 1]);
        }
    }
    (p, n, t, idx)
}

fn bump(x: f32, y: f32) -> f32 {
    0.3 * (x * 1.7).sin() * (y * 1.3).cos() + 0.05 * (x * 5.0).cos()
}

/// A skinned strip (JOINTS_0 u8, WEIGHTS_0 f32) bent by two joints, the joint nodes under
/// a root with a matrix, an animation rotating joint 1 and moving the root.
pub fn skinned_animated() -> Vec<u8> {
    let mut d = Doc::new();
    let (p, n, t, idx) = grid(24, 4, 4.0, 1.0, bump);
    let verts = p.len() / 3;
    let mut joints = Vec::new();
    let mut weights = Vec::new();
    for v in 0..verts {
        let x = p[3 * v];
        let w1 = (x / 4.0).clamp(0.0, 1.0);
        if w1 == 0.0 {
            joints.extend([0, 0, 0, 0]);
            weights.extend([1.0, 0.0, 0.0, 0.0]);
        } else if w1 == 1.0 {
            joints.extend([1, 0, 0, 0]);
            weights.extend([1.0, 0.0, 0.0, 0.0]);
        } else {
            joints.extend([0, 1, 0, 0]);
            weights.extend([1.0 - w1, w1, 0.0, 0.0]);
        }
    }
    let pos = d.floats(&p, "VEC3", true, Some(34962));
    let nrm = d.floats(&n, "VEC3", false, Some(34962));
    let uv = d.floats(&t, "VEC2", false, Some(34962));
    let j = d.ints(&joints, "VEC4", U8, false, true);
    let w = d.floats(&weights, "VEC4", false, Some(34962));
    let ind = d.ints(&idx, "SCALAR", U16, false, false);
    let mesh = d.mesh(json!({ "name": "strip", "primitives": [{
        "attributes": { "POSITION": pos, "NORMAL": nrm, "TEXCOORD_0": uv, "JOINTS_0": j, "WEIGHTS_0": w },
        "indices": ind }] }));
    let ibm: Vec<f32> = [[0.0f32, 0.0, 0.0], [-2.0, 0.0, 0.0]]
        .iter()
        .flat_map(|t| [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, t[0], t[1], t[2], 1.0])
        .collect();
    let ibm = d.floats(&ibm, "MAT4", false, None);
    // nodes: 0 skinned mesh (a root), 1 rig root (matrix), 2 joint 0, 3 joint 1
    let m = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.5, 1.0, -2.0, 1.0];
    d.node(json!({ "name": "body", "mesh": mesh, "skin": 0 }));
    d.node(json!({ "name": "rig", "matrix": m, "children": [2] }));
    d.node(json!({ "name": "hip", "translation": [0.0, 0.0, 0.0], "children": [3] }));
    d.node(json!({ "name": "knee", "translation": [2.0, 0.0, 0.0], "rotation": [0.0, 0.0, 0.0, 1.0],
                   "extras": { "rig": "leg" } }));
    d.json["skins"] = json!([{ "name": "leg", "joints": [2, 3], "inverseBindMatrices": ibm, "skeleton": 2 }]);
    let times = d.floats(&[0.0, 0.5, 1.0], "SCALAR", true, None);
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let rot =
        d.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.38268343, 0.9238795, 0.0, 0.0, h, h], "VEC4", false, None);
    let tr = d.floats(&[0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0], "VEC3", false, None);
    d.json["animations"] = json!([{ "name": "bend",
        "samplers": [{ "input": times, "output": rot, "interpolation": "LINEAR" },
                     { "input": times, "output": tr, "interpolation": "STEP" }],
        "channels": [{ "sampler": 0, "target": { "node": 3, "path": "rotation" } },
                     { "sampler": 1, "target": { "node": 2, "path": "translation" } }] }]);
    d.json["scene"] = 0.into();
    d.json["scenes"] = json!([{ "name": "main", "nodes": [0, 1] }]);
    d.glb()
}

/// A bumpy grid with two morph targets (POSITION and NORMAL deltas, then POSITION only),
/// default weights and an animation of the weights.
pub fn morph_targets() -> Vec<u8> {
    let mut d = Doc::new();
    let (p, n, t, idx) = grid(20, 20, 2.0, 2.0, bump);
    let verts = p.len() / 3;
    let d0: Vec<f32> = (0..verts).flat_map(|v| [0.0, 0.0, 0.2 * (p[3 * v] * 2.0).sin()]).collect();
    let n0: Vec<f32> = (0..verts).flat_map(|v| [0.05 * (p[3 * v + 1]).cos(), 0.0, 0.0]).collect();
    let d1: Vec<f32> = (0..verts).flat_map(|v| [0.1 * p[3 * v + 1], 0.0, 0.0]).collect();
    let pos = d.floats(&p, "VEC3", true, Some(34962));
    let nrm = d.floats(&n, "VEC3", false, Some(34962));
    let uv = d.floats(&t, "VEC2", false, Some(34962));
    let ind = d.ints(&idx, "SCALAR", U16, false, false);
    let t0p = d.floats(&d0, "VEC3", true, Some(34962));
    let t0n = d.floats(&n0, "VEC3", false, Some(34962));
    let t1p = d.floats(&d1, "VEC3", true, Some(34962));
    let mesh = d.mesh(json!({ "name": "blob", "weights": [0.25, 0.5], "primitives": [{
        "attributes": { "POSITION": pos, "NORMAL": nrm, "TEXCOORD_0": uv }, "indices": ind,
        "targets": [{ "POSITION": t0p, "NORMAL": t0n }, { "POSITION": t1p }] }],
        "extras": { "targetNames": ["wave", "shear"] } }));
    d.node(json!({ "name": "face", "mesh": mesh, "weights": [0.0, 1.0], "translation": [1.0, 2.0, 3.0] }));
    let times = d.floats(&[0.0, 1.0], "SCALAR", true, None);
    let w = d.floats(&[0.0, 0.0, 1.0, 0.5], "SCALAR", false, None);
    d.json["animations"] = json!([{ "samplers": [{ "input": times, "output": w }],
        "channels": [{ "sampler": 0, "target": { "node": 0, "path": "weights" } }] }]);
    d.json["scenes"] = json!([{ "nodes": [0] }]);
    d.glb()
}

/// One mesh with two primitives (two materials) instanced by three nodes (one mirrored,
/// one with a matrix), a second mesh, two scenes, a camera and a light.
pub fn instanced_scenes() -> Vec<u8> {
    let mut d = Doc::new();
    let (p, n, t, idx) = grid(16, 16, 1.0, 1.0, bump);
    let half = idx.len() / 2;
    let pos = d.floats(&p, "VEC3", true, Some(34962));
    let nrm = d.floats(&n, "VEC3", false, Some(34962));
    let uv = d.floats(&t, "VEC2", false, Some(34962));
    let i0 = d.ints(&idx[..half], "SCALAR", U16, false, false);
    let i1 = d.ints(&idx[half..], "SCALAR", U16, false, false);
    let attrs = json!({ "POSITION": pos, "NORMAL": nrm, "TEXCOORD_0": uv });
    let m0 = d.mesh(json!({ "name": "tile", "primitives": [
        { "attributes": attrs, "indices": i0, "material": 0 },
        { "attributes": attrs, "indices": i1, "material": 1, "extras": { "part": "upper" } }] }));
    let (p2, _, _, idx2) = grid(8, 3, 1.0, 0.3, |x, y| 0.1 * (x * 9.0).sin() + y * 0.0);
    let pos2 = d.floats(&p2, "VEC3", true, Some(34962));
    let ind2 = d.ints(&idx2, "SCALAR", U16, false, false);
    let m1 =
        d.mesh(json!({ "primitives": [{ "attributes": { "POSITION": pos2 }, "indices": ind2, "mode": 4 }] }));
    d.json["materials"] = json!([{ "name": "red", "pbrMetallicRoughness": { "baseColorFactor": [1, 0, 0, 1] } },
                                 { "name": "blue", "doubleSided": true }]);
    let mat = [0.0, 0.0, -2.0, 0.0, 0.0, 2.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 3.0, 0.0, 1.0, 1.0];
    d.node(json!({ "name": "group", "children": [1, 2], "rotation": [0.0, 0.38268343, 0.0, 0.9238795] }));
    d.node(json!({ "name": "tile A", "mesh": m0 }));
    d.node(json!({ "name": "tile B (mirror)", "mesh": m0, "scale": [-1.0, 1.0, 1.0], "translation": [-1.5, 0.0, 0.0] }));
    d.node(json!({ "name": "tile C (matrix)", "mesh": m0, "matrix": mat }));
    d.node(json!({ "name": "ribbon", "mesh": m1, "translation": [0.0, 2.0, 0.0] }));
    d.node(json!({ "name": "eye", "camera": 0, "translation": [0.0, 0.0, 5.0] }));
    d.node(json!({ "name": "sun", "extensions": { "KHR_lights_punctual": { "light": 0 } } }));
    d.json["cameras"] = json!([{ "type": "perspective", "perspective": { "yfov": 0.8, "znear": 0.1 } }]);
    d.json["extensions"] =
        json!({ "KHR_lights_punctual": { "lights": [{ "type": "directional", "intensity": 2.0 }] } });
    d.json["extensionsUsed"] = json!(["KHR_lights_punctual"]);
    d.json["scene"] = 1.into();
    d.json["scenes"] =
        json!([{ "name": "first", "nodes": [0, 4] }, { "name": "second", "nodes": [3, 5, 6] }]);
    d.glb()
}

/// Every further stream: COLOR_0 (u8 normalized RGBA), COLOR_1 (f32 RGB), TEXCOORD_1
/// (u16 normalized), TANGENT, a custom `_TEMPERATURE` scalar; and a points primitive.
pub fn all_streams() -> Vec<u8> {
    let mut d = Doc::new();
    let (p, n, t, idx) = grid(12, 12, 1.0, 1.0, bump);
    let verts = p.len() / 3;
    let c0: Vec<u32> =
        (0..verts).flat_map(|v| [(v * 7 % 256) as u32, (v * 13 % 256) as u32, 128, 255]).collect();
    let c1: Vec<f32> = (0..verts).flat_map(|v| [p[3 * v], p[3 * v + 1], 0.5]).collect();
    let t1: Vec<u32> =
        (0..verts).flat_map(|v| [(t[2 * v] * 65535.0) as u32, (t[2 * v + 1] * 30000.0) as u32]).collect();
    let tan: Vec<f32> = (0..verts).flat_map(|_| [1.0, 0.0, 0.0, -1.0]).collect();
    let temp: Vec<f32> = (0..verts).map(|v| 20.0 + p[3 * v] * 10.0).collect();
    let pos = d.floats(&p, "VEC3", true, Some(34962));
    let nrm = d.floats(&n, "VEC3", false, Some(34962));
    let uv = d.floats(&t, "VEC2", false, Some(34962));
    let col0 = d.ints(&c0, "VEC4", U8, true, true);
    let col1 = d.floats(&c1, "VEC3", false, Some(34962));
    let uv1 = d.ints(&t1, "VEC2", U16, true, true);
    let tg = d.floats(&tan, "VEC4", false, Some(34962));
    let tmp = d.floats(&temp, "SCALAR", false, Some(34962));
    let ind = d.ints(&idx, "SCALAR", U16, false, false);
    let pts = d.ints(&[0, 5, 9], "SCALAR", U16, false, false);
    let mesh = d.mesh(json!({ "name": "painted", "primitives": [
        { "attributes": { "POSITION": pos, "NORMAL": nrm, "TEXCOORD_0": uv, "TEXCOORD_1": uv1, "COLOR_0": col0,
                          "COLOR_1": col1, "TANGENT": tg, "_TEMPERATURE": tmp }, "indices": ind, "material": 0 },
        { "attributes": { "POSITION": pos }, "indices": pts, "mode": 0 }] }));
    d.json["materials"] = json!([{ "name": "painted", "normalTexture": { "index": 0 } }]);
    d.json["textures"] = json!([{ "source": 0 }]);
    d.json["images"] = json!([{ "uri": "normals.png" }]);
    d.node(json!({ "name": "panel", "mesh": mesh, "extras": { "id": 7 } }));
    d.json["scenes"] = json!([{ "nodes": [0] }]);
    d.glb()
}

/// The shared assets (none when ../shared is absent) and the fixtures, written to `dir`.
pub fn inputs(dir: &Path) -> Vec<PathBuf> {
    // from sidm-io's tests or from the workspace root's (which include this file too)
    let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let assets = [here.join("../../../shared/assets"), here.join("../shared/assets")]
        .into_iter()
        .find(|p| p.is_dir())
        .unwrap_or_else(|| here.join("../../../shared/assets"));
    let mut files = Vec::new();
    match std::fs::read_dir(&assets) {
        Ok(list) => {
            let mut found: Vec<PathBuf> = list
                .map(|e| e.unwrap().path())
                .filter(|p| p.extension().is_some_and(|e| e == "glb" || e == "gltf"))
                .collect();
            found.sort();
            files.extend(found);
        }
        Err(_) => eprintln!("skipping the shared assets: {} not found", assets.display()),
    }
    std::fs::write(dir.join("normals.png"), super::PNG).unwrap();
    for (name, bytes) in [
        ("skinned_animated.glb", skinned_animated()),
        ("morph_targets.glb", morph_targets()),
        ("instanced_scenes.glb", instanced_scenes()),
        ("all_streams.glb", all_streams()),
    ] {
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        files.push(p);
    }
    files
}

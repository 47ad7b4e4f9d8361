//! Issue 20's additions to the bad-input corpus: malformed extension data and attribute
//! streams, each a small file built in code from one valid document (a quad of two
//! triangles) compressed with the `meshopt` crate's encoders, then broken in one place.
//!
//! ```text
//! meshopt_doc(edit)  : POSITION u16 (stride 8) and NORMAL i8 octahedral (stride 4) in
//!                      ATTRIBUTES streams, indices in a TRIANGLES stream; buffer 1 is the
//!                      fallback; KHR_mesh_quantization + EXT_meshopt_compression required
//! plain_doc(edit)    : the same quad uncompressed, with JOINTS_0/WEIGHTS_0, COLOR_0,
//!                      TEXCOORD_0, a morph target and a skin of two joints
//! ```
//!
//! Every case must fail with exit 2 and one line naming the file and what is wrong (the
//! accessor, bufferView or mesh), nothing written.
#![allow(dead_code)]

use crate::gen::{bad, glb_bytes, huge, ok, Case};
use serde_json::{json, Value};

/// The quad's compressed streams: (positions, normals, indices).
fn streams() -> (Vec<u8>, Vec<u8>, Vec<u8>) {
    let positions: Vec<[u16; 4]> = vec![[0, 0, 0, 0], [1000, 0, 0, 0], [1000, 1000, 0, 0], [0, 1000, 0, 0]];
    let normals: Vec<[i8; 4]> = vec![[0, 0, 127, 0]; 4];
    (
        meshopt::encode_vertex_buffer(&positions).unwrap(),
        meshopt::encode_vertex_buffer(&normals).unwrap(),
        meshopt::encode_index_buffer(&[0, 1, 2, 0, 2, 3], 4).unwrap(),
    )
}

/// A GLB whose buffer 0 holds the three compressed streams; `edit` changes the JSON,
/// `bin_edit` the compressed bytes (offsets: positions at 0, normals and indices after).
fn meshopt_doc(
    edit: impl FnOnce(&mut Value, [usize; 3]),
    bin_edit: impl FnOnce(&mut Vec<u8>, [usize; 3]),
) -> Vec<u8> {
    let (p, n, i) = streams();
    let mut bin = Vec::new();
    let mut at = [0usize; 3];
    for (k, s) in [&p, &n, &i].into_iter().enumerate() {
        while bin.len() % 4 != 0 {
            bin.push(0);
        }
        at[k] = bin.len();
        bin.extend_from_slice(s);
    }
    let ext = |k: usize, len: usize, stride: usize, count: usize, mode: &str, filter: Option<&str>| {
        let mut e = json!({ "buffer": 0, "byteOffset": at[k], "byteLength": len, "byteStride": stride,
                            "count": count, "mode": mode });
        if let Some(f) = filter {
            e["filter"] = f.into();
        }
        json!({ "EXT_meshopt_compression": e })
    };
    let mut doc = json!({
        "asset": { "version": "2.0" },
        "extensionsUsed": ["EXT_meshopt_compression", "KHR_mesh_quantization"],
        "extensionsRequired": ["EXT_meshopt_compression", "KHR_mesh_quantization"],
        "buffers": [{ "byteLength": 0 }, { "byteLength": 64, "extensions": { "EXT_meshopt_compression": { "fallback": true } } }],
        "bufferViews": [
            { "buffer": 1, "byteOffset": 0, "byteLength": 32, "byteStride": 8, "target": 34962,
              "extensions": ext(0, p.len(), 8, 4, "ATTRIBUTES", None) },
            { "buffer": 1, "byteOffset": 32, "byteLength": 16, "byteStride": 4, "target": 34962,
              "extensions": ext(1, n.len(), 4, 4, "ATTRIBUTES", Some("OCTAHEDRAL")) },
            { "buffer": 1, "byteOffset": 48, "byteLength": 12, "target": 34963,
              "extensions": ext(2, i.len(), 2, 6, "TRIANGLES", None) }
        ],
        "accessors": [
            { "bufferView": 0, "componentType": 5123, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1000, 1000, 0] },
            { "bufferView": 1, "componentType": 5120, "normalized": true, "count": 4, "type": "VEC3" },
            { "bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR" }
        ],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0, "NORMAL": 1 }, "indices": 2 }] }],
        "nodes": [{ "mesh": 0, "scale": [0.001, 0.001, 0.001] }],
        "scenes": [{ "nodes": [0] }], "scene": 0
    });
    bin_edit(&mut bin, at);
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    doc["buffers"][0]["byteLength"] = bin.len().into();
    edit(&mut doc, at);
    glb_bytes(&serde_json::to_vec(&doc).unwrap(), Some(&bin))
}

/// A plain (uncompressed) skinned, coloured quad with a morph target; `edit` changes the JSON.
fn plain_doc(edit: impl FnOnce(&mut Value)) -> Vec<u8> {
    let mut bin = Vec::new();
    let mut views = Vec::new();
    let mut put = |bytes: Vec<u8>, target: u32| {
        while bin.len() % 4 != 0 {
            bin.push(0);
        }
        views.push(
            json!({ "buffer": 0, "byteOffset": bin.len(), "byteLength": bytes.len(), "target": target }),
        );
        bin.extend_from_slice(&bytes);
    };
    let f32s = |v: &[f32]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
    put(f32s(&[0., 0., 0., 1., 0., 0., 1., 1., 0., 0., 1., 0.]), 34962); // 0 POSITION
    put(f32s(&[0., 0., 1., 0., 0., 1., 0., 0., 1., 0., 0., 1.]), 34962); // 1 NORMAL
    put(f32s(&[0., 0., 1., 0., 1., 1., 0., 1.]), 34962); // 2 TEXCOORD_0
    put(f32s(&[1., 0., 0., 1., 0., 1., 0., 1., 0., 0., 1., 1., 1., 1., 1., 1.]), 34962); // 3 COLOR_0
    put(vec![0, 1, 0, 0, 0, 1, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0], 34962); // 4 JOINTS_0 u8
    put(f32s(&[0.5, 0.5, 0., 0., 0.5, 0.5, 0., 0., 1., 0., 0., 0., 1., 0., 0., 0.]), 34962); // 5 WEIGHTS_0
    put(f32s(&[0., 0., 0.1, 0., 0., 0.2, 0., 0., 0.3, 0., 0., 0.4]), 34962); // 6 target POSITION
    put([0u16, 1, 2, 0, 2, 3].iter().flat_map(|i| i.to_le_bytes()).collect(), 34963); // 7 indices
    let ibm: Vec<f32> =
        (0..2).flat_map(|_| [1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1.]).collect();
    put(f32s(&ibm), 0); // 8 inverse bind matrices
    views[8].as_object_mut().unwrap().remove("target");
    let acc = |v: usize, ct: u32, count: usize, ty: &str| json!({ "bufferView": v, "componentType": ct, "count": count, "type": ty });
    let mut accessors = vec![
        acc(0, 5126, 4, "VEC3"),
        acc(1, 5126, 4, "VEC3"),
        acc(2, 5126, 4, "VEC2"),
        acc(3, 5126, 4, "VEC4"),
        acc(4, 5121, 4, "VEC4"),
        acc(5, 5126, 4, "VEC4"),
        acc(6, 5126, 4, "VEC3"),
        acc(7, 5123, 6, "SCALAR"),
        acc(8, 5126, 2, "MAT4"),
    ];
    accessors[0]["min"] = json!([0, 0, 0]);
    accessors[0]["max"] = json!([1, 1, 0]);
    accessors[6]["min"] = json!([0, 0, 0.1]);
    accessors[6]["max"] = json!([0, 0, 0.4]);
    let mut doc = json!({
        "asset": { "version": "2.0" },
        "buffers": [{ "byteLength": bin.len() }],
        "bufferViews": views,
        "accessors": accessors,
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2, "COLOR_0": 3,
            "JOINTS_0": 4, "WEIGHTS_0": 5 }, "indices": 7, "targets": [{ "POSITION": 6 }] }], "weights": [0.5] }],
        "nodes": [{ "mesh": 0, "skin": 0 }, { "name": "j0", "children": [2] }, { "name": "j1", "translation": [1, 0, 0] }],
        "skins": [{ "joints": [1, 2], "inverseBindMatrices": 8 }],
        "scenes": [{ "nodes": [0, 1] }], "scene": 0
    });
    edit(&mut doc);
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    glb_bytes(&serde_json::to_vec(&doc).unwrap(), Some(&bin))
}

/// Issue 20's cases: 3 valid files (the compressed and plain quads, one of each kind of
/// stream) and 27 broken ones.
pub fn gltf_extensions() -> Vec<Case> {
    let m = |edit: &dyn Fn(&mut Value, [usize; 3])| meshopt_doc(edit, |_, _| {});
    let mx = |key: &str, view: usize, v: Value| {
        let (key, v) = (key.to_string(), v);
        meshopt_doc(
            move |d, _| d["bufferViews"][view]["extensions"]["EXT_meshopt_compression"][key.as_str()] = v,
            |_, _| {},
        )
    };
    let p = |edit: &dyn Fn(&mut Value)| plain_doc(edit);
    vec![
        ok("ext_meshopt_quad.glb", m(&|_, _| {}), 2),
        ok("ext_plain_streams_quad.glb", p(&|_| {}), 2),
        // a required extension nothing uses is no reason to refuse
        ok(
            "ext_quantization_required_unused.glb",
            p(&|d| d["extensionsRequired"] = json!(["KHR_mesh_quantization"])),
            2,
        ),
        bad(
            "ext_meshopt_truncated_vertex_stream.glb",
            mx("byteLength", 0, 5.into()),
            "accessor 0): EXT_meshopt_compression stream does not decode",
        ),
        bad(
            "ext_meshopt_truncated_index_stream.glb",
            mx("byteLength", 2, 3.into()),
            "accessor 2): EXT_meshopt_compression stream does not decode",
        ),
        bad(
            "ext_meshopt_corrupt_header.glb",
            meshopt_doc(|_, _| {}, |b, at| b[at[1]] = 0x00),
            "accessor 1): EXT_meshopt_compression stream does not decode",
        ),
        bad("ext_meshopt_bad_filter.glb", mx("filter", 1, "SPIRAL".into()), "unknown filter 'SPIRAL'"),
        bad(
            "ext_meshopt_filter_not_a_string.glb",
            mx("filter", 1, 7.into()),
            "'filter' that is not a string",
        ),
        bad(
            "ext_meshopt_filter_stride.glb",
            mx("filter", 1, "QUATERNION".into()),
            "filter QUATERNION does not allow a byteStride of 4",
        ),
        bad(
            "ext_meshopt_filter_on_indices.glb",
            mx("filter", 2, "OCTAHEDRAL".into()),
            "filter OCTAHEDRAL is not allowed with mode TRIANGLES",
        ),
        bad("ext_meshopt_unknown_mode.glb", mx("mode", 0, "LINES".into()), "unknown mode 'LINES'"),
        bad("ext_meshopt_stride_not_4.glb", mx("byteStride", 0, 6.into()), "multiple of 4 up to 256, got 6"),
        bad(
            "ext_meshopt_stride_past_256.glb",
            mx("byteStride", 0, 260.into()),
            "multiple of 4 up to 256, got 260",
        ),
        bad("ext_meshopt_index_stride_3.glb", mx("byteStride", 2, 3.into()), "byteStride of 2 or 4, got 3"),
        bad("ext_meshopt_triangles_count.glb", mx("count", 2, 5.into()), "count divisible by 3, got 5"),
        bad(
            "ext_meshopt_count_past_view.glb",
            mx("count", 0, 5.into()),
            "more than the bufferView's byteLength 32",
        ),
        huge(
            "ext_meshopt_count_2_pow_36.glb",
            meshopt_doc(
                |d, _| {
                    d["bufferViews"][0]["byteLength"] = (1u64 << 40).into();
                    d["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]["count"] =
                        (1u64 << 36).into();
                },
                |_, _| {},
            ),
            "lying stream",
        ),
        bad(
            "ext_meshopt_source_past_buffer.glb",
            mx("byteOffset", 0, 4000.into()),
            "past the end of buffer 0",
        ),
        bad(
            "ext_meshopt_missing_buffer.glb",
            mx("buffer", 0, 7.into()),
            "refers to buffer 7, which does not exist",
        ),
        bad(
            "ext_meshopt_source_is_fallback.glb",
            mx("buffer", 0, 1.into()),
            "which has no data (a fallback buffer)",
        ),
        bad(
            "ext_meshopt_no_count.glb",
            meshopt_doc(
                |d, _| {
                    d["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]
                        .as_object_mut()
                        .unwrap()
                        .remove("count");
                },
                |_, _| {},
            ),
            "has no valid 'count'",
        ),
        bad(
            "ext_meshopt_uncompressed_fallback_view.glb",
            meshopt_doc(
                |d, _| {
                    d["bufferViews"][0].as_object_mut().unwrap().remove("extensions");
                },
                |_, _| {},
            ),
            "bufferView 0: buffer 1 has no data",
        ),
        bad(
            "ext_quantized_position_u32.glb",
            m(&|d, _| d["accessors"][0]["componentType"] = 5125.into()),
            "POSITION accessor 0 has componentType U32",
        ),
        bad(
            "ext_quantized_normal_not_normalized.glb",
            m(&|d, _| {
                d["accessors"][1].as_object_mut().unwrap().remove("normalized");
            }),
            "NORMAL accessor 1 has componentType I8 (not allowed",
        ),
        bad(
            "ext_quantized_accessor_past_view.glb",
            m(&|d, _| d["accessors"][0]["byteOffset"] = 16.into()),
            "POSITION accessor 0: needs",
        ),
        bad(
            "ext_quantized_index_out_of_range.glb",
            m(&|d, _| {
                d["accessors"][0]["count"] = 2.into();
                d["accessors"][1]["count"] = 2.into();
            }),
            "index 2 out of range (2 vertices)",
        ),
        bad(
            "ext_skin_joint_out_of_range.glb",
            p(&|d| d["skins"][0]["joints"] = json!([1])),
            "JOINTS_0 accessor 4 refers to joint 1, but skin 0 of node 0 has 1 joints",
        ),
        bad(
            "ext_joints_float.glb",
            p(&|d| d["accessors"][4]["componentType"] = 5126.into()),
            "JOINTS_0 accessor 4 has componentType F32",
        ),
        bad(
            "ext_weights_count.glb",
            p(&|d| d["accessors"][5]["count"] = 3.into()),
            "WEIGHTS_0 accessor 5 has 3 values for 4 vertices",
        ),
        bad("ext_color_vec2.glb", p(&|d| d["accessors"][3]["type"] = "VEC2".into()), "COLOR_0"),
        bad(
            "ext_texcoord_vec3.glb",
            p(&|d| d["accessors"][2]["type"] = "VEC3".into()),
            "TEXCOORD_0 accessor 2 has 3 components, expected 2",
        ),
        bad(
            "ext_morph_target_count.glb",
            p(&|d| d["accessors"][6]["count"] = 2.into()),
            "target 0 POSITION accessor 6 has 2 values for 4 vertices",
        ),
        bad(
            "ext_node_two_parents.glb",
            p(&|d| d["nodes"][0]["children"] = json!([2])),
            "node 2 is a child of nodes 0 and 1",
        ),
    ]
}

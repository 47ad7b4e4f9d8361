#!/usr/bin/env python3
"""Seed corpora for the fuzz targets (issue 7): one small valid file per format variant,
generated here (no binaries in the repository). Usage: fuzz-seeds.py CORPUS_DIR

Writes CORPUS_DIR/<target>/<name> for read_obj, read_ply, read_gltf, read_glb, read_stl and
decimate: a unit cube (8 vertices, 12 triangles) with UVs and normals where the format has
them, plus a quad and a non-manifold fan. read_scene (issue 20) gets the cube GLB and the
GLBs of ../shared/assets when present; decode_meshopt gets every compressed bufferView of
their meshopt files (pirate.glb, BoxMeshopt.glb), each behind its six parameter bytes.
"""
import base64
import json
import os
import struct
import sys

V = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
F = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4),
     (1, 2, 6), (1, 6, 5), (2, 3, 7), (2, 7, 6), (3, 0, 4), (3, 4, 7)]


def obj():
    out = ["# cube", "mtllib none.mtl", "o cube"]
    out += ["v %g %g %g" % p for p in V]
    out += ["vt 0 0", "vt 1 0", "vt 1 1", "vn 0 0 1", "usemtl a", "s 1"]
    for i, (a, b, c) in enumerate(F):
        if i % 3 == 0:
            out.append("f %d/1/1 %d/2/1 %d/3/1" % (a + 1, b + 1, c + 1))
        elif i % 3 == 1:
            out.append("f %d//1 %d//1 %d//1" % (a - 8, b - 8, c - 8))
        else:
            out.append("f %d %d %d" % (a + 1, b + 1, c + 1))
    out.append("f 1 2 3 4")
    return ("\n".join(out) + "\n").encode()


def ply_header(fmt, vtype="float", itype="int", extra=""):
    return ("ply\nformat %s 1.0\ncomment seed\nelement vertex %d\nproperty %s x\nproperty %s y\n"
            "property %s z\n%selement face %d\nproperty list uchar %s vertex_indices\nend_header\n"
            % (fmt, len(V), vtype, vtype, vtype, extra, len(F), itype)).encode()


def ply_ascii():
    body = "".join("%g %g %g\n" % p for p in V) + "".join("3 %d %d %d\n" % f for f in F)
    return ply_header("ascii") + body.encode()


def ply_binary(endian, vtype, vfmt, itype, ifmt):
    e = "<" if endian == "little" else ">"
    out = ply_header("binary_%s_endian" % endian, vtype, itype)
    for p in V:
        out += struct.pack(e + vfmt * 3, *p)
    for f in F:
        out += struct.pack(e + "B" + ifmt * 3, 3, *f)
    return out


def stl_binary():
    out = b"seed".ljust(80, b" ") + struct.pack("<I", len(F))
    for f in F:
        out += struct.pack("<3f", 0, 0, 0)
        for i in f:
            out += struct.pack("<3f", *V[i])
        out += b"\0\0"
    return out


def stl_ascii():
    out = ["solid seed"]
    for f in F:
        out += ["facet normal 0 0 0", "outer loop"]
        out += ["vertex %g %g %g" % V[i] for i in f]
        out += ["endloop", "endfacet"]
    return ("\n".join(out + ["endsolid seed"]) + "\n").encode()


def gltf_parts():
    pos = b"".join(struct.pack("<3f", *p) for p in V)
    idx = b"".join(struct.pack("<3H", *f) for f in F)
    bin_ = pos + idx
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "translation": [1, 0, 0]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "mode": 4}]}],
        "buffers": [{"byteLength": len(bin_)}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": len(pos), "target": 34962},
            {"buffer": 0, "byteOffset": len(pos), "byteLength": len(idx), "target": 34963},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": len(V), "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 1]},
            {"bufferView": 1, "componentType": 5123, "count": 3 * len(F), "type": "SCALAR"},
        ],
    }
    return doc, bin_


def gltf():
    doc, bin_ = gltf_parts()
    doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(bin_).decode()
    return json.dumps(doc).encode()


def glb():
    doc, bin_ = gltf_parts()
    j = json.dumps(doc).encode()
    j += b" " * (-len(j) % 4)
    bin_ += b"\0" * (-len(bin_) % 4)
    total = 12 + 8 + len(j) + 8 + len(bin_)
    return (struct.pack("<4sII", b"glTF", 2, total) + struct.pack("<I4s", len(j), b"JSON") + j
            + struct.pack("<I4s", len(bin_), b"BIN\0") + bin_)


def decimate_seeds():
    """The byte layout of sidm_fuzz::small_mesh: count, 3 bytes per vertex, 3 per face, ratio."""
    seeds = {}
    for name, (verts, faces) in {
        "cube": (V, F),
        "fan": ([(0, 0, 0), (8, 0, 0), (0, 8, 0), (0, 0, 8), (-8, 0, 0), (0, -8, 0)],
                [(0, 1, 2), (0, 2, 3), (0, 3, 1), (0, 1, 4), (0, 4, 5)]),
    }.items():
        b = bytes([len(verts) - 3])
        for p in verts:
            b += bytes((8 * x) & 0xFF for x in p)
        for f in faces:
            b += bytes(f)
        seeds[name] = b + bytes([64, 0])
    return seeds


ASSETS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "shared", "assets")


def glb_parts(data):
    """The JSON object and BIN chunk of a GLB."""
    jlen = struct.unpack_from("<I", data, 12)[0]
    doc = json.loads(data[20:20 + jlen])
    at = 20 + jlen
    blen = struct.unpack_from("<I", data, at)[0] if at + 8 <= len(data) else 0
    return doc, data[at + 8:at + 8 + blen]


def shared_glbs():
    if not os.path.isdir(ASSETS):
        return {}
    out = {}
    for name in sorted(os.listdir(ASSETS)):
        p = os.path.join(ASSETS, name)
        if name.endswith(".glb") and os.path.getsize(p) < 400_000:
            with open(p, "rb") as f:
                out[name] = f.read()
    return out


def meshopt_seeds(glbs):
    """sidm_fuzz::decode_meshopt's layout: mode, filter, stride code, count (u16), component
    type, then the compressed stream."""
    modes = {"ATTRIBUTES": 0, "TRIANGLES": 1, "INDICES": 2}
    filters = {"NONE": 0, "OCTAHEDRAL": 1, "QUATERNION": 2, "EXPONENTIAL": 3, "COLOR": 4}
    seeds = {}
    for name, data in glbs.items():
        doc, bin_ = glb_parts(data)
        for i, v in enumerate(doc.get("bufferViews", [])):
            e = v.get("extensions", {}).get("EXT_meshopt_compression")
            if not e or e.get("buffer") != 0:
                continue
            stride = e["byteStride"]
            code = {2: 0, 3: 1}.get(stride, stride // 4 + 1 if stride <= 24 else 7)
            off = e.get("byteOffset", 0)
            head = bytes([modes.get(e["mode"], 3), filters.get(e.get("filter", "NONE"), 0), code])
            head += struct.pack("<H", min(e["count"], 65535)) + bytes([1])
            seeds["%s-view%d" % (name, i)] = head + bin_[off:off + e["byteLength"]]
    return seeds


def main():
    root = sys.argv[1]
    glbs = shared_glbs()
    files = {
        "read_obj": {"cube.obj": obj()},
        "read_ply": {
            "ascii.ply": ply_ascii(),
            "le_float.ply": ply_binary("little", "float", "f", "int", "i"),
            "be_double.ply": ply_binary("big", "double", "d", "uint", "I"),
            "le_ushort.ply": ply_binary("little", "float", "f", "ushort", "H"),
        },
        "read_gltf": {"cube.gltf": gltf()},
        "read_glb": {"cube.glb": glb()},
        "read_stl": {"binary.stl": stl_binary(), "ascii.stl": stl_ascii()},
        "decimate": decimate_seeds(),
        "read_scene": dict({"cube.glb": glb()}, **glbs),
        "decode_meshopt": meshopt_seeds(glbs),
    }
    for target, seeds in files.items():
        d = os.path.join(root, target)
        os.makedirs(d, exist_ok=True)
        for name, data in seeds.items():
            with open(os.path.join(d, "seed-" + name), "wb") as f:
                f.write(data)


if __name__ == "__main__":
    main()

//! Wavefront OBJ writer.
//!
//! ```text
//! materials from an OBJ: "mtllib A.mtl B.mtl"   // the source's names, relative to it
//! for p in positions: "v x y z [r g b]"  // shortest round-trip decimal (ryu), so
//! for t in uv values: "vt u v"           //   read(write(m)) == m bit for bit
//! for n in normal values: "vn x y z"
//! order = face order, or a stable sort by (group, material slot) when the groups or the
//!         slots are not first used in increasing order (so the reader, which numbers them
//!         by first use, gets the same numbers)
//! for each face in order: "g NAME" when its group differs from the previous face's,
//!     "usemtl NAME" when its slot does (or the group changed);
//!     "f a b c" with a = v[/vt][/vn], 1-based
//! ```
//!
//! Groups are written as `g` records (an `o` of the source comes back as a `g`: both start
//! a group). A [`sidm_mesh::Semantic::Color`] set 0 stream is written as `v x y z r g b`
//! when every corner of a vertex has the same colour (OBJ colours are per vertex; alpha is
//! not written), else not at all.
//!
//! The `.mtl` files are not copied: `mtllib` names them as the source did, so they resolve
//! when the output is written next to the source (or the files are copied by hand).
//! Slots without faces cannot be written (OBJ has no empty `usemtl` group).
//!
//! Everything goes into one buffer (ryu/itoa, no `fmt` machinery); the caller writes it
//! atomically.

use crate::per_vertex::per_vertex;
use sidm_mesh::{Groups, MaterialSource, Materials, Mesh, Semantic, Wedges};

/// Encode `mesh` as OBJ text.
pub(crate) fn encode_obj(mesh: &Mesh) -> Vec<u8> {
    let uv = mesh.uv.as_ref().filter(|w| w.corners.len() == mesh.faces.len());
    let nrm = mesh.normals.as_ref().filter(|w| w.corners.len() == mesh.faces.len());
    let n_values =
        mesh.positions.len() + uv.map_or(0, |w| w.values.len()) + nrm.map_or(0, |w| w.values.len());
    let mut out = Vec::with_capacity(32 + n_values * 30 + mesh.faces.len() * 3 * 16);
    out.extend_from_slice(b"# written by sidm\n");
    let materials = mesh.materials.as_ref().filter(|m| m.face.len() == mesh.faces.len());
    if let Some(MaterialSource::Obj { libraries }) = materials.map(|m| &m.source) {
        if !libraries.is_empty() {
            out.extend_from_slice(b"mtllib ");
            out.extend_from_slice(libraries.join(" ").as_bytes());
            out.push(b'\n');
        }
    }
    write_vertex_records(&mut out, mesh, uv, nrm);
    let groups = mesh.groups.as_ref().filter(|g| g.face.len() == mesh.faces.len());
    let order =
        face_order(mesh.faces.len(), groups.map(|g| g.face.as_slice()), materials.map(|m| m.face.as_slice()));
    write_face_records(&mut out, mesh, &order, Streams { uv, nrm, groups, materials });
    out
}

/// The per-face streams a face record and its `g` / `usemtl` switches are written from.
#[derive(Clone, Copy)]
struct Streams<'a> {
    uv: Option<&'a Wedges<2>>,
    nrm: Option<&'a Wedges<3>>,
    groups: Option<&'a Groups>,
    materials: Option<&'a Materials>,
}

/// The `v` (with the per-vertex colour, when there is one), `vt` and `vn` records.
fn write_vertex_records(out: &mut Vec<u8>, mesh: &Mesh, uv: Option<&Wedges<2>>, nrm: Option<&Wedges<3>>) {
    let mut fb = ryu::Buffer::new();
    let mut vec_line = |out: &mut Vec<u8>, key: &[u8], xs: &[f64]| {
        out.extend_from_slice(key);
        for &x in xs {
            out.push(b' ');
            push_f64(out, &mut fb, x);
        }
        out.push(b'\n');
    };
    let colors = vertex_colors(mesh);
    for (v, p) in mesh.positions.iter().enumerate() {
        match &colors {
            None => vec_line(out, b"v", p),
            Some(c) => vec_line(out, b"v", &[p[0], p[1], p[2], c[v][0], c[v][1], c[v][2]]),
        }
    }
    if let Some(w) = uv {
        for t in &w.values {
            vec_line(out, b"vt", t);
        }
    }
    if let Some(w) = nrm {
        for n in &w.values {
            vec_line(out, b"vn", n);
        }
    }
}

/// The faces in `order`: a `g` record where the group changes, a `usemtl` where the slot
/// changes (or the group did), then `f a b c`.
fn write_face_records(out: &mut Vec<u8>, mesh: &Mesh, order: &[usize], s: Streams<'_>) {
    let mut ib = itoa::Buffer::new();
    let mut previous = None;
    let mut previous_group = None;
    for &f in order {
        if let Some(g) = s.groups {
            let gi = g.face[f];
            if previous_group != Some(gi) {
                out.extend_from_slice(b"g");
                if let Some(name) = g.names.get(gi as usize).filter(|n| !n.is_empty()) {
                    out.push(b' ');
                    out.extend_from_slice(name.as_bytes());
                }
                out.push(b'\n');
                previous_group = Some(gi);
                previous = None;
            }
        }
        if let Some(m) = s.materials {
            let slot = m.face[f];
            if previous != Some(slot) {
                out.extend_from_slice(b"usemtl ");
                out.extend_from_slice(
                    m.names.get(slot as usize).map_or("default", |n| n.as_str()).as_bytes(),
                );
                out.push(b'\n');
                previous = Some(slot);
            }
        }
        write_face(out, &mut ib, &mesh.faces[f], f, s.uv, s.nrm);
    }
}

/// One `f a b c` record, a = v[/vt][/vn] 1-based.
#[inline]
fn write_face(
    out: &mut Vec<u8>,
    ib: &mut itoa::Buffer,
    face: &[u32; 3],
    f: usize,
    uv: Option<&Wedges<2>>,
    nrm: Option<&Wedges<3>>,
) {
    out.push(b'f');
    for (k, &v) in face.iter().enumerate() {
        out.push(b' ');
        out.extend_from_slice(ib.format(v as u64 + 1).as_bytes());
        match (uv, nrm) {
            (None, None) => {}
            (Some(t), None) => {
                out.push(b'/');
                out.extend_from_slice(ib.format(t.corners[f][k] as u64 + 1).as_bytes());
            }
            (None, Some(n)) => {
                out.extend_from_slice(b"//");
                out.extend_from_slice(ib.format(n.corners[f][k] as u64 + 1).as_bytes());
            }
            (Some(t), Some(n)) => {
                out.push(b'/');
                out.extend_from_slice(ib.format(t.corners[f][k] as u64 + 1).as_bytes());
                out.push(b'/');
                out.extend_from_slice(ib.format(n.corners[f][k] as u64 + 1).as_bytes());
            }
        }
    }
    out.push(b'\n');
}

/// The order faces are written in: as stored when the groups and the slots are each first
/// used in increasing order (or there are none), else stably sorted by (group, slot).
fn face_order(n: usize, groups: Option<&[u32]>, slots: Option<&[u32]>) -> Vec<usize> {
    let mut order: Vec<usize> = (0..n).collect();
    if groups.is_none_or(in_first_use_order) && slots.is_none_or(in_first_use_order) {
        return order;
    }
    let key = |s: Option<&[u32]>, f: usize| s.map_or(0, |s| s[f]);
    order.sort_by_key(|&f| (key(groups, f), key(slots, f)));
    order
}

/// True when the labels are first used in increasing order (0, then 1, ...).
fn in_first_use_order(labels: &[u32]) -> bool {
    let mut highest: Option<u32> = None;
    let mut seen = std::collections::HashSet::new();
    labels.iter().all(|&s| {
        if seen.insert(s) {
            let ok = highest.is_none_or(|h| s > h);
            highest = Some(s);
            ok
        } else {
            true
        }
    })
}

/// The RGB colour of every vertex from the colour set 0 stream, when each vertex has one
/// colour on all its corners (unreferenced vertices: black); `None` without such a stream.
fn vertex_colors(mesh: &Mesh) -> Option<Vec<[f64; 3]>> {
    let a =
        mesh.attribute(&Semantic::Color(0)).filter(|a| a.dim >= 3 && a.corners.len() == mesh.faces.len())?;
    let v = per_vertex(&mesh.faces, mesh.positions.len(), &a.values, a.dim, &a.corners)?;
    Some(v.chunks_exact(a.dim).map(|c| [c[0], c[1], c[2]]).collect())
}

/// Shortest decimal that parses back to `x` exactly; `1.0` is written `1`.
#[inline]
pub(crate) fn push_f64(out: &mut Vec<u8>, buf: &mut ryu::Buffer, x: f64) {
    let s = buf.format(x).as_bytes();
    let s = s.strip_suffix(b".0").unwrap_or(s);
    out.extend_from_slice(s);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::obj_read::parse_obj;

    #[test]
    fn floats_round_trip_bit_exactly() {
        let xs = [0.1, -0.0, 1.0, 1e-300, 5e-324, 1.7976931348623157e308, 0.037830, 1.0 / 3.0];
        let mesh = Mesh::new(
            vec![[xs[0], xs[1], xs[2]], [xs[3], xs[4], xs[5]], [xs[6], xs[7], 2.0]],
            vec![[0, 1, 2]],
        );
        let bytes = encode_obj(&mesh);
        let (back, _) = parse_obj(&bytes).unwrap();
        for (a, b) in mesh.positions.iter().flatten().zip(back.positions.iter().flatten()) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        assert!(String::from_utf8(bytes).unwrap().contains("\nv 0.1 -0 1\n"));
    }
}

#[cfg(test)]
mod material_tests {
    use super::*;
    use crate::obj_read::parse_obj;
    use sidm_mesh::Materials;

    fn quad_strip(slots: Vec<u32>) -> Mesh {
        let n = slots.len() as u32;
        let positions = (0..n + 2).map(|i| [i as f64, (i % 2) as f64, 0.0]).collect();
        let faces = (0..n).map(|i| [i, i + 1, i + 2]).collect();
        let mut m = Mesh::new(positions, faces);
        m.materials = Some(Materials {
            names: vec!["a".into(), "b b".into()],
            face: slots,
            source: MaterialSource::Obj { libraries: vec!["x.mtl".into(), "sub/y.mtl".into()] },
        });
        m
    }

    #[test]
    fn face_order_is_kept_when_slots_are_in_first_use_order() {
        let m = quad_strip(vec![0, 0, 1, 0, 1]);
        let text = String::from_utf8(encode_obj(&m)).unwrap();
        assert!(text.contains("mtllib x.mtl sub/y.mtl\n"), "{text}");
        assert_eq!(text.matches("usemtl").count(), 4);
        let (back, _) = parse_obj(text.as_bytes()).unwrap();
        assert_eq!(back, m);
    }

    #[test]
    fn groups_and_colours_round_trip() {
        let mut m = quad_strip(vec![0, 1, 1, 0, 1]);
        m.groups =
            Some(sidm_mesh::Groups { names: vec!["a".into(), "b c".into()], face: vec![0, 0, 1, 1, 1] });
        let n = m.positions.len();
        m.extra.push(sidm_mesh::Attribute {
            semantic: Semantic::Color(0),
            encoding: sidm_mesh::Encoding::F32,
            dim: 3,
            values: (0..3 * n).map(|i| i as f64 / 30.0).collect(),
            corners: m.faces.clone(),
        });
        let text = String::from_utf8(encode_obj(&m)).unwrap();
        assert!(text.contains("\ng a\nusemtl a\n") && text.contains("\ng b c\nusemtl b b\n"), "{text}");
        let (back, _) = parse_obj(text.as_bytes()).unwrap();
        assert_eq!(back, m);
        // groups out of first-use order: sorted by (group, slot), read back with the names
        m.groups.as_mut().unwrap().face = vec![1, 0, 1, 0, 1];
        let (back, _) = parse_obj(&encode_obj(&m)).unwrap();
        let g = back.groups.unwrap();
        assert_eq!(g.names, vec!["a".to_string(), "b c".into()]);
        assert_eq!(g.face, vec![0, 0, 1, 1, 1]);
        assert_eq!(back.faces, vec![m.faces[3], m.faces[1], m.faces[0], m.faces[2], m.faces[4]]);
    }

    #[test]
    fn faces_are_sorted_stably_when_slots_come_out_of_order() {
        let m = quad_strip(vec![1, 0, 1, 0]);
        let (back, _) = parse_obj(&encode_obj(&m)).unwrap();
        let back_m = back.materials.as_ref().unwrap();
        assert_eq!(back_m.names, m.materials.as_ref().unwrap().names);
        assert_eq!(back_m.face, vec![0, 0, 1, 1]);
        assert_eq!(back.faces, vec![m.faces[1], m.faces[3], m.faces[0], m.faces[2]]);
    }
}

//! Wavefront OBJ writer.
//!
//! ```text
//! for p in positions: "v x y z"          // shortest round-trip decimal (ryu), so
//! for t in uv values: "vt u v"           //   read(write(m)) == m bit for bit
//! for n in normal values: "vn x y z"
//! for each face: "f a b c" with a = v[/vt][/vn], 1-based
//! ```
//!
//! Everything goes into one buffer (ryu/itoa, no `fmt` machinery); the caller writes it
//! atomically.

use sidm_mesh::Mesh;

/// Encode `mesh` as OBJ text.
pub(crate) fn encode_obj(mesh: &Mesh) -> Vec<u8> {
    let uv = mesh.uv.as_ref().filter(|w| w.corners.len() == mesh.faces.len());
    let nrm = mesh.normals.as_ref().filter(|w| w.corners.len() == mesh.faces.len());
    let n_values =
        mesh.positions.len() + uv.map_or(0, |w| w.values.len()) + nrm.map_or(0, |w| w.values.len());
    let mut out = Vec::with_capacity(32 + n_values * 30 + mesh.faces.len() * 3 * 16);
    out.extend_from_slice(b"# written by sidm\n");
    let mut fb = ryu::Buffer::new();
    let mut ib = itoa::Buffer::new();
    let mut vec_line = |out: &mut Vec<u8>, key: &[u8], xs: &[f64]| {
        out.extend_from_slice(key);
        for &x in xs {
            out.push(b' ');
            push_f64(out, &mut fb, x);
        }
        out.push(b'\n');
    };
    for p in &mesh.positions {
        vec_line(&mut out, b"v", p);
    }
    if let Some(w) = uv {
        for t in &w.values {
            vec_line(&mut out, b"vt", t);
        }
    }
    if let Some(w) = nrm {
        for n in &w.values {
            vec_line(&mut out, b"vn", n);
        }
    }
    for (f, face) in mesh.faces.iter().enumerate() {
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
    out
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

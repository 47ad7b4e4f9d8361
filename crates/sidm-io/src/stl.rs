//! STL read (binary and ascii) and write (binary).
//!
//! ```text
//! binary: 80-byte header, u32 n, n x (normal f32x3, 3 x vertex f32x3, u16 attribute)
//! ascii:  solid NAME { facet normal nx ny nz outer loop vertex x y z (x3) endloop endfacet }
//! read:   a file whose size is exactly 84 + 50 n is binary (some binary headers start with
//!         "solid"); else "solid" => ascii; triangles keep their order, positions are
//!         welded when exactly equal (STL has no indices), in first-seen order.
//! write:  binary, positions as f32, the facet normal from the f32 cross product.
//! ```

use crate::error::Failure;
use crate::weld::Welder;
use sidm_mesh::Mesh;

pub(crate) fn parse_stl(bytes: &[u8]) -> Result<(Mesh, Vec<String>), Failure> {
    if bytes.is_empty() {
        return Err(Failure::msg("file is empty"));
    }
    let binary_size = |n: u32| 84 + 50 * n as u64;
    let declared = bytes.get(80..84).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
    let is_binary = declared.is_some_and(|n| binary_size(n) == bytes.len() as u64);
    if is_binary || !bytes.trim_ascii_start().starts_with(b"solid") {
        parse_binary(bytes)
    } else {
        parse_ascii(bytes)
    }
}

fn parse_binary(bytes: &[u8]) -> Result<(Mesh, Vec<String>), Failure> {
    if bytes.len() < 84 {
        return Err(Failure::msg("truncated binary payload: the STL header needs 84 bytes"));
    }
    let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
    let present = (bytes.len() - 84) / 50;
    if present < n {
        return Err(Failure::msg(format!(
            "truncated binary payload: expected {n} triangles, file ends after {present}"
        )));
    }
    let mut weld = Welder::<3>::with_capacity(n / 2);
    let mut faces = Vec::with_capacity(n);
    for (t, rec) in bytes[84..84 + 50 * n].chunks_exact(50).enumerate() {
        let mut face = [0u32; 3];
        for (k, idx) in face.iter_mut().enumerate() {
            let mut p = [0.0f64; 3];
            for (c, x) in p.iter_mut().enumerate() {
                let o = 12 + 12 * k + 4 * c;
                *x = f32::from_le_bytes([rec[o], rec[o + 1], rec[o + 2], rec[o + 3]]) as f64;
            }
            if !p.iter().all(|x| x.is_finite()) {
                return Err(Failure::msg(format!("triangle {t} has a non-finite coordinate")));
            }
            *idx = weld.insert(p);
        }
        faces.push(face);
    }
    Ok((Mesh::new(weld.values, faces), Vec::new()))
}

fn parse_ascii(bytes: &[u8]) -> Result<(Mesh, Vec<String>), Failure> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count() + 1;
        Failure::at(line, "invalid UTF-8 in an ascii STL")
    })?;
    let mut weld = Welder::<3>::with_capacity(text.len() / 200);
    let mut faces = Vec::new();
    let mut corner = [0u32; 3];
    let mut k = 0;
    for (i, line) in text.lines().enumerate() {
        let mut tok = line.split_ascii_whitespace();
        match tok.next() {
            Some("vertex") => {
                let mut p = [0.0f64; 3];
                for x in p.iter_mut() {
                    let s = tok.next().ok_or_else(|| Failure::at(i + 1, "vertex needs 3 coordinates"))?;
                    *x = s
                        .parse()
                        .map_err(|_| Failure::at(i + 1, format!("cannot parse '{s}' as a number")))?;
                }
                if let Some(x) = p.iter().find(|x| !x.is_finite()) {
                    let what = if x.is_nan() { "NaN" } else { "inf" };
                    return Err(Failure::at(i + 1, format!("vertex has a non-finite coordinate ({what})")));
                }
                if k == 3 {
                    return Err(Failure::at(i + 1, "facet with more than 3 vertices"));
                }
                corner[k] = weld.insert(p);
                k += 1;
            }
            Some("endfacet") | Some("endloop") if k > 0 => {
                if k != 3 {
                    return Err(Failure::at(i + 1, format!("facet with {k} vertices")));
                }
                faces.push(corner);
                k = 0;
            }
            _ => {}
        }
    }
    if k != 0 {
        return Err(Failure::msg("truncated file: the last facet is incomplete"));
    }
    Ok((Mesh::new(weld.values, faces), Vec::new()))
}

pub(crate) fn encode_stl(mesh: &Mesh) -> Vec<u8> {
    let mut out = Vec::with_capacity(84 + 50 * mesh.faces.len());
    let mut header = [b' '; 80];
    header[..17].copy_from_slice(b"binary STL (sidm)");
    out.extend_from_slice(&header);
    out.extend_from_slice(&(mesh.faces.len() as u32).to_le_bytes());
    for f in &mesh.faces {
        let p = f.map(|i| mesh.positions[i as usize].map(|x| x as f32));
        let e1 = [p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]];
        let e2 = [p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]];
        let mut n =
            [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if len > 0.0 {
            n = n.map(|x| x / len);
        }
        for x in n.iter().chain(p.iter().flatten()) {
            out.extend_from_slice(&x.to_le_bytes());
        }
        out.extend_from_slice(&[0, 0]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetra() -> Mesh {
        Mesh::new(
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            vec![[0, 1, 2], [0, 3, 1], [1, 3, 2], [0, 2, 3]],
        )
    }

    #[test]
    fn binary_round_trip_welds_back() {
        let m = tetra();
        let (back, _) = parse_stl(&encode_stl(&m)).unwrap();
        assert_eq!(back, m);
    }

    #[test]
    fn ascii_and_truncation() {
        let text = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n\
                    endloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0 1 0\n\
                    vertex -1 0 0\nendloop\nendfacet\nendsolid t\n";
        let (m, _) = parse_stl(text.as_bytes()).unwrap();
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.faces, vec![[0, 1, 2], [0, 2, 3]]);
        let e = parse_stl(text.replace("vertex 1 0 0", "vertex 1 nan 0").as_bytes()).unwrap_err();
        assert_eq!(e.line, Some(5));
        let mut b = encode_stl(&tetra());
        b.truncate(84 + 50 * 2 + 7);
        let e = parse_stl(&b).unwrap_err();
        assert_eq!(e.message, "truncated binary payload: expected 4 triangles, file ends after 2");
    }
}

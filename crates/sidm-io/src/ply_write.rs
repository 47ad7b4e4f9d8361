//! PLY writer: binary little endian by default, ascii and big endian on request.
//!
//! ```text
//! ply / format ... 1.0 / comment written by sidm
//! element vertex N: double x, y, z   (float with PlyPrecision::Float)
//!                   [uchar red, green, blue]   (write_ply_colored)
//! element face M:   list uchar int vertex_indices (uint if N > i32::MAX)
//! ```
//!
//! Positions are written as `double` by default so read(write(m)) == m exactly; most tools
//! (MeshLab, Blender, Open3D) read double PLY. `PlyPrecision::Float` writes the float32
//! layout some older tools expect, at the cost of rounding. Ascii uses the shortest
//! round-trip decimal of the stored precision. UVs and normals are not written (PLY has
//! per-vertex attributes only, our wedges are per corner).

use crate::obj_write::push_f64;
use sidm_mesh::Mesh;

/// PLY body encoding.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlyFormat {
    Ascii,
    #[default]
    BinaryLittleEndian,
    BinaryBigEndian,
}

/// Scalar type of the written coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlyPrecision {
    /// float32: smaller, lossy for f64 positions.
    Float,
    /// float64: lossless (the default).
    #[default]
    Double,
}

/// How a PLY file is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PlyOptions {
    pub format: PlyFormat,
    pub precision: PlyPrecision,
}

/// Encode `mesh` (and optional per-vertex colours, one per position) as PLY.
pub(crate) fn encode_ply(mesh: &Mesh, colors: Option<&[[u8; 3]]>, opt: &PlyOptions) -> Vec<u8> {
    debug_assert!(colors.is_none_or(|c| c.len() == mesh.positions.len()));
    let format = match opt.format {
        PlyFormat::Ascii => "ascii",
        PlyFormat::BinaryLittleEndian => "binary_little_endian",
        PlyFormat::BinaryBigEndian => "binary_big_endian",
    };
    let scalar = match opt.precision {
        PlyPrecision::Float => "float",
        PlyPrecision::Double => "double",
    };
    let wide = mesh.positions.len() > i32::MAX as usize;
    let index = if wide { "uint" } else { "int" };
    let mut out = Vec::with_capacity(256 + mesh.positions.len() * 30 + mesh.faces.len() * 16);
    let mut head = format!(
        "ply\nformat {format} 1.0\ncomment written by sidm\nelement vertex {}\n\
         property {scalar} x\nproperty {scalar} y\nproperty {scalar} z\n",
        mesh.positions.len()
    );
    if colors.is_some() {
        head.push_str("property uchar red\nproperty uchar green\nproperty uchar blue\n");
    }
    head.push_str(&format!(
        "element face {}\nproperty list uchar {index} vertex_indices\nend_header\n",
        mesh.faces.len()
    ));
    out.extend_from_slice(head.as_bytes());
    match opt.format {
        PlyFormat::Ascii => ascii_body(&mut out, mesh, colors, opt.precision),
        PlyFormat::BinaryLittleEndian => binary_body::<false>(&mut out, mesh, colors, opt.precision),
        PlyFormat::BinaryBigEndian => binary_body::<true>(&mut out, mesh, colors, opt.precision),
    }
    out
}

fn ascii_body(out: &mut Vec<u8>, mesh: &Mesh, colors: Option<&[[u8; 3]]>, prec: PlyPrecision) {
    let mut fb = ryu::Buffer::new();
    let mut ib = itoa::Buffer::new();
    for (v, p) in mesh.positions.iter().enumerate() {
        for (k, &x) in p.iter().enumerate() {
            if k > 0 {
                out.push(b' ');
            }
            match prec {
                PlyPrecision::Double => push_f64(out, &mut fb, x),
                PlyPrecision::Float => {
                    let s = fb.format(x as f32).as_bytes();
                    out.extend_from_slice(s.strip_suffix(b".0").unwrap_or(s));
                }
            }
        }
        if let Some(c) = colors {
            for &ch in &c[v] {
                out.push(b' ');
                out.extend_from_slice(ib.format(ch).as_bytes());
            }
        }
        out.push(b'\n');
    }
    for f in &mesh.faces {
        out.push(b'3');
        for &i in f {
            out.push(b' ');
            out.extend_from_slice(ib.format(i).as_bytes());
        }
        out.push(b'\n');
    }
}

fn binary_body<const BE: bool>(
    out: &mut Vec<u8>,
    mesh: &Mesh,
    colors: Option<&[[u8; 3]]>,
    prec: PlyPrecision,
) {
    for (v, p) in mesh.positions.iter().enumerate() {
        for &x in p {
            match prec {
                PlyPrecision::Double => {
                    out.extend_from_slice(&if BE { x.to_be_bytes() } else { x.to_le_bytes() })
                }
                PlyPrecision::Float => {
                    let x = x as f32;
                    out.extend_from_slice(&if BE { x.to_be_bytes() } else { x.to_le_bytes() })
                }
            }
        }
        if let Some(c) = colors {
            out.extend_from_slice(&c[v]);
        }
    }
    for f in &mesh.faces {
        out.push(3);
        for &i in f {
            out.extend_from_slice(&if BE { i.to_be_bytes() } else { i.to_le_bytes() });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ply_read::parse_ply;

    fn mesh() -> Mesh {
        Mesh::new(
            vec![[0.1, -0.0, 1.0 / 3.0], [1e-300, 2.5, 7.0], [-1.0, 1e10, 0.0]],
            vec![[0, 1, 2], [2, 1, 0]],
        )
    }

    #[test]
    fn double_round_trips_exactly_in_every_encoding() {
        let m = mesh();
        for format in [PlyFormat::Ascii, PlyFormat::BinaryLittleEndian, PlyFormat::BinaryBigEndian] {
            let opt = PlyOptions { format, precision: PlyPrecision::Double };
            let (back, _) = parse_ply(&encode_ply(&m, None, &opt)).unwrap();
            assert_eq!(back, m, "{format:?}");
            let colors = [[255, 0, 0], [0, 255, 0], [1, 2, 3]];
            let (back, _) = parse_ply(&encode_ply(&m, Some(&colors), &opt)).unwrap();
            assert_eq!(back, m, "{format:?} coloured");
        }
    }

    #[test]
    fn float_rounds_to_f32() {
        let m = mesh();
        for format in [PlyFormat::Ascii, PlyFormat::BinaryLittleEndian] {
            let opt = PlyOptions { format, precision: PlyPrecision::Float };
            let (back, _) = parse_ply(&encode_ply(&m, None, &opt)).unwrap();
            for (a, b) in m.positions.iter().flatten().zip(back.positions.iter().flatten()) {
                assert_eq!(*b, *a as f32 as f64);
            }
        }
    }

    #[test]
    fn colored_header_declares_rgb() {
        let bytes = encode_ply(
            &mesh(),
            Some(&[[9, 8, 7]; 3]),
            &PlyOptions { format: PlyFormat::Ascii, ..Default::default() },
        );
        let text = String::from_utf8(bytes).unwrap();
        assert!(text.contains("property uchar red\nproperty uchar green\nproperty uchar blue\n"));
        assert!(text.contains("\n0.1 -0 0.3333333333333333 9 8 7\n"), "{text}");
    }
}

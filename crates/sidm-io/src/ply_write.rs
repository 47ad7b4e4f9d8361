//! PLY writer: binary little endian by default, ascii and big endian on request.
//!
//! ```text
//! ply / format ... 1.0 / comment written by sidm
//! element vertex N: double x, y, z   (float with PlyPrecision::Float)
//!                   [nx, ny, nz] [s, t]  (when the wedges have no seams, i.e. one value per vertex)
//!                   [uchar red, green, blue]   (write_ply_colored)
//!                   [red, green, blue [alpha]] (a per-vertex Color(0) stream: uchar for
//!                                               U8Norm, ushort for U16Norm, else float)
//! element face M:   list uchar int vertex_indices (uint if N > i32::MAX)
//! ```
//!
//! Positions are written as `double` by default so read(write(m)) == m exactly; most tools
//! (MeshLab, Blender, Open3D) read double PLY. `PlyPrecision::Float` writes the float32
//! layout some older tools expect, at the cost of rounding. Ascii uses the shortest
//! round-trip decimal of the stored precision. PLY attributes are per vertex: normals and UVs
//! are written only when every corner of a vertex has the same value (no seams), else dropped.

use crate::obj_write::push_f64;
use crate::per_vertex::per_vertex;
use sidm_mesh::{Encoding, Mesh, Semantic, Wedges};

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
    let normals = mesh.normals.as_ref().and_then(|w| per_vertex_wedges(mesh, w));
    let uv = mesh.uv.as_ref().and_then(|w| per_vertex_wedges(mesh, w));
    let mut names = vec!["x", "y", "z"];
    if normals.is_some() {
        names.extend(["nx", "ny", "nz"]);
    }
    if uv.is_some() {
        names.extend(["s", "t"]);
    }
    // one row of scalars per vertex
    let width = names.len();
    let mut rows = Vec::with_capacity(mesh.positions.len() * width);
    for (v, p) in mesh.positions.iter().enumerate() {
        rows.extend_from_slice(p);
        if let Some(n) = &normals {
            rows.extend_from_slice(&n[v]);
        }
        if let Some(t) = &uv {
            rows.extend_from_slice(&t[v]);
        }
    }
    let wide = mesh.positions.len() > i32::MAX as usize;
    let index = if wide { "uint" } else { "int" };
    let mut out = Vec::with_capacity(256 + rows.len() * 10 + mesh.faces.len() * 16);
    let mut head = format!(
        "ply\nformat {format} 1.0\ncomment written by sidm\nelement vertex {}\n",
        mesh.positions.len()
    );
    for n in &names {
        head.push_str(&format!("property {scalar} {n}\n"));
    }
    if colors.is_some() {
        head.push_str("property uchar red\nproperty uchar green\nproperty uchar blue\n");
    }
    // the heat-map colours of write_ply_colored take the place of a colour stream
    let stream = if colors.is_none() { stream_colors(mesh) } else { None };
    if let Some(c) = &stream {
        let ty = match c.kind {
            ColorKind::U8 => "uchar",
            ColorKind::U16 => "ushort",
            ColorKind::F32 => "float",
        };
        for name in ["red", "green", "blue", "alpha"].iter().take(c.dim) {
            head.push_str(&format!("property {ty} {name}\n"));
        }
    }
    head.push_str(&format!(
        "element face {}\nproperty list uchar {index} vertex_indices\nend_header\n",
        mesh.faces.len()
    ));
    out.extend_from_slice(head.as_bytes());
    let body = Body {
        rows: &rows,
        width,
        colors,
        stream: stream.as_ref(),
        faces: &mesh.faces,
        precision: opt.precision,
    };
    match opt.format {
        PlyFormat::Ascii => body.ascii(&mut out),
        PlyFormat::BinaryLittleEndian => body.binary::<false>(&mut out),
        PlyFormat::BinaryBigEndian => body.binary::<true>(&mut out),
    }
    out
}

/// The value of each vertex when every corner of a vertex carries the same value (no
/// seams), else `None`: PLY attributes are per vertex. Unreferenced vertices get zeros.
fn per_vertex_wedges<const N: usize>(mesh: &Mesh, w: &Wedges<N>) -> Option<Vec<[f64; N]>> {
    let v = per_vertex(&mesh.faces, mesh.positions.len(), w.values.as_flattened(), N, &w.corners)?;
    Some(v.chunks_exact(N).map(|c| std::array::from_fn(|k| c[k])).collect())
}

/// How the colours of a colour stream are written.
#[derive(Clone, Copy, PartialEq)]
enum ColorKind {
    U8,
    U16,
    F32,
}

/// The per-vertex colours of the colour set 0 stream: `dim` values per vertex in `[0, 1]`.
struct StreamColors {
    kind: ColorKind,
    dim: usize,
    values: Vec<f64>,
}

impl StreamColors {
    /// Channel `c` of vertex `v` as the integer it is stored as (U8 / U16 kinds).
    fn int(&self, v: usize, c: usize) -> u16 {
        let max = if self.kind == ColorKind::U8 { 255.0 } else { 65535.0 };
        (self.values[v * self.dim + c].clamp(0.0, 1.0) * max).round() as u16
    }
}

/// The colour set 0 stream when every corner of a vertex has the same colour (PLY colours
/// are per vertex), else `None`.
fn stream_colors(mesh: &Mesh) -> Option<StreamColors> {
    let a = mesh
        .attribute(&Semantic::Color(0))
        .filter(|a| (a.dim == 3 || a.dim == 4) && a.corners.len() == mesh.faces.len())?;
    let kind = match a.encoding {
        Encoding::U8Norm => ColorKind::U8,
        Encoding::U16Norm => ColorKind::U16,
        _ => ColorKind::F32,
    };
    let values = per_vertex(&mesh.faces, mesh.positions.len(), &a.values, a.dim, &a.corners)?;
    Some(StreamColors { kind, dim: a.dim, values })
}

struct Body<'a> {
    rows: &'a [f64],
    width: usize,
    colors: Option<&'a [[u8; 3]]>,
    stream: Option<&'a StreamColors>,
    faces: &'a [[u32; 3]],
    precision: PlyPrecision,
}

impl Body<'_> {
    fn ascii(&self, out: &mut Vec<u8>) {
        let mut fb = ryu::Buffer::new();
        let mut ib = itoa::Buffer::new();
        for (v, row) in self.rows.chunks_exact(self.width).enumerate() {
            for (k, &x) in row.iter().enumerate() {
                if k > 0 {
                    out.push(b' ');
                }
                match self.precision {
                    PlyPrecision::Double => push_f64(out, &mut fb, x),
                    PlyPrecision::Float => {
                        let s = fb.format(x as f32).as_bytes();
                        out.extend_from_slice(s.strip_suffix(b".0").unwrap_or(s));
                    }
                }
            }
            if let Some(c) = self.colors {
                for &ch in &c[v] {
                    out.push(b' ');
                    out.extend_from_slice(ib.format(ch).as_bytes());
                }
            }
            if let Some(c) = self.stream {
                for ch in 0..c.dim {
                    out.push(b' ');
                    if c.kind == ColorKind::F32 {
                        let s = fb.format(c.values[v * c.dim + ch] as f32).as_bytes();
                        out.extend_from_slice(s.strip_suffix(b".0").unwrap_or(s));
                    } else {
                        out.extend_from_slice(ib.format(c.int(v, ch)).as_bytes());
                    }
                }
            }
            out.push(b'\n');
        }
        for f in self.faces {
            out.push(b'3');
            for &i in f {
                out.push(b' ');
                out.extend_from_slice(ib.format(i).as_bytes());
            }
            out.push(b'\n');
        }
    }

    fn binary<const BE: bool>(&self, out: &mut Vec<u8>) {
        for (v, row) in self.rows.chunks_exact(self.width).enumerate() {
            for &x in row {
                match self.precision {
                    PlyPrecision::Double => {
                        out.extend_from_slice(&if BE { x.to_be_bytes() } else { x.to_le_bytes() })
                    }
                    PlyPrecision::Float => {
                        let x = x as f32;
                        out.extend_from_slice(&if BE { x.to_be_bytes() } else { x.to_le_bytes() })
                    }
                }
            }
            if let Some(c) = self.colors {
                out.extend_from_slice(&c[v]);
            }
            if let Some(c) = self.stream {
                for ch in 0..c.dim {
                    match c.kind {
                        ColorKind::U8 => out.push(c.int(v, ch) as u8),
                        ColorKind::U16 => {
                            let x = c.int(v, ch);
                            out.extend_from_slice(&if BE { x.to_be_bytes() } else { x.to_le_bytes() })
                        }
                        ColorKind::F32 => {
                            let x = c.values[v * c.dim + ch] as f32;
                            out.extend_from_slice(&if BE { x.to_be_bytes() } else { x.to_le_bytes() })
                        }
                    }
                }
            }
        }
        for f in self.faces {
            out.push(3);
            for &i in f {
                out.extend_from_slice(&if BE { i.to_be_bytes() } else { i.to_le_bytes() });
            }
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
            let (mut back, _) = parse_ply(&encode_ply(&m, Some(&colors), &opt)).unwrap();
            let c = back.extra.pop().expect("the colours are read back");
            assert_eq!(c.value(2), &[1.0 / 255.0, 2.0 / 255.0, 3.0 / 255.0]);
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
    fn seamless_attributes_round_trip_seams_are_dropped() {
        let mut m = mesh();
        m.normals =
            Some(Wedges { values: vec![[0.0, 0.0, 1.0], [0.0, 1.0, 0.0]], corners: vec![[0, 1, 0]; 2] });
        // every vertex has one normal and one UV across both faces: no seam
        m.uv = Some(Wedges {
            values: vec![[0.0, 0.0], [1.0, 0.0], [0.5, 1.0]],
            corners: vec![[0, 1, 2], [2, 1, 0]],
        });
        for format in [PlyFormat::Ascii, PlyFormat::BinaryLittleEndian, PlyFormat::BinaryBigEndian] {
            let opt = PlyOptions { format, precision: PlyPrecision::Double };
            let (back, _) = parse_ply(&encode_ply(&m, None, &opt)).unwrap();
            let uv = back.uv.as_ref().expect("per-vertex UVs are written");
            for f in 0..2 {
                for k in 0..3 {
                    assert_eq!(uv.corner(f, k), m.uv.as_ref().unwrap().corner(f, k));
                }
            }
            let n = back.normals.as_ref().expect("consistent normals are written");
            assert_eq!(n.corner(0, 1), [0.0, 1.0, 0.0]);
        }
        // a seam (vertex 0 with two UVs) drops the UV stream, the normals stay
        m.uv.as_mut().unwrap().corners[1] = [2, 1, 1];
        let (back, _) = parse_ply(&encode_ply(&m, None, &PlyOptions::default())).unwrap();
        assert!(back.uv.is_none() && back.normals.is_some());
    }

    /// Colour streams of every encoding, with and without alpha, round-trip in every format.
    #[test]
    fn colour_streams_round_trip() {
        for (encoding, dim) in [(Encoding::U8Norm, 3), (Encoding::U16Norm, 4), (Encoding::F32, 4)] {
            let mut m = mesh();
            let scale = match encoding {
                Encoding::U8Norm => 255.0,
                Encoding::U16Norm => 65535.0,
                _ => 4.0,
            };
            let values = (0..3 * dim).map(|i| (i as f64 * 7.0 % scale) / scale).collect();
            m.extra.push(sidm_mesh::Attribute {
                semantic: Semantic::Color(0),
                encoding,
                dim,
                values,
                corners: m.faces.clone(),
            });
            for format in [PlyFormat::Ascii, PlyFormat::BinaryLittleEndian, PlyFormat::BinaryBigEndian] {
                let opt = PlyOptions { format, precision: PlyPrecision::Double };
                let (back, _) = parse_ply(&encode_ply(&m, None, &opt)).unwrap();
                assert_eq!(back, m, "{encoding:?} {format:?}");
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

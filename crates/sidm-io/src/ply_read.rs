//! PLY reader: ascii, binary little and big endian.
//!
//! ```text
//! header = parse_header(bytes)                   // elements with typed properties
//! for each element, in header order:
//!     vertex: per instance read every property by its type, keep x, y, z (any scalar type)
//!             and, when all present, nx, ny, nz and s, t (or u, v / texture_u, texture_v)
//!             and red, green, blue [alpha] (uchar / 255, ushort / 65535, float as is)
//!     face:   per instance read `vertex_indices` (or `vertex_index`), a list of any integer
//!             type; fan (i0, ik, ik+1); polygons with < 3 indices are skipped with a note
//!     other:  skipped by type (a binary element of scalars in one step)
//! ```
//!
//! Robustness: the header's counts are not trusted. Capacities are capped by the bytes
//! actually present, a body that ends early is a "truncated" error naming how many
//! records were complete, and every read is bounds-checked, so a lying or absurd header
//! costs neither memory nor a panic. Per-vertex normals and UVs become wedges whose corners
//! are the faces (no seams: PLY cannot express them); vertex colours become a
//! [`sidm_mesh::Semantic::Color`] set 0 stream (3 or 4 channels, its encoding the property
//! type) whose corners are the faces; anything else is skipped.

use crate::error::Failure;
use crate::ply_header::{parse_header, Element, Encoding, Kind, Scalar};
use sidm_mesh::{Attribute, Encoding as StreamEncoding, Mesh, Semantic, Wedges};

/// Why a value could not be read.
enum Stop {
    /// The body ended.
    Eof,
    /// A malformed value (ascii), with its message.
    Bad(String),
}

/// A stream of typed values (ascii tokens or binary fields).
trait Values {
    fn read(&mut self, s: Scalar) -> Result<f64, Stop>;
    /// Bytes left in the body.
    fn remaining(&self) -> usize;
    /// Line of the last value read (ascii only).
    fn line(&self) -> Option<usize>;
    /// Fewest bytes one value can take.
    fn min_value_size(&self, s: Scalar) -> usize;
    /// Skip `n` instances of a fixed-size element at once (binary); `false` if unsupported.
    fn skip_fixed(&mut self, _n: u64, _size: usize) -> Result<bool, Stop> {
        Ok(false)
    }
}

struct Binary<'a> {
    data: &'a [u8],
    pos: usize,
    big_endian: bool,
}

impl Values for Binary<'_> {
    #[inline]
    fn read(&mut self, s: Scalar) -> Result<f64, Stop> {
        let n = s.size();
        let b = self.data.get(self.pos..self.pos + n).ok_or(Stop::Eof)?;
        self.pos += n;
        let be = self.big_endian;
        macro_rules! get {
            ($t:ty, $k:literal) => {{
                let mut a = [0u8; $k];
                a.copy_from_slice(b);
                if be {
                    <$t>::from_be_bytes(a)
                } else {
                    <$t>::from_le_bytes(a)
                }
            }};
        }
        Ok(match s {
            Scalar::I8 => b[0] as i8 as f64,
            Scalar::U8 => b[0] as f64,
            Scalar::I16 => get!(i16, 2) as f64,
            Scalar::U16 => get!(u16, 2) as f64,
            Scalar::I32 => get!(i32, 4) as f64,
            Scalar::U32 => get!(u32, 4) as f64,
            Scalar::F32 => get!(f32, 4) as f64,
            Scalar::F64 => get!(f64, 8),
        })
    }
    fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }
    fn line(&self) -> Option<usize> {
        None
    }
    fn min_value_size(&self, s: Scalar) -> usize {
        s.size()
    }
    fn skip_fixed(&mut self, n: u64, size: usize) -> Result<bool, Stop> {
        let total = n.checked_mul(size as u64).ok_or(Stop::Eof)?;
        if total > self.remaining() as u64 {
            return Err(Stop::Eof);
        }
        self.pos += total as usize;
        Ok(true)
    }
}

struct Ascii<'a> {
    data: &'a [u8],
    pos: usize,
    /// Line of the next unread byte.
    line: usize,
    /// Line of the last token.
    token_line: usize,
}

impl Values for Ascii<'_> {
    #[inline]
    fn read(&mut self, s: Scalar) -> Result<f64, Stop> {
        let d = self.data;
        while self.pos < d.len() && d[self.pos].is_ascii_whitespace() {
            if d[self.pos] == b'\n' {
                self.line += 1;
            }
            self.pos += 1;
        }
        if self.pos >= d.len() {
            return Err(Stop::Eof);
        }
        let start = self.pos;
        while self.pos < d.len() && !d[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        self.token_line = self.line;
        let tok = &d[start..self.pos];
        let text = std::str::from_utf8(tok).unwrap_or("");
        let v = if s == Scalar::F32 {
            text.parse::<f32>().ok().map(f64::from)
        } else if s == Scalar::F64 {
            text.parse::<f64>().ok()
        } else {
            text.parse::<i64>().ok().map(|i| i as f64)
        };
        v.ok_or_else(|| {
            Stop::Bad(format!("cannot parse '{}' as {:?}", String::from_utf8_lossy(tok), s).to_lowercase())
        })
    }
    fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }
    fn line(&self) -> Option<usize> {
        Some(self.token_line)
    }
    fn min_value_size(&self, _s: Scalar) -> usize {
        2
    }
}

/// Parse PLY bytes into a raw (not cleaned) mesh and notes.
pub(crate) fn parse_ply(bytes: &[u8]) -> Result<(Mesh, Vec<String>), Failure> {
    let h = parse_header(bytes)?;
    let body = &bytes[h.body..];
    match h.encoding {
        Encoding::Ascii => {
            let line = h.lines + 1;
            read_body(&h.elements, &mut Ascii { data: body, pos: 0, line, token_line: line })
        }
        Encoding::BinaryLe => read_body(&h.elements, &mut Binary { data: body, pos: 0, big_endian: false }),
        Encoding::BinaryBe => read_body(&h.elements, &mut Binary { data: body, pos: 0, big_endian: true }),
    }
}

fn plural(name: &str) -> String {
    match name {
        "vertex" => "vertices".into(),
        "face" => "faces".into(),
        n => format!("{n} elements"),
    }
}

fn stop_to_failure<V: Values>(src: &V, stop: Stop, el: &Element, done: u64) -> Failure {
    match stop {
        Stop::Eof => {
            let what = if src.line().is_some() { "truncated file" } else { "truncated binary payload" };
            Failure::msg(format!(
                "{what}: expected {} {}, file ends after {done}",
                el.count,
                plural(&el.name)
            ))
        }
        Stop::Bad(m) => Failure { line: src.line(), message: m },
    }
}

/// Capacity for `count` instances, capped by what the remaining bytes can hold.
fn capacity<V: Values>(src: &V, el: &Element) -> usize {
    let min: usize = el
        .props
        .iter()
        .map(|p| match p.kind {
            Kind::Scalar(s) => src.min_value_size(s),
            Kind::List { count, .. } => src.min_value_size(count),
        })
        .sum::<usize>()
        .max(1);
    (el.count.min((src.remaining() / min) as u64)) as usize
}

fn read_body<V: Values>(elements: &[Element], src: &mut V) -> Result<(Mesh, Vec<String>), Failure> {
    let vertex = elements
        .iter()
        .find(|e| e.name == "vertex")
        .ok_or_else(|| Failure::msg("no vertex element in the header"))?;
    if vertex.count > u32::MAX as u64 {
        return Err(Failure::msg(format!("vertex count {} does not fit 32-bit indices", vertex.count)));
    }
    let mut v = Vertices::default();
    let mut faces = Vec::new();
    let mut notes = Vec::new();
    for el in elements {
        match el.name.as_str() {
            "vertex" => v = read_vertices(el, src)?,
            "face" => faces = read_faces(el, src, vertex.count, &mut notes)?,
            _ => skip(el, src)?,
        }
    }
    // per-vertex attributes become wedges whose corners are the faces themselves
    let uv = v.uv.map(|values| Wedges { values, corners: faces.clone() });
    let normals = v.normals.map(|values| Wedges { values, corners: faces.clone() });
    let extra = v
        .colors
        .map(|(dim, encoding, values)| Attribute {
            semantic: Semantic::Color(0),
            encoding,
            dim,
            values,
            corners: faces.clone(),
        })
        .into_iter()
        .collect();
    Ok((Mesh { positions: v.positions, faces, uv, normals, extra, ..Default::default() }, notes))
}

#[derive(Default)]
struct Vertices {
    positions: Vec<[f64; 3]>,
    normals: Option<Vec<[f64; 3]>>,
    uv: Option<Vec<[f64; 2]>>,
    /// Channels, encoding and `dim` values per vertex.
    colors: Option<(usize, StreamEncoding, Vec<f64>)>,
}

/// Property names read from the vertex element: slot = index into the per-vertex record.
const POSITION: [&[&str]; 3] = [&["x"], &["y"], &["z"]];
const NORMAL: [&[&str]; 3] = [&["nx"], &["ny"], &["nz"]];
const UV: [&[&str]; 2] = [&["s", "u", "texture_u", "texture_s"], &["t", "v", "texture_v", "texture_t"]];
const COLOR: [&[&str]; 3] = [&["red"], &["green"], &["blue"]];
const ALPHA: [&[&str]; 1] = [&["alpha"]];
const SKIP: usize = 12;

/// How a colour property of type `s` is stored and the divisor that maps it to `[0, 1]`; `None` for a type
/// that is no colour encoding (the channels are then skipped).
fn color_encoding(s: Scalar) -> Option<(StreamEncoding, f64)> {
    match s {
        Scalar::U8 => Some((StreamEncoding::U8Norm, 255.0)),
        Scalar::U16 => Some((StreamEncoding::U16Norm, 65535.0)),
        Scalar::F32 | Scalar::F64 => Some((StreamEncoding::F32, 1.0)),
        _ => None,
    }
}

fn read_vertices<V: Values>(el: &Element, src: &mut V) -> Result<Vertices, Failure> {
    // 0..3 position, 3..6 normal, 6..8 uv, 8..12 colour
    let mut slot = vec![SKIP; el.props.len()];
    let mut assign = |names: &[&[&str]], first: usize, required: bool| -> Result<bool, Failure> {
        let found: Vec<Option<usize>> = names.iter().map(|n| el.find(n)).collect();
        let scalar = |i: usize| matches!(el.props[i].kind, Kind::Scalar(_));
        if found.iter().all(|f| f.is_some_and(scalar)) {
            for (k, f) in found.iter().enumerate() {
                slot[f.unwrap_or_default()] = first + k;
            }
            return Ok(true);
        }
        if required {
            let missing = names.iter().zip(&found).find(|(_, f)| !f.is_some_and(scalar)).map(|(n, _)| n[0]);
            return Err(Failure::msg(format!(
                "vertex element has no scalar '{}' property",
                missing.unwrap_or("?")
            )));
        }
        Ok(false)
    };
    assign(&POSITION, 0, true)?;
    let has_normal = assign(&NORMAL, 3, false)?;
    let has_uv = assign(&UV, 6, false)?;
    let color = color_properties(el);
    if color.is_some() {
        assign(&COLOR, 8, false)?;
        if color.is_some_and(|(dim, _, _)| dim == 4) {
            assign(&ALPHA, 11, false)?;
        }
    }
    let cap = capacity(src, el);
    let mut out = Vertices {
        positions: Vec::with_capacity(cap),
        normals: has_normal.then(|| Vec::with_capacity(cap)),
        uv: has_uv.then(|| Vec::with_capacity(cap)),
        colors: color.map(|(dim, e, _)| (dim, e, Vec::with_capacity(cap * dim))),
    };
    let color_scale = color.map_or(1.0, |c| c.2);
    for done in 0..el.count {
        let mut p = [0.0f64; SKIP + 1];
        for (prop, &s) in el.props.iter().zip(&slot) {
            match prop.kind {
                Kind::Scalar(t) => p[s] = src.read(t).map_err(|e| stop_to_failure(src, e, el, done))?,
                Kind::List { count, item } => {
                    skip_list(src, count, item).map_err(|e| stop_to_failure(src, e, el, done))?
                }
            }
        }
        if let Some(k) = p[..SKIP].iter().position(|x| !x.is_finite()) {
            let x = p[k];
            let what = if x.is_nan() { "NaN" } else { "inf" };
            let attr = ["coordinate", "normal", "texture coordinate", "colour"]
                [(k >= 3) as usize + (k >= 6) as usize + (k >= 8) as usize];
            let message = match src.line() {
                Some(_) => format!("vertex has a non-finite {attr} ({what})"),
                None => format!("vertex {done} has a non-finite {attr} ({what})"),
            };
            return Err(Failure { line: src.line(), message });
        }
        out.positions.push([p[0], p[1], p[2]]);
        if let Some(n) = out.normals.as_mut() {
            n.push([p[3], p[4], p[5]]);
        }
        if let Some(t) = out.uv.as_mut() {
            t.push([p[6], p[7]]);
        }
        if let Some((dim, _, c)) = out.colors.as_mut() {
            c.extend(p[8..8 + *dim].iter().map(|x| x / color_scale));
        }
    }
    Ok(out)
}

/// The colour channels of the vertex element (3, or 4 with `alpha`), their encoding and
/// divisor, when `red`, `green` and `blue` are scalars of one colour type (`alpha` too).
fn color_properties(el: &Element) -> Option<(usize, StreamEncoding, f64)> {
    let scalar = |names: &[&str]| match el.find(names).map(|i| &el.props[i].kind) {
        Some(Kind::Scalar(s)) => Some(*s),
        _ => None,
    };
    let types: Vec<Scalar> = COLOR.iter().map(|n| scalar(n)).collect::<Option<_>>()?;
    if types.iter().any(|&t| t != types[0]) {
        return None;
    }
    let (encoding, scale) = color_encoding(types[0])?;
    let dim = if scalar(ALPHA[0]) == Some(types[0]) { 4 } else { 3 };
    Some((dim, encoding, scale))
}

fn read_faces<V: Values>(
    el: &Element,
    src: &mut V,
    vertices: u64,
    notes: &mut Vec<String>,
) -> Result<Vec<[u32; 3]>, Failure> {
    let idx = el
        .find(&["vertex_indices", "vertex_index"])
        .ok_or_else(|| Failure::msg("face element has no 'vertex_indices' property"))?;
    if !matches!(el.props[idx].kind, Kind::List { .. }) {
        return Err(Failure::msg("face property 'vertex_indices' is not a list"));
    }
    let mut out = Vec::with_capacity(capacity(src, el));
    let mut poly: Vec<u32> = Vec::with_capacity(8);
    let mut short = 0u64;
    for done in 0..el.count {
        for (k, prop) in el.props.iter().enumerate() {
            let fail = |src: &V, e| stop_to_failure(src, e, el, done);
            match prop.kind {
                Kind::Scalar(t) => {
                    src.read(t).map_err(|e| fail(src, e))?;
                }
                Kind::List { count, item } if k != idx => {
                    skip_list(src, count, item).map_err(|e| fail(src, e))?
                }
                Kind::List { count, item } => {
                    let n = list_len(src, count).map_err(|e| fail(src, e))?;
                    poly.clear();
                    for _ in 0..n {
                        let v = src.read(item).map_err(|e| fail(src, e))?;
                        if !(v >= 0.0 && v < vertices as f64 && v.fract() == 0.0) {
                            let message = match src.line() {
                                Some(_) => format!(
                                    "face refers to vertex {v}, but there are only {vertices} vertices"
                                ),
                                None => format!(
                                    "face {done} refers to vertex {v}, but there are only {vertices} vertices"
                                ),
                            };
                            return Err(Failure { line: src.line(), message });
                        }
                        poly.push(v as u32);
                    }
                }
            }
        }
        if poly.len() < 3 {
            short += 1;
            continue;
        }
        for k in 1..poly.len() - 1 {
            out.push([poly[0], poly[k], poly[k + 1]]);
        }
    }
    if short > 0 {
        notes.push(format!("{short} faces with fewer than 3 vertices ignored"));
    }
    Ok(out)
}

fn list_len<V: Values>(src: &mut V, count: Scalar) -> Result<u64, Stop> {
    let n = src.read(count)?;
    if !(n >= 0.0 && n.fract() == 0.0) {
        return Err(Stop::Bad(format!("invalid list length {n}")));
    }
    Ok(n as u64)
}

fn skip_list<V: Values>(src: &mut V, count: Scalar, item: Scalar) -> Result<(), Stop> {
    let n = list_len(src, count)?;
    for _ in 0..n {
        src.read(item)?;
    }
    Ok(())
}

fn skip<V: Values>(el: &Element, src: &mut V) -> Result<(), Failure> {
    if let Some(size) = el.fixed_size() {
        match src.skip_fixed(el.count, size) {
            Ok(true) => return Ok(()),
            Ok(false) => {}
            Err(e) => {
                let done = (src.remaining() / size.max(1)) as u64;
                return Err(stop_to_failure(src, e, el, done));
            }
        }
    }
    for done in 0..el.count {
        for prop in &el.props {
            let r = match prop.kind {
                Kind::Scalar(t) => src.read(t).map(|_| ()),
                Kind::List { count, item } => skip_list(src, count, item),
            };
            r.map_err(|e| stop_to_failure(src, e, el, done))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const ASCII: &str = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
        property float z\nproperty uchar red\nelement edge 1\nproperty int a\nproperty int b\n\
        element face 2\nproperty list uchar int vertex_indices\nproperty list uchar float tex\n\
        end_header\n0 0 0 1\n1 0 0 2\n1 1 0 3\n0 1 0 4\n0 1\n4 0 1 2 3 0\n3 0 2 3 2 0.5 0.5\n";

    #[test]
    fn ascii_with_skipped_properties_and_elements() {
        let (m, _) = parse_ply(ASCII.as_bytes()).unwrap();
        assert_eq!(m.positions[2], [1.0, 1.0, 0.0]);
        assert_eq!(m.faces, vec![[0, 1, 2], [0, 2, 3], [0, 2, 3]]);
    }

    #[test]
    fn ascii_errors_name_the_line() {
        let bad = ASCII.replace("1 1 0 3", "1 nan 0 3");
        let e = parse_ply(bad.as_bytes()).unwrap_err();
        assert_eq!(e.line, Some(17), "{e:?}");
        assert!(e.message.contains("non-finite"), "{e:?}");
        let bad = ASCII.replace("3 0 2 3 2", "3 0 2 9 2");
        let e = parse_ply(bad.as_bytes()).unwrap_err();
        assert_eq!(e.line, Some(21), "{e:?}");
        let bad = ASCII.replace("1 0 0 2", "1 zero 0 2");
        assert_eq!(parse_ply(bad.as_bytes()).unwrap_err().line, Some(16));
        let cut = &ASCII[..ASCII.len() - 20];
        let e = parse_ply(cut.as_bytes()).unwrap_err();
        assert!(e.message.starts_with("truncated file: expected 2 faces"), "{e:?}");
    }

    fn binary(count_header: u64, big: bool, vertices_written: usize) -> Vec<u8> {
        let enc = if big { "binary_big_endian" } else { "binary_little_endian" };
        let mut b = format!(
            "ply\nformat {enc} 1.0\nelement vertex {count_header}\nproperty double x\nproperty double y\n\
             property double z\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n"
        )
        .into_bytes();
        for i in 0..vertices_written {
            for x in [i as f64, 0.5, -1.0] {
                b.extend_from_slice(&if big { x.to_be_bytes() } else { x.to_le_bytes() });
            }
        }
        b.push(3);
        for i in [0u32, 1, 2] {
            b.extend_from_slice(&if big { i.to_be_bytes() } else { i.to_le_bytes() });
        }
        b
    }

    #[test]
    fn binary_both_endians() {
        for big in [false, true] {
            let (m, _) = parse_ply(&binary(3, big, 3)).unwrap();
            assert_eq!(m.positions, vec![[0.0, 0.5, -1.0], [1.0, 0.5, -1.0], [2.0, 0.5, -1.0]]);
            assert_eq!(m.faces, vec![[0, 1, 2]]);
        }
    }

    #[test]
    fn lying_and_absurd_headers_fail_cleanly() {
        // header says 1200 vertices, 17 present (the face bytes make a partial 18th)
        let e = parse_ply(&binary(1200, false, 17)).unwrap_err();
        assert_eq!(e.message, "truncated binary payload: expected 1200 vertices, file ends after 17");
        // a count beyond 32-bit indices
        let e = parse_ply(&binary(1 << 40, false, 3)).unwrap_err();
        assert!(e.message.contains("does not fit"), "{e:?}");
        // a huge but 32-bit count: no giant allocation, just truncated
        let e = parse_ply(&binary(4_000_000_000, false, 3)).unwrap_err();
        assert!(e.message.starts_with("truncated binary payload"), "{e:?}");
        // a face count of 2^60 with one face present
        let b = binary(3, false, 3);
        let body_start = b.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
        let head = String::from_utf8_lossy(&b[..body_start])
            .replace("element face 1", "element face 1152921504606846976");
        let mut nb = head.into_bytes();
        nb.extend_from_slice(&b[body_start..]);
        let e = parse_ply(&nb).unwrap_err();
        assert!(e.message.contains("expected 1152921504606846976 faces, file ends after 1"), "{e:?}");
        // an index past the vertex count
        let mut b = binary(3, false, 3);
        let n = b.len();
        b[n - 4..].copy_from_slice(&7u32.to_le_bytes());
        let e = parse_ply(&b).unwrap_err();
        assert!(e.message.contains("face 0 refers to vertex 7"), "{e:?}");
    }
}

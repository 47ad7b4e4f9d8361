//! The PLY header (Turk 1994, "The PLY Polygon File Format"): encoding, elements and their
//! typed properties.
//!
//! ```text
//! ply
//! format ascii|binary_little_endian|binary_big_endian 1.0
//! { comment ... | obj_info ... }
//! { element NAME COUNT
//!   { property TYPE NAME | property list COUNT_TYPE ITEM_TYPE NAME } }
//! end_header
//! ```

use crate::error::Failure;

/// How the body is stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Encoding {
    Ascii,
    BinaryLe,
    BinaryBe,
}

/// A PLY scalar type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(s: &str) -> Option<Scalar> {
        Some(match s {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    /// Size in bytes in a binary body.
    pub fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    pub fn is_float(self) -> bool {
        matches!(self, Scalar::F32 | Scalar::F64)
    }
}

/// A property: a scalar or a list (count type, item type).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Property {
    pub name: String,
    pub kind: Kind,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Element {
    pub name: String,
    pub count: u64,
    pub props: Vec<Property>,
}

impl Element {
    /// Bytes per instance when every property is a scalar (binary), else `None`.
    pub fn fixed_size(&self) -> Option<usize> {
        self.props
            .iter()
            .map(|p| match p.kind {
                Kind::Scalar(s) => Some(s.size()),
                Kind::List { .. } => None,
            })
            .sum()
    }

    pub fn find(&self, names: &[&str]) -> Option<usize> {
        self.props.iter().position(|p| names.contains(&p.name.as_str()))
    }
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Header {
    pub encoding: Encoding,
    pub elements: Vec<Element>,
    /// Byte offset of the body.
    pub body: usize,
    /// Number of header lines (the body's first line is `lines + 1`).
    pub lines: usize,
}

/// Longest header accepted; real headers are a few hundred bytes.
const MAX_HEADER: usize = 1 << 20;

pub(crate) fn parse_header(bytes: &[u8]) -> Result<Header, Failure> {
    if bytes.is_empty() {
        return Err(Failure::msg("file is empty"));
    }
    let mut pos = 0usize;
    let mut line_no = 0usize;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        if pos >= bytes.len() || pos > MAX_HEADER {
            return Err(Failure::msg("header has no end_header line"));
        }
        let end = bytes[pos..].iter().position(|&b| b == b'\n').map_or(bytes.len(), |k| pos + k);
        line_no += 1;
        let raw = &bytes[pos..end];
        pos = (end + 1).min(bytes.len());
        let line = std::str::from_utf8(raw)
            .map_err(|_| Failure::at(line_no, "header is not ASCII text"))?
            .trim_end_matches('\r');
        let mut tok = line.split_ascii_whitespace();
        let key = tok.next();
        if line_no == 1 {
            if key != Some("ply") || tok.next().is_some() {
                return Err(Failure::at(1, "not a PLY file (first line must be 'ply')"));
            }
            continue;
        }
        match key {
            None | Some("comment") | Some("obj_info") => {}
            Some("format") => {
                encoding = Some(match tok.next() {
                    Some("ascii") => Encoding::Ascii,
                    Some("binary_little_endian") => Encoding::BinaryLe,
                    Some("binary_big_endian") => Encoding::BinaryBe,
                    other => {
                        return Err(Failure::at(
                            line_no,
                            format!("unknown PLY format '{}'", other.unwrap_or("")),
                        ))
                    }
                });
            }
            Some("element") => {
                let name = tok.next().ok_or_else(|| Failure::at(line_no, "element without a name"))?;
                let count = tok
                    .next()
                    .and_then(|c| c.parse::<u64>().ok())
                    .ok_or_else(|| Failure::at(line_no, format!("element {name} has no valid count")))?;
                elements.push(Element { name: name.to_string(), count, props: Vec::new() });
            }
            Some("property") => {
                let el =
                    elements.last_mut().ok_or_else(|| Failure::at(line_no, "property before any element"))?;
                let bad = || Failure::at(line_no, format!("malformed property line '{line}'"));
                let t = tok.next().ok_or_else(bad)?;
                let kind = if t == "list" {
                    let count = tok.next().and_then(Scalar::parse).ok_or_else(bad)?;
                    let item = tok.next().and_then(Scalar::parse).ok_or_else(bad)?;
                    if count.is_float() {
                        return Err(bad());
                    }
                    Kind::List { count, item }
                } else {
                    Kind::Scalar(Scalar::parse(t).ok_or_else(bad)?)
                };
                let name = tok.next().ok_or_else(bad)?;
                el.props.push(Property { name: name.to_string(), kind });
            }
            Some("end_header") => break,
            Some(other) => {
                return Err(Failure::at(line_no, format!("unknown header keyword '{other}'")));
            }
        }
    }
    let encoding = encoding.ok_or_else(|| Failure::msg("header has no format line"))?;
    Ok(Header { encoding, elements, body: pos, lines: line_no })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_a_typical_header() {
        let bytes: &[u8] = b"ply\r\nformat binary_little_endian 1.0\r\ncomment x\r\nelement vertex 3\r\nproperty float x\r\n\
              property float y\r\nproperty float z\r\nproperty uchar red\r\nelement face 1\r\n\
              property list uchar int vertex_indices\r\nend_header\r\nBODY";
        let h = parse_header(bytes).unwrap();
        assert_eq!(h.encoding, Encoding::BinaryLe);
        assert_eq!(h.elements[0].count, 3);
        assert_eq!(h.elements[0].fixed_size(), Some(13));
        assert_eq!(h.elements[1].fixed_size(), None);
        assert_eq!(h.lines, 11);
        assert_eq!(&bytes[h.body..], b"BODY");
    }

    #[test]
    fn rejects_bad_headers() {
        assert!(parse_header(b"").unwrap_err().message.contains("empty"));
        assert_eq!(parse_header(b"plyx\n").unwrap_err().line, Some(1));
        assert!(parse_header(b"ply\nformat ascii 1.0\n").unwrap_err().message.contains("end_header"));
        assert_eq!(
            parse_header(b"ply\nformat ascii 1.0\nelement vertex -1\nend_header\n").unwrap_err().line,
            Some(3)
        );
        assert_eq!(
            parse_header(b"ply\nformat ascii 1.0\nproperty float x\nend_header\n").unwrap_err().line,
            Some(3)
        );
        assert_eq!(
            parse_header(b"ply\nformat ascii 1.0\nelement v 1\nproperty list float int x\nend_header\n")
                .unwrap_err()
                .line,
            Some(4)
        );
    }
}

//! A glTF 2.0 file opened for reading (Khronos glTF 2.0 §3.6 buffers and bufferViews, §4.4
//! GLB): the JSON kept whole, its validated typed view, and the bytes of every bufferView.
//!
//! ```text
//! doc = gltf::Gltf::from_slice_without_validation(bytes)      // JSON (+ GLB BIN chunk)
//! extensionsRequired has KHR_draco_mesh_compression -> Err(UnsupportedExtension)
//! validate doc (other required extensions: decoded here, or about materials: ignored)
//! json = the raw JSON object (every key, extension and extra kept for the writer)
//! buffers = GLB blob | data: URI (base64) | file next to the .gltf | none (a meshopt
//!           fallback buffer: its views must be compressed)
//! views[v] = buffer bytes of v | EXT_meshopt_compression decoded (meshopt_decode.rs)
//! ```
//!
//! Every offset is bounds-checked against the bytes present and an external buffer is read
//! to at most its byteLength, so a lying file is an error naming the file, never a panic or
//! a huge allocation.

use crate::IoError;
use serde_json::Value;
use std::path::Path;

/// The extension whose geometry sidm cannot decode (no maintained decoder crate: see
/// docs/decisions/091-draco.md).
pub(crate) const DRACO: &str = "KHR_draco_mesh_compression";
pub(crate) const MESHOPT: &str = "EXT_meshopt_compression";
/// The meshopt extension's name before it was ratified as EXT (same layout).
const MESHOPT_KHR: &str = "KHR_meshopt_compression";

/// An opened glTF file.
pub(crate) struct Source {
    /// The raw JSON document.
    pub json: Value,
    /// The validated, typed view of `json`.
    pub doc: gltf::Document,
    /// The bytes of each bufferView (decoded when compressed).
    pub views: Vec<Vec<u8>>,
}

pub(crate) fn open(path: &Path, bytes: &[u8]) -> Result<Source, IoError> {
    let fail = |m: String| IoError::parse(path, None, m);
    if bytes.is_empty() {
        return Err(fail("file is empty".into()));
    }
    let invalid = |e: gltf::Error| {
        let m = e.to_string();
        fail(format!("invalid glTF: {}", m.strip_prefix("invalid glTF: ").unwrap_or(&m)))
    };
    let gltf::Gltf { document, blob } = gltf::Gltf::from_slice_without_validation(bytes).map_err(invalid)?;
    let mut json = document.into_json();
    if json.extensions_required.iter().any(|e| e == DRACO) {
        return Err(IoError::UnsupportedExtension { path: path.to_path_buf(), name: DRACO.into() });
    }
    let draco_used = json.extensions_used.iter().any(|e| e == DRACO);
    json.extensions_required.clear();
    // gltf-json 1.4.1's validation indexes the POSITION accessor without a bounds check
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let pos = gltf::json::validation::Checked::Valid(gltf::Semantic::Positions);
            if let Some(i) = prim.attributes.get(&pos).filter(|i| i.value() >= json.accessors.len()) {
                return Err(fail(format!(
                    "mesh {m} primitive {p}: POSITION refers to accessor {}, but there are only {}",
                    i.value(),
                    json.accessors.len()
                )));
            }
        }
    }
    let doc = gltf::Document::from_json(json).map_err(|e| match draco_used {
        // a compressed primitive without an uncompressed fallback has accessors without data
        true => IoError::UnsupportedExtension { path: path.to_path_buf(), name: DRACO.into() },
        false => invalid(e),
    })?;
    let raw: Value = if bytes.starts_with(b"glTF") {
        let glb = gltf::binary::Glb::from_slice(bytes).map_err(|e| fail(format!("invalid GLB: {e}")))?;
        serde_json::from_slice(&glb.json)
    } else {
        serde_json::from_slice(bytes)
    }
    .map_err(|e| fail(format!("invalid glTF JSON: {e}")))?;
    let buffers = load_buffers(path, &doc, &raw, blob)?;
    let views =
        decode_views(&doc, &raw, &buffers).map_err(|m| match (draco_used, m.contains("has no data")) {
            (true, true) => IoError::UnsupportedExtension { path: path.to_path_buf(), name: DRACO.into() },
            _ => fail(m),
        })?;
    Ok(Source { json: raw, doc, views })
}

/// The meshopt extension object of a bufferView, if it is compressed.
pub(crate) fn meshopt_ext(view: &Value) -> Option<&Value> {
    let e = view.get("extensions")?;
    e.get(MESHOPT).or_else(|| e.get(MESHOPT_KHR))
}

/// True when buffer `b` is a meshopt fallback buffer (no data of its own is needed).
fn is_fallback(raw: &Value, b: usize) -> bool {
    let e = &raw["buffers"][b]["extensions"];
    [MESHOPT, MESHOPT_KHR].iter().any(|k| e[k]["fallback"].as_bool() == Some(true))
}

fn load_buffers(
    path: &Path,
    doc: &gltf::Document,
    raw: &Value,
    blob: Option<Vec<u8>>,
) -> Result<Vec<Option<Vec<u8>>>, IoError> {
    let fail = |m: String| IoError::parse(path, None, m);
    let mut blob = blob;
    let mut out = Vec::new();
    for buffer in doc.buffers() {
        let i = buffer.index();
        let data = match buffer.source() {
            gltf::buffer::Source::Bin if is_fallback(raw, i) => {
                out.push(None);
                continue;
            }
            gltf::buffer::Source::Bin => blob.take().ok_or_else(|| {
                fail(format!("buffer {i} refers to a GLB BIN chunk the file does not have"))
            })?,
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                let payload = uri
                    .split_once(";base64,")
                    .map(|(_, p)| p)
                    .ok_or_else(|| fail(format!("buffer {i}: only base64 data URIs are supported")))?;
                crate::base64::decode(payload)
                    .ok_or_else(|| fail(format!("buffer {i}: invalid base64 data URI")))?
            }
            gltf::buffer::Source::Uri(uri) => {
                let rel = percent_decode(uri);
                let file = path.parent().unwrap_or(Path::new("")).join(&rel);
                // at most byteLength bytes: a URI naming /dev/zero or a huge file must not
                // fill the memory (issue 7)
                read_at_most(&file, buffer.length() as u64)
                    .map_err(|e| fail(format!("buffer {i}: cannot read '{}': {e}", file.display())))?
            }
        };
        if data.len() < buffer.length() {
            return Err(fail(format!(
                "truncated buffer {i}: byteLength is {} but only {} bytes are present",
                buffer.length(),
                data.len()
            )));
        }
        out.push(Some(data));
    }
    Ok(out)
}

/// The bytes of every bufferView: a range of its buffer, or decoded from its meshopt stream.
fn decode_views(
    doc: &gltf::Document,
    raw: &Value,
    buffers: &[Option<Vec<u8>>],
) -> Result<Vec<Vec<u8>>, String> {
    let mut out = Vec::with_capacity(doc.views().len());
    for view in doc.views() {
        let v = view.index();
        let json = &raw["bufferViews"][v];
        if let Some(ext) = meshopt_ext(json) {
            let decoded = crate::meshopt_decode::decode_view(v, json, ext, buffers)
                .map_err(|e| with_accessors(raw, v, e))?;
            out.push(decoded);
            continue;
        }
        let b = view.buffer().index();
        let data = buffers
            .get(b)
            .ok_or_else(|| format!("bufferView {v} refers to a missing buffer"))?
            .as_deref()
            .ok_or_else(|| format!("bufferView {v}: buffer {b} has no data (a meshopt fallback buffer) and the view is not compressed"))?;
        let end = view.offset().checked_add(view.length()).ok_or("bufferView range overflows")?;
        let bytes = data
            .get(view.offset()..end)
            .ok_or_else(|| format!("bufferView {v} reaches past the end of its buffer"))?;
        out.push(bytes.to_vec());
    }
    Ok(out)
}

/// `e` (about bufferView `v`) naming the accessors stored in that view.
fn with_accessors(raw: &Value, v: usize, e: String) -> String {
    let users: Vec<String> = raw["accessors"]
        .as_array()
        .into_iter()
        .flatten()
        .enumerate()
        .filter(|(_, a)| a["bufferView"].as_u64() == Some(v as u64))
        .map(|(i, _)| i.to_string())
        .collect();
    let prefix = format!("bufferView {v}");
    match (users.len(), e.strip_prefix(&prefix)) {
        (0, _) | (_, None) => e,
        (1, Some(rest)) => format!("{prefix} (accessor {}){rest}", users[0]),
        (_, Some(rest)) => format!("{prefix} (accessors {}){rest}", users.join(", ")),
    }
}

/// The first `limit` bytes of the regular file `file` (all of it when shorter), without
/// trusting `limit` for the allocation; a device, FIFO or directory is refused.
fn read_at_most(file: &Path, limit: u64) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    if !std::fs::metadata(file)?.is_file() {
        // checked before opening: opening a FIFO would block
        return Err(std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a regular file"));
    }
    let mut out = Vec::new();
    std::fs::File::open(file)?.take(limit).read_to_end(&mut out)?;
    Ok(out)
}

pub(crate) fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let hex = |c: u8| (c as char).to_digit(16);
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percent_decoding() {
        assert_eq!(percent_decode("my%20mesh.bin"), "my mesh.bin");
        assert_eq!(percent_decode("a%2"), "a%2");
    }
}

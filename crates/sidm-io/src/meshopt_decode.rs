//! EXT_meshopt_compression (Khronos glTF repository, extensions/2.0/Vendor/
//! EXT_meshopt_compression): a bufferView whose bytes are stored compressed in another
//! buffer, decoded with meshoptimizer's codecs (the `meshopt` crate: `decode_vertex_buffer`,
//! `decode_index_buffer`, `decode_index_sequence`, the `decode_filter_*` filters).
//!
//! ```text
//! ext = bufferView.extensions.EXT_meshopt_compression
//!     { buffer, byteOffset = 0, byteLength, byteStride, count, mode, filter = NONE }
//! check: buffer loaded, byteOffset + byteLength within it
//!        ATTRIBUTES: byteStride % 4 == 0, <= 256;  TRIANGLES: count % 3 == 0;
//!        TRIANGLES / INDICES: byteStride 2 or 4, filter NONE
//!        OCTAHEDRAL: stride 4 | 8; QUATERNION: 8; EXPONENTIAL: % 4; COLOR: 4 | 8
//!        count * byteStride <= bufferView.byteLength
//!        count * byteStride <= 1024 * byteLength + 4096   (the codecs cannot expand more)
//! data = decode(mode, compressed bytes, count, byteStride); filter(data) in place
//! the view's bytes = data, zero-padded to bufferView.byteLength
//! ```
//!
//! Every precondition the C decoders assert is checked first, so a malformed stream is an
//! error naming the bufferView, never an abort; the size bound keeps a lying `count` from
//! allocating more than the compressed bytes can stand for (the vertex codec's densest
//! block is one control byte per four byte columns of up to 256 vertices: 1024x).

use serde_json::Value;

/// The decoded bytes of bufferView `index` (its JSON `view`), compressed as `ext` says.
/// `buffers[i]` is `None` for a buffer without data (a fallback buffer).
pub(crate) fn decode_view(
    index: usize,
    view: &Value,
    ext: &Value,
    buffers: &[Option<Vec<u8>>],
) -> Result<Vec<u8>, String> {
    let at = |m: String| format!("bufferView {index}: EXT_meshopt_compression {m}");
    let field = |k: &str| ext.get(k).and_then(Value::as_u64);
    let need = |k: &str| field(k).ok_or_else(|| at(format!("has no valid '{k}'")));
    let buffer = need("buffer")? as usize;
    let offset = field("byteOffset").unwrap_or(0);
    let length = need("byteLength")?;
    let stride = need("byteStride")?;
    let count = need("count")?;
    let mode = ext.get("mode").and_then(Value::as_str).ok_or_else(|| at("has no valid 'mode'".into()))?;
    let filter = match ext.get("filter") {
        None => "NONE",
        Some(f) => f.as_str().ok_or_else(|| at("has a 'filter' that is not a string".into()))?,
    };
    let data = buffers
        .get(buffer)
        .ok_or_else(|| at(format!("refers to buffer {buffer}, which does not exist")))?
        .as_deref()
        .ok_or_else(|| at(format!("refers to buffer {buffer}, which has no data (a fallback buffer)")))?;
    let end = offset.checked_add(length).filter(|&e| e <= data.len() as u64).ok_or_else(|| {
        at(format!(
            "byteOffset {offset} + byteLength {length} reach past the end of buffer {buffer} ({} bytes)",
            data.len()
        ))
    })?;
    let encoded = &data[offset as usize..end as usize];
    check_layout(mode, filter, stride, count).map_err(at)?;
    let view_length = view.get("byteLength").and_then(Value::as_u64).unwrap_or(0);
    let size = count.checked_mul(stride).ok_or_else(|| at("count * byteStride overflows".into()))?;
    if size > view_length {
        return Err(at(format!(
            "decodes to {count} x {stride} = {size} bytes, more than the bufferView's byteLength {view_length}"
        )));
    }
    if size > 1024 * length + 4096 {
        return Err(at(format!(
            "claims {size} decoded bytes, more than its {length} compressed bytes can hold (truncated or lying stream)"
        )));
    }
    let (count, stride) = (count as usize, stride as usize);
    let mut out = match mode {
        "ATTRIBUTES" => crate::meshopt_words::decode_attributes(encoded, count, stride),
        "TRIANGLES" if stride == 2 => meshopt::decode_index_buffer::<u16>(encoded, count).map(u16_bytes),
        "TRIANGLES" => meshopt::decode_index_buffer::<u32>(encoded, count).map(u32_bytes),
        _ if stride == 2 => meshopt::decode_index_sequence::<u16>(encoded, count).map(u16_bytes),
        _ => meshopt::decode_index_sequence::<u32>(encoded, count).map(u32_bytes),
    }
    .map_err(|e| at(format!("stream does not decode ({mode}, {count} elements of {stride} bytes): {e}")))?;
    apply_filter(filter, stride, &mut out);
    out.resize(view_length as usize, 0);
    Ok(out)
}

/// The mode and filter, and the stride and count they allow (the decoders' preconditions).
fn check_layout(mode: &str, filter: &str, stride: u64, count: u64) -> Result<(), String> {
    match mode {
        "ATTRIBUTES" => {
            if stride == 0 || stride % 4 != 0 || stride > 256 {
                return Err(format!(
                    "mode ATTRIBUTES needs a byteStride that is a multiple of 4 up to 256, got {stride}"
                ));
            }
        }
        "TRIANGLES" | "INDICES" => {
            if stride != 2 && stride != 4 {
                return Err(format!("mode {mode} needs a byteStride of 2 or 4, got {stride}"));
            }
            if mode == "TRIANGLES" && count % 3 != 0 {
                return Err(format!("mode TRIANGLES needs a count divisible by 3, got {count}"));
            }
            if filter != "NONE" {
                return Err(format!("filter {filter} is not allowed with mode {mode}"));
            }
        }
        m => return Err(format!("has an unknown mode '{m}' (ATTRIBUTES, TRIANGLES or INDICES)")),
    }
    let ok = match filter {
        "NONE" => true,
        "OCTAHEDRAL" | "COLOR" => stride == 4 || stride == 8,
        "QUATERNION" => stride == 8,
        "EXPONENTIAL" => stride % 4 == 0,
        f => {
            return Err(format!(
                "has an unknown filter '{f}' (NONE, OCTAHEDRAL, QUATERNION, EXPONENTIAL or COLOR)"
            ))
        }
    };
    if !ok {
        return Err(format!("filter {filter} does not allow a byteStride of {stride}"));
    }
    Ok(())
}

fn u16_bytes(v: Vec<u16>) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn u32_bytes(v: Vec<u32>) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// The filter in place on `data` (`stride`-byte elements; checked by `check_layout`).
fn apply_filter(filter: &str, stride: usize, data: &mut [u8]) {
    match (filter, stride) {
        ("OCTAHEDRAL", 4) => with_elements::<i8, 4>(data, meshopt::decode_filter_oct),
        ("OCTAHEDRAL", _) => with_elements::<i16, 4>(data, meshopt::decode_filter_oct),
        ("QUATERNION", _) => with_elements::<i16, 4>(data, meshopt::decode_filter_quat),
        ("EXPONENTIAL", _) => with_elements::<u32, 1>(data, meshopt::decode_filter_exp::<1>),
        ("COLOR", 4) => with_elements::<u8, 4>(data, meshopt::decode_filter_color),
        ("COLOR", _) => with_elements::<u16, 4>(data, meshopt::decode_filter_color),
        _ => {}
    }
}

/// Little-endian integer components the filters work on.
trait Component: Copy + Default {
    const SIZE: usize;
    fn read(b: &[u8]) -> Self;
    fn write(self, b: &mut [u8]);
}

macro_rules! component {
    ($($t:ty)*) => {$(
        impl Component for $t {
            const SIZE: usize = std::mem::size_of::<$t>();
            fn read(b: &[u8]) -> Self {
                <$t>::from_le_bytes(b.try_into().expect("component size"))
            }
            fn write(self, b: &mut [u8]) {
                b.copy_from_slice(&self.to_le_bytes());
            }
        }
    )*};
}
component!(i8 u8 i16 u16 u32);

/// `f` on `data` seen as `[C; N]` elements, written back.
fn with_elements<C: Component, const N: usize>(data: &mut [u8], f: impl FnOnce(&mut [[C; N]])) {
    let size = C::SIZE * N;
    let mut e: Vec<[C; N]> = data
        .chunks_exact(size)
        .map(|b| std::array::from_fn(|k| C::read(&b[k * C::SIZE..(k + 1) * C::SIZE])))
        .collect();
    f(&mut e);
    for (b, x) in data.chunks_exact_mut(size).zip(&e) {
        for (k, c) in x.iter().enumerate() {
            c.write(&mut b[k * C::SIZE..(k + 1) * C::SIZE]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn ext(buffer_len: usize, mode: &str, filter: &str, stride: u64, count: u64) -> Value {
        json!({ "buffer": 0, "byteOffset": 0, "byteLength": buffer_len, "byteStride": stride,
                "count": count, "mode": mode, "filter": filter })
    }

    #[test]
    fn vertices_and_indices_round_trip_through_the_codecs() {
        let vertices: Vec<[u32; 3]> = (0..100u32).map(|i| [i, i * 7, u32::MAX - i]).collect();
        let enc = meshopt::encode_vertex_buffer(&vertices).unwrap();
        let view = json!({ "byteLength": 1200 });
        let out =
            decode_view(3, &view, &ext(enc.len(), "ATTRIBUTES", "NONE", 12, 100), &[Some(enc)]).unwrap();
        let back: Vec<u32> = out.chunks_exact(4).map(|b| u32::from_le_bytes(b.try_into().unwrap())).collect();
        assert_eq!(back, vertices.iter().flatten().copied().collect::<Vec<_>>());

        let idx: Vec<u32> = vec![0, 1, 2, 2, 1, 3, 3, 1, 4];
        let enc = meshopt::encode_index_buffer(&idx, 5).unwrap();
        let view = json!({ "byteLength": 18 });
        let out =
            decode_view(0, &view, &ext(enc.len(), "TRIANGLES", "NONE", 2, 9), &[Some(enc.clone())]).unwrap();
        let back: Vec<u32> = out.chunks_exact(2).map(|b| u16::from_le_bytes([b[0], b[1]]) as u32).collect();
        assert_eq!(back, idx);
    }

    #[test]
    fn malformed_streams_are_errors_naming_the_view() {
        let vertices: Vec<[u32; 2]> = (0..64u32).map(|i| [i, i]).collect();
        let enc = meshopt::encode_vertex_buffer(&vertices).unwrap();
        let view = json!({ "byteLength": 512 });
        let cases = [
            (ext(enc.len() - 3, "ATTRIBUTES", "NONE", 8, 64), "does not decode"),
            (ext(enc.len(), "ATTRIBUTES", "NONE", 6, 64), "multiple of 4"),
            (ext(enc.len(), "ATTRIBUTES", "SPIRAL", 8, 64), "unknown filter"),
            (ext(enc.len(), "ATTRIBUTES", "QUATERNION", 4, 128), "does not allow"),
            (ext(enc.len(), "LINES", "NONE", 8, 64), "unknown mode"),
            (ext(enc.len(), "TRIANGLES", "NONE", 2, 10), "divisible by 3"),
            (ext(enc.len(), "ATTRIBUTES", "NONE", 8, 65), "more than the bufferView"),
            (ext(enc.len() + 1, "ATTRIBUTES", "NONE", 8, 64), "past the end of buffer 0"),
        ];
        for (e, needle) in cases {
            let err = decode_view(7, &view, &e, &[Some(enc.clone())]).unwrap_err();
            assert!(
                err.starts_with("bufferView 7: EXT_meshopt_compression") && err.contains(needle),
                "{err}"
            );
        }
        let huge = json!({ "byteLength": 1u64 << 40 });
        let err =
            decode_view(1, &huge, &ext(enc.len(), "ATTRIBUTES", "NONE", 8, 1 << 36), &[Some(enc.clone())])
                .unwrap_err();
        assert!(err.contains("lying stream"), "{err}");
        let err = decode_view(1, &view, &ext(4, "ATTRIBUTES", "NONE", 8, 64), &[None]).unwrap_err();
        assert!(err.contains("fallback"), "{err}");
    }

    #[test]
    fn filters_decode_like_meshoptimizer() {
        // octahedral normals: encode with the crate, decode through the view
        let normals: Vec<[f32; 4]> = vec![[0.0, 0.0, 1.0, 0.0], [0.6, 0.8, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0]];
        let oct: Vec<[i8; 4]> = meshopt::encode_filter_oct(&normals, 8);
        let raw: Vec<u8> = oct.iter().flatten().map(|&x| x as u8).collect();
        let words: Vec<[u32; 1]> =
            raw.chunks_exact(4).map(|b| [u32::from_le_bytes(b.try_into().unwrap())]).collect();
        let enc = meshopt::encode_vertex_buffer(&words).unwrap();
        let view = json!({ "byteLength": 12 });
        let out =
            decode_view(0, &view, &ext(enc.len(), "ATTRIBUTES", "OCTAHEDRAL", 4, 3), &[Some(enc)]).unwrap();
        for (n, b) in normals.iter().zip(out.chunks_exact(4)) {
            let d = [0, 1, 2].map(|k| (b[k] as i8) as f64 / 127.0);
            assert!((0..3).all(|k| (d[k] - n[k] as f64).abs() < 0.02), "{d:?} vs {n:?}");
        }
    }
}

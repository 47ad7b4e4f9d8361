//! glTF 2.0 accessors (§3.6.2, §3.6.2.3 sparse) decoded to f64: every component type,
//! normalized integers (§3.11: `c / 255`, `max(c / 127, -1)`, ...), byte strides and sparse
//! substitution, every range checked against the bytes of its bufferView.
//!
//! ```text
//! element i, component c = data[view + accessor.byteOffset + i * stride + c * size]
//! dense := decode(view) | zeros (sparse without bufferView; count capped by the file's size)
//! sparse: dense[indices[k]] := values[k]
//! ```

use gltf::accessor::{DataType, Dimensions};

/// Components per element of an accessor of type SCALAR..VEC4; `None` for matrices.
pub(crate) fn dims_of(acc: &gltf::Accessor<'_>) -> Option<usize> {
    match acc.dimensions() {
        Dimensions::Scalar => Some(1),
        Dimensions::Vec2 => Some(2),
        Dimensions::Vec3 => Some(3),
        Dimensions::Vec4 => Some(4),
        _ => None,
    }
}

fn view_bytes<'b>(view: &gltf::buffer::View<'_>, views: &'b [Vec<u8>]) -> Result<&'b [u8], String> {
    views
        .get(view.index())
        .map(Vec::as_slice)
        .ok_or_else(|| format!("bufferView {} is missing", view.index()))
}

/// Decode an accessor into `count * dims` f64 values (`dims` must match its type).
pub(crate) fn read_accessor(
    acc: &gltf::Accessor<'_>,
    views: &[Vec<u8>],
    dims: usize,
) -> Result<Vec<f64>, String> {
    let n_dims =
        dims_of(acc).ok_or_else(|| format!("accessor {} has type {:?}", acc.index(), acc.dimensions()))?;
    if n_dims != dims {
        return Err(format!("accessor {} has {n_dims} components, expected {dims}", acc.index()));
    }
    read_accessor_any(acc, views, dims)
}

/// [`read_accessor`] of any type, `dims` its component count (matrices: 4, 9, 16; the
/// column padding of byte and short matrices is not skipped).
pub(crate) fn read_accessor_any(
    acc: &gltf::Accessor<'_>,
    views: &[Vec<u8>],
    dims: usize,
) -> Result<Vec<f64>, String> {
    let ct = acc.data_type();
    let count = acc.count();
    let mut out = match acc.view() {
        Some(view) => {
            let data = view_bytes(&view, views)?;
            decode(data, acc.offset(), view.stride(), count, dims, ct, acc.normalized())
                .map_err(|e| format!("accessor {}: {e}", acc.index()))?
        }
        None if acc.sparse().is_some() => {
            // all zeros, then the sparse values; refuse a count no file of this size can mean
            let total = count.checked_mul(dims).ok_or("accessor count overflows")?;
            if total > views.iter().map(|b| b.len()).sum::<usize>().saturating_mul(8) + 1024 {
                return Err(format!("accessor {}: count {count} is larger than the file", acc.index()));
            }
            vec![0.0; total]
        }
        None => return Err(format!("accessor {} has no data (no bufferView)", acc.index())),
    };
    if let Some(sparse) = acc.sparse() {
        let sc = sparse.count();
        let iv = sparse.indices().view();
        let it = match sparse.indices().index_type() {
            gltf::accessor::sparse::IndexType::U8 => DataType::U8,
            gltf::accessor::sparse::IndexType::U16 => DataType::U16,
            gltf::accessor::sparse::IndexType::U32 => DataType::U32,
        };
        let idx = decode(view_bytes(&iv, views)?, sparse.indices().offset(), None, sc, 1, it, false)
            .map_err(|e| format!("accessor {} sparse indices: {e}", acc.index()))?;
        let vv = sparse.values().view();
        let vals =
            decode(view_bytes(&vv, views)?, sparse.values().offset(), None, sc, dims, ct, acc.normalized())
                .map_err(|e| format!("accessor {} sparse values: {e}", acc.index()))?;
        for (k, &i) in idx.iter().enumerate() {
            let i = i as usize;
            if i >= count {
                return Err(format!("accessor {}: sparse index {i} out of range", acc.index()));
            }
            out[i * dims..(i + 1) * dims].copy_from_slice(&vals[k * dims..(k + 1) * dims]);
        }
    }
    Ok(out)
}

pub(crate) fn decode(
    data: &[u8],
    offset: usize,
    stride: Option<usize>,
    count: usize,
    dims: usize,
    ct: DataType,
    normalized: bool,
) -> Result<Vec<f64>, String> {
    let size = ct.size();
    let elem = size * dims;
    let stride = stride.unwrap_or(elem);
    if stride < elem {
        return Err(format!("byteStride {stride} is smaller than the element ({elem} bytes)"));
    }
    if count == 0 {
        return Ok(Vec::new());
    }
    let need = (count as u64 - 1)
        .checked_mul(stride as u64)
        .and_then(|x| x.checked_add(elem as u64 + offset as u64))
        .ok_or("accessor range overflows")?;
    if need > data.len() as u64 {
        return Err(format!(
            "needs {need} bytes but its bufferView has {} (truncated or lying file)",
            data.len()
        ));
    }
    let mut out = Vec::with_capacity(count * dims);
    for i in 0..count {
        let base = offset + i * stride;
        for c in 0..dims {
            let o = base + c * size;
            let b = &data[o..o + size];
            let x = match ct {
                DataType::I8 => {
                    let v = b[0] as i8 as f64;
                    if normalized {
                        (v / 127.0).max(-1.0)
                    } else {
                        v
                    }
                }
                DataType::U8 => {
                    let v = b[0] as f64;
                    if normalized {
                        v / 255.0
                    } else {
                        v
                    }
                }
                DataType::I16 => {
                    let v = i16::from_le_bytes([b[0], b[1]]) as f64;
                    if normalized {
                        (v / 32767.0).max(-1.0)
                    } else {
                        v
                    }
                }
                DataType::U16 => {
                    let v = u16::from_le_bytes([b[0], b[1]]) as f64;
                    if normalized {
                        v / 65535.0
                    } else {
                        v
                    }
                }
                DataType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                DataType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            };
            out.push(x);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decode_handles_strides_and_normalized() {
        let data = [255u8, 0, 9, 9, 128, 127, 9, 9];
        let v = decode(&data, 0, Some(4), 2, 2, DataType::U8, true).unwrap();
        assert_eq!(v, vec![1.0, 0.0, 128.0 / 255.0, 127.0 / 255.0]);
        assert!(decode(&data, 0, Some(4), 3, 2, DataType::U8, true).is_err());
        assert!(decode(&data, 0, Some(1), 1, 2, DataType::U8, true).is_err());
        assert!(decode(&data, 0, None, usize::MAX, 2, DataType::U8, true).is_err());
        let v = decode(&[0x80, 0x7f], 0, None, 2, 1, DataType::I8, true).unwrap();
        assert_eq!(v, vec![-1.0, 1.0]);
    }
}

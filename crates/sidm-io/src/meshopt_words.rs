//! meshoptimizer's vertex codec over elements of any stride the glTF extension allows (a
//! multiple of 4 up to 256 bytes): the `meshopt` crate's generic functions take an element
//! type of the stride's size, here `K` 32-bit words.

/// `K` words: plain data of `4 K` bytes (`[u32; K]` has no `Default` past 32).
#[derive(Clone, Copy)]
#[repr(transparent)]
struct Words<const K: usize>([u32; K]);

impl<const K: usize> Default for Words<K> {
    fn default() -> Self {
        Words([0; K])
    }
}

/// Calls `$f::<K>($args)` for `K = $stride / 4` (the stride checked by the caller).
macro_rules! by_words {
    (# $f:ident, $k:literal, ($($arg:expr),*)) => { $f::<$k>($($arg),*) };
    (@ $stride:expr, $f:ident, $args:tt, $($k:literal)*) => {
        match $stride / 4 {
            $($k => by_words!(# $f, $k, $args),)*
            _ => unreachable!("the stride is a multiple of 4 up to 256"),
        }
    };
    ($stride:expr, $f:ident, $($arg:expr),*) => {
        by_words!(@ $stride, $f, ($($arg),*), 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22
            23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51
            52 53 54 55 56 57 58 59 60 61 62 63 64)
    };
}

/// Decode `count` elements of `stride` bytes (a multiple of 4, at most 256).
pub(crate) fn decode_attributes(encoded: &[u8], count: usize, stride: usize) -> meshopt::Result<Vec<u8>> {
    fn words<const K: usize>(encoded: &[u8], count: usize) -> meshopt::Result<Vec<u8>> {
        let v: Vec<Words<K>> = meshopt::decode_vertex_buffer(encoded, count)?;
        Ok(v.iter().flat_map(|w| w.0).flat_map(|w| w.to_le_bytes()).collect())
    }
    by_words!(stride, words, encoded, count)
}

/// Encode `data` (elements of `stride` bytes, a multiple of 4 up to 256) with the vertex
/// codec's version 0, the one EXT_meshopt_compression specifies.
pub(crate) fn encode_attributes(data: &[u8], stride: usize) -> meshopt::Result<Vec<u8>> {
    fn words<const K: usize>(data: &[u8]) -> meshopt::Result<Vec<u8>> {
        let v: Vec<Words<K>> = data
            .chunks_exact(4 * K)
            .map(|e| {
                Words(std::array::from_fn(|k| {
                    u32::from_le_bytes(e[4 * k..4 * k + 4].try_into().expect("4 bytes"))
                }))
            })
            .collect();
        meshopt::encoding::encode_vertex_buffer_level(&v, 2, Some(0))
    }
    by_words!(stride, words, data)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_stride_round_trips() {
        for stride in (4..=256).step_by(4) {
            let data: Vec<u8> = (0..stride * 37).map(|i| (i * 31 % 251) as u8).collect();
            let enc = encode_attributes(&data, stride).unwrap();
            assert_eq!(enc[0] & 0x0f, 0, "version 0");
            assert_eq!(decode_attributes(&enc, 37, stride).unwrap(), data, "stride {stride}");
        }
    }
}

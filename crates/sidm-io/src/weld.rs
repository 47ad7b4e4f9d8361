//! Welding of exactly equal values (glTF and STL store one index per vertex for all
//! attributes, or none at all; SPEC §1 wants positions welded for topology).
//!
//! ```text
//! for each value v, in order: key = bits(v) with -0.0 read as +0.0
//!     index(v) = first index given to key, or a new one (values keep first-seen order)
//! ```
//!
//! Only numerically equal values are merged (no tolerance): welding is a statement about
//! the file's topology, not a repair.

use std::collections::HashMap;

pub(crate) struct Welder<const N: usize> {
    map: HashMap<[u64; N], u32>,
    pub values: Vec<[f64; N]>,
}

impl<const N: usize> Welder<N> {
    pub fn with_capacity(n: usize) -> Self {
        Welder { map: HashMap::with_capacity(n), values: Vec::with_capacity(n) }
    }

    /// The index of `v`, new or shared with an equal earlier value.
    #[inline]
    pub fn insert(&mut self, v: [f64; N]) -> u32 {
        let key = v.map(|x| if x == 0.0 { 0u64 } else { x.to_bits() });
        let next = self.values.len() as u32;
        let values = &mut self.values;
        *self.map.entry(key).or_insert_with(|| {
            values.push(v);
            next
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn welds_equal_values_only() {
        let mut w = Welder::<3>::with_capacity(4);
        assert_eq!(w.insert([1.0, 2.0, 3.0]), 0);
        assert_eq!(w.insert([1.0, 2.0, 3.0000000000000004]), 1);
        assert_eq!(w.insert([1.0, 2.0, 3.0]), 0);
        assert_eq!(w.insert([0.0, 0.0, 0.0]), 2);
        assert_eq!(w.insert([-0.0, 0.0, 0.0]), 2);
        assert_eq!(w.values.len(), 3);
    }
}

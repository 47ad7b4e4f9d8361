//! An indexed 4-ary min-heap over dense `u32` keys with `f32` priorities and a
//! deterministic total order: `(priority, key)`, so equal priorities pop by key.
//! Priorities are `f32` (8-byte entries, half the memory and cache lines of `f64`): the
//! exact order of nearly equal costs does not matter, only that it is deterministic.
//!
//! An entry is one `u64`: the priority's order-preserving bits above the key, so the
//! `(priority, key)` order is a single integer comparison (no float compare, no tie
//! branch) and the 4-way child selection is branch-free.
//!
//! `pos[key]` is the key's slot in the heap array (or `NONE`), which makes `remove` and
//! `set` (insert or re-key) O(log n) without a hash map. `benches/heap.rs` compares it
//! with the `priority-queue` crate on a decimation-like workload; this one won (see the
//! numbers in docs/decisions/145-no-priority-queue.md).

use crate::prefetch::prefetch_ptr;

const NONE: u32 = u32::MAX;
const ARITY: usize = 4;

/// Indexed 4-ary min-heap (half the depth of a binary one, four 8-byte children share a
/// cache line); keys are `0..capacity`.
#[derive(Debug, Clone, Default)]
pub struct IndexedHeap {
    /// Packed `(priority, key)` entries ([`pack`]) in heap order.
    items: Vec<u64>,
    /// Slot of each key in `items`, `NONE` when absent.
    pos: Vec<u32>,
}

/// The `u32` whose unsigned order is the total order of `p` (`-0.0` taken as `0.0`).
#[inline]
fn ordered_bits(p: f32) -> u32 {
    let b = (p + 0.0).to_bits();
    if b & 0x8000_0000 != 0 {
        !b
    } else {
        b | 0x8000_0000
    }
}

#[inline]
fn from_ordered_bits(o: u32) -> f32 {
    f32::from_bits(if o & 0x8000_0000 != 0 { o & 0x7fff_ffff } else { !o })
}

#[inline]
fn pack(priority: f32, key: u32) -> u64 {
    ((ordered_bits(priority) as u64) << 32) | key as u64
}

#[inline]
fn key_of(e: u64) -> u32 {
    e as u32
}

#[inline]
fn unpack(e: u64) -> (f32, u32) {
    (from_ordered_bits((e >> 32) as u32), e as u32)
}

impl IndexedHeap {
    /// An empty heap for keys `0..capacity`.
    pub fn new(capacity: usize) -> Self {
        IndexedHeap { items: Vec::new(), pos: vec![NONE; capacity] }
    }

    /// Build in O(n) from `(priority, key)` pairs with distinct keys `< capacity`.
    /// Priorities must not be NaN.
    pub fn from_items(capacity: usize, items: Vec<(f32, u32)>) -> Self {
        let items = items.into_iter().map(|(p, k)| pack(p, k)).collect();
        let mut h = IndexedHeap { items, pos: vec![NONE; capacity] };
        for (i, &it) in h.items.iter().enumerate() {
            debug_assert!(h.pos[key_of(it) as usize] == NONE, "duplicate key {}", key_of(it));
            h.pos[key_of(it) as usize] = i as u32;
        }
        let n = h.items.len();
        for i in (0..n.div_ceil(ARITY)).rev() {
            h.sift_down(i);
        }
        h
    }

    pub fn len(&self) -> usize {
        self.items.len()
    }

    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Bytes held by the heap's arrays.
    pub fn heap_bytes(&self) -> usize {
        self.items.capacity() * std::mem::size_of::<u64>() + self.pos.capacity() * 4
    }

    #[inline]
    pub fn contains(&self, key: u32) -> bool {
        self.pos[key as usize] != NONE
    }

    /// The priority of `key`, if present.
    #[inline]
    pub fn priority(&self, key: u32) -> Option<f32> {
        let p = self.pos[key as usize];
        (p != NONE).then(|| unpack(self.items[p as usize]).0)
    }

    /// Hint the cache to fetch the index slot of `key` (no-op off x86-64).
    #[inline(always)]
    pub fn prefetch_slot(&self, key: u32) {
        prefetch_ptr(self.pos.as_ptr().wrapping_add(key as usize) as *const u8);
    }

    /// Hint the cache to fetch the entry of `key` (reads its index slot).
    #[inline(always)]
    pub fn prefetch_item(&self, key: u32) {
        let p = self.pos[key as usize];
        if p != NONE {
            prefetch_ptr(self.items.as_ptr().wrapping_add(p as usize) as *const u8);
        }
    }

    /// The minimum `(priority, key)` without removing it.
    pub fn peek(&self) -> Option<(f32, u32)> {
        self.items.first().map(|&e| unpack(e))
    }

    /// Remove and return the minimum `(priority, key)`.
    pub fn pop(&mut self) -> Option<(f32, u32)> {
        let top = *self.items.first()?;
        self.remove_at(0);
        Some(unpack(top))
    }

    /// Insert `key` or change its priority.
    #[inline]
    pub fn set(&mut self, key: u32, priority: f32) {
        debug_assert!(!priority.is_nan());
        let e = pack(priority, key);
        let p = self.pos[key as usize];
        if p == NONE {
            let i = self.items.len();
            self.items.push(e);
            self.pos[key as usize] = i as u32;
            self.sift_up(i);
        } else {
            let i = p as usize;
            let old = self.items[i];
            self.items[i] = e;
            if e < old {
                self.sift_up(i);
            } else {
                self.sift_down(i);
            }
        }
    }

    /// Remove `key` if present; returns whether it was.
    #[inline]
    pub fn remove(&mut self, key: u32) -> bool {
        let p = self.pos[key as usize];
        if p == NONE {
            return false;
        }
        self.remove_at(p as usize);
        true
    }

    /// Every `(priority, key)`, in heap-array order.
    pub fn entries(&self) -> impl Iterator<Item = (f32, u32)> + '_ {
        self.items.iter().map(|&e| unpack(e))
    }

    /// Remove every key (keeps the allocation).
    pub fn clear(&mut self) {
        for &it in &self.items {
            self.pos[key_of(it) as usize] = NONE;
        }
        self.items.clear();
    }

    fn remove_at(&mut self, i: usize) {
        let last = self.items.len() - 1;
        let key = key_of(self.items[i]);
        self.pos[key as usize] = NONE;
        if i == last {
            self.items.pop();
            return;
        }
        let moved = self.items[last];
        self.items.pop();
        self.items[i] = moved;
        self.pos[key_of(moved) as usize] = i as u32;
        if i > 0 && moved < self.items[(i - 1) / ARITY] {
            self.sift_up(i);
        } else {
            self.sift_down(i);
        }
    }

    #[inline]
    fn sift_up(&mut self, mut i: usize) {
        let it = self.items[i];
        while i > 0 {
            let parent = (i - 1) / ARITY;
            let p = self.items[parent];
            if it >= p {
                break;
            }
            self.items[i] = p;
            self.pos[key_of(p) as usize] = i as u32;
            i = parent;
        }
        self.items[i] = it;
        self.pos[key_of(it) as usize] = i as u32;
    }

    #[inline]
    fn sift_down(&mut self, mut i: usize) {
        let n = self.items.len();
        let it = self.items[i];
        loop {
            let first = ARITY * i + 1;
            if first >= n {
                break;
            }
            let (c, ci) = if first + ARITY <= n {
                // Full family: a branch-free tournament of the four children.
                let k = &self.items[first..first + ARITY];
                let (a, ia) = if k[1] < k[0] { (k[1], 1) } else { (k[0], 0) };
                let (b, ib) = if k[3] < k[2] { (k[3], 3) } else { (k[2], 2) };
                if b < a {
                    (first + ib, b)
                } else {
                    (first + ia, a)
                }
            } else {
                let mut c = first;
                let mut ci = self.items[first];
                for j in first + 1..n {
                    let x = self.items[j];
                    if x < ci {
                        c = j;
                        ci = x;
                    }
                }
                (c, ci)
            };
            if ci >= it {
                break;
            }
            self.items[i] = ci;
            self.pos[key_of(ci) as usize] = i as u32;
            i = c;
        }
        self.items[i] = it;
        self.pos[key_of(it) as usize] = i as u32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pops_in_priority_then_key_order_with_updates_and_removals() {
        let mut h = IndexedHeap::from_items(10, vec![(3.0f32, 4), (1.0, 7), (1.0, 2), (5.0, 0)]);
        h.set(9, 0.5);
        h.set(0, 1.0); // re-key down, ties with 2 and 7
        assert!(h.remove(7));
        assert!(!h.remove(7));
        h.set(4, 0.25); // re-key down
        h.set(9, 9.0); // re-key up
        let mut out = Vec::new();
        while let Some(x) = h.pop() {
            out.push(x);
        }
        assert_eq!(out, vec![(0.25, 4), (1.0, 0), (1.0, 2), (9.0, 9)]);
    }

    #[test]
    fn packed_order_is_the_float_order_then_the_key() {
        let ps = [f32::NEG_INFINITY, -2.5, -1e-30, -0.0, 0.0, 1e-38, 1e-30, 0.5, 3.0, f32::INFINITY];
        for &a in &ps {
            for &b in &ps {
                for (ka, kb) in [(1u32, 2u32), (2, 1), (7, 7)] {
                    let want = a < b || (a == b && ka < kb);
                    assert_eq!(pack(a, ka) < pack(b, kb), want, "{a} {ka} vs {b} {kb}");
                }
            }
            assert_eq!(unpack(pack(a, 9)), (a + 0.0, 9));
        }
    }

    #[test]
    fn matches_a_sorted_reference_under_random_operations() {
        let mut h = IndexedHeap::new(200);
        let mut reference: std::collections::BTreeMap<u32, f32> = Default::default();
        let mut s = 12345u64;
        let mut rnd = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 33) as u32
        };
        for _ in 0..5000 {
            let op = rnd() % 4;
            let key = rnd() % 200;
            match op {
                0 | 1 => {
                    let p = (rnd() % 50) as f32;
                    h.set(key, p);
                    reference.insert(key, p);
                }
                2 => {
                    assert_eq!(h.remove(key), reference.remove(&key).is_some());
                }
                _ => {
                    let want = reference
                        .iter()
                        .map(|(&k, &p)| (p, k))
                        .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                    assert_eq!(h.pop(), want);
                    if let Some((_, k)) = want {
                        reference.remove(&k);
                    }
                }
            }
            assert_eq!(h.len(), reference.len());
        }
    }
}

//! Vertex → corner lists in one arena: each vertex owns a contiguous slot
//! `arena[start .. start + len]` (capacity `cap`) of its corner ids `3f + k`.
//!
//! ```text
//! build:    counting sort of the corners by vertex, slack SLACK per slot
//! remove:   order-preserving removal inside the slot
//! merge:    append v's corners to u's slot if they fit, else take over v's slot if that
//!           fits, else move both to a fresh slot at the arena's end (cap = len + SLACK);
//!           compact the arena when it holds more than twice the live entries
//! ```
//!
//! Contiguous slots keep a 1-ring walk on one or two cache lines and let the face loads
//! that follow run in parallel (a linked list would serialise them).

/// Spare entries per slot, so most merges happen in place.
const SLACK: u32 = 2;

#[derive(Debug, Clone, Copy, Default)]
struct Slot {
    start: u32,
    len: u32,
    cap: u32,
}

/// The decimator's connectivity the attributes are built on: its faces (welded:
/// `sidm_mesh::weld_coincident`), which of them are live, and the vertex corner lists.
#[derive(Clone, Copy)]
pub(crate) struct Connectivity<'a> {
    pub faces: &'a [[u32; 3]],
    pub alive: &'a [bool],
    pub lists: &'a CornerLists,
}

#[derive(Debug, Clone, Default)]
pub(crate) struct CornerLists {
    slots: Vec<Slot>,
    arena: Vec<u32>,
    entries: usize,
}

impl CornerLists {
    /// Lists of the corners of `faces`, ascending corner order per vertex.
    pub fn build(faces: &[[u32; 3]], nv: usize) -> Self {
        Self::build_skipping(faces, nv, &[])
    }

    /// [`Self::build`] without the faces `dead` (ascending).
    pub fn build_skipping(faces: &[[u32; 3]], nv: usize, dead: &[u32]) -> Self {
        let mut slots = vec![Slot::default(); nv];
        let live = |f: usize| dead.binary_search(&(f as u32)).is_err();
        for (_, t) in faces.iter().enumerate().filter(|(f, _)| dead.is_empty() || live(*f)) {
            for &v in t {
                slots[v as usize].len += 1;
            }
        }
        let mut start = 0u32;
        for s in &mut slots {
            s.start = start;
            s.cap = s.len + SLACK;
            start += s.cap;
            s.len = 0;
        }
        let mut arena = vec![0u32; start as usize];
        for (f, t) in faces.iter().enumerate().filter(|(f, _)| dead.is_empty() || live(*f)) {
            for (k, &v) in t.iter().enumerate() {
                let s = &mut slots[v as usize];
                arena[(s.start + s.len) as usize] = (3 * f + k) as u32;
                s.len += 1;
            }
        }
        CornerLists { slots, arena, entries: 3 * (faces.len() - dead.len()) }
    }

    /// The corners of `v`.
    #[inline]
    pub fn get(&self, v: u32) -> &[u32] {
        let s = self.slots[v as usize];
        &self.arena[s.start as usize..(s.start + s.len) as usize]
    }

    /// Hint the cache to fetch the list header of `v` (no-op off x86-64).
    #[inline(always)]
    pub fn prefetch_slot(&self, v: u32) {
        crate::prefetch::prefetch_ptr(self.slots.as_ptr().wrapping_add(v as usize) as *const u8);
    }

    #[inline]
    pub fn is_empty(&self, v: u32) -> bool {
        self.slots[v as usize].len == 0
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        self.slots.capacity() * std::mem::size_of::<Slot>() + self.arena.capacity() * 4
    }

    /// Remove `corner` from `v`'s list (keeps the order of the others).
    pub fn remove(&mut self, v: u32, corner: u32) {
        let s = &mut self.slots[v as usize];
        let list = &mut self.arena[s.start as usize..(s.start + s.len) as usize];
        if let Some(i) = list.iter().position(|&c| c == corner) {
            list.copy_within(i + 1.., i);
            s.len -= 1;
            self.entries -= 1;
        } else {
            debug_assert!(false, "corner {corner} not in the list of vertex {v}");
        }
    }

    /// Append `v`'s corners to `u`'s list and empty `v`'s (inlined into its one caller,
    /// the collapse loop's hot path).
    #[inline(always)]
    pub fn merge(&mut self, u: u32, v: u32) {
        let su = self.slots[u as usize];
        let sv = self.slots[v as usize];
        let len = su.len + sv.len;
        if len <= su.cap {
            self.arena
                .copy_within(sv.start as usize..(sv.start + sv.len) as usize, (su.start + su.len) as usize);
            self.slots[u as usize].len = len;
        } else if len <= sv.cap {
            // Shift v's corners up, put u's in front; u takes the slot over.
            let (us, vs) = (su.start as usize, sv.start as usize);
            self.arena.copy_within(vs..vs + sv.len as usize, vs + su.len as usize);
            self.arena.copy_within(us..us + su.len as usize, vs);
            self.slots[u as usize] = Slot { start: sv.start, len, cap: sv.cap };
            self.slots[v as usize].cap = su.cap;
            self.slots[v as usize].start = su.start;
        } else {
            let start = self.arena.len() as u32;
            self.arena.extend_from_within(su.start as usize..(su.start + su.len) as usize);
            self.arena.extend_from_within(sv.start as usize..(sv.start + sv.len) as usize);
            self.arena.resize((start + len + SLACK) as usize, 0);
            self.slots[u as usize] = Slot { start, len, cap: len + SLACK };
        }
        self.slots[v as usize].len = 0;
        if self.arena.len() > 2 * (self.entries + SLACK as usize * self.slots.len()) + 1024 {
            self.compact();
        }
    }

    /// Rewrite every slot contiguously (vertex order), dropping the garbage.
    fn compact(&mut self) {
        let mut arena = Vec::with_capacity(self.entries + SLACK as usize * self.slots.len());
        for s in &mut self.slots {
            let start = arena.len() as u32;
            arena.extend_from_slice(&self.arena[s.start as usize..(s.start + s.len) as usize]);
            arena.resize(arena.len() + SLACK as usize, 0);
            *s = Slot { start, len: s.len, cap: s.len + SLACK };
        }
        self.arena = arena;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn build_remove_merge_and_compact() {
        let faces = [[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]];
        let mut l = CornerLists::build(&faces, 5);
        assert_eq!(l.get(0), &[0, 3, 6]);
        assert_eq!(l.get(1), &[1, 8, 9]);
        assert!(l.is_empty(4));
        l.remove(0, 3);
        assert_eq!(l.get(0), &[0, 6]);
        l.merge(0, 1);
        assert_eq!(l.get(0), &[0, 6, 1, 8, 9]);
        assert!(l.is_empty(1));
        l.merge(2, 0); // too long for both slots: a fresh one
        assert_eq!(l.get(2), &[2, 4, 11, 0, 6, 1, 8, 9]);
        l.merge(3, 2); // too long for 3's slot
        assert_eq!(l.get(3), &[5, 7, 10, 2, 4, 11, 0, 6, 1, 8, 9]);
        l.compact();
        assert_eq!(l.get(3), &[5, 7, 10, 2, 4, 11, 0, 6, 1, 8, 9]);
        assert!(l.is_empty(0) && l.is_empty(2));
    }

    #[test]
    fn merge_into_the_larger_slot_of_the_removed_vertex() {
        // Vertex 0 in one face, vertex 1 in five: 1's slot (cap 9) takes 0's corners.
        let faces = [[0, 1, 2], [1, 3, 4], [1, 4, 5], [1, 5, 6], [1, 6, 7]];
        let mut l = CornerLists::build(&faces, 8);
        let arena_len = l.arena.len();
        l.merge(0, 1);
        assert_eq!(l.get(0), &[0, 1, 3, 6, 9, 12]);
        assert_eq!(l.arena.len(), arena_len);
        assert!(l.is_empty(1));
    }
}

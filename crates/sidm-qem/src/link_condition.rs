//! Topological validity of an edge collapse: the link condition of Dey, Edelsbrunner,
//! Guha & Nekhayev (1999) for 2-manifolds with border, as in Hoppe et al. (1993).
//!
//! ```text
//! collapse u-v is allowed iff
//!     nf = |faces on u-v| in {1, 2}, and for nf = 2 the two opposite vertices differ
//!     |N(u) ∩ N(v)| == nf                 # no vertex but the opposite ones is shared:
//!                                          # no non-manifold edge, genus kept, no
//!                                          # border loop of 3 closed
//!     nf = 2: not both u and v on a border # would pinch two border passages together
//!             not (a face u,w,x and a face v,w,x both exist)  # tetrahedron -> double face
//!     nf = 1 (border edge u-v, apex w): not (u-w and v-w both border edges)
//!                                          # an isolated triangle or an ear
//! ```

use crate::candidate::Reject;
use crate::flags::{BORDER, NONE};
use crate::state::Decimator;

impl Decimator {
    /// Both 1-rings are gathered into small scratch arrays and intersected there (no
    /// per-vertex marks: random writes into a vertex-sized array cost more than the
    /// quadratic scan of two ~12-entry lists).
    pub(crate) fn check_link(&mut self, u: u32, v: u32) -> Result<(), Reject> {
        let mut ring = std::mem::take(&mut self.ring);
        ring.clear();
        let mut opp = [NONE; 2];
        let mut nf = 0usize;
        for &c in self.lists.get(u) {
            let t = self.faces[(c / 3) as usize];
            let k = (c % 3) as usize;
            let (a, b) = (t[(k + 1) % 3], t[(k + 2) % 3]);
            if a == v || b == v {
                if nf < 2 {
                    opp[nf] = if a == v { b } else { a };
                }
                nf += 1;
            }
            ring.push(a);
            ring.push(b);
        }
        let nu = ring.len();
        for &c in self.lists.get(v) {
            let t = self.faces[(c / 3) as usize];
            let k = (c % 3) as usize;
            ring.push(t[(k + 1) % 3]);
            ring.push(t[(k + 2) % 3]);
        }
        let result = self.check_link_rings(u, v, nf, opp, &ring[..nu], &ring[nu..]);
        self.ring = ring;
        result
    }

    fn check_link_rings(
        &self,
        u: u32,
        v: u32,
        nf: usize,
        opp: [u32; 2],
        ring_u: &[u32],
        ring_v: &[u32],
    ) -> Result<(), Reject> {
        if nf == 0 || nf > 2 || (nf == 2 && opp[0] == opp[1]) {
            return Err(Reject::Link);
        }
        // |N(u) ∩ N(v)|, counting each shared vertex once (rings list a vertex per face).
        let mut common = 0usize;
        for (i, &x) in ring_v.iter().enumerate() {
            if x != u && !ring_v[..i].contains(&x) && ring_u.contains(&x) {
                common += 1;
                if common > nf {
                    return Err(Reject::Link);
                }
            }
        }
        if common != nf {
            return Err(Reject::Link);
        }
        let border_u = self.vflags[u as usize] & BORDER != 0;
        let border_v = self.vflags[v as usize] & BORDER != 0;
        if nf == 2 {
            if border_u && border_v {
                return Err(Reject::Link);
            }
            let tetra = |ring: &[u32], other: u32| {
                ring.chunks_exact(2).any(|p| p[0] != other && p[1] != other && is_pair(p[0], p[1], opp))
            };
            if tetra(ring_v, u) && tetra(ring_u, v) {
                return Err(Reject::Link);
            }
        } else {
            let apex_in_u = ring_u.iter().filter(|&&x| x == opp[0]).count();
            let apex_in_v = ring_v.iter().filter(|&&x| x == opp[0]).count();
            if apex_in_u == 1 && apex_in_v == 1 {
                return Err(Reject::Link);
            }
        }
        Ok(())
    }
}

#[inline]
fn is_pair(a: u32, b: u32, opp: [u32; 2]) -> bool {
    (a == opp[0] && b == opp[1]) || (a == opp[1] && b == opp[0])
}

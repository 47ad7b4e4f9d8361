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

use crate::decimator::{Decimator, Reject, BORDER, NONE};

impl Decimator {
    pub(crate) fn check_link(&mut self, u: u32, v: u32) -> Result<(), Reject> {
        let e1 = self.next_epoch();
        let e2 = e1 + 1;
        let mut ring = std::mem::take(&mut self.ring);
        ring.clear();
        let mut opp = [NONE; 2];
        let mut nf = 0usize;
        let mut c = self.vhead[u as usize];
        while c != NONE {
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
            self.mark[a as usize] = e1;
            self.mark[b as usize] = e1;
            c = self.cnext[c as usize];
        }
        let result = self.check_link_v(u, v, nf, opp, e1, e2, &ring);
        self.ring = ring;
        result
    }

    #[allow(clippy::too_many_arguments)]
    fn check_link_v(
        &mut self,
        u: u32,
        v: u32,
        nf: usize,
        opp: [u32; 2],
        e1: u32,
        e2: u32,
        ring_u: &[u32],
    ) -> Result<(), Reject> {
        if nf == 0 || nf > 2 || (nf == 2 && opp[0] == opp[1]) {
            return Err(Reject::Link);
        }
        let mut common = 0usize;
        let mut apex_in_v = 0usize;
        let mut tetra_v = false;
        let mut c = self.vhead[v as usize];
        while c != NONE {
            let t = self.faces[(c / 3) as usize];
            let k = (c % 3) as usize;
            let (a, b) = (t[(k + 1) % 3], t[(k + 2) % 3]);
            for x in [a, b] {
                if x != u && self.mark[x as usize] == e1 {
                    self.mark[x as usize] = e2;
                    common += 1;
                }
                if x == opp[0] {
                    apex_in_v += 1;
                }
            }
            if nf == 2 && a != u && b != u && is_pair(a, b, opp) {
                tetra_v = true;
            }
            c = self.cnext[c as usize];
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
            if tetra_v && ring_u.chunks_exact(2).any(|p| is_pair(p[0], p[1], opp)) {
                return Err(Reject::Link);
            }
        } else {
            let apex_in_u = ring_u.iter().filter(|&&x| x == opp[0]).count();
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

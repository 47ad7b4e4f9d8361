//! Which collapses keep attribute seams intact (issue 6): meshoptimizer's vertex kinds
//! (`simplifier.cpp`, `classifyVertices`: manifold, border, seam, locked), adapted to
//! optimal placement.
//!
//! A corner's *key* is its welded (UV, normal, material) wedge (`wedges.rs`). An interior
//! edge is a *seam edge* when its two faces carry different keys at one of its endpoints.
//!
//! ```text
//! kind(x) = Plain   one key, no seam edge            (border vertices included)
//!           Seam    two keys, two seam edges, not on a border
//!           Locked  anything else: seam end, seam corner (> 2 keys), seam on a border
//! plan(u, v), pairs = (key of u, key of v) in each dying face:
//!     non-seam edge:  Plain–Plain  -> Free     optimal placement, either end kept
//!                     X–Plain      -> Keep X   X (Seam or Locked) kept, pinned in place
//!                     otherwise    -> reject   (a seam vertex leaves its seam)
//!     seam edge:      both pairs differ at both ends, else reject
//!                     Seam–Seam    -> Segment  the quadric minimised on the segment u–v
//!                     Locked–Seam  -> Keep Locked, pinned
//!                     otherwise    -> reject
//!     a frozen end (non-manifold / --preserve-boundary) must be the kept one, else reject
//! ```
//!
//! A removed Plain vertex has one key, which every dying face pairs with the kept
//! vertex's key on that side; a removed Seam vertex has exactly its two keys in the two
//! dying faces. So every surviving corner of the removed vertex finds its pair, no chart
//! is torn, and a seam edge only ever joins vertices that were seam vertices of the input.
//! Kinds are recomputed from the current corners when a collapse is evaluated (a few
//! dozen half-edges), so they follow the mesh as it changes.

use crate::decimator::{dist2, pinned, Candidate, Decimator, Reject, BORDER, LENGTH_TERM, NONE};
use crate::normal_wedges::NormalWedges;
use crate::placement::{place, place_on_segment, Pinned, Placement};
use crate::quadric::Quadric;
use crate::wedges::CornerAttributes;

/// Corners beyond which a vertex is treated as locked (keeps the scratch on the stack).
const MAX_CORNERS: usize = 32;

/// A collapse's soft normal pairs (and their count) and the corner relabels (and theirs).
type NormalRelabels = ([(u32, u32); 2], usize, [(u32, u32); MAX_CORNERS], usize);

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    Plain,
    Seam,
    Locked,
}

/// How a collapse of `u`–`v` may be placed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Mode {
    Free,
    Segment,
    KeepU,
    KeepV,
}

impl Decimator {
    /// The seam kind of vertex `x` in the current mesh.
    pub(crate) fn vertex_kind(&self, a: &CornerAttributes, x: u32) -> Kind {
        let corners = self.lists.get(x);
        if corners.len() > MAX_CORNERS {
            return Kind::Locked;
        }
        let mut keys = [NONE; 2];
        let mut nk = 0;
        // (other endpoint, key at x, key at the other endpoint) per half-edge.
        let mut half = [(0u32, 0u32, 0u32); 2 * MAX_CORNERS];
        let mut n = 0;
        for &c in corners {
            let w = a.corner[c as usize];
            if !keys[..nk].contains(&w) {
                if nk == 2 {
                    return Kind::Locked;
                }
                keys[nk] = w;
                nk += 1;
            }
            let (f, k) = (c / 3, (c % 3) as usize);
            let t = self.faces[f as usize];
            let next = 3 * f + ((k + 1) % 3) as u32;
            let prev = 3 * f + ((k + 2) % 3) as u32;
            half[n] = (t[(k + 1) % 3], w, a.corner[next as usize]);
            half[n + 1] = (t[(k + 2) % 3], w, a.corner[prev as usize]);
            n += 2;
        }
        let half = &mut half[..n];
        half.sort_unstable();
        let mut seams = 0;
        let mut i = 0;
        while i < n {
            let mut j = i + 1;
            while j < n && half[j].0 == half[i].0 {
                j += 1;
            }
            if j - i == 2 && (half[i].1 != half[i + 1].1 || half[i].2 != half[i + 1].2) {
                seams += 1;
            }
            i = j;
        }
        match (nk, seams) {
            (1, 0) => Kind::Plain,
            (2, 2) if self.vflags[x as usize] & BORDER == 0 => Kind::Seam,
            _ => Kind::Locked,
        }
    }

    /// `(key of a, key of b)` in each face holding both `a` and `b` (at most 2).
    pub(crate) fn edge_pairs(&self, at: &CornerAttributes, a: u32, b: u32) -> ([(u32, u32); 2], usize) {
        let mut pairs = [(NONE, NONE); 2];
        let mut n = 0;
        for &c in self.lists.get(a) {
            let f = c / 3;
            let t = self.faces[f as usize];
            if let Some(j) = t.iter().position(|&x| x == b) {
                if n < 2 {
                    pairs[n] = (at.corner[c as usize], at.corner[3 * f as usize + j]);
                }
                n += 1;
            }
        }
        (pairs, n)
    }

    /// The seam rules of the module doc: how `u`–`v` may collapse, None to reject.
    pub(crate) fn seam_plan(&self, a: &CornerAttributes, u: u32, v: u32, pin: Pinned) -> Option<Mode> {
        let (e, n) = self.edge_pairs(a, u, v);
        if n == 0 || n > 2 {
            return None;
        }
        let seam_edge = n == 2 && e[0] != e[1];
        let (ku, kv) = (self.vertex_kind(a, u), self.vertex_kind(a, v));
        use Kind::*;
        let mode = if !seam_edge {
            match (ku, kv) {
                (Plain, Plain) => Mode::Free,
                (_, Plain) => Mode::KeepU,
                (Plain, _) => Mode::KeepV,
                _ => return None,
            }
        } else {
            if e[0].0 == e[1].0 || e[0].1 == e[1].1 {
                return None;
            }
            match (ku, kv) {
                (Seam, Seam) => Mode::Segment,
                (Locked, Seam) => Mode::KeepU,
                (Seam, Locked) => Mode::KeepV,
                _ => return None,
            }
        };
        match (pin, mode) {
            (Pinned::None, m) => Some(m),
            (Pinned::U, Mode::KeepV) | (Pinned::V, Mode::KeepU) => None,
            (Pinned::U, _) => Some(Mode::KeepU),
            (Pinned::V, _) => Some(Mode::KeepV),
        }
    }

    /// Placement of `u`–`v` under `mode`: (kept, removed, source position, local placement).
    fn seam_place(&self, q: &Quadric, u: u32, v: u32, mode: Mode) -> (u32, u32, [f64; 3], Placement) {
        let pu = self.local(self.pos[u as usize]);
        let pv = self.local(self.pos[v as usize]);
        let placed = match mode {
            Mode::Free => place(q, pu, pv, Pinned::None),
            Mode::Segment => place_on_segment(q, pu, pv),
            Mode::KeepU => return (u, v, self.pos[u as usize], place(q, pu, pv, Pinned::U)),
            Mode::KeepV => return (v, u, self.pos[v as usize], place(q, pu, pv, Pinned::V)),
        };
        let x = self.to_source(placed.x);
        let du = dist2(x, self.pos[u as usize]);
        let dv = dist2(x, self.pos[v as usize]);
        if du < dv || (du == dv && u < v) {
            (u, v, x, placed)
        } else {
            (v, u, x, placed)
        }
    }

    /// Attribute cost of collapsing `removed` into `kept` at `position` (source units): the
    /// key wedges' UV error and the soft normals' error (`normal_wedges.rs`).
    fn seam_attribute_cost(&self, a: &CornerAttributes, kept: u32, removed: u32, position: [f64; 3]) -> f64 {
        let (pairs, n) = self.edge_pairs(a, kept, removed);
        let t = edge_parameter(self.pos[kept as usize], self.pos[removed as usize], position);
        let x = self.local(position);
        let mut cost = a.cost(&pairs[..n.min(2)], x, t);
        if let Some(nw) = a.normals.as_ref().filter(|nw| nw.quadric.channels() > 0) {
            let (np, nn) = self.normal_pairs(nw, kept, removed);
            let np = &np[..nn.min(2)];
            let mut moved = [NONE; MAX_CORNERS];
            let mut m = self.unpaired_normals(nw, removed, np, |p| p.1, &mut moved, 0);
            if position != self.pos[kept as usize] {
                m = self.unpaired_normals(nw, kept, np, |p| p.0, &mut moved, m);
            }
            cost += nw.cost(np, &moved[..m], x, t);
        }
        cost
    }

    /// `(normal wedge of a, of b)` in each face holding both `a` and `b` (at most 2).
    fn normal_pairs(&self, nw: &NormalWedges, a: u32, b: u32) -> ([(u32, u32); 2], usize) {
        let mut pairs = [(NONE, NONE); 2];
        let mut n = 0;
        for &c in self.lists.get(a) {
            let f = c / 3;
            if let Some(j) = self.faces[f as usize].iter().position(|&x| x == b) {
                if n < 2 {
                    pairs[n] = (nw.corner[c as usize], nw.corner[3 * f as usize + j]);
                }
                n += 1;
            }
        }
        (pairs, n)
    }

    /// Append to `out[from..]` the distinct normal wedges of `x` that no pair holds (on the
    /// side `side` picks); returns the new length.
    fn unpaired_normals(
        &self,
        nw: &NormalWedges,
        x: u32,
        pairs: &[(u32, u32)],
        side: impl Fn(&(u32, u32)) -> u32,
        out: &mut [u32; MAX_CORNERS],
        from: usize,
    ) -> usize {
        let mut m = from;
        for &c in self.lists.get(x) {
            let w = nw.corner[c as usize];
            if m < MAX_CORNERS && !pairs.iter().any(|p| side(p) == w) && !out[from..m].contains(&w) {
                out[m] = w;
                m += 1;
            }
        }
        m
    }

    /// [`Decimator::edge_cost`] of a mesh with attributes: the planned placement's
    /// geometric and attribute error (the unrestricted one for a collapse the seam rules
    /// forbid, so that it is popped, counted and dropped).
    pub(crate) fn seam_edge_cost(&self, a: &CornerAttributes, u: u32, v: u32) -> f64 {
        let (fu, fv) = (self.vflags[u as usize], self.vflags[v as usize]);
        let pin = pinned(fu, fv);
        let q = self.vert[u as usize].q.sum(&self.vert[v as usize].q);
        let (pu, pv) = (self.vert[u as usize].lp, self.vert[v as usize].lp);
        let Some(mode) = self.seam_plan(a, u, v, pin) else {
            return place(&q, pu, pv, pin).error + LENGTH_TERM * dist2(pu, pv);
        };
        let (kept, removed, position, placed) = self.seam_place(&q, u, v, mode);
        placed.error + LENGTH_TERM * dist2(pu, pv) + self.seam_attribute_cost(a, kept, removed, position)
    }

    /// [`Decimator::evaluate`] after the link condition, for a mesh with attributes.
    pub(crate) fn evaluate_with_seams(
        &self,
        a: &CornerAttributes,
        u: u32,
        v: u32,
    ) -> Result<Candidate, Reject> {
        let (fu, fv) = (self.vflags[u as usize], self.vflags[v as usize]);
        let pin = pinned(fu, fv);
        let mode = self.seam_plan(a, u, v, pin).ok_or(Reject::Seam)?;
        let q = self.vert[u as usize].q.sum(&self.vert[v as usize].q);
        let (kept, removed, position, placed) = self.seam_place(&q, u, v, mode);
        let (pairs, n) = self.edge_pairs(a, kept, removed);
        if !a.pairs_allowed(&pairs[..n.min(2)]) {
            return Err(Reject::Skin);
        }
        let q_min = self.check_faces(u, v, self.local(position))?;
        if a.has_uv && self.flips_uv(a, kept, removed, position) {
            return Err(Reject::UvFlip);
        }
        let pu = self.local(self.pos[u as usize]);
        let pv = self.local(self.pos[v as usize]);
        let cost =
            placed.error + LENGTH_TERM * dist2(pu, pv) + self.seam_attribute_cost(a, kept, removed, position);
        let priority = self.penalised(u, v, cost, q_min);
        Ok(Candidate { kept, removed, position, priority, error: crate::decimator::rms_error(&q, placed.x) })
    }

    /// Would the collapse turn a surviving face's UV triangle over (or flatten it)? Only
    /// the moved or relabelled corner of each face changes its UV.
    fn flips_uv(&self, a: &CornerAttributes, kept: u32, removed: u32, position: [f64; 3]) -> bool {
        let (pairs, n) = self.edge_pairs(a, kept, removed);
        let pairs = &pairs[..n.min(2)];
        let t = edge_parameter(self.pos[kept as usize], self.pos[removed as usize], position);
        for (m, other) in [(kept, removed), (removed, kept)] {
            for &c in self.lists.get(m) {
                let f = c / 3;
                let tri = self.faces[f as usize];
                if tri.contains(&other) {
                    continue;
                }
                let w = a.corner[c as usize];
                let Some(&(k, r)) = pairs.iter().find(|p| if m == kept { p.0 == w } else { p.1 == w }) else {
                    continue;
                };
                let new = a.lerp_uv(k, r, t);
                let old = a.uv(w);
                let j = c % 3;
                let va = a.uv(a.corner[(3 * f + (j + 1) % 3) as usize]);
                let vb = a.uv(a.corner[(3 * f + (j + 2) % 3) as usize]);
                let area = |p: [f64; 2]| (va[0] - p[0]) * (vb[1] - p[1]) - (vb[0] - p[0]) * (va[1] - p[1]);
                let (a0, a1) = (area(old), area(new));
                if a0 != 0.0 && (a1 == 0.0 || (a0 > 0.0) != (a1 > 0.0)) {
                    return true;
                }
            }
        }
        false
    }

    /// Step 1b of a collapse with attributes (after the dying faces are gone from the
    /// lists, before `removed`'s corners are merged and `kept` moves): relabel the
    /// surviving corners of `removed` and merge the wedge pairs.
    pub(crate) fn seam_collapse(&mut self, kept: u32, removed: u32, dead: [u32; 2], position: [f64; 3]) {
        let t = edge_parameter(self.pos[kept as usize], self.pos[removed as usize], position);
        let normals = self.soft_normal_relabels(kept, removed, dead);
        let Some(a) = self.attr.as_deref_mut() else { return };
        if let (Some(nw), Some((pairs, n, relabel, m))) = (a.normals.as_mut(), normals) {
            for &(c, w) in &relabel[..m] {
                nw.corner[c as usize] = w;
            }
            nw.merge(&pairs[..n], t);
        }
        let mut pairs = [(NONE, NONE); 2];
        let mut n = 0;
        for &f in dead.iter().filter(|&&f| f != NONE) {
            let tri = self.faces[f as usize];
            let (Some(jk), Some(jr)) =
                (tri.iter().position(|&x| x == kept), tri.iter().position(|&x| x == removed))
            else {
                continue;
            };
            pairs[n] = (a.corner[3 * f as usize + jk], a.corner[3 * f as usize + jr]);
            n += 1;
        }
        if n == 0 {
            return;
        }
        for &c in self.lists.get(removed) {
            let w = &mut a.corner[c as usize];
            let to = pairs[..n].iter().find(|p| p.1 == *w).unwrap_or(&pairs[0]).0;
            debug_assert!(pairs[..n].iter().any(|p| p.1 == *w), "corner {c}: key without a pair");
            *w = to;
        }
        a.merge(&pairs[..n], t);
    }

    /// The soft normal wedges' side of step 1b: the pairs of the dying faces and the new
    /// normal wedge of every surviving corner of `removed` that changes (`normal_wedges.rs`;
    /// a removed vertex is never Locked, so it has at most `MAX_CORNERS` corners).
    fn soft_normal_relabels(&self, kept: u32, removed: u32, dead: [u32; 2]) -> Option<NormalRelabels> {
        let nw = self.attr.as_deref()?.normals.as_ref()?;
        let mut pairs = [(NONE, NONE); 2];
        let mut n = 0;
        for &f in dead.iter().filter(|&&f| f != NONE) {
            let tri = self.faces[f as usize];
            if let (Some(jk), Some(jr)) =
                (tri.iter().position(|&x| x == kept), tri.iter().position(|&x| x == removed))
            {
                pairs[n] = (nw.corner[3 * f as usize + jk], nw.corner[3 * f as usize + jr]);
                n += 1;
            }
        }
        let mut relabel = [(NONE, NONE); MAX_CORNERS];
        let mut m = 0;
        for &c in self.lists.get(removed).iter().take(MAX_CORNERS) {
            let w = nw.corner[c as usize];
            let tri = self.faces[(c / 3) as usize];
            let p = tri.map(|x| self.vert[x as usize].lp);
            let face_n = crate::face_check::cross(
                crate::face_check::sub(p[1], p[0]),
                crate::face_check::sub(p[2], p[0]),
            );
            if let Some(k) = nw.pair_for(&pairs[..n], w, face_n) {
                relabel[m] = (c, k);
                m += 1;
            }
        }
        Some((pairs, n, relabel, m))
    }
}

/// Parameter of `x` projected on the segment `k`→`r`, clamped to `[0, 1]` (0 at `k`).
#[inline]
pub(crate) fn edge_parameter(k: [f64; 3], r: [f64; 3], x: [f64; 3]) -> f64 {
    let d = [r[0] - k[0], r[1] - k[1], r[2] - k[2]];
    let l2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    if l2.is_nan() || l2 <= 0.0 {
        return 0.0;
    }
    let s = ((x[0] - k[0]) * d[0] + (x[1] - k[1]) * d[1] + (x[2] - k[2]) * d[2]) / l2;
    s.clamp(0.0, 1.0)
}

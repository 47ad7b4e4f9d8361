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

use crate::candidate::{Candidate, Reject};
use crate::cost::{dist2, rms_error, LENGTH_TERM};
use crate::flags::{pinned, BORDER, NONE};
use crate::normal_wedges::NormalWedges;
use crate::placement::{place, place_on_segment, Pinned, Placement};
use crate::quadric::Quadric;
use crate::seam_kind::Kind;
use crate::state::Decimator;
use crate::wedges::CornerAttributes;
use sidm_mesh::vec3::{cross, sub};

/// Corners beyond which a vertex is treated as locked (keeps the scratch on the stack).
const MAX_CORNERS: usize = 32;

/// The wedges of the faces on an edge: per face (at most two), `(at one end, at the
/// other)` for the key and the soft normal wedges (NONE without normals).
#[derive(Debug, Clone, Copy)]
pub(crate) struct EdgeWedges {
    pub key: [(u32, u32); 2],
    pub normal: [(u32, u32); 2],
    /// Faces on the edge (more than 2: non-manifold).
    pub n: usize,
}

impl EdgeWedges {
    /// The pairs swapped unless `first` (the edge was gathered from the other end).
    fn oriented(mut self, first: bool) -> Self {
        if !first {
            for p in self.key.iter_mut().chain(self.normal.iter_mut()) {
                *p = (p.1, p.0);
            }
        }
        self
    }
    fn keys(&self) -> &[(u32, u32)] {
        &self.key[..self.n.min(2)]
    }
    fn normals(&self) -> &[(u32, u32)] {
        &self.normal[..self.n.min(2)]
    }
}

/// A collapse's soft normal pairs (and their count) and the corner relabels (and theirs).
type NormalRelabels = ([(u32, u32); 2], usize, [(u32, u32); MAX_CORNERS], usize);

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
        // Per corner: (next vertex, previous vertex, key at x, key at next, key at previous).
        let mut half = [(0u32, 0u32, 0u32, 0u32, 0u32); MAX_CORNERS];
        for (i, &c) in corners.iter().enumerate() {
            let w = a.corner[c as usize];
            if !keys[..nk].contains(&w) {
                if nk == 2 {
                    return Kind::Locked;
                }
                keys[nk] = w;
                nk += 1;
            }
            let (f, k) = (c / 3, c % 3);
            let t = self.faces[f as usize];
            let (next, prev) = (3 * f + (k + 1) % 3, 3 * f + (k + 2) % 3);
            let (kn, kp) = (a.corner[next as usize], a.corner[prev as usize]);
            half[i] = (t[((k + 1) % 3) as usize], t[((k + 2) % 3) as usize], w, kn, kp);
        }
        let half = &half[..corners.len()];
        // Each interior edge x–y once, from the face where it runs x -> y: its twin is the
        // face where y precedes x. A seam edge when the two faces disagree at x or at y.
        let mut seams = 0;
        for h in half {
            if let Some(g) = half.iter().find(|g| g.1 == h.0) {
                if h.2 != g.2 || h.3 != g.4 {
                    seams += 1;
                }
            }
        }
        match (nk, seams) {
            (1, 0) => Kind::Plain,
            (2, 2) if self.vflags[x as usize] & BORDER == 0 => Kind::Seam,
            _ => Kind::Locked,
        }
    }

    /// The seam kind and the soft normal split of every vertex (after the flags are set).
    pub(crate) fn init_kinds(&mut self) {
        use rayon::prelude::*;
        let Some(a) = self.attr.as_deref() else { return };
        let n = self.pos.len() as u32;
        let kinds: Vec<Kind> =
            (0..n).into_par_iter().with_min_len(4096).map(|x| self.vertex_kind(a, x)).collect();
        let lists = &self.lists;
        let a = self.attr.as_deref_mut().expect("attributes");
        a.kind = kinds;
        if let Some(nw) = a.normals.as_mut() {
            nw.split = vec![false; n as usize];
            for x in 0..n {
                nw.refresh_split(x, lists.get(x).iter().copied());
            }
        }
    }

    /// Recompute the kinds of the kept vertex `u` (into which `v` was merged) and of the
    /// dead faces' third vertices `opposite` after a collapse; returns those of `opposite` whose kind changed (NONE
    /// elsewhere). Only these can change: every other vertex of the removed vertex's ring
    /// keeps its keys, and the corners that now name `u` carry the pair of the key they had,
    /// which keeps distinct keys distinct and equal ones equal, so its seam edges are the
    /// same.
    pub(crate) fn refresh_kinds(&mut self, u: u32, v: u32, opposite: [u32; 2]) -> [u32; 2] {
        let mut changed = [NONE; 2];
        // A plain vertex merged into a plain one next to plain ones: every key involved is
        // the only one of its vertex, so every pair of faces still agrees: all stay plain.
        // (The kinds cached for u and v are those from before the collapse.)
        if self.attr.as_deref().is_some_and(|a| {
            [u, v, opposite[0], opposite[1]].iter().all(|&x| x == NONE || a.kind[x as usize] == Kind::Plain)
        }) {
            return changed;
        }
        for (i, x) in [u, opposite[0], opposite[1]].into_iter().enumerate() {
            if x == NONE || (i == 2 && x == opposite[0]) {
                continue;
            }
            let a = self.attr.as_deref().expect("attributes");
            let k = self.vertex_kind(a, x);
            let a = self.attr.as_deref_mut().expect("attributes");
            if a.kind[x as usize] != k {
                a.kind[x as usize] = k;
                if i > 0 {
                    changed[i - 1] = x;
                }
            }
        }
        changed
    }

    /// The key and soft normal wedges of the faces on edge `a`–`b`, `(at a, at b)`. Two
    /// plain vertices without a soft normal split have one key and one normal wedge each,
    /// the same in every face: read from their corners in `face` (a face holding both, or
    /// NONE: their first corners), no scan of the faces.
    pub(crate) fn edge_wedges(&self, at: &CornerAttributes, a: u32, b: u32, face: u32) -> EdgeWedges {
        let plain = |x: u32| {
            at.kind[x as usize] == Kind::Plain && at.normals.as_ref().is_none_or(|nw| !nw.split[x as usize])
        };
        if plain(a) && plain(b) {
            let (ca, cb) = self.plain_corners(a, b, face);
            let normal = match &at.normals {
                Some(nw) => [(nw.corner[ca], nw.corner[cb]); 2],
                None => [(NONE, NONE); 2],
            };
            // One pair (counted once by the costs), two faces unless on a border: `n` is
            // only used to tell 0, 1–2 and more faces apart, and a manifold edge has 1–2.
            return EdgeWedges { key: [(at.corner[ca], at.corner[cb]); 2], normal, n: 1 };
        }
        let mut e = EdgeWedges { key: [(NONE, NONE); 2], normal: [(NONE, NONE); 2], n: 0 };
        for &c in self.lists.get(a) {
            let f = c / 3;
            let t = self.faces[f as usize];
            if let Some(j) = t.iter().position(|&x| x == b) {
                if e.n < 2 {
                    let cb = 3 * f as usize + j;
                    e.key[e.n] = (at.corner[c as usize], at.corner[cb]);
                    if let Some(nw) = &at.normals {
                        e.normal[e.n] = (nw.corner[c as usize], nw.corner[cb]);
                    }
                }
                e.n += 1;
            }
        }
        e
    }

    /// Corners of `a` and of `b`: in `face` when it holds both (the one cache line the
    /// caller has just read), else their first corners.
    #[inline]
    fn plain_corners(&self, a: u32, b: u32, face: u32) -> (usize, usize) {
        if let Some(t) = self.faces.get(face as usize) {
            if let (Some(i), Some(j)) = (t.iter().position(|&x| x == a), t.iter().position(|&x| x == b)) {
                return (3 * face as usize + i, 3 * face as usize + j);
            }
        }
        (self.lists.get(a)[0] as usize, self.lists.get(b)[0] as usize)
    }

    /// The seam rules of the module doc: how `u`–`v` may collapse, None to reject.
    pub(crate) fn seam_plan(
        &self,
        a: &CornerAttributes,
        u: u32,
        v: u32,
        pin: Pinned,
        ew: &EdgeWedges,
    ) -> Option<Mode> {
        let (e, n) = (ew.key, ew.n);
        if n == 0 || n > 2 {
            return None;
        }
        let seam_edge = n == 2 && e[0] != e[1];
        let (ku, kv) = (a.kind[u as usize], a.kind[v as usize]);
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
        // `lp` is `local(pos)` (kept so by every move), in the line the quadric shares.
        let (pu, pv) = (self.vert[u as usize].lp, self.vert[v as usize].lp);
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
    /// key wedges' UV error and the soft normals' error (`normal_wedges.rs`); `ew` is the
    /// edge's wedges oriented `(at kept, at removed)`.
    fn seam_attribute_cost(
        &self,
        a: &CornerAttributes,
        kept: u32,
        removed: u32,
        position: [f64; 3],
        ew: &EdgeWedges,
    ) -> f64 {
        let t = edge_parameter(self.pos[kept as usize], self.pos[removed as usize], position);
        let x = self.local(position);
        let mut cost = a.cost(ew.keys(), x, t);
        if let Some(nw) = a.normals.as_ref().filter(|nw| nw.quadric.channels() > 0) {
            let np = ew.normals();
            // A vertex with one normal wedge has it in every face on the edge: paired.
            let mut moved = [NONE; MAX_CORNERS];
            let mut m = 0;
            if nw.split[removed as usize] {
                m = self.unpaired_normals(nw, removed, np, |p| p.1, &mut moved, 0);
            }
            if nw.split[kept as usize] && position != self.pos[kept as usize] {
                m = self.unpaired_normals(nw, kept, np, |p| p.0, &mut moved, m);
            }
            cost += nw.cost(np, &moved[..m], x, t);
        }
        cost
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
    /// geometric and attribute error, infinite for a collapse the seam rules forbid now (it
    /// waits at the queue's end, and is re-keyed when a collapse changes either endpoint's
    /// kind: `refresh_kinds`). Keys without the attribute error, re-keyed at the pop, were
    /// measured: igea with generated attributes at 10 % popped 1.34 M times instead of
    /// 0.12 M (the attribute error outweighs the geometric one on a smooth scan) and took
    /// three times the collapse time.
    pub(crate) fn seam_edge_cost(&self, a: &CornerAttributes, u: u32, v: u32, face: u32) -> f64 {
        let (fu, fv) = (self.vflags[u as usize], self.vflags[v as usize]);
        let pin = pinned(fu, fv);
        let q = self.vert[u as usize].q.sum(&self.vert[v as usize].q);
        let (pu, pv) = (self.vert[u as usize].lp, self.vert[v as usize].lp);
        let ew = self.edge_wedges(a, u, v, face);
        let Some(mode) = self.seam_plan(a, u, v, pin, &ew) else {
            return f64::INFINITY;
        };
        let (kept, removed, position, placed) = self.seam_place(&q, u, v, mode);
        let ew = ew.oriented(kept == u);
        placed.error + LENGTH_TERM * dist2(pu, pv) + self.seam_attribute_cost(a, kept, removed, position, &ew)
    }

    /// [`Decimator::evaluate`] after the link condition, for a mesh with attributes.
    pub(crate) fn evaluate_with_seams(
        &self,
        a: &CornerAttributes,
        u: u32,
        v: u32,
        face: u32,
    ) -> Result<Candidate, Reject> {
        let (fu, fv) = (self.vflags[u as usize], self.vflags[v as usize]);
        let pin = pinned(fu, fv);
        let ew = self.edge_wedges(a, u, v, face);
        let mode = self.seam_plan(a, u, v, pin, &ew).ok_or(Reject::Seam)?;
        let q = self.vert[u as usize].q.sum(&self.vert[v as usize].q);
        let (kept, removed, position, placed) = self.seam_place(&q, u, v, mode);
        let ew = ew.oriented(kept == u);
        if !a.pairs_allowed(ew.keys()) {
            return Err(Reject::Skin);
        }
        let q_min = self.check_faces(u, v, self.local(position))?;
        if a.has_uv && self.flips_uv(a, kept, removed, position, ew.keys()) {
            return Err(Reject::UvFlip);
        }
        let (pu, pv) = (self.vert[u as usize].lp, self.vert[v as usize].lp);
        let cost = placed.error
            + LENGTH_TERM * dist2(pu, pv)
            + self.seam_attribute_cost(a, kept, removed, position, &ew);
        let priority = self.penalised(u, v, cost, q_min);
        Ok(Candidate { kept, removed, position, priority, error: rms_error(&q, placed.x) })
    }

    /// Would the collapse turn a surviving face's UV triangle over (or flatten it)? Only
    /// the moved or relabelled corner of each face changes its UV.
    fn flips_uv(
        &self,
        a: &CornerAttributes,
        kept: u32,
        removed: u32,
        position: [f64; 3],
        pairs: &[(u32, u32)],
    ) -> bool {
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
            let (lk, lr) = (self.lists.get(kept), self.lists.get(removed));
            nw.refresh_split(kept, lk.iter().chain(lr).copied());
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
            let face_n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{DecimateOptions, TargetOnly};
    use sidm_mesh::{shapes, Wedges};

    /// An icosphere whose faces above z = 0 and below it use UV charts 10 units apart (a
    /// seam along the equator's edges), with a soft normal split on the faces of x > 0.5.
    fn seamed_sphere() -> sidm_mesh::Mesh {
        let mut m = shapes::icosphere(3, 1.0);
        let mut uv = Wedges::<2>::default();
        let mut nor = Wedges::<3>::default();
        for t in &m.faces {
            let p = t.map(|v| m.positions[v as usize]);
            let up = p.iter().map(|q| q[2]).sum::<f64>() > 0.0;
            let east = p.iter().map(|q| q[0]).sum::<f64>() > 1.5;
            let base = uv.values.len() as u32;
            for q in p {
                uv.values.push([q[0] + if up { 0.0 } else { 10.0 }, q[1]]);
                nor.values.push(if east { [q[0], q[1], q[2] + 0.1] } else { q });
            }
            uv.corners.push([base, base + 1, base + 2]);
            nor.corners.push([base, base + 1, base + 2]);
        }
        m.uv = Some(uv);
        m.normals = Some(nor);
        m
    }

    #[test]
    fn cached_kinds_and_splits_follow_the_collapses() {
        let m = seamed_sphere();
        let mut d = Decimator::new(&m, &DecimateOptions { ratio: 1.0, ..Default::default() }).unwrap();
        for target in (200..m.faces.len()).rev().step_by(40) {
            d.set_target(target).unwrap();
            d.run(&mut TargetOnly);
            let a = d.attr.as_deref().unwrap();
            for x in 0..d.pos.len() as u32 {
                if d.is_alive(x) {
                    assert_eq!(a.kind[x as usize], d.vertex_kind(a, x), "vertex {x} at {target} faces");
                    let nw = a.normals.as_ref().unwrap();
                    let first = nw.corner[d.lists.get(x)[0] as usize];
                    let split = d.lists.get(x).iter().any(|&c| nw.corner[c as usize] != first);
                    assert_eq!(nw.split[x as usize], split, "vertex {x} at {target} faces");
                }
            }
        }
        assert!(d.face_count() < 400, "{} faces", d.face_count());
    }
}

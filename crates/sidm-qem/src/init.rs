//! Building the decimator: connectivity, vertex classification, quadrics and the queue.
//!
//! ```text
//! check indices and coordinates                    -> QemError
//! vertex->corner lists (counting sort, ascending corner order)
//! frame: bbox centre of the used vertices, scale = diagonal
//! per vertex, in parallel:                                           [rayon]
//!     group its half-edges by the other endpoint:
//!         1 half-edge: border edge (add its border plane),
//!         2 opposite half-edges: interior, anything else: non-manifold
//!     one fan of faces and 0 or 2 border edges, else non-manifold
//!     quadric = Σ area·plane(face)
//!             + Σ boundary_weight·|e|²·(plane(border edge) + ½ plane(its face))
//! with attributes: weld corners into wedges, attribute quadrics    (wedges.rs)
//! per vertex v, in parallel, for each neighbour w > v of an eligible edge:
//!     (E(optimal placement), smallest corner of the edge)            [rayon]
//! heapify
//! ```
//!
//! Every per-vertex result depends only on the input and is gathered in vertex order, so
//! the state is identical for any number of threads.

use crate::corner_lists::Connectivity;
use crate::corner_lists::CornerLists;
use crate::cost::queue_key;
use crate::flags::{ALIVE, BORDER, FROZEN, NEAR, NON_MANIFOLD};
use crate::heap::IndexedHeap;
use crate::prunable::Prune;
use crate::quadric::Quadric;
use crate::source_flips::SourceFlips;
use crate::state::{Decimator, Vert};
use crate::wedges::{AttributeWeights, CornerAttributes};
use crate::Weld;
use crate::{DecimateOptions, DecimateStats, QemError};
use rayon::prelude::*;
use sidm_mesh::Mesh;
use std::time::Instant;

/// Vertices per parallel job (fixed, so the work split never depends on the pool).
const CHUNK: usize = 4096;

/// Weight of a border edge's face plane relative to its border plane, in the border
/// quadric. The border plane (through the edge, orthogonal to the face) holds the border
/// across the surface; the face plane holds its curve out of the surface, which the face
/// quadrics alone weigh with half an interior vertex's support: a height-field's border
/// lost its dips. Half the weight gives them back without moving closed meshes; the
/// weights tried are in docs/decisions/134-border-quadrics.md.
const BORDER_FACE_PLANE: f64 = 0.5;

/// Unit normal, offset and area of a face in the local frame.
pub(crate) type Plane = ([f64; 3], f64, f64);

/// How much of the decimator [`Decimator::build_owned`] builds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Init {
    /// Everything, queue included.
    Full,
    /// Connectivity and frame only: no vertex records, flags or queue (`partition.rs`
    /// computes them part by part).
    Lean,
}

/// Do the faces `(next, prev, corner)` around a vertex (every edge manifold, so `next`
/// and `prev` values are distinct) form one fan? Walks across the edges `v -> next` from
/// face `start` (a fan start when the vertex is on a border).
fn single_fan(half: &[(u32, u32, u32)], start: usize) -> bool {
    let mut i = start;
    for seen in 1..=half.len() {
        let a = half[i].0;
        match half.iter().position(|h| h.1 == a) {
            Some(j) if j == start => return seen == half.len(),
            Some(j) => i = j,
            None => return seen == half.len(),
        }
    }
    false
}

/// Refuse a mesh the decimator cannot index (too many faces or vertices for `u32`
/// corners), a face index past the vertices, or a coordinate that is not finite.
fn check_input(mesh: &Mesh) -> Result<(), QemError> {
    let nv = mesh.positions.len();
    let nf = mesh.faces.len();
    if nf >= (u32::MAX / 3) as usize || nv >= u32::MAX as usize {
        return Err(QemError::TooLarge(nf));
    }
    for (face, f) in mesh.faces.iter().enumerate() {
        if let Some(&index) = f.iter().find(|&&i| i as usize >= nv) {
            return Err(QemError::IndexOutOfRange { face, index, vertices: nv });
        }
    }
    if let Some(v) = mesh.positions.iter().position(|p| p.iter().any(|x| !x.is_finite())) {
        return Err(QemError::NonFinite(v));
    }
    Ok(())
}

impl Decimator {
    /// Build quadrics, flags, wedges and the queue for `mesh` (positions, faces, and the
    /// UV / normal wedges and materials when present). Fails on bad options or an unclean
    /// mesh.
    pub fn new(mesh: &Mesh, opts: &DecimateOptions) -> Result<Self, QemError> {
        let t0 = Instant::now();
        let target = opts.target_for(mesh.faces.len())?;
        let mut d = Self::build(mesh, opts, target)?;
        d.stats.init_ms = t0.elapsed().as_secs_f64() * 1e3;
        Ok(d)
    }

    /// Quadrics, flags, wedges and the queue of `mesh` (copied).
    pub(crate) fn build(mesh: &Mesh, opts: &DecimateOptions, target: usize) -> Result<Self, QemError> {
        let geometry = Mesh::new(mesh.positions.clone(), mesh.faces.clone());
        Self::build_owned(geometry, Some(mesh), opts, target, Init::Full)
    }

    /// [`Self::build`] on the positions and faces of `geometry`, which move into the
    /// decimator (no copy); the UV / normal wedges and materials come from `attributes`
    /// (None: the mesh has none). `init` says how far to go.
    pub(crate) fn build_owned(
        geometry: Mesh,
        attributes: Option<&Mesh>,
        opts: &DecimateOptions,
        target: usize,
        init: Init,
    ) -> Result<Self, QemError> {
        check_input(&geometry)?;
        let mut d = Self::assemble_welded(geometry, attributes, opts, target);
        if opts.source_flip_guard {
            d.source_flips = SourceFlips::build(&d.pos, &d.faces, &d.lists, d.scale).map(std::sync::Arc::new);
        }
        if opts.min_quality > 0.0 {
            d.zero_area_faces = d.has_zero_area_face();
        }
        if let Some(m) = attributes {
            d.attach_attributes(m, opts)?;
        }
        if init == Init::Lean {
            return Ok(d);
        }
        d.classify_and_accumulate();
        d.init_kinds();
        if let Some(bound) = opts.prune_error {
            d.prune = Prune::build(&d.faces, &d.face_alive, &d.pos, d.scale, bound).map(Box::new);
        }
        d.mark_near_borders();
        d.count_vertices();
        if init == Init::Full {
            d.rebuild_queue();
        }
        Ok(d)
    }

    /// [`Self::assemble`] on `mesh` in its bounding-box frame, with coincident positions
    /// welded for topology when the options ask (`sidm_mesh::weld_coincident`): faces that
    /// the weld makes degenerate or duplicate are dead from the start.
    fn assemble_welded(mesh: Mesh, attributes: Option<&Mesh>, opts: &DecimateOptions, target: usize) -> Self {
        let nv = mesh.positions.len();
        let (center, scale) = match mesh.bbox() {
            Some(b) if b.diagonal() > 0.0 => (b.center(), b.diagonal()),
            Some(b) => (b.center(), 1.0),
            None => ([0.0; 3], 1.0),
        };
        let mut faces = mesh.faces;
        let weld = match opts.weld {
            Weld::Never => false,
            Weld::Attributes => attributes.is_some_and(Mesh::has_attributes),
            Weld::Always => true,
        };
        let welded =
            if weld { sidm_mesh::weld_coincident(&mesh.positions, &mut faces) } else { Default::default() };
        let lists = CornerLists::build_skipping(&faces, nv, &welded.dead_faces);
        let mut d = Decimator::assemble(opts.clone(), target, mesh.positions, faces, lists, center, scale);
        for &f in &welded.dead_faces {
            d.face_alive[f as usize] = false;
        }
        d.live_faces -= welded.dead_faces.len();
        d.stats.welded_vertices = welded.merged_vertices;
        d.stats.welded_faces = welded.dead_faces.len();
        d
    }

    /// Does any face have zero area? In source units, as SPEC §1 defines it (the loop's
    /// checks use the local frame).
    fn has_zero_area_face(&self) -> bool {
        self.faces.par_iter().any(|t| {
            let p = |k: usize| self.pos[t[k] as usize];
            sidm_mesh::is_zero_area(p(0), p(1), p(2))
        })
    }

    /// The wedges, attribute quadrics and materials of `m` on the current connectivity,
    /// and the normal-turn limit of a mesh with attributes.
    fn attach_attributes(&mut self, m: &Mesh, opts: &DecimateOptions) -> Result<(), QemError> {
        let crease = if opts.permissive { 180.0 } else { opts.crease_angle_deg };
        let weights = AttributeWeights {
            uv: opts.attribute_weight,
            normal: opts.normal_weight,
            cos_crease: crease.to_radians().cos(),
            permissive: opts.permissive,
        };
        let topo = Connectivity { faces: &self.faces, alive: &self.face_alive, lists: &self.lists };
        self.attr = CornerAttributes::build(m, topo, weights, |v| self.lp(v))?.map(Box::new);
        self.cos_max_turn = opts.cos_max_turn(self.attr.is_some());
        Ok(())
    }

    /// Flag NEAR the vertices the source-flip guard watches.
    fn mark_near_borders(&mut self) {
        if let Some(sf) = self.source_flips.clone() {
            for (v, f) in self.vflags.iter_mut().enumerate() {
                if sf.guarded(v as u32) {
                    *f |= NEAR;
                }
            }
        }
    }

    /// Live, frozen and non-manifold vertex counts into the state and the statistics.
    fn count_vertices(&mut self) {
        self.live_vertices = self.vflags.iter().filter(|&&f| f & ALIVE != 0).count();
        self.stats.frozen_vertices = self.vflags.iter().filter(|&&f| f & FROZEN != 0).count();
        self.stats.non_manifold_vertices = self.vflags.iter().filter(|&&f| f & NON_MANIFOLD != 0).count();
        self.stats.output_vertices = self.live_vertices;
        self.stats.output_faces = self.live_faces;
    }

    /// A decimator over `pos` and `faces` in the frame (`center`, `scale`), before any
    /// vertex record, flag or queue entry exists: every face alive, empty scratch.
    pub(crate) fn assemble(
        opts: DecimateOptions,
        target: usize,
        pos: Vec<[f64; 3]>,
        faces: Vec<[u32; 3]>,
        lists: CornerLists,
        center: [f64; 3],
        scale: f64,
    ) -> Self {
        let (nv, nf) = (pos.len(), faces.len());
        Decimator {
            cos_max_turn: opts.cos_max_turn(false),
            opts,
            target,
            pos,
            center,
            scale,
            inv_scale: 1.0 / scale,
            vert: Vec::new(),
            vflags: vec![0; nv],
            faces,
            face_alive: vec![true; nf],
            lists,
            live_faces: nf,
            zero_area_faces: true,
            live_vertices: 0,
            heap: IndexedHeap::new(0),
            ring: Vec::new(),
            pairs: Vec::new(),
            track_dirty: false,
            dirty_flag: vec![false; nv],
            dirty: Vec::new(),
            records: Vec::new(),
            collapses: 0,
            collapses_at_build: 0,
            attr: None,
            source_flips: None,
            prune: None,
            stats: DecimateStats {
                input_vertices: nv,
                input_faces: nf,
                target_faces: target,
                ..Default::default()
            },
        }
    }

    /// Local position of vertex `v`.
    #[inline]
    fn lp(&self, v: u32) -> [f64; 3] {
        self.local(self.pos[v as usize])
    }

    /// Flags and quadric of every vertex (parallel: the face planes per face, then per
    /// vertex).
    fn classify_and_accumulate(&mut self) {
        let planes: Vec<Option<Plane>> =
            self.faces.par_iter().with_min_len(CHUNK).map(|&t| self.face_plane(t)).collect();
        let mut vert: Vec<Vert> = self
            .pos
            .iter()
            .map(|&p| Vert { lp: self.local(p), q: Quadric::default(), n: [0.0; 3] })
            .collect();
        let mut vflags = std::mem::take(&mut self.vflags);
        {
            let this = &*self;
            vert.par_chunks_mut(CHUNK).zip(vflags.par_chunks_mut(CHUNK)).enumerate().for_each(
                |(ci, (qs, fs))| {
                    let mut scratch = Vec::new();
                    for (i, (x, fl)) in qs.iter_mut().zip(fs.iter_mut()).enumerate() {
                        let v = (ci * CHUNK + i) as u32;
                        (x.q, x.n, *fl) = this.vertex_init(v, |f| planes[f], &mut scratch);
                    }
                },
            );
        }
        self.vert = vert;
        self.vflags = vflags;
    }

    /// Quadric and flags of one vertex, from the input state and the face planes.
    ///
    /// ```text
    /// per face i of v: a_i = next vertex, b_i = previous vertex
    /// a repeated a_i or b_i: two half-edges v->w (or w->v): non-manifold
    /// next(i) = the face j with b_j == a_i (none: v->a_i is a border half-edge)
    /// prev(i) exists iff some a_j == b_i        (none: b_i->v is a border half-edge)
    /// manifold iff 0 or 2 border half-edges and walking next() from a fan start
    /// (a face without prev, or face 0 when closed) visits every face: one fan
    /// ```
    pub(crate) fn vertex_init(
        &self,
        v: u32,
        planes: impl Fn(usize) -> Option<Plane> + Copy,
        half: &mut Vec<(u32, u32, u32)>,
    ) -> (Quadric, [f32; 3], u8) {
        if self.lists.is_empty(v) {
            return (Quadric::default(), [0.0; 3], 0);
        }
        let mut q = Quadric::default();
        let mut an = [0.0f64; 3];
        // (next vertex, previous vertex, corner of v)
        half.clear();
        for &c in self.lists.get(v) {
            let f = c / 3;
            let k = c % 3;
            let t = self.faces[f as usize];
            if let Some((n, d, area)) = planes(f as usize) {
                q.add(&Quadric::plane(n, d, area));
                for k in 0..3 {
                    an[k] += area * n[k];
                }
            }
            half.push((t[((k + 1) % 3) as usize], t[((k + 2) % 3) as usize], c));
        }
        let n = half.len();
        let mut flags = ALIVE;
        let mut borders = 0usize;
        let mut start = 0usize;
        for i in 0..n {
            let (a, b, c) = half[i];
            if half[..i].iter().any(|h| h.0 == a || h.1 == b) {
                flags |= NON_MANIFOLD;
            }
            let mut border = [None; 2];
            if !half.iter().any(|h| h.1 == a) {
                border[0] = Some(c);
            }
            if !half.iter().any(|h| h.0 == b) {
                border[1] = Some(3 * (c / 3) + (c % 3 + 2) % 3);
                start = i;
            }
            for corner in border.into_iter().flatten() {
                borders += 1;
                if self.opts.boundary_weight > 0.0 {
                    if let Some(bq) = self.border_quadric(corner, planes) {
                        q.add(&bq);
                    }
                }
            }
        }
        if borders > 0 {
            flags |= BORDER;
        }
        if flags & NON_MANIFOLD == 0 && (!(borders == 0 || borders == 2) || !single_fan(half, start)) {
            flags |= NON_MANIFOLD;
        }
        if flags & NON_MANIFOLD != 0 || (self.opts.preserve_boundary && borders > 0) {
            flags |= FROZEN;
        }
        (q, an.map(|x| x as f32), flags)
    }

    /// Unit normal, offset and area of face `t` in the local frame (None if degenerate).
    pub(crate) fn face_plane(&self, t: [u32; 3]) -> Option<Plane> {
        let (a, b, c) = (self.lp(t[0]), self.lp(t[1]), self.lp(t[2]));
        let e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let e2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let n = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if len.is_nan() || len <= 0.0 {
            return None;
        }
        let n = [n[0] / len, n[1] / len, n[2] / len];
        let d = -(n[0] * a[0] + n[1] * a[1] + n[2] * a[2]);
        Some((n, d, 0.5 * len))
    }

    /// The plane through the border half-edge at `corner`, orthogonal to its face,
    /// weighted by `boundary_weight · |e|²`, plus its face's own plane weighted by
    /// `BORDER_FACE_PLANE ·` that: the border's curve is held across the surface and out
    /// of it.
    fn border_quadric(&self, corner: u32, planes: impl Fn(usize) -> Option<Plane>) -> Option<Quadric> {
        let f = (corner / 3) as usize;
        let k = (corner % 3) as usize;
        let t = self.faces[f];
        let (n, dn, _) = planes(f)?;
        let a = self.lp(t[k]);
        let b = self.lp(t[(k + 1) % 3]);
        let e = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let m = [e[1] * n[2] - e[2] * n[1], e[2] * n[0] - e[0] * n[2], e[0] * n[1] - e[1] * n[0]];
        let len = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
        if len.is_nan() || len <= 0.0 {
            return None;
        }
        let m = [m[0] / len, m[1] / len, m[2] / len];
        let d = -(m[0] * a[0] + m[1] * a[1] + m[2] * a[2]);
        let e2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
        let w = self.opts.boundary_weight * e2;
        let mut q = Quadric::plane(m, d, w);
        q.add(&Quadric::plane(n, dn, BORDER_FACE_PLANE * w));
        Some(q)
    }

    /// Rebuild the queue from every eligible live edge (parallel, per vertex).
    pub(crate) fn rebuild_queue(&mut self) {
        let nv = self.pos.len();
        let chunks: Vec<Vec<(f32, u32)>> = (0..nv.div_ceil(CHUNK))
            .into_par_iter()
            .map(|ci| {
                let mut out = Vec::new();
                let mut half: Vec<(u32, u32)> = Vec::new();
                for v in (ci * CHUNK)..((ci + 1) * CHUNK).min(nv) {
                    self.vertex_edges(v as u32, &mut half, &mut out, |w| w > v as u32);
                }
                out
            })
            .collect();
        let total = chunks.iter().map(Vec::len).sum();
        let mut items = Vec::with_capacity(total);
        for c in chunks {
            items.extend(c);
        }
        self.heap = IndexedHeap::from_items(3 * self.faces.len(), items);
        self.collapses_at_build = self.collapses;
    }

    /// Queue entries `(cost, smallest corner)` of the eligible edges `v`–`w` with `take(w)`.
    pub(crate) fn vertex_edges(
        &self,
        v: u32,
        half: &mut Vec<(u32, u32)>,
        out: &mut Vec<(f32, u32)>,
        take: impl Fn(u32) -> bool,
    ) {
        if self.vflags[v as usize] & ALIVE == 0 {
            return;
        }
        half.clear();
        for &c in self.lists.get(v) {
            let f = c / 3;
            let k = c % 3;
            let t = self.faces[f as usize];
            half.push((t[((k + 1) % 3) as usize], c));
            half.push((t[((k + 2) % 3) as usize], 3 * f + (k + 2) % 3));
        }
        // Group by neighbour (quadratic scan of ~12 half-edges, no sort); the edge's entry is
        // its smallest corner.
        for i in 0..half.len() {
            let (w, mut corner) = half[i];
            if w == u32::MAX || !take(w) {
                continue;
            }
            let mut degenerate = self.corner_face_is_zero_area(corner);
            for h in half[i + 1..].iter_mut().filter(|h| h.0 == w) {
                degenerate |= self.corner_face_is_zero_area(h.1);
                corner = corner.min(h.1);
                h.0 = u32::MAX;
            }
            if self.eligible(v, w) {
                out.push((
                    if degenerate { 0.0 } else { queue_key(self.edge_cost(v, w, corner / 3)) },
                    corner,
                ));
            }
        }
    }
}

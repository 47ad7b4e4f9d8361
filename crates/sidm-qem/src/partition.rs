//! The parallel first phase of [`crate::decimate`]: independent parts of the mesh are
//! decimated side by side, then one queue over the whole mesh finishes the job.
//!
//! ```text
//! decimate(mesh, opts), mesh with ≥ 2·MIN_PART_FACES faces and no attributes:
//!     d = the whole decimator's connectivity and frame (Init::Lean)     (init.rs)
//!     split the faces in 2^depth parts (depth_for: 2 or 4 parts of ≥ MIN_PART_FACES)
//!         by recursive median bisection of their
//!         centroids, level k along the k-th longest axis (ties by face index)
//!     seam = vertices whose faces lie in more than one part; their records and
//!         flags from the whole mesh; d's corner lists dropped
//!     per part, in parallel:                                              [rayon]
//!         a decimator over the part's faces in d's frame, its records, flags and
//!         queue computed over the part; seam vertices marked non-manifold (untouched)
//!     d's positions and faces dropped while the parts
//!         collapse to  faces_p - PHASE1 · (faces - target) · faces_p / faces
//!         (with attributes: PHASE1 · (faces - target) shared by the parts' initial keys
//!         at or below a common cost level, `cost_level_shares`, 015-part-shares.md)
//!         and shrink to their live data
//!     the second phase's decimator over the live vertices and faces only, renumbered
//!     in their original order (the parts' live data + the seam); its queue = the
//!     parts' keys + the seam's edges; run it to the target (one queue)    (decimator.rs)
//!     output ids mapped back to the input's
//! ```
//!
//! A collapse of two non-seam vertices reads and writes only their 1-rings (link
//! condition, face checks, placement, re-keying), and every face of a non-seam vertex
//! lies in its part, so a part's decimator sees exactly what the whole one would. What
//! changes against one queue over the whole mesh is the order: each part stops at its
//! share of the removals instead of at a common cost level, and the seam's edges wait for
//! the second phase. The second phase, over the ~`(1 - PHASE1)` of the removals left,
//! takes them in global cost order again.
//!
//! The split and the part targets depend on the mesh alone and every part runs in
//! sequence inside itself, so the output is the same for any number of threads.

use crate::attribute_parts::WedgeIds;
use crate::corner_lists::CornerLists;
use crate::flags::{ALIVE, BORDER, FROZEN, NEAR, NON_MANIFOLD};
use crate::heap::IndexedHeap;
use crate::quadric::Quadric;
use crate::state::{Decimator, Vert};
use crate::wedges::CornerAttributes;
use crate::{DecimateStats, TargetOnly};
use rayon::prelude::*;
use std::time::Instant;

/// Fewest faces per part: meshes below twice this run in one queue, below four times it
/// in two parts: smaller parts cost a small mesh's accuracy more than they save time
/// (docs/decisions/131-parallel-first-phase.md).
pub(crate) const MIN_PART_FACES: usize = 5_000;
/// Most levels of bisection: at most `2^MAX_DEPTH` parts (four kept every RMS close to one
/// queue's, eight did not: docs/decisions/131-parallel-first-phase.md).
const MAX_DEPTH: u32 = 2;
/// Share of the removals done in the parallel phase (more is a little faster and a little
/// less accurate: docs/decisions/131-parallel-first-phase.md).
const PHASE1: f64 = 0.9;

/// Should [`crate::decimate`] split a mesh of `faces` faces decimated to `target`? (With
/// or without attributes: `attribute_parts.rs` splits and gathers the wedges.)
pub(crate) fn wanted(faces: usize, target: usize) -> bool {
    depth_for(faces) > 0 && faces.saturating_sub(target) as f64 >= 0.05 * faces as f64
}

/// Levels of bisection for a mesh of `faces` faces: the most, up to `MAX_DEPTH`, that
/// leave every part at least `MIN_PART_FACES` (0: one queue).
pub(crate) fn depth_for(faces: usize) -> u32 {
    (1..=MAX_DEPTH).rev().find(|&d| faces >= MIN_PART_FACES << d).unwrap_or(0)
}

/// The seam's vertex ids (ascending) and their whole-mesh records (quadric, region normal,
/// flags).
type SeamRecords<'a> = (&'a [u32], &'a [(Quadric, [f32; 3], u8)]);

/// One part: its faces (ascending ids of the whole mesh), its vertices (ids of the whole
/// mesh, in first-use order) and its decimator over local ids.
struct Part {
    faces: Vec<u32>,
    verts: Vec<u32>,
    d: Decimator,
    /// The part's wedge ids in the whole mesh's (with attributes).
    ids: WedgeIds,
}

/// What a decimated part leaves for the whole mesh.
#[derive(Default)]
struct Outcome {
    /// Live non-seam vertices: id, record, source position, flags.
    verts: Vec<(u32, Vert, [f64; 3], u8)>,
    /// Live faces: ids and corners of the whole mesh.
    faces: Vec<(u32, [u32; 3])>,
    /// Queue entries, in corners of the whole mesh.
    items: Vec<(f32, u32)>,
    stats: DecimateStats,
    collapses: usize,
    /// Part face of each of `faces` (with attributes).
    local_faces: Vec<u32>,
    /// The part's attributes and their whole-mesh ids.
    attr: Option<(Box<CornerAttributes>, WedgeIds)>,
}

/// The vertices whose faces lie in more than one part: a flag per input vertex, their
/// ids (ascending), their whole-mesh records (quadric, region normal, flags) and positions.
struct Seam {
    on: Vec<bool>,
    vertices: Vec<u32>,
    records: Vec<(Quadric, [f32; 3], u8)>,
    pos: Vec<[f64; 3]>,
}

/// The second phase's ids: a live id's new id is its rank among the live ids (a prefix
/// count over a mark per id; u32::MAX: not live).
struct Renumbering {
    vertex: Vec<u32>,
    face: Vec<u32>,
    vertices: usize,
    faces: usize,
}

impl Renumbering {
    fn new(seam_vertices: &[u32], outcomes: &[Outcome], nv: usize, nf: usize) -> Self {
        let mut vertex = vec![u32::MAX; nv];
        let mut face = vec![u32::MAX; nf];
        for &v in seam_vertices {
            vertex[v as usize] = 0;
        }
        for o in outcomes {
            for x in &o.verts {
                vertex[x.0 as usize] = 0;
            }
            for x in &o.faces {
                face[x.0 as usize] = 0;
            }
        }
        let (vertices, faces) = (rank(&mut vertex), rank(&mut face));
        Renumbering { vertex, face, vertices, faces }
    }
}

/// Number the marked ids (not u32::MAX) in order; their count.
fn rank(ids: &mut [u32]) -> usize {
    let mut n = 0u32;
    for id in ids.iter_mut().filter(|id| **id != u32::MAX) {
        *id = n;
        n += 1;
    }
    n as usize
}

/// The second phase's vertex arrays, by new id.
struct Vertices {
    vertex_of: Vec<u32>,
    vert: Vec<Vert>,
    pos: Vec<[f64; 3]>,
    vflags: Vec<u8>,
}

/// The second phase's faces by new id, the parts' queue entries and collapse count, and,
/// with attributes, per live face (part, part face, whole face) for the wedge gather.
struct Faces {
    face_of: Vec<u32>,
    tris: Vec<[u32; 3]>,
    items: Vec<(f32, u32)>,
    collapses: usize,
    face_src: Vec<(u32, u32, u32)>,
}

/// The decimator of the second phase, over the live vertices and faces renumbered in
/// their original order, with the maps back.
pub(crate) struct Compact {
    pub d: Decimator,
    /// `vertex_of[i]`: the input vertex compact vertex `i` is.
    pub vertex_of: Vec<u32>,
    /// `face_of[j]`: the input face compact face `j` is.
    pub face_of: Vec<u32>,
}

impl Compact {
    /// [`Decimator::to_decimated`] in the input's ids, with the input's counts.
    pub fn to_decimated(&self, input_vertices: usize, input_faces: usize) -> crate::Decimated {
        let mut out = self.d.to_decimated();
        for v in &mut out.vertex_birth {
            *v = self.vertex_of[*v as usize];
        }
        for f in &mut out.face_birth {
            *f = self.face_of[*f as usize];
        }
        out.stats.input_vertices = input_vertices;
        out.stats.input_faces = input_faces;
        out
    }
}

impl Decimator {
    /// The parallel first phase on a decimator built with [`crate::init::Init::Lean`];
    /// returns the second phase's decimator, queue built.
    ///
    /// Memory: a part computes its vertex records itself (its non-seam vertices have all
    /// their faces in it), so the whole mesh's records never exist, and its corner lists
    /// only before the parts.
    pub(crate) fn decimate_parts(mut self) -> Compact {
        let t0 = Instant::now();
        let (nv, nf) = (self.pos.len(), self.faces.len());
        let removals = self.live_faces.saturating_sub(self.target);
        let groups = split_faces(&self, depth_for(nf));
        let seam = self.find_seam(&groups);
        self.lists = CornerLists::default();
        let mut parts = self.build_parts(groups, &seam, removals);
        // While the parts run, they hold the positions and faces (the seam keeps its own).
        self.pos = Vec::new();
        self.faces = Vec::new();
        self.queue_parts(&mut parts, removals);
        let t1 = Instant::now();
        self.stats.init_ms += t1.duration_since(t0).as_secs_f64() * 1e3;
        let outcomes: Vec<Outcome> = parts
            .into_par_iter()
            .map(|mut p| {
                p.d.run(&mut TargetOnly);
                p.outcome(&seam.on)
            })
            .collect();
        let mut c = self.second_phase(outcomes, &seam, nv, nf);
        c.d.stats.collapse_ms += t1.elapsed().as_secs_f64() * 1e3;
        c
    }

    /// The seam of the split `groups`: the vertices whose faces lie in more than one
    /// part, with their records and flags from the whole mesh, and their positions.
    fn find_seam(&self, groups: &[Vec<u32>]) -> Seam {
        let nv = self.pos.len();
        let mut part_of = vec![0u8; self.faces.len()];
        for (p, g) in groups.iter().enumerate() {
            for &f in g {
                part_of[f as usize] = p as u8;
            }
        }
        let on: Vec<bool> = (0..nv as u32)
            .into_par_iter()
            .with_min_len(4096)
            .map(|v| {
                let mut parts = self.lists.get(v).iter().map(|&c| part_of[(c / 3) as usize]);
                parts.next().is_some_and(|p0| parts.any(|p| p != p0))
            })
            .collect();
        drop(part_of);
        let vertices: Vec<u32> = (0..nv as u32).filter(|&v| on[v as usize]).collect();
        let records: Vec<(Quadric, [f32; 3], u8)> = vertices
            .par_chunks(1024)
            .flat_map_iter(|vs| {
                let mut half = Vec::new();
                vs.iter()
                    .map(|&v| {
                        let (q, n, flags) =
                            self.vertex_init(v, |f| self.face_plane(self.faces[f]), &mut half);
                        (q, n, flags | self.near_flag(v))
                    })
                    .collect::<Vec<_>>()
            })
            .collect();
        let pos = vertices.iter().map(|&v| self.pos[v as usize]).collect();
        Seam { on, vertices, records, pos }
    }

    /// A decimator per face group, in parallel, each targeting its share of `PHASE1` of
    /// the `removals` (by face count).
    fn build_parts(&self, groups: Vec<Vec<u32>>, seam: &Seam, removals: usize) -> Vec<Part> {
        let live = self.live_faces;
        groups
            .into_par_iter()
            .map(|faces| {
                let share = (PHASE1 * removals as f64 * faces.len() as f64 / live as f64) as usize;
                let target = faces.len().saturating_sub(share).max(1);
                self.part(faces, &seam.on, (&seam.vertices, &seam.records), target)
            })
            .collect()
    }

    /// The parts' queues; with attributes, their targets from the shares of a common cost
    /// level (`cost_level_shares`) instead of the face counts.
    fn queue_parts(&self, parts: &mut [Part], removals: usize) {
        parts.par_iter_mut().for_each(|p| p.d.rebuild_queue());
        if self.attr.is_some() {
            let shares = cost_level_shares(parts, (PHASE1 * removals as f64) as usize);
            for (p, share) in parts.iter_mut().zip(shares) {
                p.d.target = p.faces.len().saturating_sub(share).max(1);
            }
        }
    }

    /// The second phase runs on the live data alone, renumbered in the original order (so
    /// every comparison of ids, and the queue's tie-break by corner, is unchanged): five
    /// times fewer vertex records than the whole mesh's, in cache-friendlier arrays. Its
    /// queue: the parts' entries and the seam's edges.
    fn second_phase(&mut self, mut outcomes: Vec<Outcome>, seam: &Seam, nv: usize, nf: usize) -> Compact {
        let ids = Renumbering::new(&seam.vertices, &outcomes, nv, nf);
        let verts = self.gather_vertices(&ids, seam, &outcomes);
        let mut faces = self.gather_faces(&ids, &mut outcomes);
        let attr = self.attr.take().map(|whole| {
            let parts: Vec<(&CornerAttributes, &WedgeIds)> =
                outcomes.iter().filter_map(|o| o.attr.as_ref().map(|(a, ids)| (&**a, ids))).collect();
            Box::new(CornerAttributes::gather(&whole, &parts, &faces.face_src))
        });
        drop(outcomes);
        let n = ids.vertices;
        let lists = CornerLists::build(&faces.tris, n);
        let mut c = Decimator::assemble(
            self.opts.clone(),
            self.target,
            verts.pos,
            faces.tris,
            lists,
            self.center,
            self.scale,
        );
        c.vert = verts.vert;
        c.vflags = verts.vflags;
        c.zero_area_faces = self.zero_area_faces;
        c.source_flips = self.source_flips.clone();
        c.live_vertices = n;
        c.attr = attr;
        c.cos_max_turn = c.opts.cos_max_turn(c.attr.is_some());
        c.init_kinds();
        c.collapses = faces.collapses;
        c.stats = DecimateStats {
            frozen_vertices: c.vflags.iter().filter(|&&f| f & FROZEN != 0).count(),
            non_manifold_vertices: c.vflags.iter().filter(|&&f| f & NON_MANIFOLD != 0).count(),
            ..self.stats.clone()
        };
        c.queue_second_phase(&mut faces.items, &ids, seam, &verts.vertex_of);
        c.heap = IndexedHeap::from_items(3 * c.faces.len(), faces.items);
        c.collapses_at_build = c.collapses;
        Compact { d: c, vertex_of: verts.vertex_of, face_of: faces.face_of }
    }

    /// The second phase's vertex arrays: the seam's and the parts' live vertices, each
    /// written straight to its new id (no sort).
    fn gather_vertices(&self, ids: &Renumbering, seam: &Seam, outcomes: &[Outcome]) -> Vertices {
        let n = ids.vertices;
        let mut vertex_of = vec![0u32; n];
        let mut vert = vec![Vert::default(); n];
        let mut pos = vec![[0.0f64; 3]; n];
        let mut vflags = vec![0u8; n];
        let mut put = |v: u32, r: Vert, p: [f64; 3], flags: u8| {
            let i = ids.vertex[v as usize] as usize;
            (vertex_of[i], vert[i], pos[i], vflags[i]) = (v, r, p, flags);
        };
        for ((&v, &(q, n, flags)), &p) in seam.vertices.iter().zip(&seam.records).zip(&seam.pos) {
            put(v, Vert { lp: self.local(p), q, n }, p, flags);
        }
        for o in outcomes {
            for &(v, r, p, flags) in &o.verts {
                put(v, r, p, flags);
            }
        }
        Vertices { vertex_of, vert, pos, vflags }
    }

    /// The second phase's faces in their new ids, the parts' queue entries (taken from
    /// `outcomes`) and collapse counts; the parts' statistics merged into this one's.
    fn gather_faces(&mut self, ids: &Renumbering, outcomes: &mut [Outcome]) -> Faces {
        let live_faces = ids.faces;
        let mut face_of = vec![0u32; live_faces];
        let mut tris = vec![[0u32; 3]; live_faces];
        let mut items = Vec::with_capacity(outcomes.iter().map(|o| o.items.len()).sum());
        let mut collapses = 0;
        let mut face_src = vec![(0u32, 0u32, 0u32); if self.attr.is_some() { live_faces } else { 0 }];
        for (p, o) in outcomes.iter_mut().enumerate() {
            for (i, &(f, t)) in o.faces.iter().enumerate() {
                let j = ids.face[f as usize] as usize;
                face_of[j] = f;
                tris[j] = t.map(|v| ids.vertex[v as usize]);
                if let Some(&lf) = o.local_faces.get(i) {
                    face_src[j] = (p as u32, lf, f);
                }
            }
            items.append(&mut o.items);
            self.merge_stats(&o.stats);
            collapses += o.collapses;
        }
        Faces { face_of, tris, items, collapses, face_src }
    }

    /// The parts' queue entries `items` moved to the new corners, and the edges at the
    /// seam added (an edge between two seam vertices once).
    fn queue_second_phase(
        &self,
        items: &mut Vec<(f32, u32)>,
        ids: &Renumbering,
        seam: &Seam,
        vertex_of: &[u32],
    ) {
        for it in items.iter_mut() {
            it.1 = 3 * ids.face[(it.1 / 3) as usize] + it.1 % 3;
        }
        let seam_new: Vec<u32> = seam.vertices.iter().map(|&v| ids.vertex[v as usize]).collect();
        let on_seam = |w: u32| seam.on[vertex_of[w as usize] as usize];
        let chunks: Vec<Vec<(f32, u32)>> = seam_new
            .par_chunks(1024)
            .map(|vs| {
                let (mut half, mut out) = (Vec::new(), Vec::new());
                for &v in vs {
                    self.vertex_edges(v, &mut half, &mut out, |w| !on_seam(w) || w > v);
                }
                out
            })
            .collect();
        items.extend(chunks.into_iter().flatten());
    }

    /// Add a part's counts to this decimator's statistics.
    fn merge_stats(&mut self, t: &DecimateStats) {
        let s = &mut self.stats;
        s.max_error = s.max_error.max(t.max_error);
        s.large_collapses += t.large_collapses;
        s.pops += t.pops;
        s.rekeys += t.rekeys;
        s.rescans += t.rescans;
        let (r, q) = (&mut s.rejections, &t.rejections);
        r.frozen += q.frozen;
        r.link += q.link;
        r.normal_turn += q.normal_turn;
        r.fold += q.fold;
        r.source_flip += q.source_flip;
        r.quality += q.quality;
        r.seam += q.seam;
        r.uv_flip += q.uv_flip;
        r.skin += q.skin;
        r.small_part += q.small_part;
    }

    /// The decimator of one part, queue not built: `faces` (ids of the whole mesh) in this
    /// decimator's frame, its vertex records and flags computed over the part (exact for the
    /// non-seam vertices); `seam` vertices are marked non-manifold, so nothing touches them.
    fn part(&self, faces: Vec<u32>, seam: &[bool], seam_records: SeamRecords, target: usize) -> Part {
        let mut local = vec![u32::MAX; self.pos.len()];
        let mut verts = Vec::new();
        let mut tris = Vec::with_capacity(faces.len());
        for &f in &faces {
            tris.push(self.faces[f as usize].map(|v| {
                let l = &mut local[v as usize];
                if *l == u32::MAX {
                    *l = verts.len() as u32;
                    verts.push(v);
                }
                *l
            }));
        }
        drop(local);
        let n = verts.len();
        let lists = CornerLists::build(&tris, n);
        let pos: Vec<[f64; 3]> = verts.iter().map(|&v| self.pos[v as usize]).collect();
        let opts = crate::DecimateOptions { record_collapses: false, ..self.opts.clone() };
        let mut d = Decimator::assemble(opts, target, pos, tris, lists, self.center, self.scale);
        d.vert =
            d.pos.iter().map(|&p| Vert { lp: self.local(p), q: Quadric::default(), n: [0.0; 3] }).collect();
        d.zero_area_faces = self.zero_area_faces;
        d.source_flips = self.source_flips.clone();
        d.live_vertices = n;
        // Face planes on the fly (each is computed by its three vertices): a table would
        // add 48 bytes per face to the peak memory, for ~1 % of the time.
        let mut half = Vec::new();
        for l in 0..n {
            if seam[verts[l] as usize] {
                // Never moved here; its region normal and border flag from the whole mesh,
                // for the fold test (`face_check.rs`) of the faces around it.
                let (ids, records) = seam_records;
                let (_, n, flags) = records[ids.binary_search(&verts[l]).expect("a seam vertex")];
                d.vert[l].n = n;
                d.vflags[l] = ALIVE | NON_MANIFOLD | (flags & (BORDER | NEAR));
            } else {
                let this = &d;
                let (q, n, flags) = this.vertex_init(l as u32, |f| this.face_plane(this.faces[f]), &mut half);
                d.vert[l].q = q;
                d.vert[l].n = n;
                d.vflags[l] = flags | self.near_flag(verts[l]);
            }
        }
        let mut ids = WedgeIds::default();
        if let Some(a) = &self.attr {
            let (pa, wid) = a.split(&faces);
            d.attr = Some(Box::new(pa));
            d.cos_max_turn = d.opts.cos_max_turn(true);
            d.init_kinds();
            ids = wid;
        }
        Part { faces, verts, d, ids }
    }
}

impl Part {
    /// The live data of a decimated part, in ids of the whole mesh; frees the rest.
    fn outcome(self, seam: &[bool]) -> Outcome {
        let Part { faces, verts, mut d, ids } = self;
        let items = d.heap.entries().map(|(key, c)| (key, 3 * faces[(c / 3) as usize] + c % 3)).collect();
        let mut o = Outcome {
            verts: Vec::with_capacity(d.live_vertices),
            faces: Vec::with_capacity(d.live_faces),
            items,
            stats: d.stats.clone(),
            collapses: d.collapses,
            local_faces: Vec::new(),
            attr: None,
        };
        for (l, &v) in verts.iter().enumerate() {
            if !seam[v as usize] && d.vflags[l] & ALIVE != 0 {
                o.verts.push((v, d.vert[l], d.pos[l], d.vflags[l]));
            }
        }
        for (l, &f) in faces.iter().enumerate() {
            if d.face_alive[l] {
                o.faces.push((f, d.faces[l].map(|v| verts[v as usize])));
                if d.attr.is_some() {
                    o.local_faces.push(l as u32);
                }
            }
        }
        o.attr = d.attr.take().map(|a| (a, ids));
        o
    }
}

/// Split the faces of `d` in `2^depth` groups of (nearly) equal size by recursive median
/// bisection of their centroids, level `k` along the `k`-th longest axis of the
/// centroids' box (ties by face id, so the split is a function of the mesh). Each group
/// is sorted.
fn split_faces(d: &Decimator, depth: u32) -> Vec<Vec<u32>> {
    let pos = &d.pos;
    // Three times the centroid, in f32: enough to order faces for a split.
    let c: Vec<[f32; 3]> = d
        .faces
        .par_iter()
        .with_min_len(4096)
        .map(|t| {
            let s = |k: usize| pos[t[0] as usize][k] + pos[t[1] as usize][k] + pos[t[2] as usize][k];
            [s(0) as f32, s(1) as f32, s(2) as f32]
        })
        .collect();
    let (lo, hi) = c.iter().fold(([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]), |(lo, hi), x| {
        (std::array::from_fn(|k| lo[k].min(x[k])), std::array::from_fn(|k| hi[k].max(x[k])))
    });
    let mut axes = [0usize, 1, 2];
    axes.sort_by(|&a, &b| (hi[b] - lo[b]).total_cmp(&(hi[a] - lo[a])).then(a.cmp(&b)));
    let mut out = Vec::with_capacity(1 << depth);
    let live = (0..d.faces.len() as u32).filter(|&f| d.face_alive[f as usize]).collect();
    bisect(live, &c, &axes, depth, &mut out);
    out
}

/// `(order-preserving bits of x, id)` as one integer: sorting these sorts by `x`, ties by id.
#[inline]
fn sort_key(x: f32, id: u32) -> u64 {
    let b = (x + 0.0).to_bits();
    let o = if b & 0x8000_0000 != 0 { !b } else { b | 0x8000_0000 };
    ((o as u64) << 32) | id as u64
}

/// Split `ids` (ascending) at the median of their keys along `axes[0]` and recurse; the
/// halves are filtered in order, so every group comes out ascending without a sort.
fn bisect(ids: Vec<u32>, c: &[[f32; 3]], axes: &[usize; 3], depth: u32, out: &mut Vec<Vec<u32>>) {
    if depth == 0 || ids.len() < 2 {
        out.push(ids);
        return;
    }
    let axis = axes[0];
    let key = |f: u32| sort_key(c[f as usize][axis], f);
    let mut keys: Vec<u64> = ids.par_iter().with_min_len(4096).map(|&f| key(f)).collect();
    let mid = keys.len() / 2;
    let median = *keys.select_nth_unstable(mid).1;
    drop(keys);
    let side = |below: bool| -> Vec<u32> {
        ids.par_iter().with_min_len(4096).copied().filter(|&f| (key(f) < median) == below).collect()
    };
    let (left, right) = rayon::join(|| side(true), || side(false));
    drop(ids);
    let next = [axes[1], axes[2], axes[0]];
    let (mut a, mut b) = (Vec::new(), Vec::new());
    rayon::join(|| bisect(left, c, &next, depth - 1, &mut a), || bisect(right, c, &next, depth - 1, &mut b));
    out.extend(a);
    out.extend(b);
}

/// Phase-1 removals per part for a common cost level rather than a common fraction: the
/// parts' initial queue keys are pooled, the level is the key at the quantile of the
/// removals among the live faces, and each part gets the removals in proportion to its
/// keys at or below that level (at most 90 % of its faces). Meshes whose detail is uneven
/// (a body with dense hands and head, an asset with a few dense parts) otherwise make the
/// sparse parts take costly collapses while the dense ones stop early.
fn cost_level_shares(parts: &[Part], removals: usize) -> Vec<usize> {
    let mut keys: Vec<f32> = parts.iter().flat_map(|p| p.d.heap.entries().map(|e| e.0)).collect();
    let live: usize = parts.iter().map(|p| p.faces.len()).sum();
    if keys.is_empty() || live == 0 {
        return vec![0; parts.len()];
    }
    let k = ((removals as f64 / live as f64) * keys.len() as f64) as usize;
    let k = k.min(keys.len() - 1);
    let level = *keys.select_nth_unstable_by(k, f32::total_cmp).1;
    let below: Vec<usize> =
        parts.iter().map(|p| p.d.heap.entries().filter(|e| e.0.total_cmp(&level).is_le()).count()).collect();
    let total = below.iter().sum::<usize>().max(1);
    parts
        .iter()
        .zip(&below)
        .map(|(p, &b)| ((removals as f64 * b as f64 / total as f64) as usize).min(p.faces.len() * 9 / 10))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_is_balanced_and_covers_every_face() {
        let pos: Vec<[f64; 3]> = (0..100).map(|i| [i as f64, (i % 7) as f64, 0.0]).collect();
        let faces: Vec<[u32; 3]> = (0..98).map(|i| [i, i + 1, i + 2]).collect();
        let d = Decimator::new(&sidm_mesh::Mesh::new(pos, faces), &Default::default()).unwrap();
        let groups = split_faces(&d, 2);
        assert_eq!(groups.len(), 4);
        let mut all: Vec<u32> = groups.iter().flatten().copied().collect();
        all.sort_unstable();
        assert_eq!(all, (0..98).collect::<Vec<_>>());
        assert!(groups.iter().all(|g| g.len() == 24 || g.len() == 25));
        // Along x first: the first two groups hold the smaller half of the centroids.
        assert!(groups[0].iter().chain(&groups[1]).all(|&f| f < 49));
    }

    #[test]
    fn parts_hold_at_least_min_part_faces() {
        assert_eq!(depth_for(0), 0);
        assert_eq!(depth_for(2 * MIN_PART_FACES - 1), 0);
        assert_eq!(depth_for(2 * MIN_PART_FACES), 1);
        assert_eq!(depth_for(12_946), 1);
        assert_eq!(depth_for(4 * MIN_PART_FACES - 1), 1);
        assert_eq!(depth_for(4 * MIN_PART_FACES), 2);
        assert_eq!(depth_for(871_414), MAX_DEPTH);
        assert!(!wanted(9_999, 100));
        assert!(wanted(12_946, 1_295));
        assert!(!wanted(12_946, 12_500));
    }
}

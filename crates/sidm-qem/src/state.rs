//! The decimator's state: the mesh being decimated (positions, corner table, vertex flags),
//! the per-vertex hot data, the queue, and what rides along (attributes, the source-flip
//! guard, the prunable parts, dirty tracking, records, statistics); its read-only queries
//! and the compacted result. The passes (`init.rs`, `link_condition.rs`, `face_check.rs`,
//! `seams.rs`, `prune.rs`, `partition.rs`, `census.rs`) and the collapse loop
//! (`decimator.rs`) add methods to [`Decimator`]; this module imports none of them.

use crate::corner_lists::CornerLists;
use crate::flags::{ALIVE, FROZEN, NEAR, NONE, NON_MANIFOLD};
use crate::heap::IndexedHeap;
use crate::prunable::Prune;
use crate::quadric::Quadric;
use crate::record::CollapseRecord;
use crate::source_flips::SourceFlips;
use crate::wedges::CornerAttributes;
use crate::{DecimateOptions, DecimateStats, QemError};
use sidm_mesh::Mesh;

/// The decimator's whole state. `Clone` is a snapshot: a clone plus
/// [`Decimator::replay`] of the records taken after it reproduces the state exactly.
#[derive(Debug, Clone)]
pub struct Decimator {
    pub(crate) opts: DecimateOptions,
    pub(crate) target: usize,
    /// Positions in source units, by original index.
    pub(crate) pos: Vec<[f64; 3]>,
    /// Local frame of the quadrics: `(p - center) * inv_scale` (diagonal 1).
    pub(crate) center: [f64; 3],
    pub(crate) scale: f64,
    pub(crate) inv_scale: f64,
    /// Per vertex, by original index: the quadric and the local position (hot data).
    pub(crate) vert: Vec<Vert>,
    pub(crate) vflags: Vec<u8>,
    pub(crate) faces: Vec<[u32; 3]>,
    pub(crate) face_alive: Vec<bool>,
    pub(crate) lists: CornerLists,
    pub(crate) live_faces: usize,
    /// False when the input has no zero-area face (SPEC §1) and `min_quality > 0` keeps
    /// collapses from making new ones: the degenerate-first checks are then skipped.
    pub(crate) zero_area_faces: bool,
    pub(crate) live_vertices: usize,
    pub(crate) heap: IndexedHeap,
    pub(crate) cos_max_turn: f64,
    // Scratch (reused, never reallocated in steady state).
    pub(crate) ring: Vec<u32>,
    pub(crate) pairs: Vec<(u32, u32, bool)>,
    // Dirty tracking for checkpoints.
    pub(crate) track_dirty: bool,
    pub(crate) dirty_flag: Vec<bool>,
    pub(crate) dirty: Vec<u32>,
    pub(crate) records: Vec<CollapseRecord>,
    pub(crate) collapses: usize,
    pub(crate) collapses_at_build: usize,
    pub(crate) stats: DecimateStats,
    /// Wedges, attribute quadrics and materials (`wedges.rs`); None for a mesh without
    /// attributes, which then runs exactly the geometry-only path.
    pub(crate) attr: Option<Box<CornerAttributes>>,
    /// The source near its borders (`DecimateOptions::source_flip_guard`), shared by the
    /// parts and the snapshots.
    pub(crate) source_flips: Option<std::sync::Arc<SourceFlips>>,
    /// The parts that `DecimateOptions::prune_error` lets go whole (`prune.rs`).
    pub(crate) prune: Option<Box<Prune>>,
}

/// The hot per-vertex data of the collapse loop, two whole cache lines (124 of 128 bytes:
/// 14 f64 and 3 f32; one more f64 would make it three): the local position
/// (`Decimator::local` of the source one: what the placement and the face checks read),
/// the quadric (what the placement and the re-keying read) and the region normal (the
/// face checks' fold test at borders).
#[derive(Debug, Clone, Copy, Default)]
#[repr(C, align(64))]
pub(crate) struct Vert {
    pub lp: [f64; 3],
    pub q: Quadric,
    /// Σ area · unit normal (local frame) of the source faces around the source vertices
    /// merged into this one: which way the source this vertex stands for faces. Summed
    /// through the collapses like the quadric. f32: only its sign against a face normal is
    /// used, and it keeps the record in two cache lines.
    pub n: [f32; 3],
}
const _: () = assert!(std::mem::size_of::<Vert>() == 128, "Vert must stay two cache lines");

/// The compacted result of a decimation.
#[derive(Debug, Clone, PartialEq)]
pub struct Decimated {
    /// Live vertices in increasing original index, live faces in original order.
    pub mesh: Mesh,
    /// `vertex_birth[i]`: the input vertex output vertex `i` is (it may have moved).
    pub vertex_birth: Vec<u32>,
    /// `face_birth[j]`: the input face output face `j` is (relabelled, never re-created).
    pub face_birth: Vec<u32>,
    pub stats: DecimateStats,
}

impl Decimator {
    /// Change the face target (e.g. to continue a run further). Same rules as
    /// `DecimateOptions::target_faces`.
    pub fn set_target(&mut self, target_faces: usize) -> Result<(), QemError> {
        if target_faces == 0 {
            return Err(QemError::ZeroTarget);
        }
        self.target = target_faces;
        self.stats.target_faces = target_faces;
        Ok(())
    }

    /// NEAR when source vertex `v` is near a border of the source (ids of the input).
    pub(crate) fn near_flag(&self, v: u32) -> u8 {
        match &self.source_flips {
            Some(sf) if sf.guarded(v) => NEAR,
            _ => 0,
        }
    }

    /// Collapses recorded so far (empty unless `record_collapses`).
    pub fn records(&self) -> &[CollapseRecord] {
        &self.records
    }

    pub fn stats(&self) -> &DecimateStats {
        &self.stats
    }

    pub fn options(&self) -> &DecimateOptions {
        &self.opts
    }

    pub fn target(&self) -> usize {
        self.target
    }

    /// Positions by original vertex index, source units.
    pub fn positions(&self) -> &[[f64; 3]] {
        &self.pos
    }

    pub fn is_alive(&self, v: u32) -> bool {
        self.vflags[v as usize] & ALIVE != 0
    }

    /// Faces by original index (check [`Self::face_alive`]).
    pub fn faces(&self) -> &[[u32; 3]] {
        &self.faces
    }

    pub fn face_alive(&self, f: u32) -> bool {
        self.face_alive[f as usize]
    }

    pub fn live_faces(&self) -> impl Iterator<Item = [u32; 3]> + '_ {
        self.faces.iter().zip(&self.face_alive).filter(|(_, &a)| a).map(|(f, _)| *f)
    }

    pub fn face_count(&self) -> usize {
        self.live_faces
    }

    pub fn vertex_count(&self) -> usize {
        self.live_vertices
    }

    /// Live faces around `v` (its 1-ring), in list order.
    pub fn vertex_faces(&self, v: u32) -> impl Iterator<Item = u32> + '_ {
        self.lists.get(v).iter().map(|&c| c / 3)
    }

    /// Vertices changed since the last checkpoint (sorted at checkpoints).
    pub fn dirty(&self) -> &[u32] {
        &self.dirty
    }

    /// Start (or keep) tracking dirty vertices and forget the current set.
    pub fn reset_dirty(&mut self) {
        self.track_dirty = true;
        self.clear_dirty();
    }

    pub fn collapses(&self) -> usize {
        self.collapses
    }

    /// Bytes held by the decimator's arrays (capacity, not counting the input mesh).
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        let nv = self.pos.capacity();
        nv * (size_of::<[f64; 3]>() + size_of::<Vert>() + 1 + 1)
            + self.faces.capacity() * (size_of::<[u32; 3]>() + 1)
            + self.lists.bytes()
            + self.heap.heap_bytes()
            + self.dirty.capacity() * 4
            + self.records.capacity() * size_of::<CollapseRecord>()
            + self.attr.as_ref().map_or(0, |a| a.bytes())
    }

    /// The compacted mesh with its birth maps, and its UV / normal wedges (only the used
    /// values, in first-use order, normals renormalised) and materials when the input had
    /// them.
    pub fn to_decimated(&self) -> Decimated {
        let mut remap = vec![NONE; self.pos.len()];
        let mut positions = Vec::with_capacity(self.live_vertices);
        let mut vertex_birth = Vec::with_capacity(self.live_vertices);
        for (v, p) in self.pos.iter().enumerate() {
            if self.vflags[v] & ALIVE != 0 {
                remap[v] = positions.len() as u32;
                positions.push(*p);
                vertex_birth.push(v as u32);
            }
        }
        let mut faces = Vec::with_capacity(self.live_faces);
        let mut face_birth = Vec::with_capacity(self.live_faces);
        for (f, t) in self.faces.iter().enumerate() {
            if self.face_alive[f] {
                faces.push(t.map(|v| remap[v as usize]));
                face_birth.push(f as u32);
            }
        }
        let mut stats = self.stats.clone();
        stats.output_faces = faces.len();
        stats.output_vertices = positions.len();
        let mut mesh = Mesh::new(positions, faces);
        if let Some(a) = &self.attr {
            a.write_to(&mut mesh, &face_birth);
        }
        Decimated { mesh, vertex_birth, face_birth, stats }
    }

    /// The compacted mesh (see [`Self::to_decimated`] for the birth maps).
    pub fn to_mesh(&self) -> Mesh {
        self.to_decimated().mesh
    }

    pub(crate) fn clear_dirty(&mut self) {
        for &v in &self.dirty {
            self.dirty_flag[v as usize] = false;
        }
        self.dirty.clear();
    }

    #[inline]
    pub(crate) fn touch(&mut self, v: u32) {
        if self.track_dirty && !self.dirty_flag[v as usize] {
            self.dirty_flag[v as usize] = true;
            self.dirty.push(v);
        }
    }

    #[inline]
    pub(crate) fn local(&self, p: [f64; 3]) -> [f64; 3] {
        let s = self.inv_scale;
        [(p[0] - self.center[0]) * s, (p[1] - self.center[1]) * s, (p[2] - self.center[2]) * s]
    }

    #[inline]
    pub(crate) fn to_source(&self, x: [f64; 3]) -> [f64; 3] {
        let s = self.scale;
        [x[0] * s + self.center[0], x[1] * s + self.center[1], x[2] * s + self.center[2]]
    }

    /// Is the face of half-edge `corner` zero-area (SPEC §1's test, on the local positions
    /// the quadrics already pulled into cache)? Such edges go first (priority 0), so
    /// degenerate faces are removed by collapses early.
    #[inline]
    pub(crate) fn corner_face_is_zero_area(&self, corner: u32) -> bool {
        if !self.zero_area_faces {
            return false;
        }
        let t = self.faces[(corner / 3) as usize];
        let p = |k: usize| self.vert[t[k] as usize].lp;
        sidm_mesh::is_zero_area(p(0), p(1), p(2))
    }

    /// Does a face on the edge `u`–`v` have zero area?
    pub(crate) fn edge_on_zero_area_face(&self, u: u32, v: u32) -> bool {
        self.zero_area_faces
            && self
                .lists
                .get(u)
                .iter()
                .any(|&c| self.faces[(c / 3) as usize].contains(&v) && self.corner_face_is_zero_area(c))
    }

    /// May `u`–`v` ever be collapsed? (No non-manifold endpoint, not both frozen.)
    #[inline]
    pub(crate) fn eligible(&self, u: u32, v: u32) -> bool {
        let (fu, fv) = (self.vflags[u as usize], self.vflags[v as usize]);
        (fu | fv) & NON_MANIFOLD == 0 && (fu & fv) & FROZEN == 0
    }
}

//! The collapse loop (Garland & Heckbert 1997 with the topology and quality guarantees of
//! Hoppe 1993 / Dey et al. 1999 and MeshLab's quality penalty):
//!
//! ```text
//! init:  quadrics per vertex (faces area-weighted + border-edge planes)   [rayon]
//!        for every eligible edge: key = E(optimal placement)              [rayon]
//!        heapify keys (a lower bound of the true priority)
//! loop:
//!     if live faces <= target: stop (TargetReached)
//!     pop (key, edge); none left: rescan once if anything collapsed since the last
//!                                 build, else stop (NoValidCollapse)
//!     check link condition, place, check normal turn and quality      -> reject: count
//!     (with attributes: seam rules choose the placement, UV flips rejected; seams.rs)
//!     priority = (E + 1e-15·|e|²) / min(1, q_min / quality_threshold)
//!                (0 for an edge of a zero-area face: degenerate faces go first)
//!     if priority > key: re-key and continue     (lazy: keys are lower bounds)
//!     collapse: relabel the removed vertex's faces, drop the 1–2 edge faces,
//!               (relabel its corners' wedges, merge wedge values and quadrics),
//!               splice vertex→face lists, merge quadrics
//!     re-key every edge of the kept vertex; dirty-mark its 1-ring
//!     stop rule: after_collapse, at_checkpoint
//! ```
//!
//! The loop is bound by memory latency (every pop lands somewhere else in the mesh), so it
//! is software-pipelined: the next pop is, in ~98 % of the iterations, the entry on top of
//! the queue right after this pop. Its neighbourhood is fetched in stages interleaved
//! with the current pop's work, each stage reading what the previous one fetched:
//!
//! ```text
//! after pop:            n = top;  prefetch face(n)                       (stage 1)
//! evaluate, after link: read face(n): prefetch its endpoints' position,
//!                       quadric, flags, list header                     (stage 2)
//! collapse start:       read list headers: prefetch the corner lists    (stage 3)
//!                       (and the 1-ring quadrics and queue slots the re-keying reads)
//! after the dead faces: read the lists: prefetch their faces            (stage 4)
//! before re-keying:     read those faces: prefetch the 1-ring positions (stage 5)
//! ```
//!
//! Prefetches are hints: they change no result (the output is byte-identical with and
//! without them). The hot per-vertex data (local position + quadric) is one 128-byte
//! [`Vert`], so a ring vertex costs two adjacent lines instead of three scattered ones (the
//! source-unit positions stay in `pos`, for the API and the output). What the prefetch
//! saves, and what was tried and dropped (a Morton vertex order, lazy re-keying, an 8-ary
//! heap, a ridge-regularised placement), is in docs/decisions/130-collapse-loop.md.
//!
//! Connectivity is a corner table with vertex→corner lists in one arena
//! (`corner_lists.rs`): corner `c = 3f + k` is slot `k` of face `f`. Face ids are stable, so a corner id names a half-edge
//! (`faces[f][k] -> faces[f][k+1]`) for the whole run, and the queue is keyed by the
//! smallest corner of an edge. Nothing is allocated per collapse.
//!
//! ```text
//!          vl                 collapse u <- v: faces fl = (u, v, vl) and fr = (v, u, vr)
//!         /  \                die, every other face of v is relabelled to u,
//!       fl    \               the edges v-vl / v-vr merge into u-vl / u-vr.
//!       /      \
//!      u ------ v
//!       \      /
//!       fr    /
//!         \  /
//!          vr
//! ```

use crate::candidate::{Candidate, Reject};
use crate::cost::{dist2, queue_key, rms_error, LARGE_COLLAPSE, LENGTH_TERM};
use crate::flags::{pinned, ALIVE, BORDER, NEAR, NONE};
use crate::placement::{place, Pinned};
use crate::prefetch::{prefetch, prefetch_ptr};
use crate::prunable::Prune;
use crate::record::CollapseRecord;
use crate::state::Decimator;
use crate::stop_rule::{CollapseEvent, Control, StateView, StopRule};
use crate::wedges::CornerAttributes;
use crate::{DecimateStats, QemError, StopReason};
use std::time::Instant;

/// Rescans of a dry queue before giving up (each one must have been preceded by progress).
const MAX_RESCANS: usize = 16;

impl Decimator {
    /// Run collapses until the face target, the stop rule or the guarantees stop it.
    /// Can be called again (e.g. after lowering the target) and continues from where it
    /// stopped. Checkpoints fall every `checkpoint_every` faces from the face count at the
    /// call ([`Decimator::run_scheduled`] keeps an earlier call's schedule).
    pub fn run(&mut self, rule: &mut dyn StopRule) -> &DecimateStats {
        self.run_scheduled(rule, self.live_faces)
    }

    /// [`Decimator::run`] with checkpoints at `origin - k * checkpoint_every` faces (the
    /// next one below the current count first): a run stopped at a checkpoint and called
    /// again with the same origin sees the checkpoints one uninterrupted run would.
    pub fn run_scheduled(&mut self, rule: &mut dyn StopRule, origin: usize) -> &DecimateStats {
        let t0 = Instant::now();
        let every = rule.checkpoint_every().map(|n| n.max(1));
        if every.is_some() {
            self.track_dirty = true;
        }
        let mut next_checkpoint = every.map(|n| below(origin.saturating_sub(n), n, self.live_faces));
        let reason = loop {
            if self.live_faces <= self.target {
                break self.target_reason();
            }
            let Some((key, corner)) = self.heap.pop() else {
                if self.refill_queue() {
                    continue;
                }
                break StopReason::NoValidCollapse;
            };
            self.stats.pops += 1;
            let next = self.prefetch_next_pop();
            let Some(cand) = self.accept_pop(key, corner, next) else {
                continue;
            };
            let event = self.apply(cand, next);
            if rule.after_collapse(&event) == Control::Stop {
                break StopReason::RuleStopped;
            }
            if let (Some(n), Some(at)) = (every, next_checkpoint.as_mut()) {
                if self.live_faces <= *at && self.checkpoint(rule, at, n) == Control::Stop {
                    break StopReason::RuleStopped;
                }
            }
        };
        self.finish_run(reason, t0)
    }

    /// Why a run that reached its target stopped (the target may have been above the input).
    fn target_reason(&self) -> StopReason {
        if self.collapses == 0 && self.target >= self.stats.input_faces {
            StopReason::TargetAboveInput
        } else {
            StopReason::TargetReached
        }
    }

    /// Out of collapses above the target: prune the next part, if any, else rebuild the
    /// queue if anything collapsed since the last build (at most `MAX_RESCANS` times).
    /// False when neither is left.
    fn refill_queue(&mut self) -> bool {
        if self.prune_next().is_some() {
            return true;
        }
        if self.collapses > self.collapses_at_build && self.stats.rescans < MAX_RESCANS {
            self.stats.rescans += 1;
            self.rebuild_queue();
            return true;
        }
        false
    }

    /// Software pipeline: the next pop is usually today's second-best entry, now the top;
    /// its neighbourhood is cold, so fetching starts here (stage 1: its face, and its
    /// corners' wedge ids with attributes).
    #[inline(always)]
    fn prefetch_next_pop(&self) -> Option<u32> {
        let next = self.heap.peek().map(|(_, c)| c);
        if let Some(n) = next {
            prefetch(&self.faces[(n / 3) as usize]);
            if let Some(a) = self.attr.as_deref() {
                a.prefetch_face_wedges(n / 3);
            }
        }
        next
    }

    /// The popped entry (`key`, `corner`) as the collapse to make now, or None: rejected
    /// (counted), re-keyed (its key was a lower bound of a higher priority), held back or
    /// deferred by the pruning, or refused by the source-flip guard.
    #[inline(always)]
    fn accept_pop(&mut self, key: f32, corner: u32, next: Option<u32>) -> Option<Candidate> {
        let cand = match self.evaluate(corner, next) {
            Ok(c) => c,
            Err(r) => {
                self.stats.rejections.count(r);
                return None;
            }
        };
        // Compare in the queue's f32 domain, so a re-keyed entry pops as equal next time.
        if queue_key(cand.priority) > key {
            self.stats.rekeys += 1;
            self.heap.set(corner, queue_key(cand.priority));
            return None;
        }
        if self.prune.is_some() && self.prune_defers(key, corner, &cand) {
            return None;
        }
        // The source-flip guard last: a BVH query per face, asked only of a collapse
        // that would be made now.
        if self.source_flipped(cand.kept, cand.removed, cand.position) {
            self.stats.rejections.source_flip += 1;
            return None;
        }
        Some(cand)
    }

    /// A part whose removal costs no more than `cand` goes first (and `corner` back into
    /// the queue at `key` if its face survived), and a small part keeps its shape until it
    /// can go whole (`prune.rs`): true when `cand` must wait.
    fn prune_defers(&mut self, key: f32, corner: u32, cand: &Candidate) -> bool {
        if let Some(pr) = self.prune.as_deref() {
            if pr.breaks_shape(cand.kept, cand.error) {
                self.stats.rejections.small_part += 1;
                return true;
            }
        }
        if self.prune.as_deref().and_then(Prune::next_error).is_some_and(|e| e <= cand.error) {
            self.prune_next();
            if self.face_alive[(corner / 3) as usize] {
                self.heap.set(corner, key);
            }
            return true;
        }
        false
    }

    /// Make the collapse `cand` (fetching the neighbourhood of `next` on the way) and count
    /// its error; the event the stop rule sees.
    #[inline(always)]
    fn apply(&mut self, cand: Candidate, next: Option<u32>) -> CollapseEvent {
        let record = self.collapse_prefetching(cand.kept, cand.removed, cand.position, next);
        self.stats.max_error = self.stats.max_error.max(cand.error);
        if cand.error > LARGE_COLLAPSE {
            self.stats.large_collapses += 1;
        }
        CollapseEvent { record, index: self.collapses - 1, faces: self.live_faces, error: cand.error }
    }

    /// The checkpoint at `*at` faces was crossed: move `*at` to the next one of the
    /// schedule every `every` faces, show `rule` the state (dirty set sorted), forget the
    /// dirty set.
    fn checkpoint(&mut self, rule: &mut dyn StopRule, at: &mut usize, every: usize) -> Control {
        *at = below(*at, every, self.live_faces);
        self.dirty.sort_unstable();
        let control = rule.at_checkpoint(&StateView { d: self });
        self.clear_dirty();
        control
    }

    /// Record why the run stopped and the output counts; add the run's time.
    fn finish_run(&mut self, reason: StopReason, t0: Instant) -> &DecimateStats {
        if reason == StopReason::NoValidCollapse {
            self.census();
        }
        self.stats.reason = reason;
        self.stats.reached_target = self.live_faces <= self.target;
        self.stats.output_faces = self.live_faces;
        self.stats.output_vertices = self.live_vertices;
        self.stats.collapses = self.collapses;
        self.stats.collapse_ms += t0.elapsed().as_secs_f64() * 1e3;
        &self.stats
    }

    /// Apply recorded collapses exactly (positions, faces, quadrics, flags, dirty set).
    /// Meant for a snapshot (a clone) taken when the records started. The queue is kept
    /// consistent, but pops that a run rejected or re-keyed in between are not replayed, so
    /// a `run` after a replay may order later collapses differently from the original run.
    pub fn replay(&mut self, records: &[CollapseRecord]) -> Result<(), QemError> {
        for (index, r) in records.iter().enumerate() {
            if r.kept == NONE {
                if !self.replay_prune(r.removed) {
                    return Err(QemError::ReplayMismatch { index, why: "not the next part to prune" });
                }
                continue;
            }
            let (k, v) = (r.kept as usize, r.removed as usize);
            if k >= self.pos.len() || v >= self.pos.len() || k == v {
                return Err(QemError::ReplayMismatch { index, why: "vertex out of range" });
            }
            if self.vflags[k] & ALIVE == 0 || self.vflags[v] & ALIVE == 0 {
                return Err(QemError::ReplayMismatch { index, why: "vertex not alive" });
            }
            if !self.vertex_faces(r.removed).any(|f| self.faces[f as usize].contains(&r.kept)) {
                return Err(QemError::ReplayMismatch { index, why: "vertices not adjacent" });
            }
            let q = self.vert[k].q.sum(&self.vert[v].q);
            let error = rms_error(&q, self.local(r.position));
            let done = self.collapse(r.kept, r.removed, r.position);
            if done.faces_removed != r.faces_removed {
                return Err(QemError::ReplayMismatch { index, why: "different faces removed" });
            }
            self.stats.max_error = self.stats.max_error.max(error);
        }
        self.stats.output_faces = self.live_faces;
        self.stats.output_vertices = self.live_vertices;
        self.stats.collapses = self.collapses;
        Ok(())
    }

    /// Hint the cache to fetch both lines of `w`'s hot data.
    #[inline(always)]
    fn prefetch_vert(&self, w: u32) {
        let p = self.vert.as_ptr().wrapping_add(w as usize) as *const u8;
        prefetch_ptr(p);
        prefetch_ptr(p.wrapping_add(64));
    }

    /// Stage 2 of the pop pipeline: the endpoints' vertex data and list slots (with
    /// attributes: their wedges' quadrics, kinds, splits and source positions).
    #[inline]
    fn prefetch_edge(&self, corner: u32) {
        let t = self.faces[(corner / 3) as usize];
        let k = (corner % 3) as usize;
        for w in [t[k], t[(k + 1) % 3]] {
            self.prefetch_vert(w);
            prefetch(&self.vflags[w as usize]);
            self.lists.prefetch_slot(w);
        }
        if let Some(a) = self.attr.as_deref() {
            let f = corner - corner % 3;
            for j in [k, (k + 1) % 3] {
                a.prefetch_corner(f + j as u32, t[j]);
                prefetch(&self.pos[t[j] as usize]);
            }
        }
    }

    /// Stage 3 of the pop pipeline: the endpoints' corner lists.
    #[inline]
    fn prefetch_lists(&self, corner: u32) {
        let t = self.faces[(corner / 3) as usize];
        let k = (corner % 3) as usize;
        for w in [t[k], t[(k + 1) % 3]] {
            if let Some(c) = self.lists.get(w).first() {
                prefetch(c);
            }
        }
    }

    /// Before a collapse of `u`–`v`: what `rekey_around` will read, the 1-ring's quadrics
    /// and the queue slots of the edges' corners (and their faces' wedge ids, which
    /// `prefetch_ring_wedges` reads).
    #[inline]
    fn prefetch_rekey_area(&self, u: u32, v: u32) {
        let attr = self.attr.as_deref();
        for &c in self.lists.get(u).iter().chain(self.lists.get(v)) {
            let t = self.faces[(c / 3) as usize];
            let k = c % 3;
            self.heap.prefetch_slot(c);
            self.heap.prefetch_slot(3 * (c / 3) + (k + 2) % 3);
            self.prefetch_vert(t[((k + 1) % 3) as usize]);
            if let Some(a) = attr {
                a.prefetch_face_wedges(c / 3);
            }
        }
    }

    /// Before re-keying the edges of `u` (attributes): the wedges' quadrics, kinds, splits
    /// and source positions of its 1-ring, which the edge costs read.
    #[inline]
    fn prefetch_ring_wedges(&self, a: &CornerAttributes, u: u32) {
        for &c in self.lists.get(u) {
            let (f, k) = (c / 3, c % 3);
            let t = self.faces[f as usize];
            for j in [(k + 1) % 3, (k + 2) % 3] {
                let w = t[j as usize];
                a.prefetch_corner(3 * f + j, w);
                prefetch(&self.pos[w as usize]);
            }
        }
    }

    /// Stage 4 of the pop pipeline: the faces around the endpoints.
    #[inline]
    fn prefetch_ring_faces(&self, corner: u32) {
        let (a, b) = self.edge_of(corner);
        for &c in self.lists.get(a).iter().chain(self.lists.get(b)) {
            prefetch(&self.faces[(c / 3) as usize]);
        }
    }

    /// Stage 5 of the pop pipeline: the positions of the endpoints' 1-rings.
    #[inline]
    fn prefetch_ring_positions(&self, corner: u32) {
        let (a, b) = self.edge_of(corner);
        for &c in self.lists.get(a).iter().chain(self.lists.get(b)) {
            let t = self.faces[(c / 3) as usize];
            let k = (c % 3) as usize;
            prefetch(&self.vert[t[(k + 1) % 3] as usize].lp);
            prefetch(&self.vert[t[(k + 2) % 3] as usize].lp);
        }
    }

    #[inline]
    fn edge_of(&self, corner: u32) -> (u32, u32) {
        let t = self.faces[(corner / 3) as usize];
        let k = (corner % 3) as usize;
        (t[k], t[(k + 1) % 3])
    }

    /// Lower bound of the priority of collapsing `u`–`v`: the placement's quadric error
    /// plus a tiny length term (MeshLab's: short edges first where the error is flat).
    /// `face` holds both (the face of the edge's queue corner).
    #[inline]
    pub(crate) fn edge_cost(&self, u: u32, v: u32, face: u32) -> f64 {
        if let Some(a) = self.attr.as_deref() {
            return self.seam_edge_cost(a, u, v, face);
        }
        let (fu, fv) = (self.vflags[u as usize], self.vflags[v as usize]);
        let pinned = pinned(fu, fv);
        let (a, b) = (&self.vert[u as usize], &self.vert[v as usize]);
        let q = a.q.sum(&b.q);
        let (pu, pv) = (a.lp, b.lp);
        let p = place(&q, pu, pv, pinned);
        p.error + LENGTH_TERM * dist2(pu, pv)
    }

    /// Full evaluation of the popped edge `corner`: link condition, placement, face
    /// checks and the true priority.
    pub(crate) fn evaluate(&mut self, corner: u32, next: Option<u32>) -> Result<Candidate, Reject> {
        let f = self.faces[(corner / 3) as usize];
        let k = (corner % 3) as usize;
        let (u, v) = (f[k], f[(k + 1) % 3]);
        if !self.eligible(u, v) {
            return Err(Reject::Frozen);
        }
        for &c in self.lists.get(u).iter().chain(self.lists.get(v)) {
            prefetch(&self.faces[(c / 3) as usize]);
        }
        self.prefetch_vert(u);
        self.prefetch_vert(v);
        self.check_link(u, v)?;
        if let Some(n) = next {
            self.prefetch_edge(n);
        }
        if let Some(a) = self.attr.as_deref() {
            return self.evaluate_with_seams(a, u, v, corner / 3);
        }
        let (fu, fv) = (self.vflags[u as usize], self.vflags[v as usize]);
        let pin = pinned(fu, fv);
        let q = self.vert[u as usize].q.sum(&self.vert[v as usize].q);
        let (pu, pv) = (self.vert[u as usize].lp, self.vert[v as usize].lp);
        let placed = place(&q, pu, pv, pin);
        let (kept, removed, position) = match pin {
            Pinned::U => (u, v, self.pos[u as usize]),
            Pinned::V => (v, u, self.pos[v as usize]),
            Pinned::None => {
                let x = self.to_source(placed.x);
                let du = dist2(x, self.pos[u as usize]);
                let dv = dist2(x, self.pos[v as usize]);
                if du < dv || (du == dv && u < v) {
                    (u, v, x)
                } else {
                    (v, u, x)
                }
            }
        };
        let q_min = self.check_faces(u, v, self.local(position))?;
        let priority = self.penalised(u, v, placed.error + LENGTH_TERM * dist2(pu, pv), q_min);
        Ok(Candidate { kept, removed, position, priority, error: rms_error(&q, placed.x) })
    }

    /// The true priority of a collapse of cost `cost` whose worst new face has quality
    /// `q_min`: 0 on a zero-area face, else the soft quality penalty.
    #[inline]
    pub(crate) fn penalised(&self, u: u32, v: u32, cost: f64, q_min: f64) -> f64 {
        if self.edge_on_zero_area_face(u, v) {
            0.0
        } else {
            let qt = self.opts.quality_threshold;
            if qt > 0.0 && q_min < qt {
                cost * qt / q_min.max(1e-9)
            } else {
                cost
            }
        }
    }

    /// Collapse `removed` into `kept`, moving `kept` to `position`; returns the record.
    pub(crate) fn collapse(&mut self, kept: u32, removed: u32, position: [f64; 3]) -> CollapseRecord {
        self.collapse_prefetching(kept, removed, position, None)
    }

    /// [`Self::collapse`], fetching the neighbourhood of the half-edge `next` (the next pop,
    /// most likely) in stages between the steps, so its evaluation finds it in cache.
    fn collapse_prefetching(
        &mut self,
        kept: u32,
        removed: u32,
        position: [f64; 3],
        next: Option<u32>,
    ) -> CollapseRecord {
        let (u, v) = (kept, removed);
        self.prefetch_rekey_area(u, v);
        if let Some(n) = next {
            self.prefetch_lists(n);
        }
        let (dead, ndead) = self.relabel_faces(u, v);
        self.drop_faces(dead, ndead);
        if self.attr.is_some() {
            // Wedges: relabel v's surviving corners, merge the pairs (before u moves).
            self.seam_collapse(u, v, dead, position);
        }
        if let Some(n) = next {
            self.prefetch_ring_faces(n);
        }
        // Append v's remaining corners to u's list.
        self.lists.merge(u, v);
        self.merge_vertices(u, v, position);
        if let Some(n) = next {
            self.prefetch_ring_positions(n);
        }
        self.rekey_collapsed(u, v, dead);
        self.collapses += 1;
        let record = CollapseRecord { kept, removed, position, faces_removed: dead };
        if self.opts.record_collapses {
            self.records.push(record);
        }
        record
    }

    /// Relabel `v`'s faces to `u`, except the dead ones (those that also hold `u`): those,
    /// the second NONE for a border edge, and how many there were.
    #[inline(always)]
    fn relabel_faces(&mut self, u: u32, v: u32) -> ([u32; 2], usize) {
        let mut dead = [NONE; 2];
        let mut ndead = 0;
        for i in 0..self.lists.get(v).len() {
            let c = self.lists.get(v)[i];
            let f = (c / 3) as usize;
            if self.faces[f].contains(&u) {
                if ndead < 2 {
                    dead[ndead] = f as u32;
                }
                ndead += 1;
            } else {
                self.faces[f][(c % 3) as usize] = u;
            }
        }
        debug_assert!((1..=2).contains(&ndead), "collapse of a non-edge or non-manifold edge");
        (dead, ndead)
    }

    /// Kill the dead faces: out of the queue and the corner lists, their vertices dirty.
    #[inline(always)]
    fn drop_faces(&mut self, dead: [u32; 2], ndead: usize) {
        for &f in dead.iter().take(ndead.min(2)) {
            self.face_alive[f as usize] = false;
            let t = self.faces[f as usize];
            for (k, &w) in t.iter().enumerate() {
                let cc = 3 * f + k as u32;
                self.heap.remove(cc);
                self.lists.remove(w, cc);
                self.touch(w);
            }
        }
        self.live_faces -= ndead.min(2);
    }

    /// Merge `v`'s vertex data into `u` (quadric, region normal, border and near flags),
    /// move `u` to `position`, and retire `v`.
    #[inline(always)]
    fn merge_vertices(&mut self, u: u32, v: u32, position: [f64; 3]) {
        let qv = self.vert[v as usize].q;
        let nv = self.vert[v as usize].n;
        let lp = self.local(position);
        let vu = &mut self.vert[u as usize];
        vu.q.add(&qv);
        for (x, y) in vu.n.iter_mut().zip(nv) {
            *x += y;
        }
        vu.lp = lp;
        self.pos[u as usize] = position;
        self.vflags[u as usize] |= self.vflags[v as usize] & (BORDER | NEAR);
        self.vflags[v as usize] &= !ALIVE;
        self.live_vertices -= 1;
        self.touch(u);
        self.touch(v);
    }

    /// Re-key every edge around `u` after the collapse of `v` into it (one queue entry per
    /// edge, at its smallest corner); with attributes, refresh the seam kinds first.
    #[inline(always)]
    fn rekey_collapsed(&mut self, u: u32, v: u32, dead: [u32; 2]) {
        if self.attr.is_some() {
            // The dead faces' third vertices (their faces changed; seams.rs refreshes kinds).
            let opposite = dead.map(|f| match f {
                NONE => NONE,
                f => self.faces[f as usize].into_iter().find(|&w| w != u && w != v).unwrap_or(NONE),
            });
            self.rekey_around_with_kinds(u, v, opposite);
        } else {
            self.rekey_around(u);
        }
    }

    fn rekey_around(&mut self, u: u32) {
        self.rekey_edges(u, |_| true);
    }

    /// [`Self::rekey_around`] with attributes: the seam kinds of `u` and of the dead faces'
    /// third vertices `opposite` may have changed (the only ones that can: `seams.rs`);
    /// refresh them first, and re-key the other edges of those whose kind changed.
    fn rekey_around_with_kinds(&mut self, u: u32, v: u32, opposite: [u32; 2]) {
        let changed = self.refresh_kinds(u, v, opposite);
        self.rekey_edges(u, |_| true);
        for &w in changed.iter().filter(|&&w| w != NONE) {
            self.rekey_edges(w, |y| y != u);
        }
    }

    /// Re-key every edge `x`–`w` with `take(w)` (one queue entry per edge, at its smallest
    /// corner).
    fn rekey_edges(&mut self, u: u32, take: impl Fn(u32) -> bool) {
        let mut pairs = std::mem::take(&mut self.pairs);
        pairs.clear();
        for &c in self.lists.get(u) {
            let f = c / 3;
            let k = c % 3;
            let t = self.faces[f as usize];
            // Half-edge u -> next starts at corner k; prev -> u starts at corner k+2. Both
            // lie on face f: its zero-area test is done once for the two.
            let zero = self.corner_face_is_zero_area(c);
            pairs.push((t[((k + 1) % 3) as usize], c, zero));
            pairs.push((t[((k + 2) % 3) as usize], 3 * f + (k + 2) % 3, zero));
        }
        // The neighbours' quadrics and queue slots were asked for before the collapse
        // (`prefetch_rekey_area`); now the queue entries behind those slots.
        for &(_, c, _) in &pairs {
            self.heap.prefetch_item(c);
        }
        if let Some(a) = self.attr.as_deref() {
            self.prefetch_ring_wedges(a, u);
        }
        // Group the half-edges by neighbour with a quadratic scan (a ring holds ~16; no
        // sort): the edge's entry is its smallest corner, the others leave the queue. The
        // order of the queue operations does not matter (the queue order is total).
        for i in 0..pairs.len() {
            let (w, mut canonical, mut degenerate) = pairs[i];
            if w == NONE || !take(w) {
                continue;
            }
            for h in pairs[i + 1..].iter_mut().filter(|h| h.0 == w) {
                let c = h.1;
                degenerate |= h.2;
                self.heap.remove(c.max(canonical));
                canonical = c.min(canonical);
                h.0 = NONE;
            }
            if self.eligible(u, w) {
                let cost = if degenerate { 0.0 } else { self.edge_cost(u, w, canonical / 3) };
                self.heap.set(canonical, queue_key(cost));
            } else {
                self.heap.remove(canonical);
            }
            self.touch(w);
        }
        self.pairs = pairs;
    }
}

/// The first checkpoint of the schedule `next, next - every, ...` below `faces` (0 at most).
fn below(mut next: usize, every: usize, faces: usize) -> usize {
    while next >= faces && next > 0 {
        next = next.saturating_sub(every);
    }
    next
}

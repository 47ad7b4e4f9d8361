//! Pruning whole parts (issue 19; meshoptimizer's `meshopt_SimplifyPrune`): a small part
//! keeps its shape through the collapses, and goes whole once removing it costs no more
//! than the collapses being made, as long as that stays within
//! `DecimateOptions::prune_error`.
//!
//! ```text
//! build:   parts = face components joined through shared vertices
//!          error(part) = the largest distance from its vertices and face centroids to the
//!                        source surface of the other parts (a one-sided Hausdorff bound of
//!                        its removal), only for parts that error can keep within the bound
//!          prunable parts sorted by error (ties: by part id)
//! loop:    a collapse inside a prunable part whose error exceeds SHAPE · the part's
//!          bounding radius is refused (the part keeps its shape until it can go whole)
//!          before a collapse of error e: remove every prunable part of error <= e
//!          out of collapses (or blocked) above the target: remove the next part while
//!          its error <= prune_error
//! remove:  its live faces die (queue entries, corner lists), its vertices with them
//! ```
//!
//! meshoptimizer measures a part by its bounding radius (the error of shrinking it to a
//! point); the distance to the rest of the surface is what removing it costs instead: a
//! button on a panel goes at its height, a far-away piece never.

use crate::flags::{ALIVE, NONE};
use crate::record::CollapseRecord;
use crate::state::Decimator;

impl Decimator {
    /// Remove the next prunable part (its live faces and the vertices left without one);
    /// returns its record (`kept == NONE`, `removed` the part), or None when no part is left.
    pub(crate) fn prune_next(&mut self) -> Option<CollapseRecord> {
        let (error, part) = self.prune.as_deref_mut()?.take_next()?;
        self.remove_part(part);
        self.stats.pruned_parts += 1;
        self.stats.max_error = self.stats.max_error.max(error);
        let record =
            CollapseRecord { kept: NONE, removed: part, position: [0.0; 3], faces_removed: [NONE; 2] };
        if self.opts.record_collapses {
            self.records.push(record);
        }
        Some(record)
    }

    /// Replay of a prune record: remove `part` if it is the next one.
    pub(crate) fn replay_prune(&mut self, part: u32) -> bool {
        let next = self.prune.as_deref().and_then(|pr| pr.next_part());
        next == Some(part) && self.prune_next().is_some()
    }

    fn remove_part(&mut self, part: u32) {
        let pr = self.prune.as_deref().expect("prune");
        let faces: Vec<u32> = pr.faces_of(part).to_vec();
        for f in faces {
            if !self.face_alive[f as usize] {
                continue;
            }
            self.face_alive[f as usize] = false;
            self.live_faces -= 1;
            self.stats.pruned_faces += 1;
            let t = self.faces[f as usize];
            for (k, &w) in t.iter().enumerate() {
                let c = 3 * f + k as u32;
                self.heap.remove(c);
                self.lists.remove(w, c);
                self.touch(w);
                if self.lists.is_empty(w) && self.vflags[w as usize] & ALIVE != 0 {
                    self.vflags[w as usize] &= !ALIVE;
                    self.live_vertices -= 1;
                }
            }
        }
    }
}

//! Why a run could not reach its target (issue 19): when the collapse loop stops with
//! `StopReason::NoValidCollapse`, every edge left is asked once which guarantee refuses
//! it, so the stats (and the CLI's note) say which constraints blocked, with counts.
//!
//! ```text
//! edges = the live half-edges, one per undirected edge (sorted by (min, max) end)
//! per edge: evaluate(edge) = Err(r)            -> blocked.r (a frozen or non-manifold end:
//!                                                 blocked.frozen)
//!           a small part's shape, source flip  -> blocked.small_part / .source_flip
//! ```

use crate::state::Decimator;
use crate::Rejections;

impl Decimator {
    /// Fill `stats.blocked` from the edges left.
    pub(crate) fn census(&mut self) {
        let mut edges: Vec<(u32, u32, u32)> = Vec::new();
        for (f, t) in self.faces.iter().enumerate() {
            if self.face_alive[f] {
                for k in 0..3 {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    edges.push((a.min(b), a.max(b), (3 * f + k) as u32));
                }
            }
        }
        edges.sort_unstable();
        edges.dedup_by_key(|e| (e.0, e.1));
        let mut blocked = Rejections::default();
        for &(_, _, corner) in &edges {
            match self.evaluate(corner, None) {
                Err(r) => blocked.count(r),
                Ok(c) => {
                    if self.prune.as_deref().is_some_and(|p| p.breaks_shape(c.kept, c.error)) {
                        blocked.small_part += 1;
                    } else if self.source_flipped(c.kept, c.removed, c.position) {
                        blocked.source_flip += 1;
                    }
                }
            }
        }
        self.stats.blocked = blocked;
    }
}

//! Garland–Heckbert quadric edge-collapse decimator with topology guarantees and a
//! stop-rule hook (issue 3; SPEC §5 for the hook's user, §7 for the MeshLab comparison).
//!
//! Papers: Garland & Heckbert 1997 (quadric error metrics), Hoppe et al. 1993 and Dey et
//! al. 1999 (link condition), Lindstrom & Turk 1998 (robust placement); MeshLab's
//! `tri_edge_collapse_quadric` for the quality penalty and border planes.
//!
//! ```text
//! decimate(mesh, opts):
//!     d = the decimator without its queue   # quadrics, flags       (init.rs)
//!     ≥ 10k faces: 2 or 4 parts decimated in parallel, written back (partition.rs)
//!     d's queue (the parts' keys + the seam's edges)
//!     d.run(&mut TargetOnly)                # the collapse loop     (decimator.rs)
//!     d.to_decimated()                      # compacted mesh + birth maps + stats
//! ```
//!
//! Units: positions stay in source units; quadrics live in a local frame centred on the
//! bounding-box centre and scaled so the diagonal is 1, so every reported error
//! ([`DecimateStats::max_error`], [`CollapseEvent::error`]) is a fraction of the diagonal.
//!
//! Guarantees (each rejection counted in [`Rejections`]): link condition (no non-manifold
//! edge or vertex created, genus and border loops kept, no border triangle closed, no
//! tetrahedron folded), no surviving face turned by more than `max_normal_turn_deg`, no
//! face with two or more border corners facing against the source its corners stand for
//! (`face_check.rs`), no new face below `min_quality`; and, unless
//! `DecimateOptions::source_flip_guard` is off, no face near a border facing away from the
//! source faces nearest to it (`source_flips.rs`). Non-manifold vertices of the input are frozen (never
//! moved or removed); zero-area faces are removed only by collapses; unreferenced
//! vertices are dropped from the output.
//!
//! Attributes (issues 6 and 19): UV wedges, the further streams of `Mesh::extra`, per-face
//! materials and groups travel through the collapses and come out compacted in
//! [`Decimated::mesh`] (`wedges.rs`, `attribute_layout.rs`). A corner's key is its welded
//! (UV, streams, material, group, smoothing class) tuple; seams (edges whose two faces
//! disagree on a key) are never torn: meshoptimizer-style vertex kinds decide which
//! collapses are allowed (`seams.rs`): plain edges collapse freely, a seam edge only
//! between two vertices of that seam with the new position on the edge segment, a seam
//! vertex never leaves its seam, seam ends and corners never move. Normals are a soft
//! attribute except at creases (`normal_wedges.rs`); skin influences merge and never mix
//! dominant joints (`skin.rs`). A collapse that would turn a UV triangle over is rejected.
//! New values are interpolated with the edge parameter of the new position, so a UV stays
//! inside its chart's box. The cost adds `attribute_weight` and `normal_weight` × the
//! attribute quadrics of Garland & Heckbert 1998 / Hoppe 1999 (`attribute_quadric.rs`);
//! the placement stays geometric. Coincident positions of an attribute mesh are welded
//! for topology first (`DecimateOptions::weld`); `prune_error` lets small parts go whole
//! (`prune.rs`); a run that stops short says what blocked (`census.rs`). A mesh without
//! attributes runs the geometry-only path unchanged (byte-identical output, same speed).

mod attribute_layout;
mod attribute_parts;
mod attribute_quadric;
mod candidate;
mod census;
mod corner_lists;
mod cost;
mod decimator;
mod error;
mod face_check;
mod flags;
/// Public for `benches/heap.rs` only (the queue against `priority-queue`).
#[doc(hidden)]
pub mod heap;
mod init;
mod link_condition;
mod normal_wedges;
mod options;
mod partition;
mod placement;
mod prefetch;
mod prunable;
mod prune;
mod quadric;
mod record;
mod seam_kind;
mod seams;
mod skin;
mod source_flips;
mod state;
mod stats;
mod stop_rule;
mod wedges;

pub use error::QemError;
pub use options::{DecimateOptions, Weld};
pub use record::CollapseRecord;
pub use state::{Decimated, Decimator};
pub use stats::{DecimateStats, Rejections, StopReason};
pub use stop_rule::{CollapseEvent, Control, FirstCheckpoint, StateView, StopRule, TargetOnly};

use init::Init;
use sidm_mesh::Mesh;

/// Decimate `mesh` to the target of `opts` (default: half the faces).
/// Meshes of at least 10,000 faces are first decimated in independent parts in parallel,
/// two below 20,000 faces and four from there (`partition.rs`; with attributes too, not
/// with `prune_error`); the result depends on the mesh and the options only, never on the
/// number of threads. [`Decimator`] runs one queue.
pub fn decimate(mesh: &Mesh, opts: &DecimateOptions) -> Result<Decimated, QemError> {
    let geometry = Mesh::new(mesh.positions.clone(), mesh.faces.clone());
    decimate_geometry(geometry, has_attributes(mesh).then_some(mesh), opts)
}

/// [`decimate`] on a mesh the caller gives away: its positions and faces move into the
/// decimator instead of being copied (same result, less memory).
pub fn decimate_owned(mut mesh: Mesh, opts: &DecimateOptions) -> Result<Decimated, QemError> {
    if has_attributes(&mesh) {
        return decimate(&mesh, opts);
    }
    let geometry = Mesh::new(std::mem::take(&mut mesh.positions), std::mem::take(&mut mesh.faces));
    decimate_geometry(geometry, None, opts)
}

fn has_attributes(mesh: &Mesh) -> bool {
    mesh.has_attributes()
}

/// `geometry`'s positions and faces with the attributes of `attributes`, if any.
fn decimate_geometry(
    geometry: Mesh,
    attributes: Option<&Mesh>,
    opts: &DecimateOptions,
) -> Result<Decimated, QemError> {
    let t0 = std::time::Instant::now();
    let (nv, nf) = (geometry.positions.len(), geometry.faces.len());
    let target = opts.target_for(nf)?;
    let split = partition::wanted(nf, target) && opts.prune_error.is_none();
    let init = if split { Init::Lean } else { Init::Full };
    let mut d = Decimator::build_owned(geometry, attributes, opts, target, init)?;
    d.stats.init_ms = t0.elapsed().as_secs_f64() * 1e3;
    if split {
        let mut c = d.decimate_parts();
        c.d.run(&mut TargetOnly);
        Ok(c.to_decimated(nv, nf))
    } else {
        d.run(&mut TargetOnly);
        Ok(d.to_decimated())
    }
}

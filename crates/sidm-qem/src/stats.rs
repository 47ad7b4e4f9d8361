//! What a decimation did: counts, times, the error reached and the rejections.

/// How many popped collapses each guarantee rejected (a collapse may be counted again
/// when it is re-evaluated after its neighbourhood changed).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Rejections {
    /// A non-manifold endpoint, or two frozen ones (`preserve_boundary`): the edge is never
    /// collapsed. Counted apart from the link condition, which it is not.
    pub frozen: usize,
    /// Link condition: would create a non-manifold edge or vertex, change the genus,
    /// close a border loop of 3, merge two borders, or fold a tetrahedron.
    pub link: usize,
    /// A surviving face would turn by more than `max_normal_turn_deg` (flips included).
    pub normal_turn: usize,
    /// A face with two or more border corners would face against the source its corners
    /// stand for (the sum of their region normals): a fold at a hole's rim. Always 0 for a
    /// closed mesh.
    pub fold: usize,
    /// The source-flip guard (`DecimateOptions::source_flip_guard`): a face near a border
    /// would face away from every source face nearest to its centroid (the harness's flip
    /// test). Always 0 for a closed mesh or with the guard off.
    pub source_flip: usize,
    /// A new face would have quality below `min_quality`.
    pub quality: usize,
    /// The collapse would tear or move an attribute seam (UV, normal or material; see the
    /// seam rules in the crate docs). Always 0 for a mesh without attributes.
    pub seam: usize,
    /// A surviving face's UV triangle would turn over or become flat. Always 0 without UVs.
    pub uv_flip: usize,
    /// The collapse would merge skin wedges whose dominant joints differ (glTF
    /// `JOINTS_n` / `WEIGHTS_n`). Always 0 without skin streams.
    pub skin: usize,
    /// With `DecimateOptions::prune_error`: the collapse would cost a small part its shape
    /// (`prune.rs`); the part waits to go whole. Always 0 without pruning.
    pub small_part: usize,
}

/// Why the collapse loop stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StopReason {
    /// Not run yet.
    #[default]
    NotRun,
    /// The face count reached the target.
    TargetReached,
    /// The target was at or above the input face count: nothing to do.
    TargetAboveInput,
    /// The stop rule returned [`crate::Control::Stop`].
    RuleStopped,
    /// Every remaining collapse breaks a guarantee (or touches a frozen / non-manifold
    /// vertex): the target cannot be reached. `output_faces` says how far it got.
    NoValidCollapse,
}

/// Statistics of a decimation.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DecimateStats {
    pub input_vertices: usize,
    pub input_faces: usize,
    /// Vertices referenced by the live faces.
    pub output_vertices: usize,
    pub output_faces: usize,
    pub target_faces: usize,
    pub collapses: usize,
    /// The largest error of a performed collapse: `sqrt(E(x) / weight)` of the merged
    /// quadric, i.e. the RMS distance of the new vertex to the planes of the faces merged
    /// into it, as a fraction of the input bounding-box diagonal.
    pub max_error: f64,
    pub rejections: Rejections,
    /// Vertices that never move: non-manifold ones (always) and border ones with
    /// `preserve_boundary`.
    pub frozen_vertices: usize,
    /// Used vertices at exactly the position of an earlier one, welded into it for
    /// topology (`sidm_mesh::weld_coincident`: OBJ exporters repeat positions at seams).
    pub welded_vertices: usize,
    /// Faces the weld left degenerate (two corners at one position) or duplicate: not
    /// part of the decimation, not in the output.
    pub welded_faces: usize,
    /// Parts (face components) removed whole by `DecimateOptions::prune_error`.
    pub pruned_parts: usize,
    /// Their faces.
    pub pruned_faces: usize,
    /// Collapses whose error ([`CollapseEvent::error`](crate::CollapseEvent)) exceeded
    /// 1 % of the diagonal (`LARGE_COLLAPSE`): the guarantees left only costly collapses.
    pub large_collapses: usize,
    /// When the run stopped with [`StopReason::NoValidCollapse`]: every edge left, counted
    /// once by the first guarantee that refuses it (`census.rs`). Zero otherwise.
    pub blocked: Rejections,
    pub non_manifold_vertices: usize,
    pub reached_target: bool,
    pub reason: StopReason,
    /// Collapses popped from the queue (collapsed, rejected or re-keyed).
    pub pops: usize,
    /// Pops whose true priority (with the quality penalty) exceeded their key: re-queued.
    pub rekeys: usize,
    /// Times the queue was rebuilt from scratch after running dry.
    pub rescans: usize,
    pub init_ms: f64,
    pub collapse_ms: f64,
}

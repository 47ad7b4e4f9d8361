//! Options of the decimator.

use crate::QemError;

/// What [`crate::decimate`] and [`crate::Decimator`] do. `Default` keeps 50 % of the faces,
/// like MeshLab's quadric edge collapse.
#[derive(Debug, Clone, PartialEq)]
pub struct DecimateOptions {
    /// Exact number of faces to keep (±1: a border collapse removes one face, an interior
    /// one two). Takes precedence over `ratio`. `Some(0)` is an error; a target at or above
    /// the input face count is a no-op noted in the stats.
    pub target_faces: Option<usize>,
    /// Fraction of the input faces to keep, in `(0, 1]` (used when `target_faces` is None);
    /// the target is `round(ratio · faces)`, at least 1.
    pub ratio: f64,
    /// Freeze border vertices: they never move and are never removed (bit-identical).
    pub preserve_boundary: bool,
    /// Weight of the border-edge planes (the plane through a border edge, orthogonal to its
    /// face), relative to the face quadrics: each border edge adds
    /// `boundary_weight · |e|² · ((m·x + d)² + ½ (n·x + d_f)²)` to both endpoints, `m·x + d`
    /// its border plane and `n·x + d_f` its face's plane, which holds the border's curve out
    /// of the surface (`|e|²` makes it scale like the area-weighted face quadrics; the ½ is
    /// measured in `init.rs`). `≥ 0`; 0 disables both. Default 10: with 1, the Hausdorff max
    /// of a mesh with holes sits on a border (docs/decisions/134-border-quadrics.md).
    pub boundary_weight: f64,
    /// Reject a collapse that turns any surviving face normal by more than this angle
    /// (degrees, in `(0, 180]`). A flip is a turn of more than 90°. Default 45°, tuned on
    /// bunny, fandisk and igea (docs/decisions/133-quality-floor.md).
    pub max_normal_turn_deg: f64,
    /// The same limit for a mesh with attributes (its seams, creases and UV-flip test
    /// already refuse many collapses). Default 75° (meshoptimizer's flip test allows
    /// ~75.5°): with 45° the cheap collapses of seam-heavy assets ran out and costly ones
    /// were taken (pirate.obj at 10 %: RMS 1.19e-2 and stuck at 520 faces, 4.99e-3 at 501
    /// with 75°); `docs/decisions/016-attribute-turn-limit.md`.
    pub attribute_max_normal_turn_deg: f64,
    /// Soft quality penalty (MeshLab's `qualitythr`): a collapse whose worst new face has
    /// quality `q < quality_threshold` gets its priority divided by `q / quality_threshold`.
    /// Quality is `4√3·area / Σ edge²` (1 for equilateral). In `[0, 1]`; 0 disables it.
    /// Default 0.1, not MeshLab's 0.3: long thin triangles are what a crease needs, and 0.3
    /// costs fandisk's creases (docs/decisions/133-quality-floor.md); `min_quality` still
    /// forbids slivers.
    pub quality_threshold: f64,
    /// Hard floor: reject a collapse that creates a face of quality below this (unless that
    /// face was already worse before the collapse, so degenerate regions can still be
    /// cleaned up). In `[0, 1)`. Default 0.003 (a sliver whose height is ~1/750 of its
    /// base): a higher floor rejects so many collapses on a raw scan full of slivers that
    /// the queue is pushed to worse ones, a lower one costs fandisk's Hausdorff max
    /// (docs/decisions/133-quality-floor.md).
    pub min_quality: f64,
    /// Keep a [`crate::CollapseRecord`] per collapse (for replay and rollback). Costs 40
    /// bytes per collapse; off by default.
    pub record_collapses: bool,
    /// Weight of the UV attribute quadrics (Garland & Heckbert 1998) in the priority,
    /// relative to the geometric quadric: a UV deviation of 1 texture unit from the faces'
    /// linear interpolation costs as much as a distance of 1 bounding-box diagonal (both
    /// area-weighted, diagonal-1 units). `≥ 0`; 0 = geometry only (seams are kept either
    /// way). Ignored without UVs; normals are not in the cost. Default 1e-3: less UV stretch
    /// for a small geometric cost, where 1e-2 stretched spot's UVs more
    /// (docs/decisions/137-attribute-cost.md).
    pub attribute_weight: f64,
    /// Weight of the normal attribute quadrics in the priority (Hoppe 1999), relative to
    /// the geometric quadric: a deviation of 1 in a unit normal's component from the faces'
    /// linear interpolation costs as much as a distance of 1 diagonal (area-weighted).
    /// `≥ 0`; 0 = normals carried and interpolated but not in the cost. Ignored without
    /// normals. Measured in `docs/decisions/010-soft-normals.md`.
    pub normal_weight: f64,
    /// Normal splits whose two normals differ by more than this angle (degrees, in
    /// `[0, 180]`) are creases, kept like UV seams; smaller splits (a flat-shaded sphere's
    /// facets) are soft: the normals are carried as an attribute and the split may move
    /// or merge. 180 makes every split soft, 0 every split a crease (the issue-6
    /// behaviour). Measured in `docs/decisions/010-soft-normals.md`.
    pub crease_angle_deg: f64,
    /// Refuse a collapse that leaves a face near a border (a corner within one vertex ring
    /// of it) facing away from every source face nearest to its centroid: the comparison
    /// harness's flip test, asked of each collapse about to be made (`source_flips.rs`; a
    /// triangle BVH over the source near its borders). On by default: it removes nearly
    /// every flipped face of a scan with holes, at a cost in decimation time on meshes with
    /// borders (both measured in docs/decisions/136-source-flip-guard.md). Closed meshes
    /// are unaffected (no border, no locator).
    pub source_flip_guard: bool,
    /// Which meshes have their used vertices at exactly equal positions welded into one
    /// for topology (`sidm_mesh::weld_coincident`): faces the weld leaves degenerate or
    /// duplicate are dropped, and the output holds one vertex per position. Default
    /// [`Weld::Attributes`]: OBJ and PLY exporters repeat a position wherever its UV or
    /// normal changes, and unwelded those seams open into cracks (pirate.obj: 229
    /// coincident vertices, 56 border loops that are 19 welded). A plain mesh is left as
    /// it is: dragon.obj's 2,100 coincident vertices weld its 151 pieces into one closed
    /// surface, and decimated that way its flipped faces at 10 % went from 0 to 111 and its
    /// Hausdorff max from 4.7e-4 to 1.5e-3 (`docs/decisions/012-welding.md`).
    pub weld: Weld,
    /// Let whole parts (face components joined by shared vertices) go when removing one
    /// costs no more than the collapses being made and at most this error (fraction of the
    /// diagonal: the largest distance from the part to the rest of the source surface):
    /// meshoptimizer's Prune (`prune.rs`). None (the default) keeps every part; the facade
    /// sets it from `--max-error` under `--prune`. Pruning runs in one queue (no parallel
    /// first phase).
    pub prune_error: Option<f64>,
    /// meshoptimizer's Permissive, with gltfpack's protection of UV charts: every normal
    /// split is soft (creases included: `crease_angle_deg` is taken as 180), and corners
    /// whose UVs and further streams differ by at most `PERMISSIVE_TOLERANCE` of each
    /// channel's range are one key, so a seam whose two sides (nearly) agree collapses,
    /// its attribute error in the cost; UV charts that really differ, materials and groups
    /// stay protected. Off by default.
    pub permissive: bool,
}

/// When [`DecimateOptions::weld`] welds coincident positions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Weld {
    /// Never: the faces' vertex indices are the topology.
    Never,
    /// Meshes with attributes (UVs, normals, materials, groups or further streams).
    #[default]
    Attributes,
    /// Every mesh.
    Always,
}

impl Default for DecimateOptions {
    fn default() -> Self {
        DecimateOptions {
            target_faces: None,
            ratio: 0.5,
            preserve_boundary: false,
            boundary_weight: 10.0,
            max_normal_turn_deg: 45.0,
            attribute_max_normal_turn_deg: 75.0,
            quality_threshold: 0.1,
            min_quality: 0.003,
            record_collapses: false,
            attribute_weight: 1e-3,
            normal_weight: 1e-4,
            crease_angle_deg: 85.0,
            source_flip_guard: true,
            weld: Weld::Attributes,
            prune_error: None,
            permissive: false,
        }
    }
}

impl DecimateOptions {
    /// Cosine of the normal-turn limit for a mesh with or without attributes.
    pub(crate) fn cos_max_turn(&self, attributes: bool) -> f64 {
        let deg = if attributes { self.attribute_max_normal_turn_deg } else { self.max_normal_turn_deg };
        deg.to_radians().cos()
    }

    /// Check the ranges and return the face target for a mesh of `faces` faces.
    pub fn target_for(&self, faces: usize) -> Result<usize, QemError> {
        self.validate()?;
        Ok(match self.target_faces {
            Some(t) => t,
            None => ((self.ratio * faces as f64).round() as usize).max(1),
        })
    }

    /// Check the option ranges (see the field docs).
    pub fn validate(&self) -> Result<(), QemError> {
        if self.target_faces == Some(0) {
            return Err(QemError::ZeroTarget);
        }
        if self.target_faces.is_none() && !(self.ratio > 0.0 && self.ratio <= 1.0) {
            return Err(QemError::BadRatio(self.ratio));
        }
        let bad = |name, value: f64, range| Err(QemError::BadOption { name, value, range });
        if !(self.boundary_weight >= 0.0 && self.boundary_weight.is_finite()) {
            return bad("boundary_weight", self.boundary_weight, ">= 0");
        }
        if !(self.attribute_weight >= 0.0 && self.attribute_weight.is_finite()) {
            return bad("attribute_weight", self.attribute_weight, ">= 0");
        }
        if let Some(e) = self.prune_error.filter(|e| !(*e >= 0.0 && e.is_finite())) {
            return bad("prune_error", e, ">= 0");
        }
        if !(self.normal_weight >= 0.0 && self.normal_weight.is_finite()) {
            return bad("normal_weight", self.normal_weight, ">= 0");
        }
        if !(0.0..=180.0).contains(&self.crease_angle_deg) {
            return bad("crease_angle_deg", self.crease_angle_deg, "[0, 180]");
        }
        if !(self.max_normal_turn_deg > 0.0 && self.max_normal_turn_deg <= 180.0) {
            return bad("max_normal_turn_deg", self.max_normal_turn_deg, "(0, 180]");
        }
        if !(self.attribute_max_normal_turn_deg > 0.0 && self.attribute_max_normal_turn_deg <= 180.0) {
            return bad("attribute_max_normal_turn_deg", self.attribute_max_normal_turn_deg, "(0, 180]");
        }
        if !(0.0..=1.0).contains(&self.quality_threshold) {
            return bad("quality_threshold", self.quality_threshold, "[0, 1]");
        }
        if !(0.0..1.0).contains(&self.min_quality) {
            return bad("min_quality", self.min_quality, "[0, 1)");
        }
        Ok(())
    }
}

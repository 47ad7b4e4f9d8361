//! Per-corner attributes travelling through the collapses (issues 6 and 19): every stream
//! of the mesh but the normals, the face's material slot and group, and the corner's
//! smoothing class, welded into one attribute *key* per corner; normals in their own soft
//! wedges (`normal_wedges.rs`).
//!
//! ```text
//! build:     per vertex, corners in ascending order: key = (value: UV and every
//!            Mesh::extra stream (attribute_layout.rs), material, group, smoothing
//!            class), equal keys welded (by value, not by source index) -> wedge ids;
//!            UV attribute quadrics of every face added to its 3 wedges
//! collapse:  kept k <- removed r, dying faces fl (fr):
//!            pair (wedge of k, wedge of r) per dying face (the same side of the edge)
//!            every surviving corner of r: its wedge -> the kept wedge of its pair
//!            per pair: value(k) = merge(value(k), value(r), t), Q(k) += Q(r)
//!            t = edge parameter of the new position: clamp(((x-p_k)·(p_r-p_k)) / |p_r-p_k|², 0, 1)
//! output:    wedges of the live faces in first-use order; per stream, equal values once;
//!            normals and tangents renormalised
//! ```
//!
//! The seam rules (`seams.rs`) guarantee that every surviving key of the removed vertex has
//! a pair. The edge-parameter interpolation keeps each value on the segment between two
//! values of the same chart, so a wedge never leaves its input chart's UV bounding box.

use crate::attribute_layout::{check_wedges, Layout};
use crate::attribute_quadric::{AttributeQuadrics, FaceFrame};
use crate::corner_lists::{Connectivity, CornerLists};
use crate::normal_wedges::{crease_classes, NormalWedges};
use crate::prefetch::{prefetch, prefetch_ptr};
use crate::seam_kind::Kind;
use crate::QemError;
use sidm_mesh::{Attribute, Groups, Materials, Mesh, Wedges};
use std::collections::HashMap;

/// Channel slot of the UV in a wedge value.
pub(crate) const UV: usize = 0;

/// What [`CornerAttributes::build`] needs from the options.
#[derive(Debug, Clone, Copy)]
pub(crate) struct AttributeWeights {
    /// `DecimateOptions::attribute_weight` (UV quadrics).
    pub uv: f64,
    /// `DecimateOptions::normal_weight`.
    pub normal: f64,
    /// Cosine of `DecimateOptions::crease_angle_deg`.
    pub cos_crease: f64,
    /// `DecimateOptions::permissive`: key values welded within `PERMISSIVE_TOLERANCE`.
    pub permissive: bool,
}

/// With `DecimateOptions::permissive`, key values closer than this fraction of their
/// channel's range (over the mesh) are one key.
pub const PERMISSIVE_TOLERANCE: f64 = 1e-3;

/// Attribute state of the decimator (present when the mesh has any attribute).
#[derive(Debug, Clone)]
pub(crate) struct CornerAttributes {
    /// Number of key wedges.
    pub wedges: usize,
    /// Corner `3f + k` -> key wedge id.
    pub corner: Vec<u32>,
    /// Per key wedge, `layout.dim` numbers.
    pub value: Vec<f64>,
    pub layout: Layout,
    /// UV attribute quadrics per wedge (no channels when the weight is 0 or without UVs).
    pub quadric: AttributeQuadrics,
    /// `attribute_weight` of the options.
    pub weight: f64,
    pub has_uv: bool,
    /// Soft normal wedges (None without normals).
    pub normals: Option<NormalWedges>,
    pub materials: Option<Materials>,
    pub groups: Option<Groups>,
    /// Seam kind per vertex (`seams.rs`), kept current by the collapses.
    pub kind: Vec<Kind>,
}

/// A corner's key while welding: value, material, group, smoothing class.
struct KeyOf<'a> {
    mesh: &'a Mesh,
    layout: &'a Layout,
    class: Option<Vec<u32>>,
    /// Per channel, the largest difference welded (0: equal values only).
    tolerance: Vec<f64>,
}

impl KeyOf<'_> {
    fn tag(&self, c: usize) -> [u32; 3] {
        let f = c / 3;
        [
            self.mesh.materials.as_ref().map_or(0, |m| m.face[f]),
            self.mesh.groups.as_ref().map_or(0, |g| g.face[f]),
            self.class.as_ref().map_or(0, |cl| cl[c]),
        ]
    }
}

impl CornerAttributes {
    /// Weld the corners of `mesh` into wedges; None for a mesh without attributes.
    /// `local` maps a vertex to its local (diagonal 1) position.
    pub fn build(
        mesh: &Mesh,
        topo: Connectivity,
        weights: AttributeWeights,
        local: impl Fn(u32) -> [f64; 3],
    ) -> Result<Option<Self>, QemError> {
        if !mesh.has_attributes() {
            return Ok(None);
        }
        let nf = mesh.faces.len();
        check_wedges("normal", mesh.normals.as_ref(), nf)?;
        let layout = Layout::of(mesh)?;
        if mesh.materials.as_ref().is_some_and(|m| m.face.len() != nf) {
            return Err(QemError::BadAttribute { stream: "material", why: "not one slot per face" });
        }
        if mesh.groups.as_ref().is_some_and(|g| g.face.len() != nf) {
            return Err(QemError::BadAttribute { stream: "group", why: "not one group per face" });
        }
        let class = mesh.normals.as_ref().map(|_| crease_classes(mesh, topo, weights.cos_crease));
        let tolerance = if weights.permissive {
            layout.ranges(mesh).into_iter().map(|r| PERMISSIVE_TOLERANCE * r).collect()
        } else {
            vec![0.0; layout.dim]
        };
        let key = KeyOf { mesh, layout: &layout, class, tolerance };
        let (corner, value, wedges) = weld(&key, topo.lists);
        let channels = if weights.uv > 0.0 && layout.has_uv { 2 } else { 0 };
        let dim = layout.dim;
        let mut quadric = AttributeQuadrics::new(wedges, channels);
        if channels > 0 {
            for (f, t) in topo.faces.iter().enumerate().filter(|(f, _)| topo.alive[*f]) {
                let Some(frame) = FaceFrame::new(t.map(&local)) else { continue };
                let w = [corner[3 * f], corner[3 * f + 1], corner[3 * f + 2]];
                for ch in 0..channels {
                    let grad = frame.gradient(w.map(|w| value[w as usize * dim + UV + ch]));
                    for &wk in &w {
                        quadric.add_gradient(wk, ch, grad, 1.0);
                    }
                }
            }
        }
        let normals = mesh.normals.as_ref().map(|_| NormalWedges::build(mesh, topo, weights.normal, &local));
        Ok(Some(CornerAttributes {
            wedges,
            corner,
            value,
            quadric,
            weight: weights.uv,
            has_uv: layout.has_uv,
            layout,
            normals,
            materials: mesh.materials.clone(),
            groups: mesh.groups.clone(),
            kind: Vec::new(),
        }))
    }

    pub fn bytes(&self) -> usize {
        self.corner.capacity() * 4
            + self.kind.capacity()
            + self.value.capacity() * 8
            + self.quadric.bytes()
            + self.normals.as_ref().map_or(0, NormalWedges::bytes)
    }

    /// Hint the cache to fetch what an edge cost reads of corner `c`'s vertex `x`: its
    /// seam kind, normal split and the quadrics of the corner's wedges (hints only).
    #[inline]
    pub fn prefetch_corner(&self, c: u32, x: u32) {
        prefetch_ptr(self.kind.as_ptr().wrapping_add(x as usize) as *const u8);
        if self.quadric.channels() > 0 {
            self.quadric.prefetch(self.corner[c as usize]);
        }
        if let Some(nw) = &self.normals {
            prefetch_ptr(nw.split.as_ptr().wrapping_add(x as usize) as *const u8);
            if nw.quadric.channels() > 0 {
                nw.quadric.prefetch(nw.corner[c as usize]);
            }
        }
    }

    /// Hint the cache to fetch the wedge ids of face `f`'s corners (hints only).
    #[inline]
    pub fn prefetch_face_wedges(&self, f: u32) {
        prefetch(&self.corner[3 * f as usize]);
        if let Some(nw) = &self.normals {
            prefetch(&nw.corner[3 * f as usize]);
        }
    }

    /// The value of key wedge `w`.
    #[inline]
    pub fn val(&self, w: u32) -> &[f64] {
        let d = self.layout.dim;
        &self.value[w as usize * d..(w as usize + 1) * d]
    }

    /// The UV of key wedge `w` (zeros without UVs).
    #[inline]
    pub fn uv(&self, w: u32) -> [f64; 2] {
        if self.has_uv {
            let v = self.val(w);
            [v[UV], v[UV + 1]]
        } else {
            [0.0; 2]
        }
    }

    /// The UV a merged wedge takes at edge parameter `t`.
    #[inline]
    pub fn lerp_uv(&self, kept: u32, removed: u32, t: f64) -> [f64; 2] {
        let (a, b) = (self.uv(kept), self.uv(removed));
        [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
    }

    /// May the wedge pairs merge? (Their dominant skin joints agree.)
    pub fn pairs_allowed(&self, pairs: &[(u32, u32)]) -> bool {
        pairs.iter().all(|&(k, r)| self.layout.same_dominant_joint(self.val(k), self.val(r)))
    }

    /// Weighted UV attribute error of merging the key wedge pairs `(kept, removed)` with
    /// the kept vertex at local `x` and edge parameter `t` (0 when the weight is 0).
    pub fn cost(&self, pairs: &[(u32, u32)], x: [f64; 3], t: f64) -> f64 {
        if self.quadric.channels() == 0 {
            return 0.0;
        }
        let mut e = 0.0;
        for (i, &(k, r)) in pairs.iter().enumerate() {
            if !pairs[..i].contains(&(k, r)) {
                e += self.quadric.eval_pair(k, r, x, &self.lerp_uv(k, r, t));
            }
        }
        self.weight * e
    }

    /// Merge the key wedge pairs of a collapse (values and quadrics); the corners are
    /// relabelled by the caller.
    pub fn merge(&mut self, pairs: &[(u32, u32)], t: f64) {
        let d = self.layout.dim;
        let mut out = vec![0.0; d];
        for (i, &(k, r)) in pairs.iter().enumerate() {
            if pairs[..i].contains(&(k, r)) || k == r {
                continue;
            }
            if d > 0 {
                self.layout.merge(self.val(k), self.val(r), t, &mut out);
                self.value[k as usize * d..(k as usize + 1) * d].copy_from_slice(&out);
            }
            if self.quadric.channels() > 0 {
                self.quadric.merge(k, r);
            }
        }
    }

    /// Fill the attribute streams of the compacted `mesh`, whose faces are the input faces
    /// `face_birth`.
    pub fn write_to(&self, mesh: &mut Mesh, face_birth: &[u32]) {
        let mut uv = Stream::<2>::default();
        let mut nor = Stream::<3>::default();
        let mut extra: Vec<(Attribute, HashMap<Vec<u64>, u32>)> =
            self.layout.streams.iter().map(|s| (Layout::empty_attribute(s), HashMap::new())).collect();
        let mut scratch = Vec::new();
        for &f in face_birth {
            let w = [0, 1, 2].map(|k| self.corner[3 * f as usize + k]);
            if self.has_uv {
                uv.push(w.map(|w| self.uv(w)));
            }
            if let Some(n) = &self.normals {
                nor.push([0, 1, 2].map(|k| n.output(n.corner[3 * f as usize + k])));
            }
            for (s, (a, index)) in self.layout.streams.iter().zip(extra.iter_mut()) {
                let ids = w.map(|w| {
                    scratch.clear();
                    self.layout.output(s, self.val(w), &mut scratch);
                    let key: Vec<u64> = scratch.iter().map(|x| (x + 0.0).to_bits()).collect();
                    *index.entry(key).or_insert_with(|| {
                        a.values.extend_from_slice(&scratch);
                        (a.values.len() / a.dim - 1) as u32
                    })
                });
                a.corners.push(ids);
            }
        }
        mesh.uv = self.has_uv.then_some(uv.out);
        mesh.normals = self.normals.as_ref().map(|_| nor.out);
        mesh.materials = self.materials.as_ref().map(|m| Materials {
            names: m.names.clone(),
            face: face_birth.iter().map(|&f| m.face[f as usize]).collect(),
            source: m.source.clone(),
        });
        mesh.groups = self.groups.as_ref().map(|g| Groups {
            names: g.names.clone(),
            face: face_birth.iter().map(|&f| g.face[f as usize]).collect(),
        });
        mesh.extra = extra.into_iter().map(|(a, _)| a).collect();
    }
}

/// Per vertex, its corners welded into key wedges: (corner -> wedge, wedge values, wedges).
fn weld(key: &KeyOf, lists: &CornerLists) -> (Vec<u32>, Vec<f64>, usize) {
    let dim = key.layout.dim;
    let mut corner = vec![u32::MAX; 3 * key.mesh.faces.len()];
    let mut value: Vec<f64> = Vec::new();
    let mut tags: Vec<[u32; 3]> = Vec::new();
    let mut x = Vec::with_capacity(dim);
    for v in 0..key.mesh.positions.len() as u32 {
        let first = tags.len();
        for &c in lists.get(v) {
            let (f, k) = ((c / 3) as usize, (c % 3) as usize);
            x.clear();
            key.layout.push_corner(key.mesh, f, k, &mut x);
            let tag = key.tag(c as usize);
            let same = |w: usize| {
                tags[w] == tag
                    && value[w * dim..(w + 1) * dim]
                        .iter()
                        .zip(&x)
                        .zip(&key.tolerance)
                        .all(|((a, b), t)| (a - b).abs() <= *t)
            };
            corner[c as usize] = match (first..tags.len()).find(|&w| same(w)) {
                Some(w) => w as u32,
                None => {
                    value.extend_from_slice(&x);
                    tags.push(tag);
                    (tags.len() - 1) as u32
                }
            };
        }
    }
    let wedges = tags.len();
    (corner, value, wedges)
}

/// One output stream being compacted: equal values (bitwise) stored once, first use first.
#[derive(Default)]
struct Stream<const N: usize> {
    out: Wedges<N>,
    index: HashMap<[u64; N], u32>,
}

impl<const N: usize> Stream<N> {
    fn push(&mut self, corners: [[f64; N]; 3]) {
        let ids = corners.map(|x| {
            let key = x.map(f64::to_bits);
            *self.index.entry(key).or_insert_with(|| {
                self.out.values.push(x);
                (self.out.values.len() - 1) as u32
            })
        });
        self.out.corners.push(ids);
    }
}

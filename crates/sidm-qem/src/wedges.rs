//! Per-corner attributes travelling through the collapses (issue 6): UV and normal wedges
//! and the face's material slot, welded into one attribute *key* per corner.
//!
//! ```text
//! build:     per vertex, corners in ascending order: key = (uv value, normal value,
//!            material slot), equal values welded (by value, not by source index)
//!            -> wedge ids; UV attribute quadrics of every face added to its 3 wedges
//! collapse:  kept k <- removed r, dying faces fl (fr):
//!            pair (wedge of k, wedge of r) per dying face (the same side of the edge)
//!            every surviving corner of r: its wedge -> the kept wedge of its pair
//!            per pair: value(k) = (1-t)·value(k) + t·value(r), Q(k) += Q(r)
//!            t = edge parameter of the new position: clamp(((x-p_k)·(p_r-p_k)) / |p_r-p_k|², 0, 1)
//! output:    wedges of the live faces in first-use order; per stream, equal values once;
//!            normals renormalised
//! ```
//!
//! The seam rules (`seams.rs`) guarantee that every surviving key of the removed vertex has
//! a pair. The edge-parameter interpolation keeps each value on the segment between two
//! values of the same chart, so a wedge never leaves its input chart's UV bounding box.

use crate::attribute_quadric::AttributeQuadrics;
use crate::corner_lists::CornerLists;
use crate::QemError;
use sidm_mesh::{Materials, Mesh, Wedges};
use std::collections::HashMap;

/// Channel slots of a wedge value: UV in 0..2, normal in 2..5.
pub(crate) const UV: usize = 0;
pub(crate) const NORMAL: usize = 2;

/// Attribute state of the decimator (present when the mesh has UVs, normals or materials).
#[derive(Debug, Clone)]
pub(crate) struct CornerAttributes {
    /// Corner `3f + k` -> wedge id.
    pub corner: Vec<u32>,
    /// Per wedge: UV in `[0..2]`, normal in `[2..5]` (zero when absent).
    pub value: Vec<[f64; 5]>,
    /// The value slots the cost uses (UV when present), in order.
    pub slots: Vec<usize>,
    /// Attribute quadrics per wedge (no channels when `weight == 0` or without UVs).
    pub quadric: AttributeQuadrics,
    /// `attribute_weight` of the options.
    pub weight: f64,
    pub has_uv: bool,
    pub has_normals: bool,
    pub materials: Option<Materials>,
}

impl CornerAttributes {
    /// Weld the corners of `mesh` into wedges; None for a mesh without attributes.
    /// `local` maps a vertex to its local (diagonal 1) position.
    pub fn build(
        mesh: &Mesh,
        lists: &CornerLists,
        weight: f64,
        local: impl Fn(u32) -> [f64; 3],
    ) -> Result<Option<Self>, QemError> {
        if mesh.uv.is_none() && mesh.normals.is_none() && mesh.materials.is_none() {
            return Ok(None);
        }
        let nf = mesh.faces.len();
        check_stream("uv", mesh.uv.as_ref(), nf)?;
        check_stream("normal", mesh.normals.as_ref(), nf)?;
        if let Some(m) = &mesh.materials {
            if m.face.len() != nf {
                return Err(QemError::BadAttribute { stream: "material", why: "not one slot per face" });
            }
        }
        let value_of = |c: usize| {
            let (f, k) = (c / 3, c % 3);
            let mut x = [0.0; 5];
            if let Some(w) = &mesh.uv {
                x[UV..UV + 2].copy_from_slice(&w.corner(f, k));
            }
            if let Some(w) = &mesh.normals {
                x[NORMAL..NORMAL + 3].copy_from_slice(&w.corner(f, k));
            }
            x
        };
        let material_of = |c: usize| mesh.materials.as_ref().map_or(0, |m| m.face[c / 3]);
        let mut corner = vec![u32::MAX; 3 * nf];
        let mut value: Vec<[f64; 5]> = Vec::new();
        let mut material: Vec<u32> = Vec::new();
        for v in 0..mesh.positions.len() as u32 {
            let first = value.len();
            for &c in lists.get(v) {
                let (x, m) = (value_of(c as usize), material_of(c as usize));
                let found = (first..value.len()).find(|&w| value[w] == x && material[w] == m);
                corner[c as usize] = match found {
                    Some(w) => w as u32,
                    None => {
                        value.push(x);
                        material.push(m);
                        (value.len() - 1) as u32
                    }
                };
            }
        }
        // The cost uses the UV channels only. Normals are interpolated and their seams kept,
        // but their quadric (a normal's deviation grows like curvature × edge, a
        // position's like curvature × edge²) drowned the geometry at every weight that
        // changed anything: human_neutral at 10 %, mean collapse error +17 % at an
        // effective weight of 1e-4, with a larger mean normal drift, not a smaller one.
        let slots: Vec<usize> = if mesh.uv.is_some() { (UV..UV + 2).collect() } else { Vec::new() };
        let channels = if weight > 0.0 { slots.len() } else { 0 };
        let mut quadric = AttributeQuadrics::new(value.len(), channels);
        if channels > 0 {
            for (f, t) in mesh.faces.iter().enumerate() {
                let p = t.map(&local);
                let w = [corner[3 * f], corner[3 * f + 1], corner[3 * f + 2]];
                for (ch, &s) in slots.iter().enumerate() {
                    let vals = w.map(|w| value[w as usize][s]);
                    for &wk in &w {
                        quadric.add_face(wk, ch, p, vals, 1.0);
                    }
                }
            }
        }
        Ok(Some(CornerAttributes {
            corner,
            value,
            slots,
            quadric,
            weight,
            has_uv: mesh.uv.is_some(),
            has_normals: mesh.normals.is_some(),
            materials: mesh.materials.clone(),
        }))
    }

    pub fn bytes(&self) -> usize {
        self.corner.capacity() * 4 + self.value.capacity() * 40 + self.quadric.bytes()
    }

    /// The values the channels of a merged wedge take at edge parameter `t`.
    #[inline]
    pub fn lerp(&self, kept: u32, removed: u32, t: f64) -> [f64; 5] {
        let (a, b) = (self.value[kept as usize], self.value[removed as usize]);
        let mut x = [0.0; 5];
        for k in 0..5 {
            x[k] = a[k] + t * (b[k] - a[k]);
        }
        x
    }

    /// Weighted attribute error of merging the wedge pairs `(kept, removed)` with the
    /// kept vertex at local `x` and edge parameter `t` (0 when the weight is 0).
    pub fn cost(&self, pairs: &[(u32, u32)], x: [f64; 3], t: f64) -> f64 {
        if self.quadric.channels() == 0 {
            return 0.0;
        }
        let mut e = 0.0;
        let mut a = [0.0; 5];
        for (i, &(k, r)) in pairs.iter().enumerate() {
            if pairs[..i].contains(&(k, r)) {
                continue;
            }
            let v = self.lerp(k, r, t);
            for (ch, &s) in self.slots.iter().enumerate() {
                a[ch] = v[s];
            }
            e += self.quadric.eval_pair(k, r, x, &a[..self.slots.len()]);
        }
        self.weight * e
    }

    /// Merge the wedge pairs of a collapse (values and quadrics); the corners are
    /// relabelled by the caller.
    pub fn merge(&mut self, pairs: &[(u32, u32)], t: f64) {
        for (i, &(k, r)) in pairs.iter().enumerate() {
            if pairs[..i].contains(&(k, r)) {
                continue;
            }
            self.value[k as usize] = self.lerp(k, r, t);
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
        for &f in face_birth {
            let w = [0, 1, 2].map(|k| self.corner[3 * f as usize + k] as usize);
            if self.has_uv {
                uv.push(w.map(|w| [self.value[w][UV], self.value[w][UV + 1]]));
            }
            if self.has_normals {
                nor.push(w.map(|w| {
                    let n = [self.value[w][NORMAL], self.value[w][NORMAL + 1], self.value[w][NORMAL + 2]];
                    let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                    if l > 0.0 && l.is_finite() {
                        [n[0] / l, n[1] / l, n[2] / l]
                    } else {
                        n
                    }
                }));
            }
        }
        mesh.uv = self.has_uv.then_some(uv.out);
        mesh.normals = self.has_normals.then_some(nor.out);
        mesh.materials = self.materials.as_ref().map(|m| Materials {
            names: m.names.clone(),
            face: face_birth.iter().map(|&f| m.face[f as usize]).collect(),
            source: m.source.clone(),
        });
    }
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

fn check_stream<const N: usize>(
    stream: &'static str,
    w: Option<&Wedges<N>>,
    nf: usize,
) -> Result<(), QemError> {
    let Some(w) = w else { return Ok(()) };
    if w.corners.len() != nf {
        return Err(QemError::BadAttribute { stream, why: "not one corner triple per face" });
    }
    if w.corners.iter().flatten().any(|&i| i as usize >= w.values.len()) {
        return Err(QemError::BadAttribute { stream, why: "corner index out of range" });
    }
    if w.values.iter().flatten().any(|x| !x.is_finite()) {
        return Err(QemError::BadAttribute { stream, why: "non-finite value" });
    }
    Ok(())
}

//! Attributes through the parallel first phase (`partition.rs`, issue 19): the whole
//! mesh's wedges are split into the parts and gathered again for the second phase.
//!
//! ```text
//! split(part faces):  every wedge a part's corners use (its own vertices' and the seam
//!                     vertices' around it), renumbered in first-use order; values and
//!                     quadrics copied; the local -> whole id map kept
//! parts run:          a collapse merges wedges of two non-seam vertices only, so a seam
//!                     vertex's wedges stay the whole mesh's in every part
//! gather(live faces): per corner, the part's wedge -> its whole id -> one id of the second
//!                     phase (first use first; a seam wedge seen in several parts is the
//!                     same, untouched), values and quadrics copied from that part
//! ```

use crate::attribute_quadric::AttributeQuadrics;
use crate::flags::NONE;
use crate::normal_wedges::NormalWedges;
use crate::wedges::CornerAttributes;
use sidm_mesh::{Groups, Materials};

/// A part's wedge ids in the whole mesh's.
#[derive(Debug, Clone, Default)]
pub(crate) struct WedgeIds {
    pub key: Vec<u32>,
    pub normal: Vec<u32>,
}

/// Renumbers ids of a whole-mesh array in first-use order.
struct Renumber {
    local: Vec<u32>,
    whole: Vec<u32>,
}

impl Renumber {
    fn new(n: usize) -> Self {
        Renumber { local: vec![NONE; n], whole: Vec::new() }
    }
    fn id(&mut self, w: u32) -> u32 {
        let l = &mut self.local[w as usize];
        if *l == NONE {
            *l = self.whole.len() as u32;
            self.whole.push(w);
        }
        *l
    }
}

impl AttributeQuadrics {
    /// The quadrics of `ids` of `self`, in that order.
    pub fn select(&self, ids: impl Iterator<Item = u32>) -> AttributeQuadrics {
        let mut out = AttributeQuadrics::new(0, self.channels());
        for w in ids {
            out.push_from(self, w);
        }
        out
    }
}

impl CornerAttributes {
    /// The wedges of the faces `faces` (whole-mesh ids, in the part's order: part face `i`
    /// is `faces[i]`), and their whole-mesh ids.
    pub fn split(&self, faces: &[u32]) -> (CornerAttributes, WedgeIds) {
        let mut key = Renumber::new(self.wedges);
        let corner: Vec<u32> = faces
            .iter()
            .flat_map(|&f| (0..3).map(move |k| 3 * f as usize + k))
            .map(|c| key.id(self.corner[c]))
            .collect();
        let d = self.layout.dim;
        let mut value = Vec::with_capacity(key.whole.len() * d);
        for &w in &key.whole {
            value.extend_from_slice(self.val(w));
        }
        let quadric = self.quadric.select(key.whole.iter().copied());
        let (normals, normal_ids) = match &self.normals {
            Some(nw) => {
                let (n, ids) = nw.split(faces);
                (Some(n), ids)
            }
            None => (None, Vec::new()),
        };
        let part = CornerAttributes {
            wedges: key.whole.len(),
            corner,
            value,
            layout: self.layout.clone(),
            quadric,
            weight: self.weight,
            has_uv: self.has_uv,
            normals,
            materials: self.materials.as_ref().map(|m| select_materials(m, faces)),
            groups: self
                .groups
                .as_ref()
                .map(|g| Groups { names: g.names.clone(), face: pick(&g.face, faces) }),
            kind: Vec::new(),
        };
        (part, WedgeIds { key: key.whole, normal: normal_ids })
    }

    /// The second phase's attributes: `faces[j] = (part, part face, whole face)` for every
    /// live face `j`, with the parts' attributes and ids. `whole` gives the counts of the
    /// whole mesh's wedges and its per-face materials and groups.
    pub fn gather(
        whole: &CornerAttributes,
        parts: &[(&CornerAttributes, &WedgeIds)],
        faces: &[(u32, u32, u32)],
    ) -> Self {
        let mut key = Renumber::new(whole.wedges);
        let mut from: Vec<(u32, u32)> = Vec::new();
        let mut corner = Vec::with_capacity(3 * faces.len());
        for &(p, lf, _) in faces {
            let (a, ids) = parts[p as usize];
            for k in 0..3 {
                let lw = a.corner[3 * lf as usize + k];
                let before = key.whole.len();
                corner.push(key.id(ids.key[lw as usize]));
                if key.whole.len() > before {
                    from.push((p, lw));
                }
            }
        }
        let d = whole.layout.dim;
        let mut value = Vec::with_capacity(from.len() * d);
        let mut quadric = AttributeQuadrics::new(0, whole.quadric.channels());
        for &(p, lw) in &from {
            value.extend_from_slice(parts[p as usize].0.val(lw));
            quadric.push_from(&parts[p as usize].0.quadric, lw);
        }
        let normals = whole.normals.as_ref().map(|nw| NormalWedges::gather(nw, parts, faces));
        let whole_faces: Vec<u32> = faces.iter().map(|f| f.2).collect();
        CornerAttributes {
            wedges: key.whole.len(),
            corner,
            value,
            layout: whole.layout.clone(),
            quadric,
            weight: whole.weight,
            has_uv: whole.has_uv,
            normals,
            materials: whole.materials.as_ref().map(|m| select_materials(m, &whole_faces)),
            groups: whole
                .groups
                .as_ref()
                .map(|g| Groups { names: g.names.clone(), face: pick(&g.face, &whole_faces) }),
            kind: Vec::new(),
        }
    }
}

impl NormalWedges {
    /// The normal wedges of `faces` (whole-mesh ids), and their whole-mesh ids.
    fn split(&self, faces: &[u32]) -> (NormalWedges, Vec<u32>) {
        let mut ids = Renumber::new(self.value.len());
        let corner: Vec<u32> = faces
            .iter()
            .flat_map(|&f| (0..3).map(move |k| 3 * f as usize + k))
            .map(|c| ids.id(self.corner[c]))
            .collect();
        let value = ids.whole.iter().map(|&w| self.value[w as usize]).collect();
        let quadric = self.quadric.select(ids.whole.iter().copied());
        (NormalWedges { corner, value, quadric, weight: self.weight, split: Vec::new() }, ids.whole)
    }

    /// [`CornerAttributes::gather`]'s normal side.
    fn gather(
        whole: &NormalWedges,
        parts: &[(&CornerAttributes, &WedgeIds)],
        faces: &[(u32, u32, u32)],
    ) -> Self {
        let mut ids = Renumber::new(whole.value.len());
        let mut corner = Vec::with_capacity(3 * faces.len());
        let mut value = Vec::new();
        let mut quadric = AttributeQuadrics::new(0, whole.quadric.channels());
        for &(p, lf, _) in faces {
            let (a, wid) = parts[p as usize];
            let nw = a.normals.as_ref().expect("parts carry the normals");
            for k in 0..3 {
                let lw = nw.corner[3 * lf as usize + k];
                let before = ids.whole.len();
                corner.push(ids.id(wid.normal[lw as usize]));
                if ids.whole.len() > before {
                    value.push(nw.value[lw as usize]);
                    quadric.push_from(&nw.quadric, lw);
                }
            }
        }
        NormalWedges { corner, value, quadric, weight: whole.weight, split: Vec::new() }
    }
}

fn pick(per_face: &[u32], faces: &[u32]) -> Vec<u32> {
    faces.iter().map(|&f| per_face[f as usize]).collect()
}

fn select_materials(m: &Materials, faces: &[u32]) -> Materials {
    Materials { names: m.names.clone(), face: pick(&m.face, faces), source: m.source.clone() }
}

//! The channels of a wedge value (`wedges.rs`): the UV set of `Mesh::uv` first, then every
//! stream of `Mesh::extra` in order, and how each merges through a collapse.
//!
//! ```text
//! value = [u v | stream 0 channels | stream 1 channels | ...]        (dim numbers)
//! merge(k, r, t), per stream:
//!     Tangent      xyz = (1-t)·k + t·r, w = k's w (handedness stays ±1; xyz renormalised
//!                  on output)
//!     Joints(n)    with Weights(n) of the same n: the influence sets merged (skin.rs)
//!                  alone: k's joints (indices are not interpolated)
//!     anything else (UV, colours, more UV sets, weights alone, morph deltas, custom):
//!                  (1-t)·k + t·r
//! ```

use crate::skin::{SkinLayout, PER_SET};
use crate::QemError;
use sidm_mesh::{Attribute, Encoding, Mesh, Semantic, Wedges};

/// One stream of `Mesh::extra` inside the wedge value.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct StreamSlot {
    pub semantic: Semantic,
    pub encoding: Encoding,
    pub dim: usize,
    pub offset: usize,
    pub merge: Merge,
}

/// How a stream's channels merge.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Merge {
    Lerp,
    Tangent,
    /// Part of a joints/weights pair (merged by [`SkinLayout::merge`]).
    Skin,
    /// Kept from the surviving wedge.
    Keep,
}

/// Where every channel sits and how it merges.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Layout {
    /// Numbers per wedge value.
    pub dim: usize,
    /// `Mesh::uv` at offset 0.
    pub has_uv: bool,
    pub streams: Vec<StreamSlot>,
    pub skin: SkinLayout,
}

impl Layout {
    /// The layout of `mesh`'s UVs and further streams; checks every stream's shape.
    pub fn of(mesh: &Mesh) -> Result<Layout, QemError> {
        let nf = mesh.faces.len();
        check_wedges("uv", mesh.uv.as_ref(), nf)?;
        let mut l = Layout {
            dim: if mesh.uv.is_some() { 2 } else { 0 },
            has_uv: mesh.uv.is_some(),
            ..Default::default()
        };
        for a in &mesh.extra {
            check_attribute(a, nf)?;
            let merge = match a.semantic {
                Semantic::Tangent if a.dim == 4 => Merge::Tangent,
                Semantic::Joints(n) if a.dim == PER_SET && paired(mesh, &Semantic::Weights(n)) => Merge::Skin,
                Semantic::Weights(n) if a.dim == PER_SET && paired(mesh, &Semantic::Joints(n)) => Merge::Skin,
                Semantic::Joints(_) => Merge::Keep,
                _ => Merge::Lerp,
            };
            l.streams.push(StreamSlot {
                semantic: a.semantic.clone(),
                encoding: a.encoding,
                dim: a.dim,
                offset: l.dim,
                merge,
            });
            l.dim += a.dim;
        }
        for s in l.streams.iter().filter(|s| s.merge == Merge::Skin) {
            if let Semantic::Joints(n) = s.semantic {
                let w = l.streams.iter().find(|x| x.semantic == Semantic::Weights(n)).map(|x| x.offset);
                l.skin.sets.push((s.offset, w.expect("paired weights")));
            }
        }
        Ok(l)
    }

    /// Append corner `(f, k)`'s value to `out`.
    pub fn push_corner(&self, mesh: &Mesh, f: usize, k: usize, out: &mut Vec<f64>) {
        if let Some(w) = &mesh.uv {
            out.extend_from_slice(&w.corner(f, k));
        }
        for a in &mesh.extra {
            out.extend_from_slice(a.corner(f, k));
        }
    }

    /// `out = merge(k, r, t)` (the module doc's rules); `out` may not alias `k` or `r`.
    pub fn merge(&self, k: &[f64], r: &[f64], t: f64, out: &mut [f64]) {
        let lerp = |out: &mut [f64], a: usize, b: usize| {
            for i in a..b {
                out[i] = k[i] + t * (r[i] - k[i]);
            }
        };
        if self.has_uv {
            lerp(out, 0, 2);
        }
        for s in &self.streams {
            let (a, b) = (s.offset, s.offset + s.dim);
            match s.merge {
                Merge::Lerp => lerp(out, a, b),
                Merge::Tangent => {
                    lerp(out, a, a + 3);
                    out[a + 3] = k[a + 3];
                }
                Merge::Skin | Merge::Keep => out[a..b].copy_from_slice(&k[a..b]),
            }
        }
        if !self.skin.is_empty() {
            self.skin.merge(k, r, t, out);
        }
    }

    /// Does merging wedge values `k` and `r` keep the dominant joint? (Always without skin.)
    pub fn same_dominant_joint(&self, k: &[f64], r: &[f64]) -> bool {
        self.skin.is_empty() || self.skin.dominant(k) == self.skin.dominant(r)
    }

    /// A stream's channels of a value, made ready for output (tangent xyz renormalised).
    pub fn output(&self, s: &StreamSlot, x: &[f64], out: &mut Vec<f64>) {
        let c = &x[s.offset..s.offset + s.dim];
        if s.merge == Merge::Tangent {
            let l = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
            if l > 0.0 && l.is_finite() {
                out.extend_from_slice(&[c[0] / l, c[1] / l, c[2] / l, c[3]]);
                return;
            }
        }
        out.extend_from_slice(c);
    }

    /// An empty output stream of slot `s`.
    pub fn empty_attribute(s: &StreamSlot) -> Attribute {
        Attribute {
            semantic: s.semantic.clone(),
            encoding: s.encoding,
            dim: s.dim,
            values: Vec::new(),
            corners: Vec::new(),
        }
    }
}

fn paired(mesh: &Mesh, other: &Semantic) -> bool {
    mesh.attribute(other).is_some_and(|a| a.dim == PER_SET)
}

pub(crate) fn check_wedges<const N: usize>(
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

fn check_attribute(a: &Attribute, nf: usize) -> Result<(), QemError> {
    let stream = "extra";
    if !(1..=16).contains(&a.dim) || a.values.len() % a.dim != 0 {
        return Err(QemError::BadAttribute {
            stream,
            why: "channel count outside 1..=16 or values not a multiple of it",
        });
    }
    if a.corners.len() != nf {
        return Err(QemError::BadAttribute { stream, why: "not one corner triple per face" });
    }
    if a.corners.iter().flatten().any(|&i| i as usize >= a.len()) {
        return Err(QemError::BadAttribute { stream, why: "corner index out of range" });
    }
    if a.values.iter().any(|x| !x.is_finite()) {
        return Err(QemError::BadAttribute { stream, why: "non-finite value" });
    }
    Ok(())
}

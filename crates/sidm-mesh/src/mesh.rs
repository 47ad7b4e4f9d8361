//! The indexed mesh and its per-corner attribute streams.

/// A per-corner ("wedge") attribute stream: `values` holds the distinct attribute values,
/// `corners[f][k]` is the value index of corner `k` of face `f`. `corners` is parallel to
/// [`Mesh::faces`]. A position with several distinct values (a UV or normal seam) keeps
/// one position index, so seams never become open borders.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Wedges<const N: usize> {
    pub values: Vec<[f64; N]>,
    pub corners: Vec<[u32; 3]>,
}

impl<const N: usize> Wedges<N> {
    /// The attribute value of corner `k` of face `f`.
    #[inline]
    pub fn corner(&self, f: usize, k: usize) -> [f64; N] {
        self.values[self.corners[f][k] as usize]
    }
}

/// Per-face material assignment (OBJ `usemtl`, glTF primitive `material`). A material
/// boundary is treated like an attribute seam by the decimator.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Materials {
    /// One entry per material slot, in order of first use: the OBJ `usemtl` name or the
    /// glTF material's name (`material_<index>` when it has none).
    pub names: Vec<String>,
    /// `face[f]` indexes `names`; parallel to [`Mesh::faces`].
    pub face: Vec<u32>,
    /// Format-specific definitions the writers carry over (OBJ `mtllib` file names, the
    /// glTF material objects as JSON text); opaque to everything but sidm-io.
    pub source: MaterialSource,
}

/// Where the material definitions came from, kept so a writer can re-emit them.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum MaterialSource {
    /// Names only (a mesh built in code, or a format without material definitions).
    #[default]
    Names,
    /// OBJ: the `mtllib` file names, as written in the source (relative to its folder).
    Obj { libraries: Vec<String> },
    /// glTF: per slot, the source material object as JSON text, and the source file's
    /// `textures`/`images`/`samplers` arrays as JSON text (image URIs made absolute,
    /// embedded images turned into data URIs, so the writers can re-emit them anywhere).
    Gltf { materials: Vec<String>, textures: String, images: String, samplers: String },
}

/// Per-face part labels: OBJ `o` / `g` groups. A group boundary is kept like a material
/// boundary (a seam for the decimator), and writers re-emit the groups.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Groups {
    /// One entry per group, in order of first use: `o NAME` / `g NAME` as written (`g a b`
    /// keeps `a b`).
    pub names: Vec<String>,
    /// `face[f]` indexes `names`; parallel to [`Mesh::faces`].
    pub face: Vec<u32>,
}

/// What a further per-corner stream ([`Attribute`]) means. The decimator carries every
/// kind through collapses (interpolated with the edge parameter of the new position, like
/// UVs), except where said.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Semantic {
    /// Vertex colour `n` (glTF `COLOR_n`, PLY red/green/blue[/alpha], OBJ `v x y z r g b`):
    /// 3 (RGB) or 4 (RGBA) channels in `[0, 1]` (normalized integers decoded).
    Color(u32),
    /// Texture coordinates `n >= 1` (glTF `TEXCOORD_n`; set 0 is [`Mesh::uv`]).
    TexCoord(u32),
    /// glTF `TANGENT`: xyz unit tangent and w = ±1 handedness (4 channels).
    Tangent,
    /// glTF `JOINTS_n`: 4 joint indices stored as integer-valued f64. Not interpolated:
    /// a joint set and its [`Semantic::Weights`] of the same `n` travel together.
    Joints(u32),
    /// glTF `WEIGHTS_n`: 4 skin weights, paired with [`Semantic::Joints`] of the same `n`.
    Weights(u32),
    /// Morph target `t`'s position deltas (3 channels).
    MorphPosition(u32),
    /// Morph target `t`'s normal deltas (3 channels).
    MorphNormal(u32),
    /// Morph target `t`'s tangent deltas (3 channels).
    MorphTangent(u32),
    /// Any other named attribute (glTF `_NAME`), carried by value.
    Custom(String),
}

/// How a stream was stored in the source, so a writer can store it the same way. Opaque
/// to everything but the readers and writers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Encoding {
    #[default]
    F32,
    /// Unsigned / signed integers normalized to `[0, 1]` / `[-1, 1]`.
    U8Norm,
    U16Norm,
    I8Norm,
    I16Norm,
    /// Plain integers (joint indices).
    U8,
    U16,
}

/// A further per-corner stream, like [`Wedges`] with a run-time channel count: `values`
/// holds `dim` numbers per distinct value, `corners[f][k]` is the value index of corner
/// `k` of face `f` (parallel to [`Mesh::faces`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Attribute {
    pub semantic: Semantic,
    pub encoding: Encoding,
    /// Channels per value, 1..=16.
    pub dim: usize,
    /// `dim` numbers per value, value-major.
    pub values: Vec<f64>,
    pub corners: Vec<[u32; 3]>,
}

impl Attribute {
    /// Number of distinct values.
    pub fn len(&self) -> usize {
        self.values.len().checked_div(self.dim).unwrap_or(0)
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Value `i`.
    #[inline]
    pub fn value(&self, i: usize) -> &[f64] {
        &self.values[i * self.dim..(i + 1) * self.dim]
    }
    /// The value of corner `k` of face `f`.
    #[inline]
    pub fn corner(&self, f: usize, k: usize) -> &[f64] {
        self.value(self.corners[f][k] as usize)
    }
}

/// An indexed triangle mesh.
///
/// Invariants after [`crate::clean`]: every coordinate is finite, every face index is
/// `< positions.len()`, no face repeats an index, no two faces use the same vertex set,
/// and attribute streams (if present) have one corner triple per face with indices in
/// range. Vertices may be unreferenced (they keep their file position so per-vertex
/// outputs stay in file order).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    pub positions: Vec<[f64; 3]>,
    pub faces: Vec<[u32; 3]>,
    /// Texture coordinates per corner (OBJ `vt`, glTF `TEXCOORD_0`).
    pub uv: Option<Wedges<2>>,
    /// Normals per corner (OBJ `vn`, glTF `NORMAL`).
    pub normals: Option<Wedges<3>>,
    /// Material per face, when the source has more than none.
    pub materials: Option<Materials>,
    /// Part (OBJ `o` / `g` group) per face, when the source names any.
    pub groups: Option<Groups>,
    /// Further per-corner streams (vertex colours, more UV sets, tangents, skin joints and
    /// weights, morph target deltas, custom attributes), in the source's order.
    pub extra: Vec<Attribute>,
}

/// Axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    pub min: [f64; 3],
    pub max: [f64; 3],
}

impl Aabb {
    pub fn diagonal(&self) -> f64 {
        let d = [self.max[0] - self.min[0], self.max[1] - self.min[1], self.max[2] - self.min[2]];
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
    }
    pub fn center(&self) -> [f64; 3] {
        [
            0.5 * (self.min[0] + self.max[0]),
            0.5 * (self.min[1] + self.max[1]),
            0.5 * (self.min[2] + self.max[2]),
        ]
    }
}

impl Mesh {
    pub fn new(positions: Vec<[f64; 3]>, faces: Vec<[u32; 3]>) -> Self {
        Mesh { positions, faces, ..Default::default() }
    }

    /// True when the mesh carries anything beyond positions and faces (UVs, normals,
    /// materials, groups or further streams).
    pub fn has_attributes(&self) -> bool {
        self.uv.is_some()
            || self.normals.is_some()
            || self.materials.is_some()
            || self.groups.is_some()
            || !self.extra.is_empty()
    }

    /// The further stream of `semantic`, if present.
    pub fn attribute(&self, semantic: &Semantic) -> Option<&Attribute> {
        self.extra.iter().find(|a| &a.semantic == semantic)
    }

    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    pub fn face_count(&self) -> usize {
        self.faces.len()
    }

    /// `used[v]` is true when some face refers to `v`.
    pub fn used_vertices(&self) -> Vec<bool> {
        let mut used = vec![false; self.positions.len()];
        for f in &self.faces {
            for &v in f {
                used[v as usize] = true;
            }
        }
        used
    }

    /// Bounding box of the vertices used by faces (SPEC §3: unreferenced vertices do not
    /// count). `None` for a mesh without faces.
    pub fn bbox(&self) -> Option<Aabb> {
        let used = self.used_vertices();
        let mut it = self.positions.iter().zip(&used).filter(|(_, &u)| u).map(|(p, _)| p);
        let first = *it.next()?;
        let mut b = Aabb { min: first, max: first };
        for p in it {
            for (k, &x) in p.iter().enumerate() {
                b.min[k] = b.min[k].min(x);
                b.max[k] = b.max[k].max(x);
            }
        }
        Some(b)
    }

    /// Bounding-box diagonal of the used vertices (0 for a mesh without faces).
    pub fn diagonal(&self) -> f64 {
        self.bbox().map_or(0.0, |b| b.diagonal())
    }
}

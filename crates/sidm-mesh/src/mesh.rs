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
        Mesh { positions, faces, uv: None, normals: None, materials: None }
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

//! Mesh I/O for sidm (SPEC §1 "Mesh input", §6 atomic outputs): OBJ, PLY (ascii, binary
//! little/big endian), glTF 2.0 (`.gltf`, `.glb`) and STL, chosen by extension.
//!
//! ```text
//! read_mesh(path)  = decode(Format::from_path(path), bytes(path))   // raw, fan-triangulated
//! load_mesh(path)  = sidm_mesh::clean(read_mesh(path))              // errors mapped to file:line
//! write_mesh(path) = write_atomic(path, encode(format, mesh))       // temp file + rename
//! ```
//!
//! Conventions shared by all readers:
//! * positions keep file order (OBJ: the k-th `v` record is vertex k; unreferenced vertices
//!   are kept); polygons are fan-triangulated (v0, vk, vk+1);
//! * UVs and normals are per-corner [`sidm_mesh::Wedges`]; a stream that only some faces
//!   give is dropped (see [`read_mesh_with_notes`] for the note);
//! * non-finite coordinates, out-of-range or invalid indices, truncated or empty files are
//!   an [`IoError`] whose one-line `Display` names the file (and the line for text formats).
//!
//! * material slots ([`sidm_mesh::Materials`]): OBJ `usemtl`/`mtllib`, glTF primitive
//!   materials (every primitive, mesh and node merged into one mesh); `None` without any;
//! * parts ([`sidm_mesh::Groups`]): OBJ `o` / `g`; vertex colours (a
//!   [`sidm_mesh::Semantic::Color`] stream): OBJ `v x y z r g b`, PLY red/green/blue[/alpha].
//!
//! Format specifics are in the module docs: `obj_read` (why not tobj, `usemtl`), `obj_write`,
//! `ply_read`, `gltf_read` (node transforms, welding, materials), `gltf_write` (primitives
//! per slot, textures), `gltf_lod` (MSFT_lod chains), `stl`.

mod atomic;
mod base64;
mod error;
mod format;
mod gltf_accessor;
mod gltf_bin;
mod gltf_lod;
mod gltf_primitive;
mod gltf_read;
mod gltf_scene;
mod gltf_scene_write;
mod gltf_source;
mod gltf_transform;
mod gltf_write;
mod meshopt_decode;
mod meshopt_encode;
mod meshopt_words;
mod obj_read;
mod obj_write;
mod per_vertex;
mod ply_header;
mod ply_read;
mod ply_write;
mod stl;
mod tangents;
mod weld;
mod welded_mesh;

pub use atomic::write_atomic;
pub use error::IoError;
pub use format::Format;
pub use gltf_lod::write_gltf_lods;
pub use gltf_scene::{read_gltf_scene, read_gltf_scene_bytes, GltfScene, SceneMesh, SceneNode};
pub use gltf_scene_write::{write_gltf_scene, write_gltf_scene_lods, SceneWriteOptions};
pub use gltf_transform::M4;
pub use ply_write::{PlyFormat, PlyOptions, PlyPrecision};
pub use tangents::generate_tangents;

use sidm_mesh::{CleanReport, Mesh, MeshError};
use std::path::Path;

/// Options of [`write_mesh_with`]. Only PLY has choices today; OBJ, glTF and STL ignore them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct WriteOptions {
    /// PLY encoding and coordinate precision (default: binary little endian, double).
    pub ply: PlyOptions,
}

/// Read a mesh file as it is: fan-triangulated, positions in file order, not cleaned
/// (repeated-index and duplicate faces are still there; see [`load_mesh`]).
pub fn read_mesh(path: &Path) -> Result<Mesh, IoError> {
    read_mesh_with_notes(path).map(|(m, _)| m)
}

/// [`read_mesh`], plus notes on what the reader skipped (non-triangle glTF primitives,
/// a UV stream only some faces give, short polygons, ...), one sentence each.
pub fn read_mesh_with_notes(path: &Path) -> Result<(Mesh, Vec<String>), IoError> {
    let format = Format::from_path(path)?;
    let bytes = read_bytes(path)?;
    decode(path, format, &bytes)
}

/// Decode a mesh from bytes already in memory, as [`read_mesh_with_notes`] does after
/// reading the file (the byte-level entry point of the fuzz targets). `path` only names the
/// file in errors and, for `.gltf`, is the folder external buffer URIs are relative to.
pub fn read_mesh_bytes(path: &Path, format: Format, bytes: &[u8]) -> Result<(Mesh, Vec<String>), IoError> {
    decode(path, format, bytes)
}

/// Read and clean a mesh (SPEC §1): [`read_mesh`] followed by [`sidm_mesh::clean`], with a
/// validation error mapped to the file and, for OBJ, the line of the offending record.
pub fn load_mesh(path: &Path) -> Result<(Mesh, CleanReport), IoError> {
    let format = Format::from_path(path)?;
    let bytes = read_bytes(path)?;
    let (mesh, _) = decode(path, format, &bytes)?;
    sidm_mesh::clean(mesh).map_err(|source| {
        let line = match (&source, format) {
            (MeshError::NonFinite { vertex, .. }, Format::Obj) => {
                obj_read::line_map(&bytes).and_then(|m| m.vertex.get(*vertex).map(|&l| l as usize))
            }
            (
                MeshError::IndexOutOfRange { face, .. } | MeshError::AttributeOutOfRange { face, .. },
                Format::Obj,
            ) => obj_read::line_map(&bytes).and_then(|m| m.face.get(*face).map(|&l| l as usize)),
            _ => None,
        };
        IoError::Mesh { path: path.to_path_buf(), line, source }
    })
}

/// Write `mesh` in the format named by the extension of `path`, atomically, with default
/// options ([`write_mesh_with`]).
pub fn write_mesh(path: &Path, mesh: &Mesh) -> Result<(), IoError> {
    write_mesh_with(path, mesh, &WriteOptions::default())
}

/// Write `mesh` atomically: the whole file is encoded in memory, written to a temporary
/// file in the target directory and renamed over `path`. On any failure the temporary file
/// is removed and an existing `path` is left untouched.
///
/// What each format keeps: OBJ everything but further streams (lossless, shortest
/// round-trip decimals; material slots as `usemtl` groups, `mtllib` names as in the source,
/// .mtl files not copied; groups as `g`; per-vertex colours as `v x y z r g b`); PLY
/// positions and faces (lossless with the default double precision) plus normals, UVs and
/// colours when they have no seams (PLY attributes are per vertex); glTF/GLB positions
/// as f32, UVs and normals (wedges are un-welded into glTF vertices, unreferenced vertices
/// are dropped), one primitive per material slot with the source's material objects and
/// textures; STL positions as f32, triangles only.
pub fn write_mesh_with(path: &Path, mesh: &Mesh, options: &WriteOptions) -> Result<(), IoError> {
    let format = Format::from_path(path)?;
    check_writable(path, mesh)?;
    let bytes = match format {
        Format::Obj => Ok(obj_write::encode_obj(mesh)),
        Format::Ply => Ok(ply_write::encode_ply(mesh, None, &options.ply)),
        Format::Gltf => gltf_write::encode_gltf(mesh, false, out_dir(path)),
        Format::Glb => gltf_write::encode_gltf(mesh, true, out_dir(path)),
        Format::Stl => Ok(stl::encode_stl(mesh)),
    }
    .map_err(|message| IoError::Unwritable { path: path.to_path_buf(), message })?;
    atomic::write_atomic(path, &bytes)
}

/// Write a PLY with one `uchar red, green, blue` colour per vertex (the saliency heat-map
/// export), atomically. `colors.len()` must equal `mesh.positions.len()`.
pub fn write_ply_colored(
    path: &Path,
    mesh: &Mesh,
    colors: &[[u8; 3]],
    options: &PlyOptions,
) -> Result<(), IoError> {
    check_writable(path, mesh)?;
    if colors.len() != mesh.positions.len() {
        return Err(IoError::Unwritable {
            path: path.to_path_buf(),
            message: format!("{} colours given for {} vertices", colors.len(), mesh.positions.len()),
        });
    }
    let bytes = ply_write::encode_ply(mesh, Some(colors), options);
    atomic::write_atomic(path, &bytes)
}

fn decode(path: &Path, format: Format, bytes: &[u8]) -> Result<(Mesh, Vec<String>), IoError> {
    match format {
        Format::Obj => obj_read::parse_obj(bytes).map_err(|f| f.into_io(path)),
        Format::Ply => ply_read::parse_ply(bytes).map_err(|f| f.into_io(path)),
        Format::Gltf | Format::Glb => gltf_read::read_gltf(path, bytes),
        Format::Stl => stl::parse_stl(bytes).map_err(|f| f.into_io(path)),
    }
}

fn out_dir(path: &Path) -> &Path {
    path.parent().unwrap_or(Path::new(""))
}

fn read_bytes(path: &Path) -> Result<Vec<u8>, IoError> {
    let read = |source| IoError::Read { path: path.to_path_buf(), source };
    let meta = std::fs::metadata(path).map_err(read)?;
    if meta.is_dir() {
        return Err(IoError::IsDirectory { path: path.to_path_buf() });
    }
    std::fs::read(path).map_err(read)
}

/// Writers index positions and wedges: refuse a mesh they would index out of range.
fn check_writable(path: &Path, mesh: &Mesh) -> Result<(), IoError> {
    let bad = |message: String| IoError::Unwritable { path: path.to_path_buf(), message };
    let n = mesh.positions.len();
    if let Some((f, _)) = mesh.faces.iter().enumerate().find(|(_, t)| t.iter().any(|&i| i as usize >= n)) {
        return Err(bad(format!("face {f} refers to a vertex past the {n} positions")));
    }
    let streams = [
        ("uv", mesh.uv.as_ref().map(|w| (&w.corners, w.values.len()))),
        ("normal", mesh.normals.as_ref().map(|w| (&w.corners, w.values.len()))),
    ];
    for (name, s) in streams {
        let Some((corners, count)) = s else { continue };
        if corners.len() != mesh.faces.len() {
            return Err(bad(format!(
                "{name} stream has {} corner triples for {} faces",
                corners.len(),
                mesh.faces.len()
            )));
        }
        if corners.iter().flatten().any(|&i| i as usize >= count) {
            return Err(bad(format!("{name} stream refers to a value past its {count} values")));
        }
    }
    for a in &mesh.extra {
        let name = format!("{:?} stream", a.semantic);
        if a.dim == 0 || a.values.len() % a.dim != 0 {
            return Err(bad(format!("{name} has {} values for {} channels", a.values.len(), a.dim)));
        }
        if a.corners.len() != mesh.faces.len() {
            return Err(bad(format!(
                "{name} has {} corner triples for {} faces",
                a.corners.len(),
                mesh.faces.len()
            )));
        }
        if a.corners.iter().flatten().any(|&i| i as usize >= a.len()) {
            return Err(bad(format!("{name} refers to a value past its {} values", a.len())));
        }
    }
    let labels = [
        ("material", mesh.materials.as_ref().map(|m| (&m.face, m.names.len()))),
        ("group", mesh.groups.as_ref().map(|g| (&g.face, g.names.len()))),
    ];
    for (name, l) in labels {
        let Some((face, count)) = l else { continue };
        if face.len() != mesh.faces.len() {
            return Err(bad(format!(
                "{name} stream has {} entries for {} faces",
                face.len(),
                mesh.faces.len()
            )));
        }
        if face.iter().any(|&s| s as usize >= count) {
            return Err(bad(format!("{name} stream refers to a slot past its {count} names")));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    use sidm_mesh::{MaterialSource, Materials};

    /// The UV cube with its faces in two material slots.
    fn two_material(source: MaterialSource) -> Mesh {
        let mut m = sidm_mesh::shapes::uv_cube();
        let face = (0..m.faces.len() as u32).map(|f| (f / 4) % 2).collect();
        m.materials = Some(Materials { names: vec!["a".into(), "b".into()], face, source });
        m
    }

    /// A glTF material source with an embedded (data URI) image.
    fn embedded_image() -> MaterialSource {
        MaterialSource::Gltf {
            materials: vec![
                r#"{"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}}"#.into(),
                "{}".into(),
            ],
            textures: r#"[{"source":0}]"#.into(),
            images: r#"[{"uri":"data:image/png;base64,iVBORw0KGgo="}]"#.into(),
            samplers: "[]".into(),
        }
    }

    /// A poor man's fuzzer: every truncation and many single-byte corruptions of a valid file
    /// in every format decode to `Ok` or `Err`, never a panic, and an `Err` is one line
    /// naming the file.
    #[test]
    fn truncated_and_corrupted_files_never_panic() {
        let m = sidm_mesh::shapes::uv_cube();
        let ply =
            |format| ply_write::encode_ply(&m, None, &PlyOptions { format, precision: PlyPrecision::Float });
        let files: Vec<(Format, Vec<u8>)> = vec![
            (Format::Obj, obj_write::encode_obj(&m)),
            (Format::Ply, ply(PlyFormat::Ascii)),
            (Format::Ply, ply(PlyFormat::BinaryLittleEndian)),
            (Format::Ply, ply(PlyFormat::BinaryBigEndian)),
            (Format::Glb, gltf_write::encode_gltf(&m, true, Path::new(".")).unwrap()),
            (Format::Gltf, gltf_write::encode_gltf(&m, false, Path::new(".")).unwrap()),
            (Format::Stl, stl::encode_stl(&m)),
            (
                Format::Obj,
                obj_write::encode_obj(&two_material(MaterialSource::Obj { libraries: vec!["a.mtl".into()] })),
            ),
            (
                Format::Glb,
                gltf_write::encode_gltf(&two_material(embedded_image()), true, Path::new(".")).unwrap(),
            ),
        ];
        let path = Path::new("fuzz.bin");
        let check = |format: Format, bytes: &[u8]| {
            if let Err(e) = decode(path, format, bytes) {
                let s = e.to_string();
                assert!(s.starts_with("fuzz.bin") && !s.contains('\n'), "{s}");
            }
        };
        for (format, bytes) in &files {
            assert!(decode(path, *format, bytes).is_ok(), "{format:?}");
            for len in 0..bytes.len() {
                check(*format, &bytes[..len]);
            }
            for at in 0..bytes.len() {
                for v in [0x00, 0xff, b'9', b'-', b' '] {
                    let mut b = bytes.clone();
                    b[at] = v;
                    check(*format, &b);
                }
            }
            // a few thousand random multi-byte corruptions (fixed-seed LCG)
            let mut seed = 0x9e37_79b9_7f4a_7c15u64;
            let mut next = move || {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (seed >> 33) as usize
            };
            for _ in 0..2000 {
                let mut b = bytes.clone();
                for _ in 0..1 + next() % 4 {
                    let at = next() % b.len();
                    b[at] = next() as u8;
                }
                check(*format, &b);
            }
        }
    }
}

//! File formats, chosen by extension (SPEC §1).

use crate::IoError;
use std::path::Path;

/// A mesh file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    /// Wavefront OBJ (text).
    Obj,
    /// Stanford PLY (ascii, binary little or big endian).
    Ply,
    /// glTF 2.0 JSON (`.gltf`, buffers external or as data URIs).
    Gltf,
    /// glTF 2.0 binary container (`.glb`).
    Glb,
    /// STL (binary or ascii).
    Stl,
}

impl Format {
    /// The format named by the extension of `path`, case-insensitive
    /// (`obj`, `ply`, `gltf`, `glb`, `stl`).
    pub fn from_path(path: &Path) -> Result<Format, IoError> {
        let ext = path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
        match ext.as_deref() {
            Some("obj") => Ok(Format::Obj),
            Some("ply") => Ok(Format::Ply),
            Some("gltf") => Ok(Format::Gltf),
            Some("glb") => Ok(Format::Glb),
            Some("stl") => Ok(Format::Stl),
            _ => Err(IoError::UnknownFormat { path: path.to_path_buf() }),
        }
    }

    /// The usual lower-case extension.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Obj => "obj",
            Format::Ply => "ply",
            Format::Gltf => "gltf",
            Format::Glb => "glb",
            Format::Stl => "stl",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extension_is_case_insensitive() {
        assert_eq!(Format::from_path(Path::new("a/B.OBJ")).unwrap(), Format::Obj);
        assert_eq!(Format::from_path(Path::new("x.Ply")).unwrap(), Format::Ply);
        assert_eq!(Format::from_path(Path::new("x.gltf")).unwrap(), Format::Gltf);
        assert_eq!(Format::from_path(Path::new("x.GLB")).unwrap(), Format::Glb);
        assert_eq!(Format::from_path(Path::new("x.stl")).unwrap(), Format::Stl);
        let e = Format::from_path(Path::new("x.off")).unwrap_err();
        assert!(e.to_string().starts_with("x.off: unknown mesh format"), "{e}");
        assert!(Format::from_path(Path::new("noext")).is_err());
    }
}

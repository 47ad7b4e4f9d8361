//! The one error type of sidm-io (SPEC §1, §6: a clear one-line error naming the file and,
//! for text formats, the line).

use sidm_mesh::MeshError;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Errors of reading and writing mesh files. `Display` is always one line that starts with
/// the file name (`bunny.obj:12: vertex has a non-finite coordinate (NaN)`), so the CLI can
/// print it as is.
#[derive(Debug, Error)]
pub enum IoError {
    /// The file could not be opened or read (missing file, no permission, I/O error).
    /// Fix: check the path.
    #[error("{}: cannot read: {}", .path.display(), one_line(.source))]
    Read { path: PathBuf, source: std::io::Error },
    /// A directory was given where a mesh file is expected.
    #[error("{}: is a directory, not a mesh file", .path.display())]
    IsDirectory { path: PathBuf },
    /// The file name has no extension sidm knows. Fix: rename to .obj, .ply, .gltf, .glb or .stl.
    #[error(
        "{}: unknown mesh format (expected extension .obj, .ply, .gltf, .glb or .stl)",
        .path.display()
    )]
    UnknownFormat { path: PathBuf },
    /// The content is malformed: a syntax error, a truncated payload, an invalid index.
    /// `line` is 1-based and present for text formats.
    #[error("{}{}: {message}", .path.display(), line_suffix(*.line))]
    Parse { path: PathBuf, line: Option<usize>, message: String },
    /// The mesh read from the file failed validation ([`sidm_mesh::clean`]); `line` is the
    /// offending record when the reader could locate it.
    #[error("{}{}: {}", .path.display(), line_suffix(*.line), .source)]
    Mesh { path: PathBuf, line: Option<usize>, source: MeshError },
    /// A glTF feature sidm does not decode (Draco compression).
    /// Fix: decompress the file first (e.g. `gltf-transform copy`).
    #[error("{}: unsupported glTF extension {name} (no maintained decoder; decompress the file first)", .path.display())]
    UnsupportedExtension { path: PathBuf, name: String },
    /// The output could not be written (the target is unchanged).
    #[error("{}: cannot write: {}", .path.display(), one_line(.source))]
    Write { path: PathBuf, source: std::io::Error },
    /// The mesh or the options cannot be written in the requested format (e.g. a colour
    /// per vertex is missing, an index does not fit the format).
    #[error("{}: {message}", .path.display())]
    Unwritable { path: PathBuf, message: String },
}

impl IoError {
    /// The file this error is about.
    pub fn path(&self) -> &Path {
        match self {
            IoError::Read { path, .. }
            | IoError::IsDirectory { path }
            | IoError::UnknownFormat { path }
            | IoError::Parse { path, .. }
            | IoError::Mesh { path, .. }
            | IoError::UnsupportedExtension { path, .. }
            | IoError::Write { path, .. }
            | IoError::Unwritable { path, .. } => path,
        }
    }

    /// The 1-based line of the offending record, for text formats.
    pub fn line(&self) -> Option<usize> {
        match self {
            IoError::Parse { line, .. } | IoError::Mesh { line, .. } => *line,
            _ => None,
        }
    }

    pub(crate) fn parse(path: &Path, line: Option<usize>, message: impl Into<String>) -> Self {
        let message: String = message.into();
        IoError::Parse { path: path.to_path_buf(), line, message: message.replace('\n', " ") }
    }
}

fn line_suffix(line: Option<usize>) -> String {
    line.map_or(String::new(), |l| format!(":{l}"))
}

fn one_line(e: &std::io::Error) -> String {
    e.to_string().replace('\n', " ")
}

/// A parse failure inside a reader before the file name is attached: the 1-based line
/// (text formats) and the message.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Failure {
    pub line: Option<usize>,
    pub message: String,
}

impl Failure {
    pub fn at(line: usize, message: impl Into<String>) -> Self {
        Failure { line: Some(line), message: message.into() }
    }
    pub fn msg(message: impl Into<String>) -> Self {
        Failure { line: None, message: message.into() }
    }
    pub fn into_io(self, path: &Path) -> IoError {
        IoError::parse(path, self.line, self.message)
    }
}

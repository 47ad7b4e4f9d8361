//! Loading input meshes: read, SPEC §1 cleaning, errors naming the file.

use crate::error::CliError;
use sidm_mesh::{CleanReport, Mesh};
use std::path::Path;

/// A mesh read and cleaned, with what cleaning dropped and counted.
pub struct Loaded {
    pub mesh: Mesh,
    pub clean: CleanReport,
}

/// The pseudo-path that names the built-in procedural demo mesh
/// ([`sidm_mesh::shapes::demo`]), so the main job runs without any file.
pub use sidm::lod_files::DEMO;

pub fn load_mesh(path: &Path) -> Result<Loaded, CliError> {
    if path.as_os_str() == DEMO {
        let (mesh, clean) = sidm_mesh::clean(sidm_mesh::shapes::demo())
            .map_err(|e| CliError::Other(anyhow::anyhow!("demo mesh: {e}")))?;
        return Ok(Loaded { mesh, clean });
    }
    let (mesh, clean) = sidm_io::load_mesh(path)?;
    Ok(Loaded { mesh, clean })
}

/// Write `text` to `path` atomically (temporary file in the same directory + rename), so
/// a failed run never leaves a truncated file. `-` writes to stdout.
pub fn write_text(path: &Path, text: &str) -> Result<(), CliError> {
    if path.as_os_str() == "-" {
        return print_stdout(text);
    }
    Ok(sidm_io::write_atomic(path, text.as_bytes())?)
}

/// Print to stdout; a closed pipe (`sidm info x | head`) ends the output quietly instead
/// of failing.
pub fn print_stdout(text: &str) -> Result<(), CliError> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(CliError::Other(e.into())),
        _ => Ok(()),
    }
}

//! The raw mesh format the harness shares with its Python scripts (see
//! `python/meshlab_common.py`): `b"SIDMRAW1"`, u64 vertex count, u64 face count, the
//! positions as f64 triples and the faces as u32 triples, little endian. Raw arrays
//! rather than OBJ so that MeshLab decimates exactly the geometry the other tools get.

use anyhow::{bail, Context, Result};
use sidm_mesh::Mesh;
use std::path::Path;

const MAGIC: &[u8; 8] = b"SIDMRAW1";

/// Writes positions and faces of `mesh` (attributes are not part of the format).
pub fn write_raw(path: &Path, mesh: &Mesh) -> Result<()> {
    let mut out = Vec::with_capacity(24 + mesh.positions.len() * 24 + mesh.faces.len() * 12);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(mesh.positions.len() as u64).to_le_bytes());
    out.extend_from_slice(&(mesh.faces.len() as u64).to_le_bytes());
    for p in &mesh.positions {
        for x in p {
            out.extend_from_slice(&x.to_le_bytes());
        }
    }
    for f in &mesh.faces {
        for i in f {
            out.extend_from_slice(&i.to_le_bytes());
        }
    }
    std::fs::write(path, out).with_context(|| format!("writing {}", path.display()))
}

/// Reads a mesh written by [`write_raw`] or the Python side.
pub fn read_raw(path: &Path) -> Result<Mesh> {
    let data = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    if data.len() < 24 || &data[..8] != MAGIC {
        bail!("{}: not a SIDMRAW1 file", path.display());
    }
    let u64_at = |o: usize| u64::from_le_bytes(data[o..o + 8].try_into().unwrap()) as usize;
    let (nv, nf) = (u64_at(8), u64_at(16));
    if data.len() != 24 + nv * 24 + nf * 12 {
        bail!("{}: truncated SIDMRAW1 file", path.display());
    }
    let f64_at = |o: usize| f64::from_le_bytes(data[o..o + 8].try_into().unwrap());
    let u32_at = |o: usize| u32::from_le_bytes(data[o..o + 4].try_into().unwrap());
    let positions = (0..nv)
        .map(|i| {
            let o = 24 + i * 24;
            [f64_at(o), f64_at(o + 8), f64_at(o + 16)]
        })
        .collect();
    let base = 24 + nv * 24;
    let faces: Vec<[u32; 3]> = (0..nf)
        .map(|i| {
            let o = base + i * 12;
            [u32_at(o), u32_at(o + 4), u32_at(o + 8)]
        })
        .collect();
    if let Some(bad) = faces.iter().flatten().find(|&&v| v as usize >= nv) {
        bail!("{}: face index {bad} out of range ({nv} vertices)", path.display());
    }
    Ok(Mesh::new(positions, faces))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip() {
        let m = sidm_mesh::shapes::torus(1.0, 0.25, 8, 5);
        let dir = std::env::temp_dir().join(format!("sidm-bench-raw-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("t.raw");
        write_raw(&p, &m).unwrap();
        assert_eq!(read_raw(&p).unwrap(), m);
        std::fs::write(&p, b"SIDMRAW1").unwrap();
        assert!(read_raw(&p).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

//! Atomic output (SPEC §6: a failed or killed run never leaves a truncated OUT).
//!
//! ```text
//! bytes = encode(mesh)                      // whole file in memory first
//! tmp   = create_new(dir(OUT)/.NAME.sidm-tmp.PID.N)   // same directory => same filesystem
//! write_all(tmp, bytes); close(tmp)
//! rename(tmp, OUT)                          // atomic replace on POSIX
//! on any error: remove(tmp), OUT untouched
//! ```
//!
//! No fsync: a power cut may lose the new file, but never leaves a half-written one under
//! the final name on journalling filesystems.

use crate::IoError;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Write `bytes` to `path` atomically (temporary file in the same directory + rename); on
/// failure the temporary file is removed and an existing `path` is left untouched. Used by
/// every mesh writer; public for other outputs (reports, per-vertex text files).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    let werr = |source| IoError::Write { path: path.to_path_buf(), source };
    if path.is_dir() {
        return Err(IoError::Unwritable { path: path.to_path_buf(), message: "is a directory".into() });
    }
    let name = path
        .file_name()
        .ok_or_else(|| IoError::Unwritable { path: path.to_path_buf(), message: "not a file name".into() })?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let (tmp_path, mut file) = loop {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let mut tmp_name = std::ffi::OsString::from(".");
        tmp_name.push(name);
        tmp_name.push(format!(".sidm-tmp.{}.{n}", std::process::id()));
        let tmp_path = dir.join(tmp_name);
        match fs::OpenOptions::new().write(true).create_new(true).open(&tmp_path) {
            Ok(f) => break (tmp_path, f),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(werr(e)),
        }
    };
    let result = file.write_all(bytes).and_then(|()| file.flush());
    drop(file);
    let result = result.and_then(|()| fs::rename(&tmp_path, path));
    if let Err(e) = result {
        let _ = fs::remove_file(&tmp_path);
        return Err(werr(e));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_and_leaves_no_temp() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("a.txt");
        fs::write(&out, b"old").unwrap();
        write_atomic(&out, b"new").unwrap();
        assert_eq!(fs::read(&out).unwrap(), b"new");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn failure_leaves_target_untouched() {
        let dir = tempfile::tempdir().unwrap();
        // the target is a directory: refused before anything is created
        let sub = dir.path().join("d.obj");
        fs::create_dir(&sub).unwrap();
        let e = write_atomic(&sub, b"x").unwrap_err();
        assert!(e.to_string().contains("is a directory"), "{e}");
        // missing parent directory: a Write error, nothing created
        let missing = dir.path().join("nope/x.obj");
        let e = write_atomic(&missing, b"x").unwrap_err();
        assert!(matches!(e, IoError::Write { .. }), "{e}");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}

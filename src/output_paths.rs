//! Output paths that must not replace an input, or each other.
//!
//! Outputs are written atomically (temporary file + rename), so a run that fails never
//! truncates anything; but a run that succeeds replaces whatever its output paths name.
//! `sidm simplify in.obj out.obj --report in.obj` would put a JSON report where the input
//! was, and `--report out.obj` one where the output was. So before any work, outputs are
//! checked against the inputs and against each other, by file identity (device and inode
//! where the file exists, so a hard link, a symbolic link or `./x` and `x` are the same
//! file), and a clash is an error (the CLI's usage error, exit 2) that names both. `simplify IN IN` stays
//! allowed: OUT is the one output that replaces an input on purpose.

use crate::inputs::DEMO;
use crate::BudgetError;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What a path names: an existing file, or (not there yet) its canonical directory and
/// file name.
#[derive(Debug, PartialEq, Eq, PartialOrd, Ord)]
enum FileKey {
    #[cfg(unix)]
    Inode(u64, u64),
    Path(PathBuf),
}

fn key(p: &Path) -> FileKey {
    if let Ok(m) = std::fs::metadata(p) {
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt;
            return FileKey::Inode(m.dev(), m.ino());
        }
        #[cfg(not(unix))]
        {
            let _ = m;
            if let Ok(c) = std::fs::canonicalize(p) {
                return FileKey::Path(c);
            }
        }
    }
    // A file that does not exist yet: two outputs clash when they name the same file in
    // the same directory (a directory that does not exist makes the write fail later).
    let dir = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let dir = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf());
    FileKey::Path(match p.file_name() {
        Some(name) => dir.join(name),
        None => p.to_path_buf(),
    })
}

/// Stdout and the demo mesh are no files.
fn is_file_path(p: &Path) -> bool {
    p.as_os_str() != "-" && p.as_os_str() != DEMO
}

/// Refuse outputs (`(flag, path)`, the flag naming it in the message: `"OUT"`,
/// `"--report"`, ...) that name an input file or another output.
pub fn check_outputs(inputs: &[&Path], outputs: &[(&str, &Path)]) -> Result<(), BudgetError> {
    let ins: BTreeMap<FileKey, &Path> =
        inputs.iter().filter(|p| is_file_path(p) && p.exists()).map(|&p| (key(p), p)).collect();
    let mut outs: BTreeMap<FileKey, (&str, &Path)> = BTreeMap::new();
    for &(flag, path) in outputs {
        if !is_file_path(path) {
            continue;
        }
        let k = key(path);
        if let Some(input) = ins.get(&k) {
            return Err(BudgetError::BadOption(format!(
                "{flag} {} is the input file {}: refusing to replace an input, choose another path",
                path.display(),
                input.display()
            )));
        }
        if let Some((other, other_path)) = outs.get(&k) {
            return Err(BudgetError::BadOption(format!(
                "{other} {} and {flag} {} name the same file: each output needs its own path",
                other_path.display(),
                path.display()
            )));
        }
        outs.insert(k, (flag, path));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("sidm-output-paths-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn an_output_naming_an_input_is_refused_by_identity() {
        let d = dir("input");
        let input = d.join("in.obj");
        std::fs::write(&input, "v 0 0 0\n").unwrap();
        let same = d.join(".").join("in.obj");
        let e = check_outputs(&[&input], &[("OUT", &same)]).unwrap_err();
        assert!(matches!(e, BudgetError::BadOption(_)));
        assert!(e.to_string().contains("is the input file"), "{e}");
        #[cfg(unix)]
        {
            let link = d.join("link.obj");
            std::os::unix::fs::symlink(&input, &link).unwrap();
            assert!(check_outputs(&[&input], &[("--report", &link)]).is_err());
            let hard = d.join("hard.obj");
            std::fs::hard_link(&input, &hard).unwrap();
            assert!(check_outputs(&[&hard], &[("OUT", &input)]).is_err());
        }
        // Another file, or one that does not exist yet, is fine; so are stdout and demo:.
        check_outputs(
            &[&input, Path::new(DEMO)],
            &[("OUT", &d.join("out.obj")), ("--report", Path::new("-"))],
        )
        .unwrap();
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn two_outputs_naming_one_file_are_refused() {
        let d = dir("outputs");
        let out = d.join("out.obj");
        let e = check_outputs(&[], &[("OUT", &out), ("--report", &d.join(".").join("out.obj"))]).unwrap_err();
        assert!(e.to_string().contains("name the same file"), "{e}");
        assert!(check_outputs(&[], &[("OUT", &out), ("--plot", &d.join("plot.svg"))]).is_ok());
        std::fs::remove_dir_all(&d).unwrap();
    }
}

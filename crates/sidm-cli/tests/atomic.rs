//! Issue 7, atomic writes (SPEC §6) and an untouched input, through the CLI.
//!
//! ```text
//! kill test:  reference = simplify IN ref.obj (complete run)
//!             repeat: OUT := previous bytes; spawn simplify IN OUT; SIGKILL it
//!                     (after a fixed delay, or as soon as its temporary file appears)
//!             OUT is the previous bytes or exactly the reference, never anything else;
//!             a leftover is only a hidden `.OUT.sidm-tmp.PID.N` file
//! input test: IN read-only (0444): bytes and mtime unchanged after simplify
//!             simplify IN IN: a failure keeps IN, a success replaces it atomically
//! ```
//!
//! SIGKILL cannot be caught, so a run killed between creating its temporary file and the
//! rename leaves that temporary file behind (`.NAME.sidm-tmp.PID.N`, next to OUT). It never
//! replaces OUT and is never read by sidm; the test counts such leftovers and checks their
//! names.

mod common;
use common::*;
use std::fs;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const PREVIOUS: &[u8] = b"# previous OUT\n";

fn temp_files(dir: &Path) -> Vec<String> {
    fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".sidm-tmp."))
        .collect()
}

/// How a kill is timed.
#[derive(Debug, Clone, Copy)]
enum When {
    After(Duration),
    /// As soon as a temporary file shows up next to OUT (the write has begun).
    WriteBegins,
}

/// Spawn `simplify input out`, kill it per `when`; returns whether it was still running.
fn kill_run(input: &str, ratio: &str, out: &Path, when: When) -> bool {
    let mut child = Command::new(env!("CARGO_BIN_EXE_sidm"))
        .args(["simplify", input, out.to_str().unwrap(), "--ratio", ratio, "--quiet"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn sidm");
    let dir = out.parent().unwrap();
    match when {
        When::After(d) => std::thread::sleep(d),
        When::WriteBegins => {
            let t0 = Instant::now();
            while temp_files(dir).is_empty() && t0.elapsed() < Duration::from_secs(60) {
                if child.try_wait().unwrap().is_some() {
                    break;
                }
            }
        }
    }
    let running = child.try_wait().unwrap().is_none();
    let _ = child.kill(); // SIGKILL on Unix
    child.wait().unwrap();
    running
}

fn kill_mid_write(input: &str, ratio: &str, whens: &[When]) {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let reference = d.join("reference.obj");
    let o = sidm(&["simplify", input, reference.to_str().unwrap(), "--ratio", ratio, "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let reference = fs::read(&reference).unwrap();
    let out = d.join("out.obj");
    let (mut killed, mut mid_write, mut replaced) = (0, 0, 0);
    for &when in whens {
        fs::write(&out, PREVIOUS).unwrap();
        killed += kill_run(input, ratio, &out, when) as usize;
        let now = fs::read(&out).unwrap();
        assert!(
            now == PREVIOUS || now == reference,
            "{when:?}: OUT is neither the previous file nor a complete output"
        );
        replaced += (now == reference) as usize;
        for t in temp_files(d) {
            assert!(t.starts_with(".out.obj.sidm-tmp."), "{t}");
            mid_write += 1;
            fs::remove_file(d.join(t)).unwrap();
        }
    }
    eprintln!("{input}: {killed} runs killed, {mid_write} during the write, {replaced} after the rename");
    assert!(killed > 0, "no run was still running when killed");
}

#[test]
fn issue_7_sigkill_never_leaves_a_partial_out_demo() {
    let mut whens: Vec<When> =
        [0u64, 5, 20, 50, 100, 200, 400].map(|ms| When::After(Duration::from_millis(ms))).to_vec();
    whens.extend([When::WriteBegins; 5]);
    kill_mid_write("demo:", "0.9", &whens);
}

#[test]
fn issue_7_sigkill_never_leaves_a_partial_out_dragon() {
    let Some(src) = shared_mesh("dragon.obj") else { return };
    // no collapses (ratio 1): load and a 30 MB write, killed once the write has begun
    kill_mid_write(src.to_str().unwrap(), "1", &[When::WriteBegins; 3]);
}

fn read_only_copy(dir: &Path) -> PathBuf {
    let input = dir.join("in.obj");
    let o = sidm(&["simplify", "demo:", input.to_str().unwrap(), "--ratio", "0.1", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    fs::set_permissions(&input, fs::Permissions::from_mode(0o444)).unwrap();
    input
}

#[test]
fn issue_7_input_is_never_written() {
    let dir = tempfile::tempdir().unwrap();
    let input = read_only_copy(dir.path());
    let (bytes, mtime) = (fs::read(&input).unwrap(), fs::metadata(&input).unwrap().modified().unwrap());
    std::thread::sleep(Duration::from_millis(20)); // so a write would show in the mtime
    for (out, extra) in [("a.obj", None), ("b.ply", None), ("c.glb", None), ("d.obj", Some("--budget"))] {
        let out = dir.path().join(out);
        let mut args = vec!["simplify", input.to_str().unwrap(), out.to_str().unwrap(), "--quiet"];
        if let Some(flag) = extra {
            args.extend([flag, "0.05"]);
        }
        let o = sidm(&args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    }
    let values = dir.path().join("values.txt");
    for args in [vec!["info"], vec!["saliency", "--out", values.to_str().unwrap()]] {
        let mut a = args.clone();
        a.insert(1, input.to_str().unwrap());
        assert!(sidm(&a).status.success(), "{a:?}");
    }
    assert!(fs::metadata(&values).unwrap().len() > 0, "saliency wrote nothing");
    let meta = fs::metadata(&input).unwrap();
    assert_eq!(fs::read(&input).unwrap(), bytes, "input bytes changed");
    assert_eq!(meta.modified().unwrap(), mtime, "input mtime changed");
    assert_eq!(meta.permissions().mode() & 0o777, 0o444, "input permissions changed");
}

/// `simplify IN IN` is allowed: the input is read whole before anything is written, and the
/// output replaces it by rename only on success. A failed run keeps IN byte-identical.
#[test]
fn issue_7_simplify_in_place() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.obj");
    let bad_bytes = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 nan\nf 1 2 3\nf 2 4 3\n";
    fs::write(&bad, bad_bytes).unwrap();
    let o = sidm(&["simplify", bad.to_str().unwrap(), bad.to_str().unwrap()]);
    assert_bad_input(&o, "bad.obj");
    assert_eq!(fs::read(&bad).unwrap(), bad_bytes);
    // an invalid option fails before reading: IN kept too
    let input = read_only_copy(dir.path());
    let before = fs::read(&input).unwrap();
    let i = input.to_str().unwrap();
    let o = sidm(&["simplify", i, i, "--ratio", "7"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(fs::read(&input).unwrap(), before);
    // success: IN is replaced by the complete output (fewer faces), no temporary file left
    let faces = |p: &Path| json(&sidm(&["info", p.to_str().unwrap(), "--json"]))["faces"].as_u64().unwrap();
    let n = faces(&input);
    let o = sidm(&["simplify", i, i, "--ratio", "0.5", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(faces(&input) < n);
    assert!(temp_files(dir.path()).is_empty());
}

/// Outputs never replace an input (but OUT of `simplify IN IN`) or each other: a report,
/// plot or saliency file over the input, two outputs naming one file (through `./` or a
/// symbolic link), and `lod` run again into the directory it reads are usage errors before
/// any work, and nothing is written.
#[test]
fn issue_7_outputs_never_replace_an_input_or_each_other() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let input = d.join("in.ply");
    let o = sidm(&["simplify", "demo:", input.to_str().unwrap(), "--ratio", "0.2", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let bytes = fs::read(&input).unwrap();
    let link = d.join("link.ply");
    std::os::unix::fs::symlink(&input, &link).unwrap();
    let (i, l) = (input.to_str().unwrap(), link.to_str().unwrap());
    let out = d.join("out.obj");
    let out_dot = d.join(".").join("out.obj");
    let (o1, o2) = (out.to_str().unwrap(), out_dot.to_str().unwrap());
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["simplify", i, o1, "--report", i], "is the input file"),
        (vec!["simplify", i, o1, "--report", l], "is the input file"),
        (vec!["simplify", i, o1, "--budget", "0.05", "--plot", i], "is the input file"),
        (vec!["simplify", i, o1, "--report", o2], "name the same file"),
        (vec!["simplify", i, o1, "--budget", "0.05", "--report", o1], "name the same file"),
        (vec!["saliency", i, "--out", l], "is the input file"),
    ];
    for (args, needle) in cases {
        let o = sidm(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
        assert_eq!(fs::read(&input).unwrap(), bytes, "{args:?} changed the input");
        assert!(!out.exists(), "{args:?} wrote OUT");
    }
    // lod into the directory it reads: the first run adds in_lod*.obj; a second run would
    // replace them while reading them as inputs.
    let lod = |quiet: &str| {
        sidm(&["lod", d.to_str().unwrap(), "--budgets", "0.05", "--out-dir", d.to_str().unwrap(), quiet])
    };
    assert!(lod("--quiet").status.success());
    let lod0 = d.join("in_lod0.obj");
    let lod0_bytes = fs::read(&lod0).unwrap();
    let o = lod("--quiet");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("is the input file"), "{}", stderr(&o));
    assert_eq!(fs::read(&lod0).unwrap(), lod0_bytes);
    assert_eq!(fs::read(&input).unwrap(), bytes);
}

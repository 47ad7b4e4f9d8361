//! Mesh loading throughput (issue 2: at least tobj's speed, dragon.obj in < 0.5 s).
//!
//! `cargo bench --bench load` — for each shared mesh present in ../shared/meshes:
//! * `sidm_read_mesh`: `sidm_io::read_mesh` (raw parse, positions in file order);
//! * `sidm_load_mesh`: `sidm_io::load_mesh` (parse + SPEC §1 clean);
//! * `tobj_load_obj`: the anchor, `tobj::load_obj` with the options sidm would need
//!   (`triangulate`, `single_index: false`), measured in the same run.
//!
//! Throughput is file bytes per second (divan's `BytesCount`), i.e. file size / time.
//! Without ../shared the benches are skipped with a message.

use divan::counter::BytesCount;
use divan::Bencher;
use std::path::PathBuf;

const MESHES: &[&str] = &["bunny.obj", "dragon.obj"];

fn path(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/meshes")).join(name)
}

/// The meshes that exist here (benches over an empty list are simply not run).
fn present() -> Vec<&'static str> {
    MESHES.iter().copied().filter(|n| path(n).exists()).collect()
}

fn main() {
    if present().is_empty() {
        eprintln!("skipping load benches: ../shared/meshes not found");
    }
    divan::main();
}

fn bytes(name: &str) -> BytesCount {
    BytesCount::new(std::fs::metadata(path(name)).map_or(0, |m| m.len()))
}

#[divan::bench(args = present(), sample_count = 10, sample_size = 1)]
fn sidm_read_mesh(bencher: Bencher, name: &str) {
    let p = path(name);
    bencher.counter(bytes(name)).bench(|| sidm_io::read_mesh(&p).unwrap());
}

#[divan::bench(args = present(), sample_count = 10, sample_size = 1)]
fn sidm_load_mesh(bencher: Bencher, name: &str) {
    let p = path(name);
    bencher.counter(bytes(name)).bench(|| sidm_io::load_mesh(&p).unwrap());
}

#[divan::bench(args = present(), sample_count = 10, sample_size = 1)]
fn tobj_load_obj(bencher: Bencher, name: &str) {
    let p = path(name);
    let opt =
        tobj::LoadOptions { triangulate: true, single_index: false, ignore_points: true, ignore_lines: true };
    bencher.counter(bytes(name)).bench(|| tobj::load_obj(&p, &opt).unwrap());
}

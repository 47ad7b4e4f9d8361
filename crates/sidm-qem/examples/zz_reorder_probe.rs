#[path = "../tests/common/mod.rs"]
mod common;
use sidm_mesh::Mesh;
use sidm_qem::{DecimateOptions, Decimator, TargetOnly};
fn cpu() -> f64 {
    let s = std::fs::read_to_string("/proc/self/stat").unwrap();
    let rest = &s[s.rfind(')').unwrap() + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    (f[11].parse::<f64>().unwrap() + f[12].parse::<f64>().unwrap()) / 100.0
}
fn spread(mut x: u64) -> u64 {
    x &= 0x1fffff;
    x = (x | x << 32) & 0x1f00000000ffff;
    x = (x | x << 16) & 0x1f0000ff0000ff;
    x = (x | x << 8) & 0x100f00f00f00f00f;
    x = (x | x << 4) & 0x10c30c30c30c30c3;
    x = (x | x << 2) & 0x1249249249249249;
    x
}
fn main() {
    let mode = std::env::args().nth(1).unwrap();
    let name = std::env::args().nth(2).unwrap();
    let mesh = common::shared_mesh(&format!("{name}.obj")).unwrap();
    let mesh = if mode == "morton" {
        let b = mesh.bbox().unwrap();
        let d = b.diagonal();
        let lo = b.min;
        let key = |p: [f64; 3]| {
            let q = |k: usize| (((p[k] - lo[k]) / d) * 2097151.0) as u64;
            spread(q(0)) | spread(q(1)) << 1 | spread(q(2)) << 2
        };
        let mut order: Vec<u32> = (0..mesh.positions.len() as u32).collect();
        order.sort_by_key(|&v| key(mesh.positions[v as usize]));
        let mut inv = vec![0u32; order.len()];
        for (i, &v) in order.iter().enumerate() {
            inv[v as usize] = i as u32;
        }
        let positions = order.iter().map(|&v| mesh.positions[v as usize]).collect();
        let mut faces: Vec<[u32; 3]> = mesh.faces.iter().map(|f| f.map(|v| inv[v as usize])).collect();
        faces.sort_by_key(|f| *f.iter().min().unwrap());
        Mesh::new(positions, faces)
    } else {
        mesh
    };
    let opts = DecimateOptions { ratio: 0.1, ..Default::default() };
    let c0 = cpu();
    let mut d = Decimator::new(&mesh, &opts).unwrap();
    let c1 = cpu();
    d.run(&mut TargetOnly);
    let c2 = cpu();
    let out = d.to_decimated();
    println!(
        "{mode} {name}: init {:.3} collapse {:.3} faces {} pops {} rekeys {}",
        c1 - c0,
        c2 - c1,
        out.stats.output_faces,
        out.stats.pops,
        out.stats.rekeys
    );
}

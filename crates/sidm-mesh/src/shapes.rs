//! Procedural meshes for tests and the built-in demo.
//!
//! Every shape is closed and consistently oriented (outward normals) unless its doc says
//! otherwise, and deterministic: the same arguments give the same bits.

use crate::{Mesh, Wedges};
use std::collections::HashMap;
use std::f64::consts::PI;

/// A geodesic sphere: an icosahedron with each face split into 4, `subdivisions` times,
/// vertices projected on the sphere. `20 * 4^subdivisions` faces.
pub fn icosphere(subdivisions: u32, radius: f64) -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut pos: Vec<[f64; 3]> = vec![
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for p in pos.iter_mut() {
        *p = normalize(*p);
    }
    for _ in 0..subdivisions {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut next = Vec::with_capacity(faces.len() * 4);
        let mut midpoint = |a: u32, b: u32, pos: &mut Vec<[f64; 3]>| -> u32 {
            let key = (a.min(b), a.max(b));
            *mid.entry(key).or_insert_with(|| {
                let (pa, pb) = (pos[a as usize], pos[b as usize]);
                pos.push(normalize([pa[0] + pb[0], pa[1] + pb[1], pa[2] + pb[2]]));
                (pos.len() - 1) as u32
            })
        };
        for &[a, b, c] in &faces {
            let ab = midpoint(a, b, &mut pos);
            let bc = midpoint(b, c, &mut pos);
            let ca = midpoint(c, a, &mut pos);
            next.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    for p in pos.iter_mut() {
        *p = [p[0] * radius, p[1] * radius, p[2] * radius];
    }
    Mesh::new(pos, faces)
}

/// A torus around the z axis (genus 1): `nu` segments around the axis, `nv` around the
/// tube, `2 * nu * nv` faces.
pub fn torus(major: f64, minor: f64, nu: u32, nv: u32) -> Mesh {
    assert!(nu >= 3 && nv >= 3, "torus needs at least 3 segments each way");
    let mut pos = Vec::with_capacity((nu * nv) as usize);
    for i in 0..nu {
        let u = 2.0 * PI * i as f64 / nu as f64;
        for j in 0..nv {
            let v = 2.0 * PI * j as f64 / nv as f64;
            let r = major + minor * v.cos();
            pos.push([r * u.cos(), r * u.sin(), minor * v.sin()]);
        }
    }
    let id = |i: u32, j: u32| (i % nu) * nv + (j % nv);
    let mut faces = Vec::with_capacity((2 * nu * nv) as usize);
    for i in 0..nu {
        for j in 0..nv {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            faces.push([a, b, c]);
            faces.push([a, c, d]);
        }
    }
    Mesh::new(pos, faces)
}

/// An open square grid in the z = 0 plane covering `[0, size]^2`, `nx * ny` quads split
/// into `2 * nx * ny` triangles, normals +z. One border loop of `2 (nx + ny)` edges.
pub fn grid(nx: u32, ny: u32, size: f64) -> Mesh {
    height_field(nx, ny, size, |_, _| 0.0)
}

/// Like [`grid`], with z = `f(x, y)`.
pub fn height_field(nx: u32, ny: u32, size: f64, f: impl Fn(f64, f64) -> f64) -> Mesh {
    assert!(nx >= 1 && ny >= 1, "grid needs at least one cell each way");
    let mut pos = Vec::with_capacity(((nx + 1) * (ny + 1)) as usize);
    for j in 0..=ny {
        let y = size * j as f64 / ny as f64;
        for i in 0..=nx {
            let x = size * i as f64 / nx as f64;
            pos.push([x, y, f(x, y)]);
        }
    }
    let id = |i: u32, j: u32| j * (nx + 1) + i;
    let mut faces = Vec::with_capacity((2 * nx * ny) as usize);
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            // Alternate the diagonal so the grid has no preferred direction.
            if (i + j) % 2 == 0 {
                faces.push([a, b, c]);
                faces.push([a, c, d]);
            } else {
                faces.push([a, b, d]);
                faces.push([b, c, d]);
            }
        }
    }
    Mesh::new(pos, faces)
}

/// A unit cube centred on the origin (8 positions, 12 faces) whose 6 sides each have
/// their own UV chart in a 3 × 2 atlas and flat per-corner normals, so every cube edge
/// is a UV and normal seam while the position topology stays closed.
pub fn uv_cube() -> Mesh {
    let pos: Vec<[f64; 3]> = (0..8)
        .map(|i| {
            let c = |bit: u32| if i & bit != 0 { 0.5 } else { -0.5 };
            [c(1), c(2), c(4)]
        })
        .collect();
    // Each side: 4 corners counter-clockwise seen from outside, and its outward normal.
    let sides: [([u32; 4], [f64; 3]); 6] = [
        ([0, 2, 3, 1], [0.0, 0.0, -1.0]),
        ([4, 5, 7, 6], [0.0, 0.0, 1.0]),
        ([0, 1, 5, 4], [0.0, -1.0, 0.0]),
        ([2, 6, 7, 3], [0.0, 1.0, 0.0]),
        ([0, 4, 6, 2], [-1.0, 0.0, 0.0]),
        ([1, 3, 7, 5], [1.0, 0.0, 0.0]),
    ];
    let mut faces = Vec::new();
    let mut uv = Wedges::<2>::default();
    let mut nor = Wedges::<3>::default();
    for (s, (q, n)) in sides.iter().enumerate() {
        let (u0, v0) = ((s % 3) as f64 / 3.0, (s / 3) as f64 / 2.0);
        let base = uv.values.len() as u32;
        let m = 0.01; // gutter inside each chart
        uv.values.extend_from_slice(&[
            [u0 + m, v0 + m],
            [u0 + 1.0 / 3.0 - m, v0 + m],
            [u0 + 1.0 / 3.0 - m, v0 + 0.5 - m],
            [u0 + m, v0 + 0.5 - m],
        ]);
        nor.values.push(*n);
        let nb = s as u32;
        faces.push([q[0], q[1], q[2]]);
        uv.corners.push([base, base + 1, base + 2]);
        faces.push([q[0], q[2], q[3]]);
        uv.corners.push([base, base + 2, base + 3]);
        nor.corners.extend_from_slice(&[[nb; 3], [nb; 3]]);
    }
    Mesh { positions: pos, faces, uv: Some(uv), normals: Some(nor), ..Default::default() }
}

/// The built-in demo mesh: [`asteroid`]`(6)`, 81,920 faces.
pub fn demo() -> Mesh {
    asteroid(6)
}

/// An "asteroid": an icosphere (`20 * 4^subdivisions` faces) displaced by smooth Gaussian
/// bumps and dents, two sharp ridges and a band of fine ripples, so it has smooth
/// regions, sharp features and fine detail at once (what a perceptual budget must tell
/// apart). Radius about 1, deterministic; the same surface at every resolution.
pub fn asteroid(subdivisions: u32) -> Mesh {
    let mut m = icosphere(subdivisions, 1.0);
    // Bump centres: a Fibonacci spiral, alternating bumps and dents of varied widths.
    let blobs: Vec<([f64; 3], f64, f64)> = (0..14)
        .map(|k| {
            let z = 1.0 - (2.0 * k as f64 + 1.0) / 14.0;
            let r = (1.0 - z * z).sqrt();
            let phi = k as f64 * PI * (3.0 - 5f64.sqrt());
            let amp = if k % 2 == 0 { 0.12 } else { -0.07 };
            let width = 0.18 + 0.06 * (k % 3) as f64;
            ([r * phi.cos(), r * phi.sin(), z], amp, width)
        })
        .collect();
    for p in m.positions.iter_mut() {
        let d = *p; // unit direction
        let mut r = 1.0;
        for (c, amp, w) in &blobs {
            let dist2 = (d[0] - c[0]).powi(2) + (d[1] - c[1]).powi(2) + (d[2] - c[2]).powi(2);
            r += amp * (-dist2 / (2.0 * w * w)).exp();
        }
        // Two sharp ridges: creases along great circles (|sin| has a kink at 0).
        r += 0.04 * (1.0 - (8.0 * d[0].atan2(d[2])).sin().abs()).powi(4) * (1.0 - d[1].abs());
        r -= 0.03 * (-(d[0] + d[1]).abs() * 12.0).exp();
        // Fine ripples on the southern band.
        let band = (-(d[2] + 0.35).powi(2) / 0.02).exp();
        r += 0.012 * band * (40.0 * d[0]).sin() * (40.0 * d[1]).cos();
        *p = [d[0] * r, d[1] * r, d[2] * r];
    }
    m
}

fn normalize(p: [f64; 3]) -> [f64; 3] {
    let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
    [p[0] / l, p[1] / l, p[2] / l]
}

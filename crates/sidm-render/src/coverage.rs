//! The visibility pass of the rasteriser: which face is nearest at each pixel centre.
//!
//! Half-space rasterisation (Pineda 1988, "A parallel algorithm for polygon
//! rasterization") in fixed point, sampled at pixel centres:
//!
//! ```text
//! per vertex:  X, Y = pixel coordinates, rounded to 1/256 pixel (i32); z = q . dir
//! per face f, in index order:
//!   box of the three corners -> the pixel centres inside it (none: next face)
//!   E_k(p) = (p_{k+1} - p) x (p_{k+2} - p)        // exact integers; area = E_0 + E_1 + E_2
//!   orientation: corners 1 and 2 swapped when the area is negative, so inside is E_k >= 0
//!   a centre with some E_k = 0 belongs to the face when edge k runs "top or left":
//!     dy > 0, or dy = 0 and dx < 0 (positive orientation) -- exactly one of its two faces
//!   per centre inside:  t = ORIGIN_DISTANCE - z(p)      // the ray's parameter there
//!                       if 0 < t < depth[p] (f32): depth[p] = t, face[p] = f
//! ```
//!
//! The edge functions are integers below 2^47, stepped from pixel to pixel in f64 (exact
//! for integers below 2^53), so neighbouring faces agree on every shared edge bit for bit:
//! no pixel of a closed mesh is left uncovered between two faces, none covered twice. A
//! face with a corner more than [`GUARD_PX`] pixels out of the image (or not finite) takes
//! the f64 path ([`Setup`]): its edge functions are evaluated per centre from the
//! lexicographically smaller endpoint, so the faces of such an edge also agree.
//!
//! The depth test is strict and faces come in index order, so of faces at equal depth
//! the one with the lowest index wins, whatever the thread count (a view is one task).

use crate::render::{RenderOptions, ORIGIN_DISTANCE};
#[cfg(target_arch = "x86_64")]
use crate::scan::Avx2;
use crate::scan::{BoxScan, Scalar, Scanner, SmallScan, Target, SMALL_BOX};
use crate::views::View;

/// Fractional bits of the fixed-point pixel coordinates (1/256 pixel, as GPUs snap).
const SUBPIXEL_BITS: u32 = 8;
const ONE: i64 = 1 << SUBPIXEL_BITS;
/// Vertices farther than this from the image origin (pixels, either axis) are not
/// snapped: their faces take the f64 path ([`Setup`]), which needs no bound. Within it,
/// the edge functions stay below 2^47.
pub(crate) const GUARD_PX: f64 = 16384.0;
/// The `x` of a vertex outside the guard band (or not finite).
const FAR: i32 = i32::MIN;

/// The map from framing units to pixel coordinates `(X, Y)` and depth coordinate `z` of
/// one view: `X = (x / sx + 1) w / 2`, `Y = (1 - y / sy) h / 2` with `x = q . right`,
/// `y = q . up`, `z = q . dir`; pixel `(i, j)` has its centre at `(i + 0.5, j + 0.5)`.
pub(crate) struct Projector {
    r: [f64; 3],
    u: [f64; 3],
    d: [f64; 3],
    kx: f64,
    ky: f64,
    hw: f64,
    hh: f64,
}

impl Projector {
    pub(crate) fn new(view: &View, opts: &RenderOptions) -> Projector {
        let (sx, sy) = opts.half_extents();
        let (hw, hh) = (0.5 * opts.width as f64, 0.5 * opts.height as f64);
        Projector { r: view.right, u: view.up, d: view.dir, kx: hw / sx, ky: hh / sy, hw, hh }
    }

    #[inline(always)]
    fn project(&self, q: [f32; 3]) -> [f64; 3] {
        let q = q.map(f64::from);
        let dot = |a: [f64; 3]| q[0] * a[0] + q[1] * a[1] + q[2] * a[2];
        [dot(self.r) * self.kx + self.hw, self.hh - dot(self.u) * self.ky, dot(self.d)]
    }

    /// A face's corners as f32 `[X, Y, z]`, for the f64 path.
    fn corners(&self, verts: &[[f32; 3]], face: [u32; 3]) -> [[f32; 3]; 3] {
        face.map(|v| self.project(verts[v as usize]).map(|c| c as f32))
    }
}

/// A projected vertex: fixed-point pixel coordinates (`x = FAR` outside the guard band)
/// and the depth coordinate.
#[derive(Clone, Copy, Default)]
pub(crate) struct Vert {
    x: i32,
    y: i32,
    z: f32,
}

/// `v` pixels in fixed point, rounded to nearest (`|v| <= GUARD_PX`).
#[inline(always)]
fn fixed(v: f64) -> i32 {
    // The shift makes the value positive, so `as` (truncation) floors.
    const SHIFT: i64 = 1 << 40;
    ((v * ONE as f64 + 0.5 + SHIFT as f64) as i64 - SHIFT) as i32
}

/// Every vertex (framing units) projected and snapped.
pub(crate) fn project(verts: &[[f32; 3]], pr: &Projector, out: &mut Vec<Vert>) {
    out.clear();
    out.extend(verts.iter().map(|&q| {
        let [x, y, z] = pr.project(q);
        if x.abs() <= GUARD_PX && y.abs() <= GUARD_PX {
            Vert { x: fixed(x), y: fixed(y), z: z as f32 }
        } else {
            Vert { x: FAR, y: 0, z: z as f32 }
        }
    }));
}

/// The nearest face per pixel: `depth` (the ray parameter t, `inf` for background) and
/// `face` (`u32::MAX` for background), `w * h` each, row-major.
#[derive(Default)]
pub(crate) struct Visibility {
    pub(crate) depth: Vec<f32>,
    pub(crate) face: Vec<u32>,
}

impl Visibility {
    fn clear(&mut self, n: usize) {
        self.depth.clear();
        self.depth.resize(n, f32::INFINITY);
        self.face.clear();
        self.face.resize(n, u32::MAX);
    }
}

/// A view's faces over their projected vertices (`verts` and `pr` for the f64 path).
pub(crate) struct Projected<'a> {
    pub(crate) faces: &'a [[u32; 3]],
    pub(crate) verts: &'a [[f32; 3]],
    pub(crate) proj: &'a [Vert],
    pub(crate) pr: &'a Projector,
}

/// Fill `vis` (`w x h`) with the nearest of the faces. The box scans run on AVX2 where
/// the CPU has it, with the same result.
pub(crate) fn rasterize(m: &Projected<'_>, size: (usize, usize), vis: &mut Visibility) {
    #[cfg(target_arch = "x86_64")]
    if let Some(avx2) = Avx2::detect() {
        // SAFETY: the CPU has AVX2 (`detect`).
        return unsafe { rasterize_avx2(m, size, vis, &avx2) };
    }
    rasterize_with(m, size, vis, &Scalar)
}

/// [`rasterize_with`] compiled for AVX2, so the scans inline into the face loop.
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn rasterize_avx2(m: &Projected<'_>, size: (usize, usize), vis: &mut Visibility, avx2: &Avx2) {
    rasterize_with(m, size, vis, avx2)
}

/// The face loop of [`rasterize`]: one centre, a small box or a large box per face.
#[inline(always)]
fn rasterize_with(m: &Projected<'_>, (w, h): (usize, usize), vis: &mut Visibility, scan: &impl Scanner) {
    vis.clear(w * h);
    for (f, face) in m.faces.iter().enumerate() {
        let f = f as u32;
        let v = face.map(|k| m.proj[k as usize]);
        if (v[0].x == FAR) | (v[1].x == FAR) | (v[2].x == FAR) {
            rasterize_far(m.pr.corners(m.verts, *face), f, (w, h), vis);
            continue;
        }
        let lo = |c: [i32; 3]| c[0].min(c[1]).min(c[2]);
        let hi = |c: [i32; 3]| c[0].max(c[1]).max(c[2]);
        let (xs, ys) = (v.map(|q| q.x), v.map(|q| q.y));
        let Some(cols) = centre_range(lo(xs), hi(xs), w) else { continue };
        let Some(rows) = centre_range(lo(ys), hi(ys), h) else { continue };
        let mut out = Target { depth: &mut vis.depth, face: &mut vis.face, w };
        if cols.0 == cols.1 && rows.0 == rows.1 {
            if let Some(t) = sample_one(v, cols.0, rows.0) {
                offer(&mut out, rows.0 * w + cols.0, t, f);
            }
        } else if cols.1 - cols.0 < SMALL_BOX && rows.1 - rows.0 < SMALL_BOX {
            if let Some(s) = small_scan(v, cols, rows, f) {
                scan.small(&s, &mut out);
            }
        } else if let Some(tri) = FixedTri::new(v) {
            scan.large(&tri.box_scan(cols, rows, f), &mut out);
        }
    }
}

/// Keep face `f` at pixel `k` if it is nearer than what is there (see the module doc).
#[inline(always)]
fn offer(out: &mut Target<'_>, k: usize, t: f64, f: u32) {
    let t = t as f32;
    if t > 0.0 && t < out.depth[k] {
        out.depth[k] = t;
        out.face[k] = f;
    }
}

/// The scan of a face whose box `cols` x `rows` is small: the edge functions of
/// [`FixedTri`] at the box's first centre and their steps, from the corners relative to
/// that centre (so they fit i32; the same integers), positively oriented.
#[inline(always)]
fn small_scan(v: [Vert; 3], cols: (usize, usize), rows: (usize, usize), f: u32) -> Option<SmallScan> {
    let (ox, oy) = (centre(cols.0) as i32, centre(rows.0) as i32);
    let r = v.map(|q| [q.x - ox, q.y - oy]);
    let mut e0 = [0; 3].map(|_| 0i32);
    let (mut sx, mut sy, mut d) = ([0i32; 3], [0i32; 3], [[0i32; 2]; 3]);
    for k in 0..3 {
        let (a, b) = (r[(k + 1) % 3], r[(k + 2) % 3]);
        e0[k] = a[0] * b[1] - a[1] * b[0];
        sx[k] = (a[1] - b[1]) * ONE as i32;
        sy[k] = (b[0] - a[0]) * ONE as i32;
        d[k] = [b[0] - a[0], b[1] - a[1]];
    }
    let area = e0[0] + e0[1] + e0[2];
    if area == 0 {
        return None;
    }
    let s = area.signum();
    let (e0, sx, sy) = (e0.map(|x| x * s), sx.map(|x| x * s), sy.map(|x| x * s));
    let min_e = d.map(|d| i32::from(!owns(i64::from(d[0] * s), i64::from(d[1] * s))));
    let z = v.map(|q| f64::from(q.z));
    let inv_area = 1.0 / f64::from(area * s);
    let dot =
        |e: [i32; 3]| (f64::from(e[0]) * z[0] + f64::from(e[1]) * z[1] + f64::from(e[2]) * z[2]) * inv_area;
    let (t0, dtx, dty) = ((ORIGIN_DISTANCE - dot(e0)) as f32, -dot(sx) as f32, -dot(sy) as f32);
    Some(SmallScan { cols, rows, e0, sx, sy, min_e, t0, dtx, dty, face: f })
}

/// The pixels whose centre lies in `[lo, hi]` (fixed point), clipped to `0..n`.
#[inline(always)]
fn centre_range(lo: i32, hi: i32, n: usize) -> Option<(usize, usize)> {
    let first = ((i64::from(lo) - ONE / 2 + ONE - 1) >> SUBPIXEL_BITS).max(0);
    let last = ((i64::from(hi) - ONE / 2) >> SUBPIXEL_BITS).min(n as i64 - 1);
    (first <= last).then_some((first as usize, last as usize))
}

/// The fixed-point coordinate of the centre of pixel `i`.
#[inline(always)]
fn centre(i: usize) -> i64 {
    (i as i64) * ONE + ONE / 2
}

/// Whether a pixel centre exactly on an edge running `(dx, dy)` in a face's positive
/// orientation belongs to that face: exactly one of `(dx, dy)` and `(-dx, -dy)` does.
#[inline(always)]
fn owns(dx: i64, dy: i64) -> bool {
    dy > 0 || (dy == 0 && dx < 0)
}

/// The edge values `E_k` at the fixed-point point `c` (module doc).
#[inline(always)]
fn edges_at(v: [Vert; 3], c: [i64; 2]) -> ([i64; 3], [[i64; 2]; 3]) {
    let r = v.map(|q| [i64::from(q.x) - c[0], i64::from(q.y) - c[1]]);
    let cross = |a: [i64; 2], b: [i64; 2]| a[0] * b[1] - a[1] * b[0];
    ([cross(r[1], r[2]), cross(r[2], r[0]), cross(r[0], r[1])], r)
}

/// The ray parameter at the one pixel centre `(i, j)` of a face, if the centre is inside
/// (the same integers and ties as [`FixedTri`]; for faces whose box holds one centre).
#[inline(always)]
fn sample_one(v: [Vert; 3], i: usize, j: usize) -> Option<f64> {
    let (e, r) = edges_at(v, [centre(i), centre(j)]);
    let area = e[0] + e[1] + e[2];
    if area == 0 {
        return None;
    }
    let s = area.signum();
    let inside = (0..3).all(|k| {
        let x = e[k] * s;
        x > 0
            || (x == 0 && {
                let (a, b) = (r[(k + 1) % 3], r[(k + 2) % 3]);
                owns((b[0] - a[0]) * s, (b[1] - a[1]) * s)
            })
    });
    let z =
        e[0] as f64 * f64::from(v[0].z) + e[1] as f64 * f64::from(v[1].z) + e[2] as f64 * f64::from(v[2].z);
    inside.then(|| ORIGIN_DISTANCE - z / area as f64)
}

/// A face in fixed point with positive orientation: edge functions
/// `E_k(p) = a_k p.x + b_k p.y + c_k` (edge k opposite corner k, `>= 0` inside).
pub(crate) struct FixedTri {
    a: [i64; 3],
    b: [i64; 3],
    c: [i64; 3],
    /// 0 where a centre exactly on edge k belongs to this face, 1 where it does not: the
    /// least value of `E_k` inside.
    min_e: [i64; 3],
    /// Depth coordinate per corner (in the face's order after `swapped`).
    z: [f64; 3],
    inv_area: f64,
}

impl FixedTri {
    /// `None` for a face seen edge-on (zero area in fixed point).
    #[inline(always)]
    fn new(v: [Vert; 3]) -> Option<FixedTri> {
        let p = v.map(|q| [i64::from(q.x), i64::from(q.y)]);
        let area = (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]);
        if area == 0 {
            return None;
        }
        let swapped = area < 0;
        let (p, z) =
            if swapped { ([p[0], p[2], p[1]], [v[0].z, v[2].z, v[1].z]) } else { (p, v.map(|q| q.z)) };
        let (mut a, mut b, mut c, mut min_e) = ([0; 3], [0; 3], [0; 3], [0; 3]);
        for k in 0..3 {
            let (s, e) = (p[(k + 1) % 3], p[(k + 2) % 3]);
            let (dx, dy) = (e[0] - s[0], e[1] - s[1]);
            a[k] = -dy;
            b[k] = dx;
            c[k] = dy * s[0] - dx * s[1];
            min_e[k] = i64::from(!owns(dx, dy));
        }
        Some(FixedTri { a, b, c, min_e, z: z.map(f64::from), inv_area: 1.0 / area.abs() as f64 })
    }

    /// The edge values at the centre of pixel `(i, j)`.
    #[inline(always)]
    fn at(&self, i: usize, j: usize) -> [i64; 3] {
        let (x, y) = (centre(i), centre(j));
        [0, 1, 2].map(|k| self.a[k] * x + self.b[k] * y + self.c[k])
    }

    /// The ray parameter `t = ORIGIN_DISTANCE - z` at edge values `e`.
    #[inline(always)]
    fn t(&self, e: [f64; 3]) -> f64 {
        ORIGIN_DISTANCE - (e[0] * self.z[0] + e[1] * self.z[1] + e[2] * self.z[2]) * self.inv_area
    }

    /// The scan of face `f` over the box `cols` x `rows`.
    #[inline(always)]
    fn box_scan(&self, cols: (usize, usize), rows: (usize, usize), f: u32) -> BoxScan {
        let (sx, sy) = (self.a.map(|a| a * ONE), self.b.map(|b| b * ONE));
        let e0 = self.at(cols.0, rows.0);
        let dt = |s: [i64; 3]| {
            -(s[0] as f64 * self.z[0] + s[1] as f64 * self.z[1] + s[2] as f64 * self.z[2]) * self.inv_area
        };
        let t0 = self.t(e0.map(|x| x as f64));
        BoxScan { cols, rows, e0, sx, sy, min_e: self.min_e, t0, dtx: dt(sx), dty: dt(sy), face: f }
    }
}

/// Where a covered pixel `(i, j)` lies on its face: the ray parameter `t` and the
/// barycentrics (weights of the face's corners in mesh order), from the corners'
/// projection in f64 before snapping (the snapped corners decide coverage only; on a face
/// a fraction of a pixel wide, snapping would move barycentrics by percents): `b_k = E_k /
/// (E_0 + E_1 + E_2)` at the centre, `t = ORIGIN_DISTANCE - sum_k b_k z_k`.
#[inline]
pub(crate) fn locate(m: &Projected<'_>, face: [u32; 3], (i, j): (usize, usize)) -> (f64, [f32; 3]) {
    let p = face.map(|c| m.pr.project(m.verts[c as usize]));
    let (x, y) = (i as f64 + 0.5, j as f64 + 0.5);
    let r = p.map(|q| [q[0] - x, q[1] - y]);
    let cross = |a: [f64; 2], b: [f64; 2]| a[0] * b[1] - a[1] * b[0];
    let e = [cross(r[1], r[2]), cross(r[2], r[0]), cross(r[0], r[1])];
    let area = e[0] + e[1] + e[2];
    if !(area.is_finite() && area != 0.0) {
        // Not reached for a face the visibility pass kept; the centroid keeps it harmless.
        return (ORIGIN_DISTANCE - (p[0][2] + p[1][2] + p[2][2]) / 3.0, [1.0 / 3.0; 3]);
    }
    let b = e.map(|v| v / area);
    (ORIGIN_DISTANCE - (b[0] * p[0][2] + b[1] * p[1][2] + b[2] * p[2][2]), b.map(|v| v as f32))
}

/// One edge function of the f64 path, `sign * ((p - o) x d)` with `o` the edge's
/// lexicographically smaller endpoint and `d` the vector to the other, so the two faces of
/// an edge compute the same value with opposite signs.
#[derive(Clone, Copy)]
struct Edge {
    ox: f64,
    oy: f64,
    dx: f64,
    dy: f64,
    sign: f64,
    /// Whether a centre exactly on the edge belongs to this face.
    owns_zero: bool,
}

impl Edge {
    /// The edge from `a` to `b` in the face's order.
    fn new(a: [f32; 3], b: [f32; 3]) -> Edge {
        let (a, b) = ([a[0] as f64, a[1] as f64], [b[0] as f64, b[1] as f64]);
        let (o, e, sign) = if (a[0], a[1]) <= (b[0], b[1]) { (a, b, 1.0) } else { (b, a, -1.0) };
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let owns_zero = dy > 0.0 || (dy == 0.0 && dx < 0.0);
        Edge { ox: o[0], oy: o[1], dx: e[0] - o[0], dy: e[1] - o[1], sign, owns_zero }
    }

    fn eval(&self, px: f64, py: f64) -> f64 {
        self.sign * (self.dx * (py - self.oy) - self.dy * (px - self.ox))
    }

    /// The same edge for the face's opposite orientation.
    fn flipped(self) -> Edge {
        Edge { sign: -self.sign, owns_zero: !self.owns_zero, ..self }
    }
}

/// A face of the f64 path ready for sampling: its three edge functions, inside positive.
struct Setup {
    /// `e[k]` is the edge opposite corner `k`.
    e: [Edge; 3],
    inv_area: f64,
    z: [f64; 3],
}

impl Setup {
    /// `None` for a face seen edge-on (zero projected area) or with non-finite corners.
    fn new(p: [[f32; 3]; 3]) -> Option<Setup> {
        let mut e = [Edge::new(p[1], p[2]), Edge::new(p[2], p[0]), Edge::new(p[0], p[1])];
        let mut area = e[2].eval(p[2][0] as f64, p[2][1] as f64);
        if !(area.is_finite() && area != 0.0) {
            return None;
        }
        if area < 0.0 {
            e = e.map(Edge::flipped);
            area = -area;
        }
        Some(Setup { e, inv_area: 1.0 / area, z: p.map(|q| q[2] as f64) })
    }

    /// The edge values at `(px, py)` when the centre is inside (ties by ownership).
    fn inside(&self, px: f64, py: f64) -> Option<[f64; 3]> {
        let v = self.e.map(|e| e.eval(px, py));
        let ok = |k: usize| v[k] > 0.0 || (v[k] == 0.0 && self.e[k].owns_zero);
        (ok(0) && ok(1) && ok(2)).then_some(v)
    }

    /// The ray parameter `t = ORIGIN_DISTANCE - z` at edge values `v`.
    fn t(&self, v: [f64; 3]) -> f64 {
        ORIGIN_DISTANCE - (v[0] * self.z[0] + v[1] * self.z[1] + v[2] * self.z[2]) * self.inv_area
    }
}

/// The inclusive range of pixel indices whose centre `i + 0.5` lies in `[lo, hi]`,
/// clipped to `0..n`; `None` when empty (or not finite).
fn centres(lo: f32, hi: f32, n: usize) -> Option<(usize, usize)> {
    let a = (lo - 0.5).ceil().max(0.0);
    let b = (hi - 0.5).floor().min(n as f32 - 1.0);
    (a <= b).then_some((a as usize, b as usize))
}

/// The f64 path for a face with a corner outside the guard band (corners as `[X, Y, z]`).
fn rasterize_far(p: [[f32; 3]; 3], f: u32, (w, h): (usize, usize), vis: &mut Visibility) {
    let lo = |k: usize| p.iter().map(|q| q[k]).fold(f32::INFINITY, f32::min);
    let hi = |k: usize| p.iter().map(|q| q[k]).fold(f32::NEG_INFINITY, f32::max);
    let Some((i0, i1)) = centres(lo(0), hi(0), w) else { return };
    let Some((j0, j1)) = centres(lo(1), hi(1), h) else { return };
    let Some(s) = Setup::new(p) else { return };
    let mut out = Target { depth: &mut vis.depth, face: &mut vis.face, w };
    for j in j0..=j1 {
        for i in i0..=i1 {
            if let Some(v) = s.inside(i as f64 + 0.5, j as f64 + 0.5) {
                offer(&mut out, j * w + i, s.t(v), f);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pixel-unit corners as projected vertices.
    fn verts(p: [[f64; 2]; 3]) -> [Vert; 3] {
        p.map(|q| Vert { x: fixed(q[0]), y: fixed(q[1]), z: 0.5 })
    }

    /// Which of `faces` cover the centre of pixel `(i, j)`, by the fixed-point rules.
    fn covering(faces: &[[Vert; 3]], i: usize, j: usize) -> usize {
        faces
            .iter()
            .filter(|v| {
                let mut vis = Visibility::default();
                vis.clear(64);
                let mut out = Target { depth: &mut vis.depth, face: &mut vis.face, w: 8 };
                Scalar.large(&FixedTri::new(**v).unwrap().box_scan((0, 7), (0, 7), 0), &mut out);
                let large = vis.face[j * 8 + i] == 0;
                vis.clear(64);
                let mut out = Target { depth: &mut vis.depth, face: &mut vis.face, w: 8 };
                Scalar.small(&small_scan(**v, (0, 7), (0, 7), 0).unwrap(), &mut out);
                assert_eq!(vis.face[j * 8 + i] == 0, large, "small and large scans at {i} {j}");
                let filled = vis.face[j * 8 + i] == 0;
                // The single-centre path agrees with the scan.
                assert_eq!(sample_one(**v, i, j).is_some(), filled, "{i} {j}");
                filled
            })
            .count()
    }

    #[test]
    fn a_shared_edge_through_pixel_centres_is_covered_once() {
        // Pairs of faces sharing an edge through pixel centres (a diagonal of the square
        // [0.5, 4.5]^2 in pixel units, or x = 2.5), in either winding: no centre is
        // covered twice, and each centre on the shared edge inside the square exactly once.
        let sq = [[0.5, 0.5], [4.5, 0.5], [4.5, 4.5], [0.5, 4.5]];
        let mid = [[2.5, 0.5], [2.5, 4.5]];
        let splits = [
            ([[sq[0], sq[1], sq[2]], [sq[0], sq[2], sq[3]]], true),
            ([[sq[0], sq[2], sq[1]], [sq[0], sq[2], sq[3]]], true),
            ([[mid[0], mid[1], sq[0]], [mid[1], mid[0], sq[1]]], false),
            ([[mid[0], mid[1], sq[0]], [mid[0], mid[1], sq[1]]], false),
        ];
        for (pair, diagonal) in splits {
            let faces = pair.map(verts);
            for j in 1..4 {
                for i in 1..4 {
                    let (px, py) = (i as f64 + 0.5, j as f64 + 0.5);
                    let on_edge = if diagonal { px == py } else { px == 2.5 };
                    let n = covering(&faces, i, j);
                    assert!(n <= 1, "({px}, {py}) covered twice by {pair:?}");
                    if on_edge {
                        assert_eq!(n, 1, "({px}, {py}) on the shared edge of {pair:?}");
                    }
                }
            }
        }
        assert!(FixedTri::new(verts([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]])).is_none(), "edge-on");
    }

    #[test]
    fn the_f64_path_covers_a_shared_edge_once() {
        let p = |x: f32, y: f32| [x, y, 0.0];
        let (a, b) = (p(2.5, -1e6), p(2.5, 1e6));
        let faces = [[a, b, p(-1e6, 0.0)], [b, a, p(1e6, 0.0)]];
        for j in 0..4 {
            for i in 0..5 {
                let (px, py) = (i as f64 + 0.5, j as f64 + 0.5);
                let n = faces.iter().filter(|f| Setup::new(**f).unwrap().inside(px, py).is_some()).count();
                assert_eq!(n, 1, "({px}, {py})");
            }
        }
    }

    /// Pseudo-random faces (64-bit LCG) of all sizes, some off the image: the AVX2 pass
    /// and the scalar pass give the same buffers bit for bit.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn the_avx2_pass_gives_the_scalar_bits() {
        if Avx2::detect().is_none() {
            eprintln!("skipping: no AVX2");
            return;
        }
        let mut s = 7u64;
        let mut next = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let (w, h) = (61, 47);
        let mut proj = Vec::new();
        let mut faces = Vec::new();
        for f in 0..3000u32 {
            let size = [0.7, 3.0, 12.0, 40.0, 90.0][f as usize % 5];
            let (cx, cy) = (next() * 80.0 - 10.0, next() * 66.0 - 10.0);
            for _ in 0..3 {
                let (x, y) = (cx + (next() - 0.5) * size, cy + (next() - 0.5) * size);
                proj.push(Vert { x: fixed(x), y: fixed(y), z: (next() * 2.0 - 1.0) as f32 });
            }
            faces.push([3 * f, 3 * f + 1, 3 * f + 2]);
        }
        let pr = Projector::new(&crate::views::fibonacci_views(1)[0], &RenderOptions::default());
        let verts = vec![[0.0f32; 3]; proj.len()];
        let m = Projected { faces: &faces, verts: &verts, proj: &proj, pr: &pr };
        let mut a = Visibility::default();
        rasterize_with(&m, (w, h), &mut a, &Scalar);
        let mut b = Visibility::default();
        let avx2 = Avx2::detect().unwrap();
        // SAFETY: AVX2 checked above.
        unsafe { rasterize_avx2(&m, (w, h), &mut b, &avx2) };
        let bits = |d: &[f32]| d.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a.depth), bits(&b.depth));
        assert_eq!(a.face, b.face);
        let covered = a.face.iter().filter(|&&f| f != u32::MAX).count();
        assert!(covered > w * h / 2, "{covered} of {} pixels covered", w * h);
    }
}

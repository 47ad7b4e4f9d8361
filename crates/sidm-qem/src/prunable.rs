//! The parts `prune.rs` may remove whole: the face components of the mesh, each with the
//! error of its removal (a one-sided Hausdorff bound to the other parts) and the collapse
//! error that keeps its shape, cheapest first. A leaf: the decimator's state holds it, the
//! pruning pass reads it.

use crate::flags::NONE;
use sidm_spatial::TriangleBvh;

/// A collapse inside a prunable part may move its surface by at most this fraction of
/// the part's bounding radius (around its vertices' centroid): beyond it the part loses
/// its shape, and waits to go whole instead. A closed box's cheapest collapse (an edge to
/// its midpoint) costs a third of its radius.
const SHAPE: f64 = 0.1;

/// The parts that may be pruned, cheapest first, and every part's faces.
#[derive(Debug, Clone)]
pub(crate) struct Prune {
    /// `(error, part)`, ascending; errors as fractions of the diagonal, all within the bound.
    order: Vec<(f64, u32)>,
    next: usize,
    /// Faces of part `p`: `faces[start[p] .. start[p + 1]]`.
    start: Vec<u32>,
    faces: Vec<u32>,
    /// Part of each vertex (NONE: unused).
    part_of: Vec<u32>,
    /// Per part: the largest collapse error that keeps its shape (infinite for a part
    /// that cannot be pruned).
    shape_limit: Vec<f64>,
}

/// Face components through shared vertices: (component per face, count).
fn components(faces: &[[u32; 3]], alive: &[bool], nv: usize) -> (Vec<u32>, usize) {
    let mut parent: Vec<u32> = (0..nv as u32).collect();
    fn find(p: &mut [u32], x: u32) -> u32 {
        let mut r = x;
        while p[r as usize] != r {
            r = p[r as usize];
        }
        let mut y = x;
        while p[y as usize] != r {
            let n = p[y as usize];
            p[y as usize] = r;
            y = n;
        }
        r
    }
    for (t, _) in faces.iter().zip(alive).filter(|(_, &a)| a) {
        for k in 1..3 {
            let (a, b) = (find(&mut parent, t[0]), find(&mut parent, t[k]));
            parent[a.max(b) as usize] = a.min(b);
        }
    }
    let mut id = vec![NONE; nv];
    let mut n = 0u32;
    let comp = faces
        .iter()
        .map(|t| {
            let r = find(&mut parent, t[0]) as usize;
            if id[r] == NONE {
                id[r] = n;
                n += 1;
            }
            id[r]
        })
        .collect();
    (comp, n as usize)
}

impl Prune {
    /// The prunable parts of the mesh of `tris` (live where `alive`) on `pos` within
    /// `bound` (fraction of the diagonal, `scale` source units long); None when there is
    /// nothing to prune (one part, or none within the bound).
    pub fn build(
        tris: &[[u32; 3]],
        alive: &[bool],
        pos: &[[f64; 3]],
        scale: f64,
        bound: f64,
    ) -> Option<Prune> {
        let (comp, n) = components(tris, alive, pos.len());
        if n < 2 {
            return None;
        }
        let mut start = vec![0u32; n + 1];
        for (&c, _) in comp.iter().zip(alive).filter(|(_, &a)| a) {
            start[c as usize + 1] += 1;
        }
        for p in 0..n {
            start[p + 1] += start[p];
        }
        let mut fill = start.clone();
        let mut faces = vec![0u32; start[n] as usize];
        for (f, (&c, _)) in comp.iter().zip(alive).enumerate().filter(|(_, (_, &a))| a) {
            faces[fill[c as usize] as usize] = f as u32;
            fill[c as usize] += 1;
        }
        let live: Vec<[u32; 3]> = faces.iter().map(|&f| tris[f as usize]).collect();
        let bvh = TriangleBvh::new(pos, &live).ok()?;
        // `live` is in part order: the BVH's face i belongs to the part holding slot i.
        let part_of_slot: Vec<u32> =
            (0..n as u32).flat_map(|p| (start[p as usize]..start[p as usize + 1]).map(move |_| p)).collect();
        let reach = bound * scale;
        let mut order = Vec::new();
        for p in 0..n as u32 {
            let own = &live[start[p as usize] as usize..start[p as usize + 1] as usize];
            if let Some(e) = removal_error(pos, own, &bvh, &part_of_slot, p, reach) {
                order.push((e / scale, p));
            }
        }
        if order.is_empty() {
            return None;
        }
        order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut part_of = vec![NONE; pos.len()];
        for p in 0..n {
            for t in &live[start[p] as usize..start[p + 1] as usize] {
                for &v in t {
                    part_of[v as usize] = p as u32;
                }
            }
        }
        let mut shape_limit = vec![f64::INFINITY; n];
        for &(_, p) in &order {
            let own = &live[start[p as usize] as usize..start[p as usize + 1] as usize];
            shape_limit[p as usize] = SHAPE * bounding_radius(pos, own) / scale;
        }
        Some(Prune { order, next: 0, start, faces, part_of, shape_limit })
    }

    /// Would a collapse of error `e` at vertex `v` cost its part its shape?
    #[inline]
    pub fn breaks_shape(&self, v: u32, e: f64) -> bool {
        let p = self.part_of[v as usize];
        p != NONE && e > self.shape_limit[p as usize]
    }

    /// The error of the next part to prune, if any is left.
    pub fn next_error(&self) -> Option<f64> {
        self.order.get(self.next).map(|e| e.0)
    }

    /// The next part to prune, if any is left.
    pub fn next_part(&self) -> Option<u32> {
        self.order.get(self.next).map(|e| e.1)
    }

    /// The next part to prune and its error, now counted as pruned.
    pub fn take_next(&mut self) -> Option<(f64, u32)> {
        let &e = self.order.get(self.next)?;
        self.next += 1;
        Some(e)
    }

    /// The faces of part `p`.
    pub fn faces_of(&self, p: u32) -> &[u32] {
        &self.faces[self.start[p as usize] as usize..self.start[p as usize + 1] as usize]
    }
}

/// The largest distance from the centroid of `own`'s vertices (each counted per corner) to
/// one of them.
fn bounding_radius(pos: &[[f64; 3]], own: &[[u32; 3]]) -> f64 {
    let n = (3 * own.len()) as f64;
    let mut c = [0.0; 3];
    for &v in own.iter().flatten() {
        for k in 0..3 {
            c[k] += pos[v as usize][k] / n;
        }
    }
    own.iter()
        .flatten()
        .map(|&v| (0..3).map(|k| (pos[v as usize][k] - c[k]).powi(2)).sum::<f64>())
        .fold(0.0, f64::max)
        .sqrt()
}

/// The largest distance from `own`'s vertices and face centroids to the faces of other
/// parts, or None when it exceeds `reach` (absolute units).
fn removal_error(
    pos: &[[f64; 3]],
    own: &[[u32; 3]],
    bvh: &TriangleBvh,
    part_of_slot: &[u32],
    part: u32,
    reach: f64,
) -> Option<f64> {
    let mut worst: f64 = 0.0;
    for t in own {
        let p = t.map(|v| pos[v as usize]);
        let c = [0, 1, 2].map(|k| (p[0][k] + p[1][k] + p[2][k]) / 3.0);
        for q in [p[0], p[1], p[2], c] {
            let mut best = f64::INFINITY;
            bvh.for_each_within(q, reach, |slot, d2| {
                if part_of_slot[slot as usize] != part {
                    best = best.min(d2);
                }
            });
            if best > reach * reach {
                return None;
            }
            worst = worst.max(best.sqrt());
        }
    }
    Some(worst)
}

#[cfg(test)]
mod tests {
    use crate::state::Decimator;
    use crate::DecimateOptions;
    use sidm_mesh::shapes;

    #[test]
    fn a_box_on_a_panel_is_prunable_and_a_far_one_is_not() {
        let mut m = shapes::grid(10, 10, 1.0);
        for (z, s) in [(0.006, 0.01), (0.5, 0.01)] {
            let cube = shapes::uv_cube();
            let base = m.positions.len() as u32;
            m.positions.extend(cube.positions.iter().map(|p| [0.5 + s * p[0], 0.5 + s * p[1], z + s * p[2]]));
            m.faces.extend(cube.faces.iter().map(|t| t.map(|v| v + base)));
        }
        let d =
            Decimator::new(&m, &DecimateOptions { prune_error: Some(0.01), ..Default::default() }).unwrap();
        let pr = d.prune.as_deref().expect("something to prune");
        assert_eq!(pr.order.len(), 1, "{:?}", pr.order);
        let (e, part) = pr.order[0];
        assert_eq!(part, 1);
        // The box's top corners are 0.011 above the panel; the diagonal is sqrt(2 + 0.505^2).
        let diag = (2.0f64 + 0.505f64.powi(2)).sqrt();
        assert!((e - 0.011 / diag).abs() < 1e-6, "{e}");
    }
}

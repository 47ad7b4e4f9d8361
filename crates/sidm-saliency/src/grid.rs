//! A uniform cell grid over the used vertices, sorted by cell (counting sort, stable in
//! vertex id), with structure-of-arrays coordinates for the Gaussian kernels.
//!
//! Cells have side `h = reach_radius / REACH`, so every pair closer than `reach_radius`
//! lies in cells at most `REACH` apart along each axis. Axis 0 of the grid is the longest
//! extent of the bounding box (more layers for the slab decomposition); distances do not
//! depend on the axis permutation. Cells are numbered `(c0 * n1 + c1) * n2 + c2`, so a
//! run of consecutive `c2` cells is one contiguous range of sorted vertices and a layer
//! (fixed `c0`) is one contiguous range too.

use rayon::prelude::*;
use std::ops::Range;

/// Lanes processed together by the saliency kernels: 8 f64, one `__m512d` of the AVX-512
/// kernel, and the chunk of sorted vertices (and the sum block) the symmetric pass works on;
/// the grid aligns its chunks to it.
pub(crate) const LANES: usize = 8;

/// Cells per search radius along one axis.
pub(crate) const REACH: usize = 2;

/// Most forward runs of one vertex: the own cell, `REACH` rows of the own layer and
/// `REACH (2 REACH + 1)` rows of the next layers.
pub(crate) const MAX_RUNS: usize = 1 + REACH + REACH * (2 * REACH + 1);

pub(crate) struct Grid {
    pub(crate) dims: [usize; 3],
    /// Cell `c` holds sorted vertices `cell_start[c]..cell_start[c + 1]`.
    pub(crate) cell_start: Vec<u32>,
    /// Sorted index -> vertex id.
    pub(crate) order: Vec<u32>,
    /// Sorted coordinates (grid axes) and curvature, padded with `LANES` zeros, 64-byte
    /// aligned (a chunk of `LANES` from a multiple of `LANES` is one cache line).
    pub(crate) xs: Lanes,
    pub(crate) ys: Lanes,
    pub(crate) zs: Lanes,
    pub(crate) cs: Lanes,
    origin: [f64; 3],
    h: f64,
    axes: [usize; 3],
}

impl Grid {
    /// Grid over the vertices whose `curvature` is finite, for pairs closer than
    /// `reach_radius` (> 0).
    pub(crate) fn new(positions: &[[f64; 3]], curvature: &[f64], reach_radius: f64) -> Grid {
        let valid = |v: usize| curvature[v].is_finite();
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for (v, p) in positions.iter().enumerate() {
            if valid(v) {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
        }
        let mut h = reach_radius / REACH as f64;
        let mut axes = [0usize, 1, 2];
        let ext = |k: usize| if hi[k] >= lo[k] { hi[k] - lo[k] } else { 0.0 };
        axes.sort_by(|&a, &b| ext(b).total_cmp(&ext(a)));
        let origin = [lo[axes[0]], lo[axes[1]], lo[axes[2]]];
        // Any side >= reach / REACH is correct; widen it when the radius is tiny against
        // the extent (a bad --diag) so the cell array stays within a few per vertex.
        let used = curvature.iter().filter(|c| c.is_finite()).count();
        let cap = (8 * used).max(4096) as f64;
        let cells_for = |h: f64| axes.map(|a| (ext(a) / h).floor() + 1.0);
        while {
            let d = cells_for(h);
            d[0] * d[1] * d[2] > cap
        } {
            h *= 2.0;
        }
        let dims = cells_for(h).map(|d| d as usize);
        Grid::empty(dims, origin, h, axes).same_cells(positions, curvature)
    }

    /// The cell geometry without points.
    fn empty(dims: [usize; 3], origin: [f64; 3], h: f64, axes: [usize; 3]) -> Grid {
        Grid {
            dims,
            cell_start: Vec::new(),
            order: Vec::new(),
            xs: Lanes::default(),
            ys: Lanes::default(),
            zs: Lanes::default(),
            cs: Lanes::default(),
            origin,
            h,
            axes,
        }
    }

    /// A grid with this grid's cells (origin, side, axes, dims) over the points whose
    /// `values` are finite (`cs` holds the values). Points outside the cell box go to the
    /// nearest border cell, which keeps every pair closer than the reach radius at most
    /// `REACH` cells apart when the other point is inside the box.
    pub(crate) fn same_cells(&self, positions: &[[f64; 3]], values: &[f64]) -> Grid {
        let valid = |v: usize| values[v].is_finite();
        let (dims, axes) = (self.dims, self.axes);
        let mut grid = Grid::empty(dims, self.origin, self.h, axes);
        let ncell = dims[0] * dims[1] * dims[2];
        let cell_of: Vec<u32> = positions
            .par_iter()
            .with_min_len(4096)
            .enumerate()
            .map(|(v, p)| if valid(v) { grid.cell_index(grid.cell_coords(*p)) as u32 } else { u32::MAX })
            .collect();
        let mut start = vec![0u32; ncell + 1];
        for &c in &cell_of {
            if c != u32::MAX {
                start[c as usize + 1] += 1;
            }
        }
        for c in 0..ncell {
            start[c + 1] += start[c];
        }
        let m = start[ncell] as usize;
        let mut fill = start.clone();
        let mut order = vec![0u32; m];
        for (v, &c) in cell_of.iter().enumerate() {
            if c != u32::MAX {
                order[fill[c as usize] as usize] = v as u32;
                fill[c as usize] += 1;
            }
        }
        // Within a cell, by the axis-2 coordinate (then id): a run of consecutive axis-2
        // cells is then sorted by that coordinate and can be trimmed by binary search. The
        // layers are sorted in parallel (a total order: the same result).
        let per = dims[1] * dims[2];
        let mut layers: Vec<(usize, &mut [u32])> = Vec::with_capacity(dims[0]);
        let mut rest: &mut [u32] = &mut order;
        for l in 0..dims[0] {
            let (a, b) = rest.split_at_mut((start[(l + 1) * per] - start[l * per]) as usize);
            layers.push((l, a));
            rest = b;
        }
        layers.into_par_iter().for_each(|(l, layer)| {
            let base = start[l * per] as usize;
            for c in l * per..(l + 1) * per {
                let cell = &mut layer[start[c] as usize - base..start[c + 1] as usize - base];
                cell.sort_by(|&a, &b| {
                    positions[a as usize][axes[2]].total_cmp(&positions[b as usize][axes[2]]).then(a.cmp(&b))
                });
            }
        });
        let coord = |k: usize| Lanes::gather(&order, |v| positions[v as usize][axes[k]], m + LANES);
        grid.xs = coord(0);
        grid.ys = coord(1);
        grid.zs = coord(2);
        grid.cs = Lanes::gather(&order, |v| values[v as usize], m + LANES);
        grid.cell_start = start;
        grid.order = order;
        grid
    }

    /// Number of sorted (used) vertices.
    pub(crate) fn len(&self) -> usize {
        self.order.len()
    }

    /// Cell coordinates of a point (clamped into the grid).
    pub(crate) fn cell_coords(&self, p: [f64; 3]) -> [usize; 3] {
        let mut c = [0usize; 3];
        for k in 0..3 {
            let t = ((p[self.axes[k]] - self.origin[k]) / self.h).floor();
            c[k] = if t > 0.0 { (t as usize).min(self.dims[k] - 1) } else { 0 };
        }
        c
    }

    #[inline]
    pub(crate) fn cell_index(&self, c: [usize; 3]) -> usize {
        (c[0] * self.dims[1] + c[1]) * self.dims[2] + c[2]
    }

    /// The minimum corner of the cell box, in grid axes.
    pub(crate) fn origin(&self) -> [f64; 3] {
        self.origin
    }

    /// Grid axis k is mesh axis `axes()[k]`.
    pub(crate) fn axes(&self) -> [usize; 3] {
        self.axes
    }

    /// A point in grid axis order.
    #[inline]
    pub(crate) fn to_grid_axes(&self, p: [f64; 3]) -> [f64; 3] {
        [p[self.axes[0]], p[self.axes[1]], p[self.axes[2]]]
    }

    /// Sorted vertices of layer `c0`.
    pub(crate) fn layer(&self, c0: usize) -> Range<usize> {
        let per = self.dims[1] * self.dims[2];
        self.cell_start[c0 * per] as usize..self.cell_start[(c0 + 1) * per] as usize
    }

    /// Sorted vertices of the cells `(c0, c1, lo2..=hi2)`, one contiguous range.
    #[inline]
    pub(crate) fn run(&self, c0: usize, c1: usize, lo2: usize, hi2: usize) -> Range<usize> {
        let a = self.cell_index([c0, c1, lo2]);
        let b = self.cell_index([c0, c1, hi2]);
        self.cell_start[a] as usize..self.cell_start[b + 1] as usize
    }

    /// The part of `run` (cells of column `(c0, c1)`, sorted by axis 2) that can lie within
    /// `r` of `q` (grid axes): the axis-2 window of the sphere's section over the column,
    /// widened by a relative 1e-9 so that it is always a superset.
    #[inline(always)]
    pub(crate) fn trim(&self, run: Range<usize>, c0: usize, c1: usize, q: [f64; 3], r: f64) -> Range<usize> {
        // A point is the box q..=q: the same arithmetic, so the same ranges.
        self.trim_box(run, c0, c1, q, q, r)
    }

    /// The part of `run` (cells of column `(c0, c1)`, sorted by axis 2) that can lie within
    /// `r` of some point of the box `lo..=hi` (grid axes), widened like [`Grid::trim`].
    #[inline(always)]
    pub(crate) fn trim_box(
        &self,
        run: Range<usize>,
        c0: usize,
        c1: usize,
        lo: [f64; 3],
        hi: [f64; 3],
        r: f64,
    ) -> Range<usize> {
        self.window(run, self.column_gap2(c0, c1, lo, hi), lo[2], hi[2], r)
    }

    /// Squared distance along grid axes 0 and 1 from the box `lo..=hi` to the column of
    /// cells `(c0, c1, *)` (0 inside it).
    #[inline(always)]
    pub(crate) fn column_gap2(&self, c0: usize, c1: usize, lo: [f64; 3], hi: [f64; 3]) -> f64 {
        let gap = |k: usize, c: usize| {
            let clo = self.origin[k] + c as f64 * self.h;
            let chi = clo + self.h;
            let g = (clo - hi[k]).max(lo[k] - chi);
            if g > 0.0 {
                g
            } else {
                0.0
            }
        };
        gap(0, c0) * gap(0, c0) + gap(1, c1) * gap(1, c1)
    }

    /// The part of `run` (sorted by axis 2, in a column at squared distance `dxy2` along
    /// axes 0 and 1) whose axis-2 coordinate can put it within `r` of some point with
    /// axis-2 coordinate in `zlo..=zhi`: the window of the sphere's section, `r` and the
    /// section widened by a relative 1e-9 so that it is always a superset.
    #[inline(always)]
    pub(crate) fn window(&self, run: Range<usize>, dxy2: f64, zlo: f64, zhi: f64, r: f64) -> Range<usize> {
        let r = r * (1.0 + 1e-9);
        if dxy2 >= r * r || run.is_empty() {
            return run.start..run.start;
        }
        let half = (r * r - dxy2).sqrt() * (1.0 + 1e-9);
        let (a, b) = (zlo - half, zhi + half);
        let zs = &self.zs[run.clone()];
        let i = zs.partition_point(|&z| z < a);
        let j = zs.partition_point(|&z| z <= b);
        run.start + i..run.start + j.max(i)
    }

    /// Calls `f` with every sorted range of the cells within `REACH` of cell `c`
    /// (all directions, the cell itself included), trimmed to what may lie within `r` of
    /// `q` (grid axes), in a fixed order.
    pub(crate) fn for_each_neighbour_run(
        &self,
        c: [usize; 3],
        q: [f64; 3],
        r: f64,
        mut f: impl FnMut(Range<usize>),
    ) {
        let span = |k: usize| c[k].saturating_sub(REACH)..=(c[k] + REACH).min(self.dims[k] - 1);
        let (lo2, hi2) = (c[2].saturating_sub(REACH), (c[2] + REACH).min(self.dims[2] - 1));
        for c0 in span(0) {
            for c1 in span(1) {
                f(self.trim(self.run(c0, c1, lo2, hi2), c0, c1, q, r));
            }
        }
    }

    /// The forward runs of sorted vertex `i` in cell `c`: every unordered pair of vertices
    /// at most `REACH` cells apart is produced exactly once over all `i` (offsets
    /// lexicographically greater than zero, plus the later vertices of the own cell),
    /// trimmed to what may lie within `r`. Returns the runs in `out[..count]`.
    #[inline(always)]
    pub(crate) fn forward_runs(
        &self,
        i: usize,
        c: [usize; 3],
        r: f64,
        out: &mut [Range<usize>; MAX_RUNS],
    ) -> usize {
        let mut cols: [(Range<usize>, f64); MAX_RUNS] = std::array::from_fn(|_| (0..0, 0.0));
        let n = self.forward_columns(i, c, &mut cols);
        let z = self.zs[i];
        for (o, (run, dxy2)) in out.iter_mut().zip(&cols[..n]) {
            *o = self.window(run.clone(), *dxy2, z, z, r);
        }
        n
    }

    /// The untrimmed forward runs of [`Grid::forward_runs`] with the squared distance of
    /// `i` to their column along axes 0 and 1 (to trim with [`Grid::window`]).
    #[inline(always)]
    pub(crate) fn forward_columns(
        &self,
        i: usize,
        c: [usize; 3],
        out: &mut [(Range<usize>, f64); MAX_RUNS],
    ) -> usize {
        let d = self.dims;
        let q = [self.xs[i], self.ys[i], self.zs[i]];
        let gap2 = |c0: usize, c1: usize| self.column_gap2(c0, c1, q, q);
        let (lo2, hi2) = (c[2].saturating_sub(REACH), (c[2] + REACH).min(d[2] - 1));
        // Own cell after i, then (0, 0, 1..=REACH).
        let own = self.run(c[0], c[1], c[2], (c[2] + REACH).min(d[2] - 1));
        out[0] = (i + 1..own.end, gap2(c[0], c[1]));
        let mut n = 1;
        for c1 in c[1] + 1..=(c[1] + REACH).min(d[1] - 1) {
            out[n] = (self.run(c[0], c1, lo2, hi2), gap2(c[0], c1));
            n += 1;
        }
        let (lo1, hi1) = (c[1].saturating_sub(REACH), (c[1] + REACH).min(d[1] - 1));
        for c0 in c[0] + 1..=(c[0] + REACH).min(d[0] - 1) {
            for c1 in lo1..=hi1 {
                out[n] = (self.run(c0, c1, lo2, hi2), gap2(c0, c1));
                n += 1;
            }
        }
        n
    }
}

/// A 64-byte aligned `[f64]` (whole cache lines of `LANES` values).
#[derive(Default)]
pub(crate) struct Lanes {
    lines: Vec<Line>,
    len: usize,
}

#[derive(Clone, Copy, Default)]
#[repr(C, align(64))]
struct Line([f64; LANES]);

impl Lanes {
    /// `value(ids[k])` at `k`, then zeros up to `len` (whole lines in parallel).
    fn gather(ids: &[u32], value: impl Fn(u32) -> f64 + Sync, len: usize) -> Lanes {
        let mut lines = vec![Line::default(); len.div_ceil(LANES)];
        lines.par_iter_mut().with_min_len(512).enumerate().for_each(|(i, line)| {
            for (k, x) in line.0.iter_mut().enumerate() {
                if let Some(&v) = ids.get(i * LANES + k) {
                    if i * LANES + k < len {
                        *x = value(v);
                    }
                }
            }
        });
        Lanes { lines, len }
    }
}

impl std::ops::Deref for Lanes {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        // SAFETY: `Line` is `repr(C)` of `LANES` f64 without padding, so the lines are
        // `LANES * lines.len() >= len` contiguous f64.
        unsafe { std::slice::from_raw_parts(self.lines.as_ptr().cast::<f64>(), self.len) }
    }
}

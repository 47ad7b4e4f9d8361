//! One-sided sums at a point (SPEC §3 sums of a vertex that moved or became used, in a
//! delta update): the neighbour runs of the point's cell (`Grid::for_each_neighbour_run`),
//! every run through one ISA's gather kernel.

use crate::grid::Grid;
use crate::kernel::{gather_run, reduce, Acc, Kernel, LANES, PORTABLE_FUSED};
use crate::single::{Kernel32, Lanes32};
#[cfg(target_arch = "x86_64")]
use crate::{kernel256, kernel512, single256};
use std::ops::Range;

/// One-sided sums at point `p` over all used vertices of `grid` (p itself included if it
/// is one of them).
pub(crate) fn gather_sums(grid: &Grid, kern: &Kernel, p: [f64; 3]) -> [f64; 16] {
    #[cfg(target_arch = "x86_64")]
    {
        if kernel512::available() {
            // SAFETY: the CPU supports AVX-512F (checked just above).
            return unsafe { gather_sums_avx512(grid, kern, p) };
        }
        if kernel256::available() {
            // SAFETY: the CPU supports AVX2 and FMA (checked just above).
            return unsafe { gather_sums_avx2(grid, kern, p) };
        }
    }
    gather_sums_portable::<PORTABLE_FUSED>(grid, kern, p)
}

/// The neighbour runs of `p` within `reach` fed to `run` (one ISA's gather kernel, with
/// `p` in grid axes through `point`) into accumulators from `zero`, reduced by `reduce`.
#[inline(always)]
fn gather_sums_with<A, P>(
    grid: &Grid,
    reach: f64,
    p: [f64; 3],
    point: impl Fn([f64; 3]) -> P,
    zero: impl Fn() -> A,
    mut run: impl FnMut(&P, Range<usize>, &mut A),
    reduce: impl Fn(&A) -> [f64; 16],
) -> [f64; 16] {
    let q = grid.to_grid_axes(p);
    let at = point(q);
    let mut acc = zero();
    grid.for_each_neighbour_run(grid.cell_coords(p), q, reach, |r| run(&at, r, &mut acc));
    reduce(&acc)
}

#[inline(always)]
pub(crate) fn gather_sums_portable<const F: bool>(grid: &Grid, kern: &Kernel, p: [f64; 3]) -> [f64; 16] {
    let zero = || -> Acc { [[0.0; LANES]; 16] };
    let run = |q: &[f64; 3], r, acc: &mut Acc| gather_run::<f64, F>(grid, kern, *q, r, acc);
    gather_sums_with(grid, kern.reach(), p, |q| q, zero, run, reduce)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn gather_sums_avx512(grid: &Grid, kern: &Kernel, p: [f64; 3]) -> [f64; 16] {
    let run = |q: &[f64; 3], r, acc: &mut _| kernel512::gather_run(grid, kern, *q, r, acc);
    gather_sums_with(grid, kern.reach(), p, |q| q, || kernel512::zero_acc(), run, |a| kernel512::reduce512(a))
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn gather_sums_avx2(grid: &Grid, kern: &Kernel, p: [f64; 3]) -> [f64; 16] {
    let run = |q: &[f64; 3], r, acc: &mut _| kernel256::gather_run(grid, kern, *q, r, acc);
    gather_sums_with(grid, kern.reach(), p, |q| q, || kernel256::zero_acc(), run, |a| kernel256::reduce256(a))
}

/// [`gather_sums`] in single precision (`lanes` of `grid`, `kern` the f32 form of the
/// kernel with reach `reach`).
pub(crate) fn gather_sums32(
    grid: &Grid,
    lanes: &Lanes32,
    kern: &Kernel32,
    reach: f64,
    p: [f64; 3],
) -> [f64; 16] {
    #[cfg(target_arch = "x86_64")]
    {
        if kernel256::available() {
            // SAFETY: the CPU supports AVX2 and FMA (checked just above).
            return unsafe { gather_sums32_avx2(grid, lanes, kern, reach, p) };
        }
    }
    gather_sums32_portable::<PORTABLE_FUSED>(grid, lanes, kern, reach, p)
}

#[inline(always)]
pub(crate) fn gather_sums32_portable<const F: bool>(
    grid: &Grid,
    lanes: &Lanes32,
    kern: &Kernel32,
    reach: f64,
    p: [f64; 3],
) -> [f64; 16] {
    let zero = || -> Acc<f32> { [[0.0; LANES]; 16] };
    let run = |q: &[f32; 3], r, acc: &mut Acc<f32>| gather_run::<f32, F>(lanes, kern, *q, r, acc);
    gather_sums_with(grid, reach, p, |q| lanes.point(q), zero, run, reduce)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
pub(crate) fn gather_sums32_avx2(
    grid: &Grid,
    lanes: &Lanes32,
    kern: &Kernel32,
    reach: f64,
    p: [f64; 3],
) -> [f64; 16] {
    let run = |q: &[f32; 3], r, acc: &mut _| single256::gather_run(lanes, kern, *q, r, acc);
    gather_sums_with(
        grid,
        reach,
        p,
        |q| lanes.point(q),
        || single256::zero_acc(),
        run,
        |a| single256::reduce(a),
    )
}

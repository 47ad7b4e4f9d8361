#!/usr/bin/env python3
"""Reference implementation of SPEC §1-§3 (OBJ cleaning, Taubin mean curvature, exact
Lee mesh saliency) in straightforward single-threaded numpy/scipy, written from
../shared/docs/SPEC.md alone. It is the anchor of the `sidm saliency` speed ratio
(benches/RESULTS.md, "Saliency kernels on AVX2") and a second implementation that
`scripts/test_saliency_reference.py` checks against `sidm saliency` to 1e-9.

    python3 scripts/saliency_reference.py MESH.obj --out VALUES.txt [--diag D] [--timing]

Writes one value per `v` record of the file, in file order, `nan` for vertices without a
face of non-zero area (SPEC §1). `--timing` prints the phase times to stderr.

The pipeline, vectorised with numpy (no Python loop over vertices or pairs):

    faces     fan-triangulated; repeated-index faces and duplicate faces (same vertex
              set, either orientation; the first kept) dropped            (SPEC §1)
    used      corners of the faces of non-zero area
    H         Taubin: sum over directed face edges (i -> j, area of the face) of
              area k_ij (tangent part != 0) / sum of the areas, k_ij = -2 n_i.d / |d|^2
    eps       0.003 * bounding-box diagonal of the used vertices (or --diag)
    sums      a cKDTree over the used vertices; blocks of targets query their 24 eps
              neighbourhood (sparse_distance_matrix); each unordered pair is kept once
              and adds to both ends; per scale from 12 eps down the pairs are filtered
              to d^2 < (2 sigma)^2 and exp(-d^2 / (2 sigma^2)) is summed by np.bincount
    S         min-max normalised |G(sigma) - G(2 sigma)| of the five scales, local
              maxima over the 1-ring with the 1e-9 tie rule, weighted by (M - m)^2
"""

import argparse
import sys
import time

import numpy as np
from scipy.spatial import cKDTree

SIGMA_MULTIPLES = np.array([2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0])
CENTRE_SURROUND = [(0, 2), (1, 4), (2, 5), (3, 6), (4, 7)]
TIE = 1e-9
EPS_PER_DIAGONAL = 0.003
# Targets per k-d tree query block (bounds the pair arrays to a few hundred MB).
BLOCK = 2048


def load_obj(path):
    """Positions (file order) and fan-triangulated faces, SPEC §1 cleaning applied."""
    positions = []
    faces = []
    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            if line.startswith("v "):
                positions.append([float(x) for x in line.split()[1:4]])
            elif line.startswith("f "):
                n = len(positions)
                idx = []
                for tok in line.split()[1:]:
                    k = int(tok.split("/", 1)[0])
                    idx.append(k - 1 if k > 0 else n + k)
                for a in range(1, len(idx) - 1):
                    faces.append((idx[0], idx[a], idx[a + 1]))
    p = np.array(positions, dtype=np.float64).reshape(-1, 3)
    f = np.array(faces, dtype=np.int64).reshape(-1, 3)
    # Repeated-index faces are not triangles.
    f = f[(f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])]
    # Duplicate faces (same vertex set in either orientation): keep the first.
    _, first = np.unique(np.sort(f, axis=1), axis=0, return_index=True)
    f = f[np.sort(first)]
    return p, f


def nonzero_area_faces(p, f):
    """The faces of non-zero area (|(b-a)x(c-a)| > 1e-12 Lmax^2) and their cross products."""
    a, b, c = p[f[:, 0]], p[f[:, 1]], p[f[:, 2]]
    e1, e2, e3 = b - a, c - a, c - b
    x = np.cross(e1, e2)
    cross = np.sqrt(np.einsum("ij,ij->i", x, x))
    lmax2 = np.maximum(np.maximum(np.einsum("ij,ij->i", e1, e1), np.einsum("ij,ij->i", e2, e2)),
                       np.einsum("ij,ij->i", e3, e3))
    keep = ~(cross <= 1e-12 * lmax2)
    return f[keep], x[keep]


def taubin_curvature(p, f, x):
    """SPEC §2 Taubin mean curvature over the non-zero-area faces f (cross products x);
    NaN for vertices no such face uses."""
    n = len(p)
    normal = np.zeros((n, 3))
    for k in range(3):
        for axis in range(3):
            normal[:, axis] += np.bincount(f[:, k], weights=x[:, axis], minlength=n)
    length = np.linalg.norm(normal, axis=1)
    zero = length == 0.0
    unit = normal / np.where(zero, 1.0, length)[:, None]
    area = 0.5 * np.linalg.norm(x, axis=1)
    # Directed edges i -> j of every face corner, weighted by the face's area.
    i = np.concatenate([f[:, 0], f[:, 0], f[:, 1], f[:, 1], f[:, 2], f[:, 2]])
    j = np.concatenate([f[:, 1], f[:, 2], f[:, 2], f[:, 0], f[:, 0], f[:, 1]])
    w = np.tile(area, 6)
    d = p[j] - p[i]
    ni = unit[i]
    dn = np.einsum("ij,ij->i", d, ni)
    t = d - dn[:, None] * ni
    tangent = np.einsum("ij,ij->i", t, t) != 0.0
    kij = -2.0 * dn / np.einsum("ij,ij->i", d, d)
    num = np.bincount(i, weights=np.where(tangent, w * kij, 0.0), minlength=n)
    total = np.bincount(i, weights=w, minlength=n)
    used = np.bincount(f.ravel(), minlength=n) > 0
    h = np.full(n, np.nan)
    h[used] = num[used] / total[used]
    h[used & zero] = 0.0
    return h


def gaussian_sums(x, c, eps):
    """Numerators and denominators (nu x 8 each) of SPEC §3's truncated Gaussians."""
    nu = len(x)
    num = np.tile(c[:, None], (1, 8))  # the self term: weight 1
    den = np.ones((nu, 8))
    radius2 = (2.0 * SIGMA_MULTIPLES * eps) ** 2
    reach = np.sqrt(radius2[-1])
    tree = cKDTree(x)
    for start in range(0, nu, BLOCK):
        end = min(start + BLOCK, nu)
        block = cKDTree(x[start:end])
        # A superset of the pairs closer than the reach (the strict test is below, in
        # this script's own arithmetic).
        m = block.sparse_distance_matrix(tree, reach * (1.0 + 1e-9), output_type="ndarray")
        i = m["i"].astype(np.int64) + start
        j = m["j"].astype(np.int64)
        once = j > i  # each unordered pair once; it adds to both ends
        i, j = i[once], j[once]
        dv = x[i] - x[j]
        d2 = np.einsum("ij,ij->i", dv, dv)
        for s in range(7, -1, -1):
            inside = d2 < radius2[s]
            i, j, d2 = i[inside], j[inside], d2[inside]
            sigma = SIGMA_MULTIPLES[s] * eps
            w = np.exp(-d2 / (2.0 * sigma * sigma))
            num[:, s] += np.bincount(i, weights=w * c[j], minlength=nu)
            num[:, s] += np.bincount(j, weights=w * c[i], minlength=nu)
            den[:, s] += np.bincount(i, weights=w, minlength=nu)
            den[:, s] += np.bincount(j, weights=w, minlength=nu)
    return num, den


def suppress(g, edges):
    """SPEC §3 centre-surround maps, normalisation and local-maximum suppression; `g`
    (nu x 8) Gaussians of the used vertices, `edges` directed 1-ring pairs (used index)."""
    out = np.zeros(len(g))
    a, b = edges
    for fine, coarse in CENTRE_SURROUND:
        s = np.abs(g[:, fine] - g[:, coarse])
        lo, hi = s.min(), s.max()
        norm = (s - lo) / (hi - lo) if hi > lo else np.zeros_like(s)
        big_m = norm.max()
        not_ge = np.bincount(a, weights=~(norm[a] >= norm[b] - TIE), minlength=len(g))
        gt = np.bincount(a, weights=norm[a] > norm[b] + TIE, minlength=len(g))
        maxima = (not_ge == 0) & (gt > 0) & (norm < big_m - TIE)
        small_m = norm[maxima].mean() if maxima.any() else 0.0
        out += norm * (big_m - small_m) ** 2
    return out


def saliency(p, f, diag=None, timing=None):
    """Per-vertex saliency (file order, NaN for unused vertices) and the diagonal used."""
    t0 = time.perf_counter()
    fz, cross = nonzero_area_faces(p, f)
    h = taubin_curvature(p, fz, cross)
    used = np.flatnonzero(np.isfinite(h))
    if len(used) == 0:
        raise ValueError("no vertex is used by a face of non-zero area")
    x = p[used]
    if diag is None:
        diag = float(np.linalg.norm(x.max(axis=0) - x.min(axis=0)))
    eps = EPS_PER_DIAGONAL * diag
    t1 = time.perf_counter()
    num, den = gaussian_sums(x, h[used], eps)
    t2 = time.perf_counter()
    # The 1-ring of a used vertex: the other corners of its non-zero-area faces.
    rank = np.full(len(p), -1, dtype=np.int64)
    rank[used] = np.arange(len(used))
    fr = rank[fz]
    a = np.concatenate([fr[:, 0], fr[:, 0], fr[:, 1], fr[:, 1], fr[:, 2], fr[:, 2]])
    b = np.concatenate([fr[:, 1], fr[:, 2], fr[:, 2], fr[:, 0], fr[:, 0], fr[:, 1]])
    s = suppress(num / den, (a, b))
    out = np.full(len(p), np.nan)
    out[used] = s
    t3 = time.perf_counter()
    if timing is not None:
        timing.update(curvature=t1 - t0, sums=t2 - t1, suppression=t3 - t2)
    return out, diag


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n", 1)[0])
    ap.add_argument("mesh")
    ap.add_argument("--out", required=True)
    ap.add_argument("--diag", type=float)
    ap.add_argument("--timing", action="store_true")
    args = ap.parse_args()
    t0 = time.perf_counter()
    p, f = load_obj(args.mesh)
    t1 = time.perf_counter()
    timing = {}
    values, _ = saliency(p, f, args.diag, timing)
    t2 = time.perf_counter()
    with open(args.out, "w") as out:
        out.write("".join("nan\n" if np.isnan(v) else repr(float(v)) + "\n" for v in values))
    t3 = time.perf_counter()
    if args.timing:
        phases = ", ".join(f"{k} {v:.2f} s" for k, v in timing.items())
        print(f"{args.mesh}: load {t1 - t0:.2f} s, {phases}, write {t3 - t2:.2f} s, "
              f"total {t3 - t0:.2f} s", file=sys.stderr)


if __name__ == "__main__":
    main()

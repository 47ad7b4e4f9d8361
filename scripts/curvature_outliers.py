#!/usr/bin/env python3
"""Which vertices dominate a mesh's saliency, and what geometry is under them (the tool
behind docs/decisions/070's account of dragon's SIDM cliff):

    python3 scripts/curvature_outliers.py MESH.obj [--diag D] [--top K] [--saliency S.txt]

Prints the mesh's Taubin mean curvature statistics (SPEC §2, computed by
scripts/saliency_reference.py's numpy implementation), the K vertices of largest |H| with
their 1-ring (every face's edge lengths and quality 4√3·area / Σ edge²), and the count of
micro-edges (shorter than 1e-3 and 1e-2 of the median edge). With `--saliency S.txt`
(the output of `sidm saliency MESH --diag D --out S.txt`) it also prints the saliency at
those vertices and the mesh's largest saliency values, so one can see whether a curvature
outlier sets the min–max normalisation of SPEC §3 and the JND of §4.
"""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import saliency_reference as ref  # noqa: E402


def quality(p, face):
    a, b, c = p[face]
    area2 = np.linalg.norm(np.cross(b - a, c - a))
    edges = [np.linalg.norm(b - a), np.linalg.norm(c - b), np.linalg.norm(a - c)]
    s = sum(e * e for e in edges)
    return edges, (2.0 * np.sqrt(3.0) * area2 / s if s > 0 else 0.0)


def micro_edges(p, f):
    e = np.unique(np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1), axis=0)
    length = np.linalg.norm(p[e[:, 0]] - p[e[:, 1]], axis=1)
    med = np.median(length)
    return len(e), med, int((length < 1e-3 * med).sum()), int((length < 1e-2 * med).sum())


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mesh")
    ap.add_argument("--top", type=int, default=5)
    ap.add_argument("--saliency", help="per-vertex saliency of MESH (sidm saliency --out)")
    a = ap.parse_args()
    p, f = ref.load_obj(a.mesh)
    fz, x = ref.nonzero_area_faces(p, f)
    h = ref.taubin_curvature(p, fz, x)
    used = np.isfinite(h)
    print(f"{a.mesh}: {len(f)} faces ({len(f) - len(fz)} of zero area), {used.sum()} used vertices")
    ah = np.where(used, np.abs(h), -1.0)
    print(f"|H|: mean {np.mean(ah[used]):.4g}, median {np.median(ah[used]):.4g}, max {ah.max():.4g}")
    n, med, below3, below2 = micro_edges(p, f)
    print(f"edges {n}, median length {med:.3g}: {below3} shorter than 1e-3 median, {below2} than 1e-2")
    s = np.loadtxt(a.saliency) if a.saliency else None
    for v in np.argsort(ah)[::-1][: a.top]:
        ring = np.where((f == v).any(axis=1))[0]
        extra = f", saliency {s[v]:.4g}" if s is not None else ""
        print(f"vertex {v}: H {h[v]:.4g} ({ah[v] / np.median(ah[used]):.3g}x the median |H|), {len(ring)} faces{extra}")
        for fi in ring:
            edges, q = quality(p, f[fi])
            print(f"    face {f[fi].tolist()}: edges {edges[0]:.2g} {edges[1]:.2g} {edges[2]:.2g}, quality {q:.2g}")
    if s is not None:
        ok = np.isfinite(s)
        top = np.argsort(np.where(ok, s, -np.inf))[::-1][: a.top]
        print(f"saliency: mean {np.mean(s[ok]):.4g}, std {np.std(s[ok]):.4g}, largest", end="")
        print("".join(f" v{v}={s[v]:.4g}" for v in top))


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""`sidm simplify X OUT --budget 0.05` (whole process) against MeshLab's plain quadric
edge collapse (pymeshlab, default settings, every parameter explicit, timed around the
filter call only) to the same face count, interleaved in one run (issue 22).

    python3 scripts/budget_vs_meshlab.py [--sidm PATH] [--reps N] [--budget B]
                                         [--out FILE.md] [MESH ...]

Without meshes: nefertiti, bunny, igea, dragon from ../shared/meshes, and nefertiti with
area-weighted vertex normals written into a temporary OBJ (`v//vn` faces: the attribute
path of the decimator). Each rep runs sidm once, then MeshLab once on a fresh copy of the
input; medians are reported with the range, the ratio of the medians, and sidm's phases
from its report (`time_ms`, medians over the reps). Writes the markdown table to stdout
(and FILE.md with --out), prefixed by the CPU model, its SIMD flags and the load average.
"""

import argparse
import importlib.metadata
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
import pymeshlab

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.join(ROOT, "..", "shared", "meshes")
PHASES = ["load", "init", "collapse", "saliency", "geometric", "bisection", "verify", "write"]

# meshing_decimation_quadric_edge_collapse, MeshLab 2025.07 defaults, all explicit (SPEC 7).
MESHLAB_DEFAULTS = dict(targetperc=0.0, qualitythr=0.3, preserveboundary=False, boundaryweight=1.0,
                        preservenormal=False, preservetopology=False, optimalplacement=True,
                        planarquadric=False, planarweight=0.001, qualityweight=False, autoclean=True,
                        selected=False)


def cpu_line():
    model, flags = "?", []
    with open("/proc/cpuinfo") as fh:
        for line in fh:
            if line.startswith("model name") and model == "?":
                model = line.split(":", 1)[1].strip()
            if line.startswith("flags") and not flags:
                flags = line.split(":", 1)[1].split()
    simd = [f for f in flags if f in ("sse4_2", "avx", "avx2", "fma", "avx512f", "avx512vl", "avx512bw")]
    return f"{model}, {os.cpu_count()} logical CPUs, SIMD: {' '.join(simd)}"


def with_normals(src, dst):
    """`src` (an OBJ of v/f lines) with area-weighted vertex normals, `f a//a b//b c//c`."""
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(src)
    m = ms.current_mesh()
    v, f = m.vertex_matrix(), m.face_matrix()
    n = np.zeros_like(v)
    fn = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    for k in range(3):
        np.add.at(n, f[:, k], fn)
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    with open(dst, "w") as fh:
        fh.write("".join(f"v {x!r} {y!r} {z!r}\n" for x, y, z in v))
        fh.write("".join(f"vn {x!r} {y!r} {z!r}\n" for x, y, z in n))
        fh.write("".join(f"f {a + 1}//{a + 1} {b + 1}//{b + 1} {c + 1}//{c + 1}\n" for a, b, c in f))


def run_sidm(sidm, mesh, budget, tmp):
    out, rep = os.path.join(tmp, "out.obj"), os.path.join(tmp, "report.json")
    t0 = time.perf_counter()
    p = subprocess.run([sidm, "simplify", mesh, out, "--budget", str(budget), "--report", rep, "--quiet"],
                       capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise SystemExit(f"sidm failed on {mesh}: {p.stderr.strip()}")
    with open(rep) as fh:
        r = json.load(fh)
    return wall, r


def run_meshlab(mesh_path, faces):
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(mesh_path)
    t0 = time.perf_counter()
    ms.meshing_decimation_quadric_edge_collapse(targetfacenum=int(faces), **MESHLAB_DEFAULTS)
    return time.perf_counter() - t0, ms.current_mesh().face_number()


def fmt(xs):
    return f"{statistics.median(xs):.2f} ({min(xs):.2f}–{max(xs):.2f})"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sidm", default=os.path.join(ROOT, "target", "release", "sidm"))
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--budget", type=float, default=0.05)
    ap.add_argument("--out")
    ap.add_argument("meshes", nargs="*")
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="sidm-budget-vs-meshlab-")
    meshes = a.meshes
    if not meshes:
        if not os.path.isdir(SHARED):
            print(f"skipping: {SHARED} is absent", file=sys.stderr)
            return
        meshes = [os.path.join(SHARED, m) for m in ("nefertiti.obj", "bunny.obj", "igea.obj", "dragon.obj")]
        normals = os.path.join(tmp, "nefertiti+normals.obj")
        with_normals(os.path.join(SHARED, "nefertiti.obj"), normals)
        meshes.insert(1, normals)
    # One untimed warm-up of each tool (page cache, pymeshlab's plugins).
    run_sidm(a.sidm, meshes[0], a.budget, tmp)
    run_meshlab(meshes[0], 1000)
    rows = []
    for mesh in meshes:
        walls, mls, phases, faces, sidm_val, haus = [], [], {k: [] for k in PHASES}, None, None, None
        for _ in range(a.reps):
            wall, r = run_sidm(a.sidm, mesh, a.budget, tmp)
            walls.append(wall)
            faces, sidm_val, haus = r["output"]["faces"], r["sidm"], r["hausdorff_max"]
            for k in PHASES:
                phases[k].append(r["time_ms"].get(k, 0.0))
            t, got = run_meshlab(mesh, faces)
            mls.append(t)
        ratio = statistics.median(walls) / statistics.median(mls)
        split = ", ".join(f"{k} {statistics.median(phases[k]):.0f}" for k in PHASES)
        name = os.path.basename(mesh)
        rows.append(f"| {name} | {r['input']['faces']} | {faces} | {sidm_val:.4f} | {haus:.2e} | {fmt(walls)} "
                    f"| {fmt(mls)} ({got} faces) | **{ratio:.2f}×** | {split} |")
        print(rows[-1], file=sys.stderr)
    load = open("/proc/loadavg").read().split()[:3]
    head = [f"CPU: {cpu_line()}; load average before/after: {' '.join(load)}; {a.reps} interleaved reps; "
            f"`sidm simplify X OUT --budget {a.budget}` whole process, MeshLab (pymeshlab "
            f"{importlib.metadata.version('pymeshlab')}) `meshing_decimation_quadric_edge_collapse` defaults, filter call only, "
            f"to sidm's face count.", "",
            "| mesh | faces | sidm output | SIDM | Hausdorff max | sidm s, median (range) | MeshLab s | ratio | sidm phases, ms (median) |",
            "|---|---:|---:|---:|---:|---|---|---:|---|"]
    text = "\n".join(head + rows) + "\n"
    print(text)
    if a.out:
        with open(a.out, "w") as fh:
            fh.write(text)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Issue 22's acceptance ratios, whole processes, interleaved in one run:

    python3 scripts/budget_vs_meshlab.py [--sidm PATH] [--reps N] [--budget B]
                                         [--sections budget,image,saliency,checks]
                                         [--out FILE.md] [MESH ...]

* budget: `sidm simplify X OUT --budget 0.05` against MeshLab's plain quadric edge collapse
  (pymeshlab, default settings, every parameter explicit, timed around the filter call
  only) to the same face count. Without meshes: nefertiti, bunny, igea, dragon and
  human_neutral (its own vertex normals) from ../shared/meshes, and nefertiti with
  area-weighted vertex normals written into a temporary OBJ (`v//vn` faces: the attribute
  path of the decimator). Each rep runs sidm once, then MeshLab once on a fresh copy of the
  input; medians are reported with the range, the ratio of the medians, and sidm's phases
  from its report (`time_ms`, medians over the reps).
* image: `--image-budget 0.01` against `--budget 0.05` on nefertiti and DamagedHelmet
  (../shared/assets), alternated.
* saliency: `sidm saliency igea.obj --out V` (exact) against
  `python3 scripts/saliency_reference.py igea.obj --out V`, alternated; the values are
  compared (largest |difference|).
* checks: every budget output's SIDM from scratch (`sidm compare SRC OUT --json`) against
  the budget, and the output and report (`time_ms` aside) of RAYON_NUM_THREADS=1 and 2.

Writes the markdown tables to stdout (and FILE.md with --out), prefixed by the CPU model,
its SIMD flags and the load average.
"""

import argparse
import importlib.metadata
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
import pymeshlab

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.join(ROOT, "..", "shared", "meshes")
ASSETS = os.path.join(ROOT, "..", "shared", "assets")
REFERENCE = os.path.join(ROOT, "scripts", "saliency_reference.py")
# CPU seconds of the last run_sidm (its process) or run_meshlab (the filter call), user + system.
CPU = [0.0]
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
        fh.write("".join(f"v {float(x)!r} {float(y)!r} {float(z)!r}\n" for x, y, z in v))
        fh.write("".join(f"vn {float(x)!r} {float(y)!r} {float(z)!r}\n" for x, y, z in n))
        fh.write("".join(f"f {a + 1}//{a + 1} {b + 1}//{b + 1} {c + 1}//{c + 1}\n" for a, b, c in f))


def children_cpu():
    """User + system CPU seconds of the finished child processes."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def out_path(mesh, tmp, tag=""):
    ext = os.path.splitext(mesh)[1]
    return os.path.join(tmp, f"out{tag}{ext}"), os.path.join(tmp, f"report{tag}.json")


def run_sidm(sidm, mesh, budget, tmp, rule="--budget", env=None, tag=""):
    out, rep = out_path(mesh, tmp, tag)
    t0, c0 = time.perf_counter(), children_cpu()
    p = subprocess.run([sidm, "simplify", mesh, out, rule, str(budget), "--report", rep, "--quiet"],
                       capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    CPU[0] = children_cpu() - c0
    if p.returncode != 0:
        raise SystemExit(f"sidm failed on {mesh}: {p.stderr.strip()}")
    with open(rep) as fh:
        r = json.load(fh)
    return wall, r


def run_meshlab(mesh_path, faces, save=None):
    """MeshLab's filter time, its face count, and load + filter + save (when `save` names a file)."""
    t_load = time.perf_counter()
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(mesh_path)
    t0, c0 = time.perf_counter(), time.process_time()
    ms.meshing_decimation_quadric_edge_collapse(targetfacenum=int(faces), **MESHLAB_DEFAULTS)
    t1 = time.perf_counter()
    CPU[0] = time.process_time() - c0
    if save:
        ms.save_current_mesh(save)
    return t1 - t0, ms.current_mesh().face_number(), time.perf_counter() - t_load


def fmt(xs):
    return f"{statistics.median(xs):.2f} ({min(xs):.2f}–{max(xs):.2f})"


def budget_rows(a, meshes, tmp):
    """The budget table's rows: sidm and MeshLab alternated, `a.reps` times per mesh."""
    # One untimed warm-up of each tool (pymeshlab's plugins, the binary's pages) on a small mesh.
    warm = os.path.join(SHARED, "spot.obj")
    run_sidm(a.sidm, warm, a.budget, tmp)
    run_meshlab(warm, 1000)
    rows = []
    for mesh in meshes:
        walls, mls, whole, phases, cpu_s, cpu_m = [], [], [], {k: [] for k in PHASES}, [], []
        for _ in range(a.reps):
            wall, r = run_sidm(a.sidm, mesh, a.budget, tmp)
            walls.append(wall)
            cpu_s.append(CPU[0])
            faces, sidm_val, haus = r["output"]["faces"], r["sidm"], r["hausdorff_max"]
            for k in PHASES:
                phases[k].append(r["time_ms"].get(k, 0.0))
            t, got, w = run_meshlab(mesh, faces, save=os.path.join(tmp, "meshlab.obj"))
            mls.append(t)
            cpu_m.append(CPU[0])
            whole.append(w)
        ratio = statistics.median(walls) / statistics.median(mls)
        ratio_whole = statistics.median(walls) / statistics.median(whole)
        split = ", ".join(f"{k} {statistics.median(phases[k]):.0f}" for k in PHASES)
        name = os.path.basename(mesh)
        rows.append(f"| {name} | {r['input']['faces']} | {faces} | {sidm_val:.4f} | {haus:.2e} | {fmt(walls)} "
                    f"| {fmt(mls)} ({got} faces) | **{ratio:.2f}×** | {fmt(whole)} | {ratio_whole:.2f}× | {fmt(cpu_s)} "
                    f"| {fmt(cpu_m)} | {statistics.median(cpu_s) / statistics.median(cpu_m):.2f}× | {split} |")
        print(rows[-1], file=sys.stderr)
    return [f"`sidm simplify X OUT --budget {a.budget}` whole process, MeshLab (pymeshlab "
            f"{importlib.metadata.version('pymeshlab')}) `meshing_decimation_quadric_edge_collapse` defaults, "
            f"filter call only, to sidm's face count; {a.reps} interleaved reps.", "",
            "| mesh | faces | sidm output | SIDM | Hausdorff max | sidm s, median (range) | MeshLab filter s | ratio "
            "| MeshLab load+filter+save s | ratio | sidm CPU s | MeshLab filter CPU s | CPU ratio "
            "| sidm phases, ms (median) |",
            "|---|---:|---:|---:|---:|---|---|---:|---|---:|---|---|---:|---|"] + rows


def image_rows(a, tmp):
    """`--image-budget 0.01` against `--budget B` on nefertiti and DamagedHelmet (or the meshes
    given), alternated."""
    rows = []
    for mesh in a.meshes or (os.path.join(SHARED, "nefertiti.obj"), os.path.join(ASSETS, "DamagedHelmet.glb")):
        if not os.path.exists(mesh):
            print(f"skipping {mesh}: absent", file=sys.stderr)
            continue
        sid, img, faces, cpu_s, cpu_i = [], [], {}, [], []
        for _ in range(a.reps):
            wall, r = run_sidm(a.sidm, mesh, a.budget, tmp)
            sid.append(wall)
            cpu_s.append(CPU[0])
            faces["sidm"] = r["output"]["faces"]
            wall, r = run_sidm(a.sidm, mesh, 0.01, tmp, rule="--image-budget")
            img.append(wall)
            cpu_i.append(CPU[0])
            faces["image"], err = r["output"]["faces"], r.get("image_error")
        ratio = statistics.median(img) / statistics.median(sid)
        rows.append(f"| {os.path.basename(mesh)} | {fmt(sid)} ({faces['sidm']} faces) | {fmt(img)} "
                    f"({faces['image']} faces, image error {err if err is None else round(err, 4)}) | **{ratio:.2f}×** | {fmt(cpu_s)} | {fmt(cpu_i)} "
                    f"| {statistics.median(cpu_i) / statistics.median(cpu_s):.2f}× |")
        print(rows[-1], file=sys.stderr)
    return [f"`sidm simplify X OUT --image-budget 0.01` against `--budget {a.budget}`, whole processes, "
            f"{a.reps} interleaved reps.", "",
            f"| mesh | `--budget {a.budget}` s, median (range) | `--image-budget 0.01` s | ratio "
            "| CPU s, budget | CPU s, image | CPU ratio |",
            "|---|---|---|---:|---|---|---:|"] + rows


def read_values(path):
    return np.array([float(x) for x in open(path).read().split()])


def saliency_rows(a, tmp):
    """Exact `sidm saliency` against the numpy/scipy reference on igea, alternated."""
    mesh = os.path.join(SHARED, "igea.obj")
    ours, ref = os.path.join(tmp, "sidm.txt"), os.path.join(tmp, "ref.txt")
    sid, py, cpu_s, cpu_p = [], [], [], []
    for _ in range(a.reps):
        t0, c0 = time.perf_counter(), children_cpu()
        subprocess.run([a.sidm, "saliency", mesh, "--out", ours], check=True, capture_output=True)
        sid.append(time.perf_counter() - t0)
        cpu_s.append(children_cpu() - c0)
        t0, c0 = time.perf_counter(), children_cpu()
        subprocess.run([sys.executable, REFERENCE, mesh, "--out", ref], check=True, capture_output=True)
        py.append(time.perf_counter() - t0)
        cpu_p.append(children_cpu() - c0)
    x, y = read_values(ours), read_values(ref)
    both = ~(np.isnan(x) | np.isnan(y))
    diff = float(np.max(np.abs(x[both] - y[both]))) if both.any() else float("nan")
    ratio = statistics.median(py) / statistics.median(sid)
    return [f"`sidm saliency igea.obj --out V` (exact) against `python3 scripts/saliency_reference.py igea.obj "
            f"--out V`, whole processes, {a.reps} interleaved reps.", "",
            "| mesh | sidm s, median (range) | reference s | reference / sidm | sidm CPU s | reference CPU s "
            "| CPU ratio | max \\|Δ value\\| |",
            "|---|---|---|---:|---|---|---:|---:|",
            f"| igea.obj | {fmt(sid)} | {fmt(py)} | **{ratio:.0f}×** | {fmt(cpu_s)} | {fmt(cpu_p)} "
            f"| {statistics.median(cpu_p) / statistics.median(cpu_s):.0f}× | {diff:.1e} |"]


def sidm_from_scratch(sidm, src, out):
    p = subprocess.run([sidm, "compare", src, out, "--json"], capture_output=True, text=True, check=True)
    return json.loads(p.stdout)["sidm"]


def check_rows(a, meshes, tmp):
    """Exact SIDM of each output from scratch, and 1 against 2 threads byte for byte."""
    rows = []
    for mesh in meshes:
        res = {}
        for n in (1, 2):
            env = dict(os.environ, RAYON_NUM_THREADS=str(n))
            _, r = run_sidm(a.sidm, mesh, a.budget, tmp, env=env, tag=f"-t{n}")
            r.pop("time_ms", None)
            r["output"].pop("file", None)  # the two runs write to different paths
            out, _ = out_path(mesh, tmp, f"-t{n}")
            res[n] = (open(out, "rb").read(), r)
        exact = sidm_from_scratch(a.sidm, mesh, out_path(mesh, tmp, "-t2")[0])
        same_mesh, same_report = res[1][0] == res[2][0], res[1][1] == res[2][1]
        rows.append(f"| {os.path.basename(mesh)} | {res[2][1]['output']['faces']} | {res[2][1]['sidm']:.6f} "
                    f"| {exact:.6f} | {'yes' if exact <= a.budget else '**no**'} | {'yes' if same_mesh else '**no**'} "
                    f"| {'yes' if same_report else '**no**'} |")
        print(rows[-1], file=sys.stderr)
    return ["Outputs: the report's SIDM, `sidm compare SRC OUT --json` from scratch, and RAYON_NUM_THREADS=1 "
            "against 2 (output bytes; report without `time_ms` and the output's path).", "",
            "| mesh | faces | report SIDM | compare SIDM | <= B | same output 1/2 threads | same report |",
            "|---|---:|---:|---:|---|---|---|"] + rows


def default_meshes(tmp):
    meshes = [os.path.join(SHARED, m) for m in ("nefertiti.obj", "bunny.obj", "igea.obj", "dragon.obj")]
    meshes.insert(1, os.path.join(tmp, "nefertiti+normals.obj"))
    meshes.insert(2, os.path.join(SHARED, "human_neutral.obj"))
    return meshes


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sidm", default=os.path.join(ROOT, "target", "release", "sidm"))
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--budget", type=float, default=0.05)
    ap.add_argument("--sections", default="budget,image,saliency,checks")
    ap.add_argument("--out")
    ap.add_argument("meshes", nargs="*")
    a = ap.parse_args()
    if not os.path.isdir(SHARED):
        print(f"skipping: {SHARED} is absent", file=sys.stderr)
        return
    tmp = tempfile.mkdtemp(prefix="sidm-budget-vs-meshlab-")
    meshes = [os.path.join(tmp, "nefertiti+normals.obj") if m == "nefertiti+normals" else m for m in a.meshes]
    if "nefertiti+normals" in a.meshes or not meshes:
        meshes = meshes or default_meshes(tmp)
        with_normals(os.path.join(SHARED, "nefertiti.obj"), os.path.join(tmp, "nefertiti+normals.obj"))
    load0 = " ".join(open("/proc/loadavg").read().split()[:3])
    sections = a.sections.split(",")
    blocks = []
    for name, rows in (("budget", lambda: budget_rows(a, meshes, tmp)), ("image", lambda: image_rows(a, tmp)),
                       ("saliency", lambda: saliency_rows(a, tmp)), ("checks", lambda: check_rows(a, meshes, tmp))):
        if name in sections:
            blocks.append("\n".join(rows()))
            print(blocks[-1], file=sys.stderr)
    load1 = " ".join(open("/proc/loadavg").read().split()[:3])
    head = f"CPU: {cpu_line()}; load average before: {load0}, after: {load1}."
    text = "\n\n".join([head] + blocks) + "\n"
    print(text)
    if a.out:
        with open(a.out, "w") as fh:
            fh.write(text)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Does SIDM see what the image metric sees? The validation study of issue 8.

    python3 scripts/validation.py [--sidm target/release/sidm] [--meshes-dir ../shared/meshes]
                                  [--meshes spot,fandisk,bunny,mountain,nefertiti] [--build]
                                  [--renderers target/release/examples/renderer_agreement]

For every mesh and every kept fraction r = 0.95, 0.90, ..., 0.05 (the budget's 5 % step):

    sidm order:    sidm simplify IN OUT --ratio r --quiet
                   (the decimator is deterministic: these are prefixes of one collapse sequence)
    MeshLab order: meshing_decimation_quadric_edge_collapse on the SPEC section 1 cleaned
                   geometry, targetfacenum = round(r * F), EVERY parameter passed on every call
                   (the filter remembers the previous call's parameters, SPEC section 7)
    measure:       sidm compare IN OUT --geometric --image --json   (SIDM taubin, RMS, image error)
                   sidm compare IN OUT --curvature cotan --json     (SIDM cotan)

then writes docs/validation.csv, prints per mesh and tool the Spearman rho of SIDM (both
estimators) and of the two-sided RMS against the image error (1 - mean SSIM over 24 views)
as a Markdown table, and draws docs/validation.png. `--from-csv` redoes the statistics and
the plot from an existing CSV without measuring again.

`--renderers BIN` (issue 22) also measures every output's image error with the ray caster,
the renderer before the rasteriser, by sidm-render's `renderer_agreement` example (built by
`--build`): column image_error_raycast, and a table of |rasteriser - ray caster| per mesh.
"""

import argparse
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "crates" / "sidm-bench" / "python"))

DEFAULT_MESHES = ["spot", "fandisk", "bunny", "mountain", "nefertiti"]
FRACTIONS = [round(1.0 - 0.05 * k, 2) for k in range(1, 20)]  # 0.95 ... 0.05 kept
TOOLS = ["sidm", "meshlab"]
COLUMNS = [
    "mesh", "tool", "kept", "removed", "source_faces", "faces", "sidm_taubin", "sidm_cotan",
    "hausdorff_rms", "hausdorff_max", "image_error", "image_ssim_min", "image_error_raycast",
    "decimate_s", "measure_s",
]


def meshlab_params(target_faces):
    """All parameters of the quadric filter, explicit (crates/sidm-bench/src/meshlab.rs,
    tool `meshlab-default`)."""
    return {
        "targetfacenum": int(target_faces),
        "targetperc": 0.0,
        "qualitythr": 0.3,
        "preserveboundary": False,
        "boundaryweight": 1.0,
        "preservenormal": False,
        "preservetopology": False,
        "optimalplacement": True,
        "planarquadric": False,
        "planarweight": 0.001,
        "qualityweight": False,
        "autoclean": True,
        "selected": False,
    }


def load_clean_obj(path):
    """Positions and triangles of an OBJ as sidm-bench gives them to MeshLab: polygons
    fan-triangulated on position indices (negative indices resolved), faces with a repeated
    index and duplicate faces (either orientation) dropped (SPEC section 1), unreferenced
    vertices dropped with their order kept, attributes stripped."""
    pos, faces = [], []
    with open(path, "r", encoding="utf-8", errors="replace") as fh:
        for line in fh:
            if line.startswith("v "):
                pos.append([float(x) for x in line.split()[1:4]])
            elif line.startswith("f "):
                idx = []
                for tok in line.split()[1:]:
                    i = int(tok.split("/")[0])
                    idx.append(i - 1 if i > 0 else len(pos) + i)
                for k in range(1, len(idx) - 1):
                    faces.append((idx[0], idx[k], idx[k + 1]))
    seen, kept = set(), []
    for f in faces:
        if len(set(f)) < 3:
            continue
        key = tuple(sorted(f))
        if key in seen:
            continue
        seen.add(key)
        kept.append(f)
    v = np.asarray(pos, dtype=np.float64)
    f = np.asarray(kept, dtype=np.int64)
    used = np.zeros(len(v), dtype=bool)
    used[f.ravel()] = True
    remap = np.cumsum(used) - 1
    return np.ascontiguousarray(v[used]), np.ascontiguousarray(remap[f], dtype=np.int32)


def write_obj(path, v, f):
    with open(path, "w") as out:
        out.writelines(f"v {x!r} {y!r} {z!r}\n" for x, y, z in v.tolist())
        out.writelines(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in f.tolist())


def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd))}: exit {p.returncode}: {p.stderr.strip()}")
    return p.stdout


def count_faces(obj_path):
    with open(obj_path) as fh:
        return sum(1 for line in fh if line.startswith("f "))


def measure(sidm, src, out):
    """SIDM (taubin, cotan), two-sided RMS / max and image error of `out` against `src`.
    A failing compare (e.g. degenerate saliency at a tiny face count) gives NaNs."""
    row = {}
    try:
        a = json.loads(run([sidm, "compare", src, out, "--geometric", "--image", "--json"]))
        row.update(sidm_taubin=a["sidm"], hausdorff_rms=a["hausdorff_rms"],
                   hausdorff_max=a["hausdorff_max"], image_error=a["image_error"],
                   image_ssim_min=a["image_ssim_min"])
    except RuntimeError as e:
        print(f"  warning: {e}", file=sys.stderr)
        row.update(sidm_taubin=math.nan, hausdorff_rms=math.nan, hausdorff_max=math.nan,
                   image_error=math.nan, image_ssim_min=math.nan)
    try:
        b = json.loads(run([sidm, "compare", src, out, "--curvature", "cotan", "--json"]))
        row["sidm_cotan"] = b["sidm"]
    except RuntimeError as e:
        print(f"  warning: {e}", file=sys.stderr)
        row["sidm_cotan"] = math.nan
    return row


def measure_raycast(renderers, src, out, raster):
    """The ray caster's image error of `out` (issue 22), and a check that the example's
    rasteriser value is the one `sidm compare --image` printed."""
    try:
        a = json.loads(run([renderers, src, out]).splitlines()[0])
    except RuntimeError as e:
        print(f"  warning: {e}", file=sys.stderr)
        return math.nan
    if math.isfinite(raster) and a["raster"] != raster:
        raise SystemExit(f"{out}: renderer_agreement's rasteriser value {a['raster']} is not "
                         f"sidm compare's {raster}: the binaries are from different builds")
    return a["raycast"]


def sweep(args):
    import pymeshlab

    rows = []
    with tempfile.TemporaryDirectory(prefix="sidm-validation-") as tmp:
        for name in args.meshes:
            src = str(Path(args.meshes_dir) / f"{name}.obj")
            v, f = load_clean_obj(src)
            info = json.loads(run([args.sidm, "info", src, "--json"]))
            if (info["faces"], info["used_vertices"]) != (len(f), len(v)):
                raise SystemExit(f"{name}: cleaned geometry {len(v)} v / {len(f)} f differs from "
                                 f"sidm info {info['used_vertices']} v / {info['faces']} f")
            n_faces = len(f)
            print(f"{name}: {n_faces} faces", file=sys.stderr, flush=True)
            for r in args.fractions:
                for tool in TOOLS:
                    out = os.path.join(tmp, f"{name}-{tool}-{r:.2f}.obj")
                    t0 = time.perf_counter()
                    if tool == "sidm":
                        run([args.sidm, "simplify", src, out, "--ratio", f"{r}", "--quiet"])
                    else:
                        ms = pymeshlab.MeshSet()
                        ms.add_mesh(pymeshlab.Mesh(vertex_matrix=v, face_matrix=f))
                        ms.meshing_decimation_quadric_edge_collapse(
                            **meshlab_params(round(r * n_faces)))
                        m = ms.current_mesh()
                        write_obj(out, m.vertex_matrix(), m.face_matrix())
                    t1 = time.perf_counter()
                    row = {"mesh": name, "tool": tool, "kept": r, "removed": round(1 - r, 2),
                           "source_faces": n_faces, "faces": count_faces(out)}
                    row.update(measure(args.sidm, src, out))
                    row["image_error_raycast"] = (
                        measure_raycast(args.renderers, src, out, row["image_error"])
                        if args.renderers else math.nan)
                    row.update(decimate_s=round(t1 - t0, 3),
                               measure_s=round(time.perf_counter() - t1, 3))
                    os.remove(out)
                    rows.append(row)
                    print(f"  {tool:7s} kept {r:.2f}: faces {row['faces']:7d}  "
                          f"sidm {row['sidm_taubin']:.4f}/{row['sidm_cotan']:.4f}  "
                          f"rms {row['hausdorff_rms']:.2e}  image {row['image_error']:.4f}  "
                          f"({row['decimate_s'] + row['measure_s']:.1f} s)",
                          file=sys.stderr, flush=True)
    return rows


def write_csv(path, rows):
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: (repr(r[k]) if isinstance(r[k], float) else r[k]) for k in COLUMNS})


def read_csv(path):
    rows = []
    with open(path) as fh:
        for r in csv.DictReader(fh):
            for k in COLUMNS:
                if k not in ("mesh", "tool"):
                    v = r.get(k, "nan")  # CSVs before issue 22 have no image_error_raycast
                    r[k] = float(v) if k not in ("source_faces", "faces") else int(v)
            rows.append(r)
    return rows


def renderer_table(rows, meshes):
    """|rasteriser - ray caster| of the image error per mesh and order (issue 22)."""
    out = ["| mesh | order | levels | max abs(raster − ray cast) | mean abs | largest at (removed, "
           "raster, ray cast) |", "|---|---|---:|---:|---:|---|"]
    worst = 0.0
    for mesh in meshes:
        for tool in TOOLS:
            sel = [r for r in rows if r["mesh"] == mesh and r["tool"] == tool
                   and math.isfinite(r["image_error_raycast"]) and math.isfinite(r["image_error"])]
            if not sel:
                continue
            d = [abs(r["image_error"] - r["image_error_raycast"]) for r in sel]
            k = int(np.argmax(d))
            worst = max(worst, d[k])
            r = sel[k]
            out.append(f"| {mesh} | {tool} | {len(sel)} | {d[k]:.2e} | {np.mean(d):.2e} | "
                       f"{r['removed'] * 100:.0f} %, {r['image_error']:.5f}, "
                       f"{r['image_error_raycast']:.5f} |")
    if len(out) == 2:
        return ""
    return "\n".join(out + ["", f"largest abs(raster − ray cast) over all rows: {worst:.2e}"])


def spearman(x, y):
    from scipy.stats import spearmanr

    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    if ok.sum() < 3:
        return math.nan, int(ok.sum())
    return float(spearmanr(x[ok], y[ok]).statistic), int(ok.sum())


def series(rows, mesh, tool, key):
    sel = sorted((r for r in rows if r["mesh"] == mesh and r["tool"] == tool),
                 key=lambda r: r["removed"])
    return np.array([r[key] for r in sel], dtype=float)


def reversals(s, img):
    """Adjacent 5 % steps where SIDM falls although the image error rises."""
    ds, di = np.diff(s), np.diff(img)
    return int(np.sum((ds < 0) & (di > 0)))


def summarise(rows, meshes):
    """The Markdown tables printed for docs/VALIDATION.md."""
    out = ["| mesh | order | ρ(SIDM taubin, image) | ρ(SIDM cotan, image) | ρ(RMS, image) | "
           "ρ(image, removed) | steps where SIDM taubin falls while image error rises | "
           "same, SIDM cotan |",
           "|---|---|---:|---:|---:|---:|---:|---:|"]
    for mesh in meshes:
        for tool in TOOLS:
            img = series(rows, mesh, tool, "image_error")
            if img.size == 0:
                continue
            st, sc = series(rows, mesh, tool, "sidm_taubin"), series(rows, mesh, tool, "sidm_cotan")
            rms, rem = series(rows, mesh, tool, "hausdorff_rms"), series(rows, mesh, tool, "removed")
            vals = [spearman(st, img), spearman(sc, img), spearman(rms, img), spearman(img, rem)]
            cells = [f"{rho:+.2f}" + ("" if n == img.size else f" (n={n})") for rho, n in vals]
            steps = img.size - 1
            out.append(f"| {mesh} | {tool} | " + " | ".join(cells)
                       + f" | {reversals(st, img)}/{steps} | {reversals(sc, img)}/{steps} |")
    # Pooled over meshes: does one SIDM value mean the same image error on every mesh?
    out += ["", "| pooled over all meshes and levels | ρ(SIDM taubin, image) | ρ(SIDM cotan, image) "
            "| ρ(RMS, image) |", "|---|---:|---:|---:|"]
    for tool in TOOLS + ["both"]:
        sel = [r for r in rows if tool == "both" or r["tool"] == tool]
        img = [r["image_error"] for r in sel]
        cells = [f"{spearman([r[k] for r in sel], img)[0]:+.2f}"
                 for k in ("sidm_taubin", "sidm_cotan", "hausdorff_rms")]
        out.append(f"| {tool} | " + " | ".join(cells) + " |")
    # Which estimator is steadier: mean per-mesh rho and reversals summed over meshes.
    out += ["", "| estimator | order | mean per-mesh ρ(SIDM, image) | steps where SIDM falls while "
            "image error rises, all meshes |", "|---|---|---:|---:|"]
    for key in ("sidm_taubin", "sidm_cotan"):
        for tool in TOOLS:
            rhos, rev, steps = [], 0, 0
            for mesh in meshes:
                img = series(rows, mesh, tool, "image_error")
                if img.size == 0:
                    continue
                s = series(rows, mesh, tool, key)
                rhos.append(spearman(s, img)[0])
                rev += reversals(s, img)
                steps += img.size - 1
            out.append(f"| {key[5:]} | {tool} | {np.nanmean(rhos):+.2f} | {rev}/{steps} |")
    # What each stop rule would pick on this sweep (sidm order, checkpoints every 5 %).
    out += ["", "| mesh (sidm order) | SIDM taubin ≤ 0.05 rule: removed, image error there "
            "| image error ≤ 0.01 rule: removed, SIDM taubin there |", "|---|---|---|"]
    for mesh in meshes:
        rem = series(rows, mesh, "sidm", "removed")
        if rem.size == 0:
            continue
        st, img = series(rows, mesh, "sidm", "sidm_taubin"), series(rows, mesh, "sidm", "image_error")
        out.append(f"| {mesh} | {last_pass(rem, st, img, 0.05)} | {last_pass(rem, img, st, 0.01)} |")
    return "\n".join(out)


def last_pass(removed, rule, other, limit, patience=1):
    """The level a stop rule `rule <= limit` picks on the sweep the way `sidm simplify
    --budget` walks its checkpoints (SPEC section 5, patience 1), at 5 % resolution (no
    bisection): the deepest passing level before `patience + 1` consecutive failures."""
    best, fails = -1, 0
    for k, value in enumerate(rule):
        if value <= limit:
            best, fails = k, 0
        else:
            fails += 1
            if fails > patience:
                break
    if best < 0:
        return "none (the first level fails)"
    return f"{removed[best] * 100:.0f} %, {other[best]:.4f}"


def plot(rows, meshes, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(meshes)
    cols = min(n, 3)
    nrows = math.ceil(n / cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(4.2 * cols, 3.2 * nrows), squeeze=False)
    colour = {"sidm": "tab:blue", "meshlab": "tab:orange"}
    for i, mesh in enumerate(meshes):
        ax = axes[i // cols][i % cols]
        ax2 = ax.twinx()
        for tool in TOOLS:
            rem = series(rows, mesh, tool, "removed") * 100
            ax.plot(rem, series(rows, mesh, tool, "image_error"), "-o", ms=2.5,
                    color=colour[tool], label=f"image error, {tool}")
            ax2.plot(rem, series(rows, mesh, tool, "sidm_taubin"), "--s", ms=2.5,
                     color=colour[tool], alpha=0.6, label=f"SIDM taubin, {tool}")
        ax.set_title(mesh, fontsize=10)
        ax.set_xlabel("faces removed (%)", fontsize=8)
        ax.set_ylabel("image error (1 − mean SSIM), solid", fontsize=7)
        ax2.set_ylabel("SIDM (taubin), dashed", fontsize=7)
        ax.tick_params(labelsize=7)
        ax2.tick_params(labelsize=7)
        ax.set_ylim(bottom=0)
        ax2.set_ylim(bottom=0)
        if i == 0:
            h1, l1 = ax.get_legend_handles_labels()
            h2, l2 = ax2.get_legend_handles_labels()
            ax.legend(h1 + h2, l1 + l2, fontsize=6, loc="upper left")
    for j in range(n, nrows * cols):
        axes[j // cols][j % cols].axis("off")
    fig.suptitle("Image error and SIDM along the 5 % reduction sweep (blue: sidm's collapse "
                 "order, orange: MeshLab)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    p.add_argument("--sidm", default=str(target / "release" / "sidm"),
                   help="the sidm binary (default: $CARGO_TARGET_DIR or target/, then release/sidm)")
    p.add_argument("--meshes-dir", default=str(REPO.parent / "shared" / "meshes"))
    p.add_argument("--meshes", default=",".join(DEFAULT_MESHES),
                   help="comma-separated names (dragon and igea are left out by default for time)")
    p.add_argument("--fractions", default=",".join(f"{r:.2f}" for r in FRACTIONS),
                   help="kept fractions (default 0.95,0.90,...,0.05)")
    p.add_argument("--out-dir", default=str(REPO / "docs"), help="where validation.csv/.png go")
    p.add_argument("--build", action="store_true",
                   help="cargo build --release -p sidm-cli (and the renderer_agreement example) first")
    p.add_argument("--renderers", nargs="?", const=str(target / "release" / "examples" / "renderer_agreement"),
                   help="also measure with the ray caster by this renderer_agreement binary "
                        "(default path when given without one)")
    p.add_argument("--from-csv", help="skip the sweep: statistics and plot from this CSV")
    args = p.parse_args()
    args.meshes = [m for m in args.meshes.split(",") if m]
    args.fractions = [float(x) for x in args.fractions.split(",")]
    out_dir = Path(args.out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    if args.from_csv:
        rows = read_csv(args.from_csv)
        args.meshes = [m for m in args.meshes if any(r["mesh"] == m for r in rows)]
    else:
        if args.build:
            subprocess.run(["cargo", "build", "--release", "-p", "sidm-cli"], cwd=REPO, check=True)
            if args.renderers:
                subprocess.run(["cargo", "build", "--release", "-p", "sidm-render", "--example",
                                "renderer_agreement"], cwd=REPO, check=True)
        from meshlab_common import versions

        ver = versions()
        print(f"pymeshlab {ver['pymeshlab']} ({ver['banner']}); sidm {run([args.sidm, '--version']).strip()}",
              file=sys.stderr)
        rows = sweep(args)
        write_csv(out_dir / "validation.csv", rows)
    plot(rows, args.meshes, out_dir / "validation.png")
    print(summarise(rows, args.meshes))
    table = renderer_table(rows, args.meshes)
    if table:
        print("\n" + table)
    print(f"\n{len(rows)} rows, {time.time() - t0:.0f} s", file=sys.stderr)


if __name__ == "__main__":
    main()

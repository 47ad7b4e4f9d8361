"""`python -m sidm.dask` with 1 and 2 LocalCluster workers (one thread each), interleaved:

    python python/bench/dask_scaling.py [ROUNDS] [MESH_DIR]

on the eight largest shared meshes (by face count) with --budgets 0.02,0.05 --format glb.
Prints one JSON line per run (workers, wall s, the per-file times of the summaries) and the
medians with their ratio. The wall time includes starting the LocalCluster.
"""

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

LARGEST = ["dragon", "igea", "sheen_cloth", "nefertiti", "bunny", "mountain", "human_neutral", "fandisk"]


def run(src: Path, workers: int) -> dict:
    with tempfile.TemporaryDirectory() as out:
        t = time.perf_counter()
        p = subprocess.run(
            [sys.executable, "-m", "sidm.dask", str(src), out, "--budgets", "0.02,0.05", "--workers", str(workers)],
            capture_output=True, text=True,
        )
        wall = time.perf_counter() - t
    if p.returncode != 0:
        raise SystemExit(p.stderr)
    merged = json.loads(p.stdout)
    files = {Path(f["file"]).stem: round(f["time_ms"]["total"] / 1e3, 2) for f in merged["files"]}
    return {"workers": workers, "wall_s": round(wall, 2), "file_s": files}


def main() -> None:
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    meshes = Path(sys.argv[2]) if len(sys.argv) > 2 else Path(__file__).resolve().parents[3] / "shared" / "meshes"
    with tempfile.TemporaryDirectory() as d:
        src = Path(d)
        for m in LARGEST:
            (src / f"{m}.obj").symlink_to(meshes / f"{m}.obj")
        walls = {1: [], 2: []}
        for _ in range(rounds):
            for w in (1, 2):
                r = run(src, w)
                walls[w].append(r["wall_s"])
                print(json.dumps(r), flush=True)
    med = {w: sorted(v)[len(v) // 2] for w, v in walls.items()}
    print(json.dumps({"median_wall_s": med, "ratio_2_over_1": round(med[2] / med[1], 3)}))


if __name__ == "__main__":
    main()

"""CPU seconds of `sidm lod FILE --budgets 0.02,0.05 --format glb` on one thread for each of
the eight largest shared meshes (the tasks of `python -m sidm.dask`), and the wall time a
pool of W single-thread workers would need when the tasks go, in `sidm lod`'s order (sorted
by name), to the first free worker -- the schedule of a LocalCluster with a quiet machine:

    python python/bench/lod_cpu_times.py [SIDM_BIN] [MESH_DIR]

CPU time (user + sys of the child) barely moves with the load of other processes, so this
gives the scaling bound on a busy machine; dask_scaling.py measures the wall times.
"""

import heapq
import json
import os
import resource
import subprocess
import sys
import tempfile
from pathlib import Path

from dask_scaling import LARGEST


def cpu_seconds(cli: str, mesh: Path) -> float:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([cli, "lod", str(mesh), "--budgets", "0.02,0.05", "--out-dir", out, "--format", "glb",
                        "--quiet"], check=True, env={**os.environ, "RAYON_NUM_THREADS": "1"})
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def makespan(times, workers: int) -> float:
    free = [0.0] * workers
    for t in times:
        heapq.heappush(free, heapq.heappop(free) + t)
    return max(free)


def main() -> None:
    root = Path(__file__).resolve().parents[2]
    cli = sys.argv[1] if len(sys.argv) > 1 else str(root / "target" / "release" / "sidm")
    meshes = Path(sys.argv[2]) if len(sys.argv) > 2 else root.parent / "shared" / "meshes"
    names = sorted(LARGEST)
    times = {}
    for n in names:
        times[n] = round(cpu_seconds(cli, meshes / f"{n}.obj"), 2)
        print(json.dumps({"mesh": n, "cpu_s": times[n]}), flush=True)
    order = [times[n] for n in names]
    one, two = makespan(order, 1), makespan(order, 2)
    print(json.dumps({"total_cpu_s": round(one, 2), "two_workers_s": round(two, 2), "ratio": round(two / one, 3)}))


if __name__ == "__main__":
    main()

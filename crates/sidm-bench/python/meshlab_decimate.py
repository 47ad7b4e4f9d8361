"""Run MeshLab's quadric edge collapse (pymeshlab) for sidm-bench.

    python3 meshlab_decimate.py IN.raw JOBS.json OUT_DIR RESULT.json

JOBS.json: [{"id": str, "reps": int, "warmup": int, "params": {every filter parameter}}].
Each rep loads a fresh copy of the input into a new MeshSet and times only the filter
call; "warmup" untimed reps (the same call) go first. The
parameters are passed explicitly on every call: within one process the filter remembers
the previous call's parameters as the next call's defaults (SPEC section 7). The
output of the last rep is written to OUT_DIR/<id>.raw.
"""

import json
import sys
import time

import pymeshlab

from meshlab_common import read_raw, versions, write_raw

# Every parameter of meshing_decimation_quadric_edge_collapse in MeshLab 2025.07.
REQUIRED = {
    "targetfacenum", "targetperc", "qualitythr", "preserveboundary", "boundaryweight",
    "preservenormal", "preservetopology", "optimalplacement", "planarquadric",
    "planarweight", "qualityweight", "autoclean", "selected",
}


def main():
    inp, jobs_path, out_dir, result_path = sys.argv[1:5]
    v, f = read_raw(inp)
    with open(jobs_path) as fh:
        jobs = json.load(fh)
    results = []
    for job in jobs:
        params = job["params"]
        missing = REQUIRED - set(params)
        if missing:
            raise SystemExit(f"job {job['id']}: parameters not given: {sorted(missing)}")
        times = []
        ms = None
        warmup = int(job.get("warmup", 0))
        for rep in range(warmup + int(job["reps"])):
            ms = pymeshlab.MeshSet()
            ms.add_mesh(pymeshlab.Mesh(vertex_matrix=v, face_matrix=f))
            t0 = time.perf_counter()
            ms.meshing_decimation_quadric_edge_collapse(**params)
            if rep >= warmup:
                times.append(time.perf_counter() - t0)
        m = ms.current_mesh()
        out = f"{out_dir}/{job['id']}.raw"
        write_raw(out, m.vertex_matrix(), m.face_matrix())
        results.append({"id": job["id"], "times_s": times, "output": out,
                        "vertices": int(m.vertex_number()), "faces": int(m.face_number())})
    with open(result_path, "w") as fh:
        json.dump({"versions": versions(), "results": results}, fh)


if __name__ == "__main__":
    main()

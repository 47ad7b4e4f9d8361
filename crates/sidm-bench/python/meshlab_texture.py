"""Run MeshLab's texture-aware quadric edge collapse (pymeshlab) for sidm-bench's assets table.

    python3 meshlab_texture.py IN.obj JOBS.json OUT_DIR RESULT.json

IN.obj carries per-wedge UVs (``vt``), which the filter needs. JOBS.json:
[{"id": str, "reps": int, "warmup": int, "params": {every filter parameter}}]. Each rep
loads a fresh copy of the input into a new MeshSet and times only the filter call;
"warmup" untimed reps go first. Every parameter is passed explicitly on every call (the
filter remembers the previous call's parameters as the next call's defaults, SPEC section
7). The output of the last rep is written to OUT_DIR/<id>.obj with its UVs.
"""

import json
import sys
import time

import pymeshlab

from meshlab_common import versions

# Every parameter of meshing_decimation_quadric_edge_collapse_with_texture in MeshLab 2025.07.
REQUIRED = {
    "targetfacenum", "targetperc", "qualitythr", "extratcoordw", "preserveboundary",
    "boundaryweight", "optimalplacement", "preservenormal", "planarquadric", "selected",
}


def main():
    inp, jobs_path, out_dir, result_path = sys.argv[1:5]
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
            ms.load_new_mesh(inp)
            if not ms.current_mesh().has_wedge_tex_coord():
                raise SystemExit(f"{inp}: no wedge texture coordinates")
            t0 = time.perf_counter()
            ms.meshing_decimation_quadric_edge_collapse_with_texture(**params)
            if rep >= warmup:
                times.append(time.perf_counter() - t0)
        out = f"{out_dir}/{job['id']}.obj"
        ms.save_current_mesh(out, save_wedge_texcoord=True, save_vertex_normal=False, save_textures=False)
        m = ms.current_mesh()
        results.append({"id": job["id"], "times_s": times, "output": out,
                        "vertices": int(m.vertex_number()), "faces": int(m.face_number())})
    with open(result_path, "w") as fh:
        json.dump({"versions": versions(), "results": results}, fh)


if __name__ == "__main__":
    main()

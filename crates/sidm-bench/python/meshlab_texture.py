"""Run MeshLab's texture-aware quadric edge collapse (pymeshlab) for sidm-bench's assets table.

    python3 meshlab_texture.py IN.obj JOBS.json OUT_DIR RESULT.json

IN.obj carries per-wedge UVs (``vt``), which the filter needs. JOBS.json:
[{"id": str, "reps": int, "warmup": int, "params": {every filter parameter}}]. Each rep
loads a fresh copy of the input into a new MeshSet and times only the filter call;
"warmup" untimed reps go first. Every parameter is passed explicitly on every call (the
filter remembers the previous call's parameters as the next call's defaults, SPEC section
7). The output of the last rep is written to OUT_DIR/<id>.obj with its UVs.
"""

import sys

from meshlab_common import run_jobs

# Every parameter of meshing_decimation_quadric_edge_collapse_with_texture in MeshLab 2025.07.
REQUIRED = {
    "targetfacenum", "targetperc", "qualitythr", "extratcoordw", "preserveboundary",
    "boundaryweight", "optimalplacement", "preservenormal", "planarquadric", "selected",
}


def load(ms, inp):
    ms.load_new_mesh(inp)
    if not ms.current_mesh().has_wedge_tex_coord():
        raise SystemExit(f"{inp}: no wedge texture coordinates")


def save(ms, out_dir, job_id):
    out = f"{out_dir}/{job_id}.obj"
    ms.save_current_mesh(out, save_wedge_texcoord=True, save_vertex_normal=False, save_textures=False)
    return out


def main():
    run_jobs(sys.argv, REQUIRED, load, lambda ms, p: ms.meshing_decimation_quadric_edge_collapse_with_texture(**p), save)


if __name__ == "__main__":
    main()

"""Run MeshLab's quadric edge collapse (pymeshlab) for sidm-bench.

    python3 meshlab_decimate.py IN.raw JOBS.json OUT_DIR RESULT.json

JOBS.json: [{"id": str, "reps": int, "warmup": int, "params": {every filter parameter}}].
Each rep loads a fresh copy of the input into a new MeshSet and times only the filter
call; "warmup" untimed reps (the same call) go first. The
parameters are passed explicitly on every call: within one process the filter remembers
the previous call's parameters as the next call's defaults (SPEC section 7). The
output of the last rep is written to OUT_DIR/<id>.raw.
"""

import sys

import pymeshlab

from meshlab_common import read_raw, run_jobs, write_raw

# Every parameter of meshing_decimation_quadric_edge_collapse in MeshLab 2025.07.
REQUIRED = {
    "targetfacenum", "targetperc", "qualitythr", "preserveboundary", "boundaryweight",
    "preservenormal", "preservetopology", "optimalplacement", "planarquadric",
    "planarweight", "qualityweight", "autoclean", "selected",
}


def main():
    v, f = read_raw(sys.argv[1])

    def load(ms, _inp):
        ms.add_mesh(pymeshlab.Mesh(vertex_matrix=v, face_matrix=f))

    def save(ms, out_dir, job_id):
        m = ms.current_mesh()
        out = f"{out_dir}/{job_id}.raw"
        write_raw(out, m.vertex_matrix(), m.face_matrix())
        return out

    run_jobs(sys.argv, REQUIRED, load, lambda ms, p: ms.meshing_decimation_quadric_edge_collapse(**p), save)


if __name__ == "__main__":
    main()

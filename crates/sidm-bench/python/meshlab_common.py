"""Shared helpers of the sidm-bench MeshLab scripts.

Meshes cross the process boundary in a tiny raw format (little endian), so MeshLab sees
exactly the geometry the other tools see (no OBJ parsing differences):

    b"SIDMRAW1", u64 vertex_count, u64 face_count,
    vertex_count * 3 f64 positions, face_count * 3 u32 indices
"""

import os
import struct
import sys
import tempfile

import numpy as np

MAGIC = b"SIDMRAW1"


def read_raw(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != MAGIC:
        raise ValueError(f"{path}: not a SIDMRAW1 file")
    nv, nf = struct.unpack_from("<QQ", data, 8)
    off = 24
    v = np.frombuffer(data, dtype="<f8", count=nv * 3, offset=off).reshape(nv, 3)
    off += nv * 24
    f = np.frombuffer(data, dtype="<u4", count=nf * 3, offset=off).reshape(nf, 3)
    return np.ascontiguousarray(v, dtype=np.float64), np.ascontiguousarray(f, dtype=np.int32)


def write_raw(path, v, f):
    v = np.ascontiguousarray(v, dtype="<f8")
    f = np.ascontiguousarray(f, dtype="<u4")
    tmp = path + ".tmp"
    with open(tmp, "wb") as out:
        out.write(MAGIC)
        out.write(struct.pack("<QQ", v.shape[0], f.shape[0]))
        out.write(v.tobytes())
        out.write(f.tobytes())
    os.replace(tmp, path)


def versions():
    """pymeshlab's package version and its own banner (which names the MeshLab version).

    `print_pymeshlab_version` writes from C++ to fd 1, so fd 1 is redirected to a file
    while it runs."""
    import importlib.metadata

    import pymeshlab

    banner = ""
    sys.stdout.flush()
    saved = os.dup(1)
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        os.dup2(tmp.fileno(), 1)
        try:
            pymeshlab.print_pymeshlab_version()
            sys.stdout.flush()
        finally:
            os.dup2(saved, 1)
            os.close(saved)
        tmp.seek(0)
        banner = tmp.read().decode("utf-8", "replace").strip()
    return {"pymeshlab": importlib.metadata.version("pymeshlab"), "banner": banner}


def run_jobs(argv, required, load, apply, save):
    """The job loop of the decimation scripts: ``argv`` is ``IN JOBS.json OUT_DIR
    RESULT.json``; per job, every parameter in ``required`` must be given; each rep builds
    a fresh MeshSet with ``load(ms, IN)``, and only ``apply(ms, params)`` is timed, after
    the job's "warmup" untimed reps; ``save(ms, OUT_DIR, id)`` writes the last rep's
    output and returns its path. Writes ``{"versions", "results"}`` to RESULT.json."""
    import json
    import time

    import pymeshlab

    inp, jobs_path, out_dir, result_path = argv[1:5]
    with open(jobs_path) as fh:
        jobs = json.load(fh)
    results = []
    for job in jobs:
        params = job["params"]
        missing = required - set(params)
        if missing:
            raise SystemExit(f"job {job['id']}: parameters not given: {sorted(missing)}")
        times = []
        ms = None
        warmup = int(job.get("warmup", 0))
        for rep in range(warmup + int(job["reps"])):
            ms = pymeshlab.MeshSet()
            load(ms, inp)
            t0 = time.perf_counter()
            apply(ms, params)
            if rep >= warmup:
                times.append(time.perf_counter() - t0)
        out = save(ms, out_dir, job["id"])
        m = ms.current_mesh()
        results.append({"id": job["id"], "times_s": times, "output": out,
                        "vertices": int(m.vertex_number()), "faces": int(m.face_number())})
    with open(result_path, "w") as fh:
        json.dump({"versions": versions(), "results": results}, fh)

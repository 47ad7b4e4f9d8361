"""Wall time of sidm.simplify on numpy arrays (arrays in, arrays out, the GIL released),
against the in-process Rust anchor examples/simplify_timing.rs on the same mesh:

    python python/bench/simplify_timing.py ../shared/meshes/igea.obj 0.1 7

prints one JSON line: the median and every run in ms (one untimed warm-up first). The
arrays are read once with sidm.load; each run converts them in, simplifies, and builds the
Result's output arrays.
"""

import json
import sys
import time

import numpy as np
import sidm


def main() -> None:
    path, ratio, reps = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
    m = sidm.load(path)
    v, f = np.ascontiguousarray(m.vertices), np.ascontiguousarray(m.faces.astype(np.int64))

    def run():
        t = time.perf_counter()
        r = sidm.simplify(v, f, ratio=ratio)
        return (time.perf_counter() - t) * 1e3, len(r.faces)

    run()
    runs = [run() for _ in range(reps)]
    ms = [t for t, _ in runs]
    print(json.dumps({"tool": "python", "faces": runs[-1][1], "median_ms": round(sorted(ms)[len(ms) // 2], 2),
                      "runs_ms": [round(t, 2) for t in ms]}))


if __name__ == "__main__":
    main()

"""MeshLab's Hausdorff distance (pymeshlab `get_hausdorff_distance`) in both directions,
for cross-checking sidm-spatial.

    python3 meshlab_hausdorff.py A.raw B.raw SAMPLES_A SAMPLES_B RESULT.json

Samples are taken on faces only (no vertex/edge samples), with explicit counts, and
`maxdist` is raised to 10 x the larger diagonal: by default distances above 50 % of the
diagonal are ignored (SPEC section 7). Distances are absolute (not normalised).
"""

import json
import sys

import pymeshlab

from meshlab_common import read_raw, versions


def main():
    pa, pb, na, nb, result_path = sys.argv[1:6]
    ms = pymeshlab.MeshSet()
    for p in (pa, pb):
        v, f = read_raw(p)
        ms.add_mesh(pymeshlab.Mesh(vertex_matrix=v, face_matrix=f))
    diag = max(ms.mesh(0).bounding_box().diagonal(), ms.mesh(1).bounding_box().diagonal())
    out = {"versions": versions()}
    for key, sampled, target, n in (("a_to_b", 0, 1, int(na)), ("b_to_a", 1, 0, int(nb))):
        r = ms.get_hausdorff_distance(
            sampledmesh=sampled, targetmesh=target, savesample=False, samplevert=False,
            sampleedge=False, samplefauxedge=False, sampleface=True, samplenum=n,
            maxdist=pymeshlab.PureValue(10.0 * diag))
        out[key] = {k: float(r[k]) for k in ("max", "mean", "RMS", "min")}
        out[key]["n_samples"] = int(r["n_samples"])
    with open(result_path, "w") as fh:
        json.dump(out, fh)


if __name__ == "__main__":
    main()

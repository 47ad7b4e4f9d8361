#!/usr/bin/env python3
"""`sidm saliency` against the numpy/scipy reference (scripts/saliency_reference.py) on
spot and bunny: the same `nan` entries and every value within 1e-9 of the largest |value|.

    cargo build --release -p sidm-cli
    python3 scripts/test_saliency_reference.py [--sidm target/release/sidm] [MESH ...]
    python3 -m pytest scripts/test_saliency_reference.py        (the same checks)

Meshes come from ../shared/meshes relative to the repository root; absent ones are
skipped with a message. Needs numpy and scipy.
"""

import argparse
import os
import subprocess
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
SHARED = os.path.join(ROOT, "..", "shared", "meshes")
sys.path.insert(0, HERE)
import saliency_reference  # noqa: E402

TOLERANCE = 1e-9
DEFAULT_MESHES = ["spot.obj", "bunny.obj"]


def sidm_values(sidm, mesh):
    """One value per input vertex from `sidm saliency` (NaN for `nan`)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "s.txt")
        subprocess.run([sidm, "saliency", mesh, "--out", out], check=True)
        return np.loadtxt(out)


def compare(sidm, mesh):
    """(max relative difference, vertices) of `sidm saliency` against the reference."""
    p, f = saliency_reference.load_obj(mesh)
    want, _ = saliency_reference.saliency(p, f)
    got = sidm_values(sidm, mesh)
    assert got.shape == want.shape, f"{mesh}: {got.shape} values, reference {want.shape}"
    assert (np.isnan(got) == np.isnan(want)).all(), f"{mesh}: unused vertices differ"
    used = np.isfinite(want)
    err = np.abs(got[used] - want[used]).max() / np.abs(want[used]).max()
    return err, len(want)


def default_sidm():
    return os.environ.get("SIDM", os.path.join(ROOT, "target", "release", "sidm"))


def check(sidm, name):
    mesh = name if os.path.isabs(name) or os.path.exists(name) else os.path.join(SHARED, name)
    if not os.path.exists(mesh):
        print(f"skipping: {mesh} is absent")
        return True
    err, n = compare(sidm, mesh)
    ok = err <= TOLERANCE
    print(f"{os.path.basename(mesh)}: {n} vertices, max |sidm - reference| / max |reference| = {err:.3e}"
          f" ({'ok' if ok else 'FAILED'}, tolerance {TOLERANCE:g})")
    return ok


def test_spot():
    assert check(default_sidm(), "spot.obj")


def test_bunny():
    assert check(default_sidm(), "bunny.obj")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n", 1)[0])
    ap.add_argument("meshes", nargs="*", default=DEFAULT_MESHES)
    ap.add_argument("--sidm", default=default_sidm())
    args = ap.parse_args()
    if not os.path.exists(args.sidm):
        sys.exit(f"{args.sidm} not found: build it with `cargo build --release -p sidm-cli` or pass --sidm")
    results = [check(args.sidm, m) for m in args.meshes]
    sys.exit(0 if all(results) else 1)


if __name__ == "__main__":
    main()

"""Shared fixtures: the shared meshes beside the clone (../shared, skipped with a message when
absent) and the sidm CLI the Python results are compared with (SIDM_BIN, else the
workspace's target/release or target/debug build)."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path
from typing import List

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
SHARED = REPO.parent / "shared"


@pytest.fixture(scope="session")
def meshes() -> Path:
    d = SHARED / "meshes"
    if not d.is_dir():
        pytest.skip(f"{d} is absent: the shared meshes live beside the clone (../shared)")
    return d


@pytest.fixture(scope="session")
def cli() -> Path:
    candidates = [os.environ.get("SIDM_BIN")] if os.environ.get("SIDM_BIN") else []
    candidates += [str(REPO / "target" / "release" / "sidm"), str(REPO / "target" / "debug" / "sidm")]
    for c in candidates:
        if c and Path(c).is_file() and os.access(c, os.X_OK):
            return Path(c)
    message = "no sidm CLI to compare with: set SIDM_BIN or run `cargo build --release -p sidm-cli`"
    if os.environ.get("SIDM_REQUIRE_CLI"):
        pytest.fail(message)
    pytest.skip(message)


def run(cli: Path, args: List[str], check: bool = True) -> subprocess.CompletedProcess:
    p = subprocess.run([str(cli), *args], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"sidm {' '.join(args)}: exit {p.returncode}: {p.stderr}")
    return p


def read_obj(path: Path):
    """A plain numpy reader of v / vt / f records (triangles, 1-based `v` or `v/vt` indices),
    independent of sidm's own reader: (vertices, faces, uv values or None, uv indices or None)."""
    v, vt, f, ft = [], [], [], []
    for line in path.read_text().splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            v.append([float(x) for x in parts[1:4]])
        elif parts[0] == "vt":
            vt.append([float(x) for x in parts[1:3]])
        elif parts[0] == "f":
            corners = [c.split("/") for c in parts[1:4]]
            f.append([int(c[0]) - 1 for c in corners])
            if len(corners[0]) > 1 and corners[0][1]:
                ft.append([int(c[1]) - 1 for c in corners])
    uv = (np.array(vt), np.array(ft, dtype=np.int64)) if ft else (None, None)
    return np.array(v), np.array(f, dtype=np.int64), uv[0], uv[1]


def without_times(report: dict) -> dict:
    """A report without what the CLI adds around the library (file names, load and write
    times) and without times."""
    r = {k: v for k, v in report.items() if k != "time_ms"}
    for side in ("input", "output"):
        if side in r:
            r[side] = {k: v for k, v in r[side].items() if k != "file"}
    return r

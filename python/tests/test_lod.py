"""Issue 21: sidm.lod and `python -m sidm.dask` write the files `sidm lod` writes, byte for
byte, and merge the summaries as `sidm lod --json` does; a failing file is reported while
the others finish."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import sidm
from conftest import run

MESHES = ["spot.obj", "fandisk.obj", "human_neutral.obj"]
BUDGETS = "0.02,0.05"


def batch_dir(meshes: Path, tmp_path: Path, broken: bool) -> Path:
    d = tmp_path / "in"
    d.mkdir()
    for m in MESHES:
        (d / m).symlink_to(meshes / m)
    if broken:
        (d / "broken.obj").write_text("v 0 0 0\nv 1 0 0\nf 1 2 3\n")
    return d


def timeless(v):
    if isinstance(v, dict):
        return {k: timeless(x) for k, x in v.items() if k not in ("time_ms", "total_ms")}
    if isinstance(v, list):
        return [timeless(x) for x in v]
    return v


def same_outputs(a: Path, b: Path):
    names = sorted(p.name for p in a.iterdir())
    assert names == sorted(p.name for p in b.iterdir())
    for n in names:
        if n.endswith(".json"):
            assert timeless(json.loads((a / n).read_text())) == timeless(json.loads((b / n).read_text())), n
        else:
            assert (a / n).read_bytes() == (b / n).read_bytes(), n
    return names


def test_lod_writes_the_cli_files(meshes, cli, tmp_path):
    src = meshes / "spot.obj"
    got = sidm.lod(src, [0.05, 0.02], tmp_path / "py")
    want = json.loads(run(cli, ["lod", str(src), "--budgets", BUDGETS, "--out-dir", str(tmp_path / "cli"),
                                "--format", "glb", "--json", "--quiet"]).stdout)
    assert timeless(got) == timeless(want)
    names = same_outputs(tmp_path / "py", tmp_path / "cli")
    assert "spot_lods.glb" in names and "spot_lod2.glb" in names
    with pytest.raises(sidm.SidmError, match="budgets contain 0.02 twice"):
        sidm.lod(src, "0.02,0.02", tmp_path / "x")
    # A second run over a folder holding its own outputs would read spot_lod0.glb while
    # spot.obj's chain replaces it: refused before any work.
    (tmp_path / "py" / "spot.obj").symlink_to(src)
    with pytest.raises(sidm.SidmError, match="refusing to replace an input"):
        sidm.lod(tmp_path / "py", [0.02], tmp_path / "py")


def test_dask_command_matches_sidm_lod(meshes, cli, tmp_path):
    pytest.importorskip("distributed")
    d = batch_dir(meshes, tmp_path, broken=True)
    p = subprocess.run(
        [sys.executable, "-m", "sidm.dask", str(d), str(tmp_path / "dask"), "--budgets", BUDGETS, "--workers", "2"],
        capture_output=True, text=True, timeout=600,
    )
    assert p.returncode == 1, p.stderr  # the broken file failed, the others finished
    merged = json.loads(p.stdout)
    c = run(cli, ["lod", str(d), "--budgets", BUDGETS, "--out-dir", str(tmp_path / "cli"), "--format", "glb",
                  "--json", "--quiet"], check=False)
    assert c.returncode == 1, c.stderr
    want = json.loads(c.stdout)
    assert timeless(merged) == timeless(want)
    assert [f["file"] for f in merged["failed"]] == [str(d / "broken.obj")]
    assert "broken.obj:3:" in merged["failed"][0]["error"]
    names = same_outputs(tmp_path / "dask", tmp_path / "cli")
    assert len(names) == 5 * len(MESHES)


def test_dask_on_an_existing_cluster(meshes, cli, tmp_path):
    """`--scheduler ADDRESS`: a running cluster (here one started by the test) gets the tasks."""
    distributed = pytest.importorskip("distributed")
    d = tmp_path / "in"
    d.mkdir()
    (d / "spot.obj").symlink_to(meshes / "spot.obj")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True) as cluster:
        p = subprocess.run(
            [sys.executable, "-m", "sidm.dask", str(d), str(tmp_path / "dask"), "--budgets", "0.05",
             "--format", "obj", "--scheduler", cluster.scheduler_address],
            capture_output=True, text=True, timeout=600,
        )
    assert p.returncode == 0, p.stderr
    merged = json.loads(p.stdout)
    want = json.loads(run(cli, ["lod", str(d), "--budgets", "0.05", "--out-dir", str(tmp_path / "cli"),
                                "--json", "--quiet"]).stdout)
    assert timeless(merged) == timeless(want)
    same_outputs(tmp_path / "dask", tmp_path / "cli")


def test_lod_of_a_gltf_scene_writes_the_cli_files(cli, tmp_path):
    """Issue 20: a glTF scene keeps its scene in sidm.lod as in `sidm lod` (a chain per mesh,
    the _lods file with MSFT_lod per node): the same files, byte for byte."""
    src = Path(__file__).resolve().parents[2].parent / "shared" / "assets" / "ShapeCollection.glb"
    if not src.is_file():
        pytest.skip(f"{src} is absent: the shared assets live beside the clone (../shared)")
    got = sidm.lod(src, [0.05, 0.02], tmp_path / "py", format="glb", batch=0.1, max_error=0.004)
    want = json.loads(run(cli, ["lod", str(src), "--budgets", BUDGETS, "--out-dir", str(tmp_path / "cli"),
                                "--format", "glb", "--batch", "0.1", "--max-error", "0.004", "--json",
                                "--quiet"]).stdout)
    assert timeless(got) == timeless(want)
    names = same_outputs(tmp_path / "py", tmp_path / "cli")
    assert "ShapeCollection_lods.glb" in names and "ShapeCollection_lod2.glb" in names
    summary = json.loads((tmp_path / "py" / "ShapeCollection_lod.json").read_text())
    assert summary["scene"] is True and len(summary["meshes"]) == 6
    assert all(m["max_error"] == 0.004 for m in summary["meshes"])

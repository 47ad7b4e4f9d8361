"""Issue 21: sidm.simplify on numpy arrays gives the CLI's output (bunny, spot), in plain,
budget and max_error modes; the report is the CLI's --report; saliency and compare equal
the CLI's; the GIL is released while Rust works."""

from __future__ import annotations

import json
import threading

import numpy as np
import pytest
import sidm
from conftest import read_obj, run, without_times


def cli_simplify(cli, src, out, *flags):
    report = out.with_suffix(".json")
    run(cli, ["simplify", str(src), str(out), "--report", str(report), "--quiet", *flags])
    return sidm.load(out), json.loads(report.read_text())


@pytest.mark.parametrize("name,flags,kwargs", [
    ("bunny", ["--ratio", "0.1"], {"ratio": 0.1}),
    ("bunny", [], {}),
    ("spot", ["--faces", "1000"], {"target_faces": 1000}),
    ("spot", [], {}),
])
def test_numpy_round_trip_gives_the_cli_output(meshes, cli, tmp_path, name, flags, kwargs):
    src = meshes / f"{name}.obj"
    v, f, uv, uvi = read_obj(src)
    uvs = (uv, uvi) if uv is not None else None
    out = sidm.simplify(v, f, uvs=uvs, **kwargs)
    want, report = cli_simplify(cli, src, tmp_path / "cli.obj", *flags)
    np.testing.assert_array_equal(out.faces, want.faces)
    np.testing.assert_array_equal(out.vertices, want.vertices)
    if uvs is not None:
        for a, b in zip(out.uvs, want.uvs):
            np.testing.assert_array_equal(a, b)
    assert without_times(out.report) == without_times(report)
    # Byte for byte after writing: the Result, and (no attributes) the bare arrays.
    sidm.save(tmp_path / "py.obj", out)
    assert (tmp_path / "py.obj").read_bytes() == (tmp_path / "cli.obj").read_bytes()
    if uvs is None:
        sidm.save(tmp_path / "arrays.obj", out.vertices, out.faces)
        assert (tmp_path / "arrays.obj").read_bytes() == (tmp_path / "cli.obj").read_bytes()
    # The vertex map points at the source vertex each output vertex came from.
    assert out.vertex_map.shape == (len(out.vertices),)
    assert out.vertex_map.max() < len(v)


@pytest.mark.parametrize("name", ["bunny", "spot"])
def test_budget_mode_equals_the_cli(meshes, cli, tmp_path, name):
    src = meshes / f"{name}.obj"
    m = sidm.load(src)
    out = sidm.simplify(m, budget=0.05)
    want, report = cli_simplify(cli, src, tmp_path / "cli.obj", "--budget", "0.05")
    np.testing.assert_array_equal(out.faces, want.faces)
    np.testing.assert_array_equal(out.vertices, want.vertices)
    assert out.report["sidm"] <= 0.05
    assert without_times(out.report) == without_times(report)
    for k in ("checkpoints", "bisection", "chosen", "h_source", "floor_faces"):
        assert k in out.report
    sidm.save(tmp_path / "py.obj", out)
    assert (tmp_path / "py.obj").read_bytes() == (tmp_path / "cli.obj").read_bytes()


@pytest.mark.parametrize("kwargs,flags", [
    ({"max_error": 0.01}, ["--max-error", "0.01"]),
    ({"budget": 0.05, "max_error": 0.002}, ["--budget", "0.05", "--max-error", "0.002"]),
])
def test_max_error_equals_the_cli(meshes, cli, tmp_path, kwargs, flags):
    src = meshes / "spot.obj"
    out = sidm.simplify(sidm.load(src), **kwargs)
    want, report = cli_simplify(cli, src, tmp_path / "cli.obj", *flags)
    np.testing.assert_array_equal(out.faces, want.faces)
    np.testing.assert_array_equal(out.vertices, want.vertices)
    assert out.report["hausdorff_max"] <= kwargs["max_error"]
    assert without_times(out.report) == without_times(report)


def test_layouts_and_dtypes_give_the_same_result():
    m = sidm.load("demo:")
    v, f = m.vertices, m.faces
    base = sidm.simplify(v, f, ratio=0.05)
    for vv, ff in [
        (np.asfortranarray(v), np.asfortranarray(f)),
        (v, f.astype(np.int64)),
        (v, f.astype(np.int32)),
        (v, f.astype(np.uint64)),
        (np.hstack([v, v])[:, :3], f),  # a strided view, not contiguous
        (v.astype(">f8"), f.astype(">i4")),  # byte-swapped
        (v.tolist(), f.tolist()),
    ]:
        r = sidm.simplify(vv, ff, ratio=0.05)
        np.testing.assert_array_equal(r.faces, base.faces)
        np.testing.assert_array_equal(r.vertices, base.vertices)
    r32 = sidm.simplify(v.astype(np.float32), f, ratio=0.05)
    assert abs(len(r32.faces) - len(base.faces)) <= 1
    narrow = sidm.simplify(v, f.astype(np.uint16), ratio=0.05)
    np.testing.assert_array_equal(narrow.faces, base.faces)


def test_saliency_and_compare_equal_the_cli(meshes, cli, tmp_path):
    src = meshes / "spot.obj"
    m = sidm.load(src)
    s = sidm.saliency(m.vertices, m.faces)
    run(cli, ["saliency", str(src), "--out", str(tmp_path / "s.txt")])
    want = np.array([float(x) for x in (tmp_path / "s.txt").read_text().split()])
    np.testing.assert_array_equal(np.isnan(s), np.isnan(want))
    np.testing.assert_array_equal(s[~np.isnan(s)], want[~np.isnan(want)])
    other = sidm.simplify(m, ratio=0.2)
    sidm.save(tmp_path / "o.obj", other)
    c = sidm.compare(m, other.mesh, geometric=True)
    want = json.loads(run(cli, ["compare", str(src), str(tmp_path / "o.obj"), "--json", "--geometric"]).stdout)
    assert c == want
    assert sidm.compare(m.vertices, m.faces, other.vertices, other.faces)["sidm"] == want["sidm"]


def test_the_gil_is_released_while_rust_works(meshes):
    m = sidm.load(meshes / "spot.obj")
    state = {"started": False, "done": False}
    counted = []

    def work():
        state["started"] = True
        sidm.simplify(m, budget=0.05)
        state["done"] = True

    t = threading.Thread(target=work)
    t.start()
    n = 0
    while not state["done"]:
        if state["started"]:
            n += 1
    t.join()
    counted.append(n)
    # With the GIL held for the whole call this thread could not run in between.
    assert counted[0] > 1000, counted


def test_trimesh_round_trip():
    trimesh = pytest.importorskip("trimesh")
    tm = trimesh.creation.icosphere(subdivisions=4)
    out = sidm.simplify(sidm.from_trimesh(tm), ratio=0.25)
    back = sidm.to_trimesh(out)
    assert isinstance(back, trimesh.Trimesh)
    np.testing.assert_array_equal(back.vertices, out.vertices)
    np.testing.assert_array_equal(back.faces, out.faces)
    assert len(back.faces) == len(out.faces) == round(0.25 * len(tm.faces))

"""Issue 21: bad arrays and options raise sidm.SidmError (a ValueError) with a one-line
message, never crash the interpreter, and bad files give the CLI's message."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import sidm

TRI_V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
TRI_F = np.array([[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]])


def nan_at(i):
    v = TRI_V.copy()
    v[i, 1] = np.nan
    return v


BAD = [
    (TRI_V[:, :2], TRI_F, "vertices must have shape (n, 3), got (4, 2)"),
    (TRI_V.ravel(), TRI_F, "vertices must have shape (n, 3), got (12)"),
    (TRI_V[:, :, None], TRI_F, "vertices must have shape (n, 3), got (4, 3, 1)"),
    (TRI_V, TRI_F[:, :2], "faces must have shape (n, 3), got (4, 2)"),
    (TRI_V.astype(np.int64), TRI_F, "vertices must be a float32 or float64 array, got dtype int64"),
    (TRI_V.astype(np.complex128), TRI_F, "vertices must be a float32 or float64 array, got dtype complex128"),
    (TRI_V.astype(np.float16), TRI_F, "vertices must be a float32 or float64 array, got dtype float16"),
    (TRI_V, TRI_F.astype(np.float64), "faces must be an integer array, got dtype float64"),
    (TRI_V, TRI_F.astype(bool), "faces must be an integer array, got dtype bool"),
    (np.array([[0, 0, "a"]] * 4), TRI_F, "vertices must be a float32 or float64 array, got dtype <U21"),
    (nan_at(2), TRI_F, "vertex 2 has a non-finite coordinate (NaN)"),
    (np.where(TRI_V == 1, np.inf, TRI_V), TRI_F, "vertex 1 has a non-finite coordinate (inf)"),
    (TRI_V, np.array([[0, 1, 7]]), "face 0 refers to vertex 7, but there are only 4 vertices"),
    (TRI_V, np.array([[0, 1, 2], [0, -1, 2]]), "faces: face 1 refers to vertex -1: indices must be >= 0"),
    (TRI_V, np.array([[0, 1, 2**40]]), "faces: face 0 refers to vertex 1099511627776, past 32-bit indices"),
    (np.zeros((0, 3)), TRI_F, "vertices is empty"),
    (TRI_V, np.zeros((0, 3), dtype=np.int64), "faces is empty"),
    (TRI_V, np.array([[0, 0, 1], [1, 1, 2]]), "the mesh has no triangles"),
]


@pytest.mark.parametrize("vertices,faces,message", BAD)
def test_bad_arrays_raise_sidm_error(vertices, faces, message):
    for call in (sidm.simplify, sidm.saliency, sidm.Mesh):
        with pytest.raises(sidm.SidmError) as e:
            call(vertices, faces)
        assert isinstance(e.value, ValueError)
        assert str(e.value).startswith(message), (call, str(e.value))
        assert "\n" not in str(e.value)


def test_bad_attributes_and_options():
    cases = [
        (dict(uvs=np.zeros((3, 2))), "uvs has 3 rows for 4 vertices"),
        (dict(uvs=(np.zeros((2, 2)), np.zeros((3, 3), int))), "uvs indices have 3 rows for 4 faces"),
        (dict(uvs=(np.zeros((2, 2)), np.full((4, 3), 5))), "face 0 refers to uv 5, but there are only 2"),
        (dict(normals=np.zeros((4, 2))), "normals must have shape (n, 3), got (4, 2)"),
        (dict(uvs=(np.zeros((2, 2)),)), "uvs must be an array (one row per vertex) or a tuple"),
        (dict(target_faces=0), "target_faces must be at least 1"),
        (dict(target_faces=2, ratio=0.5), "give target_faces or ratio, not both"),
        (dict(ratio=1.5), "ratio must be in (0, 1], got 1.5"),
        (dict(budget=-1.0), "budget must be a finite number >= 0, got -1"),
        (dict(budget=0.05, batch=2.0), "batch must be in (0, 1), got 2"),
        (dict(curvature="gauss"), "curvature must be 'taubin' or 'cotan', got \"gauss\""),
        (dict(attribute_weight=-1.0), "option attribute_weight = -1 is out of range (>= 0)"),
    ]
    for kwargs, message in cases:
        with pytest.raises(sidm.SidmError) as e:
            sidm.simplify(TRI_V, TRI_F, **kwargs)
        assert str(e.value).startswith(message), (kwargs, str(e.value))
    with pytest.raises(sidm.SidmError, match="faces are missing"):
        sidm.simplify(TRI_V)
    with pytest.raises(sidm.SidmError, match="give a sidm.Mesh alone"):
        sidm.simplify(sidm.Mesh(TRI_V, TRI_F), TRI_F)
    with pytest.raises(TypeError):
        sidm.simplify(TRI_V, TRI_F, no_such_option=1)


def test_bad_files_give_the_cli_message(tmp_path):
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n")
    with pytest.raises(sidm.SidmError) as e:
        sidm.load(bad)
    assert str(e.value) == f"{bad}:3: vertex has a non-finite coordinate (NaN)"
    with pytest.raises(sidm.SidmError, match="cannot read"):
        sidm.load(tmp_path / "missing.obj")
    with pytest.raises(sidm.SidmError, match="unknown mesh format"):
        sidm.save(tmp_path / "out.xyz", TRI_V, TRI_F)
    assert not (tmp_path / "out.xyz").exists()


def test_a_crash_would_be_seen():
    """The bad arrays again, in a fresh interpreter that must exit normally."""
    code = (
        "import numpy as np, sidm\n"
        "for v, f in [(np.zeros((3, 2)), [[0, 1, 2]]), (np.full((3, 3), np.nan), [[0, 1, 2]]),"
        " (np.eye(3), [[0, 1, -5]]), (np.eye(3), [[0, 1, 9]]), (np.zeros((0, 3)), np.zeros((0, 3), int))]:\n"
        "    try:\n"
        "        sidm.simplify(v, f)\n"
        "    except sidm.SidmError:\n"
        "        pass\n"
        "print('alive')\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert p.returncode == 0 and p.stdout.strip() == "alive", p.stderr

"""sidm: perceptually budgeted mesh decimation.

Quadric edge-collapse decimation (Garland-Heckbert) that can stop at the largest reduction
whose SIDM -- the salient information distortion of Shi, Li & Niu, built on the mesh
saliency of Lee et al. 2005 -- or whose image error (1 - mean SSIM over 24 views) stays
within a budget. The work runs in Rust with the GIL released.

    >>> import sidm
    >>> mesh = sidm.load("bunny.obj")
    >>> out = sidm.simplify(mesh.vertices, mesh.faces, budget=0.05)
    >>> out.report["sidm"] <= 0.05
    True
    >>> sidm.save("bunny_lod.obj", out.vertices, out.faces)

Vertices are float32 or float64 arrays of shape (n, 3), faces any integer dtype of shape
(m, 3), C- or F-ordered. Every error is a :class:`SidmError` (a ``ValueError``) with the
one-line message the ``sidm`` command line prints.
"""

from __future__ import annotations

import json
import os
from typing import TYPE_CHECKING, Any, Dict, Optional, Sequence, Tuple, Union

import numpy as np

from . import _sidm
from ._sidm import Mesh, SidmError

if TYPE_CHECKING:  # pragma: no cover
    import trimesh

__all__ = [
    "Mesh",
    "Result",
    "SidmError",
    "compare",
    "from_trimesh",
    "load",
    "lod",
    "saliency",
    "save",
    "simplify",
    "to_trimesh",
]
__version__: str = _sidm.__version__

PathLike = Union[str, "os.PathLike[str]"]
#: Per-vertex rows, or ``(values, indices)`` with one index row per face (seams).
Attribute = Union[np.ndarray, Tuple[np.ndarray, np.ndarray]]


class Result:
    """The output of :func:`simplify`.

    Attributes:
        mesh: the simplified :class:`Mesh` (with the source's UVs, normals and materials;
            pass it to :func:`save` to keep them).
        vertices: float64 positions of shape (n, 3).
        faces: uint32 triangles of shape (m, 3).
        vertex_map: uint32 of shape (n,): ``vertex_map[i]`` is the source vertex output
            vertex ``i`` is (it may have moved).
        report: the report ``sidm simplify --report`` writes (``input``, ``output``,
            ``time_ms``, ``decimation``, ``notes``; with a budget also ``sidm``,
            ``checkpoints``, ...), without file names and load/write times.
    """

    __slots__ = ("mesh", "vertices", "faces", "vertex_map", "report")

    def __init__(self, mesh: Mesh, vertex_map: np.ndarray, report: Dict[str, Any]) -> None:
        self.mesh = mesh
        self.vertices: np.ndarray = mesh.vertices
        self.faces: np.ndarray = mesh.faces
        self.vertex_map = vertex_map
        self.report = report

    @property
    def uvs(self) -> Optional[Tuple[np.ndarray, np.ndarray]]:
        """Texture coordinates per corner as ``(values (k, 2), indices (m, 3))``, or None."""
        return self.mesh.uvs

    @property
    def normals(self) -> Optional[Tuple[np.ndarray, np.ndarray]]:
        """Normals per corner as ``(values (k, 3), indices (m, 3))``, or None."""
        return self.mesh.normals

    def __repr__(self) -> str:
        return f"sidm.Result({len(self.vertices)} vertices, {len(self.faces)} faces)"


def _array(x: Any) -> Any:
    """A Mesh as it is, None as None, anything else through numpy.asarray (no copy for
    native-endian arrays; a byte-swapped one is converted)."""
    if x is None or isinstance(x, Mesh):
        return x
    a = np.asarray(x)
    if a.dtype.byteorder not in "=|" and a.dtype.kind in "fiu":
        a = a.astype(a.dtype.newbyteorder("="))
    return a


def _attribute(x: Optional[Attribute]) -> Any:
    if x is None:
        return None
    if isinstance(x, tuple):
        return tuple(_array(a) for a in x)
    return _array(x)


def _decimation(preserve_boundary: bool, attribute_weight: float, source_flip_guard: bool) -> Dict[str, Any]:
    return {
        "preserve_boundary": bool(preserve_boundary),
        "attribute_weight": float(attribute_weight),
        "source_flip_guard": bool(source_flip_guard),
    }


def _loop(
    target_faces: Optional[int],
    ratio: Optional[float],
    batch: float,
    patience: int,
    resolution: Optional[int],
    estimates: str,
    curvature: str,
    bins: Optional[int],
) -> Dict[str, Any]:
    """The face target (or floor) and the budget loop's options, as the native module takes them."""
    return {
        "target_faces": target_faces,
        "ratio": ratio,
        "batch": float(batch),
        "patience": int(patience),
        "resolution": resolution,
        "estimates": estimates,
        "curvature": curvature,
        "bins": bins,
    }


def simplify(
    vertices: Union[np.ndarray, Mesh],
    faces: Optional[np.ndarray] = None,
    *,
    target_faces: Optional[int] = None,
    ratio: Optional[float] = None,
    budget: Optional[float] = None,
    image_budget: Optional[float] = None,
    max_error: Optional[float] = None,
    uvs: Optional[Attribute] = None,
    normals: Optional[Attribute] = None,
    batch: float = 0.05,
    patience: int = 1,
    resolution: Optional[int] = None,
    estimates: str = "on",
    curvature: str = "taubin",
    bins: Optional[int] = None,
    preserve_boundary: bool = False,
    attribute_weight: float = 0.001,
    source_flip_guard: bool = True,
) -> Result:
    """Simplify a triangle mesh, as ``sidm simplify`` does.

    The mesh is cleaned first (repeated-index and duplicate faces dropped), then decimated
    to ``target_faces`` or ``ratio`` (default 0.5), or -- with ``budget`` (SIDM),
    ``image_budget`` (1 - mean SSIM) and/or ``max_error`` (Hausdorff) -- to the largest
    reduction within them, where ``target_faces`` / ``ratio`` become a floor (default 1 %).

    Args:
        vertices: float32/float64 array (n, 3), or a :class:`Mesh` (then no ``faces``,
            ``uvs`` or ``normals``).
        faces: integer array (m, 3) of vertex indices.
        target_faces: keep exactly this many faces (+-1 at borders); a floor with a budget.
        ratio: keep this fraction of the faces, in (0, 1]; a floor with a budget.
        budget: SIDM budget (SPEC section 5).
        image_budget: image-error budget over 24 rendered views.
        max_error: error bound (SPEC section 5.7), in [0, 1]: the output's two-sided
            Hausdorff max to the source as a fraction of its diagonal. Alone the stop rule
            (the largest reduction within it); with a budget a guard (default 0.01); 1 = off.
        uvs: per-vertex (n, 2) or ``(values (k, 2), indices (m, 3))`` per corner.
        normals: per-vertex (n, 3) or ``(values (k, 3), indices (m, 3))`` per corner.
        batch, patience, resolution, estimates, curvature, bins: the search's options (the
            CLI's ``--batch``, ``--patience``, ``--resolution``, ``--estimates on|off|audit``,
            ``--curvature``, ``--bins``).
        preserve_boundary, attribute_weight, source_flip_guard: the decimator's options
            (``--preserve-boundary``, ``--attribute-weight``, ``--no-source-flip-guard``).

    Returns:
        a :class:`Result` (mesh, vertices, faces, vertex_map, report).

    Raises:
        SidmError: bad arrays (shape, dtype, NaN, an index out of range or negative, empty)
            or options.
    """
    options = _loop(target_faces, ratio, batch, patience, resolution, estimates, curvature, bins)
    options.update(budget=budget, image_budget=image_budget, max_error=max_error)
    decimation = _decimation(preserve_boundary, attribute_weight, source_flip_guard)
    mesh, vertex_map, report = _sidm.simplify(
        _array(vertices), _array(faces), _attribute(uvs), _attribute(normals), options, decimation
    )
    return Result(mesh, vertex_map, json.loads(report))


def saliency(
    vertices: Union[np.ndarray, Mesh],
    faces: Optional[np.ndarray] = None,
    *,
    curvature: str = "taubin",
    diagonal: Optional[float] = None,
    fast: bool = False,
) -> np.ndarray:
    """Lee et al. mesh saliency per input vertex (float64 of shape (n,)), as ``sidm saliency``.

    ``NaN`` for vertices without a face of non-zero area. ``diagonal`` sets eps = 0.003 * D
    (default: this mesh's; pass the source's when measuring a simplified mesh); ``fast``
    uses cell-aggregated Gaussian sums (approximate).
    """
    return _sidm.saliency(_array(vertices), _array(faces), curvature, diagonal, bool(fast))


def compare(
    v0: Union[np.ndarray, Mesh],
    f0: Union[np.ndarray, Mesh, None],
    v1: Union[np.ndarray, Mesh, None] = None,
    f1: Optional[np.ndarray] = None,
    *,
    geometric: bool = False,
    image: bool = False,
    bins: Optional[int] = None,
    curvature: str = "taubin",
    fast: bool = False,
) -> Dict[str, Any]:
    """SIDM of a simplified mesh against its source, as ``sidm compare --json``.

    ``compare(v0, f0, v1, f1)`` on arrays, or ``compare(source_mesh, other_mesh)``. Keys:
    ``h_source``, ``h_other``, ``sidm``, ``bins``, ``diagonal``, ``curvature``; with
    ``geometric`` the two-sided Hausdorff ``hausdorff_max``/``_mean``/``_rms`` (fractions
    of the source diagonal) and ``geometric_samples``; with ``image`` the ``image_*`` keys.
    """
    if isinstance(v0, Mesh) and isinstance(f0, Mesh) and v1 is None and f1 is None:
        source, source_faces, other, other_faces = v0, None, f0, None
    else:
        source, source_faces, other, other_faces = v0, f0, v1, f1
    if other is None:
        raise SidmError("compare needs two meshes: compare(v0, f0, v1, f1) or compare(mesh0, mesh1)")
    options = {
        "geometric": bool(geometric),
        "image": bool(image),
        "bins": bins,
        "curvature": curvature,
        "fast": bool(fast),
    }
    text = _sidm.compare(_array(source), _array(source_faces), _array(other), _array(other_faces), options)
    return json.loads(text)


def load(path: PathLike) -> Mesh:
    """Read and clean a mesh file (.obj, .ply, .gltf, .glb, .stl; ``"demo:"`` for the demo mesh)."""
    return _sidm.load(os.fspath(path))


def save(
    path: PathLike,
    mesh: Union[Mesh, Result, np.ndarray],
    faces: Optional[np.ndarray] = None,
    *,
    uvs: Optional[Attribute] = None,
    normals: Optional[Attribute] = None,
) -> None:
    """Write a mesh atomically (temporary file + rename); the format follows the extension.

    ``save(path, mesh)`` with a :class:`Mesh` or :class:`Result` keeps every attribute
    (UVs, normals, materials); ``save(path, vertices, faces, uvs=..., normals=...)`` writes
    arrays. The bytes are those ``sidm simplify`` writes for the same mesh.
    """
    if isinstance(mesh, Result):
        mesh = mesh.mesh
    _sidm.save(os.fspath(path), _array(mesh), _array(faces), uvs=_attribute(uvs), normals=_attribute(normals))


def lod(
    path: Union[PathLike, Sequence[PathLike]],
    budgets: Union[str, Sequence[float]],
    out_dir: PathLike,
    format: str = "glb",
    *,
    target_faces: Optional[int] = None,
    ratio: Optional[float] = None,
    batch: float = 0.05,
    patience: int = 1,
    resolution: Optional[int] = None,
    max_error: float = 0.01,
    estimates: str = "on",
    curvature: str = "taubin",
    bins: Optional[int] = None,
    preserve_boundary: bool = False,
    attribute_weight: float = 0.001,
    source_flip_guard: bool = True,
) -> Dict[str, Any]:
    """LOD chains by SIDM budgets, as ``sidm lod PATH --budgets ... --out-dir OUT_DIR --json``.

    ``path`` is a mesh file, a directory (its mesh files, sorted by name) or a list of them.
    Writes ``OUT_DIR/<stem>_lod0..n.<format>``, for gltf/glb ``<stem>_lods.<format>``
    (MSFT_lod) and ``<stem>_lod.json``; every level also holds ``max_error`` (the Hausdorff
    bound, 1 = off). Returns ``{"files": [summaries], "failed":
    [{"file", "error"}], "total_ms"}``. A lone input that fails raises :class:`SidmError`;
    with several inputs the failures are listed and the others finish.
    """
    args = _lod_args(path, budgets, out_dir, format)
    options = _loop(target_faces, ratio, batch, patience, resolution, estimates, curvature, bins)
    options["max_error"] = float(max_error)
    decimation = _decimation(preserve_boundary, attribute_weight, source_flip_guard)
    return json.loads(_sidm.LodBatch(*args, options, decimation).run())


def _lod_args(
    path: Union[PathLike, Sequence[PathLike]], budgets: Union[str, Sequence[float]], out_dir: PathLike, format: str
) -> Tuple[Any, ...]:
    """(inputs, budgets, out_dir, format) as the native module takes them."""
    inputs = [os.fspath(p) for p in path] if isinstance(path, (list, tuple)) else [os.fspath(path)]
    if isinstance(budgets, str):
        try:
            levels = [float(b) for b in budgets.split(",")]
        except ValueError as e:
            raise SidmError(f"budgets: {e}") from None
    else:
        levels = [float(b) for b in budgets]
    return inputs, levels, os.fspath(out_dir), format


def from_trimesh(mesh: "trimesh.Trimesh") -> Mesh:
    """A :class:`Mesh` from a ``trimesh.Trimesh`` (positions, faces, per-vertex UVs if any).

    Needs the optional extra: ``pip install "sidm[trimesh]"``.
    """
    uvs = None
    visual = getattr(mesh, "visual", None)
    uv = getattr(visual, "uv", None) if visual is not None and getattr(visual, "kind", None) == "texture" else None
    if uv is not None and len(uv) == len(mesh.vertices):
        uvs = np.asarray(uv, dtype=np.float64)
    return Mesh(np.asarray(mesh.vertices), np.asarray(mesh.faces), uvs=uvs)


def to_trimesh(mesh: Union[Mesh, Result]) -> "trimesh.Trimesh":
    """A ``trimesh.Trimesh`` of a :class:`Mesh` or :class:`Result` (positions and faces,
    not re-processed, so vertex order and the vertex map stay valid).

    Needs the optional extra: ``pip install "sidm[trimesh]"``.
    """
    try:
        import trimesh
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError('to_trimesh needs trimesh: pip install "sidm[trimesh]"') from e
    if isinstance(mesh, Result):
        mesh = mesh.mesh
    return trimesh.Trimesh(vertices=mesh.vertices, faces=mesh.faces.astype(np.int64), process=False)

"""Type stubs of the native module sidm._sidm (crates/sidm-py). Use the functions of the
`sidm` package; these take their options as dicts with every key present."""

from os import PathLike
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

_Path = Union[str, PathLike[str]]
_Stream = Tuple[npt.NDArray[np.float64], npt.NDArray[np.uint32]]
_ArrayOrMesh = Union[npt.ArrayLike, "Mesh"]

class SidmError(ValueError):
    """A sidm error; the message is the one line the sidm CLI prints."""

class Mesh:
    """A triangle mesh, validated and cleaned by SPEC section 1."""

    def __init__(
        self,
        vertices: npt.ArrayLike,
        faces: npt.ArrayLike,
        *,
        uvs: Optional[Any] = None,
        normals: Optional[Any] = None,
    ) -> None: ...
    @property
    def vertices(self) -> npt.NDArray[np.float64]: ...
    @property
    def faces(self) -> npt.NDArray[np.uint32]: ...
    @property
    def uvs(self) -> Optional[_Stream]: ...
    @property
    def normals(self) -> Optional[_Stream]: ...
    @property
    def materials(self) -> Optional[List[str]]: ...

class LodBatch:
    """A batch of LOD chains as `sidm lod INPUTS --json` runs it, checked before any work."""

    def __init__(
        self,
        inputs: List[str],
        budgets: List[float],
        out_dir: str,
        format: str,
        options: Dict[str, Any],
        decimation: Dict[str, Any],
    ) -> None: ...
    @property
    def inputs(self) -> List[str]: ...
    def run(self) -> str: ...

def load(path: _Path) -> Mesh: ...
def save(
    path: _Path,
    mesh: _ArrayOrMesh,
    faces: Optional[npt.ArrayLike] = None,
    *,
    uvs: Optional[Any] = None,
    normals: Optional[Any] = None,
) -> None: ...
def simplify(
    source: _ArrayOrMesh,
    faces: Optional[npt.ArrayLike],
    uvs: Optional[Any],
    normals: Optional[Any],
    options: Dict[str, Any],
    decimation: Dict[str, Any],
) -> Tuple[Mesh, npt.NDArray[np.uint32], str]: ...
def saliency(
    source: _ArrayOrMesh,
    faces: Optional[npt.ArrayLike],
    curvature_kind: str,
    diagonal: Optional[float],
    fast: bool,
) -> npt.NDArray[np.float64]: ...
def compare(
    source: _ArrayOrMesh,
    source_faces: Optional[npt.ArrayLike],
    other: _ArrayOrMesh,
    other_faces: Optional[npt.ArrayLike],
    options: Dict[str, Any],
) -> str: ...
def set_threads(threads: int) -> bool: ...

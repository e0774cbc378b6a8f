# Type stubs of the slitmap Python module (src/python/module.cpp). Arrays are numpy arrays;
# results are types.SimpleNamespace objects with the attributes listed; reports are the
# dicts of the CLI's --json (docs/cli.md).
from types import SimpleNamespace
from typing import Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

class InputError(ValueError):
    """Bad input: the CLI's one-line message ("<file or 'arrays'>: <problem>")."""

class MeshFile(SimpleNamespace):
    V: npt.NDArray[np.float64]            # (n, 3)
    F: npt.NDArray[np.int32]              # (m, 3)
    uv: Optional[npt.NDArray[np.float64]]  # (m, 3, 2) per corner, origin bottom-left
    vertex_colors: Optional[npt.NDArray[np.float32]]  # (n, 4) in [0, 1]
    texture: Optional[str]                # the base-colour image the file references
    format: str

class SlitMap(SimpleNamespace):
    V: npt.NDArray[np.float64]            # the mesh mapped (cleaned, with its topology edits)
    F: npt.NDArray[np.int32]
    uv: npt.NDArray[np.float64]           # (m, 3, 2): U = v / 2 pi, V = u / log rho (parallel)
    tau: npt.NDArray[np.float64]          # (m, 3, 2): (u, v) per corner
    log_rho: float
    fingerprint: list
    boundaries: list
    report: dict

class Atlas(SimpleNamespace):
    V: npt.NDArray[np.float64]
    F: npt.NDArray[np.int32]
    uv: npt.NDArray[np.float64]           # (m, 3, 2) atlas UVs, origin bottom-left
    images: dict                          # bake -> (H, W, C) float32, row 0 at the top
    width: int
    height: int
    report: dict

class Quads(SimpleNamespace):
    points: npt.NDArray[np.float64]       # (n, 3), on the input surface
    quads: npt.NDArray[np.int32]          # (q, 4), counter-clockwise
    tau: npt.NDArray[np.float64]          # (n, 2) slit coordinates
    report: dict

class Cage(SimpleNamespace):
    points: npt.NDArray[np.float64]       # (n, 3) control points
    quads: npt.NDArray[np.int32]          # (q, 4)
    displacement: Optional[npt.NDArray[np.float32]]  # (H, W, 3) vector or (H, W, 1) normal, mesh units
    uv: Optional[npt.NDArray[np.float64]]  # (q, 4, 2) atlas UVs per face corner (with displacement)
    report: dict

def read(path: str, allow_external_files: bool = False) -> MeshFile: ...
def map(V: npt.ArrayLike, F: npt.ArrayLike, outer: Union[int, str, None] = None, inner: Optional[int] = None,
        domain: str = "parallel", weld: float = 0.0, solver: str = "auto") -> SlitMap: ...
def atlas(V: npt.ArrayLike, F: npt.ArrayLike, uv: Optional[npt.ArrayLike] = None, texture: Optional[npt.ArrayLike] = None,
          vertex_colors: Optional[npt.ArrayLike] = None, size: int = 2048, layout: str = "even",
          bake: Sequence[str] = ("color", "normal"), samples: int = 4, slit_gap: float = 4.0,
          outer: Union[int, str, None] = None, inner: Optional[int] = None, threads: int = 2) -> Atlas: ...
def quad(V: npt.ArrayLike, F: npt.ArrayLike, quads: int = 4000, grade: Union[float, str, None] = None,
         outer: Union[int, str, None] = None, inner: Optional[int] = None, adapt: str = "auto") -> Quads: ...
def cage(V: npt.ArrayLike, F: npt.ArrayLike, quads: int = 2000, fit: bool = True, displacement: Optional[str] = None,
         size: int = 2048, layout: str = "even", outer: Union[int, str, None] = None, inner: Optional[int] = None,
         threads: int = 2, adapt: str = "auto") -> Cage: ...
def export_gltf(V: npt.ArrayLike, F: npt.ArrayLike, path: str, uv: Optional[npt.ArrayLike] = None,
                texture: Optional[npt.ArrayLike] = None, vertex_colors: Optional[npt.ArrayLike] = None,
                surface: str = "original", size: int = 2048, layout: str = "even", quads: int = 2000, level: int = 3,
                displaced: bool = False, threads: int = 2) -> dict: ...

"""Stub of the compiled module ``holefill_rs._core`` (the Rust core).

All functions take ``vertices`` as ``float64 (n, 3)`` and ``faces`` as ``int64 (m, 3)``
C-contiguous arrays (``holefill_rs.api.as_arrays`` prepares them), release the GIL while
they work, and raise ``holefill_rs.MeshError`` for invalid meshes or options. No Rust
panic crosses into Python: it is raised as ``MeshError("internal error ...")``.
"""

from typing import Any, Dict, List, Optional, Tuple

import numpy as np
import numpy.typing as npt

__version__: str

def validate_mesh(vertices: npt.NDArray[np.float64], faces: npt.NDArray[np.int64]) -> None:
    """Raise MeshError unless the mesh has faces, finite coordinates and indices in range."""

def detect_holes(vertices: npt.NDArray[np.float64], faces: npt.NDArray[np.int64]) -> Dict[str, Any]:
    """``{"holes": [dict, ...], "nonmanifold": dict}``; each hole dict has the fields of
    ``holefill_rs.Hole`` (``vertices`` as an int64 array)."""

def clean(
    vertices: npt.NDArray[np.float64],
    faces: npt.NDArray[np.int64],
    *,
    preset: str = "default",
    options: Optional[Dict[str, Any]] = None,
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], Dict[str, int]]:
    """Cleaned ``(vertices, faces, report)``. ``preset``: ``"default"`` or
    ``"non_destructive"``; ``options`` overrides single steps by the field names of the Rust
    ``CleanOptions``. The report has the fields of ``holefill_rs.CleanReport``."""

def fill_holes(
    vertices: npt.NDArray[np.float64],
    faces: npt.NDArray[np.int64],
    *,
    method: str = "auto",
    max_hole_edges: Optional[int] = None,
    max_hole_diameter: Optional[float] = None,
    keep_borders: bool = False,
    holes: Optional[List[int]] = None,
    threads: Optional[int] = None,
    fair: str = "auto",
    refine: bool = True,
    density: float = 1.0,
    clean_first: bool = False,
    fill_pierced_loops: bool = False,
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], str]:
    """Filled ``(vertices, faces, report_json)``: the input's vertices and faces first
    (cleaned non-destructively first with ``clean_first``; the report's ``clean`` says
    how), unchanged and in order, then the patches'. ``method``: auto, cdt, split, afm, eafm or
    minweight. Each patch is refined to the ring's edge length times ``density`` (when
    ``refine``) and faired with ``fair``: auto (triharmonic or biharmonic per hole), triharmonic, biharmonic, harmonic, implicit or none. Each hole
    of the report has ``refined``, ``fairing`` and ``shape_note`` (why a finished patch was
    dropped for a less finished one, or null)."""

def laplacian_triplets(
    vertices: npt.NDArray[np.float64], faces: npt.NDArray[np.int64]
) -> Tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], npt.NDArray[np.float64]]:
    """``(rows, cols, values)`` of the cotangent Laplacian, sorted by (row, col), symmetric:
    ``(cot a + cot b) / 2`` per edge and minus the row sum on the diagonal.
    ``holefill_rs.laplacian`` assembles it into a ``scipy.sparse.csr_matrix``."""

def voronoi_areas(vertices: npt.NDArray[np.float64], faces: npt.NDArray[np.int64]) -> npt.NDArray[np.float64]:
    """Mixed Voronoi area of each vertex (``(n,)`` float64), summing to the surface area;
    the diagonal of ``holefill_rs.mass_matrix``."""

def self_intersections(vertices: npt.NDArray[np.float64], faces: npt.NDArray[np.int64]) -> int:
    """Number of face pairs that intersect other than along shared vertices or edges."""

def planar_cdt(points: npt.NDArray[np.float64], constraint_edges: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
    """Constrained Delaunay triangulation (spade) of ``points`` ``float64 (n, 2)`` with the
    ``constraint_edges`` ``int64 (m, 2)`` (``m`` may be 0): ``triangles int64 (k, 3)``,
    counter-clockwise, over the input's indices, covering the convex hull; every constraint
    is an edge of the result (split where an input point lies exactly on it). Identical
    points, crossing constraints, indices out of range, non-finite or collinear input raise
    ``MeshError``."""

def advancing_front_planar(
    boundary: npt.NDArray[np.float64], edge_length: float, corner_enhancement: bool
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
    """Fill of the polygon ``boundary`` ``float64 (n, 2)`` by the advancing front (AFM;
    EAFM's corner rule when ``corner_enhancement``) at target edge length ``edge_length``:
    ``(points float64 (p, 2), triangles int64 (t, 3))``; the first ``n`` points are the
    boundary, in order, and the triangles wind like it. A polygon the front cannot fill
    raises ``MeshError``."""

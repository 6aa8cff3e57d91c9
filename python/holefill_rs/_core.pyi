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

def clean_maps(
    vertices: npt.NDArray[np.float64],
    faces: npt.NDArray[np.int64],
    *,
    preset: str = "default",
    options: Optional[Dict[str, Any]] = None,
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], Dict[str, int], npt.NDArray[np.int64],
           npt.NDArray[np.int64], npt.NDArray[np.bool_]]:
    """:func:`clean`, also returning where each output element comes from: ``(vertices,
    faces, report, vertex_map, face_map, flipped)``; output vertex ``i`` is input vertex
    ``vertex_map[i]`` (a welded group's kept vertex, also for pinch-split copies), output
    face ``j`` is input face ``face_map[j]``, with its corners 0, 2, 1 where ``flipped[j]``."""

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
    fill_pierced_loops: bool = True,
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], str]:
    """Filled ``(vertices, faces, report_json)``: the input's vertices and faces first
    (cleaned non-destructively first with ``clean_first``; the report's ``clean`` says
    how), unchanged and in order, then the patches'. ``method``: auto, cdt, split, afm, eafm or
    minweight. Each patch is refined to the ring's edge length times ``density`` (when
    ``refine``) and faired with ``fair``: auto (triharmonic or biharmonic per hole), triharmonic, biharmonic, harmonic, implicit or none. Each hole
    of the report has ``refined``, ``fairing`` and ``shape_note`` (why a finished patch was
    dropped for a less finished one, or null)."""

def fill_file(
    input: str,
    output: str,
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
    fill_pierced_loops: bool = True,
) -> Tuple[Optional[str], Optional[tuple]]:
    """Reads the mesh file ``input``, fills it as :func:`fill_holes` does and writes the
    result to ``output`` atomically (binary PLY and STL), all in the core: ``(report_json,
    None)``. A file that carries attributes is neither filled nor written: ``(None,
    arrays)``, its arrays as :func:`read_mesh` returns them."""

def repair(
    vertices: npt.NDArray[np.float64],
    faces: npt.NDArray[np.int64],
    *,
    keep_borders: bool = False,
    max_rounds: int = 8,
    threads: Optional[int] = None,
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64], str, npt.NDArray[np.int64], npt.NDArray[np.int64],
           npt.NDArray[np.bool_]]:
    """Repaired ``(vertices, faces, report_json, vertex_map, face_map, flipped)``: closed
    (but for outer borders with ``keep_borders``), manifold, oriented, without
    self-intersecting face pairs where the report's ``left`` is empty. ``vertex_map[i]``
    (``face_map[j]``) is the input vertex (face) of output vertex ``i`` (face ``j``), or -1
    for one a patch added; ``flipped[j]`` whether the cleaning flipped face ``j``."""

def laplacian_triplets(
    vertices: npt.NDArray[np.float64], faces: npt.NDArray[np.int64]
) -> Tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], npt.NDArray[np.float64]]:
    """``(rows, cols, values)`` of the cotangent Laplacian, sorted by (row, col), symmetric:
    ``(cot a + cot b) / 2`` per edge and minus the row sum on the diagonal.
    ``holefill_rs.laplacian`` assembles it into a ``scipy.sparse.csr_matrix``."""

def voronoi_areas(vertices: npt.NDArray[np.float64], faces: npt.NDArray[np.int64]) -> npt.NDArray[np.float64]:
    """Mixed Voronoi area of each vertex (``(n,)`` float64), summing to the surface area;
    the diagonal of ``holefill_rs.mass_matrix``."""

def harmonic_interpolation(
    vertices: npt.NDArray[np.float64],
    faces: npt.NDArray[np.int64],
    fixed: npt.NDArray[np.bool_],
    values: npt.NDArray[np.float64],
) -> npt.NDArray[np.float64]:
    """``values`` ``(n, k)`` kept bit for bit where ``fixed`` ``(n,)`` is true and replaced
    elsewhere by the harmonic extension of the fixed ones (clamped cotangent Laplacian: a
    convex combination of them). A free vertex without a path to a fixed one, or a
    non-finite fixed value next to a free vertex, raises ``MeshError``."""

def vertex_normals(vertices: npt.NDArray[np.float64], faces: npt.NDArray[np.int64]) -> npt.NDArray[np.float64]:
    """Unit area-weighted vertex normals ``(n, 3)``; zero where a vertex has no face area."""

def render_faces(
    vertices: npt.NDArray[np.float64],
    faces: npt.NDArray[np.int64],
    face_colors: npt.NDArray[np.uint8],
    width: int,
    height: int,
    elevation: float,
    azimuth: float,
) -> npt.NDArray[np.uint8]:
    """An RGB picture ``(height, width, 3)`` of the mesh on white: orthographic, seen from
    ``elevation``/``azimuth`` degrees, each face flat-shaded in its ``face_colors`` row,
    the nearest face winning each pixel (2x2 samples a pixel)."""

def patch_borders(
    vertices: npt.NDArray[np.float64], faces: npt.NDArray[np.int64], original_vertices: int, original_faces: int
) -> Tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """The patches among the faces after the first ``original_faces``: ``(face_patch (m -
    original_faces,), border (k, 3))``; appended faces joined across edges are one patch,
    and each border row ``(patch, vertex, corner)`` names an original face corner
    (``3 * face + k``) at an end of one of the patch's loop edges."""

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

def read_mesh(
    path: str,
) -> Tuple[
    npt.NDArray[np.float64],
    npt.NDArray[np.int64],
    List[Tuple[str, List[str], npt.NDArray[Any]]],
    List[Tuple[str, List[str], npt.NDArray[Any]]],
    Optional[npt.NDArray[np.float64]],
    Optional[npt.NDArray[np.int64]],
]:
    """Read an OBJ, PLY, STL or OFF file (the extension picks the format):
    ``(vertices, faces, vertex_properties, face_properties, texcoords, face_texcoords)``.
    Each property is ``(key, names, array)``, the array ``(n,)`` or ``(n, width)`` in its
    stored dtype; ``texcoords`` ``(k, 2)`` and ``face_texcoords`` ``(m, 3)`` (``-1`` where a
    corner has none) are ``None`` when the file has no corner texture coordinates. Errors are
    ``MeshError("cannot read '<path>': <reason>")``."""

def encode_mesh(
    format: str,
    vertices: npt.NDArray[np.float64],
    faces: npt.NDArray[np.int64],
    vertex_attributes: List[Tuple[str, List[str], npt.NDArray[Any]]],
    face_attributes: List[Tuple[str, List[str], npt.NDArray[Any]]],
    texcoords: Optional[npt.NDArray[np.float64]] = None,
    face_texcoords: Optional[npt.NDArray[np.int64]] = None,
    ascii: bool = False,
) -> npt.NDArray[np.uint8]:
    """The bytes of a mesh file in ``format`` (``".obj"``, ``".ply"``, ``".stl"`` or
    ``".off"``) as a uint8 array; attributes as ``read_mesh`` returns them (C-contiguous,
    int8/uint8/int16/uint16/int32/uint32/float32/float64). PLY and STL are binary unless
    ``ascii``."""

def farthest_point_sampling(points: npt.NDArray[np.float64], count: int, start: int = 0) -> npt.NDArray[np.int64]:
    """Indices ``(count,)`` of a farthest-point sample of ``points`` ``float64 (n, 3)``,
    starting at ``start``, in sampling order (every prefix is a farthest-point sample)."""

def k_nearest(points: npt.NDArray[np.float64], queries: npt.NDArray[np.float64], k: int) -> npt.NDArray[np.int64]:
    """For every row of ``queries`` ``(q, 3)``, the indices of its ``k`` nearest ``points``
    ``(n, 3)``, nearest first (k-d tree, parallel): ``int64 (q, k)``."""

def k_smallest_per_row(values: npt.NDArray[np.float32], k: int) -> npt.NDArray[np.int64]:
    """For every row of ``values`` ``float32 (rows, columns)``, the columns of its ``k``
    smallest entries, smallest first (ties by the lower column, NaN last): ``int64 (rows, k)``."""

"""The Python face of holefill: every function takes a ``trimesh.Trimesh`` or a
``(vertices, faces)`` pair and returns a mesh of the same kind."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from typing import Any, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core
from .errors import MeshError

try:  # trimesh is a dependency, but the arrays-only path must not need it at import time
    import trimesh
except ImportError:  # pragma: no cover - trimesh is installed with the package
    trimesh = None

ArrayMesh = Tuple[np.ndarray, np.ndarray]
MeshLike = Union["trimesh.Trimesh", ArrayMesh]


def as_arrays(mesh: MeshLike) -> ArrayMesh:
    """``(vertices float64 (n,3), faces int64 (m,3))`` C-contiguous copies-if-needed of ``mesh``.

    Raises :class:`MeshError` for anything that is not a mesh of that shape.
    """
    if trimesh is not None and isinstance(mesh, trimesh.Trimesh):
        vertices, faces = mesh.vertices, mesh.faces
    elif isinstance(mesh, (tuple, list)) and len(mesh) == 2:
        vertices, faces = mesh
    else:
        raise MeshError(f"expected a trimesh.Trimesh or a (vertices, faces) pair, got {type(mesh).__name__}")
    try:
        vertices = np.ascontiguousarray(vertices, dtype=np.float64)
        faces_in = np.asarray(faces)
    except (TypeError, ValueError) as exc:
        raise MeshError(f"mesh arrays are not numeric: {exc}") from None
    if faces_in.size == 0:
        faces_in = faces_in.reshape(0, 3)
    if vertices.size == 0:
        vertices = vertices.reshape(0, 3)
    if vertices.ndim != 2 or vertices.shape[1] != 3:
        raise MeshError(f"vertices must have shape (n, 3), got {vertices.shape}")
    if faces_in.ndim != 2 or faces_in.shape[1] != 3:
        raise MeshError(f"faces must have shape (m, 3), got {faces_in.shape}")
    if faces_in.dtype.kind not in "iu":
        if faces_in.dtype.kind == "f" and np.all(np.isfinite(faces_in)) and np.all(faces_in == np.round(faces_in)):
            faces_in = faces_in.astype(np.int64)
        else:
            raise MeshError(f"faces must be integer indices, got dtype {faces_in.dtype}")
    if faces_in.dtype == np.uint64 and faces_in.size and faces_in.max() > np.iinfo(np.int64).max:
        raise MeshError("face index out of range")
    return vertices, np.ascontiguousarray(faces_in, dtype=np.int64)


def like(template: MeshLike, vertices: np.ndarray, faces: np.ndarray) -> MeshLike:
    """A mesh of the same kind as ``template`` holding ``vertices`` and ``faces``."""
    if trimesh is not None and isinstance(template, trimesh.Trimesh):
        return trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
    return vertices, faces


@dataclass
class Hole:
    """One boundary loop. ``vertices`` are the mesh's vertex ids in loop order; the loop
    runs against the orientation of the faces beside it, so a patch that follows it is
    oriented like the mesh. ``normal`` is the best-fit plane's normal, oriented so that
    the loop winds counter-clockwise around it. ``planarity`` is the largest distance to
    that plane divided by the perimeter. ``is_outer_border`` marks the longest loop of
    its component (the border of an open surface). ``pinch_vertices`` are loop vertices
    where the surface is pinched (other loops or parts of the surface meet there); a loop
    traced through such a vertex twice is reported as two holes."""

    vertices: np.ndarray
    edge_count: int
    pinch_vertices: list
    perimeter: float
    centroid: list
    normal: list
    planarity: float
    projected_area: float
    projection_is_simple: bool
    ring_mean_edge_length: float
    component: int
    is_outer_border: bool
    size_class: str

    def to_dict(self) -> dict:
        """Plain JSON-ready dictionary."""
        d = asdict(self)
        d["vertices"] = [int(v) for v in self.vertices]
        d["pinch_vertices"] = [int(v) for v in self.pinch_vertices]
        return d


@dataclass
class NonManifoldSummary:
    """What the half-edge builder found: edges with more than two faces, edges whose two
    faces run the same way, vertices whose faces form several fans, degenerate faces."""

    nonmanifold_edges: int = 0
    inconsistent_edges: int = 0
    nonmanifold_vertices: int = 0
    added_vertices: int = 0
    degenerate_faces: int = 0

    @property
    def is_manifold(self) -> bool:
        """True when the input was a manifold surface (with or without boundary)."""
        return not (self.nonmanifold_edges or self.inconsistent_edges or self.nonmanifold_vertices)

    def to_dict(self) -> dict:
        """Plain JSON-ready dictionary."""
        return asdict(self)


@dataclass
class HoleReport:
    """Result of :func:`detect_holes`: the holes, in a deterministic order, and what was
    found about non-manifold parts of the mesh."""

    holes: list = field(default_factory=list)
    nonmanifold: NonManifoldSummary = field(default_factory=NonManifoldSummary)
    vertices: int = 0
    faces: int = 0

    def __len__(self) -> int:
        return len(self.holes)

    def __iter__(self):
        return iter(self.holes)

    def __getitem__(self, i):
        return self.holes[i]

    def to_dict(self) -> dict:
        """Plain JSON-ready dictionary (``{"holes": [...], ...}``)."""
        return {
            "vertices": self.vertices,
            "faces": self.faces,
            "hole_count": len(self.holes),
            "holes": [h.to_dict() for h in self.holes],
            "nonmanifold": self.nonmanifold.to_dict(),
        }


@dataclass
class CleanReport:
    """What :func:`clean` did; every count is of elements changed, removed or added, except
    ``illegal_edges`` (edges with more than two faces), ``non_orientable_edges``,
    ``components`` (faces joined across any shared edge) and ``manifold_components``
    (joined only across edges with exactly two faces), which count what was found."""

    input_vertices: int = 0
    input_faces: int = 0
    output_vertices: int = 0
    output_faces: int = 0
    vertices_welded: int = 0
    degenerate_faces_removed: int = 0
    duplicate_faces_removed: int = 0
    illegal_edges: int = 0
    faces_removed_for_illegal_edges: int = 0
    faces_flipped: int = 0
    non_orientable_edges: int = 0
    faces_removed_non_orientable: int = 0
    components: int = 0
    manifold_components: int = 0
    components_removed: int = 0
    faces_removed_small_components: int = 0
    nonmanifold_vertices_split: int = 0
    vertices_added_by_split: int = 0
    unreferenced_vertices_removed: int = 0

    def to_dict(self) -> dict:
        """Plain JSON-ready dictionary."""
        return asdict(self)


def detect_holes(mesh: MeshLike) -> HoleReport:
    """Every boundary loop of ``mesh`` with its measures (see :class:`Hole`).

    Non-manifold vertices are split per fan for the search, so loops through pinch
    vertices come out right; the ids reported are the input's.
    """
    vertices, faces = as_arrays(mesh)
    raw = _core.detect_holes(vertices, faces)
    holes = [Hole(**h) for h in raw["holes"]]
    return HoleReport(holes=holes, nonmanifold=NonManifoldSummary(**raw["nonmanifold"]),
                      vertices=len(vertices), faces=len(faces))


def clean(mesh: MeshLike, *, non_destructive: bool = False, **options: Any) -> Tuple[MeshLike, CleanReport]:
    """Cleans ``mesh`` (the water-tight pipeline's pre-processing) and returns
    ``(cleaned, report)``.

    Options (defaults in brackets): ``weld_tolerance`` [0.0: identical positions; None: no
    welding], ``weld_only_joining_edges`` [False: weld every close pair; True: only the ends
    of edges that welding makes one, so surfaces touching at a point stay apart],
    ``remove_degenerate_faces`` [True], ``remove_duplicate_faces`` [True],
    ``resolve_illegal_edges`` [True], ``fix_orientation`` [True], ``remove_non_orientable``
    [True], ``min_component_area_ratio`` [None: keep every component],
    ``split_nonmanifold_vertices`` [True], ``remove_unreferenced_vertices`` [True].
    With ``non_destructive=True`` the defaults are the steps that lose no data (welding of
    identical positions along seams, removal of degenerate and duplicate faces,
    orientation); the options still override single steps.
    """
    vertices, faces = as_arrays(mesh)
    v, f, report = _core.clean(vertices, faces, preset="non_destructive" if non_destructive else "default",
                               options=options)
    return like(mesh, v, f), CleanReport(**report)


FILL_METHODS = ("auto", "cdt", "split", "afm", "eafm", "minweight")
FAIRINGS = ("auto", "triharmonic", "biharmonic", "harmonic", "implicit", "none")


@dataclass
class HoleFill:
    """What happened to one hole: ``status`` is ``"filled"``, ``"left_open"`` (no method
    filled it cleanly; ``reason`` says why) or ``"excluded"`` (by the options). ``tried``
    lists every attempt in order as ``{"method", "attempt", "declined"}``: ``attempt`` is
    ``"plain"`` or ``"inflated"`` (the retry under pressure), ``declined`` the reason it was
    not used (``None`` for the one used).
    ``refined`` and ``fairing`` say how the stitched patch was finished; ``shape_note`` says
    why it is less refined or faired than asked (a finished patch failed validation);
    ``crossing`` what the patch of a hole whose loop passes through the mesh may cross (with
    ``fill_pierced_loops``)."""

    index: int
    boundary_edges: int
    perimeter: float
    method: Optional[str]
    tried: list
    new_vertices: int
    new_faces: int
    seconds: float
    status: str
    reason: Optional[str]
    refined: bool = False
    fairing: str = "none"
    shape_note: Optional[str] = None
    crossing: Optional[str] = None

    def to_dict(self) -> dict:
        """Plain JSON-ready dictionary."""
        return asdict(self)


@dataclass
class FillReport:
    """Result of :func:`fill_holes`: one :class:`HoleFill` per hole, the sizes before and
    after, and the report of the non-destructive cleaning that ran first (if any)."""

    holes: list
    input_vertices: int
    input_faces: int
    output_vertices: int
    output_faces: int
    seconds: float
    filled: int
    left_open: int
    excluded: int
    clean: Optional[CleanReport] = None

    def to_dict(self) -> dict:
        """Plain JSON-ready dictionary."""
        d = asdict(self)
        d["holes"] = [h.to_dict() for h in self.holes]
        return d


def fill_holes(
    mesh: MeshLike,
    method: str = "auto",
    *,
    max_hole_edges: Optional[int] = None,
    max_hole_diameter: Optional[float] = None,
    keep_borders: bool = False,
    holes: Optional[Sequence[int]] = None,
    threads: Optional[int] = None,
    clean_first: bool = True,
    fair: str = "auto",
    refine: bool = True,
    density: float = 1.0,
    fill_pierced_loops: bool = False,
) -> Tuple[MeshLike, FillReport]:
    """Fills the holes of ``mesh`` and returns ``(filled, report)``.

    ``method`` is ``"auto"`` (chosen per hole, falling back to the others) or one of
    ``"cdt"``, ``"split"``, ``"afm"``, ``"eafm"``, ``"minweight"``. Holes with more than
    ``max_hole_edges`` edges or a diameter above ``max_hole_diameter`` stay open, as do the
    outer borders of open surfaces with ``keep_borders``; ``holes`` selects holes by their
    index in :func:`detect_holes` order (of the cleaned mesh). A hole no method fills
    cleanly is left open and reported, never filled badly.

    Each patch is then refined to the density of the mesh around its hole (``refine``;
    ``density`` scales the target edge length: 2.0 gives edges twice as long) and faired
    (``fair``: ``"auto"``, the default — per hole the triharmonic or the biharmonic one,
    whichever predicts the mesh around the hole better —, ``"triharmonic"`` —
    curvature-continuous across the border —, ``"biharmonic"`` — thin plate,
    tangent-continuous —, ``"harmonic"`` — membrane —, ``"implicit"`` — Desbrun et al.'s
    implicit fairing — or ``"none"``; the hole's ``fairing`` says which was used). A triharmonic
    patch that would intersect or fold is replaced by the biharmonic one, a faired patch by
    the refined one and that by the method's own; ``auto`` tries its other methods for a
    refined and faired patch before keeping an unfaired one, and the hole's ``shape_note``
    says what was dropped and why.

    With ``clean_first`` (the default) the non-destructive cleaning steps run first
    (welding of identical positions, removal of degenerate and duplicate faces,
    orientation), so seams of a file are not taken for holes. The result starts with the
    (cleaned) input's vertices and faces, unchanged and in order, followed by the patches'.

    A hole whose own loop passes through a face of the mesh (a tube end stuck through a
    wall, an eye rim through the eyeball) cannot be closed without an intersection, so it
    is left open by default. With ``fill_pierced_loops`` it is filled too, its patch
    crossing only the other parts that the loop passes through and the faces of its own
    part that it passes through; the hole's ``crossing`` says so.
    """
    if method not in FILL_METHODS:
        raise MeshError(f"unknown fill method '{method}' (choose from {', '.join(FILL_METHODS)})")
    if fair not in FAIRINGS:
        raise MeshError(f"unknown fairing '{fair}' (choose from {', '.join(FAIRINGS)})")
    vertices, faces = as_arrays(mesh)
    v, f, raw = _core.fill_holes(
        vertices, faces, method=method, max_hole_edges=max_hole_edges, max_hole_diameter=max_hole_diameter,
        keep_borders=keep_borders, holes=None if holes is None else [int(i) for i in holes], threads=threads,
        fair=fair, refine=bool(refine), density=float(density), clean_first=bool(clean_first),
        fill_pierced_loops=bool(fill_pierced_loops),
    )
    data = json.loads(raw)
    data["holes"] = [HoleFill(**h) for h in data["holes"]]
    if data["clean"] is not None:
        data["clean"] = CleanReport(**data["clean"])
    return like(mesh, v, f), FillReport(**data)


def _scipy_sparse():
    try:
        import scipy.sparse
    except ImportError:  # pragma: no cover - scipy is a dependency of the package
        raise MeshError("holefill_rs.laplacian and mass_matrix need scipy (pip install scipy)") from None
    return scipy.sparse


def laplacian(mesh: MeshLike) -> "scipy.sparse.csr_matrix":
    """The cotangent Laplacian ``L`` of ``mesh`` as an ``(n, n)`` ``scipy.sparse.csr_matrix``:
    ``L[i, j] = (cot a_ij + cot b_ij) / 2`` for each edge, ``L[i, i] = -sum_j L[i, j]``.

    Symmetric, negative semi-definite, rows summing to zero, so ``L @ f`` vanishes for a
    linear function ``f`` on a flat mesh; with :func:`mass_matrix` ``M``,
    ``spsolve(M, L @ V)`` (or ``(L @ V) / M.diagonal()[:, None]``) is the mean curvature
    normal ``2 H n``, pointing to the concave side. Angles of degenerate triangles count
    as zero cotangent (Pinkall & Polthier 1993; Meyer, Desbrun, Schröder & Barr 2002).
    """
    sparse = _scipy_sparse()
    vertices, faces = as_arrays(mesh)
    rows, cols, values = _core.laplacian_triplets(vertices, faces)
    n = len(vertices)
    return sparse.csr_matrix((values, (rows, cols)), shape=(n, n))


def mass_matrix(mesh: MeshLike) -> "scipy.sparse.csr_matrix":
    """The lumped mass matrix of ``mesh``: a diagonal ``(n, n)`` ``scipy.sparse.csr_matrix``
    holding each vertex's mixed Voronoi area (Meyer et al. 2002: Voronoi regions inside
    non-obtuse triangles, half/quarter splits of obtuse ones). Its entries sum to the
    surface area."""
    sparse = _scipy_sparse()
    vertices, faces = as_arrays(mesh)
    areas = _core.voronoi_areas(vertices, faces)
    return sparse.diags(areas, format="csr")

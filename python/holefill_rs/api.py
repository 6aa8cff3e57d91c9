"""The Python face of holefill: every function takes a ``trimesh.Trimesh`` or a
``(vertices, faces)`` pair and returns a mesh of the same kind."""

from __future__ import annotations

import json
import sys
from dataclasses import asdict, dataclass, field, fields
from typing import Any, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core, carry
from .attributes import Attributes
from .carry import AttributeReport
from .errors import MeshError


def _trimesh():
    """The trimesh module if it has been imported, else ``None``: a ``trimesh.Trimesh`` can
    only exist once its module is loaded, so ``import holefill_rs`` never imports trimesh."""
    return sys.modules.get("trimesh")


ArrayMesh = Tuple[np.ndarray, np.ndarray]
MeshLike = Union["trimesh.Trimesh", ArrayMesh]


def as_arrays(mesh: MeshLike) -> ArrayMesh:
    """``(vertices float64 (n,3), faces int64 (m,3))`` C-contiguous copies-if-needed of ``mesh``.

    Raises :class:`MeshError` for anything that is not a mesh of that shape.
    """
    trimesh = _trimesh()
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
    trimesh = _trimesh()
    if trimesh is not None and isinstance(template, trimesh.Trimesh):
        return trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
    return vertices, faces


def _is_trimesh(mesh) -> bool:
    trimesh = _trimesh()
    return trimesh is not None and isinstance(mesh, trimesh.Trimesh)


def _trimesh_attributes(mesh: "trimesh.Trimesh") -> Attributes:
    """What a ``trimesh.Trimesh`` carries: vertex or face colours of its ``ColorVisuals``,
    or the texture coordinates of its ``TextureVisuals`` (per vertex in trimesh, taken as
    per-corner ones, so that welding its seams loses none)."""
    attributes = Attributes()
    visual = mesh.visual
    kind = getattr(visual, "kind", None)
    if kind == "vertex":
        attributes.vertex["color"] = np.asarray(visual.vertex_colors)
    elif kind == "face":
        attributes.face["color"] = np.asarray(visual.face_colors)
    elif kind == "texture" and getattr(visual, "uv", None) is not None and len(visual.uv) == len(mesh.vertices):
        attributes.texcoords = np.asarray(visual.uv, dtype=np.float64)
        attributes.face_texcoords = np.asarray(mesh.faces, dtype=np.int64)
    return attributes


def _split_attributes(mesh, attributes: Optional[Attributes]):
    """``(mesh without attributes, attributes or None)``: the attributes of a
    ``(vertices, faces, attributes)`` triple, of a ``trimesh.Trimesh``'s visuals, or the
    ``attributes`` keyword (which wins)."""
    if isinstance(mesh, (tuple, list)) and len(mesh) == 3:
        if attributes is None:
            attributes = mesh[2]
        mesh = (mesh[0], mesh[1])
    elif _is_trimesh(mesh) and attributes is None:
        attributes = _trimesh_attributes(mesh)
    if attributes is not None and not isinstance(attributes, Attributes):
        raise MeshError(f"attributes must be a holefill_rs.Attributes, got {type(attributes).__name__}")
    if attributes is not None and attributes.is_empty() and _is_trimesh(mesh):
        attributes = None
    return mesh, attributes


def _texture_split(vertices: np.ndarray, faces: np.ndarray, attributes: Attributes):
    """``(vertices, faces, uv, source)`` with a vertex per pair of vertex and texture coordinate
    (trimesh keeps texture coordinates per vertex): the pairs ordered by their texture
    coordinate, so a mesh whose coordinates were its vertices (a trimesh's) gets its
    vertices back in order; a corner without coordinates takes one of its vertex's, a new
    vertex without any gets NaN; ``source`` is the vertex each new one copies. Vertices no
    face uses are left out."""
    n = len(vertices)
    corners = np.asarray(attributes.face_texcoords, dtype=np.int64).copy()
    texcoords = np.asarray(attributes.texcoords, dtype=np.float64)
    missing = corners < 0
    if np.any(missing):
        any_of_vertex = np.full(n, -1, dtype=np.int64)
        have = ~missing
        any_of_vertex[faces[have][::-1]] = corners[have][::-1]
        corners[missing] = any_of_vertex[faces[missing]]
    rank = np.where(corners >= 0, corners, len(texcoords) + faces)
    unique, inverse = np.unique(rank * n + faces, return_inverse=True)
    vertex, coordinate = unique % n, unique // n
    uv = np.full((len(unique), 2), np.nan)
    known = coordinate < len(texcoords)
    uv[known] = texcoords[coordinate[known]]
    return vertices[vertex], inverse.reshape(faces.shape).astype(np.int64), uv, vertex


def _with_attributes(template, vertices: np.ndarray, faces: np.ndarray, attributes: Optional[Attributes]):
    """The result of a command in the form of its input ``template``: a ``trimesh.Trimesh``
    with the carried colours or texture coordinates (other values in its
    ``vertex_attributes`` and ``face_attributes``), a ``(vertices, faces, attributes)``
    triple when the input had attributes, else a ``(vertices, faces)`` pair."""
    if not _is_trimesh(template):
        return (vertices, faces) if attributes is None else (vertices, faces, attributes)
    if attributes is None:
        return like(template, vertices, faces)
    trimesh = _trimesh()
    vertex_values = dict(attributes.vertex)
    face_values = dict(attributes.face)
    options = {}
    if attributes.texcoords is not None:
        vertices, faces, uv, source = _texture_split(vertices, faces, attributes)
        vertex_values = {k: np.asarray(v)[source] for k, v in vertex_values.items()}
        options["visual"] = trimesh.visual.TextureVisuals(uv=uv, material=getattr(template.visual, "material", None))
    elif "color" in vertex_values:
        options["vertex_colors"] = vertex_values.pop("color")
    elif "color" in face_values:
        options["face_colors"] = face_values.pop("color")
    return trimesh.Trimesh(vertices=vertices, faces=faces, process=False, vertex_attributes=vertex_values,
                           face_attributes=face_values, **options)


def _merged(first: AttributeReport, then: AttributeReport) -> AttributeReport:
    """One report for two stages: what the first kept, what the second added, what both lost."""
    return AttributeReport(carried=first.carried, interpolated=then.interpolated, dropped=first.dropped + then.dropped)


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
    attributes: Optional[AttributeReport] = None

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


def clean(mesh: MeshLike, *, non_destructive: bool = False, attributes: Optional[Attributes] = None,
          **options: Any) -> Tuple[MeshLike, CleanReport]:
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

    Attributes (a ``(vertices, faces, attributes)`` triple, ``attributes=``, or a
    ``trimesh.Trimesh``'s colours or texture coordinates) follow the vertices and faces:
    each output vertex, face and corner keeps the values of the input one it comes from
    (see :mod:`holefill_rs.carry`); the report's ``attributes`` says what was kept.
    """
    mesh, attrs = _split_attributes(mesh, attributes)
    vertices, faces = as_arrays(mesh)
    preset = "non_destructive" if non_destructive else "default"
    if attrs is None or attrs.is_empty():
        v, f, report = _core.clean(vertices, faces, preset=preset, options=options)
        attr_report = None if attrs is None else AttributeReport()
        return _with_attributes(mesh, v, f, attrs), CleanReport(**report, attributes=attr_report)
    attrs.check(len(vertices), len(faces))
    v, f, report, vertex_map, face_map, flipped = _core.clean_maps(vertices, faces, preset=preset, options=options)
    attrs, attr_report = carry.after_clean(attrs, faces, f, vertex_map, face_map, flipped)
    return _with_attributes(mesh, v, f, attrs), CleanReport(**report, attributes=attr_report)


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
    ``crossing`` what the patch of a hole whose loop passes through the mesh may cross
    (``fill_pierced_loops``, the default)."""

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
    attributes: Optional[AttributeReport] = None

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
    fill_pierced_loops: bool = True,
    attributes: Optional[Attributes] = None,
    guide: str = "fairing",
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
    wall, an eye rim through the eyeball) cannot be closed without extending the
    intersection the input already has there. By default (``fill_pierced_loops=True``) it
    is filled, its patch crossing only the other parts that the loop passes through and the
    faces of its own part that it passes through; the hole's ``crossing`` says so. With
    ``fill_pierced_loops=False`` such holes are left open with that reason.

    Attributes (a ``(vertices, faces, attributes)`` triple, ``attributes=``, or a
    ``trimesh.Trimesh``'s colours or texture coordinates) come back with the result: the
    original vertices keep theirs bit for bit, new vertices get harmonically interpolated
    colours and scalars, normals from the new faces and texture coordinates inside the
    chart of their loop (see :mod:`holefill_rs.carry`); the report's ``attributes`` says
    what was carried, interpolated and dropped. A textured ``trimesh.Trimesh`` comes back
    with its vertices split along the texture seams again, as trimesh keeps them.

    ``guide="learned"`` (needs the ``learn`` extra) then moves each patch's new vertices to
    the surface the learned model (MU-GAN, :mod:`holefill_rs.learn`) completes for the
    points around the hole, keeping the faired positions of a patch that would intersect.
    """
    if method not in FILL_METHODS:
        raise MeshError(f"unknown fill method '{method}' (choose from {', '.join(FILL_METHODS)})")
    if fair not in FAIRINGS:
        raise MeshError(f"unknown fairing '{fair}' (choose from {', '.join(FAIRINGS)})")
    mesh, attrs = _split_attributes(mesh, attributes)
    vertices, faces = as_arrays(mesh)
    carrying = attrs is not None and not attrs.is_empty()
    if carrying:
        attrs.check(len(vertices), len(faces))
    v, f, raw = _core.fill_holes(
        vertices, faces, method=method, max_hole_edges=max_hole_edges, max_hole_diameter=max_hole_diameter,
        keep_borders=keep_borders, holes=None if holes is None else [int(i) for i in holes], threads=threads,
        fair=fair, refine=bool(refine), density=float(density), clean_first=bool(clean_first),
        fill_pierced_loops=bool(fill_pierced_loops),
    )
    data = json.loads(raw)
    if guide != "fairing":  # guide="learned": new vertices moved to the learned completion (torch)
        from .learn.guide import guide_by_completion
        v = guide_by_completion(v, f, data["input_vertices"], data["input_faces"], guide)
    data["holes"] = [HoleFill(**h) for h in data["holes"]]
    if data["clean"] is not None:
        data["clean"] = CleanReport(**data["clean"])
    if not carrying:
        data["attributes"] = None if attrs is None else AttributeReport()
        return _with_attributes(mesh, v, f, attrs), FillReport(**data)
    clean_attr_report = None
    if data["clean"] is not None and _changes_the_mesh(data["clean"]):
        # the fill's non-destructive cleaning once more, for its maps (it is deterministic)
        _, cleaned_faces, _, vertex_map, face_map, flipped = _core.clean_maps(vertices, faces, preset="non_destructive")
        if not np.array_equal(cleaned_faces, f[: len(cleaned_faces)]) or len(cleaned_faces) != data["input_faces"]:
            raise MeshError("internal error in holefill (please report): the fill's cleaning and its maps disagree")
        attrs, clean_attr_report = carry.after_clean(attrs, faces, cleaned_faces, vertex_map, face_map, flipped)
    attrs, attr_report = carry.after_fill(attrs, v, f, data["input_vertices"], data["input_faces"])
    data["attributes"] = attr_report if clean_attr_report is None else _merged(clean_attr_report, attr_report)
    return _with_attributes(mesh, v, f, attrs), FillReport(**data)


def _changes_the_mesh(report: CleanReport) -> bool:
    """Whether the cleaning of ``report`` changed any vertex or face."""
    return any((report.vertices_welded, report.degenerate_faces_removed, report.duplicate_faces_removed,
                report.faces_flipped, report.faces_removed_for_illegal_edges, report.faces_removed_non_orientable,
                report.faces_removed_small_components, report.vertices_added_by_split,
                report.unreferenced_vertices_removed))


@dataclass
class RepairReport:
    """Result of :func:`repair`. ``faces_removed`` faces of the cleaned input were removed
    (``faces_removed_intersecting`` that intersect another face, ``faces_removed_widening``
    to widen a hole the engine declined or left isolated, ``faces_removed_inside`` in
    ``pieces_removed_inside`` pieces left wholly inside another part), ``area_removed_share``
    of its area; ``rounds`` of removal and refilling ran and ``holes_filled`` holes were
    filled. ``left`` says what is still wrong and why (empty: closed, manifold, oriented,
    no self-intersection); ``stages`` has the seconds per stage. ``vertex_map[i]``
    (``face_map[j]``) is the input vertex (face) of output vertex ``i`` (face ``j``), or -1
    for one a patch added; ``attributes`` what became of the input's attributes."""

    input_vertices: int
    input_faces: int
    output_vertices: int
    output_faces: int
    intersecting_pairs: int
    faces_removed: int
    faces_removed_intersecting: int
    faces_removed_widening: int
    faces_removed_inside: int
    pieces_removed_inside: int
    area_removed_share: float
    rounds: int
    holes_filled: int
    holes_left: int
    intersections_left: int
    nonmanifold_left: int
    left: list
    stages: dict
    seconds: float
    clean: CleanReport
    vertex_map: np.ndarray
    face_map: np.ndarray
    attributes: Optional[AttributeReport] = None

    @property
    def is_clean(self) -> bool:
        """Whether nothing is left: closed, manifold, oriented, free of self-intersections."""
        return not self.left

    def to_dict(self) -> dict:
        """Plain JSON-ready dictionary (without the vertex map)."""
        d = {f.name: getattr(self, f.name) for f in fields(self) if f.name not in ("vertex_map", "face_map", "clean", "attributes")}
        d["clean"] = self.clean.to_dict()
        d["attributes"] = None if self.attributes is None else self.attributes.to_dict()
        return d


def repair(
    mesh: MeshLike, *, keep_borders: bool = False, max_rounds: int = 8, threads: Optional[int] = None,
    attributes: Optional[Attributes] = None,
) -> Tuple[MeshLike, RepairReport]:
    """Repairs ``mesh`` into a clean solid and returns ``(repaired, report)``: cleaned,
    filled, every self-intersecting face pair resolved by removing the faces involved (and
    pieces left wholly inside another part) and filling the holes that opens, again until
    the mesh is closed (but for the outer borders with ``keep_borders``), manifold,
    consistently oriented and has no self-intersection, or ``max_rounds`` rounds are done.
    Original vertices never move; every original face that takes no part in an
    intersection is kept, but for those the report counts.

    The output lists the vertices and faces that come from the input first, then the new
    ones. Attributes (as for :func:`fill_holes`) follow: the kept vertices, faces and
    corners keep theirs bit for bit, the new ones get values as a fill's patches do; the
    report's ``attributes`` says what was carried, interpolated and dropped."""
    if max_rounds < 0:
        raise MeshError(f"invalid option max_rounds: {max_rounds} is negative")
    mesh, attrs = _split_attributes(mesh, attributes)
    vertices, faces = as_arrays(mesh)
    if attrs is not None:
        attrs.check(len(vertices), len(faces))
    v, f, raw, vertex_map, face_map, flipped = _core.repair(vertices, faces, keep_borders=bool(keep_borders),
                                                            max_rounds=int(max_rounds), threads=threads)
    # originals first (in their order of the output), then what the patches added
    vertex_order = np.r_[np.flatnonzero(vertex_map >= 0), np.flatnonzero(vertex_map < 0)]
    face_order = np.r_[np.flatnonzero(face_map >= 0), np.flatnonzero(face_map < 0)]
    new_id = np.empty(len(v), dtype=np.int64)
    new_id[vertex_order] = np.arange(len(v))
    v, f = v[vertex_order], new_id[f[face_order]]
    vertex_map, face_map, flipped = vertex_map[vertex_order], face_map[face_order], flipped[face_order]
    data = json.loads(raw)
    data["clean"] = CleanReport(**data["clean"])
    n0, m0 = int(np.count_nonzero(vertex_map >= 0)), int(np.count_nonzero(face_map >= 0))
    data["attributes"] = None
    if attrs is not None:
        kept, kept_report = carry.after_clean(attrs, faces, f[:m0], vertex_map[:n0], face_map[:m0], flipped[:m0])
        attrs, added_report = carry.after_fill(kept, v, f, n0, m0)
        data["attributes"] = _merged(kept_report, added_report)
    return _with_attributes(mesh, v, f, attrs), RepairReport(**data, vertex_map=vertex_map, face_map=face_map)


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


def harmonic_interpolation(mesh: MeshLike, fixed: np.ndarray, values: np.ndarray) -> np.ndarray:
    """``values`` (``(n,)`` or ``(n, k)``) kept where the boolean ``fixed`` ``(n,)`` is true
    and, at the other vertices, the harmonic extension of the fixed ones over the faces:
    ``L u = 0`` with the cotangent Laplacian (Pinkall & Polthier 1993), its weights clamped
    positive as the fairing clamps them, so every value is a convex combination of fixed
    ones. One sparse Cholesky solve for all columns, over the faces around the free
    vertices only. How fill gives colours and scalars to new vertices. Returns float64 in
    the shape of ``values``; a free vertex without a path to a fixed one raises
    :class:`MeshError`."""
    vertices, faces = as_arrays(mesh)
    fixed = np.asarray(fixed)
    if fixed.shape != (len(vertices),) or fixed.dtype != np.bool_:
        raise MeshError(f"fixed must be a boolean array of shape ({len(vertices)},), got {fixed.dtype} {fixed.shape}")
    try:
        values = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise MeshError(f"values are not numeric: {exc}") from None
    if values.ndim not in (1, 2) or len(values) != len(vertices):
        raise MeshError(f"values must have shape ({len(vertices)},) or ({len(vertices)}, k), got {values.shape}")
    columns = np.ascontiguousarray(values.reshape(len(vertices), -1))
    return _core.harmonic_interpolation(vertices, faces, np.ascontiguousarray(fixed), columns).reshape(values.shape)


def mass_matrix(mesh: MeshLike) -> "scipy.sparse.csr_matrix":
    """The lumped mass matrix of ``mesh``: a diagonal ``(n, n)`` ``scipy.sparse.csr_matrix``
    holding each vertex's mixed Voronoi area (Meyer et al. 2002: Voronoi regions inside
    non-obtuse triangles, half/quarter splits of obtuse ones). Its entries sum to the
    surface area."""
    sparse = _scipy_sparse()
    vertices, faces = as_arrays(mesh)
    areas = _core.voronoi_areas(vertices, faces)
    return sparse.diags(areas, format="csr")

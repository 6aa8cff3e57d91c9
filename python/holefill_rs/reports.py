"""The reports of holefill's functions as dataclasses: what :func:`~holefill_rs.detect_holes`,
:func:`~holefill_rs.clean`, :func:`~holefill_rs.fill_holes` and :func:`~holefill_rs.repair`
return beside their meshes. Each is built from the core's report and has ``to_dict()``, the
JSON the CLI's ``--report`` writes."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields
from typing import Optional

import numpy as np

from .carry import AttributeReport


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
        """Plain JSON-ready dictionary: the core's ``holes`` and ``nonmanifold`` as it returned
        them (vertex ids as ints), with the mesh's ``vertices``, ``faces`` and ``hole_count``;
        what ``holefill holes --json`` prints beside ``input``."""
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
        """Plain JSON-ready dictionary: the core's clean report field for field, with
        ``attributes`` (what :mod:`holefill_rs.carry` did, or ``None``); the ``clean`` of
        ``holefill clean --report``."""
        return asdict(self)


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
    (``fill_pierced_loops``, the default). ``detail`` is the report of the detail recovery
    (``fill_holes(detail=True)``; see :func:`holefill_rs.detail.recover_detail`)."""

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
    detail: Optional[dict] = None

    def to_dict(self) -> dict:
        """Plain JSON-ready dictionary: the core's report of this hole, field for field."""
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
        """Plain JSON-ready dictionary: the core's fill report (JSON) field for field, with
        ``attributes`` (what :mod:`holefill_rs.carry` did, or ``None``) here and in ``clean``;
        what ``holefill fill --report`` writes beside ``input`` and ``output``."""
        d = asdict(self)
        d["holes"] = [h.to_dict() for h in self.holes]
        return d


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
        """Plain JSON-ready dictionary: the core's repair report (JSON) field for field, with
        ``attributes`` here and in ``clean``, without ``vertex_map`` and ``face_map``; what
        ``holefill repair --report`` writes beside ``input`` and ``output``."""
        d = {f.name: getattr(self, f.name) for f in fields(self) if f.name not in ("vertex_map", "face_map", "clean", "attributes")}
        d["clean"] = self.clean.to_dict()
        d["attributes"] = None if self.attributes is None else self.attributes.to_dict()
        return d

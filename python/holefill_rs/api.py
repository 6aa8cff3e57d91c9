"""The Python face of holefill: every function takes a ``trimesh.Trimesh`` or a
``(vertices, faces)`` pair and returns a mesh of the same kind."""

from __future__ import annotations

import json
from typing import Any, Optional, Sequence, Tuple

import numpy as np

from . import _core, carry
from .arrays import ArrayMesh, MeshLike, _is_trimesh, _trimesh, as_arrays, like  # noqa: F401 (re-exported)
from .attributes import Attributes
from .carry import AttributeReport
from .errors import MeshError
from .operators import harmonic_interpolation, laplacian, mass_matrix  # noqa: F401 (re-exported)
from .reports import (  # noqa: F401 (re-exported)
    CleanReport, FillReport, Hole, HoleFill, HoleReport, NonManifoldSummary, RepairReport,
)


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
    detail: bool = False,
    eta: Sequence[float] = (1.0, 1.0, 1.0),
    detail_radius: Optional[float] = None,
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

    With ``detail`` the filled (refined, faired) patches then get the surface detail of the
    most similar parts of the mesh (:func:`holefill_rs.detail.recover_detail`: EMD of the
    mean curvature, HKS patch matching; ``eta`` weights the IMFs, ``detail_radius`` sets
    the patch radius); each filled hole's ``detail`` reports it.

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
    data = _report_data(raw)
    if guide != "fairing":  # guide="learned": new vertices moved to the learned completion (torch)
        from .learn.guide import guide_by_completion
        v = guide_by_completion(v, f, data["input_vertices"], data["input_faces"], guide)
    if detail:
        v = _recover_detail(v, f, data, eta, detail_radius)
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


def _report_data(raw: str) -> dict:
    """The core's fill report (JSON) as the fields of :class:`FillReport`: the holes as
    :class:`HoleFill`, the cleaning as :class:`CleanReport`."""
    data = json.loads(raw)
    data["holes"] = [HoleFill(**h) for h in data["holes"]]
    if data["clean"] is not None:
        data["clean"] = CleanReport(**data["clean"])
    return data


def _recover_detail(v: np.ndarray, f: np.ndarray, data: dict, eta, detail_radius) -> np.ndarray:
    """The filled vertices with detail recovered, each filled hole's ``detail`` set."""
    from .detail import recover_detail

    (detailed, _), reports = recover_detail((v, f), FillReport(**data), eta=eta, radius=detail_radius)
    by_hole = {r["hole"]: r for r in reports}
    for h in data["holes"]:
        if h.status == "filled":
            h.detail = by_hole.get(h.index, {"status": "kept_smooth", "reason": "no new vertices to carry detail"})
    return detailed


def _changes_the_mesh(report: CleanReport) -> bool:
    """Whether the cleaning of ``report`` changed any vertex or face."""
    return any((report.vertices_welded, report.degenerate_faces_removed, report.duplicate_faces_removed,
                report.faces_flipped, report.faces_removed_for_illegal_edges, report.faces_removed_non_orientable,
                report.faces_removed_small_components, report.vertices_added_by_split,
                report.unreferenced_vertices_removed))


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



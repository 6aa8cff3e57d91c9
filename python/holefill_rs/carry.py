"""Attributes through the commands: what a mesh carries (an :class:`Attributes`) follows its
vertices and faces through ``clean`` (which welds, removes, flips and splits) and covers the
patches that ``fill`` appends.

Original vertices and faces keep their values bit for bit. New vertices get:

- colours and other numeric values: the harmonic extension of the values around the hole
  (``_core.harmonic_interpolation``: the clamped cotangent Laplacian, so every new value is
  a convex combination of the loop's and stays in their range), cast back to the input's
  dtype (integers rounded and clipped);
- normals: the area-weighted normals of the new geometry;
- texture coordinates, per vertex (``vertex["uv"]``) or per corner (``texcoords`` with
  ``face_texcoords``): the harmonic extension of the loop's, when the loop lies in one
  chart (at every loop vertex the faces beside the loop agree on its coordinates);
  otherwise none (NaN per vertex, -1 per corner) and an entry in the report.

New faces get the mean of the values of the faces along their loop.

A command chains the stages it runs: :func:`after_clean` with the maps of
``_core.clean_maps``, then :func:`after_fill` with the counts of the mesh it filled
(``api.fill_holes`` does both; a repair that cleans, fills and refills does the same).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import List, Tuple

import numpy as np

from . import _core
from .attributes import Attributes

UV = "uv"
NORMAL = "normal"


@dataclass
class AttributeReport:
    """What happened to the attributes: ``carried`` names what the original vertices,
    faces and corners kept, ``interpolated`` what the new ones got and how, ``dropped``
    what could not be given or kept, with the reason."""

    carried: List[str] = field(default_factory=list)
    interpolated: List[str] = field(default_factory=list)
    dropped: List[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        """Plain JSON-ready dictionary."""
        return asdict(self)


def _names(attributes: Attributes) -> List[str]:
    names = [f"vertex {k}" for k in attributes.vertex] + [f"face {k}" for k in attributes.face]
    if attributes.texcoords is not None:
        names.append("corner texcoords")
    return names


def _corner_order(flipped: np.ndarray) -> np.ndarray:
    """For each output face, the input face's corners in the output's order."""
    return np.where(np.asarray(flipped, dtype=bool)[:, None], [0, 2, 1], [0, 1, 2])


def _rows_differ(values: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Whether rows ``a`` and ``b`` of ``values`` differ, bit for bit."""
    flat = np.ascontiguousarray(values).reshape(len(values), -1)
    raw = flat.view(np.uint8).reshape(len(values), -1)
    return np.any(raw[a] != raw[b], axis=1)


def after_clean(attributes: Attributes, faces_in: np.ndarray, faces_out: np.ndarray, vertex_map: np.ndarray,
                face_map: np.ndarray, flipped: np.ndarray) -> Tuple[Attributes, AttributeReport]:
    """The attributes of a cleaned mesh from its input's, by the maps of
    ``_core.clean_maps``: each vertex takes its input vertex's values, each face its input
    face's, each corner its input corner's. Where welding joined vertices whose values
    differ, the kept vertex's values are used (reported), except texture coordinates
    per vertex, which move to per-corner ones so that no seam is lost."""
    report = AttributeReport()
    order = _corner_order(flipped)
    # for every output corner, the input vertex it was
    corner_source = np.take_along_axis(faces_in[face_map], order, axis=1)
    out = Attributes(source_names=dict(attributes.source_names))
    # only corners whose input vertex was welded onto another can disagree with it
    source, kept_vertex = corner_source.ravel(), vertex_map[faces_out.ravel()]
    moved = np.flatnonzero(source != kept_vertex)
    for name, values in attributes.vertex.items():
        values = np.asarray(values)
        kept = values[vertex_map]
        differ = moved[_rows_differ(values, source[moved], kept_vertex[moved])]
        joined = len(np.unique(faces_out.ravel()[differ]))
        if joined and name == UV and attributes.texcoords is None:
            out.texcoords = np.asarray(values, dtype=np.float64)
            out.face_texcoords = corner_source.astype(np.int64)
            report.carried.append("vertex uv (as per-corner texcoords: welding joined vertices on a seam)")
            continue
        out.vertex[name] = kept
        report.carried.append(f"vertex {name}")
        if joined:
            report.dropped.append(f"vertex {name}: {joined} welded vertex(es) had different values; "
                                  "the kept vertex's are used")
    for name, values in attributes.face.items():
        out.face[name] = np.asarray(values)[face_map]
        report.carried.append(f"face {name}")
    if attributes.texcoords is not None:
        out.texcoords = attributes.texcoords
        out.face_texcoords = np.take_along_axis(np.asarray(attributes.face_texcoords)[face_map], order, axis=1)
        report.carried.append("corner texcoords")
    return out, report


def _cast(values: np.ndarray, dtype: np.dtype) -> np.ndarray:
    """Float values in ``dtype``: integers rounded and clipped to its range."""
    dtype = np.dtype(dtype)
    if dtype.kind in "iu":
        info = np.iinfo(dtype)
        return np.clip(np.rint(values), info.min, info.max).astype(dtype)
    if dtype.kind == "b":
        return values >= 0.5
    return values.astype(dtype)


def _empty_rows(values: np.ndarray, count: int) -> np.ndarray:
    """``count`` rows shaped like ``values``'s, NaN where the dtype has it, else zero."""
    rows = np.zeros((count,) + values.shape[1:], dtype=values.dtype)
    if values.dtype.kind in "fc":
        rows[...] = np.nan
    return rows


class _Patches:
    """The patches of a filled mesh (``_core.patch_borders``) and, per patch and loop
    vertex, the original corners beside its loop."""

    def __init__(self, vertices, faces, n0: int, m0: int):
        self.vertices, self.faces, self.n0, self.m0 = vertices, faces, n0, m0
        self.face_patch, border = _core.patch_borders(vertices, faces, n0, m0)
        self.count = int(self.face_patch.max()) + 1 if len(self.face_patch) else 0
        self.patch, self.vertex, self.corner = border.T if len(border) else np.zeros((3, 0), dtype=np.int64)
        # one row per (patch, loop vertex): the first of its border rows
        key = self.patch * len(vertices) + self.vertex
        self.keys, self.first = np.unique(key, return_index=True)

    def chart_coordinates(self, corner_uv: np.ndarray):
        """``(ok, uv)``: whether each patch's loop lies in one chart, given the texture
        coordinates of each border corner (NaN where a corner has none), and the loop
        vertices' coordinates in it (one row per ``self.keys``)."""
        ok = np.ones(self.count, dtype=bool)
        finite = np.all(np.isfinite(corner_uv), axis=1)
        ok[self.patch[~finite]] = False
        group = np.searchsorted(self.keys, self.patch * len(self.vertices) + self.vertex)
        uv = corner_uv[self.first]
        differs = np.any(corner_uv != uv[group], axis=1) & finite
        ok[self.patch[differs]] = False
        return ok, uv

    def interpolate_in_charts(self, ok: np.ndarray, loop_uv: np.ndarray) -> np.ndarray:
        """Texture coordinates of the new vertices ``(n - n0, 2)``: the harmonic extension of
        the loop's inside the patches that ``ok`` marks (each patch with its own copy of its
        loop vertices, which may lie in other charts for other patches), NaN elsewhere."""
        n = len(self.vertices)
        out = np.full((n - self.n0, 2), np.nan)
        selected = ok[self.face_patch]
        if not np.any(selected):
            return out
        tris = self.faces[self.m0:][selected]
        owner = np.broadcast_to(self.face_patch[selected][:, None], tris.shape)
        key = np.where(tris < self.n0, (owner + 1) * n + tris, tris)
        unique, local = np.unique(key, return_inverse=True)
        local = local.reshape(tris.shape)
        fixed = unique >= n
        values = np.zeros((len(unique), 2))
        values[fixed] = loop_uv[np.searchsorted(self.keys, unique[fixed] - n)]
        solved = _core.harmonic_interpolation(self.vertices[unique % n], local, fixed, values)
        out[unique[~fixed] - self.n0] = solved[~fixed]
        return out


def after_fill(attributes: Attributes, vertices: np.ndarray, faces: np.ndarray, n0: int,
               m0: int) -> Tuple[Attributes, AttributeReport]:
    """The attributes of a filled mesh whose first ``n0`` vertices and ``m0`` faces are the
    original ones (with ``attributes``), the rest its patches (see the module)."""
    report = AttributeReport(carried=_names(attributes))
    new_v, new_f = len(vertices) - n0, len(faces) - m0
    out = Attributes(source_names=dict(attributes.source_names))
    if new_v == 0 and new_f == 0:
        out.vertex, out.face = dict(attributes.vertex), dict(attributes.face)
        out.texcoords, out.face_texcoords = attributes.texcoords, attributes.face_texcoords
        return out, report
    patches = _Patches(vertices, faces, n0, m0)
    fixed = np.arange(len(vertices)) < n0
    loop_vertices = np.unique(faces[m0:][faces[m0:] < n0])

    # numeric vertex values: one harmonic solve for all channels
    numeric = {k: v for k, v in attributes.vertex.items()
               if k not in (UV, NORMAL) and np.asarray(v).dtype.kind in "biuf"}
    usable = {}
    for name, values in numeric.items():
        columns = np.asarray(values, dtype=np.float64).reshape(n0, -1)
        if np.all(np.isfinite(columns[loop_vertices])):
            usable[name] = columns
        else:
            report.dropped.append(f"vertex {name}: a loop vertex has a non-finite value; new vertices get NaN")
    solved = {}
    if usable and new_v:
        stacked = np.zeros((len(vertices), sum(c.shape[1] for c in usable.values())))
        stacked[:n0] = np.hstack(list(usable.values()))
        result = _core.harmonic_interpolation(vertices, faces, fixed, stacked)[n0:]
        start = 0
        for name, columns in usable.items():
            solved[name] = result[:, start:start + columns.shape[1]]
            start += columns.shape[1]
    for name, values in attributes.vertex.items():
        values = np.asarray(values)
        if name in solved:
            rows = _cast(solved[name], values.dtype).reshape((new_v,) + values.shape[1:])
            report.interpolated.append(f"vertex {name} (harmonic)")
        elif name == NORMAL:
            normals = _core.vertex_normals(vertices, faces)[n0:]
            rows = _cast(normals, values.dtype).reshape((new_v,) + values.shape[1:])
            report.interpolated.append(f"vertex {name} (area-weighted, from the new faces)")
        elif name == UV:
            uv = np.asarray(values, dtype=np.float64)
            ok, loop_uv = patches.chart_coordinates(uv[patches.vertex])
            rows = _cast(patches.interpolate_in_charts(ok, loop_uv), values.dtype)
            _report_charts(report, "vertex uv", ok, "new vertices get NaN")
        else:
            rows = _empty_rows(values, new_v)
            if name not in numeric:
                report.dropped.append(f"vertex {name}: {values.dtype} values cannot be interpolated; "
                                      "new vertices get zeros")
        out.vertex[name] = np.concatenate([values, rows]) if new_v else values

    # faces: the mean of the faces along each loop
    for name, values in attributes.face.items():
        values = np.asarray(values)
        if values.dtype.kind not in "biuf" or patches.count == 0:
            out.face[name] = np.concatenate([values, _empty_rows(values, new_f)])
            report.dropped.append(f"face {name}: no value for the new faces")
            continue
        columns = values.astype(np.float64).reshape(m0, -1)
        sums = np.zeros((patches.count, columns.shape[1]))
        np.add.at(sums, patches.patch, columns[patches.corner // 3])
        counts = np.bincount(patches.patch, minlength=patches.count)[:, None]
        with np.errstate(invalid="ignore", divide="ignore"):
            mean = sums / counts
        rows = _cast(mean[patches.face_patch], values.dtype).reshape((new_f,) + values.shape[1:])
        out.face[name] = np.concatenate([values, rows])
        report.interpolated.append(f"face {name} (mean of the faces along the loop)")

    # texture coordinates per corner
    if attributes.texcoords is not None:
        texcoords = np.asarray(attributes.texcoords, dtype=np.float64)
        corners = np.asarray(attributes.face_texcoords, dtype=np.int64)
        source = corners.ravel()[patches.corner]
        corner_uv = np.where((source >= 0)[:, None], texcoords[np.maximum(source, 0)], np.nan)
        ok, loop_uv = patches.chart_coordinates(corner_uv)
        new_uv = patches.interpolate_in_charts(ok, loop_uv)
        # new vertices of patches in one chart get a texture coordinate each, appended
        has_uv = np.all(np.isfinite(new_uv), axis=1)
        index_of_new = np.full(new_v, -1, dtype=np.int64)
        index_of_new[has_uv] = len(texcoords) + np.arange(int(has_uv.sum()))
        patch_faces = faces[m0:]
        owner = np.broadcast_to(patches.face_patch[:, None], patch_faces.shape)
        loop_index = source[patches.first]
        at_loop = patch_faces < n0
        found = np.searchsorted(patches.keys, owner * len(vertices) + patch_faces)
        found = np.minimum(found, max(len(patches.keys) - 1, 0))
        new_corners = np.where(at_loop, loop_index[found] if len(loop_index) else -1,
                               index_of_new[np.maximum(patch_faces - n0, 0)])
        new_corners[~ok[patches.face_patch]] = -1
        out.texcoords = np.concatenate([texcoords, new_uv[has_uv]])
        out.face_texcoords = np.concatenate([corners, new_corners])
        _report_charts(report, "corner texcoords", ok, "their new corners have none (-1)")
    return out, report


def _report_charts(report: AttributeReport, name: str, ok: np.ndarray, otherwise: str) -> None:
    crossing = int(np.count_nonzero(~ok))
    if np.any(ok):
        report.interpolated.append(f"{name} (harmonic inside the chart, {int(np.count_nonzero(ok))} patch(es))")
    if crossing:
        report.dropped.append(f"{name}: {crossing} patch(es) whose loop crosses a texture seam or has corners "
                              f"without coordinates: {otherwise}")

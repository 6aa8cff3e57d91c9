"""The whole planar workflow (:func:`mesh_from_image`, :func:`mesh_from_points`) and its
result (:class:`PlanarResult`: the mesh, the steps' counts and times, the report).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field, fields
from typing import Dict, List, Optional

import numpy as np

from ..errors import MeshError
from .geometry import distance_to_segments, points_in_polygon, polygon_area
from .image import interior_control_points, read_image, trace_boundary, user_to_xy
from .mesh import HoleFill, HoleRegion, fill_holes, find_holes, remove_duplicates, triangulate
from .options import PlanarOptions, as_points, make_options


@dataclass
class PlanarResult:
    """The outcome of :func:`mesh_from_image` or :func:`mesh_from_points`.

    ``points``/``triangles`` are the final mesh (unreferenced points removed);
    ``new_triangles`` flags the triangles the fills created; ``boundary`` indexes the
    boundary polygon in ``points``; ``before_points``/``before_triangles`` are the
    triangulation before filling and ``holes`` its hole regions (indices into it).
    """

    points: np.ndarray
    triangles: np.ndarray
    new_triangles: np.ndarray
    boundary: np.ndarray
    before_points: np.ndarray
    before_triangles: np.ndarray
    holes: List[HoleRegion]
    fills: List[HoleFill]
    options: PlanarOptions
    counts: Dict[str, int] = field(default_factory=dict)
    times: Dict[str, float] = field(default_factory=dict)
    image: Optional[np.ndarray] = None
    source: str = ""

    @property
    def vertices(self) -> np.ndarray:
        """The mesh's vertices at z = 0 (``float64 (n, 3)``)."""
        return np.c_[self.points, np.zeros(len(self.points))]

    def save_mesh(self, path) -> None:
        """Writes the mesh (z = 0) with :func:`holefill_rs.io.save_mesh`."""
        from ..io import save_mesh

        save_mesh(path, self.vertices, self.triangles)

    def table(self) -> dict:
        """The row of the paper's Table 3: vertices and triangles before and after the
        fill, and the time of the fill (seconds)."""
        return {
            "vertices_before": int(len(self.before_points)),
            "triangles_before": int(len(self.before_triangles)),
            "vertices_after": int(len(self.points)),
            "triangles_after": int(len(self.triangles)),
            "fill_time_s": float(sum(f.time_s for f in self.fills)),
        }

    def report(self) -> dict:
        """A JSON-ready report of every step."""
        opts = {f.name: getattr(self.options, f.name) for f in fields(self.options)}
        if opts.get("hole_region") is not None:
            opts["hole_region"] = np.asarray(opts["hole_region"], dtype=float).tolist()
        return {
            "source": self.source,
            "method": self.options.method,
            "options": opts,
            "counts": dict(self.counts),
            "table": self.table(),
            "holes": [f.to_dict() for f in self.fills],
            "filled": sum(f.status == "filled" for f in self.fills),
            "left_open": sum(f.status != "filled" for f in self.fills),
            "times_s": dict(self.times),
        }


def mesh_from_points(points, boundary, options: Optional[PlanarOptions] = None, **overrides) -> PlanarResult:
    """Steps 2–5 on given points: ``boundary`` is either an index array into ``points``
    (the boundary polygon, in order) or a ``(m, 2)`` polygon whose points are put first.

    Coordinates are taken as they are (no y flip); ``hole_region`` is in the same
    coordinates.
    """
    opts = make_options(options, overrides)
    pts = as_points(points, "points")
    b = np.asarray(boundary)
    if b.ndim == 2 and b.shape[1] == 2 and np.issubdtype(b.dtype, np.floating):
        poly = as_points(b, "boundary")
        pts = np.concatenate([poly, pts])
        bidx = np.arange(len(poly))
    else:
        bidx = b.astype(np.int64).ravel()
        if len(bidx) and (bidx.min() < 0 or bidx.max() >= len(pts)):
            raise MeshError("boundary index out of range")
    return _run(pts, bidx, opts, times={}, counts={}, image=None, source="points", region_xy=opts.hole_region)


def _run(pts: np.ndarray, bidx: np.ndarray, opts: PlanarOptions, *, times, counts, image, source,
         region_xy) -> PlanarResult:
    t0 = time.perf_counter()
    if len(bidx) < 3:
        raise MeshError(f"the boundary needs at least 3 points, got {len(bidx)}")
    # the boundary first, so that duplicates keep the boundary's points
    order = np.r_[bidx, np.setdiff1d(np.arange(len(pts)), bidx)]
    pts = pts[order]
    nb = len(bidx)
    counts["control_points_before"] = int(len(pts))
    kept, mapping = remove_duplicates(pts, opts.duplicate_tolerance)
    boundary = mapping[:nb]
    boundary = boundary[np.r_[True, boundary[1:] != boundary[:-1]]]
    if len(boundary) > 1 and boundary[0] == boundary[-1]:
        boundary = boundary[:-1]
    pts = pts[kept]
    counts["duplicates_removed"] = int(counts["control_points_before"] - len(pts))
    if len(np.unique(boundary)) != len(boundary):
        raise MeshError("the boundary touches itself after removing near-identical points "
                        "(lower the duplicate tolerance or raise the spacing)")
    if len(boundary) < 3:
        raise MeshError("the boundary has fewer than 3 distinct points")
    poly = pts[boundary]
    if polygon_area(poly) < 0:
        boundary = boundary[::-1].copy()
        poly = poly[::-1]
    # interior points: inside the polygon and not on (or near-identical to) a boundary edge
    others = np.setdiff1d(np.arange(len(pts)), boundary)
    ok = points_in_polygon(pts[others], poly)
    near_edge = distance_to_segments(pts[others], poly, np.roll(poly, -1, axis=0)) <= max(opts.duplicate_tolerance, 1e-9)
    counts["points_outside_removed"] = int((~ok).sum())
    counts["near_boundary_removed"] = int((ok & near_edge).sum())
    counts["duplicates_removed"] += counts["near_boundary_removed"]
    inner = others[ok & ~near_edge]
    keep_ids = np.r_[boundary, inner]
    pts = pts[keep_ids]
    boundary = np.arange(len(boundary))
    counts["control_points_after"] = int(len(pts))
    counts["boundary_points"] = int(len(boundary))
    times["points_s"] = time.perf_counter() - t0
    t1 = time.perf_counter()
    triangles = triangulate(pts, boundary, opts.constraint)
    if len(triangles) == 0:
        raise MeshError("the triangulation has no triangle inside the boundary")
    times["triangulation_s"] = time.perf_counter() - t1
    t2 = time.perf_counter()
    holes = find_holes(pts, triangles, opts.hole_rule, factor=opts.hole_factor,
                       largest_fraction=opts.largest_fraction, region=region_xy,
                       min_loop_vertices=opts.min_loop_vertices)
    times["holes_s"] = time.perf_counter() - t2
    t3 = time.perf_counter()
    out_p, out_t, new, fills = fill_holes(pts, triangles, holes, method=opts.method, edge_length=opts.edge_length)
    times["fill_s"] = time.perf_counter() - t3
    # drop points no triangle uses any more (inside absorbed pockets)
    used = np.zeros(len(out_p), dtype=bool)
    used[out_t.ravel()] = True
    used[boundary] = True
    remap = np.cumsum(used) - 1
    counts["points_dropped_in_holes"] = int((~used).sum())
    result = PlanarResult(points=out_p[used], triangles=remap[out_t], new_triangles=new, boundary=remap[boundary],
                          before_points=pts, before_triangles=triangles, holes=list(holes), fills=fills,
                          options=opts, counts=counts, times=times, image=image, source=source)
    times["total_s"] = time.perf_counter() - t0 + times.get("boundary_s", 0.0)
    return result


def mesh_from_image(image, options: Optional[PlanarOptions] = None, *, control_points=None, boundary_points=None,
                    **overrides) -> PlanarResult:
    """The whole workflow on an image (a path or an array): boundary, control points,
    triangulation, holes, fills. ``control_points`` and ``boundary_points`` are the user's
    ``(column, row)`` pixel positions, merged into the control points and the boundary.
    Options as in :class:`PlanarOptions` (or as keyword arguments)."""
    opts = make_options(options, overrides)
    start = time.perf_counter()
    gray = read_image(image)
    height, width = gray.shape
    boundary = trace_boundary(gray, opts, boundary_points=boundary_points)
    spacing = opts.spacing if opts.spacing is not None else max(3.0, max(height, width) / 40.0)
    interior = interior_control_points(gray, boundary, spacing, opts) if opts.interior_points else np.zeros((0, 2))
    user = user_to_xy(control_points, height, "control_points") if control_points is not None else np.zeros((0, 2))
    times = {"boundary_s": time.perf_counter() - start}
    counts = {
        "image_width": int(width),
        "image_height": int(height),
        "scanline_points": boundary.scanline_points,
        "boundary_outliers_removed": boundary.outliers_removed,
        "boundary_user_points": boundary.user_points,
        "interior_points": int(len(interior)),
        "user_points": int(len(user)),
    }
    pts = np.concatenate([boundary.polygon, interior, user])
    region = user_to_xy(opts.hole_region, height, "hole_region") if opts.hole_region is not None else None
    source = os.fspath(image) if isinstance(image, (str, os.PathLike)) else "array"
    return _run(pts, np.arange(len(boundary.polygon)), opts, times=times, counts=counts, image=gray,
                source=source, region_xy=region)

"""The planar workflow of the advancing-front paper: an object seen from one view, from
its image to a triangle mesh with its holes filled.

The steps follow N. Awang, R. W. Rahmat, P. S. Sulaiman, A. Jaafar, S. B. Ng, *Filling
simple holes of triangular mesh by using Enhanced Advancing Front Mesh (EAFM) method*,
International Journal of Engineering & Technology 7 (2.15) (2018) 81–85, with the advancing
front of W. Zhao, S. Gao, H. Lin, *A robust hole-filling algorithm for triangular mesh*,
The Visual Computer 23 (2007) 987–997:

1. **Boundary** (:func:`trace_boundary`): Canny edges with a double threshold
   (``skimage.feature.canny``), or an Otsu binarisation (``skimage.filters.threshold_otsu``)
   for features the edges miss, or both; the outer boundary by the *scanline step* (the
   first and last edge pixel of every row and every column), ordered into a closed polygon
   along the outline of the region the scanlines enclose; points that stick out of the
   polygon by more than a tunable distance removed as outliers (as are edge pixels away
   from the object's main outline); the polygon thinned to a spacing, keeping its corners;
   points the user supplies merged in.
2. **Control points** (:func:`remove_duplicates`): the boundary, the edge pixels inside the
   object (one per grid cell) and the user's points; identical and near-identical points are
   removed first (the paper's 312 → 303), with the counts before and after in the report.
3. **Triangulation** (:func:`triangulate`): the Delaunay triangulation of all points
   (spade, in the Rust core), constrained by the boundary — as constraint edges, or by the
   paper's rule of deleting the triangles whose centroid lies outside the boundary polygon.
4. **Holes** (:func:`find_holes`): triangles whose area is an outlier — the largest (as
   the paper does), larger than ``k`` times the median, or inside a region the user gives —
   merged into edge-connected regions (with the pockets they enclose) whose borders are
   loops.
5. **Filling** (:func:`fill_holes`): each region's triangles are replaced by the fill of
   its loop by the advancing front — AFM's 75°/135° rules and ¼ merge threshold, with
   EAFM's corner rule for ``method="eafm"`` — run by the Rust core
   (``holefill_rs._core.advancing_front_planar``, the same rules as the 3-D engine); the
   report counts vertices and triangles before and after and the time, like the paper's
   Table 3. A fill covers its loop exactly, both fronts closing, and never reaches beyond
   it: a corner of the object whose control points are missing (the loop takes the chord
   across it) stays open with either method, since the corner rule only chooses points on
   or inside the front; give the corner as a boundary point to keep it.
6. **Outputs**: the mesh at z = 0 (:meth:`PlanarResult.save_mesh`, PLY/OBJ/STL/OFF), a
   figure like the paper's (:func:`save_figure`: points, boundary, holes coloured, new
   triangles) and a JSON report (:meth:`PlanarResult.report`).

Coordinates are pixels with the y axis pointing up: a pixel at row ``r`` and column ``c``
of an image of height ``H`` is the point ``(c, H - 1 - r)``, so that the mesh is upright
and counter-clockwise seen from +z. Points the user gives (``control_points``,
``boundary_points``, ``hole_region``) are ``(column, row)`` pixel positions, as an image
viewer shows them.

>>> from holefill_rs import planar                                   # doctest: +SKIP
>>> result = planar.mesh_from_image("can.png", method="eafm")        # doctest: +SKIP
>>> result.save_mesh("can.ply"); planar.save_figure(result, "can_fig.png")  # doctest: +SKIP
>>> result.report()["table"]                                         # doctest: +SKIP

Every failure a user can cause (a missing, empty or unreadable image, an image without an
object, a bad option) raises :class:`holefill_rs.MeshError` with a one-line message.

The modules: ``options`` (:class:`PlanarOptions`), ``geometry`` (plane helpers), ``image``
(steps 1 and 2 on the image), ``mesh`` (steps 2 to 5 on points), ``workflow`` (the whole
run and its result) and ``figure`` (step 6); every public name is importable from here.
"""

from __future__ import annotations

from .figure import save_figure
from .geometry import distance_to_segments, points_in_polygon, polygon_area, triangle_areas
from .image import (
    Boundary,
    edge_map,
    interior_control_points,
    read_image,
    scanline_points,
    threshold_mask,
    trace_boundary,
)
from .mesh import HoleFill, HoleRegion, default_edge_length, fill_holes, find_holes, remove_duplicates, triangulate
from .options import BOUNDARY_SOURCES, CONSTRAINT_RULES, HOLE_RULES, METHODS, PlanarOptions
from .workflow import PlanarResult, mesh_from_image, mesh_from_points

__all__ = [
    "PlanarOptions",
    "Boundary",
    "HoleRegion",
    "PlanarResult",
    "read_image",
    "edge_map",
    "threshold_mask",
    "scanline_points",
    "trace_boundary",
    "remove_duplicates",
    "triangulate",
    "find_holes",
    "fill_holes",
    "mesh_from_points",
    "mesh_from_image",
    "save_figure",
    "BOUNDARY_SOURCES",
    "CONSTRAINT_RULES",
    "HOLE_RULES",
    "METHODS",
    "HoleFill",
    "default_edge_length",
    "interior_control_points",
    "polygon_area",
    "triangle_areas",
    "points_in_polygon",
    "distance_to_segments",
]

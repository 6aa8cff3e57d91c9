"""Steps 2 to 5 of the planar workflow, on points: duplicates removed, the constrained
Delaunay triangulation, the holes (triangles of outlying area merged into regions) and
their filling by the advancing front of the Rust core (see :mod:`holefill_rs.planar`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, fields
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from .. import _core
from ..errors import MeshError
from .geometry import points_in_polygon, polygon_area, triangle_areas
from .options import CONSTRAINT_RULES, HOLE_RULES, METHODS, as_points


def remove_duplicates(points: np.ndarray, tolerance: float) -> Tuple[np.ndarray, np.ndarray]:
    """Removes identical and near-identical points (step 2).

    A point within ``tolerance`` of an earlier kept point is removed (``tolerance = 0``:
    identical points only); earlier points win, so put the points that matter most (the
    boundary) first. Returns ``(kept indices, map)``: ``map[i]`` is the index, among the
    kept points, of the point that ``points[i]`` became.
    """
    points = np.asarray(points, dtype=np.float64)
    n = len(points)
    if n == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    owner = np.arange(n)
    if tolerance > 0:
        from scipy.spatial import cKDTree

        tree = cKDTree(points)
        pairs = tree.query_pairs(tolerance, output_type="ndarray")
        neighbours: Dict[int, List[int]] = {}
        for i, j in pairs:
            neighbours.setdefault(int(max(i, j)), []).append(int(min(i, j)))
        kept_flag = np.zeros(n, dtype=bool)
        for i in range(n):
            near = [k for k in neighbours.get(i, ()) if kept_flag[k]]
            if near:
                owner[i] = min(near, key=lambda k: (np.sum((points[k] - points[i]) ** 2), k))
            else:
                kept_flag[i] = True
    else:
        _, first, inverse = np.unique(points, axis=0, return_index=True, return_inverse=True)
        owner = first[inverse.ravel()]
    kept = np.flatnonzero(owner == np.arange(n))
    index = np.full(n, -1, dtype=np.int64)
    index[kept] = np.arange(len(kept))
    return kept, index[owner]


# ---------------------------------------------------------------------------------------
# 3. triangulation

def triangulate(points: np.ndarray, boundary: np.ndarray, constraint: str = "edges") -> np.ndarray:
    """Delaunay triangles of ``points`` inside the closed polygon ``points[boundary]``
    (step 3): with the boundary as constraint edges (``"edges"``), or an unconstrained
    triangulation whose triangles with a centroid outside the polygon are deleted
    (``"centroid"``, the paper's rule). Triangles are counter-clockwise."""
    points = np.asarray(points, dtype=np.float64)
    boundary = np.asarray(boundary, dtype=np.int64)
    if constraint not in CONSTRAINT_RULES:
        raise MeshError(f"invalid option constraint: {constraint!r} (choose from {', '.join(CONSTRAINT_RULES)})")
    if constraint == "edges":
        edges = np.c_[boundary, np.roll(boundary, -1)]
    else:
        edges = np.zeros((0, 2), dtype=np.int64)
    triangles = _core.planar_cdt(np.ascontiguousarray(points), np.ascontiguousarray(edges, dtype=np.int64))
    centroids = points[triangles].mean(axis=1)
    keep = points_in_polygon(centroids, points[boundary])
    return triangles[keep]


# ---------------------------------------------------------------------------------------
# 4. holes

@dataclass
class HoleRegion:
    """A hole: edge-connected triangles (with the pockets they enclose) and their border.

    Attributes
    ----------
    triangles : int64 array
        Indices of the region's triangles in the triangulation.
    loop : int64 array
        The region's border, counter-clockwise, as point indices.
    area : float
        Area of the region (of its loop's polygon).
    """

    triangles: np.ndarray
    loop: np.ndarray
    area: float


def _edge_owner(triangles: np.ndarray) -> Dict[Tuple[int, int], int]:
    owner: Dict[Tuple[int, int], int] = {}
    for t, (a, b, c) in enumerate(triangles.tolist()):
        owner[(a, b)] = t
        owner[(b, c)] = t
        owner[(c, a)] = t
    return owner


def _components(members: np.ndarray, triangles: np.ndarray, owner) -> List[List[int]]:
    """Edge-connected components of the triangles flagged in ``members``."""
    seen = np.zeros(len(triangles), dtype=bool)
    out = []
    for start in np.flatnonzero(members):
        if seen[start]:
            continue
        seen[start] = True
        stack, comp = [int(start)], []
        while stack:
            t = stack.pop()
            comp.append(t)
            a, b, c = triangles[t].tolist()
            for u, v in ((a, b), (b, c), (c, a)):
                s = owner.get((v, u))
                if s is not None and members[s] and not seen[s]:
                    seen[s] = True
                    stack.append(s)
        out.append(comp)
    return out


def _border_loops(region: set, triangles: np.ndarray, owner) -> List[List[int]]:
    """Border loops of a set of triangles, counter-clockwise, traced wedge by wedge so
    that a region touching itself at a vertex gives separate loops."""
    border = {}
    for t in region:
        a, b, c = triangles[t].tolist()
        for u, v in ((a, b), (b, c), (c, a)):
            s = owner.get((v, u))
            if s is None or s not in region:
                border[(u, v)] = t
    loops = []
    used = set()
    for start in border:
        if start in used:
            continue
        loop = []
        edge = start
        while edge not in used:
            used.add(edge)
            u, v = edge
            loop.append(u)
            # walk around v inside the region from the triangle of (u, v) to the outgoing border edge
            t = border[edge]
            for _ in range(len(triangles) + 1):
                tri = triangles[t].tolist()
                k = tri.index(v)
                w = tri[(k + 1) % 3]
                if (v, w) in border and border[(v, w)] == t:
                    edge = (v, w)
                    break
                t = owner[(w, v)]
            else:  # pragma: no cover - a walk around a vertex always ends
                return []
        # start at the smallest point id, so that the fill does not depend on set order
        k = loop.index(min(loop))
        loops.append(loop[k:] + loop[:k])
    return loops


def find_holes(points: np.ndarray, triangles: np.ndarray, rule: str = "median", *, factor: float = 4.0,
               largest_fraction: float = 0.5, region=None, min_loop_vertices: int = 3) -> List[HoleRegion]:
    """The holes among the triangles (step 4).

    ``rule``: ``"median"`` — triangles with area above ``factor`` × the median area;
    ``"largest"`` — the largest triangle and those of at least ``largest_fraction`` of its
    area (the paper takes the largest); ``"region"`` — triangles whose centroid lies inside
    the polygon ``region`` (in the points' coordinates). The flagged triangles are merged
    into edge-connected regions; a region also takes the triangles it encloses (a pocket
    not reaching the mesh's border), so that each region is a disc whose border is one
    loop. Regions whose loop has fewer than ``min_loop_vertices`` vertices are left out.
    Regions are ordered by decreasing area.
    """
    points = np.asarray(points, dtype=np.float64)
    triangles = np.asarray(triangles, dtype=np.int64)
    if len(triangles) == 0:
        return []
    areas = np.abs(triangle_areas(points, triangles))
    if rule == "median":
        flagged = areas > factor * float(np.median(areas))
    elif rule == "largest":
        flagged = areas >= largest_fraction * float(areas.max())
    elif rule == "region":
        if region is None:
            raise MeshError("hole rule 'region' needs a region polygon")
        poly = as_points(region, "hole_region")
        if len(poly) < 3:
            raise MeshError("hole_region needs at least 3 points")
        flagged = points_in_polygon(points[triangles].mean(axis=1), poly)
    else:
        raise MeshError(f"invalid option hole_rule: {rule!r} (choose from {', '.join(HOLE_RULES)})")
    owner = _edge_owner(triangles)
    comps = _components(flagged, triangles, owner)
    comp_of = np.full(len(triangles), -1, dtype=np.int64)
    for k, comp in enumerate(comps):
        comp_of[comp] = k
    # pockets: parts of the rest that do not reach the border of the mesh are enclosed by
    # the flagged triangles around them, and join them
    parent = list(range(len(comps)))

    def find(k):
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    pockets = []
    for rest in _components(~flagged, triangles, owner):
        reaches, around = False, set()
        for t in rest:
            a, b, c = triangles[t].tolist()
            for u, v in ((a, b), (b, c), (c, a)):
                s_ = owner.get((v, u))
                if s_ is None:
                    reaches = True
                elif flagged[s_]:
                    around.add(int(comp_of[s_]))
        if reaches or not around:
            continue
        around = sorted(around)
        for k in around[1:]:
            parent[find(k)] = find(around[0])
        pockets.append((around[0], rest))
    groups: Dict[int, List[int]] = {}
    for k, comp in enumerate(comps):
        groups.setdefault(find(k), []).extend(comp)
    for k, rest in pockets:
        groups[find(k)].extend(rest)
    regions = []
    for tris in groups.values():
        members = np.zeros(len(triangles), dtype=bool)
        members[tris] = True
        regions.append(members)
    holes = []
    for members in regions:
        ids = np.flatnonzero(members)
        region_set = set(ids.tolist())
        loops = _border_loops(region_set, triangles, owner)
        for loop in loops:
            loop = np.asarray(loop, dtype=np.int64)
            if len(loop) < max(3, min_loop_vertices) or len(np.unique(loop)) != len(loop):
                continue
            area = polygon_area(points[loop])
            if area <= 0:
                continue
            if len(loops) == 1:
                part = ids
            else:  # the triangles of this loop's part of the region
                part = ids[points_in_polygon(points[triangles[ids]].mean(axis=1), points[loop])]
            if len(part):
                holes.append(HoleRegion(triangles=part, loop=loop, area=area))
    holes.sort(key=lambda h: -h.area)
    return holes


# ---------------------------------------------------------------------------------------
# 5. filling

@dataclass
class HoleFill:
    """What filling one hole did."""

    index: int
    loop_vertices: int
    triangles_removed: int
    hole_area: float
    status: str = "filled"
    reason: str = ""
    new_points: int = 0
    new_triangles: int = 0
    filled_area: float = 0.0
    time_s: float = 0.0

    def to_dict(self) -> dict:
        """The fill as a JSON-ready dict (the entries of the report's ``holes``)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


def default_edge_length(points: np.ndarray, triangles: np.ndarray, holes: Sequence[HoleRegion]) -> float:
    """The median edge length of the triangles that are not in a hole (the loops' mean
    edge length where every triangle is in one)."""
    in_hole = np.zeros(len(triangles), dtype=bool)
    for h in holes:
        in_hole[h.triangles] = True
    rest = triangles[~in_hole]
    if len(rest):
        e = np.concatenate([points[rest[:, k]] - points[rest[:, (k + 1) % 3]] for k in range(3)])
        return float(np.median(np.linalg.norm(e, axis=1)))
    lengths = [np.linalg.norm(points[h.loop] - points[np.roll(h.loop, -1)], axis=1) for h in holes]
    return float(np.mean(np.concatenate(lengths))) if lengths else 1.0


def fill_holes(points: np.ndarray, triangles: np.ndarray, holes: Sequence[HoleRegion], *, method: str = "eafm",
               edge_length: Optional[float] = None):
    """Replaces each hole's triangles by the advancing-front fill of its loop (step 5).

    Returns ``(points, triangles, new, fills)``: the points (old first, then the new ones),
    the triangles (the kept ones first, in order, then each fill's), a boolean mask of the
    new triangles, and a :class:`HoleFill` per hole. A hole whose loop the advancing front
    declines keeps its triangles and is reported ``left_open`` with the reason.
    """
    if method not in METHODS:
        raise MeshError(f"invalid option method: {method!r} (choose from {', '.join(METHODS)})")
    points = np.asarray(points, dtype=np.float64)
    triangles = np.asarray(triangles, dtype=np.int64)
    length = edge_length if edge_length is not None else default_edge_length(points, triangles, holes)
    removed = np.zeros(len(triangles), dtype=bool)
    new_points = [points]
    new_tris = []
    count = len(points)
    fills = []
    for i, hole in enumerate(holes):
        fill = HoleFill(index=i, loop_vertices=int(len(hole.loop)), triangles_removed=int(len(hole.triangles)),
                        hole_area=float(hole.area))
        start = time.perf_counter()
        try:
            p, t = _core.advancing_front_planar(np.ascontiguousarray(points[hole.loop]), float(length),
                                                method == "eafm")
        except MeshError as exc:
            fill.status, fill.reason = "left_open", str(exc)
            fill.triangles_removed = 0
            fill.time_s = time.perf_counter() - start
            fills.append(fill)
            continue
        fill.time_s = time.perf_counter() - start
        n = len(hole.loop)
        ids = np.concatenate([hole.loop, count + np.arange(len(p) - n)])
        new_points.append(p[n:])
        count += len(p) - n
        mapped = ids[t]
        new_tris.append(mapped)
        removed[hole.triangles] = True
        fill.new_points = int(len(p) - n)
        fill.new_triangles = int(len(t))
        fill.filled_area = float(triangle_areas(p, t).sum())
        fills.append(fill)
    kept = triangles[~removed]
    added = np.concatenate(new_tris) if new_tris else np.zeros((0, 3), dtype=np.int64)
    out_t = np.concatenate([kept, added]).astype(np.int64)
    new = np.r_[np.zeros(len(kept), dtype=bool), np.ones(len(added), dtype=bool)]
    return np.concatenate(new_points), out_t, new, fills

"""The benchmark's measurements: disc-shaped holes cut from closed meshes, accuracy metrics
against the removed ground truth (Chamfer, Hausdorff and Earth Mover's distance, normal
deviation, after the MU-GAN hole-filling paper's evaluation) and breakage checks (edge and
vertex topology, self-intersections, input faces kept).

Every function takes ``vertices`` as ``float (n, 3)`` and ``faces`` as ``int (m, 3)``
arrays. Nothing here changes its inputs. :mod:`holefill_rs.evaluate` is the public face.
"""

from __future__ import annotations

from typing import Dict, List, Optional, Tuple

import numpy as np


# --------------------------------------------------------------------------------------
# mesh helpers


def as_arrays(vertices, faces) -> Tuple[np.ndarray, np.ndarray]:
    """``vertices`` as contiguous ``float64 (n, 3)`` and ``faces`` as ``int64 (m, 3)``."""
    v = np.ascontiguousarray(vertices, dtype=np.float64).reshape(-1, 3)
    f = np.ascontiguousarray(faces, dtype=np.int64).reshape(-1, 3)
    return v, f


def face_areas(vertices, faces) -> np.ndarray:
    """Area of each face."""
    v, f = as_arrays(vertices, faces)
    if len(f) == 0:
        return np.zeros(0)
    p = v[f]
    return 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)


def face_normals(vertices, faces) -> np.ndarray:
    """Unit normal of each face (by its winding; zero for degenerate faces)."""
    v, f = as_arrays(vertices, faces)
    p = v[f]
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return np.divide(n, length, out=np.zeros_like(n), where=length > 0)


def weld(vertices, faces) -> Tuple[np.ndarray, np.ndarray]:
    """Merges vertices at identical positions and drops unreferenced ones (faces and their
    winding are kept as they are, unlike :func:`holefill_rs.clean`, which also orients)."""
    v, f = as_arrays(vertices, faces)
    if len(v) == 0:
        return v, f
    group, first = _position_groups(v)
    return compact(v[first], group[f])


def _position_groups(v: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """The groups of vertices at identical positions, as ``np.unique(v, axis=0)`` orders them:
    the group of each vertex and the first vertex of each group. A lexicographic sort of the
    rows cut where a row differs from the one before, several times quicker on large meshes."""
    order = np.lexsort((v[:, 2], v[:, 1], v[:, 0]))
    ordered = v[order]
    starts = np.ones(len(v), dtype=bool)
    starts[1:] = np.any(ordered[1:] != ordered[:-1], axis=1)
    group = np.empty(len(v), dtype=np.int64)
    group[order] = np.cumsum(starts) - 1
    return group, order[starts]


def compact(vertices, faces) -> Tuple[np.ndarray, np.ndarray]:
    """Drops the vertices no face uses (order of the rest kept)."""
    v, f = as_arrays(vertices, faces)
    used = np.zeros(len(v), dtype=bool)
    used[f.reshape(-1)] = True
    remap = np.cumsum(used) - 1
    return v[used], remap[f]


def _undirected_edges(faces: np.ndarray):
    """Half-edges ``(a, b)`` of ``faces`` (face i owns rows 3i..3i+2), and for each its
    undirected edge id, with the unique undirected edges."""
    he = np.stack([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]], axis=1).reshape(-1, 2)
    lo, hi = np.minimum(he[:, 0], he[:, 1]), np.maximum(he[:, 0], he[:, 1])
    # one integer per edge (a 1-D unique is an order of magnitude quicker than one over rows)
    n = int(hi.max()) + 1 if len(hi) else 1
    codes, inverse, counts = np.unique(lo * n + hi, return_inverse=True, return_counts=True)
    keys = np.stack([codes // n, codes % n], axis=1)
    return he, inverse.reshape(-1), keys, counts


def edge_topology(vertices, faces) -> Dict[str, int]:
    """Counts of the edge structure: ``edges``, ``boundary_edges`` (one face),
    ``nonmanifold_edges`` (more than two faces), ``inconsistent_edges`` (two faces running
    the same way), ``euler`` (V - E + F over referenced vertices), ``components``
    (vertex-connected)."""
    v, f = as_arrays(vertices, faces)
    if len(f) == 0:
        return dict(edges=0, boundary_edges=0, nonmanifold_edges=0, inconsistent_edges=0, euler=0, components=0)
    he, inverse, keys, counts = _undirected_edges(f)
    forward = he[:, 0] < he[:, 1]
    fwd_count = np.bincount(inverse, weights=forward, minlength=len(keys))
    two = counts == 2
    inconsistent = int(np.sum(two & (fwd_count != 1)))
    used = np.unique(f)
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    n = len(v)
    graph = coo_matrix((np.ones(len(keys)), (keys[:, 0], keys[:, 1])), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    return dict(
        edges=int(len(keys)),
        boundary_edges=int(np.sum(counts == 1)),
        nonmanifold_edges=int(np.sum(counts > 2)),
        inconsistent_edges=inconsistent,
        euler=int(len(used) - len(keys) + len(f)),
        components=int(len(np.unique(labels[used]))),
    )


def boundary_loops(vertices, faces) -> List[np.ndarray]:
    """The boundary edges (one face) grouped into connected pieces, each as the array of
    its vertex ids (a loop through a pinch vertex is one piece)."""
    _, f = as_arrays(vertices, faces)
    if len(f) == 0:
        return []
    _, inverse, keys, counts = _undirected_edges(f)
    b = keys[counts == 1]
    if len(b) == 0:
        return []
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    ids, local = np.unique(b, return_inverse=True)
    local = local.reshape(-1, 2)
    g = coo_matrix((np.ones(len(b)), (local[:, 0], local[:, 1])), shape=(len(ids), len(ids)))
    n, labels = connected_components(g, directed=False)
    return [ids[labels == i] for i in range(n)]


def topology(vertices, faces) -> Dict[str, int]:
    """:func:`edge_topology` after welding identical positions, plus ``nonmanifold_vertices``
    (vertices whose faces form several fans, from the Rust half-edge builder) and
    ``boundary_loops``."""
    v, f = weld(vertices, faces)
    out = edge_topology(v, f)
    out["boundary_loops"] = len(boundary_loops(v, f))
    out["nonmanifold_vertices"] = -1
    try:
        from .. import _core

        raw = _core.detect_holes(v, f)
        out["nonmanifold_vertices"] = int(raw["nonmanifold"]["nonmanifold_vertices"])
    except Exception:  # noqa: BLE001 - an invalid mesh is counted by the other fields
        pass
    return out


def self_intersections(vertices, faces) -> Optional[int]:
    """Number of face pairs that intersect other than along shared vertices or edges
    (the Rust core's exact test, after welding identical positions); ``None`` when it
    cannot be measured (a wheel without the binding, or a mesh the core refuses)."""
    try:
        from .. import _core

        counter = _core.self_intersections
    except (ImportError, AttributeError):
        return None
    v, f = weld(vertices, faces)
    if len(f) == 0:
        return 0
    try:
        return int(counter(v, f))
    except Exception:  # noqa: BLE001 - e.g. NaN coordinates from a broken tool
        return None


def min_angles(vertices, faces) -> np.ndarray:
    """Smallest interior angle of each face, in degrees (0 for a degenerate face)."""
    v, f = as_arrays(vertices, faces)
    if len(f) == 0:
        return np.zeros(0)
    p = v[f]
    angles = []
    for i in range(3):
        a = p[:, (i + 1) % 3] - p[:, i]
        b = p[:, (i + 2) % 3] - p[:, i]
        na, nb = np.linalg.norm(a, axis=1), np.linalg.norm(b, axis=1)
        denom = na * nb
        cos = np.divide(np.einsum("ij,ij->i", a, b), denom, out=np.ones(len(f)), where=denom > 0)
        angles.append(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))))
    ang = np.min(np.stack(angles, axis=1), axis=1)
    return np.where(face_areas(v, f) > 0, ang, 0.0)


def _mean_edge_length(vertices: np.ndarray, faces: np.ndarray) -> float:
    if len(faces) == 0:
        return float("nan")
    he, inverse, keys, _ = _undirected_edges(faces)
    return float(np.mean(np.linalg.norm(vertices[keys[:, 0]] - vertices[keys[:, 1]], axis=1)))


# --------------------------------------------------------------------------------------
# hole cutting


def _face_graph(faces: np.ndarray, vertices: np.ndarray, allowed: np.ndarray):
    """Sparse face adjacency across edges with exactly two faces, both ``allowed``,
    weighted by the distance between the face centroids."""
    from scipy.sparse import coo_matrix

    _, inverse, keys, counts = _undirected_edges(faces)
    face_of = np.repeat(np.arange(len(faces)), 3)
    order = np.argsort(inverse, kind="stable")
    inv_sorted = inverse[order]
    starts = np.searchsorted(inv_sorted, np.arange(len(keys)))
    two = np.nonzero(counts == 2)[0]
    fa = face_of[order[starts[two]]]
    fb = face_of[order[starts[two] + 1]]
    ok = allowed[fa] & allowed[fb]
    fa, fb = fa[ok], fb[ok]
    centroids = vertices[faces].mean(axis=1)
    w = np.linalg.norm(centroids[fa] - centroids[fb], axis=1)
    w = np.maximum(w, 1e-300)  # zero weights would read as missing edges
    n = len(faces)
    return coo_matrix((np.r_[w, w], (np.r_[fa, fb], np.r_[fb, fa])), shape=(n, n)).tocsr(), keys, counts


def _is_disc(faces: np.ndarray, removed: np.ndarray, euler_before: int, n_vertices: int) -> Tuple[bool, str]:
    """Whether the faces selected by the mask ``removed`` form a topological disc: edge
    connected, exactly one new boundary loop without repeated vertices, and the Euler
    characteristic of the rest one less than the whole mesh's."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    rest = faces[~removed]
    cut = faces[removed]
    if len(rest) == 0 or len(cut) == 0:
        return False, "empty part"
    # edge-connected removed set
    _, inv_c, keys_c, counts_c = _undirected_edges(cut)
    face_of = np.repeat(np.arange(len(cut)), 3)
    order = np.argsort(inv_c, kind="stable")
    starts = np.searchsorted(inv_c[order], np.arange(len(keys_c)))
    two = np.nonzero(counts_c == 2)[0]
    fa, fb = face_of[order[starts[two]]], face_of[order[starts[two] + 1]]
    g = coo_matrix((np.ones(len(fa)), (fa, fb)), shape=(len(cut), len(cut)))
    if connected_components(g, directed=False)[0] != 1:
        return False, "removed faces are not edge-connected"
    # exactly one new loop, simple
    loop_edges = keys_c[counts_c == 1]
    ids, deg = np.unique(loop_edges.reshape(-1), return_counts=True)
    if np.any(deg != 2):
        return False, "the new boundary passes a vertex twice"
    loops = boundary_loops(np.zeros((0, 3)), cut)
    if len(loops) != 1:
        return False, f"{len(loops)} new boundary loops"
    euler_rest = edge_topology(np.zeros((n_vertices, 3)), rest)["euler"]
    if euler_rest != euler_before - 1:
        return False, f"Euler characteristic of the rest {euler_rest}, expected {euler_before - 1}"
    return True, ""


def cut_disc_hole(
    vertices,
    faces,
    ratio: float,
    seed: int = 0,
    *,
    max_attempts: int = 64,
    details: bool = False,
):
    """Cuts a disc-shaped hole of ``ratio`` of the total area out of a mesh.

    Starting from a face chosen with ``numpy.random.default_rng(seed)``, faces are removed
    in order of their geodesic distance from it (Dijkstra over the face adjacency graph,
    edges weighted by centroid distances) until the removed area is closest to ``ratio``
    times the total. Faces touching an existing boundary or a non-manifold edge are never
    removed, so the new hole does not merge with an old one. The removed set is checked
    to be a topological disc (edge-connected, exactly one new boundary loop with no
    repeated vertex, Euler characteristic of the rest one less than the mesh's); when it
    is not (the growth wrapped around a handle or a thin part), the next seed
    (``seed + 1``, ...) is tried, up to ``max_attempts`` times.

    ``vertices`` must be welded (an OBJ's UV seams split vertices; weld first with
    ``hf.clean(mesh, non_destructive=True)``). Returns ``(kept_faces, removed_faces)``,
    both indexing ``vertices``; with ``details=True`` a third item, a dict with
    ``seed`` (the one that worked), ``attempts``, ``area_ratio`` (achieved) and
    ``boundary_edges``. Raises ``ValueError`` when no attempt gives a disc.
    """
    v, f = as_arrays(vertices, faces)
    if not 0.0 < ratio < 1.0:
        raise ValueError(f"ratio must be in (0, 1), got {ratio}")
    if len(f) < 4:
        raise ValueError("mesh too small to cut")
    from scipy.sparse.csgraph import dijkstra

    areas = face_areas(v, f)
    total = float(areas.sum())
    target = ratio * total
    he, inverse, keys, counts = _undirected_edges(f)
    bad_vertices = np.zeros(len(v), dtype=bool)
    bad_vertices[keys[counts != 2].reshape(-1)] = True
    allowed = ~bad_vertices[f].any(axis=1) & (areas > 0)
    if not allowed.any():
        raise ValueError("no face away from the mesh's boundaries")
    graph, _, _ = _face_graph(f, v, allowed)
    euler_before = edge_topology(np.zeros((len(v), 3)), f)["euler"]
    candidates = np.nonzero(allowed)[0]
    reasons = []
    for attempt in range(max_attempts):
        s = seed + attempt
        start = int(np.random.default_rng(s).choice(candidates))
        dist = dijkstra(graph, directed=False, indices=start)
        reach = np.nonzero(np.isfinite(dist))[0]
        order = reach[np.argsort(dist[reach], kind="stable")]
        cum = np.cumsum(areas[order])
        if cum[-1] < target:
            reasons.append(f"seed {s}: only {cum[-1] / total:.3f} of the area reachable")
            continue
        k = int(np.searchsorted(cum, target))  # first prefix reaching the target
        if k > 0 and abs(cum[k - 1] - target) < abs(cum[k] - target):
            k -= 1
        removed = np.zeros(len(f), dtype=bool)
        removed[order[: k + 1]] = True
        ok, why = _is_disc(f, removed, euler_before, len(v))
        if ok:
            kept, cut = f[~removed], f[removed]
            if details:
                info = dict(seed=s, attempts=attempt + 1, area_ratio=float(areas[removed].sum() / total),
                            boundary_edges=int(np.sum(_undirected_edges(cut)[3] == 1)))
                return kept, cut, info
            return kept, cut
        reasons.append(f"seed {s}: {why}")
    raise ValueError(f"no disc-shaped hole of {ratio:g} of the area in {max_attempts} attempts "
                     f"(last: {'; '.join(reasons[-3:])})")


# --------------------------------------------------------------------------------------
# sampling and distances


def sample_surface(vertices, faces, n: int, seed: int = 0, *, return_faces: bool = False):
    """``n`` points drawn uniformly by area from the surface (seeded:
    ``numpy.random.default_rng(seed)``); with ``return_faces`` also the face of each."""
    v, f = as_arrays(vertices, faces)
    areas = face_areas(v, f)
    total = areas.sum()
    if len(f) == 0 or not total > 0:
        raise ValueError("cannot sample a surface without area")
    rng = np.random.default_rng(seed)
    which = rng.choice(len(f), size=n, p=areas / total)
    r1, r2 = rng.random(n), rng.random(n)
    s = np.sqrt(r1)
    p = v[f[which]]
    points = (1 - s)[:, None] * p[:, 0] + (s * (1 - r2))[:, None] * p[:, 1] + (s * r2)[:, None] * p[:, 2]
    return (points, which) if return_faces else points


def _nn(a: np.ndarray, b: np.ndarray):
    from scipy.spatial import cKDTree

    return cKDTree(b).query(a, k=1)


def chamfer(a, b) -> float:
    """Two-sided Chamfer distance (the MU-GAN paper's CD, with Euclidean, not squared,
    distances): the mean distance from each point of ``a`` to its nearest point of ``b``
    plus the mean from ``b`` to ``a``. A plane against the same plane shifted by ``d``
    gives ``2d``."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return float(_nn(a, b)[0].mean() + _nn(b, a)[0].mean())


def hausdorff(a, b) -> float:
    """Symmetric Hausdorff distance between two point sets (largest nearest-point distance
    either way)."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return float(max(_nn(a, b)[0].max(), _nn(b, a)[0].max()))


def emd(a, b) -> float:
    """Earth Mover's distance between two equal-size point sets (the MU-GAN paper's EMD):
    the mean distance of the optimal one-to-one matching, solved exactly.

    POT's network simplex (``ot.emd2``) is used when installed: measured on this project's
    2-core machine it is faster than ``scipy.optimize.linear_sum_assignment`` (uniform
    random clouds, 1,024 points 0.11 s vs 0.17 s, 2,048 points 0.58 s vs 1.8 s); scipy's
    exact assignment is the fallback and gives the same value. Always ``>= chamfer / 2``.
    """
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if len(a) != len(b):
        raise ValueError(f"emd needs equal-size samples, got {len(a)} and {len(b)}")
    if len(a) == 0:
        return 0.0
    from scipy.spatial.distance import cdist

    cost = cdist(a, b)
    try:
        import ot

        w = np.full(len(a), 1.0 / len(a))
        value = float(ot.emd2(w, w, cost, numItermax=max(100000, 200 * len(a) ** 2)))
        if np.isfinite(value):
            return value
    except ImportError:
        pass
    from scipy.optimize import linear_sum_assignment

    rows, cols = linear_sum_assignment(cost)
    return float(cost[rows, cols].mean())


def normal_deviation(points, normals, ref_points, ref_normals) -> float:
    """Mean angle in degrees between each point's normal and the normal at its nearest
    reference point (orientation counts: a flipped patch gives about 180)."""
    _, idx = _nn(np.asarray(points, dtype=np.float64), np.asarray(ref_points, dtype=np.float64))
    dots = np.einsum("ij,ij->i", np.asarray(normals), np.asarray(ref_normals)[idx])
    return float(np.degrees(np.arccos(np.clip(dots, -1.0, 1.0))).mean())


# --------------------------------------------------------------------------------------
# comparing a tool's output with its input


def match_faces(in_vertices, in_faces, out_vertices, out_faces, tol: Optional[float] = None):
    """Which output faces are input faces, unchanged.

    Output vertices are matched to input vertices by position within ``tol`` (default
    1e-6 of the larger of the bounding-box diagonal and the largest coordinate, which
    forgives single-precision storage as in MeshLib); input vertices at identical
    positions count as one. Returns ``(new_mask, lost,
    flipped)``: a mask of the output faces that are not input faces, the number of input
    faces missing from the output (removed, moved or re-triangulated), and the number of
    input faces present with the opposite winding (counted in ``lost`` too).
    """
    return _match_faces(in_vertices, in_faces, out_vertices, out_faces, tol)[:3]


def _match_faces(in_vertices, in_faces, out_vertices, out_faces, tol: Optional[float] = None):
    """:func:`match_faces`, and whether the output's unchanged faces are exactly the input's
    faces, each once, at bit-identical positions (so they intersect as the input does)."""
    from scipy.spatial import cKDTree

    vi, fi = as_arrays(in_vertices, in_faces)
    vo, fo = as_arrays(out_vertices, out_faces)
    if tol is None:
        scale = max(float(np.linalg.norm(vi.max(axis=0) - vi.min(axis=0))), float(np.abs(vi).max()), 1e-300)
        tol = 1e-6 * scale
    if len(vo) == 0 or len(fo) == 0:
        return np.zeros(len(fo), dtype=bool), len(fi), 0, False
    # input vertices at identical positions (split pinch vertices) count as one
    group, first = _position_groups(vi)
    canon = first[group]
    fi = canon[fi]
    dist, idx = cKDTree(vi).query(vo, k=1)
    ids = np.where(dist <= tol, canon[idx], -1)
    mapped = ids[fo]
    complete = np.all(mapped >= 0, axis=1)

    def canonical(tri: np.ndarray) -> np.ndarray:  # rotation with the smallest id first
        r = np.argmin(tri, axis=1)
        rows = np.arange(len(tri))
        return np.stack([tri[rows, r], tri[rows, (r + 1) % 3], tri[rows, (r + 2) % 3]], axis=1)

    n = len(vi) + 1
    def key(tri: np.ndarray) -> np.ndarray:
        return (tri[:, 0] * n + tri[:, 1]) * n + tri[:, 2]

    in_keys = key(canonical(fi))
    out_keys = np.full(len(fo), -1, dtype=np.int64)
    out_keys[complete] = key(canonical(mapped[complete]))
    present = np.isin(in_keys, out_keys[complete])
    is_old = np.zeros(len(fo), dtype=bool)
    is_old[complete] = np.isin(out_keys[complete], in_keys)
    rev_keys = np.full(len(fo), -1, dtype=np.int64)
    rev_keys[complete] = key(canonical(mapped[complete][:, ::-1]))
    flipped = int(np.sum(~present & np.isin(in_keys, rev_keys[complete])))
    lost = int(np.sum(~present))
    exact = lost == 0 and int(is_old.sum()) == len(fi) and bool(np.all(dist[fo[is_old]] == 0))
    return ~is_old, lost, flipped, exact


def evaluate_fill(
    vertices,
    kept_faces,
    removed_faces,
    out_vertices,
    out_faces,
    *,
    n_samples: int = 2048,
    emd_samples: int = 1024,
    seed: int = 0,
    check_intersections: bool = True,
    input_self_intersections: Optional[int] = None,
    input_topology: Optional[Dict[str, int]] = None,
) -> Dict[str, object]:
    """Metrics of one fill (``out_vertices, out_faces``) of the holed mesh
    ``(vertices, kept_faces)`` against the ground truth ``removed_faces`` (may be empty
    for a real open mesh: then only the breakage and quality fields are given).

    Distances are in the mesh's units; ``diagonal`` (of the input's bounding box) is given
    to normalise them. CD, Hausdorff and the normal deviation use ``n_samples`` points of
    the patch (the output faces that are not input faces) and of the ground truth; the
    EMD uses the first ``emd_samples`` of each (an i.i.d. subsample), as exact optimal
    transport is quadratic in memory. Fields: ``new_faces``, ``closed`` (no boundary edge
    left), ``boundary_edges``, ``holes_left`` (boundary pieces), ``nonmanifold_edges``,
    ``nonmanifold_vertices``, ``inconsistent_edges``, ``euler``, ``components`` (and the
    input's counts as ``*_input``, from :func:`topology` like the output's),
    ``self_intersections`` (of the output, and ``self_intersections_input`` of the
    input) and ``self_intersections_created`` (intersecting pairs with at least one new
    face: the output's count minus that of its unchanged input faces alone, so rounding
    of the input by a single-precision tool is not counted), ``faces_lost`` (input faces not in the output unchanged),
    ``faces_flipped``, ``chamfer``, ``emd``, ``hausdorff``, ``normal_deviation_deg``,
    ``min_angle_p5``/``p50`` (degrees, new faces), ``edge_ratio`` (mean edge length of
    the new faces over that of the faces around the hole).
    """
    v, kept = as_arrays(vertices, kept_faces)
    removed = np.asarray(removed_faces, dtype=np.int64).reshape(-1, 3)
    vo, fo = as_arrays(out_vertices, out_faces)
    diag = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
    res: Dict[str, object] = dict(diagonal=diag, output_vertices=len(vo), output_faces=len(fo))
    new_mask, lost, flipped, exact = _match_faces(v, kept, vo, fo)
    patch = fo[new_mask]
    res.update(new_faces=int(len(patch)), faces_lost=lost, faces_flipped=flipped)
    topo = topology(vo, fo) if len(fo) else dict(boundary_edges=-1, boundary_loops=-1, nonmanifold_edges=0,
                                                  nonmanifold_vertices=0, inconsistent_edges=0, euler=0,
                                                  components=0)
    res.update(
        closed=bool(topo["boundary_edges"] == 0),
        boundary_edges=topo["boundary_edges"],
        holes_left=topo["boundary_loops"],
        nonmanifold_edges=topo["nonmanifold_edges"],
        nonmanifold_vertices=topo["nonmanifold_vertices"],
        inconsistent_edges=topo["inconsistent_edges"],
        euler=topo["euler"],
        components=topo["components"],
    )
    tin = input_topology if input_topology is not None else topology(v, kept)
    res.update(nonmanifold_edges_input=tin["nonmanifold_edges"], nonmanifold_vertices_input=tin["nonmanifold_vertices"],
               inconsistent_edges_input=tin["inconsistent_edges"], components_input=tin["components"])
    if check_intersections:
        si = self_intersections(vo, fo)
        si_input = self_intersections(v, kept) if input_self_intersections is None else input_self_intersections
        if not new_mask.any():
            old_si = si
        elif exact:  # the unchanged faces are the input's, where they were
            old_si = si_input
        else:
            old_si = self_intersections(vo, fo[~new_mask])
        res["self_intersections"] = si
        res["self_intersections_input"] = si_input
        res["self_intersections_created"] = None if si is None or old_si is None else si - old_si
    finite = bool(np.all(np.isfinite(vo))) if len(vo) else True
    res["finite"] = finite
    if len(patch) and finite:
        ang = min_angles(vo, patch)
        res["min_angle_p5"] = float(np.percentile(ang, 5))
        res["min_angle_p50"] = float(np.percentile(ang, 50))
        # ring: input faces touching a vertex of the hole border(s) the patch closes
        border = np.zeros(len(v), dtype=bool)
        for loop in boundary_loops(v, kept):
            border[loop] = True
        ring = kept[border[kept].any(axis=1)]
        res["edge_ratio"] = float(_mean_edge_length(vo, patch) / _mean_edge_length(v, ring)) if len(ring) else None
    else:
        res.update(min_angle_p5=None, min_angle_p50=None, edge_ratio=None)
    if len(removed) and len(patch) and finite and face_areas(vo, patch).sum() > 0:
        gt_pts, gt_f = sample_surface(v, removed, n_samples, seed=seed, return_faces=True)
        pa_pts, pa_f = sample_surface(vo, patch, n_samples, seed=seed + 1, return_faces=True)
        res["chamfer"] = chamfer(pa_pts, gt_pts)
        res["hausdorff"] = hausdorff(pa_pts, gt_pts)
        k = min(emd_samples, n_samples)
        res["emd"] = emd(pa_pts[:k], gt_pts[:k])
        res["normal_deviation_deg"] = normal_deviation(pa_pts, face_normals(vo, patch)[pa_f], gt_pts,
                                                       face_normals(v, removed)[gt_f])
    else:
        res.update(chamfer=None, hausdorff=None, emd=None, normal_deviation_deg=None)
    return res

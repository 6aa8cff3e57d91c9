"""Similar-patch search (Wang, Hu et al. 2017, §3.4): HKS patch descriptors (eq. 6), their
k nearest neighbours through KD-trees, and the rigid alignment of each candidate to the
target (eq. 7, Kabsch / Müller et al.'s shape matching), refined by ICP.

A patch is the set of vertices within a Euclidean ball of radius ``r1`` around its centre
(the paper's ball; its connectivity is not checked). Target patches are centred in the
region to recover, chosen by farthest-point sampling until every region vertex lies
within ``r1 / 2`` of a centre (at most :data:`MAX_TARGETS`). Candidate source centres are
the original vertices at least ``r2 = 2 r1`` from the region, thinned to one per cube of
side ``r1 / 3``. The alignment error of a candidate is measured on the target's *known*
vertices only (those outside the region): the region's shape there is only the smooth guess."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: target patches per region at most; ICP iterations per candidate and start (screening),
#: then for the best candidate of each target (refinement)
MAX_TARGETS = 6
SCREEN_ITERATIONS = 4
ICP_ITERATIONS = 10
#: known points of a target patch used in the alignment, at most (every second one in the
#: screening)
ALIGN_POINTS = 256
#: HKS times used to match points between patches for the first alignment, and the
#: source patch's points (at most) they are matched among
MATCH_TIMES = 10
MATCH_POINTS = 1024


@dataclass
class Match:
    """The winning source of one target patch: ``centre`` (a region vertex), the rigid
    map ``x -> rotation @ x + translation`` from the target to the source, its mean
    squared ``error`` (eq. 7 over the known points) and ``source_centre``, the image of
    the target centre."""

    centre: int
    rotation: np.ndarray
    translation: np.ndarray
    error: float
    source_centre: np.ndarray
    candidates: int


def kabsch(x: np.ndarray, y: np.ndarray):
    """The rotation ``R`` and translation ``t`` minimising ``Σ ||y - (R x + t)||²`` (eq. 7)."""
    cx, cy = x.mean(0), y.mean(0)
    h = (x - cx).T @ (y - cy)
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(vt.T @ u.T)) or 1.0
    r = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    return r, cy - r @ cx


def _rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotation taking unit vector ``a`` to unit vector ``b``."""
    v = np.cross(a, b)
    c = float(a @ b)
    if c < -1 + 1e-9:  # opposite: half a turn about any axis perpendicular to a
        axis = np.cross(a, [1.0, 0, 0] if abs(a[0]) < 0.9 else [0, 1.0, 0])
        axis /= np.linalg.norm(axis)
        return 2 * np.outer(axis, axis) - np.eye(3)
    vx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + vx + vx @ vx / (1 + c)


def farthest_point_centres(points: np.ndarray, cover: float, limit: int) -> np.ndarray:
    """Indices into ``points`` picked by farthest-point sampling (starting nearest the
    centroid) until every point is within ``cover`` of one, or ``limit`` are picked."""
    first = int(np.argmin(np.linalg.norm(points - points.mean(0), axis=1)))
    chosen = [first]
    dist = np.linalg.norm(points - points[first], axis=1)
    while len(chosen) < limit and dist.max() > cover:
        nxt = int(np.argmax(dist))
        chosen.append(nxt)
        dist = np.minimum(dist, np.linalg.norm(points - points[nxt], axis=1))
    return np.array(chosen)


def _thinned(points: np.ndarray, indices: np.ndarray, spacing: float) -> np.ndarray:
    """One of ``indices`` per cube of side ``spacing``."""
    cells = np.floor(points[indices] / spacing).astype(np.int64)
    cells -= cells.min(0)
    span = cells.max(0) + 1
    keys = (cells[:, 0] * span[1] + cells[:, 1]) * span[2] + cells[:, 2]  # one integer per cube
    _, first = np.unique(keys, return_index=True)
    return indices[np.sort(first)]


def patch_descriptors(hks_unit: np.ndarray, members) -> np.ndarray:
    """Mean and variance of ``hks_unit`` (``(n, T)``, each time scaled to [0, 1]) over each
    patch (``members`` a ``(patches, n)`` 0/1 sparse matrix): ``(patches, 2, T)``."""
    counts = np.asarray(members.sum(1)).ravel()[:, None]
    mean = (members @ hks_unit) / counts
    var = np.maximum((members @ hks_unit ** 2) / counts - mean ** 2, 0.0)
    return np.stack([mean, var], axis=1)


def _members(tree, points: np.ndarray, centres: np.ndarray, radius: float, n: int):
    import scipy.sparse as sparse

    balls = tree.query_ball_point(points[centres], radius)
    rows = np.repeat(np.arange(len(centres)), [len(b) for b in balls])
    cols = np.concatenate([np.asarray(b, dtype=np.int64) for b in balls]) if len(balls) else np.zeros(0, np.int64)
    return sparse.csr_matrix((np.ones(len(cols)), (rows, cols)), shape=(len(centres), n)), balls


def _rodrigues(w: np.ndarray) -> np.ndarray:
    """The rotations ``(S, 3, 3)`` of the rotation vectors ``w`` ``(S, 3)``."""
    angle = np.linalg.norm(w, axis=1)
    k = w / np.where(angle > 1e-15, angle, 1.0)[:, None]
    kx = np.zeros((len(w), 3, 3))
    kx[:, 0, 1], kx[:, 0, 2], kx[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
    kx[:, 1, 0], kx[:, 2, 0], kx[:, 2, 1] = k[:, 2], -k[:, 1], k[:, 0]
    return np.eye(3) + np.sin(angle)[:, None, None] * kx + (1 - np.cos(angle))[:, None, None] * (kx @ kx)


def _icp(x: np.ndarray, r: np.ndarray, t: np.ndarray, source_tree, source_points: np.ndarray,
         source_normals: np.ndarray, iterations: int):
    """ICP of ``x`` ``(m, 3)`` onto the source points from each of the ``S`` starts
    ``(r (S, 3, 3), t (S, 3))`` at once: point-to-plane steps (Chen & Medioni 1992,
    linearised rotation), which slide along near-symmetric surfaces far faster than
    point-to-point ones; returns ``(r, t, mean squared closest distance (S,))`` — eq. 7
    with the closest points as the matches. The starts share each iteration's closest-point
    query and 6×6 solves: on a 141k-vertex mesh's 2,322 alignments 18.7 s of CPU one by one."""
    count = len(r)
    for _ in range(iterations):
        moved = np.einsum("sij,mj->smi", r, x) + t[:, None, :]
        _, idx = source_tree.query(moved.reshape(-1, 3))
        y, nrm = source_points[idx].reshape(moved.shape), source_normals[idx].reshape(moved.shape)
        jac = np.concatenate([np.cross(moved, nrm), nrm], axis=2)
        residual = np.einsum("smi,smi->sm", moved - y, nrm)
        jtj = np.einsum("smi,smj->sij", jac, jac)
        damping = 1e-12 * np.trace(jtj, axis1=1, axis2=2)[:, None, None] * np.eye(6)
        step = np.linalg.solve(jtj + damping, -np.einsum("smi,sm->si", jac, residual)[:, :, None])[:, :, 0]
        rot = _rodrigues(step[:, :3])
        r, t = rot @ r, np.einsum("sij,sj->si", rot, t) + step[:, 3:]
        if np.linalg.norm(step, axis=1).max() < 1e-9:
            break
    dist, _ = source_tree.query((np.einsum("sij,mj->smi", r, x) + t[:, None, :]).reshape(-1, 3))
    return r, t, np.mean(dist.reshape(count, len(x)) ** 2, axis=1)


def find_similar_patches(vertices: np.ndarray, normals: np.ndarray, hks_values: np.ndarray, region: np.ndarray,
                         known: np.ndarray, r1: float, neighbours: int):
    """For each target patch centred in ``region`` (a boolean mask), the best-aligned source
    patch among the ``neighbours`` nearest HKS descriptors (per time domain: all times,
    the lower 3/4 and the lower half) of the patches centred on ``known`` vertices at
    least ``2 r1`` from the region (each candidate from two starts, :data:`SCREEN_ITERATIONS`
    ICP steps each; the best refined by :data:`ICP_ITERATIONS` more). Returns ``(matches, source_mask)``: a :class:`Match`
    per target patch, and the known vertices eligible as sources."""
    from scipy.spatial import cKDTree

    n = len(vertices)
    r2 = 2.0 * r1
    lo, hi = hks_values.min(0), hks_values.max(0)
    hks_unit = (hks_values - lo) / np.where(hi > lo, hi - lo, 1.0)
    region_idx = np.flatnonzero(region)
    region_tree = cKDTree(vertices[region_idx])
    dist_to_region, _ = region_tree.query(vertices, distance_upper_bound=r2)
    far = known & ~np.isfinite(dist_to_region)  # known vertices at least r2 from the region
    eligible = known & (region_tree.query(vertices, distance_upper_bound=r1)[0] == np.inf)
    far_idx = np.flatnonzero(far)
    if len(far_idx) == 0:
        return [], eligible
    all_tree = cKDTree(vertices)
    candidates = _thinned(vertices, far_idx, r1 / 3.0)
    targets = region_idx[farthest_point_centres(vertices[region_idx], r1 / 2.0, MAX_TARGETS)]
    members_src, balls_src = _members(all_tree, vertices, candidates, r1, n)
    members_tgt, balls_tgt = _members(all_tree, vertices, targets, r1, n)
    desc = np.concatenate([patch_descriptors(hks_unit, members_src), patch_descriptors(hks_unit, members_tgt)])
    dlo, dhi = desc.min(0), desc.max(0)
    desc = (desc - dlo) / np.where(dhi > dlo, dhi - dlo, 1.0)  # eq. 6: each component scaled to [0, 1]
    desc_src, desc_tgt = desc[: len(candidates)], desc[len(candidates):]
    n_times = hks_values.shape[1]
    domains = [n_times, max(1, (3 * n_times) // 4), max(1, n_times // 2)]
    k = int(min(max(neighbours, 1), len(candidates)))
    chosen = [set() for _ in targets]
    for length in domains:
        tree = cKDTree(desc_src[:, :, :length].reshape(len(candidates), -1))
        _, idx = tree.query(desc_tgt[:, :, :length].reshape(len(targets), -1), k=k)
        for i, row in enumerate(np.atleast_2d(idx.reshape(len(targets), -1))):
            chosen[i].update(int(j) for j in row)
    eligible_idx = np.flatnonzero(eligible)
    source_tree = cKDTree(vertices[eligible_idx])
    source_points, source_normals = vertices[eligible_idx], normals[eligible_idx]
    match_cols = np.unique(np.linspace(0, n_times - 1, min(MATCH_TIMES, n_times)).astype(int))
    hks_match = np.ascontiguousarray(hks_unit[:, match_cols])
    matches = []
    for i, centre in enumerate(targets):
        ball = np.asarray(balls_tgt[i], dtype=np.int64)
        known_ball = ball[known[ball]]
        if len(known_ball) < 10:
            known_ball = ball
        step = max(1, len(known_ball) // ALIGN_POINTS)
        x = vertices[known_ball[::step]]
        x_hks = hks_match[known_ball[::step]]
        t_centroid, t_normal = vertices[ball].mean(0), _unit(normals[ball].sum(0))
        rotations, translations = [], []
        for j in sorted(chosen[i]):
            src = np.asarray(balls_src[j], dtype=np.int64)
            src = src[eligible[src]]
            if len(src) < 3:
                continue
            # start 1: Kabsch on HKS-matched points (the paper); start 2: centroids and mean normals
            sample = src[:: max(1, len(src) // MATCH_POINTS)]
            s_hks = hks_match[sample]
            near = np.argmin((s_hks ** 2).sum(1)[None, :] - 2.0 * x_hks @ s_hks.T, axis=1)
            r, t = kabsch(x, vertices[sample[near]])
            rot = _rotation_between(t_normal, _unit(normals[src].sum(0)))
            rotations += [r, rot]
            translations += [t, vertices[src].mean(0) - rot @ t_centroid]
        if not rotations:
            continue
        r, t, err = _icp(x[::2], np.array(rotations), np.array(translations), source_tree, source_points,
                         source_normals, SCREEN_ITERATIONS)
        best = int(np.argmin(err))
        r, t, err = _icp(x, r[best:best + 1], t[best:best + 1], source_tree, source_points, source_normals,
                         ICP_ITERATIONS)
        r, t, err = r[0], t[0], float(err[0])
        matches.append(Match(int(centre), r, t, err, r @ vertices[centre] + t, len(chosen[i])))
    return matches, eligible


def _unit(v: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(v)
    return v / norm if norm > 0 else np.array([0.0, 0.0, 1.0])

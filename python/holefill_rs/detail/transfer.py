"""Detail transfer (Wang, Hu et al. 2017, §3.5.1, eqs. 9, 10 and 13): every vertex of the
region takes, per IMF, the mean of the IMF at its closest source vertex under each
aligned winning patch that contains it, scaled by ``η_j``; the residue of the smooth
completion is kept.

The IMFs moved are those of the signal per unit area (see :mod:`.recover`), so two
differently sampled regions exchange the same quantity."""

from __future__ import annotations

import numpy as np


#: source vertices that share the transfer to one mapped point (inverse-distance weighted)
INTERPOLATION_NEIGHBOURS = 4


def correspondences(vertices: np.ndarray, region_idx: np.ndarray, matches, eligible_idx: np.ndarray, r1: float):
    """``(targets, sources, weights)``: for each region vertex and each winning patch that
    contains it (the nearest patch where none does), the vertex mapped by the patch's
    rigid map onto the source side, and there its :data:`INTERPOLATION_NEIGHBOURS`
    closest eligible source vertices with inverse-distance weights summing to 1 per
    mapped point — the set ``C(v_i)`` of eq. 9, read between the source vertices rather
    than at the closest one, so that two differently sampled regions do not alias."""
    from scipy.spatial import cKDTree

    tree = cKDTree(vertices[eligible_idx])
    points = vertices[region_idx]
    centres = np.array([vertices[m.centre] for m in matches])
    distance = np.linalg.norm(points[:, None, :] - centres[None, :, :], axis=2)
    inside = distance <= r1
    inside[np.arange(len(points)), np.argmin(distance, axis=1)] = True
    k = int(min(INTERPOLATION_NEIGHBOURS, len(eligible_idx)))
    targets, sources, weights = [], [], []
    for p, m in enumerate(matches):
        rows = np.flatnonzero(inside[:, p])
        dist, idx = tree.query(points[rows] @ m.rotation.T + m.translation, k=k)
        dist, idx = dist.reshape(len(rows), k), idx.reshape(len(rows), k)
        w = 1.0 / np.maximum(dist, 1e-12 * max(r1, 1e-300)) ** 2
        w /= w.sum(1, keepdims=True)
        targets.append(np.repeat(region_idx[rows], k))
        sources.append(eligible_idx[idx.ravel()])
        weights.append(w.ravel())
    return np.concatenate(targets), np.concatenate(sources), np.concatenate(weights)


def transferred_signal(n: int, targets: np.ndarray, sources: np.ndarray, weights: np.ndarray, imfs: np.ndarray,
                       residue: np.ndarray, eta) -> np.ndarray:
    """``f̃`` of eq. 13 at the target vertices (``(n,)``, NaN elsewhere): ``Σ_j η_j Î_j + r``
    with ``Î_j`` the weighted mean of eq. 9 over the correspondences and ``r`` the residue
    (``imfs`` ``(J, n)`` and ``residue`` ``(n,)`` indexed like the mesh)."""
    eta = np.asarray(eta, dtype=np.float64)
    scale = np.zeros(len(imfs))
    scale[: min(len(eta), len(imfs))] = eta[: len(imfs)]
    total = np.bincount(targets, weights=weights * (scale @ imfs)[sources], minlength=n)
    count = np.bincount(targets, weights=weights, minlength=n)
    out = np.full(n, np.nan)
    hit = count > 0
    out[hit] = total[hit] / count[hit] + residue[hit]
    return out

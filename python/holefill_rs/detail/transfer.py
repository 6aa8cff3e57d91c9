"""Detail transfer (Wang, Hu et al. 2017, §3.5.1, eqs. 9, 10 and 13): every vertex of the
region takes, per IMF, the mean of the IMF at its closest source vertex under each
aligned winning patch that contains it, scaled by ``η_j``; the residue of the smooth
completion is kept.

``f = n · δ`` is an integrated quantity (about ``-2 H`` times the vertex's area), so it is
moved as a density: the source value is divided by the source vertex's area and
multiplied by the target vertex's, which keeps the transfer independent of how the two
regions happen to be sampled."""

from __future__ import annotations

import numpy as np


def correspondences(vertices: np.ndarray, region_idx: np.ndarray, matches, eligible_idx: np.ndarray, r1: float):
    """``(targets, sources)`` pairs of vertex indices: for each region vertex, its closest
    eligible source vertex under the map of every winning patch that contains it (the
    nearest patch's map where none does) — the set ``C(v_i)`` of eq. 9."""
    from scipy.spatial import cKDTree

    tree = cKDTree(vertices[eligible_idx])
    points = vertices[region_idx]
    centres = np.array([vertices[m.centre] for m in matches])
    inside = np.linalg.norm(points[:, None, :] - centres[None, :, :], axis=2) <= r1
    nearest = np.argmin(np.linalg.norm(points[:, None, :] - centres[None, :, :], axis=2), axis=1)
    inside[np.arange(len(points)), nearest] = True
    targets, sources = [], []
    for p, m in enumerate(matches):
        rows = np.flatnonzero(inside[:, p])
        _, idx = tree.query(points[rows] @ m.rotation.T + m.translation)
        targets.append(region_idx[rows])
        sources.append(eligible_idx[idx])
    return np.concatenate(targets), np.concatenate(sources)


def transferred_signal(n: int, targets: np.ndarray, sources: np.ndarray, imfs: np.ndarray, residue: np.ndarray,
                       areas: np.ndarray, eta) -> np.ndarray:
    """``f̃`` of eq. 13 at the target vertices (``(n,)``, NaN elsewhere): ``Σ_j η_j Î_j + r``
    with ``Î_j`` the area-density mean of eq. 9 and ``r`` the residue (both ``imfs``
    ``(J, n)`` and ``residue`` ``(n,)`` indexed like the mesh)."""
    eta = np.asarray(eta, dtype=np.float64)
    weights = np.zeros(len(imfs))
    weights[: min(len(eta), len(imfs))] = eta[: len(imfs)]
    density = (weights @ imfs)[sources] / areas[sources]
    total = np.bincount(targets, weights=density, minlength=n)
    count = np.bincount(targets, minlength=n)
    out = np.full(n, np.nan)
    hit = count > 0
    out[hit] = total[hit] / count[hit] * areas[hit] + residue[hit]
    return out

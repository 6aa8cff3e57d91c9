"""Surface reconstruction from the transferred signal (Wang, Hu et al. 2017, §3.5.2, eq. 11):
the region's vertices minimise ``||δ(Ṽ) - δ̃||² + λ² Σ ||ṽ_i - v_i||²`` (``λ = 0.1``) with
the rest of the mesh fixed, ``δ`` the cotangent umbrella operator of eq. 2 on the smooth
completion. The target ``δ̃`` is the smooth completion's own ``δ`` with its normal part
``f`` replaced by ``f̃`` — eq. 11's ``diag(f̃) N`` plus the tangential part of ``δ`` that
the smooth surface already has, so that ``f̃ = f`` gives the smooth surface back exactly."""

from __future__ import annotations

import numpy as np

from ..operators import laplacian

#: weight of the smooth positions (the paper's default)
POSITION_WEIGHT = 0.1


def reconstruct(vertices: np.ndarray, faces: np.ndarray, free: np.ndarray, signal_change: np.ndarray,
                normals: np.ndarray, weight: float = POSITION_WEIGHT) -> np.ndarray:
    """New positions ``(n, 3)``: ``vertices`` with the ``free`` ones (a boolean mask)
    moved so that ``n · δ`` changes by ``signal_change`` (``(n,)``, zero off ``free``) in the
    least-squares sense of eq. 11. One sparse factorisation (SuperLU) of the normal
    equations over the free vertices, solved for the three coordinates."""
    import scipy.sparse as sparse
    from scipy.sparse.linalg import splu

    umbrella = (2.0 * laplacian((vertices, faces))).tocsr()
    free_idx = np.flatnonzero(free)
    rows = np.unique(umbrella[free_idx].indices)  # the free vertices and their 1-rings
    a = umbrella[rows][:, free_idx]
    change = signal_change[rows, None] * normals[rows]
    normal_matrix = (a.T @ a + weight ** 2 * sparse.identity(len(free_idx))).tocsc()
    lu = splu(normal_matrix, permc_spec="MMD_AT_PLUS_A")
    out = vertices.copy()
    out[free_idx] += lu.solve(np.ascontiguousarray(a.T @ change))
    return out

"""The detail signal of a surface: the mean-curvature measure ``f = n · δ`` (Wang, Hu et
al. 2017, eqs. 1-3), with ``δ(v_i) = Σ_j (cot α_ij + cot β_ij) (v_j - v_i)`` over the
1-ring and ``n`` the unit area-weighted vertex normal."""

from __future__ import annotations

import numpy as np

from .. import _core
from ..api import as_arrays, laplacian


def umbrella(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """``δ`` of eq. 2 at every vertex, ``(n, 3)``: the cotangent Laplacian applied to the
    positions, ``Σ_j (cot α_ij + cot β_ij) (v_j - v_i)`` (twice :func:`holefill_rs.laplacian`)."""
    return 2.0 * (laplacian((vertices, faces)) @ vertices)


def mean_curvature_signal(mesh) -> np.ndarray:
    """``f(v_i) = n(v_i) · δ(v_i)`` (eq. 1), ``(n,)`` float64: rotation and translation
    invariant, about ``-2 H`` times the vertex's area with the outward normal (negative on
    bumps, positive in dents)."""
    vertices, faces = as_arrays(mesh)
    normals = _core.vertex_normals(vertices, faces)
    return np.einsum("ij,ij->i", normals, umbrella(vertices, faces))

"""The detail signal of a surface: the mean-curvature measure ``f = n · δ`` (Wang, Hu et
al. 2017, eqs. 1-3), with ``δ(v_i) = Σ_j (cot α_ij + cot β_ij) (v_j - v_i)`` over the
1-ring and ``n`` the unit area-weighted vertex normal."""

from __future__ import annotations

import numpy as np

from .. import _core
from ..arrays import as_arrays
from ..operators import laplacian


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


def signal_areas(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """The area that ``f`` integrates over at each vertex: ``A_i = Σ_j w_ij |v_j - v_i|² / 8``
    (the circumcentric Voronoi area the cotangent weights imply), so that ``f / A`` is
    ``-2 H`` whatever the sampling — exactly so for vertices on a sphere, where
    ``f_i = -4 A_i / R``. Where obtuse triangles make it small or negative (below half the
    mixed Voronoi area of :func:`holefill_rs.mass_matrix`), the mixed area is used."""
    from ..operators import mass_matrix

    lap = laplacian((vertices, faces)).tocoo()
    off = lap.row != lap.col
    rows, cols, w = lap.row[off], lap.col[off], 2.0 * lap.data[off]
    voronoi = np.bincount(rows, weights=w * np.sum((vertices[rows] - vertices[cols]) ** 2, axis=1), minlength=len(vertices)) / 8
    mixed = mass_matrix((vertices, faces)).diagonal()
    return np.where(voronoi > 0.5 * mixed, voronoi, mixed)


def mean_curvature_density(mesh) -> np.ndarray:
    """``f_i / A_i`` (:func:`mean_curvature_signal` over :func:`signal_areas`), about
    ``-2 H``: the signal that detail recovery decomposes, independent of the sampling."""
    vertices, faces = as_arrays(mesh)
    return mean_curvature_signal((vertices, faces)) / signal_areas(vertices, faces)

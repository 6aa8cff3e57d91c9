"""The discrete operators of the core for Python work on meshes (the detail recovery, your
own scripts): the cotangent Laplacian, the lumped mass matrix and harmonic interpolation."""

from __future__ import annotations

import numpy as np

from . import _core
from .arrays import MeshLike, as_arrays
from .errors import MeshError


def _scipy_sparse():
    try:
        import scipy.sparse
    except ImportError:  # pragma: no cover - scipy is a dependency of the package
        raise MeshError("holefill_rs.laplacian and mass_matrix need scipy (pip install scipy)") from None
    return scipy.sparse


def laplacian(mesh: MeshLike) -> "scipy.sparse.csr_matrix":
    """The cotangent Laplacian ``L`` of ``mesh`` as an ``(n, n)`` ``scipy.sparse.csr_matrix``:
    ``L[i, j] = (cot a_ij + cot b_ij) / 2`` for each edge, ``L[i, i] = -sum_j L[i, j]``.

    Symmetric, negative semi-definite, rows summing to zero, so ``L @ f`` vanishes for a
    linear function ``f`` on a flat mesh; with :func:`mass_matrix` ``M``,
    ``spsolve(M, L @ V)`` (or ``(L @ V) / M.diagonal()[:, None]``) is the mean curvature
    normal ``2 H n``, pointing to the concave side. Angles of degenerate triangles count
    as zero cotangent (Pinkall & Polthier 1993; Meyer, Desbrun, Schröder & Barr 2002).
    """
    sparse = _scipy_sparse()
    vertices, faces = as_arrays(mesh)
    rows, cols, values = _core.laplacian_triplets(vertices, faces)
    n = len(vertices)
    return sparse.csr_matrix((values, (rows, cols)), shape=(n, n))


def harmonic_interpolation(mesh: MeshLike, fixed: np.ndarray, values: np.ndarray) -> np.ndarray:
    """``values`` (``(n,)`` or ``(n, k)``) kept where the boolean ``fixed`` ``(n,)`` is true
    and, at the other vertices, the harmonic extension of the fixed ones over the faces:
    ``L u = 0`` with the cotangent Laplacian (Pinkall & Polthier 1993), its weights clamped
    positive as the fairing clamps them, so every value is a convex combination of fixed
    ones. One sparse Cholesky solve for all columns, over the faces around the free
    vertices only. How fill gives colours and scalars to new vertices. Returns float64 in
    the shape of ``values``; a free vertex without a path to a fixed one raises
    :class:`MeshError`."""
    vertices, faces = as_arrays(mesh)
    fixed = np.asarray(fixed)
    if fixed.shape != (len(vertices),) or fixed.dtype != np.bool_:
        raise MeshError(f"fixed must be a boolean array of shape ({len(vertices)},), got {fixed.dtype} {fixed.shape}")
    try:
        values = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise MeshError(f"values are not numeric: {exc}") from None
    if values.ndim not in (1, 2) or len(values) != len(vertices):
        raise MeshError(f"values must have shape ({len(vertices)},) or ({len(vertices)}, k), got {values.shape}")
    columns = np.ascontiguousarray(values.reshape(len(vertices), -1))
    return _core.harmonic_interpolation(vertices, faces, np.ascontiguousarray(fixed), columns).reshape(values.shape)


def mass_matrix(mesh: MeshLike) -> "scipy.sparse.csr_matrix":
    """The lumped mass matrix of ``mesh``: a diagonal ``(n, n)`` ``scipy.sparse.csr_matrix``
    holding each vertex's mixed Voronoi area (Meyer et al. 2002: Voronoi regions inside
    non-obtuse triangles, half/quarter splits of obtuse ones). Its entries sum to the
    surface area."""
    sparse = _scipy_sparse()
    vertices, faces = as_arrays(mesh)
    areas = _core.voronoi_areas(vertices, faces)
    return sparse.diags(areas, format="csr")

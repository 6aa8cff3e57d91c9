"""The Heat Kernel Signature (Sun, Ovsjanikov & Guibas 2009; eq. 5 of Wang, Hu et al. 2017):
``h_t(x) = Σ_i exp(-λ_i t) φ_i(x)²`` over the smallest eigenpairs of the cotangent
Laplace-Beltrami problem ``-L φ = λ M φ`` (``M`` the lumped Voronoi mass matrix, the
``φ_i`` ``M``-orthonormal), at times log-spaced over ``[4 ln 10 / λ_k, 4 ln 10 / λ_2]``."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..arrays import as_arrays
from ..operators import laplacian, mass_matrix
from ..errors import MeshError

#: eigenpairs and times by default. The paper takes k = 300; ARPACK's time grows with k
#: and the size: on armadillo (25k vertices) 3.1-3.6 s of CPU for 100, 19 s for 300. What
#: 300 changes there: within the times of k = 100 the signature differs by 1e-4 (relative,
#: at the smallest time, the most affected); it adds times down to a third of the
#: smallest; on the 1 % hole of the benchmark the same five winning sources (two moved by
#: 0.05 units), alignment error 0.8118 against 0.8120, Chamfer without the check 0.54601
#: against 0.54603, and the check of the prediction on the edge either way (gain -0.006
#: against +0.001). 100 keeps one hole in armadillo within 10 s; above LARGE_MESH
#: vertices LARGE_MESH_EIGENPAIRS keep a 141k-vertex model within a minute.
EIGENPAIRS = 100
LARGE_MESH = 50_000
LARGE_MESH_EIGENPAIRS = 50
TIMES = 100


@dataclass
class HKS:
    """``values`` ``(n, len(times))``, the ``times``, and the ``eigenvalues`` used."""

    values: np.ndarray
    times: np.ndarray
    eigenvalues: np.ndarray


def laplace_eigenpairs(vertices: np.ndarray, faces: np.ndarray, k: int):
    """The ``k`` smallest eigenpairs ``(λ ascending, φ (n, k))`` of ``-L φ = λ M φ`` by
    ARPACK in shift-invert mode around a small negative shift (one sparse LU)."""
    from scipy.sparse.linalg import eigsh

    lap = laplacian((vertices, faces))
    mass = mass_matrix((vertices, faces))
    area = float(mass.diagonal().sum())
    if area <= 0:
        raise MeshError("the mesh has no area")
    n = len(vertices)
    k = int(min(k, n - 2))
    if k < 2:
        raise MeshError(f"too few vertices ({n}) for a heat kernel signature")
    sigma = -1e-3 * 4 * np.pi / area  # below the spectrum: -L - σM is positive definite
    rng = np.random.default_rng(0)  # a fixed start vector: the same mesh gives the same HKS
    values, vectors = eigsh(-lap, k=k, M=mass, sigma=sigma, which="LM", v0=rng.standard_normal(n))
    order = np.argsort(values)
    return np.maximum(values[order], 0.0), vectors[:, order]


def hks(mesh, k: Optional[int] = None, times: int = TIMES) -> HKS:
    """The heat kernel signature of every vertex of ``mesh`` at ``times`` times log-spaced
    over ``[4 ln 10 / λ_k, 4 ln 10 / λ_2]`` from the ``k`` smallest eigenpairs (``λ_2`` the
    first non-zero eigenvalue; ``k`` by default :data:`EIGENPAIRS`, or
    :data:`LARGE_MESH_EIGENPAIRS` above :data:`LARGE_MESH` vertices). Returns :class:`HKS`."""
    vertices, faces = as_arrays(mesh)
    if k is None:
        k = EIGENPAIRS if len(vertices) <= LARGE_MESH else LARGE_MESH_EIGENPAIRS
    if times < 1:
        raise MeshError(f"times must be >= 1, got {times}")
    eigenvalues, vectors = laplace_eigenpairs(vertices, faces, k)
    positive = eigenvalues[eigenvalues > 1e-8 * eigenvalues[-1]]
    if len(positive) == 0:
        raise MeshError("the Laplacian has no positive eigenvalue among the smallest ones")
    t = np.geomspace(4 * np.log(10) / eigenvalues[-1], 4 * np.log(10) / positive[0], times)
    values = (vectors ** 2) @ np.exp(-np.outer(eigenvalues, t))
    return HKS(values, t, eigenvalues)

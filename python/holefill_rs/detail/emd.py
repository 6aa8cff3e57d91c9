"""Empirical Mode Decomposition of a signal on a surface (Wang, Hu et al. 2017, Algorithm 2;
Wang et al. 2012 "EMD on surfaces"): sifting with upper and lower envelopes that are the
biharmonic interpolations of the signal's local maxima and minima over 1-rings.

Stopping rules. A sift ``t_k = t_{k-1} - (U + L)/2`` is accepted as an IMF when the
Cauchy-type standard deviation ``SD = Σ (t_{k-1} - t_k)^2 / Σ t_{k-1}^2`` falls to
``sd_threshold`` (0.2, Huang et al. 1998 suggest 0.2-0.3) or after ``max_sifts`` (10) sifts.
The decomposition stops after ``imfs`` IMFs, or earlier when the residue has fewer than
``min_extrema`` (3) local maxima or minima (it is then a trend, not an oscillation).
``f = Σ I_j + r`` holds to round-off by construction (``r = f - Σ I_j``)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from ..arrays import as_arrays
from ..operators import laplacian, mass_matrix
from ..errors import MeshError

#: Cauchy-type SD below which a sift is an IMF, and the cap on sifts per IMF
SD_THRESHOLD = 0.2
MAX_SIFTS = 10
#: fewer local maxima or minima than this and the residue is a trend
MIN_EXTREMA = 3


@dataclass
class EMDResult:
    """``imfs`` ``(J, n)``, ``residue`` ``(n,)`` with ``signal == imfs.sum(0) + residue``;
    ``sifts[j]`` the number of sifts of IMF ``j``; ``stop`` why the decomposition ended."""

    imfs: np.ndarray
    residue: np.ndarray
    sifts: list = field(default_factory=list)
    stop: str = ""


def vertex_adjacency(n: int, faces: np.ndarray):
    """The symmetric 1-ring adjacency of the vertices as a boolean ``scipy.sparse.csr_matrix``."""
    import scipy.sparse as sparse

    i = faces[:, [0, 1, 2, 1, 2, 0]].ravel()
    j = faces[:, [1, 2, 0, 0, 1, 2]].ravel()
    a = sparse.csr_matrix((np.ones(len(i), dtype=bool), (i, j)), shape=(n, n))
    a.sum_duplicates()
    return a


def local_extrema(adjacency, t: np.ndarray):
    """Boolean masks ``(maxima, minima)``: vertices whose value is strictly above (below)
    every 1-ring neighbour's. Vertices without neighbours are neither."""
    indptr, indices = adjacency.indptr, adjacency.indices
    has = np.diff(indptr) > 0
    starts = indptr[:-1][has]
    values = t[indices]
    upper = np.full(len(t), np.inf)
    lower = np.full(len(t), -np.inf)
    upper[has] = np.maximum.reduceat(values, starts)
    lower[has] = np.minimum.reduceat(values, starts)
    return has & (t > upper), has & (t < lower)


class BiharmonicInterpolator:
    """Biharmonic interpolation on a mesh: the ``u`` minimising ``uᵀ L M⁻¹ L u`` with
    ``u = values`` at the constrained vertices (the envelope of Algorithm 2), solved on the
    free block. Up to :data:`DIRECT_LIMIT` free vertices by a sparse LU (SuperLU, minimum
    degree on ``AᵀA``), whose cost does not depend on how few extrema there are; above it
    by conjugate gradients with a Jacobi preconditioner to a relative residual of 1e-10,
    started from ``start`` (the previous sift's envelope), whose iterations grow as the
    extrema thin out but whose cost grows linearly with the size (the LU's fill-in is that
    of the 2-ring). Measured, the 12 envelopes of 3 IMFs: on armadillo's 1 % hole (3,358
    vertices) 0.94 s of CPU by CG and 0.3 s by LU; on a 1 % hole in a 141k-vertex mesh
    (30,877 vertices) 16 s by CG and 63 s by LU (2-8 s each); the solutions agree to
    5e-9. A tiny mass term keeps a component without constraints solvable."""

    #: free vertices up to which the envelope is solved by a sparse LU (between the two
    #: sizes measured above)
    DIRECT_LIMIT = 10_000
    #: CG iterations before the LU fallback
    MAX_ITERATIONS = 20000

    def __init__(self, vertices: np.ndarray, faces: np.ndarray):
        import scipy.sparse as sparse

        lap = laplacian((vertices, faces)).tocsc()
        mass = mass_matrix((vertices, faces)).diagonal()
        mass = np.where(mass > 0, mass, max(mass.max(initial=0.0), 1e-300) * 1e-12)
        self.q = (lap @ sparse.diags(1.0 / mass) @ lap).tocsr()
        scale = abs(self.q.diagonal()).mean() if self.q.nnz else 1.0
        self.regulariser = sparse.diags(mass / mass.mean() * scale * 1e-12).tocsr()

    def __call__(self, constrained: np.ndarray, values: np.ndarray, start: Optional[np.ndarray] = None) -> np.ndarray:
        from scipy.sparse.linalg import LinearOperator, cg, splu

        free = ~constrained
        out = np.array(values, dtype=np.float64)
        if not free.any():
            return out
        q_free = self.q[free]
        a = (q_free[:, free] + self.regulariser[free][:, free]).tocsr()
        rhs = -(q_free[:, constrained] @ values[constrained])
        if not np.any(rhs):
            out[free] = 0.0
            return out
        if a.shape[0] <= self.DIRECT_LIMIT:
            out[free] = splu(a.tocsc(), permc_spec="MMD_AT_PLUS_A").solve(rhs)
            return out
        diagonal = a.diagonal()
        jacobi = LinearOperator(a.shape, matvec=lambda y: y / diagonal, dtype=np.float64)
        if start is None:
            first = np.full(int(free.sum()), values[constrained].mean() if constrained.any() else 0.0)
        else:
            first = np.asarray(start, dtype=np.float64)[free]
        solution, info = cg(a, rhs, x0=first, rtol=1e-10, maxiter=self.MAX_ITERATIONS, M=jacobi)
        if info != 0:
            solution = splu(a.tocsc(), permc_spec="MMD_AT_PLUS_A").solve(rhs)
        out[free] = solution
        return out


def emd(mesh, signal=None, imfs: int = 3, *, sd_threshold: float = SD_THRESHOLD, max_sifts: int = MAX_SIFTS,
        min_extrema: int = MIN_EXTREMA) -> EMDResult:
    """Decomposes ``signal`` (``(n,)``; default the mean-curvature measure per unit area
    :func:`holefill_rs.detail.mean_curvature_density`, what detail recovery decomposes) on ``mesh`` into at most ``imfs``
    intrinsic mode functions and a residue (Algorithm 2 of Wang, Hu et al. 2017; the
    stopping rules are in this module's doc)."""
    from .signal import mean_curvature_density

    vertices, faces = as_arrays(mesh)
    n = len(vertices)
    if imfs < 1:
        raise MeshError(f"imfs must be >= 1, got {imfs}")
    if signal is None:
        signal = mean_curvature_density((vertices, faces))
    try:
        signal = np.asarray(signal, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise MeshError(f"signal is not numeric: {exc}") from None
    if signal.shape != (n,):
        raise MeshError(f"signal must have shape ({n},), got {signal.shape}")
    if not np.all(np.isfinite(signal)):
        raise MeshError("signal has non-finite values")
    if n == 0 or len(faces) == 0:
        return EMDResult(np.zeros((0, n)), signal.copy(), [], "empty mesh")
    adjacency = vertex_adjacency(n, faces)
    envelope = BiharmonicInterpolator(vertices, faces)
    found, sifts, stop = [], [], f"{imfs} IMFs"
    residue = signal.copy()
    while len(found) < imfs:
        maxima, minima = local_extrema(adjacency, residue)
        if maxima.sum() < min_extrema or minima.sum() < min_extrema:
            stop = "residue is a trend (too few extrema)"
            break
        t = residue.copy()
        k = 0
        upper = lower = None
        while k < max_sifts:
            maxima, minima = local_extrema(adjacency, t)
            if maxima.sum() < min_extrema or minima.sum() < min_extrema:
                break
            upper, lower = envelope(maxima, t, upper), envelope(minima, t, lower)
            mean = 0.5 * (upper + lower)
            sd = float(np.sum(mean ** 2) / max(np.sum(t ** 2), 1e-300))
            t = t - mean
            k += 1
            if sd <= sd_threshold:
                break
        found.append(t)
        sifts.append(k)
        residue = signal - np.sum(found, axis=0)
    return EMDResult(np.array(found).reshape(len(found), n), residue, sifts, stop)

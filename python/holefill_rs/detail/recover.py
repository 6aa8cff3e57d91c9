"""Multi-scale detail recovery of filled regions (Wang, Hu et al. 2017, Algorithm 1): the
smooth completion's mean-curvature signal is decomposed by EMD, each region's most
similar patches are found by their HKS descriptors and rigid alignment, their IMFs are
transferred and the region is rebuilt from the new signal, then validated.

Patch radius ``r1`` (when not given): with ``d`` the largest distance from a region vertex
to the region's border and ``e`` the mean edge length around it,
``r1 = max(2 d, d + 4 e)`` — a patch centred anywhere in the region reaches well into the
known surface around it, which is what its alignment is measured on.

The signal decomposed and transferred is ``f = n · δ`` (eq. 1) per unit area, ``f_i / A_i``
with ``A_i`` the area the cotangent weights integrate over
(:func:`.signal.signal_areas`): about ``-2 H``. The paper decomposes ``f`` itself, which on
irregular meshes — every refined fill is one — mostly varies with the vertex areas: on a
sphere ``f_i = -4 A_i / R`` exactly, so its IMFs are the sampling pattern, and moving them
to another sampling writes that pattern into the geometry. Per unit area the sphere's
signal is constant. The reconstruction (eq. 11) asks for the change times ``A_i``.

EMD runs on the part of the mesh the transfer reads and writes — the vertices within
``r1 / 2`` of the region or of the source vertices it copies from — rather than on the whole
surface as in the paper (the decomposition is local; README "Detail recovery" gives what
that costs against the whole-mesh EMD)."""

from __future__ import annotations

import time
from typing import Optional

import numpy as np

from .. import _core
from ..arrays import as_arrays, like
from ..errors import MeshError
from .emd import emd
from .hks import hks
from .reconstruct import reconstruct
from .search import find_similar_patches
from .signal import mean_curvature_density, signal_areas
from .transfer import correspondences, transferred_signal

#: EMD runs on the vertices within this many r1 of the region, its ring and their sources
EMD_MARGIN = 0.5
#: share of the vertices taken as k nearest descriptors (the paper's 0.1 %), at least this many
NEIGHBOUR_SHARE = 0.001
MIN_NEIGHBOURS = 8


def _regions_from(region, n_vertices: int, faces: np.ndarray):
    """The regions to recover as a list of ``(hole index or None, vertex indices)``."""
    from ..reports import FillReport

    if isinstance(region, FillReport):
        start, found = region.input_vertices, []
        for h in region.holes:
            if h.status == "filled":
                found.append((h.index, np.arange(start, start + h.new_vertices)))
                start += h.new_vertices
        if start != n_vertices:
            raise MeshError(f"the fill report accounts for {start} vertices, the mesh has {n_vertices}")
        return [(i, idx) for i, idx in found if len(idx)]
    mask = np.asarray(region)
    if mask.shape != (n_vertices,) or mask.dtype != np.bool_:
        raise MeshError(f"region must be a fill report or a boolean mask of shape ({n_vertices},), "
                        f"got {mask.dtype} {mask.shape}")
    import scipy.sparse as sparse
    from scipy.sparse.csgraph import connected_components

    idx = np.flatnonzero(mask)
    if len(idx) == 0:
        return []
    local = np.full(n_vertices, -1)
    local[idx] = np.arange(len(idx))
    edges = faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    edges = local[edges]
    edges = edges[(edges >= 0).all(1)]
    graph = sparse.csr_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(len(idx), len(idx)))
    _, labels = connected_components(graph, directed=False)
    return [(None, idx[labels == c]) for c in range(labels.max() + 1)]


def patch_radius(vertices: np.ndarray, faces: np.ndarray, region_idx: np.ndarray, unknown: np.ndarray) -> float:
    """``r1 = max(2 d, d + 4 e)`` (see the module doc)."""
    from scipy.spatial import cKDTree

    touching = faces[np.isin(faces, region_idx).any(1)]
    border = np.unique(touching[~unknown[touching]])
    if len(border) == 0:
        raise MeshError("a region to recover has no known vertex around it")
    d = float(cKDTree(vertices[border]).query(vertices[region_idx])[0].max())
    e = float(np.linalg.norm(vertices[touching] - vertices[np.roll(touching, 1, axis=1)], axis=2).mean())
    return max(2 * d, d + 4 * e)


def _submesh(faces: np.ndarray, keep: np.ndarray):
    """``(faces reindexed, vertex indices)`` of the faces with all corners in ``keep``."""
    sub = faces[keep[faces].all(1)]
    idx = np.unique(sub)
    local = np.full(len(keep), -1)
    local[idx] = np.arange(len(idx))
    return local[sub], idx


def _face_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    return np.cross(vertices[faces[:, 1]] - vertices[faces[:, 0]], vertices[faces[:, 2]] - vertices[faces[:, 0]])


def recover_detail(mesh, region, *, eta=(1.0, 1.0, 1.0), radius: Optional[float] = None, imfs: int = 3,
                   eigenpairs: Optional[int] = None):
    """Recovers the surface detail of ``region`` of ``mesh`` from the most similar parts of
    the same surface and returns ``(mesh, reports)``: the mesh with only the region's
    vertices moved, and per region (a connected part of a boolean vertex mask, or a filled
    hole of a :class:`holefill_rs.FillReport`) a dictionary with ``status`` (``"recovered"``
    or ``"kept_smooth"`` and then ``reason``), ``hole``, ``vertices``, ``radius`` (r1),
    ``imfs`` and ``sifts`` of the EMD, ``target_centre`` (the region vertex nearest its
    centroid) and ``source_centre`` (where its winning patch maps it), ``source_centres``
    (the same for every target patch), ``alignment_error`` (RMS over the matched patches),
    ``target_patches``, ``candidates``, ``prediction_gain`` (how much better than no detail
    the transfer predicts the known surface around the region: at or below 0 the smooth
    patch stays), and ``seconds`` and ``cpu_seconds`` (the process's CPU time, the one to
    compare on a shared machine) per stage.

    ``eta`` weights the IMFs (eq. 13; ``(1, 1, 1)`` transfers them as found, larger values
    enhance, smaller smooth), ``radius`` overrides r1, ``imfs`` is the number of IMFs and
    ``eigenpairs`` the number of Laplace eigenpairs of the HKS (default: see :func:`.hks.hks`).
    """
    vertices, faces = as_arrays(mesh)
    n = len(vertices)
    eta = tuple(float(x) for x in eta)
    if not all(np.isfinite(eta)):
        raise MeshError(f"eta must be finite numbers, got {eta}")
    if radius is not None and not (np.isfinite(radius) and radius > 0):
        raise MeshError(f"detail radius must be a positive number, got {radius}")
    regions = _regions_from(region, n, faces)
    if not regions:
        return like(mesh, vertices, faces), []
    unknown = np.zeros(n, dtype=bool)
    for _, idx in regions:
        unknown[idx] = True
    hks_clock = _StageClock({}, {})
    signature = hks((vertices, faces), k=eigenpairs)
    hks_clock.stop("hks")
    areas = signal_areas(vertices, faces)
    signal = mean_curvature_density((vertices, faces))
    normals = _core.vertex_normals(vertices, faces)
    intersections_before = _core.self_intersections(vertices, faces)
    out = vertices.copy()
    reports = []
    for hole, idx in regions:
        reports.append(_recover_region(out, faces, hole, idx, unknown, signature.values, signal, normals, areas,
                                       intersections_before, eta, radius, imfs, hks_clock))
    return like(mesh, out, faces), reports


class _StageClock:
    """Wall and CPU seconds per stage, written into the ``seconds`` and ``cpu_seconds``
    dictionaries of a report: :meth:`stop` ends the stage begun by the last :meth:`start`
    (or the clock's creation)."""

    def __init__(self, seconds: dict, cpu_seconds: dict):
        self.seconds, self.cpu_seconds = seconds, cpu_seconds
        self.start()

    def start(self) -> None:
        self.wall, self.cpu = time.perf_counter(), time.process_time()

    def stop(self, stage: str) -> None:
        self.seconds[stage] = round(time.perf_counter() - self.wall, 4)
        self.cpu_seconds[stage] = round(time.process_time() - self.cpu, 4)


def _recover_region(out, faces, hole, region_idx, unknown, hks_values, signal, normals, areas, intersections_before,
                    eta, radius, imfs, hks_clock) -> dict:
    """Recovers one region in place in ``out`` (or leaves it) and returns its report."""
    from scipy.spatial import cKDTree

    n = len(out)
    clock = _StageClock(dict(hks_clock.seconds), dict(hks_clock.cpu_seconds))
    seconds = clock.seconds
    report = {"hole": hole, "vertices": int(len(region_idx)), "status": "kept_smooth", "reason": None,
              "radius": None, "imfs": 0, "sifts": [], "target_centre": None, "source_centre": None,
              "source_centres": [], "alignment_error": None, "prediction_gain": None,
              "target_patches": 0, "candidates": 0, "seconds": seconds,
              "cpu_seconds": clock.cpu_seconds}
    clock.start()
    r1 = float(radius) if radius is not None else patch_radius(out, faces, region_idx, unknown)
    report["radius"] = r1
    mask = np.zeros(n, dtype=bool)
    mask[region_idx] = True
    neighbours = max(MIN_NEIGHBOURS, int(round(NEIGHBOUR_SHARE * n)))
    held_out = _held_out_band(out, region_idx, unknown, r1)
    fit = ~unknown
    fit[held_out] = False  # the alignment does not see the band its prediction is checked on
    matches, eligible = find_similar_patches(out, normals, hks_values, mask, fit, r1, neighbours)
    clock.stop("search")
    if not matches:
        report["reason"] = "no source patch: no known surface at least 2 r1 away from the region"
        return report
    report["target_patches"] = len(matches)
    report["candidates"] = int(sum(m.candidates for m in matches))
    report["target_centre"] = out[matches[0].centre].tolist()  # the region vertex nearest its centroid
    report["source_centre"] = matches[0].source_centre.tolist()
    report["source_centres"] = [m.source_centre.tolist() for m in matches]
    report["alignment_error"] = float(np.sqrt(np.mean([m.error for m in matches])))

    clock.start()
    # the signal is transferred to the region and the fixed ring around it, whose umbrella
    # rows see the region's positions too (eq. 11 over the region's rows and the ring's)
    ring = np.unique(faces[mask[faces].any(1)])
    targets, sources, weights = correspondences(out, ring, matches, np.flatnonzero(eligible), r1)
    used = np.unique(np.concatenate([ring, sources]))
    dist, _ = cKDTree(out[used]).query(out, distance_upper_bound=EMD_MARGIN * r1)
    sub_faces, sub_idx = _submesh(faces, np.isfinite(dist))
    decomposition = emd((out[sub_idx], sub_faces), signal[sub_idx], imfs)
    clock.stop("emd")
    report["imfs"] = int(len(decomposition.imfs))
    report["sifts"] = [int(s) for s in decomposition.sifts]
    report["emd_vertices"] = int(len(sub_idx))

    clock.start()
    full_imfs = np.zeros((len(decomposition.imfs), n))
    full_imfs[:, sub_idx] = decomposition.imfs
    full_residue = np.zeros(n)
    full_residue[sub_idx] = decomposition.residue
    new_signal = transferred_signal(n, targets, sources, weights, full_imfs, full_residue, eta)
    change = np.zeros(n)
    change[ring] = (new_signal[ring] - signal[ring]) * areas[ring]
    gain = _prediction_gain(out, held_out, matches, eligible, r1, full_imfs, eta)
    report["prediction_gain"] = gain
    clock.stop("transfer")
    if not gain > 0:
        report["reason"] = (f"the source's detail does not predict the known surface around the hole "
                            f"(gain {gain:.2f}, must be > 0)")
        return report

    clock.start()
    detailed = reconstruct(out, faces, mask, change, normals)
    clock.stop("reconstruct")

    clock.start()
    reason = _validation_failure(out, detailed, faces, mask, intersections_before)
    clock.stop("validate")
    if reason is not None:
        report["reason"] = reason
        return report
    out[region_idx] = detailed[region_idx]
    report["status"] = "recovered"
    return report


#: the known band around a region held out of the alignment, in r1
HELD_OUT_BAND = 0.25


def _held_out_band(vertices, region_idx, unknown, r1) -> np.ndarray:
    """The known vertices within ``HELD_OUT_BAND * r1`` of the region."""
    from scipy.spatial import cKDTree

    dist, _ = cKDTree(vertices[region_idx]).query(vertices, distance_upper_bound=HELD_OUT_BAND * r1)
    return np.flatnonzero(np.isfinite(dist) & ~unknown)


def _prediction_gain(vertices, band, matches, eligible, r1, imfs, eta) -> float:
    """How well the transfer predicts the detail where it is known but was not used: on the
    known ``band`` around the region, held out of the alignment, ``1 - ||I - Î||² / ||I||²``
    with ``I`` the band's own (eta-weighted) IMFs and ``Î`` those the winning patches give
    it. Above 0 the source's detail predicts the surface around the hole better than none
    — the smooth patch's prediction; at or below 0 it does not, and the smooth patch stays."""
    if len(band) == 0:
        return float("nan")
    targets, sources, weights = correspondences(vertices, band, matches, np.flatnonzero(eligible), r1)
    zero = np.zeros(len(vertices))
    predicted = transferred_signal(len(vertices), targets, sources, weights, imfs, zero, eta)[band]
    weight = np.zeros(len(imfs))
    weight[: min(len(eta), len(imfs))] = np.asarray(eta, dtype=np.float64)[: len(imfs)]
    actual = (weight @ imfs)[band]
    energy = float(np.sum(actual ** 2))
    return float(1.0 - np.sum((actual - predicted) ** 2) / energy) if energy > 0 else float("nan")


def _validation_failure(smooth, detailed, faces, mask, intersections_before: int) -> Optional[str]:
    """Why the detailed region is refused (non-finite positions, a fold against the smooth
    patch, a new self-intersection), or ``None``."""
    if not np.all(np.isfinite(detailed)):
        return "the reconstruction is not finite"
    around = faces[mask[faces].any(1)]
    before, after = _face_normals(smooth, around), _face_normals(detailed, around)
    folds = int(np.sum(np.einsum("ij,ij->i", before, after) <= 0))
    if folds:
        return f"the detailed patch folds: {folds} face(s) turn against the smooth patch"
    crossings = _core.self_intersections(detailed, faces)
    if crossings > intersections_before:
        return f"the detailed patch adds {crossings - intersections_before} self-intersecting face pair(s)"
    return None

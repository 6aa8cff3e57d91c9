"""Completion with a trained MU-GAN: one patch (:func:`complete_patch`) or a whole cloud
(:func:`fill_point_cloud`, the paper's Algorithm 2: find the holes, complete the patch
around each, merge only the points that fall into the hole)."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Callable, List, Optional, Tuple

import numpy as np
import torch

from .. import _core
from ..errors import MeshError
from .data import normalise
from .train import Model, load_model

#: the model shipped inside the package (see docs/LEARNED.md for its recipe)
SHIPPED_MODEL = Path(__file__).with_name("mugan.pt")
#: fewer points than this cannot be completed (too few to find neighbourhoods in)
MIN_POINTS = 16
#: N, the points of a patch around a hole (the paper's default)
PATCH_POINTS = 2048


@lru_cache(maxsize=1)
def default_model() -> Model:
    """The shipped model, loaded once."""
    if not SHIPPED_MODEL.exists():
        raise MeshError(f"the shipped completion model is missing ({SHIPPED_MODEL}); train one with "
                        "`holefill learn train`")
    return load_model(SHIPPED_MODEL)


#: a batch of generator inputs ``(m, size, 3)`` and what turns its outputs ``(m, r size, 3)`` into points
Pass = Tuple[np.ndarray, Callable[[np.ndarray], np.ndarray]]


def _generate(model: Model, passes: List[Pass]) -> List[np.ndarray]:
    """Runs the passes' inputs through the generator in evaluation mode (batch norms by
    their running statistics, so every input is upsampled on its own) - the inputs of one
    size in one batch - and returns each pass's points."""
    if model.generator.training:   # a model fresh from training; without walking the modules otherwise
        model.generator.eval()
    outputs: List[Optional[np.ndarray]] = [None] * len(passes)
    for size in {inputs.shape[1] for inputs, _ in passes}:
        same = [j for j, (inputs, _) in enumerate(passes) if inputs.shape[1] == size]
        batch = np.concatenate([passes[j][0] for j in same]).astype(np.float32)
        with torch.inference_mode():
            out = model.generator(torch.from_numpy(batch)).numpy()
        for j, part in zip(same, np.split(out, np.cumsum([len(passes[j][0]) for j in same])[:-1])):
            outputs[j] = passes[j][1](part)
    return outputs


def check_points(points, what: str = "points") -> np.ndarray:
    """``points`` as float64 ``(n, 3)``; :class:`MeshError` when empty, not finite, of the
    wrong shape or fewer than :data:`MIN_POINTS`."""
    try:
        pts = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError):
        raise MeshError(f"{what} must be numbers of shape (n, 3)") from None
    if pts.size == 0:
        raise MeshError(f"{what} are empty")
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise MeshError(f"{what} must have shape (n, 3), got {pts.shape}")
    if not np.isfinite(pts).all():
        raise MeshError(f"{what} have a non-finite coordinate (row {int(np.argmin(np.isfinite(pts).all(1)))})")
    if len(pts) < MIN_POINTS:
        raise MeshError(f"{what}: {len(pts)} point(s), at least {MIN_POINTS} are needed")
    return np.ascontiguousarray(pts)


#: input points per neighbourhood of :func:`upsample_locally` over the points it upsamples
#: (the neighbourhood's margin of context around its block; docs/LEARNED.md, "Inference time")
NEIGHBOURHOOD_COVER = 1.5
#: a point of the whole-patch completion is added to the local upsampling where it is farther
#: than this many times the upsampling's point spacing from every one of its points
#: (in CD 0.5 measured better than 1.0; 0.25 lowers CD further but raises EMD, docs/LEARNED.md)
HOLE_SPACING = 0.5


def _spacing(points: np.ndarray) -> float:
    """The median distance of a point to its nearest other point."""
    return float(np.median(np.linalg.norm(points[_core.k_nearest(points, points, 2)[:, 1]] - points, axis=1)))


def complete_in_parts(points, model: Optional[Model] = None, seed: int = 0) -> np.ndarray:
    """The whole patch completed ``(r n, 3)`` (r = 2): ``points`` ``(n, 3)`` normalised to the
    unit sphere (the result moved back) and, where larger than the model's training input,
    split at random into nearly equal parts of at most that size - each a sparser sample of
    the same patch, as in training - whose completions are united. This fills the hole (the
    model sees it within its patch as in training), but a part's new points are only as
    precise as the part's sparse spacing. ``seed`` fixes the split."""
    model = model or default_model()
    return _generate(model, [_parts_pass(check_points(points), model, seed)])[0]


def _parts_pass(pts: np.ndarray, model: Model, seed: int) -> Pass:
    """The generator pass of :func:`complete_in_parts`."""
    normalised, centre, scale = normalise(pts)
    n = len(pts)
    parts = max(1, math.ceil(n / model.input_points))
    size = math.ceil(n / parts)
    order = np.random.default_rng(seed).permutation(n)
    # pad the last parts by repeating their own points; the outputs of padding are dropped
    padded = np.concatenate([order, order[: parts * size - n]]).reshape(size, parts).T
    r = model.network.ratio
    keep = np.zeros((size, parts), dtype=bool).reshape(-1)
    keep[:n] = True
    keep = keep.reshape(size, parts).T                                  # which slots are real inputs

    def points_of(out: np.ndarray) -> np.ndarray:                       # out (parts, r size, 3)
        return out.astype(np.float64).reshape(parts, size, r, 3)[keep].reshape(-1, 3) * scale + centre
    return normalised[padded], points_of


def compact_blocks(points: np.ndarray, count: int) -> List[np.ndarray]:
    """The indices of ``points`` ``(n, 3)`` split into ``count`` compact blocks of nearly
    equal size (``n / count``, rounded): cuts at the matching rank along the principal
    direction, recursively (the leaves of a balanced k-d tree with principal-axis splits)."""
    blocks, stack = [], [(np.arange(len(points)), count)]
    while stack:
        index, parts = stack.pop()
        if parts == 1:
            blocks.append(index)
            continue
        p = points[index] - points[index].mean(0)
        along = p @ np.linalg.eigh(p.T @ p)[1][:, 2]
        left = parts // 2
        cut = round(len(index) * left / parts)
        order = np.argpartition(along, cut)
        stack += [(index[order[:cut]], left), (index[order[cut:]], parts - left)]
    return blocks


def upsample_locally(points, model: Optional[Model] = None) -> np.ndarray:
    """``points`` ``(n, 3)`` upsampled ``(r n, 3)`` neighbourhood by neighbourhood, at the
    point density the model was trained on (as PU-Net/PU-GAN apply a patch-trained network
    to a large cloud): the points split into compact blocks (:func:`compact_blocks`) of
    ``model.input_points / NEIGHBOURHOOD_COVER`` points; each block's neighbourhood is the
    block and the points nearest its centroid, ``model.input_points`` in all, normalised
    to the unit sphere on its own and upsampled in one batch with the others; each input
    point takes its ``r`` new points from its block's neighbourhood. Precise where the
    input is dense; a hole wider than a neighbourhood stays open (the parts of
    :func:`complete_in_parts` fill it)."""
    model = model or default_model()
    return _generate(model, [_local_pass(check_points(points), model)])[0]


def _local_pass(pts: np.ndarray, model: Model) -> Pass:
    """The generator pass of :func:`upsample_locally`."""
    n, size = len(pts), min(model.input_points, len(pts))
    blocks = compact_blocks(pts, math.ceil(NEIGHBOURHOOD_COVER * n / size))
    centroids = np.array([pts[b].mean(0) for b in blocks])
    nearest = _core.k_nearest(pts, centroids, size)                       # (m, size)
    groups = np.empty((len(blocks), size), dtype=np.int64)
    in_block = np.zeros(n, dtype=bool)
    for j, block in enumerate(blocks):   # the block first, then its nearest other points
        in_block[block] = True
        others = nearest[j][~in_block[nearest[j]]]
        groups[j] = np.concatenate([block, others[: size - len(block)]])
        in_block[block] = False
    local = pts[groups]
    centres = local.mean(1, keepdims=True)
    scales = np.linalg.norm(local - centres, axis=2).max(1)[:, None, None]
    if not (scales > 0).all():
        raise MeshError("the points are all at one position")
    r = model.network.ratio

    def points_of(out: np.ndarray) -> np.ndarray:                       # out (blocks, r size, 3)
        out = out.astype(np.float64).reshape(len(groups), size, r, 3) * scales[..., None] + centres[..., None, :]
        dense = np.empty((n, r, 3))
        for j, block in enumerate(blocks):
            dense[block] = out[j, : len(block)]
        return dense.reshape(-1, 3)
    return (local - centres) / scales, points_of


def complete_patch(points, model: Optional[Model] = None, seed: int = 0) -> np.ndarray:
    """The completed patch of a patch ``points`` ``(n, 3)`` with a hole: the input upsampled
    neighbourhood by neighbourhood (:func:`upsample_locally`, ``r n`` points, r = 2), then
    the points of the whole patch's completion (:func:`complete_in_parts`) that fall where
    that upsampling is sparse - farther than :data:`HOLE_SPACING` times its spacing from
    every one of its points, i.e. in the hole. Any input size works; an input no larger
    than the model's training input gives exactly ``r n`` points (both are one pass then),
    a larger one ``r n`` and the hole's points. ``seed`` fixes the random split of
    :func:`complete_in_parts`. Both go through the generator in one batch where their
    inputs are of one size (as for N/2, N/4 and N/8 of a 2048-point patch)."""
    pts = check_points(points)
    model = model or default_model()
    if len(pts) <= model.input_points:
        return upsample_locally(pts, model)
    dense, whole = _generate(model, [_local_pass(pts, model), _parts_pass(pts, model, seed)])
    far = np.linalg.norm(dense[_core.k_nearest(dense, whole, 1)[:, 0]] - whole, axis=1) > HOLE_SPACING * _spacing(dense)
    return np.concatenate([dense, whole[far]])


@dataclass
class PointHole:
    """One hole of a point cloud and what its completion added."""

    index: int
    rim_points: int
    centre: List[float]
    radius: float
    added_points: int = 0
    status: str = "filled"
    reason: str = ""


@dataclass
class PointFillReport:
    """What :func:`fill_point_cloud` did: the sizes of the cloud before and after, the point spacing it measured, and one entry per hole found."""
    input_points: int
    output_points: int
    spacing: float
    holes: List[PointHole] = field(default_factory=list)

    def to_dict(self) -> dict:
        """Plain JSON-ready dictionary (what ``holefill points --report`` writes)."""
        return asdict(self)


def _tangent_frames(points: np.ndarray, neighbours: np.ndarray):
    """Per point, the two tangent directions of the plane fitted to its neighbours."""
    local = points[neighbours] - points[neighbours].mean(1, keepdims=True)
    _, vectors = np.linalg.eigh(np.einsum("nki,nkj->nij", local, local))
    return vectors[:, :, 2], vectors[:, :, 1]


def hole_rims(points: np.ndarray, neighbours: int = 30, shift: float = 0.3, min_rim: int = 8) -> List[np.ndarray]:
    """The rims of the sparse (empty) regions of a cloud: points whose ``neighbours``
    nearest points lie lopsided around them - the centroid of the neighbourhood, in its
    tangent plane, is more than ``shift`` times the neighbourhood's radius away from the
    point (about 0.42 on the straight edge of a uniformly sampled half disc, near 0 inside)
    - grouped into rims by linking rim points within two neighbourhood radii. A rim is a
    hole's when it has at least ``min_rim`` points and encloses an empty region: its
    centre is farther than a neighbourhood radius from every point (lopsided clumps of a
    random sampling fail this). Largest rim first."""
    k = min(neighbours, len(points))
    near = _core.k_nearest(points, points, k)
    e1, e2 = _tangent_frames(points, near)
    offsets = points[near[:, 1:]] - points[:, None, :]
    radius = np.linalg.norm(offsets[:, -1], axis=1)
    centroid = offsets.mean(1)
    lopsided = np.hypot(np.einsum("nj,nj->n", centroid, e1), np.einsum("nj,nj->n", centroid, e2))
    rim = np.flatnonzero(lopsided > shift * radius)
    if len(rim) < 2:
        return []
    rim_points = points[rim]
    linked = _core.k_nearest(rim_points, rim_points, min(8, len(rim)))
    reach = float(np.median(radius))
    close = np.linalg.norm(rim_points[linked] - rim_points[:, None], axis=2) <= 2 * reach
    # connected components of the rim points over the links
    label = np.full(len(rim), -1)
    rims = []
    for start in range(len(rim)):
        if label[start] >= 0:
            continue
        label[start] = len(rims)
        stack, members = [start], []
        while stack:
            p = stack.pop()
            members.append(p)
            for q in linked[p][close[p]]:
                if label[q] < 0:
                    label[q] = len(rims)
                    stack.append(q)
        rims.append(rim[np.array(members)])
    rims = [r for r in rims if len(r) >= min_rim]
    if not rims:
        return []
    centres = np.array([points[r].mean(0) for r in rims])
    empty = np.linalg.norm(points[_core.k_nearest(points, centres, 1)[:, 0]] - centres, axis=1) > reach
    return sorted((r for r, e in zip(rims, empty) if e), key=len, reverse=True)


def fill_point_cloud(points, model: Optional[Model] = None, patch_points: int = PATCH_POINTS, seed: int = 0,
                     min_rim: int = 8):
    """Fills the holes of a point cloud (the paper's Algorithm 2) and returns ``(filled
    (n + added, 3), report)``: the input points unchanged and in order, then the added ones.

    Holes are found as the rims of sparse regions (:func:`hole_rims`). Around each hole the
    ``patch_points`` nearest points form its patch; half of them, chosen at random (P1),
    are completed by the model (:func:`complete_patch`), and of the completion only the
    points inside the rim and farther from every input point than the cloud's spacing are
    added. A rim wider than its patch is left open (reported)."""
    pts = check_points(points)
    model = model or default_model()
    if patch_points < 2 * MIN_POINTS:
        raise MeshError(f"patch_points must be at least {2 * MIN_POINTS}, got {patch_points}")
    spacing = _spacing(pts)
    report = PointFillReport(len(pts), len(pts), spacing)
    rng = np.random.default_rng(seed)
    added = []
    for index, rim in enumerate(hole_rims(pts, min_rim=min_rim)):
        centre = np.median(pts[rim], axis=0)
        # the median distance: a few lopsided points chained to a rim must not widen it
        radius = float(np.median(np.linalg.norm(pts[rim] - centre, axis=1)))
        hole = PointHole(index, len(rim), centre.tolist(), radius)
        report.holes.append(hole)
        patch_index = _core.k_nearest(pts, centre[None, :], min(patch_points, len(pts)))[0]
        patch = pts[patch_index]
        reach = float(np.linalg.norm(patch - centre, axis=1).max())
        if radius > 0.8 * reach:
            hole.status, hole.reason = "left_open", (f"the rim (radius {radius:.4g}) does not fit into a patch of "
                                                     f"{len(patch)} points (radius {reach:.4g})")
            continue
        p1 = patch[rng.choice(len(patch), max(len(patch) // 2, MIN_POINTS), replace=False)]
        dense = complete_patch(p1, model, seed=seed)
        near_input = np.linalg.norm(pts[_core.k_nearest(pts, dense, 1)[:, 0]] - dense, axis=1)
        inside = np.linalg.norm(dense - centre, axis=1) <= radius
        new = dense[inside & (near_input > spacing)]
        hole.added_points = len(new)
        added.append(new)
    filled = np.concatenate([pts, *added]) if added else pts.copy()
    report.output_points = len(filled)
    return filled, report

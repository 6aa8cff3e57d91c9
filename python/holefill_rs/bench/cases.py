"""The benchmark's cases: disc holes of each ratio cut from the closed models, and the open
models as they are.
"""

from __future__ import annotations

import hashlib
from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path
from typing import List, Optional, Tuple

import numpy as np

from .meshes import load_model
from .metrics import compact, cut_disc_hole, self_intersections, topology
from .numbers import pct
from .profile import Profile


@dataclass
class Case:
    """One holed mesh to fill: a disc cut from a closed model (``kind`` ``"cut"``, with the
    removed faces as ground truth) or an open scan as it is (``"open"``)."""

    model: str
    kind: str  # "cut" or "open"
    ratio: Optional[float]
    seed: Optional[int]
    vertices: np.ndarray = field(repr=False)
    faces: np.ndarray = field(repr=False)
    removed: np.ndarray = field(repr=False)
    info: dict = field(default_factory=dict)


def case_seed(ratio: float, repeat: int) -> int:
    """The seed of the ``repeat``-th disc cut at ``ratio`` of the area, as ``make bench`` cuts
    them (so other measurements can cut the same holes)."""
    return 1000 * repeat + int(round(ratio * 100))


def case_key(case: Case) -> str:
    """A case's model, ratio and seed with a digest of its meshes (the holed one and the
    ground truth), so that a cached result is found again only for the same holes in the
    same mesh (a variant such as ``-closed`` changes when holefill's own fill does)."""
    digest = hashlib.sha1()
    for array in (case.vertices, case.faces, case.removed):
        digest.update(np.ascontiguousarray(array).tobytes())
    return f"{case.model}|{case.ratio:g}|{case.seed}|{digest.hexdigest()[:16]}"


def cut_case(model: str, v: np.ndarray, f: np.ndarray, ratio: float, seed: int) -> Case:
    """A :class:`Case` of a disc-shaped hole of ``ratio`` of the area cut from the closed
    mesh ``(v, f)`` (:func:`holefill_rs.evaluate.cut_disc_hole` from ``seed``): the holed
    mesh compacted, the removed faces indexing it where they share its vertices and the
    vertices only they use appended. Raises ``ValueError`` where no disc can be cut."""
    kept, removed, info = cut_disc_hole(v, f, ratio, seed=seed, details=True)
    kv, kf = compact(v, kept)
    used = np.zeros(len(v), dtype=bool)
    used[kept.reshape(-1)] = True
    remap = np.cumsum(used) - 1
    extra = np.unique(removed[~used[removed]])
    ext_map = np.zeros(len(v), dtype=np.int64)
    ext_map[extra] = len(kv) + np.arange(len(extra))
    gt_v = np.vstack([kv, v[extra]])
    rem = np.where(used[removed], remap[removed], ext_map[removed])
    info["self_intersections_input"] = self_intersections(kv, kf)
    info["topology"] = topology(kv, kf)
    return Case(model, "cut", ratio, info["seed"], gt_v, kf, rem, info)


def make_cases(profile: Profile, models_dir: Path, log,
               executor: Optional[Executor] = None) -> Tuple[List[Case], List[str]]:
    """The cases of ``profile`` from the models in ``models_dir``, and notes on what was skipped
    (a model not found, a disc that could not be cut). The discs are cut in ``executor``'s
    processes where one is given (the cases and notes come in the same order)."""
    cases, notes = [], []
    for name in profile.closed_models:
        try:
            v, f = load_model(name, models_dir)
        except FileNotFoundError as exc:
            notes.append(f"closed model {name} skipped: {exc}")
            continue
        cuts = [(ratio, case_seed(ratio, s)) for ratio in profile.ratios for s in range(profile.seeds)]
        if executor is not None:
            futures = [executor.submit(cut_case, name, v, f, ratio, seed) for ratio, seed in cuts]
            made = (future.result for future in futures)
        else:
            made = (lambda ratio=ratio, seed=seed: cut_case(name, v, f, ratio, seed) for ratio, seed in cuts)
        for (ratio, seed), make in zip(cuts, made):
            try:
                cases.append(make())
            except ValueError as exc:
                notes.append(f"{name} {pct(ratio)} seed {seed}: no disc cut ({exc})")
        log(f"  {name}: {len(f)} faces, cases cut")
    for name in profile.open_models:
        try:
            v, f = load_model(name, models_dir)
        except FileNotFoundError as exc:
            notes.append(f"open model {name} skipped: {exc}")
            continue
        topo = topology(v, f)
        info = dict(boundary_edges=topo["boundary_edges"], holes=topo["boundary_loops"],
                    self_intersections_input=self_intersections(v, f), faces=len(f), topology=topo)
        cases.append(Case(name, "open", None, None, v, f, np.zeros((0, 3), dtype=np.int64), info))
    return cases, notes

"""The accuracy run: every tool on every case, its output measured against the ground
truth, and what counts as a failed or a breaking fill.
"""

from __future__ import annotations

from typing import Dict, List

import numpy as np

from .. import evaluate
from .cases import Case
from .metrics import evaluate_fill
from .numbers import pct
from .profile import Profile
from .workers import Worker


def run_accuracy(cases: List[Case], names: List[str], profile: Profile, workers: Dict[str, Worker], log) -> List[dict]:
    """Every tool in ``names`` on every case (open scans timed ``profile.repeats_open`` times after
    ``profile.warmups_open`` untimed calls), one row per tool and case with its status, time
    and the metrics of :func:`~holefill_rs.bench.metrics.evaluate_fill`."""
    rows = []
    for ci, case in enumerate(cases):
        label = f"{case.model} {pct(case.ratio)} seed {case.seed}" if case.kind == "cut" else f"{case.model} (open)"
        log(f"  [{ci + 1}/{len(cases)}] {label}")
        # vertices of the holed mesh: a cut case's ground-truth-only vertices are at the end
        n_used = int(case.faces.max()) + 1 if len(case.faces) else 0
        hv = case.vertices[:n_used] if case.kind == "cut" else case.vertices
        for name in names:
            worker = workers[evaluate.get_tool(name).group]
            repeats = profile.repeats_open if case.kind == "open" else 1
            warmups = profile.warmups_open if case.kind == "open" else 0
            times, result, first = [], None, None
            for k in range(warmups + repeats):
                result = worker.call(name, hv, case.faces, profile.timeout_s)
                if result["status"] != "ok":
                    break
                if k == 0:
                    first = result["seconds"]
                if k >= warmups:
                    times.append(result["seconds"])
            row = dict(tool=name, model=case.model, kind=case.kind, ratio=case.ratio, seed=case.seed,
                       input_faces=len(case.faces),
                       status=result["status"], error=result.get("error"), input_holes=case.info.get("holes", 1),
                       input_boundary_edges=case.info.get("boundary_edges"))
            if result["status"] == "ok":
                row["seconds"] = float(np.median(times))
                row["first_seconds"] = first
                row["total_seconds"] = result["total_seconds"]
                row["notes"] = result.get("notes") or []
                try:
                    m = evaluate_fill(case.vertices, case.faces, case.removed, result["vertices"], result["faces"],
                                         n_samples=profile.n_samples, emd_samples=profile.emd_samples,
                                         seed=case.seed or 0,
                                         input_self_intersections=case.info.get("self_intersections_input"),
                                         input_topology=case.info.get("topology"))
                except Exception as exc:  # noqa: BLE001 - a broken output is a result too
                    row["status"] = "bad output"
                    row["error"] = f"evaluation failed: {type(exc).__name__}: {exc}"[:300]
                    m = {}
                row.update(m)
                if "components" in m:
                    row["components_lost"] = max(0, m["components_input"] - m["components"])
            rows.append(row)
    return rows


def breakage(row: dict) -> List[str]:
    """The ways a successful fill broke the mesh."""
    if row.get("status") != "ok":
        return []
    out = []
    if (row.get("nonmanifold_edges", 0) > row.get("nonmanifold_edges_input", 0)
            or row.get("nonmanifold_vertices", 0) > max(0, row.get("nonmanifold_vertices_input", 0))):
        out.append("non-manifold")
    if row.get("inconsistent_edges", 0) > row.get("inconsistent_edges_input", 0):
        out.append("orientation")
    if (row.get("self_intersections_created") or 0) > 0:
        out.append("self-intersections")
    if row.get("faces_lost"):
        out.append("original faces changed/lost")
    if not row.get("finite", True):
        out.append("non-finite coordinates")
    if row.get("components_lost"):
        out.append("components removed")
    return out


def failed(row: dict) -> bool:
    """Did the tool not close the hole(s) (error, crash, timeout, or holes left open)?"""
    if row.get("status") != "ok":
        return True
    if row["kind"] == "cut":
        return not row.get("closed") or not row.get("new_faces")
    return bool(row.get("boundary_edges"))

"""The accuracy run: every tool on every case, its output measured against the ground
truth, and what counts as a failed or a breaking fill.

The fills run one at a time in the tools' worker processes, at normal priority, and are
timed there; the measuring of their outputs (:func:`~holefill_rs.bench.metrics.evaluate_fill`)
runs meanwhile in a :class:`MetricPool` of background processes at the lowest CPU priority,
which take only the time the timed fills leave idle (most peers fill on one core).
"""

from __future__ import annotations

import multiprocessing as mp
import os
from collections import deque
from concurrent.futures import Executor, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from typing import Callable, Deque, Dict, List, Optional, Tuple

import numpy as np

from .. import evaluate
from .cache import PeerCache
from .cases import Case, case_key
from .metrics import evaluate_fill
from .numbers import pct
from .profile import Profile
from .workers import Worker


def lowest_priority() -> None:
    """Lowers the calling process to the idle scheduling class (``nice 19`` where that is not
    available), so that it runs only on cores that the timed work leaves idle."""
    try:
        os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))
    except (AttributeError, OSError):
        try:
            os.nice(19)
        except OSError:
            pass


def _measure(case: Case, out_v: np.ndarray, out_f: np.ndarray, n_samples: int, emd_samples: int) -> dict:
    """The metrics of one fill of ``case`` (run in a :class:`MetricPool` process)."""
    return evaluate_fill(case.vertices, case.faces, case.removed, out_v, out_f, n_samples=n_samples,
                         emd_samples=emd_samples, seed=case.seed or 0,
                         input_self_intersections=case.info.get("self_intersections_input"),
                         input_topology=case.info.get("topology"))


def _record(row: dict, metrics) -> None:
    """Puts ``metrics`` (a dict, or the exception that measuring raised) into ``row``."""
    if isinstance(metrics, BaseException):
        row["status"] = "bad output"  # a broken output is a result too
        row["error"] = f"evaluation failed: {type(metrics).__name__}: {metrics}"[:300]
        return
    row.update(metrics)
    if "components" in metrics:
        row["components_lost"] = max(0, metrics["components_input"] - metrics["components"])


class MetricPool:
    """Measures fills in ``jobs`` background processes of the lowest priority (in this process
    when ``jobs`` is 0 or the processes cannot run): :meth:`submit` queues a row, whose metrics
    arrive by :meth:`close` at the latest; at most ``4 * jobs`` rows wait at a time, so that
    the outputs held do not grow with the run."""

    def __init__(self, jobs: int):
        self.executor: Optional[Executor] = None
        if jobs > 0:
            self.executor = ProcessPoolExecutor(jobs, mp_context=mp.get_context("spawn"), initializer=lowest_priority)
        self.limit = 4 * max(jobs, 1)
        self.pending: Deque[Tuple[dict, object, Callable[[dict], None]]] = deque()

    def submit(self, row: dict, case: Case, out_v: np.ndarray, out_f: np.ndarray, profile: Profile,
               done: Callable[[dict], None]) -> None:
        """Measures the fill ``(out_v, out_f)`` of ``case`` into ``row``, then calls ``done(row)``."""
        args = (case, out_v, out_f, profile.n_samples, profile.emd_samples)
        if self.executor is not None:
            try:
                self.pending.append((row, self.executor.submit(_measure, *args), done))
            except (BrokenProcessPool, RuntimeError):
                self.executor = None
            else:
                while len(self.pending) > self.limit:
                    self._finish_oldest()
                return
        try:
            metrics = _measure(*args)
        except Exception as exc:  # noqa: BLE001 - recorded in the row
            metrics = exc
        _record(row, metrics)
        done(row)

    def _finish_oldest(self) -> None:
        row, future, done = self.pending.popleft()
        try:
            metrics = future.result()
        except Exception as exc:  # noqa: BLE001 - recorded in the row
            metrics = exc
        _record(row, metrics)
        done(row)

    def close(self) -> None:
        """Waits for every queued row, then ends the processes."""
        while self.pending:
            self._finish_oldest()
        if self.executor is not None:
            self.executor.shutdown()
            self.executor = None


def run_accuracy(cases: List[Case], names: List[str], profile: Profile, workers: Dict[str, Worker], log,
                 cache: Optional[PeerCache] = None, versions: Optional[Dict[str, str]] = None,
                 metrics: Optional[MetricPool] = None) -> List[dict]:
    """Every tool in ``names`` on every case (open scans timed ``profile.repeats_open`` times after
    ``profile.warmups_open`` untimed calls), one row per tool and case with its status, time
    and the metrics of :func:`~holefill_rs.bench.metrics.evaluate_fill`.

    A peer's row for a cut case comes from ``cache`` where it holds one (``versions`` gives
    each tool's version for the key); holefill's rows and the open scans' are always
    measured. A tool that ran past ``profile.timeout_s`` on a cut case is not run on that
    model's later cases: their rows say ``not run`` and why, with no numbers. The outputs are
    measured by ``metrics`` (in this process where none is given), which this closes."""
    pool = metrics if metrics is not None else MetricPool(0)
    rows = []
    timed_out: Dict[tuple, str] = {}
    for ci, case in enumerate(cases):
        label = f"{case.model} {pct(case.ratio)} seed {case.seed}" if case.kind == "cut" else f"{case.model} (open)"
        log(f"  [{ci + 1}/{len(cases)}] {label}")
        # vertices of the holed mesh: a cut case's ground-truth-only vertices are at the end
        n_used = int(case.faces.max()) + 1 if len(case.faces) else 0
        hv = case.vertices[:n_used] if case.kind == "cut" else case.vertices
        key_of_case = case_key(case) if cache is not None and case.kind == "cut" else None
        for name in names:
            tool = evaluate.get_tool(name)
            key = None
            if key_of_case is not None and not name.startswith("holefill"):
                key = cache.key(key_of_case, name, (versions or {}).get(name, "?"), tool.settings, profile)
                cached = cache.get(key)
                if cached is not None:
                    rows.append(cached)
                    continue
            base = dict(tool=name, model=case.model, kind=case.kind, ratio=case.ratio, seed=case.seed,
                        input_faces=len(case.faces), input_holes=case.info.get("holes", 1),
                        input_boundary_edges=case.info.get("boundary_edges"))
            if (name, case.model) in timed_out:
                rows.append(dict(base, status="not run", error=f"not run: timed out ({profile.timeout_s:g} s) on "
                                                               f"{timed_out[name, case.model]}"))
                continue
            worker = workers[tool.group]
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
            row = dict(base, status=result["status"], error=result.get("error"))
            if result["status"] == "timeout" and case.kind == "cut":
                timed_out[name, case.model] = label
            if result["status"] == "ok":
                row["seconds"] = float(np.median(times))
                row["first_seconds"] = first
                row["total_seconds"] = result["total_seconds"]
                row["notes"] = result.get("notes") or []
            rows.append(row)
            keep = (lambda r, key=key: cache.put(key, r)) if key is not None else (lambda r: None)
            if result["status"] == "ok":
                pool.submit(row, case, result["vertices"], result["faces"], profile, keep)
            else:
                keep(row)
        if cache is not None:
            cache.save()
    pool.close()
    if cache is not None:
        cache.save()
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

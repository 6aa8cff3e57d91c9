"""The side-by-side benchmark behind ``holefill bench`` and ``make bench``: this project
and its peers on the same holed meshes in one run, written to ``docs/BENCHMARKS.md`` with
PNG plots.

Each tool group (holefill, MeshLab, MeshFix, MeshLib, CGAL, VTK, trimesh) runs in its own
worker process, so a peer that crashes or hangs is recorded as such and the run goes on;
its imports are warmed on a small mesh before anything is timed, and the workers run one
at a time. Metrics are computed in the parent by :mod:`holefill_rs.evaluate`.
"""

from __future__ import annotations

import datetime as _dt
import importlib.util
import json
import math
import multiprocessing as mp
import os
import platform
import re
import resource
import subprocess
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import bench_scale
from . import evaluate as ev

CLOSED_MODELS = ("spot", "cow", "homer", "fandisk", "rocker-arm", "armadillo", "stanford-bunny-closed",
                 "stanford-bunny-closed-x4", "stanford-bunny-closed-noisy", "armadillo-x4", "armadillo-noisy")
OPEN_MODELS = ("stanford-bunny", "alligator", "woody", "teapot", "suzanne", "beetle")
RATIOS = (0.005, 0.01, 0.03, 0.05, 0.10, 0.15)
GENERATED_MODELS = ("icosphere",)


@dataclass
class Profile:
    """What one run measures."""

    closed_models: Sequence[str] = CLOSED_MODELS
    open_models: Sequence[str] = OPEN_MODELS
    ratios: Sequence[float] = RATIOS
    seeds: int = 5
    n_samples: int = 2048
    emd_samples: int = 1024
    repeats_open: int = 3
    # untimed calls on each real scan before the timed ones (the first is recorded apart)
    warmups_open: int = 3
    timeout_s: float = 120.0
    scaling: bool = True
    boundary_sizes: Sequence[int] = (100, 200, 500, 1000, 2000, 5000, 10000, 20000)
    mesh_sizes: Sequence[int] = (10_000, 30_000, 100_000, 300_000, 1_000_000, 2_000_000, 5_000_000)
    scaling_cap_s: float = 20.0
    scaling_peers: int = 3
    # the 5,000,000-face mesh of bench_scale (fill time, peak memory, end to end)
    scale: bool = True


FULL = Profile()
QUICK = Profile(closed_models=("spot", "fandisk", "armadillo-noisy"), open_models=("woody", "stanford-bunny"), seeds=1,
                n_samples=1024, emd_samples=512, repeats_open=1, warmups_open=1, timeout_s=60.0,
                boundary_sizes=(100, 300, 1000, 3000), mesh_sizes=(10_000, 100_000, 300_000),
                scaling_cap_s=3.0, scaling_peers=2, scale=False)


# --------------------------------------------------------------------------------------
# workers


def _rss_mb() -> float:
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
    except (OSError, ValueError):
        return float("nan")


def _peak_mb() -> float:
    """Peak resident set of this process (since the last :func:`_reset_peak`), MiB."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
    except (OSError, ValueError):
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # KiB on Linux


def _reset_peak() -> bool:
    """Resets the kernel's peak-RSS mark of this process (Linux ``clear_refs`` 5)."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


def _warm_mesh() -> Tuple[np.ndarray, np.ndarray]:
    v, f = icosphere(2)
    keep = v[f].mean(axis=1)[:, 2] < 0.8
    return ev.compact(v, f[keep])


def _worker_main(conn, names: List[str], log_path: str) -> None:
    """Worker loop: import and warm the tools, then fill what the parent sends."""
    try:
        fd = os.open(log_path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
        os.dup2(fd, 1)
        os.dup2(fd, 2)
        os.close(fd)
    except OSError:
        pass
    tools = {n: ev.get_tool(n) for n in names}
    status = {}
    wv, wf = _warm_mesh()
    for name, tool in tools.items():
        ok, info = tool.available()
        warm_error = None
        if ok:
            try:
                tool.fill(wv, wf)
            except Exception as exc:  # noqa: BLE001 - reported, the tool still runs
                warm_error = f"{type(exc).__name__}: {exc}"
        status[name] = dict(available=ok, info=info, warm_error=warm_error)
    conn.send(("ready", status, _rss_mb()))
    while True:
        try:
            msg = conn.recv()
        except EOFError:
            return
        if msg is None:
            return
        name, v, f = msg
        tool = tools[name]
        reset = _reset_peak()
        before = _rss_mb()
        try:
            out_v, out_f = tool.fill(v, f)
            conn.send(dict(status="ok", vertices=out_v, faces=out_f, seconds=tool.last_seconds,
                           total_seconds=tool.last_total_seconds, notes=tool.last_notes[:20],
                           rss_before_mb=before, peak_mb=_peak_mb(), peak_reset=reset))
        except Exception as exc:  # noqa: BLE001 - the tool's failure is a result
            conn.send(dict(status="error", error=f"{type(exc).__name__}: {exc}".splitlines()[0][:300],
                           trace=traceback.format_exc()[-2000:], rss_before_mb=before, peak_mb=_peak_mb()))


class Worker:
    """One subprocess running the named tools (of one group). ``call`` fills a mesh with
    one of them and returns a dict with ``status`` ``ok``, ``error``, ``crash`` or
    ``timeout``; a crashed or timed-out worker is restarted on the next call."""

    def __init__(self, names: Sequence[str], log_path: str, start_timeout: float = 300.0):
        self.names = list(names)
        self.log_path = log_path
        self.start_timeout = start_timeout
        self.proc = None
        self.conn = None
        self.status: Dict[str, dict] = {}
        self.baseline_mb = float("nan")

    def start(self) -> Dict[str, dict]:
        ctx = mp.get_context("spawn")
        parent, child = ctx.Pipe()
        self.proc = ctx.Process(target=_worker_main, args=(child, self.names, self.log_path), daemon=True)
        self.proc.start()
        child.close()
        self.conn = parent
        if not parent.poll(self.start_timeout):
            self.kill()
            raise RuntimeError(f"worker for {', '.join(self.names)} did not start in {self.start_timeout:.0f} s")
        try:
            _, self.status, self.baseline_mb = parent.recv()
        except EOFError:
            code = self.proc.exitcode if self.proc else None
            self.kill()
            raise RuntimeError(f"worker for {', '.join(self.names)} died while warming up (exit code {code}; "
                               f"see {self.log_path})") from None
        return self.status

    def kill(self) -> None:
        if self.proc is not None:
            if self.proc.is_alive():
                self.proc.kill()
            self.proc.join(5)
        self.proc, self.conn = None, None

    def close(self) -> None:
        if self.conn is not None:
            try:
                self.conn.send(None)
            except (OSError, BrokenPipeError):
                pass
        if self.proc is not None:
            self.proc.join(10)
        self.kill()

    def call(self, name: str, vertices: np.ndarray, faces: np.ndarray, timeout: float) -> dict:
        if self.proc is None or not self.proc.is_alive():
            self.start()
        start = time.perf_counter()
        try:
            self.conn.send((name, vertices, faces))
            if not self.conn.poll(timeout):
                self.kill()
                return dict(status="timeout", error=f"no result in {timeout:.0f} s", wall=time.perf_counter() - start)
            out = self.conn.recv()
        except (EOFError, OSError, BrokenPipeError):
            code = self.proc.exitcode if self.proc is not None else None
            if self.proc is not None:
                self.proc.join(5)
                code = self.proc.exitcode
            self.kill()
            return dict(status="crash", error=f"worker died (exit code {code})", wall=time.perf_counter() - start)
        out["wall"] = time.perf_counter() - start
        out["baseline_mb"] = self.baseline_mb
        return out


def tool_availability(names: Sequence[str]) -> Dict[str, Tuple[bool, str]]:
    """Cheap check in this process: is each tool's top-level package installed at all?"""
    out = {}
    for name in names:
        tool = ev.get_tool(name)
        top = tool.module.split(".")[0]
        try:
            found = importlib.util.find_spec(top) is not None
        except (ImportError, ValueError):
            found = False
        out[name] = (found, "" if found else f"not installed (module {top} not found)")
    return out


# --------------------------------------------------------------------------------------
# meshes


def icosphere(subdivisions: int) -> Tuple[np.ndarray, np.ndarray]:
    """A unit icosphere (closed, 20 * 4**subdivisions faces, outward winding)."""
    t = (1.0 + 5 ** 0.5) / 2.0
    v = np.array([[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
                  [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]], dtype=np.float64)
    f = np.array([[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4], [11, 10, 2],
                  [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5],
                  [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]], dtype=np.int64)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    for _ in range(subdivisions):
        edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
        uniq, inv = np.unique(edges, axis=0, return_inverse=True)
        inv = inv.reshape(-1)
        mid = v[uniq].mean(axis=1)
        mid /= np.linalg.norm(mid, axis=1, keepdims=True)
        m = len(f)
        a, b, c = inv[:m] + len(v), inv[m:2 * m] + len(v), inv[2 * m:] + len(v)
        v = np.vstack([v, mid])
        f = np.concatenate([np.c_[f[:, 0], a, c], np.c_[f[:, 1], b, a], np.c_[f[:, 2], c, b], np.c_[a, b, c]])
    return v, f


def subdivide(vertices: np.ndarray, faces: np.ndarray, levels: int = 1) -> Tuple[np.ndarray, np.ndarray]:
    """Midpoint subdivision, ``4**levels`` faces per face: the same piecewise-flat surface
    at a finer resolution (edges halved per level, orientation kept). Vertices come first
    in their order, then one per edge of each level."""
    v, f = np.asarray(vertices, dtype=np.float64), np.asarray(faces, dtype=np.int64)
    for _ in range(levels):
        edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
        uniq, inv = np.unique(edges, axis=0, return_inverse=True)
        inv = inv.reshape(-1) + len(v)
        m = len(f)
        a, b, c = inv[:m], inv[m:2 * m], inv[2 * m:]
        v = np.vstack([v, v[uniq].mean(axis=1)])
        f = np.concatenate([np.c_[f[:, 0], a, c], np.c_[f[:, 1], b, a], np.c_[f[:, 2], c, b], np.c_[a, b, c]])
    return v, f


def vertex_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Area-weighted unit vertex normals (zero where a vertex has no face area)."""
    v, f = np.asarray(vertices, dtype=np.float64), np.asarray(faces, dtype=np.int64)
    fn = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    n = np.zeros_like(v)
    for k in range(3):
        np.add.at(n, f[:, k], fn)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return np.divide(n, length, out=np.zeros_like(n), where=length > 0)


def add_normal_noise(vertices: np.ndarray, faces: np.ndarray, share: float, seed: int = 0) -> np.ndarray:
    """The vertices moved along their normals by normal (Gaussian) noise of standard
    deviation ``share`` of the bounding-box diagonal: a scan's measurement noise."""
    v = np.asarray(vertices, dtype=np.float64)
    diag = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
    rng = np.random.default_rng(seed)
    return v + vertex_normals(v, faces) * rng.normal(0.0, share * diag, size=(len(v), 1))


#: Relative standard deviation of the noise of the benchmark's ``-noisy`` variants.
NOISE_SHARE = 0.001


def load_model(name: str, models_dir: Path) -> Tuple[np.ndarray, np.ndarray]:
    """A shared model (welded and cleaned with ``clean(non_destructive=True)``), a
    generated one (``icosphere``), or a variant made from one by suffixes, applied in
    order: ``-closed`` (its holes filled by holefill's default fill: the bunny's real scan
    holes under its base), ``-x4`` / ``-x16`` (one / two levels of :func:`subdivide`),
    ``-noisy`` (:func:`add_normal_noise` of ``NOISE_SHARE`` of the diagonal, seed 0), e.g.
    ``stanford-bunny-closed-x4``."""
    from . import api, io

    base, suffixes = name, []
    for suffix in ("-noisy", "-x16", "-x4", "-closed"):
        if base.endswith(suffix):
            base = base[: -len(suffix)]
            suffixes.insert(0, suffix)
    if base == "icosphere":
        v, f = icosphere(3)
    else:
        path = Path(models_dir) / f"{base}.obj"
        if not path.is_file():
            raise FileNotFoundError(f"model {base} not found at {path}")
        v, f = io.load_mesh(str(path))
        (v, f), _ = api.clean((v, f), non_destructive=True)
    v, f = np.asarray(v, dtype=np.float64), np.asarray(f, dtype=np.int64)
    for suffix in suffixes:
        if suffix == "-closed":
            (v, f), report = api.fill_holes((v, f))
            if report.left_open:
                raise ValueError(f"model {name}: the fill left {report.left_open} hole(s) of {base} open")
            v, f = np.asarray(v, dtype=np.float64), np.asarray(f, dtype=np.int64)
        elif suffix == "-noisy":
            v = add_normal_noise(v, f, NOISE_SHARE, seed=0)
        else:
            v, f = subdivide(v, f, 1 if suffix == "-x4" else 2)
    return v, f


def _zip_rings(a0: int, n0: int, a1: int, n1: int) -> np.ndarray:
    """Triangles joining ring ``a0 .. a0+n0-1`` and ring ``a1 .. a1+n1-1`` (vertices at
    equal angle steps from angle 0), walking both by angle."""
    tris, i, j = [], 0, 0
    while i < n0 or j < n1:
        next_a = (i + 1) / n0 if i < n0 else 2.0
        next_b = (j + 1) / n1 if j < n1 else 2.0
        if next_a <= next_b:
            tris.append((a0 + i % n0, a0 + (i + 1) % n0, a1 + j % n1))
            i += 1
        else:
            tris.append((a0 + i % n0, a1 + (j + 1) % n1, a1 + j % n1))
            j += 1
    return np.array(tris, dtype=np.int64)


def graded_sphere_hole(h: int, cap_deg: float = 40.0, full_rows: int = 3) -> Tuple[np.ndarray, np.ndarray]:
    """A unit sphere with one round hole of exactly ``h`` boundary edges around the north
    pole (a cap of ``cap_deg`` degrees removed). ``full_rows`` rows of ``h`` vertices
    follow the hole; after them the edge length grows by 1.5 per row, so the mesh has O(h)
    well-shaped faces; a fan to the south pole closes it."""
    if h < 8:
        raise ValueError("h must be at least 8")
    theta = math.radians(cap_deg)
    e = 2 * math.pi * math.sin(theta) / h
    rows: List[Tuple[float, int]] = [(theta, h)]
    while True:
        theta_next = theta + 0.87 * e
        e_next = e if len(rows) <= full_rows else 1.5 * e
        if math.pi - theta_next < e_next:
            break
        n = h if len(rows) <= full_rows else max(6, int(round(2 * math.pi * math.sin(theta_next) / e_next)))
        theta, e = theta_next, e_next
        rows.append((theta, n))
    verts, starts, count = [], [], 0
    for th, k in rows:
        phi = 2 * math.pi * np.arange(k) / k
        starts.append(count)
        count += k
        verts.append(np.c_[math.sin(th) * np.cos(phi), math.sin(th) * np.sin(phi), np.full(k, math.cos(th))])
    faces = [_zip_rings(starts[i], rows[i][1], starts[i + 1], rows[i + 1][1]) for i in range(len(rows) - 1)]
    k, s = rows[-1][1], starts[-1]
    j = np.arange(k)
    faces.append(np.c_[s + j, s + (j + 1) % k, np.full(k, count)])
    v = np.vstack(verts + [np.array([[0.0, 0.0, -1.0]])])
    f = np.concatenate(faces).astype(np.int64)
    normals = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    flip = np.einsum("ij,ij->i", normals, v[f].mean(axis=1)) < 0
    f[flip] = f[flip][:, ::-1]
    return v, f


def torus_with_hole(target_faces: int, hole_radius_cells: float = 12.0) -> Tuple[np.ndarray, np.ndarray]:
    """A closed torus grid of about ``target_faces`` faces (2 * n * m, n = 2m) with one
    hole of about 100 boundary edges whatever the size (the faces within
    ``hole_radius_cells`` grid cells of one point removed)."""
    m = max(8, int(round(math.sqrt(target_faces / 4.0))))
    n = 2 * m
    R, r = 1.0, 0.4
    i, j = np.meshgrid(np.arange(n), np.arange(m), indexing="ij")
    u, w = 2 * math.pi * i / n, 2 * math.pi * j / m
    v = np.c_[((R + r * np.cos(w)) * np.cos(u)).ravel(), ((R + r * np.cos(w)) * np.sin(u)).ravel(),
              (r * np.sin(w)).ravel()]
    idx = lambda a, b: (a % n) * m + (b % m)  # noqa: E731
    a, b = i.ravel(), j.ravel()
    q0, q1, q2, q3 = idx(a, b), idx(a + 1, b), idx(a + 1, b + 1), idx(a, b + 1)
    f = np.concatenate([np.c_[q0, q1, q2], np.c_[q0, q2, q3]])
    ci, cj = n / 2.0, m / 4.0
    cell_i = np.concatenate([a, a]) + 0.5
    cell_j = np.concatenate([b, b]) + 0.5
    keep = (cell_i - ci) ** 2 + (cell_j - cj) ** 2 > hole_radius_cells ** 2
    return ev.compact(v, f[keep])


# --------------------------------------------------------------------------------------
# running


@dataclass
class Case:
    model: str
    kind: str  # "cut" or "open"
    ratio: Optional[float]
    seed: Optional[int]
    vertices: np.ndarray = field(repr=False)
    faces: np.ndarray = field(repr=False)
    removed: np.ndarray = field(repr=False)
    info: dict = field(default_factory=dict)


def cut_case(model: str, v: np.ndarray, f: np.ndarray, ratio: float, seed: int) -> Case:
    """A :class:`Case` of a disc-shaped hole of ``ratio`` of the area cut from the closed
    mesh ``(v, f)`` (:func:`holefill_rs.evaluate.cut_disc_hole` from ``seed``): the holed
    mesh compacted, the removed faces indexing it where they share its vertices and the
    vertices only they use appended. Raises ``ValueError`` where no disc can be cut."""
    kept, removed, info = ev.cut_disc_hole(v, f, ratio, seed=seed, details=True)
    kv, kf = ev.compact(v, kept)
    used = np.zeros(len(v), dtype=bool)
    used[kept.reshape(-1)] = True
    remap = np.cumsum(used) - 1
    extra = np.unique(removed[~used[removed]])
    ext_map = np.zeros(len(v), dtype=np.int64)
    ext_map[extra] = len(kv) + np.arange(len(extra))
    gt_v = np.vstack([kv, v[extra]])
    rem = np.where(used[removed], remap[removed], ext_map[removed])
    info["self_intersections_input"] = ev.self_intersections(kv, kf)
    info["topology"] = ev.topology(kv, kf)
    return Case(model, "cut", ratio, info["seed"], gt_v, kf, rem, info)


def make_cases(profile: Profile, models_dir: Path, log) -> Tuple[List[Case], List[str]]:
    cases, notes = [], []
    for name in profile.closed_models:
        try:
            v, f = load_model(name, models_dir)
        except FileNotFoundError as exc:
            notes.append(f"closed model {name} skipped: {exc}")
            continue
        for ratio in profile.ratios:
            for s in range(profile.seeds):
                seed = 1000 * s + int(round(ratio * 100))
                try:
                    cases.append(cut_case(name, v, f, ratio, seed))
                except ValueError as exc:
                    notes.append(f"{name} {_pct(ratio)} seed {seed}: no disc cut ({exc})")
        log(f"  {name}: {len(f)} faces, cases cut")
    for name in profile.open_models:
        try:
            v, f = load_model(name, models_dir)
        except FileNotFoundError as exc:
            notes.append(f"open model {name} skipped: {exc}")
            continue
        topo = ev.topology(v, f)
        info = dict(boundary_edges=topo["boundary_edges"], holes=topo["boundary_loops"],
                    self_intersections_input=ev.self_intersections(v, f), faces=len(f), topology=topo)
        cases.append(Case(name, "open", None, None, v, f, np.zeros((0, 3), dtype=np.int64), info))
    return cases, notes


def default_models_dir() -> Path:
    """``$HOLEFILL_MODELS_DIR``, else ``../shared/data/models`` from the working directory
    (the repository root under ``make``), else the same beside this source tree."""
    env = os.environ.get("HOLEFILL_MODELS_DIR")
    if env:
        return Path(env)
    candidates = [Path.cwd().parent / "shared" / "data" / "models",
                  Path(__file__).resolve().parents[2].parent / "shared" / "data" / "models"]
    for c in candidates:
        if c.is_dir():
            return c
    return candidates[0]


def _groups(names: Sequence[str]) -> Dict[str, List[str]]:
    groups: Dict[str, List[str]] = {}
    for n in names:
        groups.setdefault(ev.get_tool(n).group, []).append(n)
    return groups


def run_accuracy(cases: List[Case], names: List[str], profile: Profile, workers: Dict[str, Worker], log) -> List[dict]:
    rows = []
    for ci, case in enumerate(cases):
        label = f"{case.model} {_pct(case.ratio)} seed {case.seed}" if case.kind == "cut" else f"{case.model} (open)"
        log(f"  [{ci + 1}/{len(cases)}] {label}")
        # vertices of the holed mesh: a cut case's ground-truth-only vertices are at the end
        n_used = int(case.faces.max()) + 1 if len(case.faces) else 0
        hv = case.vertices[:n_used] if case.kind == "cut" else case.vertices
        for name in names:
            worker = workers[ev.get_tool(name).group]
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
                    m = ev.evaluate_fill(case.vertices, case.faces, case.removed, result["vertices"], result["faces"],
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


def _fit_exponent(xs: Sequence[float], ys: Sequence[float]) -> Optional[float]:
    pts = [(math.log(x), math.log(y)) for x, y in zip(xs, ys) if x > 0 and y and y > 0]
    if len(pts) < 2:
        return None
    x, y = np.array(pts).T
    return float(np.polyfit(x, y, 1)[0])


def run_scaling(tools: List[str], profile: Profile, log_dir: Path, log) -> List[dict]:
    """Time and peak memory of each tool against boundary length and mesh size. Sizes run
    ascending in one fresh worker per tool and series; a series stops when a fill took
    longer than ``profile.scaling_cap_s`` (or its conversions more than three times that),
    failed, or is predicted from the last two sizes to exceed those limits."""
    rows = []
    cap = profile.scaling_cap_s
    series = [("boundary", profile.boundary_sizes), ("mesh", profile.mesh_sizes)]
    for name in tools:
        for kind, sizes in series:
            worker = Worker([name], str(log_dir / f"scaling-{ev.get_tool(name).group}.log"))
            try:
                worker.start()
            except RuntimeError as exc:
                rows.append(dict(tool=name, series=kind, size=None, status="crash", error=str(exc)))
                continue
            done: List[Tuple[int, float, float]] = []
            sizes = sorted(sizes)
            for i, size in enumerate(sizes):
                if kind == "boundary":
                    v, f = graded_sphere_hole(int(size))
                else:
                    v, f = torus_with_hole(int(size))
                bnd = ev.edge_topology(v, f)["boundary_edges"] if kind == "boundary" or len(f) < 400_000 else None
                r = worker.call(name, v, f, max(3 * cap, 30.0))
                row = dict(tool=name, series=kind, size=int(size), faces=len(f), boundary_edges=bnd,
                           status=r["status"], error=r.get("error"))
                if r["status"] == "ok":
                    row.update(seconds=r["seconds"], total_seconds=r["total_seconds"],
                               new_faces=int(len(r["faces"]) - len(f)),
                               peak_mb=r["peak_mb"] - (r["rss_before_mb"] if r.get("peak_reset")
                                                       else r["baseline_mb"]))
                    if kind == "boundary":
                        row["closed"] = ev.edge_topology(r["vertices"], r["faces"])["boundary_edges"] == 0
                    done.append((int(size), r["seconds"], r["total_seconds"]))
                rows.append(row)
                del v, f, r
                log(f"    {name:40s} {kind:8s} {size:>9}: {row['status']}"
                    + (f" {row['seconds'] * 1e3:.1f} ms" if row["status"] == "ok" else f" ({row.get('error')})"))
                rest = sizes[i + 1:]
                if not rest:
                    break
                why = None
                if row["status"] != "ok":
                    why = f"{row['status']} at {size}"
                elif row["seconds"] > cap or row["total_seconds"] > 3 * cap:
                    why = f"{row['seconds']:.1f} s ({row['total_seconds']:.1f} s with conversions) at {size}"
                elif len(done) >= 2:
                    (s0, t0, u0), (s1, t1, u1) = done[-2], done[-1]
                    step = math.log(rest[0] / s1) / math.log(s1 / s0)  # the next step in last steps
                    linear = rest[0] / s1
                    pred_t = t1 * max((t1 / max(t0, 1e-9)) ** step, linear)
                    pred_u = u1 * max((u1 / max(u0, 1e-9)) ** step, linear)
                    if pred_t > cap or pred_u > 3 * cap:
                        why = f"predicted {pred_t:.0f} s ({pred_u:.0f} s with conversions) at {rest[0]}"
                if why:
                    rows.append(dict(tool=name, series=kind, size=None, status="capped",
                                     error=f"sizes {', '.join(map(str, rest))} not run ({why}; cap {cap:g} s)"))
                    break
            worker.close()
    return rows


# --------------------------------------------------------------------------------------
# report


NOTES = (
    "Accuracy medians are over each tool's filled cases (the counts are in brackets); the summary also "
    "compares holefill, CGAL and MeshLib fillHoleNicely on the cases all three filled.",
    "A fill counts as failed when the tool raised, crashed, timed out or left a boundary edge; a cut case's "
    "hole counts as filled only when the output is closed. Partial fills (VTK) are not in the accuracy medians.",
    "Breakage is counted against the input: non-manifold edges or vertices and inconsistent edges beyond the "
    "input's, intersecting face pairs that involve a new face (the output's count minus that of its unchanged "
    "input faces alone, Rust exact predicates), input faces missing from the output unchanged (matched by "
    "position within 1e-6 of the diagonal), components removed.",
    "MeshLab's meshing_close_holes is given maxholesize = all boundary edges + 1 (its default of 30 edges would "
    "leave most holes open); it refuses meshes with non-manifold edges (beetle, suzanne).",
    "MeshLib stores coordinates in single precision; the rounding of input vertices is not counted as a change. "
    "fillHoleNicely gets maxEdgeLen = the mesh's average edge length; it also changes input faces next to the "
    "hole (replaced by others), which the breakage table counts.",
    "CGAL gets non-manifold vertices split per fan first (Polyhedron_3 refuses them, so would a CGAL user's "
    "code); it still refuses meshes with non-manifold edges. Its conversion (OFF file in, Python loop out) is "
    "slow in these bindings, which is why its time with conversions is much larger than its fill time.",
    "VTK's vtkFillHolesFilter emits polygons (triangulated here) wound against the surface, hence its normal "
    "deviation near 180° and orientation breakage; trimesh.repair.fill_holes closes only holes of 3 or 4 edges.",
    "MeshFix repair also deletes components and faces it considers bad (on alligator and woody everything); "
    "MeshFix fill_holes is the hole-filling step alone.",
    "Models: the five closed ones, armadillo (a detailed scan), the Stanford bunny closed by holefill's own "
    "default fill (its scan holes are under the base) and variants made here: `-x4` one level of midpoint "
    "subdivision (the same surface at 4x the resolution), `-noisy` normal noise of 0.1 % of the diagonal "
    "along the vertex normals (seed 0). Ground truth of a noisy model is its own (noisy) removed faces.",
    "Why the earlier default (triharmonic) lost on fine and noisy scans (measured with the hole cutter and "
    "Chamfer metric of this benchmark, x1e-3 of the diagonal): its curvature continuity carries the "
    "curvature of the two mesh rings next to the loop into the hole. On a scan those rings carry noise, not "
    "shape: with 0.1 % noise armadillo-x4's 3 % hole went from 6.0 to 25.3 (thin plate 4.7 to 7.1, CGAL 4.7 "
    "to 5.8, fillHoleNicely 6.0 to 9.6), spot-x4's 5 % hole from 7.1 to 15.4 (thin plate 6.3 to 8.8). On "
    "armadillo as it is the thin plate was already closer (1 %: 4.7 vs 3.2, 3 %: 6.4 vs 4.6; CGAL 3.1 and "
    "4.9). A ring smoothed at a quarter of the hole radius (a least-squares pull of the mesh around the "
    "loop) did not help: noisy armadillo-x4 1 % went from 6.2 to 11.4. So the default now chooses the "
    "order per hole by cross-validation (`fair='auto'`): the mesh within a quarter of the hole radius "
    "around the loop is taken out too, the widened hole faired with each energy, and the one closer to the "
    "mesh taken out is used; on the five smooth models it keeps the triharmonic patch on most holes.",
    "Resolution: on an icosphere with 5/12/20 % cap holes at 1x/4x/16x (midpoints pushed onto the sphere) the "
    "triharmonic Chamfer doubled at 16x (12 %: 5.75, 7.19, 11.5) because the cotangent weights were those "
    "of the unfaired patch (a CDT patch lifted from its plane); fairing twice, the second time with the "
    "first result's weights, gives 5.65, 5.64, 5.71 (tests/test_fidelity.py checks a spread under 15 %). "
    "On a piecewise-flat mesh subdivided by midpoints (the facets kept flat) the rings next to the loop "
    "have no curvature at 16x, and the triharmonic patch stays worse there (icosphere 5 %: 3.7, 6.9, 9.0).",
    "holefill's times include its non-destructive cleaning, half-edge build and hole detection of the whole mesh "
    "(hence its growth with mesh size); the peers' fill times exclude building their own structures, given "
    "separately as times with conversions.",
)


def _machine() -> dict:
    cpu = platform.processor() or "?"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    mem = "?"
    try:
        with open("/proc/meminfo") as f:
            kb = int(f.readline().split()[1])
            mem = f"{kb / 2**20:.0f} GiB"
    except (OSError, ValueError, IndexError):
        pass
    commit = "?"
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                                timeout=10, cwd=Path.cwd()).stdout.strip() or "?"
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", "src", "python"],
                               capture_output=True, text=True, timeout=10, cwd=Path.cwd()).stdout.strip()
        if commit != "?" and dirty:
            commit += " plus uncommitted changes to " + ", ".join(sorted({l[3:] for l in dirty.splitlines()}))
    except (OSError, subprocess.SubprocessError):
        pass
    return dict(nproc=os.cpu_count(), cpu=cpu, memory=mem, python=platform.python_version(),
                system=f"{platform.system()} {platform.release()}", commit=commit)


def _fmt(x, digits: int = 3, scale: float = 1.0) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    x = x * scale
    if abs(x) >= 100:
        return f"{x:.0f}"
    return f"{x:.{digits}g}"


def _median(values) -> Optional[float]:
    vals = [v for v in values if v is not None and math.isfinite(v)]
    return float(np.median(vals)) if vals else None


def _ms(seconds: Optional[float]) -> str:
    if seconds is None:
        return "–"
    ms = seconds * 1e3
    return f"{ms:.0f}" if ms >= 100 else (f"{ms:.1f}" if ms >= 1 else f"{ms:.2f}")


def _plots(rows: List[dict], scaling: List[dict], names: List[str], ratios: Sequence[float], out_dir: Path,
           prefix: str) -> List[str]:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return []
    files = []
    markers = "osD^v<>ph*XP"
    # Chamfer vs missing ratio
    fig, ax = plt.subplots(figsize=(8, 5))
    colours = plt.get_cmap("tab20").colors
    for i, name in enumerate(names):
        xs, ys = [], []
        for r in ratios:
            med = _median([row["chamfer"] / row["diagonal"] * 1e3 for row in rows
                           if row["tool"] == name and row["kind"] == "cut" and row["ratio"] == r
                           and row.get("chamfer") is not None and not failed(row)])
            if med is not None:
                xs.append(r * 100)
                ys.append(med)
        if xs:
            style = "-" if name.startswith("holefill") else "--"
            ax.plot(xs, ys, style, marker=markers[i % len(markers)], label=name, color=colours[i % len(colours)],
                    lw=2.5 if name == "holefill" else 1)
    ax.set_xlabel("missing area (%)")
    ax.set_ylabel("median Chamfer distance (×1e-3 of the bounding-box diagonal)")
    ax.set_title("Accuracy on disc holes cut from the closed models (median over each tool's filled cases)",
                 fontsize=10)
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    path = out_dir / f"{prefix}chamfer_vs_ratio.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    files.append(path.name)
    # time vs boundary length / mesh size
    for series, xlabel, fname, xkey in (("boundary", "hole boundary edges", "time_vs_boundary.png", "boundary_edges"),
                                        ("mesh", "mesh faces", "time_vs_mesh_size.png", "faces")):
        pts = [r for r in scaling if r.get("series") == series and r.get("status") == "ok"]
        if not pts and series == "mesh":
            continue
        fig, ax = plt.subplots(figsize=(8, 5))
        tools = sorted({r["tool"] for r in pts}, key=lambda n: (not n.startswith("holefill"), n))
        for i, name in enumerate(tools):
            p = sorted((r[xkey] or r["size"], r["seconds"]) for r in pts if r["tool"] == name)
            xs, ys = zip(*p)
            k = _fit_exponent(xs, ys)
            ax.loglog(xs, ys, "-", marker=markers[i % len(markers)],
                      label=f"{name} (slope {k:.2f})" if k is not None else name)
        if series == "boundary":  # the cut cases too, as points (labelled when there is no scaling series)
            for i, name in enumerate(names):
                p = [(row["input_boundary_edges"], row["seconds"]) for row in rows
                     if row["tool"] == name and row["kind"] == "cut" and row.get("seconds")
                     and row.get("input_boundary_edges")]
                if p and (name in tools or not tools):
                    xs, ys = zip(*p)
                    k = tools.index(name) if name in tools else i
                    ax.scatter(xs, ys, s=8, alpha=0.3 if tools else 0.8, marker=markers[k % len(markers)],
                               label=None if tools else name)
            ax.set_xscale("log")
            ax.set_yscale("log")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("fill time (s)")
        ax.set_title("Time vs " + xlabel + (" (generated sphere cap; dots: cut cases)" if series == "boundary"
                                            else " (generated torus, ~100-edge hole)"))
        ax.grid(alpha=0.3, which="both")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
        fig.tight_layout()
        path = out_dir / f"{prefix}{fname}"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        files.append(path.name)
    return files


CASE_COLUMNS = ("tool", "model", "kind", "ratio", "seed", "input_boundary_edges", "input_faces", "status",
                "seconds", "total_seconds", "first_seconds", "chamfer_e3", "emd_e3", "hausdorff_e3", "normal_deviation_deg",
                "min_angle_p5", "min_angle_p50", "edge_ratio", "new_faces", "closed", "boundary_edges",
                "faces_lost", "self_intersections_created", "nonmanifold_edges", "nonmanifold_vertices",
                "breakage", "error")
SCALING_COLUMNS = ("tool", "series", "size", "faces", "boundary_edges", "status", "seconds", "total_seconds",
                   "peak_mb", "new_faces", "closed", "error")


def _write_csv(path: Path, rows: List[dict], columns: Sequence[str] = CASE_COLUMNS) -> None:
    """One line per measurement (distances ``*_e3`` in 1e-3 of the diagonal)."""
    import csv

    def cell(row: dict, col: str):
        if col.endswith("_e3"):
            v = row.get(col[:-3])
            return "" if v is None else f"{v / row['diagonal'] * 1e3:.4g}"
        if col == "breakage":
            return ";".join(breakage(row))
        v = row.get(col)
        if v is None:
            return ""
        if isinstance(v, float):
            return f"{v:.4g}"
        return str(v).replace("\n", " ")[:200]

    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for row in rows:
            w.writerow([cell(row, c) for c in columns])


def write_report(path: Path, *, rows: List[dict], scaling: List[dict], names: List[str], skipped: Dict[str, str],
                 tool_info: Dict[str, dict], profile: Profile, command: str, started: float, notes: List[str],
                 plots: List[str], machine: dict, quick: bool, io_section: Sequence[str] = (),
                 scale: Optional[dict] = None) -> None:
    cut = [r for r in rows if r["kind"] == "cut"]
    opened = [r for r in rows if r["kind"] == "open"]
    ratios = list(profile.ratios)
    L: List[str] = []
    add = L.append
    add("# Benchmarks: holefill beside MeshLab, MeshFix, MeshLib, CGAL, VTK and trimesh")
    add("")
    add(f"Generated by `{command}` on {_dt.datetime.now().strftime('%Y-%m-%d %H:%M')} "
        f"({'quick profile' if quick else 'full profile'}; {time.time() - started:.0f} s). "
        f"Machine: {machine['nproc']} cores ({machine['cpu']}), {machine['memory']} RAM, {machine['system']}, "
        f"Python {machine['python']}; holefill at commit `{machine['commit']}`. "
        "Regenerate with `make bench` (full) or `make bench-quick`. Every case's numbers: "
        f"[{Path(str(path)).stem.lower()}.csv]({Path(str(path)).stem.lower()}.csv), scaling: "
        f"[{Path(str(path)).stem.lower()}_scaling.csv]({Path(str(path)).stem.lower()}_scaling.csv).")
    add("")
    add("All tools run on the same holed meshes in the same run, one at a time, each tool group in its own "
        "worker process (imports warmed on a small mesh first). Times are the wall time of the tool's own "
        "filling call, conversions to and from its data structure excluded (holefill's time is the whole "
        "`fill_holes` call, including its welding and checks). Every tool runs with its default threading "
        "(holefill: rayon on all cores; MeshLib uses TBB in places). Distances are in units of 1e-3 of the model's bounding-box diagonal.")
    add("")
    # tools
    add("## Tools")
    add("")
    add("| tool | version | how it is called | status |")
    add("|---|---|---|---|")
    for t in ev.TOOLS:
        if t.name in skipped:
            add(f"| {t.name} | – | {t.settings} | **skipped: {skipped[t.name]}** |")
        elif t.name in names:
            info = tool_info.get(t.name, {})
            warm = f" (warm-up error: {info['warm_error']})" if info.get("warm_error") else ""
            add(f"| {t.name} | {info.get('info', '?')} | {t.settings} | run{warm} |")
    add("")
    # goals
    add("## Goals of the issues, as measured here")
    add("")
    for line in _goals(rows, scaling, names, ratios):
        add(f"- {line}")
    add("")
    summary = _summary(rows, names, ratios)
    if summary:
        add("## Summary: where holefill stands")
        add("")
        for line in summary:
            add(f"- {line}")
        add("")
    # cases
    n_models = sorted({r["model"] for r in cut})
    add("## Cases")
    add("")
    add(f"- Cut holes: {len({(r['model'], r['ratio'], r['seed']) for r in cut})} disc-shaped holes "
        f"(geodesic growth from a seeded face, verified to be topological discs) at "
        f"{', '.join(_pct(x) for x in ratios)} of the area, {profile.seeds} seed(s) each, in "
        f"{', '.join(n_models) or 'no model'}. Ground truth: the removed faces. Metrics from "
        f"{profile.n_samples} area-weighted samples of the patch and of the ground truth (EMD: the first "
        f"{profile.emd_samples} of each, exact optimal transport).")
    add(f"- Real open models, as they are (welded): {', '.join(sorted({r['model'] for r in opened})) or 'none'}; "
        f"times are the median of {profile.repeats_open} run(s) after {profile.warmups_open} untimed call(s) on "
        f"the same mesh (every tool alike); the first of those, in a worker that has only filled a small "
        f"mesh before, is given apart as the first call.")
    for n in notes:
        add(f"- {n}")
    add("")
    # accuracy tables
    for metric, title in (("chamfer", "Median Chamfer distance (two-sided)"), ("emd", "Median EMD"),
                          ("hausdorff", "Median Hausdorff distance")):
        add(f"## {title} by missing area, ×1e-3 of the diagonal (filled cases / cases)")
        add("")
        add("| tool | " + " | ".join(f"{_pct(r)}" for r in ratios) + " |")
        add("|---|" + "---:|" * len(ratios))
        for name in names:
            cells = []
            for r in ratios:
                sel = [x for x in cut if x["tool"] == name and x["ratio"] == r]
                vals = [x[metric] / x["diagonal"] * 1e3 for x in sel if x.get(metric) is not None and not failed(x)]
                cells.append(f"{_fmt(_median(vals))} ({len(vals)}/{len(sel)})" if sel else "–")
            add(f"| {name} | " + " | ".join(cells) + " |")
        add("")
    refs = [n for n in ("holefill", "CGAL triangulate_refine_and_fair_hole", "MeshLib fillHoleNicely") if n in names]
    if cut and "holefill" in refs and len(refs) > 1:
        add("## Median Chamfer per model, ×1e-3 of the diagonal: holefill / the better of CGAL and "
            "fillHoleNicely (bold where holefill's is higher)")
        add("")
        add("| model | " + " | ".join(f"{_pct(r)}" for r in ratios) + " |")
        add("|---|" + "---:|" * len(ratios))
        for model in n_models:
            cells = []
            for r in ratios:
                meds = {n: _median([_cd(x) for x in cut if x["tool"] == n and x["model"] == model and x["ratio"] == r
                                    and x.get("chamfer") is not None and not failed(x)]) for n in refs}
                peer = min((v for n, v in meds.items() if n != "holefill" and v is not None), default=None)
                ours = meds["holefill"]
                lose = ours is not None and peer is not None and ours > peer
                cell = f"{_fmt(ours)} / {_fmt(peer)}"
                cells.append(f"**{cell}**" if lose else cell)
            add(f"| {model} | " + " | ".join(cells) + " |")
        add("")
    if plots:
        add(f"![Chamfer vs missing ratio]({plots[0]})")
        add("")
    # quality
    add("## Patch quality (cut holes, filled cases; medians over cases)")
    add("")
    add("| tool | normal deviation (°) | min angle p5 (°) | min angle p50 (°) | patch/ring edge length | new faces |")
    add("|---|---:|---:|---:|---:|---:|")
    for name in names:
        sel = [x for x in cut if x["tool"] == name and not failed(x)]
        add(f"| {name} | {_fmt(_median([x.get('normal_deviation_deg') for x in sel]))} | "
            f"{_fmt(_median([x.get('min_angle_p5') for x in sel]))} | "
            f"{_fmt(_median([x.get('min_angle_p50') for x in sel]))} | "
            f"{_fmt(_median([x.get('edge_ratio') for x in sel]))} | "
            f"{_fmt(_median([x.get('new_faces') for x in sel]))} |")
    add("")
    # failures and breakage
    add("## Failures and breakage")
    add("")
    add("Failed: the tool raised, crashed, timed out or left the hole (or a real model's holes) open. Breakage "
        "(among the fills that ran): output with non-manifold edges or vertices, inconsistently oriented "
        "edges, new self-intersections (pairs of faces with at least one new face, exact test), input faces "
        "changed or lost (moved, re-triangulated, flipped or deleted; MeshLib's single-precision rounding is "
        "forgiven), components removed, non-finite coordinates.")
    add("")
    add("| tool | cut: failed | cut: broke | real: failed | real: broke | self-intersections created "
        "(cases / pairs) | faces changed or lost (cases / faces) | non-manifold (cases) | crashes / timeouts |")
    add("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name in names:
        c = [x for x in cut if x["tool"] == name]
        o = [x for x in opened if x["tool"] == name]
        allr = c + o
        si = [x for x in allr if (x.get("self_intersections_created") or 0) > 0]
        lost = [x for x in allr if x.get("faces_lost")]
        nm = [x for x in allr if "non-manifold" in breakage(x)]
        crash = sum(1 for x in allr if x["status"] in ("crash", "timeout"))
        add(f"| {name} | {sum(failed(x) for x in c)}/{len(c)} | {sum(bool(breakage(x)) for x in c)}/{len(c)} | "
            f"{sum(failed(x) for x in o)}/{len(o)} | {sum(bool(breakage(x)) for x in o)}/{len(o)} | "
            f"{len(si)} / {sum(x['self_intersections_created'] for x in si)} | "
            f"{len(lost)} / {sum(x['faces_lost'] for x in lost)} | {len(nm)} | {crash} |")
    add("")
    errors = sorted({(x["tool"], x["status"], (x.get("error") or "")[:160]) for x in rows
                     if x["status"] != "ok"})
    if errors:
        add("Errors seen (tool, status, first message):")
        add("")
        for t, s, e in errors[:40]:
            add(f"- {t}: {s}: {e}")
        add("")
    notes_seen: Dict[str, int] = {}
    for x in rows:
        if x["tool"].startswith("holefill"):
            for n in x.get("notes") or []:
                key = f"{x['tool']}: " + re.sub(r"\d+(\.\d+)?(e-?\d+)?", "N", n.split(": ", 1)[-1])
                notes_seen[key] = notes_seen.get(key, 0) + 1
    if notes_seen:
        add("Why holefill left holes open (its report's reasons; count of cases):")
        add("")
        for k, c in sorted(notes_seen.items(), key=lambda kv: (-kv[1], kv[0]))[:40]:
            add(f"- {k} ({c})")
        add("")
    # time
    add("## Time (ms)")
    add("")
    add("Cut holes: median over the cases each tool ran, by missing area.")
    add("")
    add("| tool | " + " | ".join(f"{_pct(r)}" for r in ratios) + " | all | all, with conversions |")
    add("|---|" + "---:|" * (len(ratios) + 2))
    for name in names:
        cells = [_ms(_median([x.get("seconds") for x in cut if x["tool"] == name and x["ratio"] == r]))
                 for r in ratios]
        cells.append(_ms(_median([x.get("seconds") for x in cut if x["tool"] == name])))
        cells.append(_ms(_median([x.get("total_seconds") for x in cut if x["tool"] == name])))
        add(f"| {name} | " + " | ".join(cells) + " |")
    add("")
    if opened:
        models = sorted({x["model"] for x in opened})
        add("Real open models: time in ms, and what happened (`open N`: N boundary edges left; `SI+N`: N new "
            "self-intersecting pairs; `lost N`: N input faces changed or lost; `NM`: non-manifold output).")
        add("")
        add("| tool | " + " | ".join(f"{m}" for m in models) + " |")
        add("|---|" + "---|" * len(models))
        for name in names:
            cells = []
            for m in models:
                x = next((x for x in opened if x["tool"] == name and x["model"] == m), None)
                if x is None:
                    cells.append("–")
                elif x["status"] != "ok":
                    cells.append(f"**{x['status']}**")
                else:
                    flags = []
                    if not x.get("output_faces"):
                        flags.append("empty output")
                    elif x.get("boundary_edges"):
                        flags.append(f"open {x['boundary_edges']}")
                    if (x.get("self_intersections_created") or 0) > 0:
                        flags.append(f"SI+{x['self_intersections_created']}")
                    if x.get("faces_lost"):
                        flags.append(f"lost {x['faces_lost']}")
                    if "non-manifold" in breakage(x):
                        flags.append("NM")
                    cells.append(_ms(x["seconds"]) + (f" ({', '.join(flags)})" if flags else ""))
            add(f"| {name} | " + " | ".join(cells) + " |")
        add("")
        info_rows = {x["model"]: x for x in opened}
        add("Inputs: " + "; ".join(
            f"{m}: {info_rows[m]['input_faces']} faces, {info_rows[m].get('input_holes', '?')} boundary pieces, "
            f"{info_rows[m].get('input_boundary_edges', '?')} boundary edges"
            for m in models) + ".")
        add("")
    # scaling
    if scaling:
        add("## Scaling")
        add("")
        add("Boundary series: a unit sphere with one round hole of h boundary edges (a 40° cap removed; the "
            "mesh is graded away from the hole, so it has O(h) faces). Mesh series: a closed torus grid with one "
            "hole of about 100 boundary edges. Each tool runs in a fresh worker per series, sizes ascending; "
            "peak memory is the worker's peak resident set during the call (the kernel's mark reset before "
            "it) above its resident set before the call, with the input already received, so it counts the "
            "tool's conversion, work and output. A tool whose fill took longer "
            f"than {profile.scaling_cap_s:g} s (or failed) is not run on the larger sizes. Tools: this project "
            f"and the {profile.scaling_peers} fastest peers (median time on the cut holes) that closed at "
            "least 90 % of them, plus MeshLib fillHoleNicely (the speed reference of issues 3 and 5); "
            "`holefill unfaired` is the fill alone, without refinement and fairing.")
        add("")
        for series, xkey, label in (("boundary", "boundary_edges", "boundary edges"), ("mesh", "faces", "faces")):
            pts = [r for r in scaling if r.get("series") == series]
            if not pts:
                continue
            tools = sorted({r["tool"] for r in pts}, key=lambda n: (not n.startswith("holefill"), n))
            sizes = sorted({r["size"] for r in pts if r.get("size")})
            measured: Dict[Tuple[str, int], dict] = {}
            for r in pts:
                measured.setdefault((r["tool"], r.get("size")), r)
            add(f"### Time (ms) and peak memory (MiB) against {label}")
            add("")
            if series == "mesh":
                add("In brackets: the time including the conversion to and from the tool's mesh structure, "
                    "where it is more than half again the fill time (holefill's time always includes its "
                    "welding, half-edge build and hole detection).")
                add("")
            add("| tool | " + " | ".join(str(s) for s in sizes) + " | exponent (all) | exponent (upper half) |")
            add("|---|" + "---:|" * (len(sizes) + 2))
            for name in tools:
                cells, xs, ys = [], [], []
                for s in sizes:
                    r = measured.get((name, s))
                    if r is None:
                        cells.append("–")
                    elif r["status"] != "ok":
                        cells.append(f"**{r['status']}**")
                    else:
                        extra = "" if r.get("closed", True) else " open"
                        total = (f" ({_ms(r['total_seconds'])})" if series == "mesh"
                                 and r["total_seconds"] > 1.5 * r["seconds"] + 0.005 else "")
                        cells.append(f"{_ms(r['seconds'])}{total} / {r['peak_mb']:.0f}{extra}")
                        xs.append(r.get(xkey) or s)
                        ys.append(r["seconds"])
                k_all = _fit_exponent(xs, ys)
                half = len(xs) // 2
                k_up = _fit_exponent(xs[half:], ys[half:]) if len(xs) >= 4 else None
                add(f"| {name} | " + " | ".join(cells) + f" | {_fmt(k_all)} | {_fmt(k_up)} |")
            add("")
            if series == "boundary":
                add("New faces per fill (the refining tools' patches grow as h², so their time cannot be "
                    "O(h log h)):")
                add("")
                add("| tool | " + " | ".join(str(s) for s in sizes) + " | exponent |")
                add("|---|" + "---:|" * (len(sizes) + 1))
                for name in tools:
                    cells, xs, ys = [], [], []
                    for s in sizes:
                        r = measured.get((name, s))
                        r = r if r is not None and r["status"] == "ok" else None
                        cells.append(str(r["new_faces"]) if r else "–")
                        if r:
                            xs.append(s)
                            ys.append(max(r["new_faces"], 1))
                    add(f"| {name} | " + " | ".join(cells) + f" | {_fmt(_fit_exponent(xs, ys))} |")
                add("")
            caps = [r for r in scaling if r.get("series") == series and r["status"] == "capped"]
            for r in caps:
                add(f"- {r['tool']}: {r['error']}.")
            if caps:
                add("")
        for p in plots[1:]:
            add(f"![{p}]({p})")
            add("")
    else:
        add("## Scaling")
        add("")
        add("Not run in this invocation.")
        add("")
    L.extend(io_section)
    if profile.scale:
        L.extend(bench_scale.report_lines(scale))
    add("## Notes")
    add("")
    for line in NOTES:
        add(f"- {line}")
    add("")
    if skipped:
        add("## Not run")
        add("")
        for name, why in skipped.items():
            add(f"- {name}: {why}")
        add("")
    path.write_text("\n".join(L) + "\n")


def _pct(ratio: float) -> str:
    """A missing-area ratio as a percentage, with a decimal only where it has one."""
    return f"{ratio:.1%}" if round(ratio * 1000) % 10 else f"{ratio:.0%}"


def _cd(x: dict) -> float:
    return x["chamfer"] / x["diagonal"] * 1e3


def _summary(rows: List[dict], names: List[str], ratios: Sequence[float]) -> List[str]:
    """Computed statements on the default pipeline against the peers."""
    out: List[str] = []
    cut = [r for r in rows if r["kind"] == "cut"]
    opened = [r for r in rows if r["kind"] == "open"]
    if "holefill" not in names:
        return out
    peers = [n for n in names if not n.startswith("holefill")]
    if cut:
        parts = []
        for r in ratios:
            sel = {n: [x for x in cut if x["tool"] == n and x["ratio"] == r] for n in names}
            meds = {}
            for n, xs in sel.items():
                ok = [x for x in xs if not failed(x) and x.get("chamfer") is not None]
                if xs and len(ok) >= 0.9 * len(xs):
                    meds[n] = _median([_cd(x) for x in ok])
            ranked = sorted((v, n) for n, v in meds.items() if v is not None and (n == "holefill" or n in peers))
            if ranked:
                rank = next((i + 1 for i, (_, n) in enumerate(ranked) if n == "holefill"), None)
                best_v, best_n = ranked[0]
                parts.append(f"{_pct(r)}: holefill {_fmt(meds.get('holefill'))}"
                             + (f", rank {rank} of {len(ranked)}" if rank else " (filled < 90 %)")
                             + (f", best {best_n} {_fmt(best_v)}" if best_n != "holefill" else " (best)"))
        out.append("Accuracy (median Chamfer, ×1e-3 diagonal; ranked among the default pipeline and the peers that "
                   "filled at least 90 % of the cases): " + "; ".join(parts) + ".")
        refs = [n for n in ("CGAL triangulate_refine_and_fair_hole", "MeshLib fillHoleNicely") if n in names]
        if refs:
            parts = []
            for r in ratios:
                keys = None
                for n in ["holefill", *refs]:
                    k = {(x["model"], x["seed"]) for x in cut if x["tool"] == n and x["ratio"] == r
                         and not failed(x) and x.get("chamfer") is not None}
                    keys = k if keys is None else keys & k
                vals = [_median([_cd(x) for x in cut if x["tool"] == n and x["ratio"] == r
                                 and (x["model"], x["seed"]) in keys]) for n in ["holefill", *refs]]
                parts.append(f"{_pct(r)} ({len(keys)} cases): " + " / ".join(_fmt(v) for v in vals))
            out.append(f"On the cases that holefill, {' and '.join(refs)} all filled, median Chamfer "
                       f"holefill / {' / '.join(refs)}: " + "; ".join(parts) + ".")
        hf_rows = [x for x in cut if x["tool"] == "holefill"]
        out.append(f"Breakage on the cut holes: holefill {sum(bool(breakage(x)) for x in hf_rows)} of {len(hf_rows)}; "
                   + ", ".join(f"{n} {sum(bool(breakage(x)) for x in cut if x['tool'] == n)}" for n in peers)
                   + " (a tool that fills nothing breaks nothing: see the failures).")
        out.append(f"Holes left open: holefill {sum(failed(x) for x in hf_rows)} of {len(hf_rows)} cut holes "
                   f"(it declines rather than fill badly; reasons below); " + ", ".join(
                       f"{n} {sum(failed(x) for x in cut if x['tool'] == n)}" for n in peers) + ".")
        med_hf = _median([x.get("seconds") for x in hf_rows])
        speeds = sorted((_median([x.get("seconds") for x in cut if x["tool"] == n]) or float("inf"), n) for n in peers)
        if speeds and med_hf is not None:
            out.append(f"Speed on the cut holes (median): holefill {_ms(med_hf)} ms; fastest peer {speeds[0][1]} "
                       f"{_ms(speeds[0][0])} ms; holefill is faster than "
                       f"{sum(1 for v, _ in speeds if v > med_hf)} of {len(speeds)} peers.")
    bunny = [x for x in opened if x["model"] == "stanford-bunny"]
    if bunny:
        h = next((x for x in bunny if x["tool"] == "holefill"), None)
        if h and h.get("seconds") is not None:
            faster = [x for x in bunny if x["tool"] in peers and x.get("seconds") is not None
                      and x["seconds"] < h["seconds"]]
            good = [f"{x['tool']} {_ms(x['seconds'])} ms" for x in faster if not failed(x) and not breakage(x)]
            bad = [f"{x['tool']} {_ms(x['seconds'])} ms ({', '.join((['left holes open'] if failed(x) else []) + breakage(x))})"
                   for x in faster if failed(x) or breakage(x)]
            ref = next((x for x in bunny if x["tool"] == "MeshLib fillHoleNicely"), None)
            first = (f" (first call {_ms(h['first_seconds'])} ms; MeshLib fillHoleNicely's {_ms(ref['first_seconds'])} ms)"
                     if ref and h.get("first_seconds") is not None and ref.get("first_seconds") is not None else "")
            out.append(f"Stanford bunny (all {h.get('input_holes')} holes): holefill {_ms(h['seconds'])} ms{first}"
                       + (", closed, no breakage" if not failed(h) and not breakage(h) else "")
                       + f"; faster and clean: {', '.join(good) or 'none'}; faster but failing or breaking: "
                       + (", ".join(bad) or "none") + ".")
    return out


def _goals(rows: List[dict], scaling: List[dict], names: List[str], ratios: Sequence[float]) -> List[str]:
    out = []
    cut = [r for r in rows if r["kind"] == "cut"]
    opened = [r for r in rows if r["kind"] == "open"]

    def med_cd(tool, ratio):
        return _median([x["chamfer"] / x["diagonal"] * 1e3 for x in cut if x["tool"] == tool and x["ratio"] == ratio
                        and x.get("chamfer") is not None and not failed(x)])

    refs = [t for t in ("CGAL triangulate_refine_and_fair_hole", "MeshLib fillHoleNicely") if t in names]
    if "holefill" in names and refs and cut:
        parts, met = [], True
        for r in ratios:
            ours = med_cd("holefill", r)
            theirs = [med_cd(t, r) for t in refs]
            ok = ours is not None and all(t is None or ours <= t for t in theirs)
            met &= ok
            parts.append(f"{_pct(r)}: {_fmt(ours)} vs " + " / ".join(_fmt(t) for t in theirs))
        out.append(f"Issue 4 — default median Chamfer no worse than {' and '.join(refs)} at every ratio: "
                   f"**{'met' if met else 'not met'}** ({'; '.join(parts)}).")
        er = _median([x.get("edge_ratio") for x in cut if x["tool"] == "holefill" and not failed(x)])
        out.append(f"Issue 4 — patch/ring edge-length ratio in 0.8–1.25: median {_fmt(er)} "
                   f"(**{'met' if er is not None and 0.8 <= er <= 1.25 else 'not met'}**).")
        p5 = _median([x.get("min_angle_p5") for x in cut if x["tool"] == "holefill" and not failed(x)])
        out.append(f"Issue 4 — p5 of the new triangles' minimum angles ≥ 25°: median over cases {_fmt(p5)}° "
                   f"(**{'met' if p5 is not None and p5 >= 25 else 'not met'}**).")
    if "holefill" in names and "MeshLib fillHoleNicely" in names and opened:
        parts, met = [], True
        for m in sorted({x["model"] for x in opened}):
            a = next((x for x in opened if x["tool"] == "holefill" and x["model"] == m), None)
            b = next((x for x in opened if x["tool"] == "MeshLib fillHoleNicely" and x["model"] == m), None)
            if a and b and a.get("seconds") is not None and b.get("seconds") is not None:
                met &= a["seconds"] <= b["seconds"]
                left = f", holefill left {a['boundary_edges']} boundary edges open" if a.get("boundary_edges") else ""
                first = (f"; first call {_ms(a['first_seconds'])} vs {_ms(b['first_seconds'])} ms"
                         if a.get("first_seconds") is not None and b.get("first_seconds") is not None else "")
                parts.append(f"{m} {_ms(a['seconds'])} vs {_ms(b['seconds'])} ms "
                             f"({_ms(b['total_seconds'])} ms with MeshLib's conversions{left}{first})")
        if parts:
            out.append("Issues 3/5 — on the real scans the default fill is no slower than MeshLib fillHoleNicely: "
                       f"**{'met' if met else 'not met'}** ({'; '.join(parts)}).")
    if "holefill" in names and cut:
        f = [x for x in cut if x["tool"] == "holefill"]
        out.append(f"Issue 3 — `auto` fills every cut hole: {sum(not failed(x) for x in f)}/{len(f)} filled, "
                   f"{sum(bool(breakage(x)) for x in f)} with breakage.")
    for tool in ("holefill", "holefill unfaired"):
        out.extend(_growth_goal(scaling, tool))
    return out


def _growth_goal(scaling: List[dict], tool: str) -> List[str]:
    out = []
    pts = sorted((r["boundary_edges"] or r["size"], r["seconds"]) for r in scaling
                 if r.get("series") == "boundary" and r["tool"] == tool and r["status"] == "ok")
    if len(pts) >= 2:
        xs, ys = zip(*pts)
        k = _fit_exponent(xs, ys)
        half = len(xs) // 2
        up = slice(half, None) if len(xs) >= 4 else slice(None)
        k_up = _fit_exponent(xs[up], ys[up])
        ref = _fit_exponent(xs[up], [x * math.log(x) for x in xs[up]])  # what h log h fits on these sizes
        ok = k_up is not None and ref is not None and k_up <= ref + 0.1
        out.append(f"Issue 5 — {tool}'s time against boundary length h: fitted exponent {_fmt(k)} over "
                   f"h = {xs[0]}…{xs[-1]}, {_fmt(k_up)} over the upper half, where h log h fits {_fmt(ref)} "
                   f"(no faster than O(h log h), within 0.1: **{'met' if ok else 'not met'}**).")
    return out


# --------------------------------------------------------------------------------------
# entry point


def run(
    *,
    quick: bool = False,
    out_dir: str = "docs",
    models_dir: Optional[str] = None,
    tools: Optional[Sequence[str]] = None,
    closed_models: Optional[Sequence[str]] = None,
    open_models: Optional[Sequence[str]] = None,
    ratios: Optional[Sequence[float]] = None,
    seeds: Optional[int] = None,
    scaling: Optional[bool] = None,
    report_name: str = "BENCHMARKS.md",
    command: Optional[str] = None,
    log=None,
) -> Path:
    """Runs the benchmark and writes ``out_dir/report_name`` (plus PNG plots and a JSON of
    every measurement); returns the report's path."""
    started = time.time()
    log = log or (lambda msg: print(msg, file=sys.stderr, flush=True))
    base = QUICK if quick else FULL
    profile = Profile(**{**base.__dict__})
    if closed_models is not None:
        profile.closed_models = list(closed_models)
    if open_models is not None:
        profile.open_models = list(open_models)
    if ratios is not None:
        profile.ratios = list(ratios)
    if seeds is not None:
        profile.seeds = seeds
    if scaling is not None:
        profile.scaling = scaling
    models = Path(models_dir) if models_dir else default_models_dir()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    log_dir = Path(os.environ.get("TMPDIR", "/tmp")) / f"holefill-bench-{os.getpid()}"
    log_dir.mkdir(parents=True, exist_ok=True)

    wanted = list(tools) if tools else [t.name for t in ev.TOOLS]
    for n in wanted:
        ev.get_tool(n)  # unknown names fail early
    skipped: Dict[str, str] = {}
    for name, (ok, why) in tool_availability(wanted).items():
        if not ok:
            skipped[name] = why
    names = [n for n in wanted if n not in skipped]
    log(f"holefill bench: {len(names)} tool(s) to run, {len(skipped)} skipped")
    workers: Dict[str, Worker] = {}
    tool_info: Dict[str, dict] = {}
    for group, members in _groups(names).items():
        w = Worker(members, str(log_dir / f"{group}.log"))
        try:
            status = w.start()
        except RuntimeError as exc:
            for m in members:
                skipped[m] = f"failed to start: {exc}"
            continue
        for m in members:
            st = status[m]
            if not st["available"]:
                skipped[m] = f"failed to import: {st['info']}"
            else:
                tool_info[m] = st
        workers[group] = w
    names = [n for n in names if n not in skipped]
    for n, why in skipped.items():
        log(f"  skipped {n}: {why}")

    log("cutting holes")
    cases, notes = make_cases(profile, models, log)
    for n in notes:
        log(f"  {n}")
    log(f"running {len(names)} tools on {len(cases)} cases")
    rows = run_accuracy(cases, names, profile, workers, log)
    for w in workers.values():
        w.close()

    scaling_rows: List[dict] = []
    if profile.scaling and names:
        chosen = [n for n in ("holefill", "holefill unfaired") if n in names]
        peers = [n for n in names if not n.startswith("holefill")]
        speed = []
        for n in peers:
            c = [x for x in rows if x["tool"] == n and x["kind"] == "cut"]
            if c and sum(not failed(x) for x in c) >= 0.9 * len(c):
                speed.append((_median([x.get("seconds") for x in c]) or float("inf"), n))
        chosen += [n for _, n in sorted(speed)[: profile.scaling_peers]]
        if "MeshLib fillHoleNicely" in names and "MeshLib fillHoleNicely" not in chosen:
            chosen.append("MeshLib fillHoleNicely")
        log(f"scaling: {', '.join(chosen)}")
        scaling_rows = run_scaling(chosen, profile, log_dir, log)

    from . import bench_io

    io_meshes = [(n, *load_model(n, models)) for n in [*profile.closed_models, *profile.open_models]
                 if (models / f"{n}.obj").is_file()]
    if not quick:
        io_meshes.append(("icosphere", *icosphere(8)))
    io_section = bench_io.run_section(io_meshes, log=log)
    scale_row = None
    if profile.scale and scaling is not False:
        scale_row = bench_scale.measure(log=log)

    prefix = "bench_" if report_name == "BENCHMARKS.md" else Path(report_name).stem.lower() + "_"
    plots = _plots(rows, scaling_rows, names, profile.ratios, out, prefix)
    machine = _machine()
    cmd = command or "holefill bench" + (" --quick" if quick else "")
    report = out / report_name
    write_report(report, rows=rows, scaling=scaling_rows, names=names, skipped=skipped, tool_info=tool_info,
                 profile=profile, command=cmd, started=started, notes=notes, plots=plots, machine=machine,
                 quick=quick, io_section=io_section, scale=scale_row)
    from . import bench_repair

    with report.open("a") as fh:
        fh.write("\n".join(bench_repair.section(profile.open_models, models, log, quick=quick)) + "\n")
    from . import bench_learn  # the section "Learned completion" (MU-GAN; a note where torch is missing)

    with report.open("a") as fh:
        fh.write("\n".join(bench_learn.section(models, log, quick=quick)) + "\n")
    if not quick:  # the section "Many files": holefill batch on 200 generated files
        from .bench_batch import append_to_report

        append_to_report(report, 200, cmd, log)
    raw = dict(machine=machine, scale=scale_row, command=cmd, profile={k: (list(v) if isinstance(v, (list, tuple)) else v)
                                                       for k, v in profile.__dict__.items()},
               skipped=skipped, tools=tool_info, rows=rows, scaling=scaling_rows)
    raw_path = log_dir / (Path(report_name).stem.lower() + ".json")
    raw_path.write_text(json.dumps(raw, default=str) + "\n")
    stem = Path(report_name).stem.lower()
    _write_csv(out / f"{stem}.csv", rows)
    _write_csv(out / f"{stem}_scaling.csv", scaling_rows, SCALING_COLUMNS)
    log(f"wrote {report}, {stem}.csv and {stem}_scaling.csv ({time.time() - started:.0f} s); "
        f"every measurement as JSON in {raw_path}")
    return report

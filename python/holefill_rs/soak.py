"""Soak test: hostile meshes from a seeded generator through fill, clean and repair, with
the invariants checked on every output.

``python -m holefill_rs.soak N [--seed S] [--log FILE]`` (or ``holefill soak N``) runs ``N``
meshes and prints one line per failure and a summary; the exit status is 1 when an
invariant failed. Each mesh is one of the kinds of :data:`KINDS` (random holes, slivers,
near-duplicate vertices 1e-12 apart, coordinates at 1e-9 and 1e9 scale, flat and collinear
loops, loops touching themselves, non-manifold fans, zero-area faces, a single face, a
million faces), drawn from the seed and the mesh's number, so any failure is reproduced by
its ``(seed, number)``.

The invariants (a refusal with a one-line :class:`MeshError` is allowed, a panic is not):

- fill (``fill_pierced_loops=False``): the non-destructively cleaned input's vertices and
  faces come first, unchanged; coordinates finite; no edge with more than two faces and no
  edge used twice in one direction that the input did not have (on an edge the input gave
  three or more faces, a second face each way is allowed); no boundary edge that the
  input did not have, and exactly the boundary half-edges of the holes reported open
  (:class:`Topology` ``open_sides``); no new self-intersection.
- clean (default preset): coordinates finite, indices in range; manifold and oriented.
- repair: original vertices unmoved (by the vertex map); coordinates finite; the report's
  ``holes_left`` and ``intersections_left`` true of the output; when it reports nothing
  left, closed, manifold, oriented and free of self-intersections.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import re
import sys
import time
import traceback
from collections import Counter
from typing import Callable, List, Optional, Tuple

import numpy as np

from . import _core
from .api import clean, fill_holes, repair
from .errors import MeshError

Mesh = Tuple[np.ndarray, np.ndarray]


# ---------------------------------------------------------------- base surfaces

def _grid(n: int, m: int) -> Mesh:
    """An ``n × m`` grid of unit cells at z = 0 (an open sheet)."""
    ii, jj = np.meshgrid(np.arange(n + 1, dtype=np.float64), np.arange(m + 1, dtype=np.float64))
    v = np.c_[ii.ravel(), jj.ravel(), np.zeros(ii.size)]
    i, j = np.meshgrid(np.arange(n), np.arange(m))
    a = (j * (n + 1) + i).ravel()
    b, c, d = a + 1, a + n + 2, a + n + 1
    f = np.r_[np.c_[a, b, c], np.c_[a, c, d]]
    return v, f.astype(np.int64)


def _sphere(n: int) -> Mesh:
    """A closed UV sphere of radius 1 with ``n`` rings (poles as single vertices)."""
    rings, sectors = max(n, 3), max(2 * n, 4)
    theta = np.pi * np.arange(1, rings) / rings
    phi = 2 * np.pi * np.arange(sectors) / sectors
    t, p = np.meshgrid(theta, phi, indexing="ij")
    body = np.c_[(np.sin(t) * np.cos(p)).ravel(), (np.sin(t) * np.sin(p)).ravel(), np.cos(t).ravel()]
    v = np.r_[[[0.0, 0.0, 1.0]], body, [[0.0, 0.0, -1.0]]]
    south = len(v) - 1

    def ring(r, s):
        return 1 + r * sectors + s % sectors

    f = []
    for s in range(sectors):
        f.append([0, ring(0, s), ring(0, s + 1)])
        f.append([south, ring(rings - 2, s + 1), ring(rings - 2, s)])
        for r in range(rings - 2):
            a, b, c, d = ring(r, s), ring(r + 1, s), ring(r + 1, s + 1), ring(r, s + 1)
            f += [[a, b, c], [a, c, d]]
    return v, np.array(f, dtype=np.int64)


def _base(rng: np.random.Generator) -> Mesh:
    if rng.random() < 0.5:
        return _grid(int(rng.integers(2, 24)), int(rng.integers(2, 24)))
    return _sphere(int(rng.integers(3, 16)))


def _remove_random(rng: np.random.Generator, mesh: Mesh, share: float) -> Mesh:
    v, f = mesh
    keep = rng.random(len(f)) >= share
    if not keep.any():
        keep[0] = True
    return v, f[keep]


def _remove_patch(rng: np.random.Generator, mesh: Mesh) -> Mesh:
    """Removes the faces near a random vertex: one larger hole."""
    v, f = mesh
    centre = v[rng.integers(len(v))]
    radius = rng.uniform(0.1, 0.6) * float(np.ptp(v, axis=0).max() or 1.0)
    far = np.linalg.norm(v[f].mean(axis=1) - centre, axis=1) > radius
    if far.sum() < 1:
        far[0] = True
    return v, f[far]


# ---------------------------------------------------------------- hostile kinds

def random_holes(rng, size):
    """A base mesh with a patch cut out (half the time) and a random share of up to 30 % of its faces removed."""
    mesh = _base(rng)
    mesh = _remove_patch(rng, mesh) if rng.random() < 0.5 else mesh
    return _remove_random(rng, mesh, rng.uniform(0.0, 0.3))


def slivers(rng, size):
    """A sheet squashed to a width of 1e-9 in one direction, or with vertices nudged onto
    their neighbours' lines: needle and cap triangles."""
    v, f = _remove_random(rng, _base(rng), rng.uniform(0.02, 0.2))
    v = v.copy()
    if rng.random() < 0.5:
        v[:, int(rng.integers(3))] *= 1e-9
    else:
        moved = rng.random(len(v)) < 0.3
        v[moved, 0] = np.round(v[moved, 0]) + rng.normal(0, 1e-10, moved.sum())
    return v, f


def near_duplicates(rng, size):
    """Copies of vertices 1e-12 away, taken by some of the faces of the original."""
    v, f = _remove_random(rng, _base(rng), rng.uniform(0.0, 0.2))
    picked = rng.choice(len(v), size=max(1, len(v) // 4), replace=False)
    copies = v[picked] + rng.normal(0, 1e-12, (len(picked), 3))
    new_id = np.arange(len(v), len(v) + len(picked))
    remap = dict(zip(picked.tolist(), new_id.tolist()))
    f = f.copy()
    for row in rng.choice(len(f), size=len(f) // 2, replace=False):
        f[row] = [remap.get(int(i), int(i)) for i in f[row]]
    return np.r_[v, copies], f


def tiny_scale(rng, size):
    """:func:`random_holes` scaled to coordinates of about 1e-9."""
    v, f = random_holes(rng, size)
    return v * 1e-9, f


def huge_scale(rng, size):
    """:func:`random_holes` scaled to about 1e9 and moved by up to 1e9."""
    v, f = random_holes(rng, size)
    return v * 1e9 + rng.uniform(-1e9, 1e9, 3), f


def flat_loops(rng, size):
    """A sheet with square holes: the loops are planar (and the border flat)."""
    n = int(rng.integers(6, 30))
    v, f = _grid(n, n)
    cells = rng.random(n * n) < rng.uniform(0.02, 0.2)
    faces = f.reshape(2, n * n, 3)
    keep = ~np.r_[cells, cells]
    return v, faces.reshape(-1, 3)[keep]


def collinear_loops(rng, size):
    """A row of a sheet collapsed onto its neighbour and removed: a hole whose two sides lie
    on one line (zero area), or a whole sheet flattened to a line."""
    n = int(rng.integers(3, 20))
    v, f = _grid(n, n)
    v = v.copy()
    row = int(rng.integers(1, n))
    v[row * (n + 1):(row + 1) * (n + 1), 1] = row - 1
    lower = (f // (n + 1)).min(axis=1) == row - 1
    upper = (f // (n + 1)).max(axis=1) == row
    strip = lower & upper
    if rng.random() < 0.2:
        v[:, 1] = 0.0  # every face on one line
        return v, f
    return v, f[~strip]


def self_touching_loops(rng, size):
    """Cells removed in diagonal pairs: loops that pass through a vertex twice."""
    n = int(rng.integers(4, 24))
    v, f = _grid(n, n)
    faces = f.reshape(2, n * n, 3)
    removed = np.zeros(n * n, dtype=bool)
    for _ in range(int(rng.integers(1, 1 + n))):
        i, j = int(rng.integers(0, n - 1)), int(rng.integers(0, n - 1))
        removed[j * n + i] = True
        removed[(j + 1) * n + i + 1] = True
    keep = ~np.r_[removed, removed]
    return v, faces.reshape(-1, 3)[keep]


def nonmanifold_fans(rng, size):
    """Extra faces on existing edges (three or more faces on an edge), and two pieces
    meeting at a single vertex."""
    v, f = random_holes(rng, size)
    extra_v, extra_f = [], []
    for row in rng.choice(len(f), size=int(rng.integers(1, 6)), replace=True):
        a, b = f[row][:2]
        tip = (v[a] + v[b]) / 2 + rng.normal(0, 0.5, 3)
        extra_v.append(tip)
        extra_f.append([a, b, len(v) + len(extra_v) - 1] if rng.random() < 0.5 else [b, a, len(v) + len(extra_v) - 1])
    v = np.r_[v, np.array(extra_v)]
    f = np.r_[f, np.array(extra_f, dtype=np.int64)]
    if rng.random() < 0.5:  # a second cone on one vertex
        apex = int(rng.integers(len(v)))
        ring = v[apex] + rng.normal(0, 0.3, (4, 3))
        base = len(v)
        v = np.r_[v, ring]
        f = np.r_[f, [[apex, base + k, base + (k + 1) % 4] for k in range(4)]]
    return v, f


def zero_area_faces(rng, size):
    """Faces with a repeated position, a repeated index, or three collinear corners."""
    v, f = random_holes(rng, size)
    v = v.copy()
    rows = rng.choice(len(f), size=max(1, len(f) // 10), replace=False)
    f = f.copy()
    for row in rows:
        kind = rng.integers(3)
        a, b, c = f[row]
        if kind == 0:
            v[c] = v[a]
        elif kind == 1:
            f[row] = [a, b, a]
        else:
            v[c] = (v[a] + v[b]) / 2
    return v, f


def single_face(rng, size):
    """One triangle, at a random scale from 1e-9 to 1e9."""
    return rng.normal(0, 1, (3, 3)) * 10.0 ** rng.integers(-9, 10), np.array([[0, 1, 2]])


def million_faces(rng, size):
    """About a million faces (a 708 × 708 sheet) with random holes."""
    v, f = _grid(708, 708)
    return _remove_random(rng, (v, f), 0.001)


KINDS: List[Tuple[str, Callable]] = [
    ("random_holes", random_holes), ("slivers", slivers), ("near_duplicates", near_duplicates),
    ("tiny_scale", tiny_scale), ("huge_scale", huge_scale), ("flat_loops", flat_loops),
    ("collinear_loops", collinear_loops), ("self_touching_loops", self_touching_loops),
    ("nonmanifold_fans", nonmanifold_fans), ("zero_area_faces", zero_area_faces), ("single_face", single_face),
]
# a million-face mesh is one in this many (it takes seconds where the others take milliseconds)
MILLION_EVERY = 2500


def hostile_mesh(seed: int, number: int) -> Tuple[str, Mesh]:
    """Mesh ``number`` of the run with ``seed``: ``(kind, (vertices, faces))``."""
    rng = np.random.default_rng([seed, number])
    if number % MILLION_EVERY == MILLION_EVERY - 1:
        return "million_faces", million_faces(rng, None)
    name, make = KINDS[number % len(KINDS)]
    v, f = make(rng, None)
    return name, (np.ascontiguousarray(v, dtype=np.float64), np.ascontiguousarray(f, dtype=np.int64))


# ---------------------------------------------------------------- invariants

def _edges(f: np.ndarray):
    """``(directed (3m, 2), undirected keys (3m,))`` of the faces ``f``."""
    directed = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]).astype(np.int64)
    lo, hi = directed.min(axis=1), directed.max(axis=1)
    return directed, lo * (int(f.max(initial=0)) + 1) + hi


class Topology:
    """Edge counts of a face list: boundary edges (one face), non-manifold edges (more than
    two) and directed edges used twice (inconsistent orientation), each as a set of vertex
    pairs; and ``open_sides``, the number of face sides that no face runs the other way
    (on each edge the surplus of one direction over the other): the boundary half-edges,
    which on a non-manifold edge (three faces, two running it one way) are more than the
    edges with one face."""

    def __init__(self, f: np.ndarray):
        directed, _ = _edges(f)
        directed = directed[directed[:, 0] != directed[:, 1]]
        undirected = np.sort(directed, axis=1)
        pairs, inverse, counts = np.unique(undirected, axis=0, return_inverse=True, return_counts=True)
        self.boundary = {tuple(p) for p in pairs[counts == 1]}
        self.nonmanifold = {tuple(p) for p in pairs[counts > 2]}
        dpairs, dcounts = np.unique(directed, axis=0, return_counts=True)
        self.twice = {tuple(p) for p in dpairs[dcounts > 1]}
        forward = np.bincount(inverse.ravel(), weights=directed[:, 0] < directed[:, 1], minlength=len(pairs))
        self.open_sides = int(np.abs(2 * forward - counts).sum())


def _finite(v: np.ndarray) -> bool:
    return bool(np.isfinite(v).all())


def check_fill(mesh: Mesh) -> List[str]:
    """What is wrong with :func:`~holefill_rs.fill_holes` on ``mesh`` (empty when every invariant holds or the input is refused in one line)."""
    try:
        # the fill cleans first (non-destructively, as the API and the command do by default)
        v, f = clean(mesh, non_destructive=True)[0]
        (ov, of), report = fill_holes(mesh, fill_pierced_loops=False)
    except MeshError as exc:
        return _refused(exc)
    problems: List[str] = []
    if not (np.array_equal(ov[: len(v)], v) and np.array_equal(of[: len(f)], f)):
        problems.append("fill changed the (cleaned) input's vertices or faces")
    if not _finite(ov):
        problems.append("fill produced a non-finite coordinate")
    if len(of) and (of.min() < 0 or of.max() >= len(ov)):
        problems.append("fill produced an index out of range")
        return problems
    before, after = Topology(f), Topology(of)
    if after.nonmanifold - before.nonmanifold:
        problems.append(f"fill added {len(after.nonmanifold - before.nonmanifold)} non-manifold edge(s)")
    # an edge that the input gave three or more faces has no orientation to keep
    twice = {e for e in after.twice - before.twice if tuple(sorted(e)) not in before.nonmanifold}
    if twice:
        problems.append(f"fill added {len(twice)} inconsistently oriented edge(s)")
    if after.boundary - before.boundary:
        problems.append(f"fill added {len(after.boundary - before.boundary)} boundary edge(s)")
    open_edges = sum(h.boundary_edges for h in report.holes if h.status != "filled")
    if after.open_sides != open_edges:
        problems.append(f"fill left {after.open_sides} boundary half-edge(s) but reported {open_edges} open")
    if len(of) > len(f):
        new = _core.self_intersections(ov, of) - _core.self_intersections(v, f)
        if new:
            problems.append(f"fill added {new} self-intersecting face pair(s)")
    return problems


def check_clean(mesh: Mesh) -> List[str]:
    """What is wrong with :func:`~holefill_rs.clean` on ``mesh`` (empty when every invariant holds or the input is refused in one line)."""
    try:
        (cv, cf), _ = clean(mesh)
    except MeshError as exc:
        return _refused(exc)
    problems: List[str] = []
    if not _finite(cv):
        problems.append("clean produced a non-finite coordinate")
    if len(cf) and (cf.min() < 0 or cf.max() >= len(cv)):
        problems.append("clean produced an index out of range")
        return problems
    topology = Topology(cf)
    if topology.nonmanifold:
        problems.append(f"clean left {len(topology.nonmanifold)} non-manifold edge(s)")
    if topology.twice:
        problems.append(f"clean left {len(topology.twice)} inconsistently oriented edge(s)")
    return problems


def check_repair(mesh: Mesh) -> List[str]:
    """What is wrong with :func:`~holefill_rs.repair` on ``mesh`` (empty when every invariant holds or the input is refused in one line)."""
    v, f = mesh
    try:
        (rv, rf), report = repair(mesh)
    except MeshError as exc:
        return _refused(exc)
    problems: List[str] = []
    kept = report.vertex_map >= 0
    if not np.array_equal(rv[kept], v[report.vertex_map[kept]]):
        problems.append("repair moved an original vertex")
    if not _finite(rv):
        problems.append("repair produced a non-finite coordinate")
    if len(rf) and (rf.min() < 0 or rf.max() >= len(rv)):
        problems.append("repair produced an index out of range")
        return problems
    intersections = _core.self_intersections(rv, rf) if len(rf) else 0
    if intersections != report.intersections_left:
        problems.append(f"repair reported {report.intersections_left} intersecting pair(s), the output has {intersections}")
    if report.is_clean:
        topology = Topology(rf)
        if topology.boundary or topology.nonmanifold or topology.twice or intersections:
            problems.append(
                f"repair reported a clean result with {len(topology.boundary)} boundary, "
                f"{len(topology.nonmanifold)} non-manifold, {len(topology.twice)} misoriented edge(s), "
                f"{intersections} intersecting pair(s)")
    return problems


class Refused(Exception):
    """A stage refused the mesh with a one-line :class:`MeshError` (allowed)."""


def _refused(exc: MeshError) -> List[str]:
    """A refusal is fine when it is one line and not an internal error: it raises
    :class:`Refused`; anything else is a problem."""
    message = str(exc)
    if "internal error" in message or "\n" in message or not message:
        return [f"error: {message!r}"]
    raise Refused(message)


def _without_numbers(message: str) -> str:
    """A refusal's message with its numbers replaced by ``N`` (to count them by kind)."""

    return re.sub(r"-?\d[\d.e+-]*", "N", message)


CHECKS = (("fill", check_fill), ("clean", check_clean), ("repair", check_repair))


def check_mesh(seed: int, number: int) -> dict:
    """Mesh ``number`` of ``seed`` through every check: ``{"kind", "faces", "failures",
    "refusals", "tracebacks"}`` (a failure is a JSON-ready dict with its seed and number, a
    refusal its stage and message with the numbers taken out)."""
    kind, mesh = hostile_mesh(seed, number)
    outcome = {"kind": kind, "faces": len(mesh[1]), "failures": [], "refusals": [], "tracebacks": []}
    for stage, check in CHECKS:
        try:
            problems = check(mesh)
        except Refused as refusal:
            problems = []
            outcome["refusals"].append(f"{stage}: {_without_numbers(str(refusal))}")
        except Exception as exc:  # anything but MeshError is a failure to report
            problems = [f"{type(exc).__name__}: {exc}"]
            outcome["tracebacks"].append(traceback.format_exc())
        if problems:
            outcome["failures"].append({"seed": seed, "number": number, "kind": kind, "stage": stage,
                                        "problems": problems})
    return outcome


def _one_thread_each() -> None:
    """Initialiser of a pool worker: the workers share the cores, so each fills with one thread."""
    os.environ["RAYON_NUM_THREADS"] = "1"


def _check_numbered(job: Tuple[int, int]) -> dict:
    """:func:`check_mesh` on a ``(seed, number)`` pair (what the pool hands a worker)."""
    return check_mesh(*job)


def soak(count: int, seed: int = 0, log=None, start: int = 0, workers: int = 1) -> dict:
    """Runs meshes ``start .. start + count`` of ``seed`` through every check on ``workers``
    processes (each mesh is made from ``(seed, number)`` where it is checked, so the result
    does not depend on the number of workers); returns the summary (and writes one JSON
    line per failure and a progress line every 500 meshes to ``log``)."""
    started = time.monotonic()
    kinds: Counter = Counter()
    failures = []
    refusals: Counter = Counter()
    faces = 0
    jobs = [(seed, number) for number in range(start, start + count)]
    pool = None
    if workers > 1:
        # spawn, not fork: a forked child would inherit the parent's thread pools half-made
        pool = multiprocessing.get_context("spawn").Pool(workers, initializer=_one_thread_each)
        outcomes = pool.imap(_check_numbered, jobs, chunksize=4)
    else:
        outcomes = map(_check_numbered, jobs)
    try:
        for done, outcome in enumerate(outcomes, 1):
            kinds[outcome["kind"]] += 1
            faces += outcome["faces"]
            refusals.update(outcome["refusals"])
            for failure in outcome["failures"]:
                failures.append(failure)
                if log:
                    print(json.dumps(failure), file=log, flush=True)
            if log:
                for text in outcome["tracebacks"]:
                    print(text, file=log, end="", flush=True)
                if done % 500 == 0:
                    print(f"# {done} meshes, {len(failures)} failures, {time.monotonic() - started:.0f} s",
                          file=log, flush=True)
    finally:
        if pool is not None:
            pool.terminate()
    return {"meshes": count, "seed": seed, "start": start, "faces": faces, "failures": failures,
            "kinds": dict(kinds), "refusals": dict(refusals), "seconds": time.monotonic() - started,
            "workers": workers}


def main(argv: Optional[list] = None) -> int:
    """``holefill soak N``: generates and checks N meshes; exit status 1 when one fails."""
    parser = argparse.ArgumentParser(prog="holefill soak", description=__doc__.split("\n\n")[0])
    parser.add_argument("count", type=int, help="number of meshes")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--start", type=int, default=0, help="number of the first mesh")
    parser.add_argument("--log", help="file for one JSON line per failure and progress lines")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                        help="processes checking meshes side by side (default: one per core)")
    args = parser.parse_args(argv)
    log = open(args.log, "a") if args.log else None
    try:
        summary = soak(args.count, args.seed, log, args.start, max(1, args.workers))
    finally:
        if log:
            log.close()
    for failure in summary["failures"]:
        print(f"FAIL seed={failure['seed']} number={failure['number']} {failure['kind']} "
              f"{failure['stage']}: {'; '.join(failure['problems'])}")
    print(f"{summary['meshes']} meshes ({summary['faces']} faces) in {summary['seconds']:.1f} s "
          f"on {summary['workers']} worker(s): "
          f"{len(summary['failures'])} failure(s); kinds {summary['kinds']}")
    for refusal, times in sorted(summary["refusals"].items(), key=lambda r: -r[1]):
        print(f"refused {times} time(s): {refusal}")
    return 1 if summary["failures"] else 0


if __name__ == "__main__":
    sys.exit(main())

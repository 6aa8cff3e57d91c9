"""The scale benchmark: one generated mesh of about 5,000,000 faces with 10,000 holes of 3 to
500 boundary edges, filled with the default options.

It measures, each in a fresh process so that the peak memory is that of the work alone:

* the fill (``fill_holes`` on the arrays, as a Python user calls it): wall time, the time
  the report gives, and the process's peak resident set during the call;
* ``holefill fill IN.ply -o OUT.ply`` end to end, process start to file written (read,
  fill, write binary PLY): wall time and the process's peak resident set.

``python -m holefill_rs.bench.scale [--faces N] [--holes K]`` prints the figures as JSON;
``holefill bench`` adds them to docs/BENCHMARKS.md (:func:`report_lines`).
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import numpy as np

FACES = 5_000_000
HOLES = 10_000
MIN_EDGES = 3
MAX_EDGES = 500
# the sizes follow a Pareto law of this exponent, P(edges > x) = (3 / x)^a, so that most
# holes are small (median about 5 edges), a few dozen exceed 100 edges, and the holes
# remove about 6 % of the faces
PARETO_EXPONENT = 1.5
# the grid is made this much larger than the faces asked for, so that about that many are
# left once the holes are cut (they remove about 8 % of them)
GRID_MARGIN = 1.085


def _hole_sizes(holes: int, high: int, rng: np.random.Generator) -> np.ndarray:
    """Boundary edge counts to aim at, largest first: a truncated Pareto law from 3 to
    ``high``, with one hole of the largest size."""
    u = rng.random(holes)
    low = MIN_EDGES
    a = PARETO_EXPONENT
    # inverse of the truncated Pareto distribution function
    span = 1.0 - (low / high) ** a
    edges = low / (1.0 - u * span) ** (1.0 / a)
    edges[0] = high
    return np.sort(edges)[::-1]


def wavy_torus_with_holes(faces: int = FACES, holes: int = HOLES, seed: int = 0,
                          max_edges: int = MAX_EDGES) -> Tuple[np.ndarray, np.ndarray]:
    """A closed wavy torus (a grid of ``n × m`` quads, ``n = 2m``, each split in two, its
    tube's radius rippled) with ``holes`` disjoint holes cut in it, about ``faces`` triangles
    left:
    single triangles (3 edges) and discs of grid cells whose boundary has about 4 to 500
    edges up to ``max_edges`` (a disc of radius ``rho`` cells has about ``8 rho`` of them), at random
    places at least one cell apart. Returns ``(vertices, faces)`` with unused vertices
    dropped."""
    rng = np.random.default_rng(seed)
    m = max(16, int(round(math.sqrt(GRID_MARGIN * faces / 4.0))))
    n = 2 * m
    big, small = 1.0, 0.4
    i, j = np.meshgrid(np.arange(n), np.arange(m), indexing="ij")
    u, w = 2 * math.pi * i / n, 2 * math.pi * j / m
    tube = small * (1.0 + 0.08 * np.sin(7 * u) * np.sin(5 * w))
    vertices = np.c_[((big + tube * np.cos(w)) * np.cos(u)).ravel(),
                     ((big + tube * np.cos(w)) * np.sin(u)).ravel(),
                     (tube * np.sin(w)).ravel()]
    idx = lambda a, b: (a % n) * m + (b % m)  # noqa: E731
    a, b = i.ravel(), j.ravel()
    q0, q1, q2, q3 = idx(a, b), idx(a + 1, b), idx(a + 1, b + 1), idx(a, b + 1)
    first, second = np.c_[q0, q1, q2], np.c_[q0, q2, q3]  # the two triangles of cell a * m + b
    keep_first = np.ones(n * m, dtype=bool)
    keep_second = np.ones(n * m, dtype=bool)
    taken = np.zeros((n, m), dtype=bool)
    placed = 0
    for edges in _hole_sizes(holes, max_edges, rng):
        rho = max(edges / 8.0, 0.5)
        reach = int(math.ceil(rho)) + 2
        offsets = np.arange(-reach, reach + 1)
        di, dj = np.meshgrid(offsets, offsets, indexing="ij")
        dist = np.hypot(di, dj)
        for _ in range(100):
            ci, cj = int(rng.integers(n)), int(rng.integers(m))
            rows, cols = (ci + offsets) % n, (cj + offsets) % m
            if not taken[np.ix_(rows, cols)][dist <= rho + 1.5].any():
                break
        else:
            continue  # no room left for a hole this large
        block = taken[np.ix_(rows, cols)]
        block |= dist <= rho + 0.5
        taken[np.ix_(rows, cols)] = block
        if edges < 4:
            keep_first[ci * m + cj] = False
        else:
            inside = dist <= rho
            cells = (rows[:, None] * m + cols[None, :])[inside]
            keep_first[cells] = False
            keep_second[cells] = False
        placed += 1
    tris = np.concatenate([first[keep_first], second[keep_second]]).astype(np.int64)
    used = np.zeros(len(vertices), dtype=bool)
    used[tris.ravel()] = True
    remap = np.cumsum(used) - 1
    return vertices[used], remap[tris]


_FILL_CHILD = r"""
import json, sys, time
import numpy as np

def peak_mb():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024.0

def rss_mb():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0

import holefill_rs as hf
data = np.load(sys.argv[1])
v, f = data["vertices"], data["faces"]
hf.fill_holes(hf.load_mesh(sys.argv[2]))  # a first call on a small mesh: the process is warm
before = rss_mb()
try:
    with open("/proc/self/clear_refs", "w") as fh:
        fh.write("5")
    reset = True
except OSError:
    reset = False
t = time.perf_counter()
(fv, ff), report = hf.fill_holes((v, f))
seconds = time.perf_counter() - t
print(json.dumps(dict(seconds=seconds, report_seconds=report.seconds, peak_mb=peak_mb(), rss_before_mb=before,
                      peak_reset=reset, holes=len(report.holes), filled=report.filled, left_open=report.left_open,
                      output_faces=int(len(ff)))))
"""


# ``holefill ARGS...`` as its console script runs it (``holefill_rs.cli.main``), that then
# writes the process's peak resident set (MiB, VmHWM) to the file argv[1]. The peak is read
# by the process itself because the ``ru_maxrss`` that ``wait4`` gives the parent counts the
# memory of the process the command was started from, until its exec (measured from this
# benchmark, which holds the generated mesh, even ``/bin/true`` "peaked" at 1.4 GB).
_HOLEFILL_CHILD = r"""
import sys
result = sys.argv[1]
sys.argv = ["holefill"] + sys.argv[2:]
from holefill_rs.cli import main
try:
    code = main()
finally:
    with open("/proc/self/status") as f:
        peak = next(int(line.split()[1]) / 1024.0 for line in f if line.startswith("VmHWM:"))
    with open(result, "w") as f:
        f.write(repr(peak))
sys.exit(code)
"""


def _run_measured(cmd: List[str], timeout: float) -> Tuple[int, float, str]:
    """Runs ``cmd``; returns its exit status, wall seconds and standard output."""
    out = tempfile.TemporaryFile()
    started = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT)
    try:
        proc.wait(timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
    wall = time.perf_counter() - started
    out.seek(0)
    return proc.returncode, wall, out.read().decode(errors="replace")


def run_holefill(args: List[str], timeout: float) -> Tuple[int, float, float, str]:
    """Runs ``holefill ARGS`` (:data:`_HOLEFILL_CHILD`); returns its exit status, wall
    seconds (process start to exit), its own peak resident set (MiB) and its output."""
    with tempfile.TemporaryDirectory(prefix="holefill-peak-") as tmp:
        peak_file = Path(tmp) / "peak"
        code, wall, text = _run_measured([sys.executable, "-c", _HOLEFILL_CHILD, str(peak_file), *args], timeout)
        peak = float(peak_file.read_text()) if peak_file.exists() else float("nan")
    return code, wall, peak, text


def _small_mesh(path: Path) -> None:
    from .. import io

    v, f = wavy_torus_with_holes(faces=2_000, holes=3, seed=1, max_edges=16)
    io.save_mesh(str(path), v, f)


def measure(faces: int = FACES, holes: int = HOLES, seed: int = 0, timeout: float = 600.0,
            log=None) -> Dict[str, object]:
    """Generates the mesh and measures the fill and the command end to end (see the module
    docstring). The input is written as binary PLY by :func:`holefill_rs.save_mesh`."""
    from .metrics import edge_topology
    from .. import io

    log = log or (lambda msg: None)
    started = time.perf_counter()
    v, f = wavy_torus_with_holes(faces, holes, seed)
    generated = time.perf_counter() - started
    topo = edge_topology(v, f)
    row: Dict[str, object] = dict(faces=int(len(f)), vertices=int(len(v)), holes_asked=holes,
                                  boundary_edges=int(topo["boundary_edges"]), generate_seconds=generated)
    log(f"scale: {len(f)} faces, {topo['boundary_edges']} boundary edges (generated in {generated:.1f} s)")
    with tempfile.TemporaryDirectory(prefix="holefill-scale-") as tmp:
        tmp = Path(tmp)
        arrays, ply, out, warm = tmp / "mesh.npz", tmp / "mesh.ply", tmp / "filled.ply", tmp / "warm.ply"
        np.savez(arrays, vertices=v, faces=f)
        io.save_mesh(str(ply), v, f)
        _small_mesh(warm)
        row["input_ply_mb"] = ply.stat().st_size / 2**20
        del v, f
        code, _, text = _run_measured([sys.executable, "-c", _FILL_CHILD, str(arrays), str(warm)], timeout)
        if code == 0:
            fill = json.loads(text.strip().splitlines()[-1])
            row.update(fill_seconds=fill["seconds"], fill_report_seconds=fill["report_seconds"],
                       fill_peak_mb=fill["peak_mb"], fill_rss_before_mb=fill["rss_before_mb"],
                       fill_peak_reset=fill["peak_reset"], holes=fill["holes"], filled=fill["filled"],
                       left_open=fill["left_open"], output_faces=fill["output_faces"])
            log(f"scale: fill {fill['seconds']:.2f} s, peak {fill['peak_mb']:.0f} MiB, "
                f"{fill['filled']} of {fill['holes']} holes filled")
        else:
            row["fill_error"] = text.strip().splitlines()[-1] if text.strip() else f"exit status {code}"
        code, wall, peak, text = run_holefill(["fill", str(ply), "-o", str(out), "-q"], timeout)
        if code == 0 and out.exists():
            row.update(end_to_end_seconds=wall, end_to_end_peak_mb=peak)
            log(f"scale: holefill fill end to end {wall:.2f} s, peak {peak:.0f} MiB")
        else:
            row["end_to_end_error"] = text.strip().splitlines()[-1] if text.strip() else f"exit status {code}"
    return row


def report_lines(row: Optional[Dict[str, object]]) -> List[str]:
    """The section of docs/BENCHMARKS.md on the scale mesh."""
    lines = ["## Scale: 5,000,000 faces, 10,000 holes", ""]
    if not row:
        return lines + ["Not run in this invocation.", ""]
    lines += [
        f"A closed wavy torus grid of {row['faces']:,} faces with {row.get('holes', row['holes_asked'])} holes "
        f"cut in it ({row['boundary_edges']:,} boundary edges; single triangles and discs of 4 to about "
        f"{MAX_EDGES} edges, sizes by a Pareto law), generated by `holefill_rs.bench.scale`; default options. "
        "Fill: `fill_holes` on the arrays in a warm process; peak: that process's peak resident set during "
        "the call (its arrays included). End to end: `holefill fill in.ply -o out.ply` (binary PLY), process "
        "start to file written, and its peak resident set.",
        "",
        "| measure | value | goal |",
        "|---|---:|---:|",
    ]

    def cell(key: str, fmt: str) -> str:
        return fmt.format(row[key]) if key in row else f"failed: {row.get(key.split('_')[0] + '_error', '?')}"

    lines += [
        f"| fill (s) | {cell('fill_seconds', '{:.2f}')} | < 3 |",
        f"| fill peak memory (MiB) | {cell('fill_peak_mb', '{:.0f}')} | < 1536 |",
        f"| `holefill fill` end to end (s) | {cell('end_to_end_seconds', '{:.2f}')} | < 6 |",
        f"| `holefill fill` peak memory (MiB) | {cell('end_to_end_peak_mb', '{:.0f}')} | |",
    ]
    if "filled" in row:
        lines += ["", f"Holes filled: {row['filled']} of {row['holes']} ({row['left_open']} left open)."]
    return lines + [""]


def main(argv: Optional[List[str]] = None) -> int:
    """``python -m holefill_rs.bench.scale``: prints the figures of :func:`measure` as JSON."""
    parser = argparse.ArgumentParser(prog="python -m holefill_rs.bench.scale", description=__doc__.split("\n")[0])
    parser.add_argument("--faces", type=int, default=FACES)
    parser.add_argument("--holes", type=int, default=HOLES)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    row = measure(args.faces, args.holes, args.seed, log=lambda msg: print(msg, file=sys.stderr, flush=True))
    print(json.dumps(row, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The benchmark's sections on water-tightness: ``repair`` beside MeshFix ``repair()`` on the
real scans (closed, self-intersections left, faces removed, time), and ``fill_holes`` on a
closed sphere with many small disc holes cut at random (holes left open).

:func:`section` returns the Markdown that ``holefill bench`` appends to its report.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Callable, List, Optional, Sequence, Tuple

import numpy as np

Arrays = Tuple[np.ndarray, np.ndarray]


def _holefill_repair(v: np.ndarray, f: np.ndarray) -> Tuple[Arrays, float]:
    import holefill_rs as hf

    start = time.perf_counter()
    (ov, of), _ = hf.repair((v, f))
    return (ov, of), time.perf_counter() - start


def _meshfix_repair(v: np.ndarray, f: np.ndarray) -> Tuple[Arrays, float]:
    import pymeshfix

    mf = pymeshfix.MeshFix(v, f.astype(np.int32))
    start = time.perf_counter()
    mf.repair()
    seconds = time.perf_counter() - start
    return (np.asarray(mf.points, dtype=np.float64), np.asarray(mf.faces, dtype=np.int64)), seconds


#: The tools compared: name, module they need, call.
REPAIR_TOOLS: List[Tuple[str, str, Callable[[np.ndarray, np.ndarray], Tuple[Arrays, float]]]] = [
    ("holefill repair", "holefill_rs", _holefill_repair),
    ("MeshFix repair", "pymeshfix", _meshfix_repair),
]


def _face_keys(v: np.ndarray, f: np.ndarray) -> set:
    """Each face as the bytes of its three corner positions, sorted (independent of vertex
    numbering and orientation)."""
    corners = v[f]  # (m, 3, 3)
    order = np.lexsort((corners[:, :, 2], corners[:, :, 1], corners[:, :, 0]), axis=1)
    ordered = np.take_along_axis(corners, order[:, :, None], axis=1)
    return {row.tobytes() for row in np.ascontiguousarray(ordered)}


def faces_removed(v: np.ndarray, f: np.ndarray, ov: np.ndarray, of: np.ndarray) -> int:
    """Faces of the input (by the positions of their corners) that the output lacks."""
    return len(_face_keys(v, f) - _face_keys(ov, of))


def measure(v: np.ndarray, f: np.ndarray, call, repeats: int = 3) -> dict:
    """Runs ``call`` once untimed and ``repeats`` times timed; the output's closedness,
    manifoldness, self-intersections and the input faces it lacks, and the median time."""
    import holefill_rs as hf

    (ov, of), _ = call(v, f)
    seconds = sorted(call(v, f)[1] for _ in range(repeats))[repeats // 2]
    holes = hf.detect_holes((ov, of)) if len(of) else None
    return {
        "closed": holes is not None and len(holes) == 0,
        "manifold": holes is not None and holes.nonmanifold.is_manifold,
        "self_intersections": hf._core.self_intersections(ov, of) if len(of) else None,
        "faces_removed": faces_removed(v, f, ov, of),
        "faces": len(of),
        "seconds": seconds,
    }


def sphere_with_disc_holes(subdivisions: int, holes: int, seed: int = 1) -> Arrays:
    """A unit icosphere with ``holes`` small disc holes at random centres: each removes the
    faces whose centroids lie within 0.4 to 2 mean edge lengths of its centre. Discs do not
    overlap but may touch or nearly touch."""
    from scipy.spatial import cKDTree

    from .meshes import icosphere

    v, f = icosphere(subdivisions)
    edge = float(np.sqrt(4 * np.pi / (len(f) * 0.433)))
    rng = np.random.default_rng(seed)
    centres: List[np.ndarray] = []
    radii: List[float] = []
    while len(centres) < holes:
        batch = rng.normal(size=(4 * holes, 3))
        batch /= np.linalg.norm(batch, axis=1, keepdims=True)
        rs = edge * (0.4 + 1.6 * rng.random(len(batch)))
        for c, r in zip(batch, rs):
            if len(centres) == holes:
                break
            if centres:
                tree_d = np.linalg.norm(np.asarray(centres) - c, axis=1) - np.asarray(radii)
                if (tree_d < r).any():
                    continue
            centres.append(c)
            radii.append(float(r))
    centroids = v[f].mean(axis=1)
    tree = cKDTree(centroids)
    removed = np.zeros(len(f), dtype=bool)
    for c, r in zip(centres, radii):
        removed[tree.query_ball_point(c, r)] = True
    kept = f[~removed]
    used = np.unique(kept)
    remap = np.full(len(v), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return v[used], remap[kept]


def _available(module: str) -> Optional[str]:
    import importlib.util

    return None if importlib.util.find_spec(module) else f"{module} is not installed"


def section(open_models: Sequence[str], models_dir: Path, log, quick: bool = False,
            sphere: Optional[Tuple[int, int]] = None) -> List[str]:
    """The Markdown lines of the "Repair" and "Many holes close together" sections;
    ``sphere`` is ``(subdivisions, holes)`` of the many-holes sphere (default: 6, 300 when
    ``quick``, else 9, 10,000)."""
    from .meshes import load_model

    import holefill_rs as hf

    L: List[str] = ["## Repair (real scans)", ""]
    L.append("`holefill_rs.repair(mesh)` beside MeshFix `repair()` (the peer that removes intersecting faces; it "
             "also keeps only the largest component) on the real scans as they are. Closed: no boundary loop; "
             "manifold: every edge two faces and every vertex one fan; self-intersections: face pairs that meet "
             "beyond shared vertices or edges (exact test); faces removed: input faces (by their corner "
             "positions) the output lacks; time: median of 3 calls after one untimed call.")
    L.append("")
    tools = [(n, call) for n, module, call in REPAIR_TOOLS if not _available(module)]
    missing = [f"{n} ({_available(m)})" for n, m, _ in REPAIR_TOOLS if _available(m)]
    L.append("| model | faces | self-intersecting pairs | " + " | ".join(
        f"{n}: closed / manifold / intersections left / faces removed / ms" for n, _ in tools) + " |")
    L.append("|---|---:|---:|" + "---|" * len(tools))
    for model in open_models:
        try:
            v, f = load_model(model, models_dir)
        except Exception as exc:  # noqa: BLE001 - a missing model is reported, the run goes on
            L.append(f"| {model} | not loaded: {exc} |")
            continue
        cells = []
        for name, call in tools:
            log(f"repair: {name} on {model}")
            try:
                r = measure(v, f, call, repeats=1 if quick else 3)
                cells.append(f"{'yes' if r['closed'] else 'no'} / {'yes' if r['manifold'] else 'no'} / "
                             f"{r['self_intersections']} / {r['faces_removed']} / {1e3 * r['seconds']:.1f}")
            except Exception as exc:  # noqa: BLE001 - a failing tool is a result
                cells.append(f"failed: {type(exc).__name__}: {exc}")
        L.append(f"| {model} | {len(f)} | {hf._core.self_intersections(v, f)} | " + " | ".join(cells) + " |")
    if missing:
        L.append("")
        L.append("Not run: " + ", ".join(missing) + ".")
    L.append("")
    subdivisions, holes = sphere or ((6, 300) if quick else (9, 10_000))
    log(f"many holes: icosphere of 20 * 4^{subdivisions} faces with {holes} disc holes")
    v, f = sphere_with_disc_holes(subdivisions, holes)
    found = len(hf.detect_holes((v, f)))
    start = time.perf_counter()
    (ov, of), report = hf.fill_holes((v, f))
    seconds = time.perf_counter() - start
    left = len(hf.detect_holes((ov, of)))
    refilled = sum(1 for h in report.holes if h.shape_note and "neighbours' patches were stitched" in h.shape_note)
    L += ["## Many holes close together", "",
          f"A closed icosphere of {len(f):,} faces (after cutting) with {holes:,} small disc holes cut at random "
          "(0.4 to 2 mean edge lengths across; discs do not overlap but may touch or nearly touch), filled by "
          "`fill_holes` with the defaults.", "",
          "| holes found | filled | left open | refilled after a neighbour's patch was stitched | holes in the output | s |",
          "|---:|---:|---:|---:|---:|---:|",
          f"| {found} | {report.filled} | {report.left_open} | {refilled} | {left} | {seconds:.2f} |", ""]
    return L


def main(argv=None) -> int:
    """``python -m holefill_rs.bench.repair``: prints the two sections (or puts them into a
    report, in place of the ones it has)."""
    import argparse

    from .profile import OPEN_MODELS

    parser = argparse.ArgumentParser(prog="python -m holefill_rs.bench.repair", description=__doc__.split("\n\n")[0])
    parser.add_argument("--models", default="../shared/data/models", help="folder of the real scans")
    parser.add_argument("--quick", action="store_true", help="one timed call per tool, a small sphere")
    parser.add_argument("--sphere", nargs=2, type=int, metavar=("SUBDIVISIONS", "HOLES"),
                        help="the many-holes icosphere: 20 * 4^SUBDIVISIONS faces, HOLES disc holes")
    parser.add_argument("--into", metavar="REPORT.md", help="replace the sections in this report (append them if absent)")
    args = parser.parse_args(argv)
    lines = section(OPEN_MODELS, Path(args.models), lambda m: print(m, file=sys.stderr), quick=args.quick,
                    sphere=tuple(args.sphere) if args.sphere else None)
    command = "python -m holefill_rs.bench.repair" + " ".join(
        [""] + (["--quick"] if args.quick else []) + ([f"--sphere {args.sphere[0]} {args.sphere[1]}"] if args.sphere else []))
    lines[1:1] = ["", f"Measured by `{command}`."]
    text = "\n".join(lines) + "\n"
    if not args.into:
        print(text)
        return 0
    put_into_report(Path(args.into), text)
    return 0


def put_into_report(report: Path, text: str) -> None:
    """Writes ``text`` (the two sections) into ``report`` in place of its "Repair (real
    scans)" and "Many holes close together" sections, or after its end if it has none."""
    old = report.read_text(encoding="utf-8") if report.exists() else ""
    start = old.find("## Repair (real scans)")
    if start < 0:
        report.write_text(old.rstrip("\n") + "\n\n" + text, encoding="utf-8")
        return
    after = old.find("## Many holes close together", start)
    end = old.find("\n## ", after + 1) if after >= 0 else -1
    report.write_text(old[:start] + text + (old[end + 1:] if end >= 0 else ""), encoding="utf-8")


if __name__ == "__main__":
    raise SystemExit(main())

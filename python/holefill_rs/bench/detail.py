"""The benchmark's "Detail recovery" section: holes of 0.5, 1 and 2 % of the area cut into
detailed shared models (armadillo; the Stanford bunny, its scan holes first closed by our
own fill) and into a generated torus with a regular relief, filled by our smooth fill,
by our fill with detail recovery (``fill_holes(detail=True)``), by CGAL's
triangulate-refine-and-fair and by MeshLib's fillHoleNicely: Chamfer distance and normal
deviation to the removed surface, and the time of each stage of the detail recovery
(wall and CPU seconds: the CPU time is the one to compare on a shared machine).

:func:`section` returns the Markdown that ``holefill bench`` appends to its report;
``python -m holefill_rs.bench.detail [--models armadillo] [--ratios 0.01] [--no-relief]``
prints it for a subset.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path
from typing import Callable, List, Optional, Sequence

import numpy as np

MODELS = ("armadillo", "stanford-bunny")
RATIOS = (0.005, 0.01, 0.02)
PEERS = ("CGAL triangulate_refine_and_fair_hole", "MeshLib fillHoleNicely")
#: the closed bunny with each triangle split into four (141k vertices): the size test, one 1 % hole
LARGE = "stanford-bunny-subdivided"
LARGE_RATIOS = (0.01,)
STAGES = ("hks", "search", "emd", "transfer", "reconstruct", "validate")


def load(name: str, models: Path):
    """``(vertices, faces)`` of a shared model welded by position; the bunny with its scan
    holes closed by the default fill; ``relief`` the generated bumpy torus; :data:`LARGE`
    the closed bunny subdivided once."""
    from .. import api, evaluate, io
    from ..detail.relief import bumpy_torus

    if name == "relief":
        return bumpy_torus()
    if name == LARGE:
        import trimesh

        v, f = load("stanford-bunny", models)
        sub = trimesh.Trimesh(v, f, process=False).subdivide()  # each triangle into four
        return np.asarray(sub.vertices, dtype=np.float64), np.asarray(sub.faces, dtype=np.int64)
    v, f = io.load_mesh(str(models / f"{name}.obj"))[:2]
    v, f = evaluate.weld(v, f)
    if name == "stanford-bunny":
        (v, f), _ = api.fill_holes((v, f))
    return v, f


def _detail_fill(v: np.ndarray, f: np.ndarray):
    import holefill_rs as hf

    wall, cpu = time.perf_counter(), time.process_time()
    (ov, of), report = hf.fill_holes((v, f), detail=True)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    entries = [h.detail for h in report.holes if h.detail is not None]
    return ov, of, wall, cpu, entries


def measure_case(name: str, v: np.ndarray, f: np.ndarray, ratio: float, peers: Sequence[str], log: Callable) -> dict:
    """One cut hole of ``ratio`` of the area: the metrics of each fill."""
    from .. import evaluate

    kept, removed = evaluate.cut_disc_hole(v, f, ratio, seed=0)[:2]
    hv, hfaces = evaluate.compact(v, kept)
    row = {"model": name, "ratio": ratio, "vertices": len(v), "tools": {}}

    def metrics(ov, of):
        e = evaluate.evaluate_fill(v, kept, removed, ov, of, check_intersections=False)
        return {"chamfer": e["chamfer"], "normal_deviation_deg": e["normal_deviation_deg"]}

    smooth = evaluate.get_tool("holefill")
    ov, of = smooth.fill(hv, hfaces)
    row["tools"]["holefill (smooth)"] = {**metrics(ov, of), "seconds": smooth.last_seconds}
    ov, of, wall, cpu, entries = _detail_fill(hv, hfaces)
    ran = [s for s in STAGES if any(s in e.get("seconds", {}) for e in entries)]  # a kept patch skips the last ones
    stages = {s: sum(e.get("seconds", {}).get(s, 0.0) for e in entries) if s in ran else None for s in STAGES}
    stage_cpu = {s: sum(e.get("cpu_seconds", {}).get(s, 0.0) for e in entries) if s in ran else None for s in STAGES}
    row["tools"]["holefill detail"] = {**metrics(ov, of), "seconds": wall, "cpu_seconds": cpu, "stages": stages,
                                       "stage_cpu": stage_cpu, "load": os.getloadavg()[0],
                                       "status": ", ".join(e["status"] for e in entries) or "-",
                                       "reasons": [e["reason"] for e in entries if e.get("reason")]}
    for peer in peers:
        tool = evaluate.get_tool(peer)
        ok, why = tool.available()
        if not ok:
            row["tools"][peer] = {"skipped": why}
            continue
        try:
            ov, of = tool.fill(hv, hfaces)
            row["tools"][peer] = {**metrics(ov, of), "seconds": tool.last_seconds}
        except Exception as exc:  # noqa: BLE001 - a peer's failure is a result, not a crash
            row["tools"][peer] = {"failed": f"{type(exc).__name__}: {exc}"}
    log(f"  detail: {name} {100 * ratio:g} %: " + ", ".join(
        f"{t} {r['chamfer']:.4g}" for t, r in row["tools"].items() if r.get("chamfer") is not None))
    return row


def _fmt(x, digits: int = 4) -> str:
    return "-" if x is None else f"{x:.{digits}g}"


def report_lines(rows: List[dict]) -> List[str]:
    """The Markdown of the section."""
    lines = ["", "## Detail recovery", "",
             "One disc hole of 0.5, 1 and 2 % of the area (`evaluate.cut_disc_hole`, seed 0) per model; Chamfer "
             "(two-sided, mesh units) and normal deviation (degrees) of the new faces against the removed ones. "
             "`holefill detail` is `fill_holes(detail=True)` (EMD of the mean curvature, HKS patch matching, "
             "eta = 1,1,1); its time is the whole fill with detail, wall and CPU (the CPU time is the one to compare "
             "on a shared machine), then per stage.", "",
             "| model | hole | tool | Chamfer | normal dev. | seconds |", "|---|---|---|---|---|---|"]
    for row in rows:
        for tool, r in row["tools"].items():
            if "skipped" in r or "failed" in r:
                lines.append(f"| {row['model']} | {100 * row['ratio']:g} % | {tool} | "
                             f"{'skipped' if 'skipped' in r else 'failed'}: {r.get('skipped') or r.get('failed')} | | |")
                continue
            secs = _fmt(r["seconds"], 3) + (f" (CPU {_fmt(r['cpu_seconds'], 3)})" if "cpu_seconds" in r else "")
            lines.append(f"| {row['model']} | {100 * row['ratio']:g} % | {tool} | {_fmt(r['chamfer'])} | "
                         f"{_fmt(r['normal_deviation_deg'], 3)} | {secs} |")
    lines += ["", "Stages of the detail recovery, CPU seconds (wall seconds), and the 1-minute load average of "
              "the machine when the case ended:", "",
              "| model | hole | vertices | status | " + " | ".join(STAGES) + " | load |",
              "|---|---|---|---|" + "---|" * len(STAGES) + "---|"]
    for row in rows:
        r = row["tools"]["holefill detail"]
        lines.append(f"| {row['model']} | {100 * row['ratio']:g} % | {row['vertices']} | {r['status']} | "
                     + " | ".join("-" if r["stages"][s] is None else f"{_fmt(r['stage_cpu'][s], 3)} ({_fmt(r['stages'][s], 3)})"
                                  for s in STAGES)
                     + f" | {r['load']:.1f} |")
    return lines


def section(models_dir: Path, log: Callable = print, *, quick: bool = False, models: Optional[Sequence[str]] = None,
            ratios: Optional[Sequence[float]] = None, relief: bool = True) -> List[str]:
    """Runs the cases (quick: armadillo and the relief at 1 %; in full also :data:`LARGE` at
    :data:`LARGE_RATIOS`) and returns the Markdown."""
    models = list(models if models is not None else (("armadillo",) if quick else MODELS + (LARGE,)))
    rows = []
    for name in models + (["relief"] if relief else []):
        file = "stanford-bunny" if name == LARGE else name
        if name != "relief" and not (Path(models_dir) / f"{file}.obj").is_file():
            log(f"  detail: {name} skipped ({file}.obj not in {models_dir})")
            continue
        v, f = load(name, Path(models_dir))
        default = LARGE_RATIOS if name == LARGE else ((0.01,) if quick else RATIOS)
        for ratio in (ratios if ratios is not None else default):
            rows.append(measure_case(name, v, f, ratio, PEERS, log))
    return report_lines(rows)


def main(argv=None) -> None:
    """``python -m holefill_rs.bench.detail``: prints the section."""
    from .meshes import default_models_dir

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--models-dir", default=str(default_models_dir()))
    p.add_argument("--models", default=",".join(MODELS + (LARGE,)))
    p.add_argument("--ratios", default=None, help=f"default {','.join(map(str, RATIOS))} ({LARGE}: "
                   f"{','.join(map(str, LARGE_RATIOS))})")
    p.add_argument("--no-relief", action="store_true")
    a = p.parse_args(argv)
    lines = section(Path(a.models_dir), models=[m for m in a.models.split(",") if m],
                    ratios=None if a.ratios is None else [float(r) for r in a.ratios.split(",")],
                    relief=not a.no_relief)
    print("\n".join(lines))


if __name__ == "__main__":
    main()

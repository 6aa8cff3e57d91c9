"""The side-by-side benchmark behind ``holefill bench`` and ``make bench``: this project
and its peers on the same holed meshes in one run, written to ``docs/BENCHMARKS.md`` with
PNG plots and CSV files of every measurement.

:func:`run` is the driver; the parts are in the package :mod:`holefill_rs.bench`: the
profiles (``profile``), the meshes and cases (``meshes``, ``cases``), the peers' adapters
(``peers``, registered in :mod:`holefill_rs.evaluate`), the metrics (``metrics``), the worker
processes (``workers``), the accuracy and scaling runs (``accuracy``, ``scaling``), the report
writer (``report``, ``plots``, ``numbers``) and the report's further sections (``io_speed``,
``repair``, ``scale``, ``batch``). The names below that are not the driver's own are those
parts' public names, kept here for the callers of this module.

Each tool group (holefill, MeshLab, MeshFix, MeshLib, CGAL, VTK, trimesh) runs in its own
worker process, so a peer that crashes or hangs is recorded as such and the run goes on;
its imports are warmed on a small mesh before anything is timed, and the workers run one
at a time. Metrics are computed in the parent by :mod:`holefill_rs.evaluate`.
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence

from . import evaluate
from .bench.accuracy import MetricPool, breakage, failed, run_accuracy
from .bench.batch import append_to_report
from .bench.cache import PeerCache
from .bench.cases import Case, cut_case, make_cases
from .bench.io_speed import run_section as run_io_section
from .bench.meshes import (
    NOISE_SHARE,
    add_normal_noise,
    default_models_dir,
    graded_sphere_hole,
    icosphere,
    load_model,
    subdivide,
    torus_with_hole,
    vertex_normals,
)
from .bench.numbers import median
from .bench.plots import write_plots
from .bench.profile import CLOSED_MODELS, FULL, GENERATED_MODELS, OPEN_MODELS, QUICK, RATIOS, Profile
from .bench.detail import section as detail_section
from .bench.learn import section as learn_section
from .bench.repair import section as repair_section
from .bench.report import CASE_COLUMNS, NOTES, SCALING_COLUMNS, machine_info, write_csv, write_report
from .bench.scale import measure as measure_scale
from .bench.scaling import run_scaling
from .bench.workers import Worker, tool_availability, tool_groups

__all__ = [
    "CASE_COLUMNS",
    "CLOSED_MODELS",
    "Case",
    "FULL",
    "GENERATED_MODELS",
    "NOISE_SHARE",
    "NOTES",
    "OPEN_MODELS",
    "Profile",
    "QUICK",
    "RATIOS",
    "SCALING_COLUMNS",
    "Worker",
    "add_normal_noise",
    "breakage",
    "cut_case",
    "default_models_dir",
    "failed",
    "graded_sphere_hole",
    "icosphere",
    "load_model",
    "make_cases",
    "run",
    "run_accuracy",
    "run_scaling",
    "subdivide",
    "tool_availability",
    "torus_with_hole",
    "vertex_normals",
    "write_report",
]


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
    peer_cache: Optional[str] = None,
    jobs: Optional[int] = None,
    log=None,
) -> Path:
    """Runs the benchmark and writes ``out_dir/report_name`` (plus PNG plots and a JSON of
    every measurement); returns the report's path. With ``peer_cache`` (a JSON file, made
    where missing) the peers' rows of the cut-hole cases are reused from it and the new ones
    added (:mod:`holefill_rs.bench.cache`). ``jobs`` background processes (default: one per
    core; 0: none) cut the holes and measure the fills (:class:`~holefill_rs.bench.accuracy.MetricPool`)."""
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

    wanted = list(tools) if tools else [t.name for t in evaluate.TOOLS]
    for n in wanted:
        evaluate.get_tool(n)  # unknown names fail early
    skipped: Dict[str, str] = {}
    for name, (ok, why) in tool_availability(wanted).items():
        if not ok:
            skipped[name] = why
    names = [n for n in wanted if n not in skipped]
    log(f"holefill bench: {len(names)} tool(s) to run, {len(skipped)} skipped")
    workers: Dict[str, Worker] = {}
    tool_info: Dict[str, dict] = {}
    for group, members in tool_groups(names).items():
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
    pool = MetricPool((os.cpu_count() or 1) if jobs is None else jobs)
    cases, notes = make_cases(profile, models, log, pool.executor)
    for n in notes:
        log(f"  {n}")
    log(f"running {len(names)} tools on {len(cases)} cases")
    machine = machine_info()
    cache = PeerCache(Path(peer_cache) if peer_cache else None,
                      f"{machine['nproc']} cores ({machine['cpu']}), {machine['memory']} RAM")
    rows = run_accuracy(cases, names, profile, workers, log, cache,
                        {n: str(tool_info[n].get("info", "?")) for n in names}, pool)
    cache.save()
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
                speed.append((median([x.get("seconds") for x in c]) or float("inf"), n))
        chosen += [n for _, n in sorted(speed)[: profile.scaling_peers]]
        if "MeshLib fillHoleNicely" in names and "MeshLib fillHoleNicely" not in chosen:
            chosen.append("MeshLib fillHoleNicely")
        log(f"scaling: {', '.join(chosen)}")
        scaling_rows = run_scaling(chosen, profile, log_dir, log)

    io_meshes = [(n, *load_model(n, models)) for n in [*profile.closed_models, *profile.open_models]
                 if (models / f"{n}.obj").is_file()]
    if not quick:
        io_meshes.append(("icosphere", *icosphere(8)))
    io_section = run_io_section(io_meshes, log=log)
    scale_row = None
    if profile.scale and scaling is not False:
        scale_row = measure_scale(log=log)

    prefix = "bench_" if report_name == "BENCHMARKS.md" else Path(report_name).stem.lower() + "_"
    plots = write_plots(rows, scaling_rows, names, profile.ratios, out, prefix)
    cmd = command or "holefill bench" + (" --quick" if quick else "")
    report = out / report_name
    write_report(report, rows=rows, scaling=scaling_rows, names=names, skipped=skipped, tool_info=tool_info,
                 profile=profile, command=cmd, started=started, notes=notes, plots=plots, machine=machine,
                 quick=quick, io_section=io_section, scale=scale_row, cached=cache.used)
    with report.open("a") as fh:
        fh.write("\n".join(repair_section(profile.open_models, models, log, quick=quick)) + "\n")
        fh.write("\n".join(detail_section(models, log, quick=quick)) + "\n")
        fh.write("\n".join(learn_section(models, log, quick=quick)) + "\n")
    if not quick:  # the section "Many files": holefill batch on 200 generated files
        append_to_report(report, 200, cmd, log)
    raw = dict(machine=machine, scale=scale_row, command=cmd, profile={k: (list(v) if isinstance(v, (list, tuple)) else v)
                                                       for k, v in profile.__dict__.items()},
               skipped=skipped, tools=tool_info, rows=rows, scaling=scaling_rows)
    raw_path = log_dir / (Path(report_name).stem.lower() + ".json")
    raw_path.write_text(json.dumps(raw, default=str) + "\n")
    stem = Path(report_name).stem.lower()
    write_csv(out / f"{stem}.csv", rows)
    write_csv(out / f"{stem}_scaling.csv", scaling_rows, SCALING_COLUMNS)
    log(f"wrote {report}, {stem}.csv and {stem}_scaling.csv ({time.time() - started:.0f} s); "
        f"every measurement as JSON in {raw_path}")
    return report

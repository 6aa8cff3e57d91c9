"""The report writer: ``docs/BENCHMARKS.md`` (tools, accuracy, breakage, failures, speed,
scaling, computed summary and goals, notes) and the CSV files of every measurement.
"""

from __future__ import annotations

import datetime as _dt
import os
import platform
import re
import subprocess
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

from .. import evaluate
from .accuracy import breakage, failed
from .numbers import chamfer_e3, fit_exponent, fmt, median, ms, pct
from .profile import Profile
from .scale import report_lines as scale_report_lines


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


#: The better of these two peers is the accuracy reference of the fidelity goals.
REFERENCE_PEERS = ("CGAL triangulate_refine_and_fair_hole", "MeshLib fillHoleNicely")
#: The speed reference on the real scans.
SPEED_PEER = "MeshLib fillHoleNicely"
#: The scale goals on the 5,000,000-face mesh: fill seconds, fill peak MiB, end-to-end seconds.
SCALE_GOALS = (("fill_seconds", "fill", 3.0, "s"), ("fill_peak_mb", "fill peak memory", 1536.0, "MiB"),
               ("end_to_end_seconds", "`holefill fill` end to end", 6.0, "s"))
#: Overall medians must be this far below the better peer from :data:`MARGIN_FROM_RATIO` on.
MARGIN = 0.20
MARGIN_FROM_RATIO = 0.03


def machine_info() -> dict:
    """The machine and the code measured: cores, CPU, memory, Python, system and the git commit
    (with the files of ``src`` and ``python`` changed since it, if any)."""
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
                               capture_output=True, text=True, timeout=10, cwd=Path.cwd()).stdout.rstrip()
        if commit != "?" and dirty:
            commit += " plus uncommitted changes to " + ", ".join(sorted({l[3:] for l in dirty.splitlines()}))
    except (OSError, subprocess.SubprocessError):
        pass
    return dict(nproc=os.cpu_count(), cpu=cpu, memory=mem, python=platform.python_version(),
                system=f"{platform.system()} {platform.release()}", commit=commit)


CASE_COLUMNS = ("tool", "model", "kind", "ratio", "seed", "input_boundary_edges", "input_faces", "status",
                "seconds", "total_seconds", "first_seconds", "chamfer_e3", "emd_e3", "hausdorff_e3", "normal_deviation_deg",
                "min_angle_p5", "min_angle_p50", "edge_ratio", "new_faces", "closed", "boundary_edges",
                "faces_lost", "self_intersections_created", "nonmanifold_edges", "nonmanifold_vertices",
                "breakage", "error", "cached_at")
SCALING_COLUMNS = ("tool", "series", "size", "faces", "boundary_edges", "status", "seconds", "total_seconds",
                   "peak_mb", "new_faces", "closed", "error")


def write_csv(path: Path, rows: List[dict], columns: Sequence[str] = CASE_COLUMNS) -> None:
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
                 scale: Optional[dict] = None, cached: Sequence[dict] = ()) -> None:
    """Writes the Markdown report to ``path`` from the accuracy ``rows``, the ``scaling`` rows and
    the run's context (tools run and skipped, profile, command, machine, plots, sections);
    ``cached`` are the rows that came from the peers' cache."""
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
    add("The outputs are measured (the metrics below) meanwhile, in background processes at the lowest CPU "
        "priority, which run only on what the timed fills leave idle; the holes are cut by the same processes "
        "before any fill is timed. `make bench` keeps the peers' cut-hole rows in a cache "
        "(`target/bench-cache/peers.json`, keyed by the holed mesh, the tool's version and settings and the "
        "benchmark's code) and measures holefill's rows, the real scans and every section anew; the Cases "
        "section says how many rows came from the cache and when they were measured. Run time on an idle "
        "2-core machine, estimated from the CPU time of one case of each model size per tool: 90 to 120 "
        "minutes the first time (the accuracy cases 60 to 80, of which the -x4 variants 40 to 50; the "
        "scaling series, the 5M-face case and the other sections about 30), about 60 with the cache.")
    add("")
    # tools
    add("## Tools")
    add("")
    add("| tool | version | how it is called | status |")
    add("|---|---|---|---|")
    for t in evaluate.TOOLS:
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
    for line in _goals(rows, scale, names, ratios):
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
        f"{', '.join(pct(x) for x in ratios)} of the area, {profile.seeds} seed(s) each, in "
        f"{', '.join(n_models) or 'no model'}. Ground truth: the removed faces. Metrics from "
        f"{profile.n_samples} area-weighted samples of the patch and of the ground truth (EMD: the first "
        f"{profile.emd_samples} of each, exact optimal transport).")
    add(f"- Real open models, as they are (welded): {', '.join(sorted({r['model'] for r in opened})) or 'none'}; "
        f"times are the median of {profile.repeats_open} run(s) after {profile.warmups_open} untimed call(s) on "
        f"the same mesh (every tool alike); the first of those, in a worker that has only filled a small "
        f"mesh before, is given apart as the first call.")
    add(f"- {_cache_line(cut, cached)}")
    timeouts = [x for x in cut if x["status"] == "not run"]
    if timeouts:
        add(f"- Time limit: a call has {profile.timeout_s:g} s; a tool that ran past it on a cut case is not run "
            f"on that model's later cases ({len(timeouts)} rows marked `not run`, no numbers, counted as failed).")
    for n in notes:
        add(f"- {n}")
    add("")
    # accuracy tables
    for metric, title in (("chamfer", "Median Chamfer distance (two-sided)"), ("emd", "Median EMD"),
                          ("hausdorff", "Median Hausdorff distance")):
        add(f"## {title} by missing area, ×1e-3 of the diagonal (filled cases / cases)")
        add("")
        add("| tool | " + " | ".join(f"{pct(r)}" for r in ratios) + " |")
        add("|---|" + "---:|" * len(ratios))
        for name in names:
            cells = []
            for r in ratios:
                sel = [x for x in cut if x["tool"] == name and x["ratio"] == r]
                vals = [x[metric] / x["diagonal"] * 1e3 for x in sel if x.get(metric) is not None and not failed(x)]
                cells.append(f"{fmt(median(vals))} ({len(vals)}/{len(sel)})" if sel else "–")
            add(f"| {name} | " + " | ".join(cells) + " |")
        add("")
    refs = [n for n in REFERENCE_PEERS if n in names]
    if cut and "holefill" in names and refs:
        add("## Median Chamfer per model, ×1e-3 of the diagonal: holefill / the better of CGAL and "
            "fillHoleNicely (bold where holefill's is higher)")
        add("")
        add("| model | " + " | ".join(f"{pct(r)}" for r in ratios) + " |")
        add("|---|" + "---:|" * len(ratios))
        for model in n_models:
            cells = []
            for r in ratios:
                ours = _median_chamfer(cut, "holefill", model=model, ratio=r)
                peer = _better_peer(cut, refs, model=model, ratio=r)
                lose = ours is not None and peer is not None and ours > peer
                cell = f"{fmt(ours)} / {fmt(peer)}"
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
        add(f"| {name} | {fmt(median([x.get('normal_deviation_deg') for x in sel]))} | "
            f"{fmt(median([x.get('min_angle_p5') for x in sel]))} | "
            f"{fmt(median([x.get('min_angle_p50') for x in sel]))} | "
            f"{fmt(median([x.get('edge_ratio') for x in sel]))} | "
            f"{fmt(median([x.get('new_faces') for x in sel]))} |")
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
        "(cases / pairs) | faces changed or lost (cases / faces) | non-manifold (cases) | crashes / timeouts / not run |")
    add("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name in names:
        c = [x for x in cut if x["tool"] == name]
        o = [x for x in opened if x["tool"] == name]
        allr = c + o
        si = [x for x in allr if (x.get("self_intersections_created") or 0) > 0]
        lost = [x for x in allr if x.get("faces_lost")]
        nm = [x for x in allr if "non-manifold" in breakage(x)]
        crash = sum(1 for x in allr if x["status"] in ("crash", "timeout", "not run"))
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
    add("| tool | " + " | ".join(f"{pct(r)}" for r in ratios) + " | all | all, with conversions |")
    add("|---|" + "---:|" * (len(ratios) + 2))
    for name in names:
        cells = [ms(median([x.get("seconds") for x in cut if x["tool"] == name and x["ratio"] == r]))
                 for r in ratios]
        cells.append(ms(median([x.get("seconds") for x in cut if x["tool"] == name])))
        cells.append(ms(median([x.get("total_seconds") for x in cut if x["tool"] == name])))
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
                    cells.append(ms(x["seconds"]) + (f" ({', '.join(flags)})" if flags else ""))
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
            "least 90 % of them, plus MeshLib fillHoleNicely (the speed reference of the real scans); "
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
                        total = (f" ({ms(r['total_seconds'])})" if series == "mesh"
                                 and r["total_seconds"] > 1.5 * r["seconds"] + 0.005 else "")
                        cells.append(f"{ms(r['seconds'])}{total} / {r['peak_mb']:.0f}{extra}")
                        xs.append(r.get(xkey) or s)
                        ys.append(r["seconds"])
                k_all = fit_exponent(xs, ys)
                half = len(xs) // 2
                k_up = fit_exponent(xs[half:], ys[half:]) if len(xs) >= 4 else None
                add(f"| {name} | " + " | ".join(cells) + f" | {fmt(k_all)} | {fmt(k_up)} |")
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
                    add(f"| {name} | " + " | ".join(cells) + f" | {fmt(fit_exponent(xs, ys))} |")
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
        L.extend(scale_report_lines(scale))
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
    L.extend(kept_sections(path.read_text(encoding="utf-8") if path.exists() else ""))
    path.write_text("\n".join(L) + "\n")


# a section of the report with this in its heading is written by hand (measurements made
# outside the benchmark's run, dated) and outlives the next run
KEPT_HEADING = "measurements outside `make bench`"


def kept_sections(old: str) -> List[str]:
    """The lines of every section of the report text ``old`` whose ``## `` heading holds
    ``KEPT_HEADING``, from its heading to the next ``## `` heading, in their order: the
    hand-written sections that :func:`write_report` carries over into the new report."""
    kept: List[str] = []
    keeping = False
    for line in old.splitlines():
        if line.startswith("## "):
            keeping = KEPT_HEADING in line
        if keeping:
            kept.append(line)
    if kept and kept[-1] != "":
        kept.append("")
    return kept


def _cache_line(cut: List[dict], cached: Sequence[dict]) -> str:
    """Which peer rows of the cut holes came from the cache, and when and where they were measured."""
    peer_rows = sum(1 for x in cut if not x["tool"].startswith("holefill"))
    if not cached:
        return f"Every row was measured in this run (none of the {peer_rows} peer rows of the cut holes came from a cache)."
    when = sorted(x["cached_at"] for x in cached)
    machines = sorted({x["cached_on"] for x in cached})
    return (f"Peer cache: {len(cached)} of the {peer_rows} peer rows of the cut holes come from earlier runs "
            f"(measured {when[0]} to {when[-1]} on {'; '.join(machines)}; their times are of that run, the CSV's "
            "`cached_at` says which); every holefill row, the other peer rows and the real scans were measured "
            "in this run.")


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
                    meds[n] = median([chamfer_e3(x) for x in ok])
            ranked = sorted((v, n) for n, v in meds.items() if v is not None and (n == "holefill" or n in peers))
            if ranked:
                rank = next((i + 1 for i, (_, n) in enumerate(ranked) if n == "holefill"), None)
                best_v, best_n = ranked[0]
                parts.append(f"{pct(r)}: holefill {fmt(meds.get('holefill'))}"
                             + (f", rank {rank} of {len(ranked)}" if rank else " (filled < 90 %)")
                             + (f", best {best_n} {fmt(best_v)}" if best_n != "holefill" else " (best)"))
        out.append("Accuracy (median Chamfer, ×1e-3 diagonal; ranked among the default pipeline and the peers that "
                   "filled at least 90 % of the cases): " + "; ".join(parts) + ".")
        refs = [n for n in REFERENCE_PEERS if n in names]
        if refs:
            parts = []
            for r in ratios:
                keys = None
                for n in ["holefill", *refs]:
                    k = {(x["model"], x["seed"]) for x in cut if x["tool"] == n and x["ratio"] == r
                         and not failed(x) and x.get("chamfer") is not None}
                    keys = k if keys is None else keys & k
                vals = [median([chamfer_e3(x) for x in cut if x["tool"] == n and x["ratio"] == r
                                 and (x["model"], x["seed"]) in keys]) for n in ["holefill", *refs]]
                parts.append(f"{pct(r)} ({len(keys)} cases): " + " / ".join(fmt(v) for v in vals))
            out.append(f"On the cases that holefill, {' and '.join(refs)} all filled, median Chamfer "
                       f"holefill / {' / '.join(refs)}: " + "; ".join(parts) + ".")
        hf_rows = [x for x in cut if x["tool"] == "holefill"]
        out.append(f"Breakage on the cut holes: holefill {sum(bool(breakage(x)) for x in hf_rows)} of {len(hf_rows)}; "
                   + ", ".join(f"{n} {sum(bool(breakage(x)) for x in cut if x['tool'] == n)}" for n in peers)
                   + " (a tool that fills nothing breaks nothing: see the failures).")
        out.append(f"Holes left open: holefill {sum(failed(x) for x in hf_rows)} of {len(hf_rows)} cut holes "
                   f"(it declines rather than fill badly; reasons below); " + ", ".join(
                       f"{n} {sum(failed(x) for x in cut if x['tool'] == n)}" for n in peers) + ".")
        med_hf = median([x.get("seconds") for x in hf_rows])
        speeds = sorted((median([x.get("seconds") for x in cut if x["tool"] == n]) or float("inf"), n) for n in peers)
        if speeds and med_hf is not None:
            out.append(f"Speed on the cut holes (median): holefill {ms(med_hf)} ms; fastest peer {speeds[0][1]} "
                       f"{ms(speeds[0][0])} ms; holefill is faster than "
                       f"{sum(1 for v, _ in speeds if v > med_hf)} of {len(speeds)} peers.")
    bunny = [x for x in opened if x["model"] == "stanford-bunny"]
    if bunny:
        h = next((x for x in bunny if x["tool"] == "holefill"), None)
        if h and h.get("seconds") is not None:
            faster = [x for x in bunny if x["tool"] in peers and x.get("seconds") is not None
                      and x["seconds"] < h["seconds"]]
            good = [f"{x['tool']} {ms(x['seconds'])} ms" for x in faster if not failed(x) and not breakage(x)]
            bad = [f"{x['tool']} {ms(x['seconds'])} ms ({', '.join((['left holes open'] if failed(x) else []) + breakage(x))})"
                   for x in faster if failed(x) or breakage(x)]
            ref = next((x for x in bunny if x["tool"] == "MeshLib fillHoleNicely"), None)
            first = (f" (first call {ms(h['first_seconds'])} ms; MeshLib fillHoleNicely's {ms(ref['first_seconds'])} ms)"
                     if ref and h.get("first_seconds") is not None and ref.get("first_seconds") is not None else "")
            out.append(f"Stanford bunny (all {h.get('input_holes')} holes): holefill {ms(h['seconds'])} ms{first}"
                       + (", closed, no breakage" if not failed(h) and not breakage(h) else "")
                       + f"; faster and clean: {', '.join(good) or 'none'}; faster but failing or breaking: "
                       + (", ".join(bad) or "none") + ".")
    return out


def _median_chamfer(cut: List[dict], tool: str, **where) -> Optional[float]:
    """Median Chamfer (×1e-3 of the diagonal) of ``tool``'s filled cut cases that match ``where``."""
    return median([chamfer_e3(x) for x in cut if x["tool"] == tool and not failed(x) and x.get("chamfer") is not None
                   and all(x[k] == v for k, v in where.items())])


def _better_peer(cut: List[dict], refs: Sequence[str], **where) -> Optional[float]:
    """The lower of the reference peers' median Chamfers where ``where`` holds."""
    return min((m for m in (_median_chamfer(cut, t, **where) for t in refs) if m is not None), default=None)


def _met(ok: bool) -> str:
    return f"**{'met' if ok else 'not met'}**"


def _goals(rows: List[dict], scale: Optional[dict], names: List[str], ratios: Sequence[float]) -> List[str]:
    """The goals of the open issues, each stated with this run's numbers: fidelity per model
    and ratio and overall (issue 11), closure and breakage, fill time on the real scans and
    the 5,000,000-face scale case (issue 13)."""
    out: List[str] = []
    cut = [r for r in rows if r["kind"] == "cut"]
    opened = [r for r in rows if r["kind"] == "open"]
    if "holefill" not in names:
        return out
    refs = [t for t in REFERENCE_PEERS if t in names]
    peer_label = " and ".join(refs)
    if refs and cut:
        cells, lost = 0, []
        for model in sorted({x["model"] for x in cut}):
            for r in ratios:
                ours, peer = _median_chamfer(cut, "holefill", model=model, ratio=r), _better_peer(cut, refs, model=model, ratio=r)
                if ours is None and peer is None:
                    continue
                cells += 1
                if ours is None or (peer is not None and ours > peer):
                    lost.append(f"{model} {pct(r)}: {fmt(ours)} vs {fmt(peer)}")
        out.append(f"Issue 11 — on every model and ratio the default's median Chamfer no higher than the better of "
                   f"{peer_label}: {_met(not lost)} ({cells - len(lost)} of {cells} model/ratio cells"
                   + (f"; higher on {'; '.join(lost)}" if lost else "") + ").")
        parts, ok_all, parts_margin, ok_margin = [], True, [], True
        for r in ratios:
            ours, peer = _median_chamfer(cut, "holefill", ratio=r), _better_peer(cut, refs, ratio=r)
            ok = ours is not None and (peer is None or ours <= peer)
            ok_all &= ok
            parts.append(f"{pct(r)}: {fmt(ours)} vs {fmt(peer)}")
            if r >= MARGIN_FROM_RATIO - 1e-12:
                below = None if ours is None or not peer else 1.0 - ours / peer
                ok_margin &= below is not None and below >= MARGIN
                parts_margin.append(f"{pct(r)}: {'–' if below is None else f'{100 * below:.0f} %'}")
        out.append(f"Issue 11 — overall median Chamfer no higher than the better peer at every ratio: {_met(ok_all)} "
                   f"({'; '.join(parts)}).")
        if parts_margin:
            out.append(f"Issue 11 — overall medians at least {100 * MARGIN:.0f} % below the better peer at "
                       f"{pct(MARGIN_FROM_RATIO)} and above: {_met(ok_margin)} (below by {'; '.join(parts_margin)}).")
    hf_cut = [x for x in cut if x["tool"] == "holefill"]
    hf_open = [x for x in opened if x["tool"] == "holefill"]
    if hf_cut or hf_open:
        filled = sum(not failed(x) for x in hf_cut)
        broke = sum(bool(breakage(x)) for x in hf_cut + hf_open)
        left = [f"{x['model']} ({x.get('boundary_edges', '?')} boundary edges)" for x in hf_open if failed(x)]
        out.append(f"Closure and breakage — the default fills every hole and breaks nothing: "
                   f"{_met(filled == len(hf_cut) and not left and broke == 0)} ({filled} of {len(hf_cut)} cut holes "
                   f"filled; real scans left open: {', '.join(left) or 'none'} of {len(hf_open)}; "
                   f"{broke} fill(s) with breakage).")
    if SPEED_PEER in names and opened:
        parts, met = [], True
        for m in sorted({x["model"] for x in opened}):
            a = next((x for x in hf_open if x["model"] == m), None)
            b = next((x for x in opened if x["tool"] == SPEED_PEER and x["model"] == m), None)
            if not (a and b and a.get("seconds") is not None and b.get("seconds") is not None):
                continue
            firsts = a.get("first_seconds") is not None and b.get("first_seconds") is not None
            met &= a["seconds"] <= b["seconds"] and (not firsts or a["first_seconds"] <= b["first_seconds"])
            first = f"; first call {ms(a['first_seconds'])} vs {ms(b['first_seconds'])}" if firsts else ""
            parts.append(f"{m} {ms(a['seconds'])} vs {ms(b['seconds'])} ms{first}")
        if parts:
            out.append(f"Issue 13 — on every real scan the default fill no slower than {SPEED_PEER}, first call "
                       f"included (same run): {_met(met)} ({'; '.join(parts)}).")
    if scale:
        parts, met = [], True
        for key, label, goal, unit in SCALE_GOALS:
            value = scale.get(key)
            met &= value is not None and value < goal
            parts.append(f"{label} {fmt(value)} {unit} (goal < {goal:g})")
        holes = scale.get("holes", scale.get("holes_asked", 0))
        out.append(f"Issue 13 — the {scale.get('faces', 0):,}-face mesh with {holes:,} holes: "
                   f"{_met(met)} ({'; '.join(parts)}).")
    return out

"""The fidelity measurement of issue 11, run alone: disc holes cut by the benchmark's own
cutter (:func:`~holefill_rs.bench.cases.cut_case`, the seeds of ``make bench``) into a set of
models and their variants, filled by holefill's default and by chosen fairings beside CGAL's
triangulate-refine-and-fair and MeshLib's fillHoleNicely; the two-sided Chamfer distance to
the removed surface (×1e-3 of the diagonal), medians per model and ratio and over all.

The peers' numbers do not change when holefill does, so they are kept in a cache file
(``--cache``) and computed only for cases not in it; holefill's are always computed.
``python -m holefill_rs.bench.fidelity --models spot fandisk --ratios 0.01 0.03 --seeds 2``
prints the tables (Markdown) and writes every case to ``--csv`` where given.

A variant is a ``fair=`` value (``auto``) or ``method:fair`` (``minweight:auto``: the
minimum-weight triangulation for every hole, faired by the default). ``--best-of A B``
adds the per-hole best of two variants (an oracle: how much a per-hole choice between
them could gain at most), its geometric mean and the holes where each is better.

``--spheres`` measures the generated sphere set instead (:func:`sphere_rows`): one cap hole
at 1x, 4x and 16x the resolution of a smooth, a faceted and a noisy icosphere, and the
spread of each variant's Chamfer over the resolutions.
"""

from __future__ import annotations

import argparse
import csv
import json
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np

MODELS = ("armadillo", "armadillo-noisy", "spot", "fandisk", "cow", "stanford-bunny-closed")
RATIOS = (0.005, 0.01, 0.03, 0.10)
PEERS = ("CGAL triangulate_refine_and_fair_hole", "MeshLib fillHoleNicely")
#: holefill's variants measured by default (``fair`` or ``method:fair``): the default fill and
#: each fairing ``auto`` chooses from
VARIANTS = ("auto", "triharmonic", "biharmonic")
#: the generated sphere set: surfaces, cap shares of the area, subdivision levels (1x/4x/16x)
SPHERE_SURFACES = ("smooth", "faceted", "noisy")
SPHERE_SHARES = (0.05, 0.12, 0.20)
SPHERE_LEVELS = (0, 1, 2)
#: normal noise of the noisy sphere, share of the diagonal
SPHERE_NOISE = 0.002
#: short column names of the tables
SHORT = {"CGAL triangulate_refine_and_fair_hole": "CGAL", "MeshLib fillHoleNicely": "fillHoleNicely"}


def chamfer_of(case, vertices: np.ndarray, faces: np.ndarray, n_samples: int) -> Dict[str, object]:
    """Chamfer (×1e-3 of the diagonal; NaN where the fill left the hole open), closure and
    lost faces of one fill of ``case``."""
    from .metrics import evaluate_fill

    m = evaluate_fill(case.vertices, case.faces, case.removed, vertices, faces, n_samples=n_samples,
                      emd_samples=16, seed=case.seed or 0, check_intersections=False,
                      input_topology=case.info.get("topology"))
    chamfer = float("nan") if m["chamfer"] is None else 1e3 * m["chamfer"] / m["diagonal"]
    return dict(chamfer=chamfer, closed=bool(m["closed"]), faces_lost=int(m["faces_lost"]))


def _holefill(case, variant: str) -> Dict[str, object]:
    import holefill_rs as hf

    method, _, fair = variant.rpartition(":")
    n_used = int(case.faces.max()) + 1
    start = time.perf_counter()
    (ov, of), report = hf.fill_holes((case.vertices[:n_used], case.faces), method=method or "auto", fair=fair)
    seconds = time.perf_counter() - start
    chosen = sorted({h.fairing for h in report.holes if h.status == "filled"})
    return dict(ov=ov, of=of, seconds=seconds, fairing="/".join(str(c) for c in chosen))


def _peer(case, name: str) -> Dict[str, object]:
    from .. import evaluate

    n_used = int(case.faces.max()) + 1
    tool = evaluate.get_tool(name)
    ov, of = tool.fill(case.vertices[:n_used], case.faces)
    return dict(ov=ov, of=of, seconds=tool.last_seconds)


def measure(models: Sequence[str], ratios: Sequence[float], seeds: int, variants: Sequence[str],
            peers: Sequence[str], models_dir: Path, cache: Optional[Path], n_samples: int, log) -> List[dict]:
    """One row per case and tool: ``model, ratio, seed, tool, chamfer, closed, faces_lost,
    seconds`` (and the fairing holefill chose). Peers' rows come from ``cache`` where there."""
    from .cases import case_key, case_seed, cut_case
    from .meshes import load_model

    cached: Dict[str, dict] = json.loads(cache.read_text()) if cache is not None and cache.is_file() else {}
    rows: List[dict] = []
    for model in models:
        try:
            v, f = load_model(model, models_dir)
        except (FileNotFoundError, ValueError) as exc:
            log(f"{model} skipped: {exc}")
            continue
        for ratio in ratios:
            for s in range(seeds):
                seed = case_seed(ratio, s)
                try:
                    case = cut_case(model, v, f, ratio, seed)
                except ValueError as exc:
                    log(f"{model} {ratio:g} seed {seed}: no disc cut ({exc})")
                    continue
                base = dict(model=model, ratio=ratio, seed=seed)
                for variant in variants:
                    out = _holefill(case, variant)
                    row = dict(base, tool=f"holefill {variant}", seconds=out["seconds"], fairing=out["fairing"])
                    row.update(chamfer_of(case, out["ov"], out["of"], n_samples))
                    rows.append(row)
                for name in peers:
                    key = case_key(case) + "|" + name
                    if key not in cached:
                        try:
                            out = _peer(case, name)
                            cached[key] = dict(seconds=out["seconds"], **chamfer_of(case, out["ov"], out["of"], n_samples))
                        except Exception as exc:  # noqa: BLE001 - a peer's failure is a result too
                            cached[key] = dict(seconds=float("nan"), chamfer=float("nan"), closed=False, faces_lost=0,
                                               error=f"{type(exc).__name__}: {exc}"[:200])
                        if cache is not None:
                            cache.write_text(json.dumps(cached))
                    rows.append(dict(base, tool=name, fairing="", **{k: cached[key][k] for k in
                                                                     ("seconds", "chamfer", "closed", "faces_lost")}))
                log(f"{model} {ratio:g} seed {seed}: " + ", ".join(
                    f"{SHORT.get(r['tool'], r['tool'])} {r['chamfer']:.2f}" for r in rows if
                    (r["model"], r["ratio"], r["seed"]) == (model, ratio, seed)))
    return rows


def cap_case(vertices: np.ndarray, faces: np.ndarray, share: float, levels: int, project=None):
    """The mesh subdivided ``levels`` times (midpoint, then ``project`` applied to the
    vertices where given) with the faces of the coarse faces nearest the north pole
    covering ``share`` of the area removed: the same hole at every resolution. Returns
    ``(vertices, kept, removed)``."""
    from .meshes import subdivide
    from .metrics import face_areas

    centres = vertices[faces].mean(axis=1)
    order = np.argsort(-centres[:, 2], kind="stable")
    area = np.cumsum(face_areas(vertices, faces)[order])
    removed = np.zeros(len(faces), dtype=bool)
    removed[order[: np.searchsorted(area, share * area[-1]) + 1]] = True
    v, f = subdivide(vertices, faces, levels)
    if project is not None:
        v = project(v)
    removed = np.tile(removed, 4 ** levels)
    return v, f[~removed], f[removed]


def sphere_case(surface: str, share: float, levels: int):
    """One case of the generated sphere set: the 1280-face icosphere's cap hole of
    ``share`` at ``levels`` subdivisions, its new midpoints pushed onto the sphere
    (``smooth``), left on the flat faces (``faceted``: the surface stays the polyhedron),
    or pushed onto the sphere and then moved along the normals by noise of
    ``SPHERE_NOISE`` of the diagonal (``noisy``, seed 0). Returns ``(vertices, kept, removed)``."""
    from .meshes import add_normal_noise, icosphere

    v, f = icosphere(3)
    onto_sphere = None if surface == "faceted" else (lambda x: x / np.linalg.norm(x, axis=1, keepdims=True))
    v, kept, removed = cap_case(v, f, share, levels, onto_sphere)
    if surface == "noisy":
        v = add_normal_noise(v, np.concatenate([kept, removed]), SPHERE_NOISE, seed=0)
    return v, kept, removed


def sphere_rows(surfaces: Sequence[str], variants: Sequence[str], n_samples: int, log) -> List[dict]:
    """One row per surface, cap share and holefill variant of the generated sphere set:
    the Chamfer (×1e-3 of the diagonal) and the fairing chosen at each resolution, and
    the spread ``max / min − 1`` over them (the noisy sphere at 4x and 16x only: at 1x
    its noise is a share of a coarse mesh's edge, not the fine scan's it stands for)."""
    import holefill_rs as hf

    from .metrics import compact, evaluate_fill

    rows = []
    for surface in surfaces:
        for share in SPHERE_SHARES:
            for fair in variants:
                levels = SPHERE_LEVELS[1:] if surface == "noisy" else SPHERE_LEVELS
                chamfers, chosen = [], []
                method, _, fairing = fair.rpartition(":")
                for level in levels:
                    v, kept, removed = sphere_case(surface, share, level)
                    (ov, of), report = hf.fill_holes(compact(v, kept), method=method or "auto", fair=fairing)
                    m = evaluate_fill(v, kept, removed, ov, of, n_samples=n_samples, emd_samples=16,
                                      check_intersections=False)
                    chamfers.append(1e3 * m["chamfer"] / m["diagonal"])
                    chosen.append("/".join(sorted({str(h.fairing) for h in report.holes if h.status == "filled"})))
                row = dict(surface=surface, share=share, tool=f"holefill {fair}", chamfers=chamfers, fairings=chosen,
                           spread=max(chamfers) / min(chamfers) - 1)
                log(f"{surface} {100 * share:g} % {fair}: " + " / ".join(f"{c:.2f} ({k})" for c, k in zip(chamfers, chosen))
                    + f", spread {row['spread']:.0%}")
                rows.append(row)
    return rows


def sphere_table(rows: List[dict]) -> List[str]:
    """Markdown: per surface, cap and variant the Chamfer at each resolution and the spread."""
    out = ["| surface | cap | variant | 1x / 4x / 16x | spread |", "|---|---:|---|---|---:|"]
    for r in rows:
        cells = " / ".join(f"{c:.2f}" for c in r["chamfers"])
        if len(r["chamfers"]) < len(SPHERE_LEVELS):
            cells = "– / " + cells
        out.append(f"| {r['surface']} | {100 * r['share']:g} % | {r['tool']} | {cells} | {100 * r['spread']:.0f} % |")
    return out


def _median(rows: List[dict], tool: str, **where) -> float:
    values = [r["chamfer"] for r in rows if r["tool"] == tool and r["closed"]
              and all(r[k] == v for k, v in where.items())]
    return float(np.median(values)) if values else float("nan")


def tables(rows: List[dict], ratios: Sequence[float]) -> List[str]:
    """Markdown: per model and ratio the median Chamfer of every tool (closed fills only),
    the better peer marked, then the medians over all models and the cases lost."""
    tools = list(dict.fromkeys(r["tool"] for r in rows))
    peers = [t for t in tools if not t.startswith("holefill")]
    models = list(dict.fromkeys(r["model"] for r in rows))
    head = "| model | ratio | " + " | ".join(SHORT.get(t, t) for t in tools) + " |"
    out = [head, "|---|---:|" + "---:|" * len(tools)]
    for model in models + ["all"]:
        for ratio in ratios:
            where = dict(ratio=ratio) if model == "all" else dict(model=model, ratio=ratio)
            med = [_median(rows, t, **where) for t in tools]
            if all(np.isnan(med)):
                continue
            best_peer = min((m for t, m in zip(tools, med) if t in peers and not np.isnan(m)), default=float("nan"))
            cells = [f"**{m:.2f}**" if t == tools[0] and m <= best_peer else f"{m:.2f}" for t, m in zip(tools, med)]
            out.append(f"| {model} | {100 * ratio:g} % | " + " | ".join(cells) + " |")
    open_cases = sum(1 for r in rows if not r["closed"])
    lost = sum(1 for r in rows if r["faces_lost"])
    out += ["", f"{open_cases} fill(s) left a hole open, {lost} changed input faces (over all tools)."]
    return out


def _geomean(values: Sequence[float]) -> float:
    return float(np.exp(np.mean(np.log(values)))) if len(values) else float("nan")


def best_of_lines(rows: List[dict], first: str, second: str) -> List[str]:
    """Markdown: the per-hole best of two holefill variants (``first`` where ``second``
    left the hole open) against each, as geometric means over the holes ``first`` closed,
    overall and per model, with the holes where each is better by over 1 % and those at
    or below the better peer."""
    by_case: Dict[tuple, Dict[str, dict]] = {}
    for r in rows:
        by_case.setdefault((r["model"], r["ratio"], r["seed"]), {})[r["tool"]] = r
    a_tool, b_tool = f"holefill {first}", f"holefill {second}"
    holes = []
    for (model, _, _), tools in by_case.items():
        a = tools.get(a_tool)
        if a is None or not a["closed"]:
            continue
        b = tools.get(b_tool)
        b_chamfer = b["chamfer"] if b is not None and b["closed"] else a["chamfer"]
        peers = [t["chamfer"] for name, t in tools.items() if not name.startswith("holefill") and t["closed"]]
        holes.append(dict(model=model, a=a["chamfer"], b=b_chamfer, best=min(a["chamfer"], b_chamfer),
                          peer=min(peers) if peers else float("nan")))
    if not holes:
        return []
    out = [f"| model | holes | {first} | {second} | best of both | {second} better / worse |", "|---|---:|---:|---:|---:|---|"]
    for model in list(dict.fromkeys(h["model"] for h in holes)) + ["all"]:
        hs = [h for h in holes if model in ("all", h["model"])]
        better = sum(h["b"] < 0.99 * h["a"] for h in hs)
        worse = sum(h["a"] < 0.99 * h["b"] for h in hs)
        out.append(f"| {model} | {len(hs)} | " + " | ".join(f"{_geomean([h[k] for h in hs]):.3f}" for k in ("a", "b", "best"))
                   + f" | {better} / {worse} |")
    with_peer = [h for h in holes if not np.isnan(h["peer"])]
    if not with_peer:
        return out
    out += ["", "Holes at or below the better peer (of %d): " % len(with_peer) + ", ".join(
        f"{name} {sum(h[k] <= h['peer'] for h in with_peer)}" for name, k in ((first, "a"), (second, "b"), ("best of both", "best")))]
    return out


def main(argv: Optional[Sequence[str]] = None) -> int:
    """The command line: measure, print the tables, write the rows as CSV where asked."""
    from .meshes import default_models_dir

    p = argparse.ArgumentParser(prog="python -m holefill_rs.bench.fidelity", description=__doc__.split("\n\n")[0])
    p.add_argument("--models", nargs="+", default=list(MODELS))
    p.add_argument("--ratios", nargs="+", type=float, default=list(RATIOS))
    p.add_argument("--seeds", type=int, default=2)
    p.add_argument("--variants", nargs="+", default=list(VARIANTS),
                   help="holefill variants to run: fair= values, or method:fair (minweight:auto)")
    p.add_argument("--best-of", nargs=2, metavar=("A", "B"), default=None,
                   help="also the per-hole best of variants A and B (both among --variants)")
    p.add_argument("--peers", nargs="*", default=list(PEERS))
    p.add_argument("--samples", type=int, default=2048)
    p.add_argument("--models-dir", type=Path, default=None)
    p.add_argument("--cache", type=Path, default=None, help="JSON file of the peers' results, reused and extended")
    p.add_argument("--csv", type=Path, default=None)
    p.add_argument("--spheres", nargs="*", default=None, choices=SPHERE_SURFACES,
                   help="measure the generated sphere set instead (all surfaces where none is named)")
    a = p.parse_args(argv)
    if a.best_of and not set(a.best_of) <= set(a.variants):
        p.error(f"--best-of {' '.join(a.best_of)}: both must be among --variants ({' '.join(a.variants)})")
    if a.spheres is not None:
        rows = sphere_rows(a.spheres or SPHERE_SURFACES, a.variants, max(a.samples, 4096), lambda s: print(s, flush=True))
        print("\n".join(sphere_table(rows)))
        return 0
    rows = measure(a.models, a.ratios, a.seeds, a.variants, a.peers, a.models_dir or default_models_dir(), a.cache,
                   a.samples, lambda s: print(s, flush=True))
    if a.csv is not None and rows:
        with open(a.csv, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    print("\n".join(tables(rows, a.ratios)))
    if a.best_of:
        print("\n" + "\n".join(best_of_lines(rows, *a.best_of)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

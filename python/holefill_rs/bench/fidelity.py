"""The fidelity measurement of issue 11, run alone: disc holes cut by the benchmark's own
cutter (:func:`~holefill_rs.bench.cases.cut_case`, the seeds of ``make bench``) into a set of
models and their variants, filled by holefill's default and by chosen fairings beside CGAL's
triangulate-refine-and-fair and MeshLib's fillHoleNicely; the two-sided Chamfer distance to
the removed surface (×1e-3 of the diagonal), medians per model and ratio and over all.

The peers' numbers do not change when holefill does, so they are kept in a cache file
(``--cache``) and computed only for cases not in it; holefill's are always computed.
``python -m holefill_rs.bench.fidelity --models spot fandisk --ratios 0.01 0.03 --seeds 2``
prints the tables (Markdown) and writes every case to ``--csv`` where given.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import json
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np

MODELS = ("armadillo", "armadillo-noisy", "spot", "fandisk", "cow", "stanford-bunny-closed")
RATIOS = (0.005, 0.01, 0.03, 0.10)
PEERS = ("CGAL triangulate_refine_and_fair_hole", "MeshLib fillHoleNicely")
#: holefill's variants measured by default: the default fill and each fairing ``auto`` chooses from
VARIANTS = ("auto", "triharmonic", "biharmonic")
#: short column names of the tables
SHORT = {"CGAL triangulate_refine_and_fair_hole": "CGAL", "MeshLib fillHoleNicely": "fillHoleNicely"}


def case_key(case) -> str:
    """The key of one case in the peers' cache: its model, ratio, seed and a digest of its
    holed mesh (a variant such as ``-closed`` changes when holefill's fill does)."""
    digest = hashlib.sha1(np.ascontiguousarray(case.vertices).tobytes())
    digest.update(np.ascontiguousarray(case.faces).tobytes())
    return f"{case.model}|{case.ratio:g}|{case.seed}|{digest.hexdigest()[:16]}"


def chamfer_of(case, vertices: np.ndarray, faces: np.ndarray, n_samples: int) -> Dict[str, object]:
    """Chamfer (×1e-3 of the diagonal), closure and lost faces of one fill of ``case``."""
    from .metrics import evaluate_fill

    m = evaluate_fill(case.vertices, case.faces, case.removed, vertices, faces, n_samples=n_samples,
                      emd_samples=16, seed=case.seed or 0, check_intersections=False,
                      input_topology=case.info.get("topology"))
    return dict(chamfer=1e3 * m["chamfer"] / m["diagonal"], closed=bool(m["closed"]), faces_lost=int(m["faces_lost"]))


def _holefill(case, fair: str) -> Dict[str, object]:
    import holefill_rs as hf

    n_used = int(case.faces.max()) + 1
    start = time.perf_counter()
    (ov, of), report = hf.fill_holes((case.vertices[:n_used], case.faces), fair=fair)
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
    from .cases import case_seed, cut_case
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
                for fair in variants:
                    out = _holefill(case, fair)
                    row = dict(base, tool=f"holefill {fair}", seconds=out["seconds"], fairing=out["fairing"])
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


def main(argv: Optional[Sequence[str]] = None) -> int:
    """The command line: measure, print the tables, write the rows as CSV where asked."""
    from .meshes import default_models_dir

    p = argparse.ArgumentParser(prog="python -m holefill_rs.bench.fidelity", description=__doc__.split("\n\n")[0])
    p.add_argument("--models", nargs="+", default=list(MODELS))
    p.add_argument("--ratios", nargs="+", type=float, default=list(RATIOS))
    p.add_argument("--seeds", type=int, default=2)
    p.add_argument("--variants", nargs="+", default=list(VARIANTS), help="holefill fair= values to run")
    p.add_argument("--peers", nargs="*", default=list(PEERS))
    p.add_argument("--samples", type=int, default=2048)
    p.add_argument("--models-dir", type=Path, default=None)
    p.add_argument("--cache", type=Path, default=None, help="JSON file of the peers' results, reused and extended")
    p.add_argument("--csv", type=Path, default=None)
    a = p.parse_args(argv)
    rows = measure(a.models, a.ratios, a.seeds, a.variants, a.peers, a.models_dir or default_models_dir(), a.cache,
                   a.samples, lambda s: print(s, flush=True))
    if a.csv is not None and rows:
        with open(a.csv, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    print("\n".join(tables(rows, a.ratios)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

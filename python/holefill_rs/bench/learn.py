"""The benchmark's section "Learned completion": the protocol of Ren et al. 2022 (Table 1)
on patches of held-out closed models that training never saw.

Each patch is N = 2048 points (farthest-point sample of a dense surface sample) with a hole
of 3, 5, 10 or 15 % of its points; the inputs are random subsets of the holed patch of
N/2, N/4 and N/8 points. Every method's completed patch is compared with the complete
patch by the Chamfer distance (CD: mean squared nearest-neighbour distance both ways,
summed) and the exact earth mover's distance (EMD: mean distance of the optimal transport
plan between uniform weights, POT's network simplex; sets of different sizes are compared as
distributions), in the units of the complete patch
scaled into the unit sphere. Rows: the input as it is; screened Poisson reconstruction
(pymeshlab) of the input, sampled; holefill's mesh fill of the same hole cut from the mesh,
sampled; SU-GAN (trained on P1 only); MU-GAN (the shipped model).

:func:`section` returns the Markdown lines; ``python -m holefill_rs.bench.learn`` runs it
alone.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Callable, Dict, List, Optional

import numpy as np

#: closed shared models never used in training (see learn/cli.py's TRAIN_MODELS)
HELD_OUT = ("spot", "fandisk")
MISSING = (0.03, 0.05, 0.10, 0.15)
N = 2048
INPUTS = (("N/2", 2), ("N/4", 4), ("N/8", 8))
METHODS = ("input as is", "screened Poisson (pymeshlab)", "holefill mesh fill", "SU-GAN", "MU-GAN")


def chamfer(a: np.ndarray, b: np.ndarray) -> float:
    """Chamfer distance of two point sets: the mean squared nearest-neighbour distance both ways, summed."""
    from .. import _core

    da = np.linalg.norm(a - b[_core.k_nearest(b, a, 1)[:, 0]], axis=1)
    db = np.linalg.norm(b - a[_core.k_nearest(a, b, 1)[:, 0]], axis=1)
    return float((da ** 2).mean() + (db ** 2).mean())


def earth_movers(a: np.ndarray, b: np.ndarray) -> float:
    """Exact earth mover's distance of two point sets of equal weights (optimal transport with POT, Euclidean cost)."""
    import ot

    cost = np.linalg.norm(a[:, None] - b[None], axis=2)
    return float(ot.emd2(np.full(len(a), 1 / len(a)), np.full(len(b), 1 / len(b)), cost, numItermax=10_000_000))


def _crop(samples: np.ndarray, given: np.ndarray, reach: float, count: int, rng) -> np.ndarray:
    """``count`` of ``samples`` in the region of the patch: within ``reach`` of a ``given``
    point and inside the ball around the given points' centroid that holds them all."""
    from .. import _core

    near = np.linalg.norm(samples - given[_core.k_nearest(given, samples, 1)[:, 0]], axis=1) <= reach
    centre = given.mean(0)
    near &= np.linalg.norm(samples - centre, axis=1) <= np.linalg.norm(given - centre, axis=1).max()
    kept = samples[near]
    if len(kept) == 0:
        return given
    return kept[rng.choice(len(kept), count, replace=len(kept) < count)]


def _poisson(points: np.ndarray, reach: float, count: int, rng) -> np.ndarray:
    import pymeshlab

    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(vertex_matrix=points))
    ms.compute_normal_for_point_clouds(k=10)
    ms.generate_surface_reconstruction_screened_poisson(depth=7, preclean=True, threads=1)  # its default of 16 threads is 50x slower on 2 cores
    ms.generate_sampling_montecarlo(samplenum=8 * count)
    samples = ms.current_mesh().vertex_matrix()
    return _crop(np.asarray(samples, dtype=float), points, reach, count, rng)


def _mesh_fill(vertices, faces, centre, radius, points, reach, count, rng) -> Optional[np.ndarray]:
    """The hole cut from the mesh (faces with a corner inside the hole's ball), filled by
    holefill, sampled where the patch is."""
    import holefill_rs as hf
    from ..learn.data import sample_surface

    inside = (np.linalg.norm(vertices[faces] - centre, axis=2) < radius).any(1)
    try:
        (fv, ff), report = hf.fill_holes((vertices, faces[~inside]))
    except hf.MeshError:
        return None
    if report.left_open:
        return None
    return _crop(sample_surface(fv, ff, 100_000, rng), points, reach, count, rng)


def _models(mugan: Optional[Path] = None):
    """The MU-GAN (the shipped model, or ``mugan``) and the shipped SU-GAN ablation (None if absent)."""
    from ..learn.complete import default_model
    from ..learn.train import load_model

    su_path = Path(__file__).resolve().parents[1] / "learn" / "sugan.pt"  # holefill_rs/learn/
    return (load_model(mugan) if mugan else default_model()), (load_model(su_path) if su_path.exists() else None)


def run(models_dir: Path, patches: int = 5, seed: int = 0, log: Callable[[str], None] = print,
        held_out=HELD_OUT, missing=MISSING, methods=METHODS, mugan: Optional[Path] = None) -> Dict:
    """Measures ``methods`` on ``patches`` patches per held-out model and missing ratio. The
    patches, holes and inputs depend only on ``seed``, ``held_out`` and ``missing`` (the
    sampling of the Poisson and mesh-fill surfaces draws from a second generator), so runs
    of different ``methods`` measure the same patches and can be merged. ``mugan``: a model
    file measured as the MU-GAN row instead of the shipped one (a candidate)."""
    import holefill_rs as hf
    from ..learn.complete import complete_patch
    from ..learn.data import hole_mask, normalise, patches_of_surface, sample_surface

    import torch

    torch.set_num_threads(1)  # on the shared 2-core machine more threads are many times slower
    mu, su = _models(mugan)
    rng = np.random.default_rng(seed)
    sampling = np.random.default_rng(seed + 1)
    results: Dict = {}
    for name in held_out:
        path = models_dir / f"{name}.obj"
        if not path.is_file():
            log(f"learned completion: {path} missing, skipped")
            continue
        cleaned, _ = hf.clean(hf.load_mesh(path))
        vertices, faces = cleaned
        dense = sample_surface(vertices, faces, 300_000, rng)
        for ratio in missing:
            for complete in patches_of_surface(dense, patches, N, rng):
                in_hole = hole_mask(complete, ratio, rng)
                holed = complete[~in_hole]
                centre = complete[in_hole].mean(0)
                radius = float(np.linalg.norm(complete[in_hole] - centre, axis=1).max())
                _, c0, s0 = normalise(complete)
                unit = lambda p: (p - c0) / s0  # noqa: E731
                subset = holed
                for label, div in INPUTS:
                    subset = subset[rng.choice(len(subset), N // div, replace=False)]
                    outputs = {"input as is": subset}
                    if "screened Poisson (pymeshlab)" in methods:
                        outputs["screened Poisson (pymeshlab)"] = _poisson(subset, radius, 2 * len(subset), sampling)
                    if "holefill mesh fill" in methods:
                        filled = _mesh_fill(vertices, faces, centre, radius, subset, radius, 2 * len(subset), sampling)
                        if filled is not None:
                            outputs["holefill mesh fill"] = filled
                    if su is not None and "SU-GAN" in methods:
                        outputs["SU-GAN"] = complete_patch(subset, su)
                    if "MU-GAN" in methods:
                        outputs["MU-GAN"] = complete_patch(subset, mu)
                    outputs = {k: v for k, v in outputs.items() if k in methods}
                    for method, out in outputs.items():
                        key = (method, label, ratio)
                        row = results.setdefault(key, {"cd": [], "emd": []})
                        row["cd"].append(chamfer(unit(out), unit(complete)))
                        row["emd"].append(earth_movers(unit(out), unit(complete)))
            log(f"learned completion: {name} {ratio:.0%} done")
    return results


def inference_ms(repeats: int = 20) -> Dict[str, float]:
    """Median wall and CPU time (ms) of :func:`complete_patch` on one patch of N/2 = 1024
    input points (P1 of a 2048-point patch) and on 2048 input points - random points of a
    spherical cap with a hole, a surface patch as the completion expects - with the shipped
    model on one thread (on a busy machine the wall time is mostly waiting for a core)."""
    import torch

    from ..learn.complete import complete_patch, default_model

    model = default_model()
    rng = np.random.default_rng(0)
    times = {}
    torch.set_num_threads(1)  # on the shared 2-core machine more threads are slower
    for n in (N // 2, N):
        z = rng.uniform(np.cos(0.6), np.cos(0.15), n)   # a cap of 0.6 rad with a hole of 0.15 rad
        phi = rng.uniform(0, 2 * np.pi, n)
        pts = np.c_[np.sqrt(1 - z * z) * np.cos(phi), np.sqrt(1 - z * z) * np.sin(phi), z]
        complete_patch(pts, model)
        runs, cpu = [], []
        for _ in range(repeats):
            start, start_cpu = time.perf_counter(), time.process_time()
            complete_patch(pts, model)
            runs.append(time.perf_counter() - start)
            cpu.append(time.process_time() - start_cpu)
        times[f"{n} points"] = 1000 * float(np.median(runs))
        times[f"{n} points, CPU time"] = 1000 * float(np.median(cpu))
    times["threads"] = torch.get_num_threads()
    return times


def section(models_dir: Path, log: Callable[[str], None] = print, quick: bool = False,
            results: Optional[Dict] = None) -> List[str]:
    """The Markdown of the section (a note instead where torch, POT or pymeshlab is missing);
    ``results`` of :func:`run` are measured unless given."""
    lines = ["", "## Learned completion", ""]
    try:
        import ot  # noqa: F401
        import pymeshlab  # noqa: F401
        import torch  # noqa: F401
    except ImportError as exc:
        return lines + [f"Skipped: {exc.name} is not installed (`pip install \"holefill[learn,bench]\"`)."]
    start = time.time()
    patches = 1 if quick else 5
    if results is None:  # the quick profile: one patch of the first held-out model at 10 % missing
        results = (run(models_dir, patches=1, log=log, held_out=HELD_OUT[:1], missing=(0.10,)) if quick
                   else run(models_dir, patches=patches, log=log))
    else:
        patches = max(len(r["cd"]) for r in results.values()) // len(HELD_OUT)
    timing = inference_ms()
    lines += [
        f"The protocol of Ren et al. 2022 (Table 1) on held-out models ({', '.join(HELD_OUT)}; never used in "
        f"training): patches of N = {N} points with 3/5/10/15 % missing, inputs of N/2, N/4, N/8 random points of "
        f"the holed patch; {patches} patch(es) per model and ratio. CD x 10^3 (mean squared "
        "nearest-neighbour distance both ways, summed) and EMD x 10^2 (exact, POT) against the complete patch, "
        "in the units of the complete patch scaled into the unit sphere; means over the patches. Lowest per "
        "column in bold. The EMD is the optimal transport between uniform weights on the two sets, so sets of "
        "different sizes (the input as is; a completion, 2x the input plus its hole's points) are compared as "
        "distributions, no point is dropped or repeated. SU-GAN and MU-GAN return `complete_patch`: the input "
        "upsampled neighbourhood by neighbourhood, with the whole patch's completion where that is sparse. "
        "Poisson and mesh-fill samples are cropped to within the hole's radius of the input.",
        "",
        "| method | input | " + " | ".join(f"CD {m:.0%} | EMD {m:.0%}" for m in MISSING) + " |",
        "|---|---|" + "---:|---:|" * len(MISSING),
    ]
    if quick:
        lines[-3:-2] = ["", f"Quick profile: one patch of {HELD_OUT[0]} at 10 % missing only (the other cells are -).", ""]
    best = {}
    for (method, label, ratio), row in results.items():
        for metric in ("cd", "emd"):
            value = float(np.mean(row[metric]))
            k = (label, ratio, metric)
            best[k] = min(best.get(k, float("inf")), value)
    for label, _ in INPUTS:
        for method in METHODS:
            cells = []
            for ratio in MISSING:
                row = results.get((method, label, ratio))
                for metric, scale in (("cd", 1e3), ("emd", 1e2)):
                    if row is None:
                        cells.append("-")
                        continue
                    value = float(np.mean(row[metric]))
                    text = f"{scale * value:.3f}"
                    cells.append(f"**{text}**" if value == best[(label, ratio, metric)] else text)
            lines.append(f"| {method} | {label} | " + " | ".join(cells) + " |")
    lines += ["", f"Inference of the shipped model (`complete_patch`, {timing['threads']} torch thread, median wall "
              "and CPU time): " + "; ".join(
                  f"{n} input points {timing[f'{n} points']:.1f} ms wall, {timing[f'{n} points, CPU time']:.1f} ms CPU"
                  for n in (N // 2, N))
              + f". Section measured in {time.time() - start:.0f} s."]
    return lines


def main() -> None:
    """``python -m holefill_rs.bench.learn``: the section "Learned completion" alone."""
    parser = argparse.ArgumentParser(description="the benchmark section 'Learned completion' alone")
    parser.add_argument("--models", default="../shared/data/models", help="the shared models (run from the repository root)")
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--out", help="write the Markdown here (default: print)")
    parser.add_argument("--patches", type=int, default=5, help="patches per model and missing ratio (default 5)")
    parser.add_argument("--held-out", default=",".join(HELD_OUT), help="measure only these models, into --json")
    parser.add_argument("--json", help="with --held-out: write the raw measurements here")
    parser.add_argument("--seed", type=int, default=0, help="seed of the patches, holes and inputs")
    parser.add_argument("--missing", default=",".join(map(str, MISSING)), help="with --json: these missing ratios")
    parser.add_argument("--methods", default=",".join(METHODS),
                        help="with --json: only these rows (comma-separated; default all)")
    parser.add_argument("--mugan", metavar="MODEL.pt", help="with --json: measure this model as the MU-GAN row "
                        "(default: the shipped one)")
    parser.add_argument("--from-json", nargs="+", help="write the section from these measurements")
    args = parser.parse_args()
    unknown = set(m.strip() for m in args.methods.split(",")) - set(METHODS)
    if unknown:
        parser.error(f"unknown --methods {', '.join(sorted(unknown))} (rows: {', '.join(METHODS)})")
    if args.json:
        results = run(Path(args.models), patches=args.patches, seed=args.seed, held_out=tuple(args.held_out.split(",")),
                      missing=tuple(float(m) for m in args.missing.split(",")),
                      methods=tuple(m.strip() for m in args.methods.split(",")),
                      mugan=Path(args.mugan) if args.mugan else None)
        Path(args.json).write_text(json.dumps([[list(k), v] for k, v in results.items()]))
        return
    results = None
    if args.from_json:
        results = {}
        for path in args.from_json:
            for key, value in json.loads(Path(path).read_text()):
                row = results.setdefault(tuple(key), {"cd": [], "emd": []})
                row["cd"] += value["cd"]
                row["emd"] += value["emd"]
    text = "\n".join(section(Path(args.models), quick=args.quick, results=results)) + "\n"
    if args.out:
        Path(args.out).write_text(text)
    else:
        print(text)


if __name__ == "__main__":
    main()

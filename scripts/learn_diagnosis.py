"""The measurements of docs/LEARNED.md, "Why the first MU-GAN lost to its SU-GAN ablation":
Chamfer distances only (no EMD, so they run in minutes) on patches of the held-out models
spot and fandisk, for two completion models (default: the shipped MU-GAN and SU-GAN).

    python scripts/learn_diagnosis.py scales      # per-scale CD at the training size N = 256
    python scripts/learn_diagnosis.py merge       # P1's output vs the paper's merge of the scales, N = 2048
    python scripts/learn_diagnosis.py split       # one 128-point part, the united parts, one pass
    python scripts/learn_diagnosis.py precision   # off-surface error and coverage of the united output
    python scripts/learn_diagnosis.py keep        # ways of returning the completion (docs/LEARNED.md, "What the completion returns")
    python scripts/learn_diagnosis.py batchnorm   # validation P1 CD with batch-norm statistics re-estimated per scale
    python scripts/learn_diagnosis.py regions --seeds 0,1,2 --json R.json
                                                  # the benchmark's patches: CD split by region, passes swapped, paired bootstrap

Run from the repository root with the learn extra installed; one torch thread.
"""

from __future__ import annotations

import argparse
import copy
from pathlib import Path

import numpy as np
import torch

import holefill_rs as hf
from holefill_rs import _core
from holefill_rs.bench.learn import chamfer
from holefill_rs.learn import complete as complete_module
from holefill_rs.learn.complete import complete_in_parts, complete_patch, upsample_locally
from holefill_rs.learn.data import hole_mask, make_patch_set, normalise, patches_of_surface, sample_surface, training_batch
from holefill_rs.learn.train import chamfer_distance, load_model

LEARN = Path(hf.__file__).with_name("learn")
HELD_OUT = ("spot", "fandisk")


def held_out_surfaces(models: Path, names=HELD_OUT):
    """``(name, vertices, faces)`` of the cleaned held-out models (or of ``names``)."""
    for name in names:
        (v, f), _ = hf.clean(hf.load_mesh(models / f"{name}.obj"))
        yield name, v, f


def held_out_patches(models: Path, ratios, patches: int, rng, names=HELD_OUT):
    """``(ratio, complete, holed, dense)`` for ``patches`` 2048-point patches per model (of
    ``names``) and ratio."""
    for _, v, f in held_out_surfaces(models, names):
        dense = sample_surface(v, f, 300_000, rng)
        for ratio in ratios:
            for complete in patches_of_surface(dense, patches, 2048, rng):
                yield ratio, complete, complete[~hole_mask(complete, ratio, rng)], dense


def scales(models: Path, nets: dict) -> None:
    """Per-scale CD of each model on 40 held-out patches per model of N = 256 points."""
    patch_set = make_patch_set(list(held_out_surfaces(models)), 40, 256, 7)
    index = np.arange(len(patch_set.complete))
    for name, net in nets.items():
        sums = np.zeros(3)
        for repeat in range(3):
            inputs, truths = training_batch(patch_set, index, np.random.default_rng(100 + repeat))
            with torch.no_grad():
                for s in range(3):
                    out = net.generator(torch.from_numpy(inputs[s]))
                    sums[s] += chamfer_distance(out, torch.from_numpy(truths[s])).mean().item() / 3
        print(f"{name}: CD x 10^3 P1 {1e3 * sums[0]:.3f}  P2 {1e3 * sums[1]:.3f}  P3 {1e3 * sums[2]:.3f}")


def batch_norm_statistics(models: Path, nets: dict) -> None:
    """Validation P1 CD (the 66 patches of the training recipe, fixed inputs) of each model
    as it is and with its batch norms' running statistics re-estimated from 60 training
    batches of P1 alone, and of P2 alone: how much of P1's error is statistics of the wrong scale."""
    from holefill_rs.learn.cli import TRAIN_MODELS
    from holefill_rs.learn.data import mesh_files, training_and_validation

    training, validation, _ = training_and_validation(mesh_files(models, TRAIN_MODELS), 36, 150, 20, 256, 0)
    inputs, truths = training_batch(validation, np.arange(min(len(validation.complete), 64)), np.random.default_rng(12345))

    def validation_p1(generator) -> float:
        generator.eval()
        with torch.no_grad():
            return 1e3 * float(chamfer_distance(generator(torch.from_numpy(inputs[0])), torch.from_numpy(truths[0])).mean())

    def re_estimated(generator, scale: int):
        generator = copy.deepcopy(generator)
        for m in generator.modules():
            if isinstance(m, torch.nn.modules.batchnorm._BatchNorm):
                m.reset_running_stats()
                m.momentum = None   # the plain mean over the batches
        generator.train()
        rng = np.random.default_rng(99)
        with torch.no_grad():
            for _ in range(60):
                batch, _ = training_batch(training, rng.choice(len(training.complete), 8, replace=False), rng)
                generator(torch.from_numpy(batch[scale]))
        return generator

    for name, net in nets.items():
        print(f"{name}: validation P1 CD x 10^3 as trained {validation_p1(net.generator):.3f}, statistics of P1 "
              f"{validation_p1(re_estimated(net.generator, 0)):.3f}, of P2 {validation_p1(re_estimated(net.generator, 1)):.3f}")


def merged_scales(points: np.ndarray, net, seed: int = 0) -> np.ndarray:
    """The paper's test-time merge: P1 = ``points``, P2 and P3 random halves; P1's output and
    the points of P2's and P3's outputs farther than the input's spacing from every input point."""
    rng = np.random.default_rng(seed)
    p2 = points[rng.choice(len(points), len(points) // 2, replace=False)]
    p3 = p2[rng.choice(len(p2), len(p2) // 2, replace=False)]
    spacing = float(np.median(np.linalg.norm(points[_core.k_nearest(points, points, 2)[:, 1]] - points, axis=1)))
    parts = [complete_patch(points, net, seed)]
    for p in (p2, p3):
        out = complete_patch(p, net, seed)
        far = np.linalg.norm(points[_core.k_nearest(points, out, 1)[:, 0]] - out, axis=1) > spacing
        parts.append(out[far])
    return np.concatenate(parts)


def kept_input(points: np.ndarray, dense: np.ndarray, factor: float) -> np.ndarray:
    """``points`` and the points of ``dense`` farther than ``factor`` times the input's
    median spacing from every input point."""
    spacing = float(np.median(np.linalg.norm(points[_core.k_nearest(points, points, 2)[:, 1]] - points, axis=1)))
    far = np.linalg.norm(points[_core.k_nearest(points, dense, 1)[:, 0]] - dense, axis=1) > factor * spacing
    return np.concatenate([points, dense[far]])


def benchmark_patches(models: Path, seed: int, patches: int = 5):
    """``(name, ratio, label, complete, in_hole, subset)``: the patches, holes and inputs of
    ``holefill_rs.bench.learn.run`` with ``seed`` (the same random draws in the same order;
    the Poisson and mesh-fill rows draw from a second generator, so they do not shift them)."""
    from holefill_rs.bench.learn import HELD_OUT as BENCH_HELD_OUT, INPUTS, MISSING, N

    rng = np.random.default_rng(seed)
    for name, v, f in held_out_surfaces(models, BENCH_HELD_OUT):
        dense = sample_surface(v, f, 300_000, rng)
        for ratio in MISSING:
            for complete in patches_of_surface(dense, patches, N, rng):
                in_hole = hole_mask(complete, ratio, rng)
                subset = complete[~in_hole]
                for label, div in INPUTS:
                    subset = subset[rng.choice(len(subset), N // div, replace=False)]
                    yield name, ratio, label, complete, in_hole, subset


def swapped_passes(points: np.ndarray, local_net, parts_net) -> np.ndarray:
    """``complete_patch`` with its local upsampling by ``local_net`` and its whole-patch
    parts by ``parts_net`` (the same merge): which of the two passes makes a model's error."""
    dense = upsample_locally(points, local_net)
    whole = complete_in_parts(points, parts_net)
    spacing = float(np.median(np.linalg.norm(dense[_core.k_nearest(dense, dense, 2)[:, 1]] - dense, axis=1)))
    far = np.linalg.norm(dense[_core.k_nearest(dense, whole, 1)[:, 0]] - whole, axis=1) > complete_module.HOLE_SPACING * spacing
    return np.concatenate([dense, whole[far]])


def chamfer_by_region(out: np.ndarray, complete: np.ndarray, in_hole: np.ndarray) -> dict:
    """The benchmark's CD of ``out`` against ``complete`` split into four terms that sum to
    it: the output points' mean squared distance to the complete patch (precision) from
    points whose nearest complete point is in the hole / outside it, and the complete
    points' mean squared distance to the output (coverage) from hole / outside points."""
    to_truth = np.linalg.norm(out - complete[_core.k_nearest(complete, out, 1)[:, 0]], axis=1) ** 2
    out_in_hole = in_hole[_core.k_nearest(complete, out, 1)[:, 0]]
    to_out = np.linalg.norm(complete - out[_core.k_nearest(out, complete, 1)[:, 0]], axis=1) ** 2
    terms = {"precision hole": to_truth[out_in_hole].sum() / len(out), "precision given": to_truth[~out_in_hole].sum() / len(out),
             "coverage hole": to_out[in_hole].sum() / len(complete), "coverage given": to_out[~in_hole].sum() / len(complete)}
    terms["cd"] = sum(terms.values())
    terms["points in hole"] = float(out_in_hole.sum())
    return {k: float(v) for k, v in terms.items()}


def paired_bootstrap(differences: np.ndarray, rng, draws: int = 10_000):
    """The mean of ``differences`` and its 95 % percentile-bootstrap interval (patches resampled)."""
    means = differences[rng.integers(len(differences), size=(draws, len(differences)))].mean(1)
    return float(differences.mean()), float(np.percentile(means, 2.5)), float(np.percentile(means, 97.5))


def regions(models: Path, nets: dict, seeds, json_path) -> None:
    """On the benchmark's patches for each of ``seeds``: the CD of the input, of each model's
    completion and of the completions with the two passes swapped between the first two
    models, split by region (:func:`chamfer_by_region`); prints per cell the means, the
    paired MU-GAN - SU-GAN difference with its bootstrap interval, and per seed in how many
    cells the first model is lower."""
    import json

    (a_name, a), (b_name, b) = list(nets.items())[:2]
    records = []
    for seed in seeds:
        for name, ratio, label, complete, in_hole, subset in benchmark_patches(models, seed):
            _, c0, s0 = normalise(complete)
            unit = lambda p: (p - c0) / s0  # noqa: E731
            outputs = {"input": subset, a_name: complete_patch(subset, a), b_name: complete_patch(subset, b),
                       f"{a_name} local + {b_name} parts": swapped_passes(subset, a, b),
                       f"{b_name} local + {a_name} parts": swapped_passes(subset, b, a)}
            for method, out in outputs.items():
                records.append({"seed": seed, "model": name, "ratio": ratio, "input": label, "method": method,
                                **chamfer_by_region(unit(out), unit(complete), in_hole)})
        print(f"seed {seed} measured", flush=True)
    if json_path:
        Path(json_path).write_text(json.dumps(records))
    rng = np.random.default_rng(0)
    methods = list(dict.fromkeys(r["method"] for r in records))
    terms = ("cd", "precision hole", "precision given", "coverage hole", "coverage given")
    cells = list(dict.fromkeys((r["input"], r["ratio"]) for r in records))
    print("CD x 10^3 (all seeds' patches): per method the mean, and its terms precision hole/given, coverage hole/given")
    for cell in cells:
        rows = {m: [r for r in records if (r["input"], r["ratio"]) == cell and r["method"] == m] for m in methods}
        print(f"{cell[0]} {cell[1]:.0%} ({len(rows[a_name])} patches)")
        for m in methods:
            print(f"  {m:34s} " + " ".join(f"{1e3 * np.mean([r[t] for r in rows[m]]):7.3f}" for t in terms)
                  + f"  hole points {np.mean([r['points in hole'] for r in rows[m]]):6.1f}")
        diff = np.array([x["cd"] - y["cd"] for x, y in zip(rows[a_name], rows[b_name])])
        mean, low, high = paired_bootstrap(diff, rng)
        print(f"  {a_name} - {b_name}: {1e3 * mean:+.3f} (95 % bootstrap {1e3 * low:+.3f} .. {1e3 * high:+.3f}), "
              f"{a_name} lower in {int((diff < 0).sum())} of {len(diff)} patches")
    for seed in seeds:
        lower = 0
        for cell in cells:
            mean = {m: np.mean([r["cd"] for r in records if r["seed"] == seed and (r["input"], r["ratio"]) == cell
                                and r["method"] == m]) for m in (a_name, b_name)}
            lower += mean[a_name] < mean[b_name]
        print(f"seed {seed}: {a_name} lower CD than {b_name} in {lower} of {len(cells)} cells")


def one_pass(points: np.ndarray, net) -> np.ndarray:
    """The generator over all of ``points`` at once (no split into training-size parts)."""
    x, centre, scale = normalise(points)
    with torch.no_grad():
        return net.generator(torch.from_numpy(x.astype(np.float32))[None])[0].numpy() * scale + centre


def main() -> None:
    """Runs one of the measurements and prints its means."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("what", choices=["scales", "merge", "split", "precision", "keep", "batchnorm", "regions"])
    parser.add_argument("--models", type=Path, default=Path("../shared/data/models"))
    parser.add_argument("--surfaces", type=lambda text: tuple(text.split(",")), default=HELD_OUT,
                        help=f"keep: the models to cut patches from (default {','.join(HELD_OUT)})")
    parser.add_argument("--net", nargs=2, action="append", metavar=("NAME", "MODEL.pt"),
                        help="a model to measure (repeatable; default the shipped MU-GAN and SU-GAN)")
    parser.add_argument("--seeds", type=lambda text: [int(t) for t in text.split(",")], default=[0],
                        help="regions: the benchmark's patch seeds (default 0, the table's patches)")
    parser.add_argument("--json", help="regions: write the per-patch measurements here")
    args = parser.parse_args()
    torch.set_num_threads(1)
    nets = {name: load_model(path) for name, path in (args.net or [("MU-GAN", LEARN / "mugan.pt"),
                                                                    ("SU-GAN", LEARN / "sugan.pt")])}
    rng = np.random.default_rng(0)
    results: dict = {}
    add = lambda key, value: results.setdefault(key, []).append(value)  # noqa: E731
    if args.what == "scales":
        scales(args.models, nets)
        return
    if args.what == "batchnorm":
        batch_norm_statistics(args.models, nets)
        return
    if args.what == "regions":
        regions(args.models, nets, args.seeds, args.json)
        return
    if args.what == "merge":   # 5 patches per model and ratio, the table's three input sizes
        for ratio, complete, holed, _ in held_out_patches(args.models, (0.03, 0.05, 0.10, 0.15), 5, rng):
            _, c0, s0 = normalise(complete)
            subset = holed
            for label, n in (("N/2", 1024), ("N/4", 512), ("N/8", 256)):
                subset = subset[rng.choice(len(subset), n, replace=False)]
                add(("input", label, ratio), chamfer((subset - c0) / s0, (complete - c0) / s0))
                for name, net in nets.items():
                    for how, out in (("P1", complete_patch(subset, net)), ("merged", merged_scales(subset, net))):
                        add((f"{name} {how}", label, ratio), chamfer((out - c0) / s0, (complete - c0) / s0))
    elif args.what == "keep":   # 5 patches per model and ratio, the table's three input sizes
        for ratio, complete, holed, _ in held_out_patches(args.models, (0.03, 0.05, 0.10, 0.15), 5, rng, args.surfaces):
            _, c0, s0 = normalise(complete)
            cd = lambda out: chamfer((out - c0) / s0, (complete - c0) / s0)  # noqa: E731
            subset = holed
            for label, n in (("N/2", 1024), ("N/4", 512), ("N/8", 256)):
                subset = subset[rng.choice(len(subset), n, replace=False)]
                add(("input", label, ratio), cd(subset))
                for name, net in nets.items():
                    parts = complete_in_parts(subset, net)
                    add((f"{name} parts (the old completion)", label, ratio), cd(parts))
                    add((f"{name} input kept + parts where sparse", label, ratio), cd(kept_input(subset, parts, 1.0)))
                    add((f"{name} local upsampling", label, ratio), cd(upsample_locally(subset, net)))
                    for factor in (0.25, 0.5, 1.0):
                        complete_module.HOLE_SPACING = factor
                        add((f"{name} complete_patch, hole spacing {factor}", label, ratio), cd(complete_patch(subset, net)))
    elif args.what == "split":   # 3 patches per model at 5 and 15 %
        for ratio, complete, holed, _ in held_out_patches(args.models, (0.05, 0.15), 3, rng):
            _, c0, s0 = normalise(complete)
            for label, n in (("N/2", 1024), ("N/8", 256)):
                subset = holed[rng.choice(len(holed), n, replace=False)]
                for name, net in nets.items():
                    for how, out in (("united parts", complete_patch(subset, net)),
                                     ("one 128-point part", complete_patch(subset[:128], net)),
                                     ("one pass", one_pass(subset, net))):
                        add((f"{name} {how}", label), chamfer((out - c0) / s0, (complete - c0) / s0))
    else:   # precision: N/2 inputs, 3 patches per model at 5 and 15 %
        squared = lambda a, b: np.linalg.norm(a - b[_core.k_nearest(b, a, 1)[:, 0]], axis=1) ** 2  # noqa: E731
        for ratio, complete, holed, dense in held_out_patches(args.models, (0.05, 0.15), 3, rng):
            _, _, s0 = normalise(complete)
            subset = holed[rng.choice(len(holed), 1024, replace=False)]
            for name, net in nets.items():
                out = complete_patch(subset, net)
                add((name, "off-surface"), squared(out, dense).mean() / s0 ** 2)
                add((name, "coverage"), squared(complete, out).mean() / s0 ** 2)
    for key in sorted(results, key=str):
        print(*key, f"{1e3 * np.mean(results[key]):.3f}")


if __name__ == "__main__":
    main()

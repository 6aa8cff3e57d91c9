"""Benchmark of ``holefill batch``: throughput on generated files and the per-file overhead
of the batch machinery over a bare :func:`holefill_rs.fill_holes` call.

``python -m holefill_rs.bench.batch [--files N] [--append REPORT.md]`` generates N small
holed meshes (the demo's blob at 642 vertices, two to four holes of random size and place)
in one folder that every worker shares, then times

- a bare loop in this process: load, ``fill_holes(threads=1)``, save, file after file (and
  the same with the Rust core on all cores, ``threads=None``);
- :func:`holefill_rs.batch.run` with 1 and 2 local workers (one Rust thread each) and
  through a 2-worker Dask ``LocalCluster`` (when Dask is installed), without thumbnails;
- the same with thumbnails on a tenth of the files, for their cost;
- the shared models (``../shared/data/models``, real scans), a bare loop on all cores
  against the batch with 1 and 2 workers, for the worker/thread split on real sizes.

The overhead per file is the 1-worker batch's wall time, less its fixed cost (a batch of one
file, less that file's bare time), over N, minus the bare loop's time per file (load + fill
+ save), and minus the bare ``fill_holes`` call alone.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path
from typing import Callable, List, Optional

import numpy as np


def make_files(folder: Path, count: int, seed: int = 7) -> List[Path]:
    """``count`` holed blobs as PLY files in ``folder``."""
    from ..demo import make_shape
    from ..io import save_mesh

    folder.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    vertices, faces = make_shape(subdivisions=3)
    centroids = vertices[faces].mean(axis=1)
    paths = []
    for i in range(count):
        keep = np.ones(len(faces), dtype=bool)
        for _ in range(int(rng.integers(2, 5))):
            centre = vertices[int(rng.integers(len(vertices)))]
            keep &= np.linalg.norm(centroids - centre, axis=1) > rng.uniform(0.1, 0.3)
        path = folder / f"blob_{i:04d}.ply"
        save_mesh(str(path), vertices * (1.0 + 0.001 * i), faces[keep])
        paths.append(path)
    return paths


def _bare(paths: List[Path], out: Path, threads) -> tuple:
    """Seconds of load + fill + save for all files, and of the fill calls alone."""
    from ..api import fill_holes
    from ..io import load_mesh, save_mesh

    out.mkdir(parents=True, exist_ok=True)
    fill_only = 0.0
    start = time.perf_counter()
    for path in paths:
        mesh = load_mesh(str(path))
        t0 = time.perf_counter()
        result, _ = fill_holes(mesh, threads=threads)
        fill_only += time.perf_counter() - t0
        save_mesh(str(out / path.name), *result)
    return time.perf_counter() - start, fill_only


def _check(rows: List[dict]) -> None:
    failed = [r for r in rows if r["status"] != "ok"]
    if failed:
        raise RuntimeError(f"the batch benchmark's files must all be done: {failed[0]['file']}: {failed[0]['error']}")


def measure(count: int = 200, log: Callable[[str], None] = print) -> dict:
    """Runs the benchmark on ``count`` generated files; returns its numbers (seconds)."""
    from .. import batch

    numbers = {"files": count, "cores": batch.default_workers()}
    with tempfile.TemporaryDirectory(prefix="holefill-bench-batch-") as tmp:
        root = Path(tmp)
        paths = make_files(root / "in", count)
        inputs = [str(root / "in")]
        # each bare loop twice, the faster kept: the first pass also pays for flushing the new inputs
        numbers["bare"], numbers["bare_fill"] = min(_bare(paths, root / f"bare1_{k}", threads=1) for k in range(2))
        numbers["bare_all_threads"], numbers["bare_fill_all_threads"] = min(
            _bare(paths, root / f"bare_all_{k}", threads=None) for k in range(2))
        log(f"bare loop: {numbers['bare']:.2f} s ({numbers['bare_fill']:.2f} s in fill_holes)")
        start = time.perf_counter()
        _check(batch.run([str(paths[0])], str(root / "one"), workers=1, thumbnails=False))
        numbers["fixed"] = time.perf_counter() - start - numbers["bare"] / count
        log(f"one file through the batch: {numbers['fixed']:.2f} s of fixed cost")
        for workers in (1, 2):
            start = time.perf_counter()
            rows = batch.run(inputs, str(root / f"pool{workers}"), workers=workers, thumbnails=False)
            numbers[f"pool{workers}"] = time.perf_counter() - start
            _check(rows)
            log(f"{workers} worker(s): {numbers[f'pool{workers}']:.2f} s")
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError:
            numbers["dask2"] = None
        else:
            with LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", processes=True,
                              dashboard_address=None) as cluster, Client(cluster) as client:
                start = time.perf_counter()
                rows = batch.run(inputs, str(root / "dask2"), client=client, thumbnails=False)
                numbers["dask2"] = time.perf_counter() - start
            _check(rows)
            log(f"2-worker LocalCluster: {numbers['dask2']:.2f} s")
        from ..io import write_bytes_atomic

        start = time.perf_counter()
        for k in range(50):
            write_bytes_atomic(root / "probe.json", b"{}\n")
        numbers["atomic_write"] = (time.perf_counter() - start) / 50
        sample = paths[: max(1, count // 10)]
        _check(batch.run([str(p) for p in sample], str(root / "thumbs"), workers=1, thumbnails=True))
        numbers["thumbnail"] = _thumbnail_seconds(sample)
        numbers["shared"] = _shared_models_run(root, log)
    return numbers


def _thumbnail_seconds(paths: List[Path]) -> float:
    """Mean seconds of drawing one batch thumbnail (in this process, after a warm-up)."""
    from .. import batch
    from ..api import detect_holes, fill_holes
    from ..io import load_mesh

    seconds = []
    for k, path in enumerate([paths[0]] + list(paths)):
        before = load_mesh(str(path))
        holes = detect_holes(before)
        after, _ = fill_holes(before, threads=1)
        start = time.perf_counter()
        batch.before_after_thumbnail(before, after, holes, len(before[1]))
        if k:
            seconds.append(time.perf_counter() - start)
    return float(np.mean(seconds))


def _shared_models_run(root: Path, log: Callable[[str], None]) -> Optional[dict]:
    """The shared models (linked, not copied, into one folder): the bare loop on all cores
    against the batch with 1 and 2 workers of one thread each, where the files are real
    scans of 10^4-10^5 faces rather than small blobs; ``None`` when the models are absent."""
    from .. import batch
    from ..io import load_mesh
    from .meshes import default_models_dir

    models = sorted(default_models_dir().glob("*.obj"))  # none when the folder is absent
    if not models:
        log("shared models not found: the shared-models run is left out")
        return None
    folder = root / "shared_in"
    folder.mkdir()
    paths = []
    for model in models:
        (folder / model.name).symlink_to(model.resolve())
        paths.append(folder / model.name)
    faces = sum(len(load_mesh(str(path))[1]) for path in paths)
    shared = {"files": len(paths), "faces": faces, "names": [p.stem for p in paths]}
    shared["bare_all_threads"], _ = _bare(paths, root / "shared_bare", threads=None)
    for workers in (1, 2):
        start = time.perf_counter()
        _check(batch.run([str(folder)], str(root / f"shared_pool{workers}"), workers=workers, thumbnails=False))
        shared[f"pool{workers}"] = time.perf_counter() - start
    log(f"shared models: bare {shared['bare_all_threads']:.2f} s, 1 worker {shared['pool1']:.2f} s, "
        f"2 workers {shared['pool2']:.2f} s")
    return shared


def markdown(n: dict, command: str) -> str:
    """The report section for the numbers of :func:`measure`."""
    count = n["files"]

    def rate(seconds):
        return "—" if seconds is None else f"{count / seconds:.1f}"

    def wall(seconds):
        return "—" if seconds is None else f"{seconds:.2f}"

    overhead = (n["pool1"] - n["fixed"] - n["bare"]) / count * 1e3
    overhead_fill = (n["pool1"] - n["fixed"] - n["bare_fill"]) / count * 1e3
    thumb = n["thumbnail"] * 1e3
    lines = [
        "## Many files (`holefill batch`)",
        "",
        f"{count} generated blobs (642 vertices, 2-4 holes each) in one shared folder, on a machine with "
        f"{n['cores']} core(s); regenerated by `{command}`.",
        "",
        "| run | wall (s) | files/s |",
        "|---|---|---|",
        f"| bare loop, one process: load + `fill_holes(threads=1)` + save | {wall(n['bare'])} | {rate(n['bare'])} |",
        f"| bare loop, Rust core on all cores (`threads=None`) | {wall(n['bare_all_threads'])} | "
        f"{rate(n['bare_all_threads'])} |",
        f"| `holefill batch --workers 1` | {wall(n['pool1'])} | {rate(n['pool1'])} |",
        f"| `holefill batch --workers 2` | {wall(n['pool2'])} | {rate(n['pool2'])} |",
        f"| `holefill_rs.batch.run(client=...)` on a running 2-worker LocalCluster (its start not counted) | "
        f"{wall(n['dask2'])} | {rate(n['dask2'])} |",
        "",
        f"The split: the `fill_holes` calls alone took {n['bare_fill']:.2f} s on one Rust thread and "
        f"{n['bare_fill_all_threads']:.2f} s on all cores (file after file, one process). The batch takes "
        f"the files in parallel instead, one worker per core, each on one thread: a worker per core with a "
        f"Rust thread per core each would run cores x cores threads.",
        "",
        f"Per-file overhead of the batch machinery (1 worker, no thumbnails: hashing the input, sending the "
        f"task, the JSON report, the atomic writes): {overhead:.1f} ms over the bare load + fill + save, "
        f"{overhead_fill:.1f} ms over the bare `fill_holes` call (goal: under 20 ms), after a fixed cost of "
        f"{n['fixed']:.2f} s per batch (starting the worker process and importing holefill, the summary). "
        f"A thumbnail for index.html costs {thumb:.1f} ms more per file (drawn by the core's rasteriser in the worker "
        f"and written as PNG).",
        "",
        f"Reading: these files are small (the fill takes {n['bare_fill'] / count * 1e3:.1f} ms each), so the "
        f"disk could set the pace: one durable atomic write (temporary file, fsync, rename, fsync of the "
        f"folder) took {n['atomic_write'] * 1e3:.1f} ms here. The bare loop's `save_mesh` makes one such "
        f"write per file; the batch writes the mesh and its JSON report atomically but without the fsyncs, "
        f"and flushes the whole batch once at its end (`os.sync`, in the fixed cost); `--resume` checks each "
        f"output against the hash in its report, so a file lost to a power cut is done again.",
        "",
    ]
    shared = n.get("shared")
    if shared is None:
        lines += ["The shared models were not found (`../shared/data/models`): their run is left out.", ""]
    else:
        lines += [
            f"The {shared['files']} shared models ({', '.join(shared['names'])}; {shared['faces']:,} faces in all), "
            f"each filled and saved (the batch's fixed cost of about {n['fixed']:.1f} s is included"
            + (": on these few files the second worker did not pay for it" if shared["pool2"] >= shared["pool1"] else "")
            + "):",
            "",
            "| run | wall (s) |",
            "|---|---|",
            f"| bare loop, one process, Rust core on all cores (`threads=None`) | {shared['bare_all_threads']:.2f} |",
            f"| `holefill batch --workers 1` | {shared['pool1']:.2f} |",
            f"| `holefill batch --workers 2` (one Rust thread each) | {shared['pool2']:.2f} |",
            "",
        ]
    return "\n".join(lines)


def append_to_report(report: Path, count: int, command: str, log: Callable[[str], None] = print) -> None:
    """Measures and appends the section to ``report``."""
    section = markdown(measure(count, log), command)
    with open(report, "a", encoding="utf-8") as handle:
        handle.write("\n" + section)


def main(argv=None) -> int:
    """``python -m holefill_rs.bench.batch``: prints the section (or appends it to a report)."""
    parser = argparse.ArgumentParser(prog="python -m holefill_rs.bench.batch", description=__doc__.split("\n\n")[0])
    parser.add_argument("--files", type=int, default=200)
    parser.add_argument("--append", metavar="REPORT.md", help="append the section to this report")
    args = parser.parse_args(argv)
    command = f"python -m holefill_rs.bench.batch --files {args.files}"
    if args.append:
        append_to_report(Path(args.append), args.files, command)
    else:
        print(markdown(measure(args.files), command))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

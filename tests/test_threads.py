"""The Rust calls release the GIL: work from several Python threads gives the results of
sequential calls."""

from __future__ import annotations

import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import holefill_rs as hf
from conftest import grid


def holed_grids():
    """Four different grids, each with a differently shaped hole (and open borders)."""
    return [
        grid(12, removed={(5, 5), (5, 6), (6, 5)}),
        grid(16, removed={(i, 7) for i in range(3, 11)}),
        grid(20, removed={(i, j) for i in range(6, 12) for j in range(6, 12)}),
        grid(9, removed={(4, 4)}),
    ]


def test_fill_holes_from_four_threads_equals_sequential():
    meshes = holed_grids()
    sequential = [hf.fill_holes(m, threads=1) for m in meshes]
    with ThreadPoolExecutor(max_workers=4) as pool:
        parallel = list(pool.map(lambda m: hf.fill_holes(m, threads=1), meshes * 2))
    for i, ((v, f), report) in enumerate(parallel):
        (v0, f0), report0 = sequential[i % 4]
        assert np.array_equal(v, v0) and np.array_equal(f, f0), i
        assert report.filled == report0.filled and report.filled >= 1, i


def eight_different_meshes():
    """Eight meshes, each with its own holes: grids of several sizes and shapes of hole."""
    return [
        grid(8 + 2 * k, removed={(i, j) for i in range(2, 3 + k % 4) for j in range(2, 2 + (k + 1) % 3 + 1)} | {(6 + k, 6)})
        for k in range(8)
    ]


def test_fill_holes_from_eight_threads_at_once_equals_sequential():
    meshes = eight_different_meshes()
    sequential = [hf.fill_holes(m) for m in meshes]
    # all eight calls start together (the barrier) and run at the same time
    start = threading.Barrier(8)

    def fill(m):
        start.wait(timeout=60)
        return hf.fill_holes(m)

    with ThreadPoolExecutor(max_workers=8) as pool:
        parallel = list(pool.map(fill, meshes))
    assert len({len(f) for (_, f), _ in sequential}) > 1, "the meshes must differ"
    for i, (((v, f), report), ((v0, f0), report0)) in enumerate(zip(parallel, sequential)):
        assert np.array_equal(v, v0) and np.array_equal(f, f0), i
        assert report.filled == report0.filled and report.filled >= 2, i


def test_io_and_clean_from_threads_equal_sequential(tmp_path):
    meshes = holed_grids()
    paths = []
    for i, (v, f) in enumerate(meshes):
        paths.append(tmp_path / f"m{i}.ply")
        hf.save_mesh(paths[-1], v, f)

    def work(path):
        v, f = hf.load_mesh(path)
        (cv, cf), _ = hf.clean((v, f))
        return cv, cf, len(hf.detect_holes((cv, cf)).holes)

    sequential = [work(p) for p in paths]
    with ThreadPoolExecutor(max_workers=4) as pool:
        parallel = list(pool.map(work, paths * 2))
    for i, result in enumerate(parallel):
        expected = sequential[i % 4]
        assert np.array_equal(result[0], expected[0]) and np.array_equal(result[1], expected[1])
        assert result[2] == expected[2]

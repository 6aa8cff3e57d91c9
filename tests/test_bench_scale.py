"""The generated mesh of the scale benchmark (holefill_rs.bench.scale): what it promises, on a small one."""

import numpy as np

import holefill_rs as hf
from holefill_rs.bench import scale as bench_scale


def test_wavy_torus_has_the_holes_asked_for_and_nothing_else_open():
    v, f = bench_scale.wavy_torus_with_holes(faces=40_000, holes=60, seed=3, max_edges=60)
    holes = hf.detect_holes((v, f)).holes
    assert len(holes) == 60
    sizes = sorted(h.edge_count for h in holes)
    assert sizes[0] == 3 and 3 <= sizes[-1] <= 80, sizes
    # disjoint discs on a closed torus: manifold, every vertex used, Euler characteristic −holes
    edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert counts.max() == 2
    assert len(np.unique(f)) == len(v)
    assert len(v) - len(counts) + len(f) == -60
    assert abs(len(f) - 40_000) < 0.1 * 40_000
    # the same seed, the same mesh
    v2, f2 = bench_scale.wavy_torus_with_holes(faces=40_000, holes=60, seed=3, max_edges=60)
    assert np.array_equal(v, v2) and np.array_equal(f, f2)


def test_the_commands_peak_is_its_own_not_the_parents():
    # wait4's ru_maxrss would count the memory this process holds (it did: 1.4 GB for
    # /bin/true); the command's own peak does not
    held = np.ones(600 * 2**20 // 8)
    code, wall, peak, text = bench_scale.run_holefill(["--help"], timeout=120)
    assert code == 0, text
    assert "fill" in text and wall > 0
    assert 10 < peak < 300, peak
    assert held.sum() == len(held)

"""Accuracy of the default fill that does not depend on the mesh's resolution."""

from __future__ import annotations

import numpy as np
import pytest

import holefill_rs as hf
from holefill_rs import benchmark as bm
from holefill_rs import evaluate as ev
from holefill_rs.bench.fidelity import cap_case


def _default_chamfer(v, kept, removed):
    kv, kf = ev.compact(v, kept)
    (ov, of), report = hf.fill_holes((kv, kf))
    assert report.filled == 1 and report.left_open == 0
    m = ev.evaluate_fill(v, kept, removed, ov, of, n_samples=4096, emd_samples=16, check_intersections=False)
    assert m["closed"] and m["faces_lost"] == 0
    return m["chamfer"] / m["diagonal"]


@pytest.mark.parametrize("share", [0.05, 0.12, 0.2])
def test_default_chamfer_does_not_depend_on_the_resolution(share):
    # an icosphere and its 4x and 16x subdivisions (midpoints pushed onto the sphere), with
    # the same hole
    v, f = bm.icosphere(3)
    onto_sphere = lambda x: x / np.linalg.norm(x, axis=1, keepdims=True)  # noqa: E731
    chamfers = [_default_chamfer(*cap_case(v, f, share, levels, onto_sphere)) for levels in (0, 1, 2)]
    spread = max(chamfers) / min(chamfers) - 1
    assert spread < 0.15, f"Chamfer at 1x/4x/16x: {chamfers} (spread {spread:.0%})"


def test_benchmark_variants_keep_the_surface_and_add_the_asked_noise():
    v, f = bm.icosphere(3)
    v4, f4 = bm.subdivide(v, f, 1)
    assert len(f4) == 4 * len(f)
    assert np.isclose(ev.face_areas(v4, f4).sum(), ev.face_areas(v, f).sum())
    topo = ev.edge_topology(v4, f4)
    assert topo["boundary_edges"] == 0 and topo["inconsistent_edges"] == 0 and topo["euler"] == 2
    noisy = bm.add_normal_noise(v4, f4, 0.001, seed=0)
    diag = np.linalg.norm(v4.max(axis=0) - v4.min(axis=0))
    moved = np.linalg.norm(noisy - v4, axis=1)
    assert 0.8 < np.sqrt(np.mean(moved ** 2)) / (0.001 * diag) < 1.2
    # along the normals: the sphere's vertices move radially
    radial = np.abs(np.einsum("ij,ij->i", noisy - v4, v4 / np.linalg.norm(v4, axis=1, keepdims=True)))
    assert np.allclose(radial, moved, rtol=0.05, atol=1e-9)


def test_best_of_two_variants_takes_the_lower_chamfer_per_hole_and_the_first_where_the_second_is_open():
    from holefill_rs.bench.fidelity import best_of_lines

    def row(seed, tool, chamfer, closed=True):
        return dict(model="m", ratio=0.01, seed=seed, tool=tool, chamfer=chamfer, closed=closed, faces_lost=0)

    rows = [row(0, "holefill auto", 2.0), row(0, "holefill minweight:auto", 1.0), row(0, "CGAL", 1.5),
            row(1, "holefill auto", 4.0), row(1, "holefill minweight:auto", 8.0), row(1, "CGAL", 3.0),
            row(2, "holefill auto", 3.0), row(2, "holefill minweight:auto", float("nan"), closed=False),
            row(2, "CGAL", 5.0)]
    lines = best_of_lines(rows, "auto", "minweight:auto")
    all_row = next(line for line in lines if line.startswith("| all |"))
    cells = [c.strip() for c in all_row.strip("|").split("|")]
    # geometric means: auto (2, 4, 3), minweight (1, 8, 3: the open hole counts as auto's), best (1, 4, 3)
    assert cells[1] == "3"
    assert np.isclose(float(cells[2]), 24 ** (1 / 3), atol=1e-3)
    assert np.isclose(float(cells[3]), 24 ** (1 / 3), atol=1e-3)
    assert np.isclose(float(cells[4]), 12 ** (1 / 3), atol=1e-3)
    assert cells[5] == "1 / 1"
    assert lines[-1] == "Holes at or below the better peer (of 3): auto 1, minweight:auto 2, best of both 2"

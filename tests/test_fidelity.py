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

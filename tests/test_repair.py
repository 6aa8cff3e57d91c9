"""``holefill_rs.repair`` and ``holefill repair``: clean solids from real scans and from
closed meshes that carry stored-twice and degenerate faces."""

from __future__ import annotations

import json

import numpy as np
import pytest

import holefill_rs as hf
from conftest import run_cli, shared_model_path


def _icosphere(levels: int):
    t = (1 + 5 ** 0.5) / 2
    v = [[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
         [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]]
    v = [list(np.array(p) / np.linalg.norm(p)) for p in v]
    f = [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4], [11, 10, 2], [10, 7, 6],
         [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10],
         [8, 6, 7], [9, 8, 1]]
    for _ in range(levels):
        mid, nf = {}, []
        for a, b, c in f:
            m = []
            for x, y in ((a, b), (b, c), (c, a)):
                k = (min(x, y), max(x, y))
                if k not in mid:
                    p = (np.array(v[x]) + np.array(v[y])) / 2
                    v.append(list(p / np.linalg.norm(p)))
                    mid[k] = len(v) - 1
                m.append(mid[k])
            nf += [[a, m[0], m[2]], [b, m[1], m[0]], [c, m[2], m[1]], [m[0], m[1], m[2]]]
        f = nf
    return np.array(v, dtype=np.float64), np.array(f, dtype=np.int64)


def _assert_solid(v, f):
    assert len(hf.detect_holes((v, f))) == 0, "holes left"
    assert hf.detect_holes((v, f)).nonmanifold.is_manifold, "not manifold"
    assert hf._core.self_intersections(v, f) == 0, "self-intersections left"


@pytest.mark.parametrize("name", ["teapot.obj", "suzanne.obj"])
def test_repair_makes_a_clean_solid_of_a_real_scan(name):
    v, f = hf.load_mesh(shared_model_path(name))
    assert hf._core.self_intersections(v, f) > 0, "the scan intersects itself"
    (rv, rf), report = hf.repair((v, f))
    assert report.is_clean, report.left
    _assert_solid(rv, rf)
    assert report.faces_removed > 0 and 0 < report.area_removed_share < 0.2
    assert report.faces_removed == (report.faces_removed_intersecting + report.faces_removed_widening
                                    + report.faces_removed_inside)
    # original vertices kept where they were, new ones marked -1
    m = report.vertex_map
    assert len(m) == len(rv) and (m >= -1).all() and (m < len(v)).all()
    assert np.array_equal(rv[m >= 0], v[m[m >= 0]])
    assert (m == -1).any()
    assert set(report.stages) >= {"clean", "fill", "intersections", "resolve"}
    json.dumps(report.to_dict())


def test_closed_sphere_with_stored_twice_and_degenerate_faces_stays_closed():
    v, f = _icosphere(5)
    extra = np.array([f[0], f[1], f[2][[0, 2, 1]], f[3][[0, 2, 1]], [f[4][0], f[4][0], f[4][1]]])
    fd = np.vstack([f, extra])
    for what, (ov, of) in {
        "fill": hf.fill_holes((v, fd))[0],
        "clean": hf.clean((v, fd))[0],
        "repair": hf.repair((v, fd))[0],
    }.items():
        assert len(of) == len(f), what
        _assert_solid(ov, of)


def test_repair_command(tmp_path):
    out, rep = tmp_path / "teapot.ply", tmp_path / "repair.json"
    r = run_cli("repair", shared_model_path("teapot.obj"), "-o", out, "--report", rep, "-v", "--strict")
    assert r.returncode == 0, r.stderr
    assert "fill:" in r.stderr and "faces removed" not in r.stdout
    report = json.loads(rep.read_text())
    assert report["left"] == [] and report["faces_removed"] > 0
    _assert_solid(*hf.load_mesh(str(out)))
    r = run_cli("repair", shared_model_path("teapot.obj"), "-o", out, "--max-rounds", "0")
    assert r.returncode == 2 and "error" in r.stderr and "Traceback" not in r.stderr

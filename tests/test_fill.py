"""Hole filling from Python: kinds in and out, the report, options, and real scans."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import holefill_rs as hf
from conftest import grid, shared_model_path


def _sphere_with_hole():
    sphere = trimesh.creation.icosphere(subdivisions=3)
    v, f = np.asarray(sphere.vertices), np.asarray(sphere.faces)
    keep = v[f].mean(axis=1)[:, 2] < 0.8
    return v, f[keep]


@pytest.mark.parametrize("method", hf.FILL_METHODS)
def test_every_method_closes_a_sphere_hole_or_declines(method):
    v, f = _sphere_with_hole()
    (fv, ff), report = hf.fill_holes((v, f), method)
    assert len(report.holes) == 1
    h = report.holes[0]
    assert np.array_equal(ff[: len(f)], f), "original faces must be kept in order"
    assert np.array_equal(fv[: len(v)], v), "original vertices must be kept"
    if h.status == "filled":
        assert h.new_faces == len(ff) - len(f) > 0
        out = trimesh.Trimesh(fv, ff, process=False)
        assert out.is_watertight and out.is_winding_consistent
        assert out.volume > 0
    else:
        assert method != "auto" and h.reason


def test_trimesh_in_trimesh_out_and_report():
    v, f = _sphere_with_hole()
    filled, report = hf.fill_holes(trimesh.Trimesh(v, f, process=False))
    assert isinstance(filled, trimesh.Trimesh) and filled.is_watertight
    d = report.to_dict()
    assert d["filled"] == 1 and d["holes"][0]["method"] in hf.FILL_METHODS
    assert d["clean"]["input_faces"] == len(f)


def test_options_exclude_holes():
    v, f = grid(6, removed={(1, 1), (2, 1), (4, 4)})  # a 6-edge and a 4-edge hole
    _, report = hf.fill_holes((v, f), keep_borders=True)
    assert sorted(h.status for h in report.holes) == ["excluded", "filled", "filled"]
    _, report = hf.fill_holes((v, f), max_hole_edges=4, keep_borders=True)
    assert [h.status for h in report.holes].count("filled") == 1
    inner = [i for i, h in enumerate(hf.detect_holes((v, f))) if not h.is_outer_border]
    _, report = hf.fill_holes((v, f), holes=inner[:1])
    assert [h.status for h in report.holes] == ["filled" if i == inner[0] else "excluded" for i in range(3)]


def test_unknown_method_is_a_mesh_error():
    with pytest.raises(hf.MeshError, match="unknown fill method"):
        hf.fill_holes(grid(2), "magic")


def test_thread_count_does_not_change_output():
    v, f = grid(12, removed={(2, 2), (2, 3), (7, 7), (9, 2), (5, 9), (6, 9)})
    a, _ = hf.fill_holes((v, f), threads=1)
    b, _ = hf.fill_holes((v, f), threads=2)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


def _fill_real(name, **options):
    v, f = hf.load_mesh(shared_model_path(name))
    (cv, cf), _ = hf.clean((v, f), non_destructive=True)
    (fv, ff), report = hf.fill_holes((cv, cf), **options)
    assert np.array_equal(ff[: len(cf)], cf) and np.array_equal(fv[: len(cv)], cv), "original mesh changed"
    before = hf._core.self_intersections(cv, cf)
    assert hf._core.self_intersections(fv, ff) == before, "filling created self-intersections"
    return (fv, ff), report


def test_bunny_scan_holes_are_all_closed():
    (fv, ff), report = _fill_real("stanford-bunny.obj")
    assert (len(report.holes), report.filled) == (5, 5)
    assert len(hf.detect_holes((fv, ff))) == 0


def test_teapot_closes_every_hole_by_default_the_handle_end_crossing_only_the_body():
    # the handle's lower end runs through the body's wall: an edge of its loop passes
    # through a body face; by default it closes too, its patch crossing the body (the part
    # its loop passes through) and nothing else, and its report says so
    v, f = hf.load_mesh(shared_model_path("teapot.obj"))
    (cv, cf), _ = hf.clean((v, f), non_destructive=True)
    (fv, ff), report = hf.fill_holes((cv, cf))
    assert (len(report.holes), report.filled) == (6, 6)
    assert len(hf.detect_holes((fv, ff))) == 0
    assert np.array_equal(ff[: len(cf)], cf) and np.array_equal(fv[: len(cv)], cv), "original mesh changed"
    (pierced,) = [h for h in report.holes if h.crossing]
    assert "other part" in pierced.crossing and "fill_pierced_loops" in pierced.crossing


def test_keeping_pierced_loops_leaves_the_teapot_handle_end_open():
    # fill_pierced_loops=False keeps the conservative behaviour: that hole stays open with
    # the reason, the rims all close
    (fv, ff), report = _fill_real("teapot.obj", fill_pierced_loops=False)
    assert len(report.holes) == 6
    (open_hole,) = [h for h in report.holes if h.status != "filled"]
    assert open_hole.reason.startswith("the loop itself passes through the mesh"), open_hole.reason
    assert all(h.crossing is None for h in report.holes)


@pytest.mark.parametrize("name", ["woody.obj", "alligator.obj"])
def test_outline_of_a_flat_sheet_closes_with_a_pillow_behind_it(name):
    # these models are flat sheets (z = 0, facing +z): their one loop is the outline, closed
    # by a membrane under pressure bulging behind the sheet
    (fv, ff), report = _fill_real(name)
    (h,) = report.holes
    assert h.status == "filled" and "inflated" in h.shape_note, (h.reason, h.shape_note)
    # the report lists the used attempt last, as inflated, and no attempt twice
    assert h.tried[-1] == {"method": h.method, "attempt": "inflated", "declined": None}, h.tried
    attempts = [(t["method"], t["attempt"]) for t in h.tried]
    assert len(set(attempts)) == len(attempts), attempts
    assert len(hf.detect_holes((fv, ff))) == 0
    out = trimesh.Trimesh(fv, ff, process=False)
    assert out.is_watertight and out.is_winding_consistent and out.volume > 0
    v, f = hf.load_mesh(shared_model_path(name))
    (_, cf), _ = hf.clean((v, f), non_destructive=True)
    new = fv[np.unique(ff[len(cf):])]
    assert new[:, 2].max() <= 1e-9 and new[:, 2].min() < 0
    (kv, kf), kept = hf.fill_holes((v, f), keep_borders=True)
    assert kept.holes[0].status == "excluded" and np.array_equal(kf, f) and np.array_equal(kv, v)


# Cut holes of the benchmark (``evaluate.cut_disc_hole`` with the seeds of
# ``benchmark.make_cases``) on which every method used to decline: strongly curved loops
# around a limb or across a thin part, whose split leaves a short non-planar rest.
LARGE_CUT_HOLES = [
    ("cow", 0.15, 3016),
    ("homer", 0.15, 15),
    ("homer", 0.15, 1015),
    ("rocker-arm", 0.15, 15),
    # cow.obj intersects itself there: the loop edge between two of its vertices on z = 0
    # pierces a face of the horn's tube, as the removed face on that edge did, so every
    # patch (the removed surface included) adds an intersection with that face
    pytest.param("cow", 0.10, 4011, marks=pytest.mark.xfail(
        strict=True, reason="a loop edge pierces a mesh face of cow.obj's own self-intersection")),
]


def _assert_cut_hole_fills(name, ratio, seed, **options):
    from holefill_rs import benchmark, evaluate as ev

    path = shared_model_path(f"{name}.obj")
    v, f = benchmark.load_model(name, path.parent)
    kept, _, info = ev.cut_disc_hole(v, f, ratio, seed=seed, details=True)
    assert info["seed"] == seed, "the cut is not the benchmark's"
    cv, cf = ev.compact(v, kept)
    (fv, ff), report = hf.fill_holes((cv, cf), **options)
    assert [h.status for h in report.holes] == ["filled"], [h.tried for h in report.holes]
    assert np.array_equal(fv[: len(cv)], cv) and np.array_equal(ff[: len(cf)], cf), "original mesh changed"
    topo, before = ev.topology(fv, ff), ev.topology(cv, cf)
    assert topo["boundary_edges"] == 0 and topo["boundary_loops"] == 0, "not closed"
    # cow.obj has one non-manifold vertex of its own, away from the cut
    assert topo["nonmanifold_edges"] == 0, "not manifold"
    assert topo["nonmanifold_vertices"] == before["nonmanifold_vertices"], "new non-manifold vertex"
    assert topo["inconsistent_edges"] == 0, "not oriented"
    assert topo["euler"] == ev.topology(v, f)["euler"], "Euler characteristic not restored"
    assert hf._core.self_intersections(fv, ff) == hf._core.self_intersections(cv, cf), "new self-intersections"


@pytest.mark.parametrize("name,ratio,seed", LARGE_CUT_HOLES)
def test_large_cut_hole_closes_cleanly(name, ratio, seed):
    _assert_cut_hole_fills(name, ratio, seed)


@pytest.mark.parametrize("name,ratio,seed", [("spot", 0.03, 4003), ("homer", 0.03, 3003)])
def test_advancing_front_fills_a_loop_that_winds_backwards(name, ratio, seed):
    # cut holes whose loops do not project onto their plane: part of each loop winds
    # backwards around the hole's normal, where the front used to take the outside for the
    # inside and grow away from the hole as a flat sheet
    from holefill_rs import benchmark, evaluate as ev

    v, f = benchmark.load_model(name, shared_model_path(f"{name}.obj").parent)
    kept, _, _ = ev.cut_disc_hole(v, f, ratio, seed=seed, details=True)
    (hole,) = hf.detect_holes(ev.compact(v, kept))
    assert not hole.projection_is_simple
    _assert_cut_hole_fills(name, ratio, seed, method="afm")

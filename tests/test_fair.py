"""Refinement and fairing options of ``fill_holes`` and ``holefill fill``."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh

import holefill_rs as hf
from conftest import run_cli


def sphere_with_hole(r: float = 1.5, share: float = 0.05):
    """An icosphere without the faces nearest its north pole covering ``share`` of it."""
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=r)
    centers = sphere.triangles_center
    order = np.argsort(-centers[:, 2])
    area = np.cumsum(sphere.area_faces[order])
    removed = order[: np.searchsorted(area, share * sphere.area) + 1]
    keep = np.setdiff1d(np.arange(len(sphere.faces)), removed)
    return np.asarray(sphere.vertices), np.asarray(sphere.faces)[keep]


def test_default_fill_is_refined_and_faired_with_the_chosen_order():
    vertices, faces = sphere_with_hole()
    (v, f), report = hf.fill_holes((vertices, faces))
    assert report.filled == 1
    hole = report.holes[0]
    assert hole.refined and hole.fairing in ("triharmonic", "biharmonic") and hole.shape_note is None
    new = v[len(vertices):]
    assert len(new) > 10
    assert np.abs(np.linalg.norm(new, axis=1) / 1.5 - 1).max() < 0.01
    assert hole.to_dict()["fairing"] == hole.fairing


@pytest.mark.parametrize("fair", ["none", "implicit", "harmonic", "biharmonic", "triharmonic", "auto"])
def test_every_fairing_closes_the_hole(fair):
    vertices, faces = sphere_with_hole()
    (v, f), report = hf.fill_holes((vertices, faces), fair=fair)
    assert report.filled == 1
    chosen = ("triharmonic", "biharmonic") if fair == "auto" else (fair,)
    assert report.holes[0].fairing in (*chosen, "none")
    assert trimesh.Trimesh(v, f, process=False).is_watertight
    assert np.array_equal(v[: len(vertices)], vertices)


def test_refine_and_density_change_the_number_of_vertices():
    vertices, faces = sphere_with_hole(share=0.1)
    counts = {}
    for key, kwargs in {"fine": {}, "coarse": {"density": 2.5}, "off": {"refine": False, "fair": "none"}}.items():
        (v, _), report = hf.fill_holes((vertices, faces), **kwargs)
        assert report.filled == 1
        counts[key] = len(v) - len(vertices)
    assert counts["coarse"] < counts["fine"]
    (_, _), report = hf.fill_holes((vertices, faces), refine=False, fair="none")
    assert not report.holes[0].refined and report.holes[0].fairing == "none"


def test_bad_fairing_options_raise():
    vertices, faces = sphere_with_hole()
    with pytest.raises(hf.MeshError, match="fairing"):
        hf.fill_holes((vertices, faces), fair="bilaplace")
    for density in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(hf.MeshError, match="density"):
            hf.fill_holes((vertices, faces), density=density)


def test_cli_fill_options(tmp_path):
    vertices, faces = sphere_with_hole()
    src = tmp_path / "holed.obj"
    hf.save_mesh(str(src), vertices, faces)
    out, rep = tmp_path / "out.obj", tmp_path / "report.json"
    r = run_cli("fill", src, "-o", out, "--report", rep, "--fair", "harmonic", "--no-refine", "-q")
    assert r.returncode == 0, r.stderr
    hole = json.loads(rep.read_text())["holes"][0]
    assert hole["fairing"] == "harmonic" and hole["refined"] is False
    r = run_cli("fill", src, "-o", out, "--report", rep, "--density", "1.5", "--refine", "-q")
    assert r.returncode == 0, r.stderr
    hole = json.loads(rep.read_text())["holes"][0]
    assert hole["fairing"] in ("triharmonic", "biharmonic") and hole["refined"] is True
    for bad in (["--fair", "cubic"], ["--density", "0"], ["--density", "x"]):
        r = run_cli("fill", src, "-o", tmp_path / "never.obj", *bad)
        assert r.returncode == 2 and not (tmp_path / "never.obj").exists()

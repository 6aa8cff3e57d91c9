"""Multi-scale detail recovery (EMD of the mean-curvature signal + HKS patch matching):
the EMD and HKS on their own, and ``fill_holes(detail=True)`` on a smooth sphere and on a
torus with a regular relief, against the removed surface."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import holefill_rs as hf
from holefill_rs import _core, detail
from holefill_rs.detail.relief import bumpy_torus, cut_hole, torus_angles


def icosphere(subdivisions: int = 3):
    sphere = trimesh.creation.icosphere(subdivisions=subdivisions)
    return np.asarray(sphere.vertices, dtype=np.float64), np.asarray(sphere.faces, dtype=np.int64)


def sample_triangles(triangles: np.ndarray, count: int, seed: int = 0) -> np.ndarray:
    """``count`` points spread over ``triangles`` ``(k, 3, 3)`` by area."""
    rng = np.random.default_rng(seed)
    area = 0.5 * np.linalg.norm(np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0]), axis=1)
    pick = rng.choice(len(triangles), size=count, p=area / area.sum())
    a, b = rng.random(count), rng.random(count)
    flip = a + b > 1
    a[flip], b[flip] = 1 - a[flip], 1 - b[flip]
    t = triangles[pick]
    return t[:, 0] + a[:, None] * (t[:, 1] - t[:, 0]) + b[:, None] * (t[:, 2] - t[:, 0])


def chamfer(triangles_a: np.ndarray, triangles_b: np.ndarray, count: int = 20000) -> float:
    """Symmetric mean closest-point distance between two triangle sets (sampled)."""
    from scipy.spatial import cKDTree

    a, b = sample_triangles(triangles_a, count, 1), sample_triangles(triangles_b, count, 2)
    return 0.5 * (cKDTree(b).query(a)[0].mean() + cKDTree(a).query(b)[0].mean())


# --- EMD ---------------------------------------------------------------------------------

def two_scale_signal(vertices: np.ndarray) -> np.ndarray:
    """A fine oscillation over a coarse one on the unit sphere."""
    x, y, z = vertices.T
    theta, phi = np.arccos(np.clip(z, -1, 1)), np.arctan2(y, x)
    return np.sin(9 * theta) * np.cos(6 * phi) + 2.0 * np.cos(2 * theta)


def test_emd_reconstructs_its_signal_exactly():
    vertices, faces = icosphere(4)
    signal = two_scale_signal(vertices)
    result = detail.emd((vertices, faces), signal, imfs=3)
    assert 1 <= len(result.imfs) <= 3 and len(result.sifts) == len(result.imfs)
    assert np.abs(result.imfs.sum(0) + result.residue - signal).max() <= 1e-12 * np.abs(signal).max()
    # the default signal is the mean-curvature measure per unit area, and reconstructs too
    vertices, faces = bumpy_torus(bumps_u=8, bumps_v=4, samples=6)
    default = detail.emd((vertices, faces))
    f = detail.mean_curvature_density((vertices, faces))
    assert len(default.imfs) == 3
    assert np.abs(default.imfs.sum(0) + default.residue - f).max() <= 1e-12 * np.abs(f).max()


def test_first_imf_alternates_in_sign_between_its_extrema():
    """The IMF condition within a stated tolerance: at >= 90 % of the first IMF's local maxima
    it is positive and at >= 90 % of its minima negative, and the fine oscillation is what
    it took (it correlates with the fine part of the signal by > 0.9)."""
    vertices, faces = icosphere(4)
    signal = two_scale_signal(vertices)
    first = detail.emd((vertices, faces), signal, imfs=2).imfs[0]
    from holefill_rs.detail.emd import local_extrema, vertex_adjacency

    maxima, minima = local_extrema(vertex_adjacency(len(vertices), faces), first)
    assert maxima.sum() > 20 and minima.sum() > 20
    assert np.mean(first[maxima] > 0) >= 0.9
    assert np.mean(first[minima] < 0) >= 0.9
    x, y, z = vertices.T
    fine = np.sin(9 * np.arccos(np.clip(z, -1, 1))) * np.cos(6 * np.arctan2(y, x))
    assert np.corrcoef(first, fine)[0, 1] > 0.9


def test_emd_refuses_a_signal_of_the_wrong_shape():
    vertices, faces = icosphere(1)
    with pytest.raises(hf.MeshError, match="signal must have shape"):
        detail.emd((vertices, faces), np.zeros(3))


# --- HKS ---------------------------------------------------------------------------------

def test_hks_is_constant_over_a_sphere():
    """On an icosphere every vertex is alike: the HKS at each time varies by < 1 % over
    the vertices (k = 25 eigenpairs: the complete eigenspaces of degree 0 to 4)."""
    vertices, faces = icosphere(3)
    signature = detail.hks((vertices, faces), k=25, times=20)
    assert signature.values.shape == (len(vertices), 20)
    spread = signature.values.std(0) / signature.values.mean(0)
    assert spread.max() < 0.01
    assert np.all(np.diff(signature.times) > 0) and np.all(signature.values > 0)


# --- recovery ----------------------------------------------------------------------------

def check_fill_keeps_the_input(holed, filled, report):
    vertices, faces = holed
    v, f = filled
    assert np.array_equal(v[: len(vertices)], vertices)
    assert np.array_equal(f[: len(faces)], faces)
    mesh = trimesh.Trimesh(v, f, process=False)
    assert mesh.is_watertight and mesh.is_winding_consistent
    assert _core.self_intersections(v, f) == 0


def test_detail_barely_changes_a_smooth_sphere():
    vertices, faces = icosphere(4)
    holed_v, holed_f, truth = cut_hole(vertices, faces, vertices[np.argmax(vertices[:, 2])], 0.35)
    (sv, sf), smooth_report = hf.fill_holes((holed_v, holed_f))
    (dv, df), report = hf.fill_holes((holed_v, holed_f), detail=True)
    check_fill_keeps_the_input((holed_v, holed_f), (dv, df), report)
    entry = report.holes[0].detail
    assert entry is not None and entry["status"] in ("recovered", "kept_smooth")
    smooth = chamfer(sv[sf[len(holed_f):]], truth)
    detailed = chamfer(dv[df[len(holed_f):]], truth)
    assert abs(detailed - smooth) < 0.05 * smooth, (smooth, detailed)


def test_detail_recovers_a_regular_relief_from_a_true_twin():
    bumps_u, bumps_v = 16, 8
    vertices, faces = bumpy_torus(bumps_u=bumps_u, bumps_v=bumps_v)
    centre = np.array([1.45 * np.cos(0.1), 1.45 * np.sin(0.1), 0.0])
    holed_v, holed_f, truth = cut_hole(vertices, faces, centre, 0.3)
    (sv, sf), smooth_report = hf.fill_holes((holed_v, holed_f))
    (dv, df), report = hf.fill_holes((holed_v, holed_f), detail=True)
    assert report.filled == 1 and len(sv) == len(dv) and np.array_equal(sf, df)
    check_fill_keeps_the_input((holed_v, holed_f), (dv, df), report)
    entry = report.holes[0].detail
    assert entry["status"] == "recovered", entry
    # every stage reports its wall and its CPU seconds
    assert set(entry["cpu_seconds"]) == set(entry["seconds"]) == {"hks", "search", "emd", "transfer", "reconstruct",
                                                                  "validate"}
    assert all(t >= 0 for t in entry["cpu_seconds"].values())
    smooth = chamfer(sv[sf[len(holed_f):]], truth)
    detailed = chamfer(dv[df[len(holed_f):]], truth)
    assert detailed <= 0.6 * smooth, (smooth, detailed)
    # the source is a true twin: its offset is a whole number of periods, within a tenth
    offset = torus_angles(np.array(entry["source_centre"])) - torus_angles(np.array(entry["target_centre"]))
    periods = offset[0] / np.array([2 * np.pi / bumps_u, 2 * np.pi / bumps_v])
    assert np.all(np.abs(periods - np.round(periods)) <= 0.1), periods
    assert np.round(periods).any()  # another place, not the hole itself
    # recover_detail on a vertex mask of the new vertices does the same as on the fill report
    mask = np.zeros(len(sv), dtype=bool)
    mask[len(holed_v):] = True
    (mv, _), reports = detail.recover_detail((sv, sf), mask)
    assert len(reports) == 1 and reports[0]["hole"] is None and reports[0]["status"] == "recovered"
    assert np.allclose(mv, dv, atol=1e-9 * np.abs(dv).max())


def test_recover_detail_refuses_a_bad_region():
    vertices, faces = icosphere(2)
    with pytest.raises(hf.MeshError, match="region must be"):
        detail.recover_detail((vertices, faces), np.zeros(3, dtype=bool))
    with pytest.raises(hf.MeshError, match="detail radius"):
        detail.recover_detail((vertices, faces), np.zeros(len(vertices), dtype=bool), radius=-1.0)


def test_cli_fill_with_detail_writes_mesh_report_and_figure(tmp_path):
    import json

    from conftest import run_cli
    from holefill_rs import io

    vertices, faces = bumpy_torus(bumps_u=12, bumps_v=6, samples=6)
    holed_v, holed_f, _ = cut_hole(vertices, faces, [1.45, 0.0, 0.0], 0.3)
    src, out, rep, fig = tmp_path / "in.ply", tmp_path / "out.ply", tmp_path / "r.json", tmp_path / "f.png"
    io.save_mesh(str(src), holed_v, holed_f)
    done = run_cli("fill", src, "-o", out, "--detail", "--eta", "1,1,1", "--report", rep, "--figure", fig)
    assert done.returncode == 0, done.stderr
    assert out.is_file() and fig.is_file() and fig.stat().st_size > 10000
    hole = json.loads(rep.read_text())["holes"][0]
    assert hole["detail"]["status"] in ("recovered", "kept_smooth") and hole["detail"]["seconds"]["hks"] > 0
    bad = run_cli("fill", src, "-o", tmp_path / "bad.ply", "--figure", tmp_path / "g.png")
    assert bad.returncode == 2 and bad.stderr.startswith("holefill: error: --figure") and len(bad.stderr.splitlines()) == 1
    assert not (tmp_path / "bad.ply").exists() and not (tmp_path / "g.png").exists()

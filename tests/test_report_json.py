"""The reports' ``to_dict()`` is the Rust core's report, field for field: what the core
returned (JSON text for fill and repair, a dict for clean and holes) comes back unchanged,
plus only ``attributes`` (what the Python attribute stages did), and the command line's
``--report`` file is the same dict."""

from __future__ import annotations

import json

import numpy as np
import pytest

import holefill_rs as hf
from holefill_rs import _core, api
from conftest import run_cli


def holed_sphere():
    from holefill_rs.bench.meshes import icosphere

    v, f = icosphere(3)
    keep = np.ones(len(f), dtype=bool)
    keep[v[f].mean(axis=1)[:, 2] > 0.8] = False  # a cap
    keep[[5, 200, 201]] = False  # and small holes elsewhere
    return v, f[keep]


def capture(monkeypatch, name: str, index: int) -> list:
    """Wraps ``_core.<name>`` to record element ``index`` of what it returns."""
    seen = []
    real = getattr(_core, name)

    def wrapper(*args, **kwargs):
        out = real(*args, **kwargs)
        seen.append(out[index] if index is not None else out)
        return out

    monkeypatch.setattr(api._core, name, wrapper)
    return seen


def with_python_attributes(report: dict) -> dict:
    """The core's report as ``to_dict()`` must give it: ``attributes`` added (None without
    attributes), in the nested cleaning report too, and each hole's ``detail`` (None
    without ``detail=True``)."""
    out = dict(report, attributes=None)
    if out.get("clean") is not None:
        out["clean"] = dict(out["clean"], attributes=None)
    if "holes" in out and "filled" in out:
        out["holes"] = [dict(h, detail=None) for h in out["holes"]]
    return out


def test_fill_report_to_dict_is_the_core_json(monkeypatch):
    seen = capture(monkeypatch, "fill_holes", 2)
    _, report = hf.fill_holes(holed_sphere())
    assert report.filled >= 2
    core = json.loads(seen[0])
    assert report.to_dict() == with_python_attributes(core)
    assert json.loads(json.dumps(report.to_dict())) == report.to_dict()


def test_repair_report_to_dict_is_the_core_json_without_the_maps(monkeypatch):
    seen = capture(monkeypatch, "repair", 2)
    _, report = hf.repair(holed_sphere())
    core = json.loads(seen[0])
    assert report.to_dict() == with_python_attributes(core)
    assert len(report.vertex_map) and "vertex_map" not in report.to_dict()


def test_clean_report_to_dict_is_the_core_dict(monkeypatch):
    seen = capture(monkeypatch, "clean", 2)
    v, f = holed_sphere()
    _, report = hf.clean((v, np.r_[f, f[:3]]))  # three faces stored twice
    assert report.duplicate_faces_removed == 3
    assert report.to_dict() == dict(seen[0], attributes=None)


def test_hole_report_to_dict_is_the_core_dict_with_the_sizes(monkeypatch):
    seen = capture(monkeypatch, "detect_holes", None)
    v, f = holed_sphere()
    report = hf.detect_holes((v, f))
    core = seen[0]
    d = report.to_dict()
    assert d["nonmanifold"] == core["nonmanifold"]
    assert d["holes"] == [dict(h, vertices=[int(i) for i in h["vertices"]],
                               pinch_vertices=[int(i) for i in h["pinch_vertices"]]) for h in core["holes"]]
    assert (d["vertices"], d["faces"], d["hole_count"]) == (len(v), len(f), len(core["holes"]))


def core_fields(x):
    """The report without its times (they differ between two runs) and without
    ``attributes`` (the command line carries a file's attributes, the bare call has none)."""
    if isinstance(x, dict):
        return {k: core_fields(v) for k, v in x.items() if k not in ("seconds", "stages", "attributes")}
    if isinstance(x, list):
        return [core_fields(v) for v in x]
    return x


@pytest.mark.parametrize("command", ["fill", "repair", "clean"])
def test_cli_report_is_to_dict(tmp_path, command):
    mesh = tmp_path / "in.ply"
    hf.save_mesh(str(mesh), *holed_sphere())
    done = run_cli(command, mesh, "-o", tmp_path / "out.ply", "--report", tmp_path / "r.json")
    assert done.returncode == 0, done.stderr
    written = json.loads((tmp_path / "r.json").read_text())
    assert written.pop("input") == str(mesh) and written.pop("output") == str(tmp_path / "out.ply")
    loaded = hf.load_mesh(str(mesh))
    call = {"fill": hf.fill_holes, "repair": hf.repair, "clean": hf.clean}[command]
    _, report = call(loaded)
    expected = report.to_dict()
    if command == "clean":
        expected = {"clean": expected}
    assert core_fields(written) == core_fields(expected)

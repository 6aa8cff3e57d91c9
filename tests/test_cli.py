"""The ``holefill`` command: outputs, help, and the one-line refusal of every bad input."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

import holefill_rs as hf
from conftest import grid, run_cli, shared_model_path


@pytest.fixture
def holed_ply(tmp_path):
    path = tmp_path / "holed.ply"
    hf.save_mesh(str(path), *grid(5, removed={(2, 2)}))
    return path


def test_holes_json(holed_ply):
    r = run_cli("holes", holed_ply, "--json")
    assert r.returncode == 0, r.stderr
    data = json.loads(r.stdout)
    assert data["hole_count"] == 2
    assert sorted(h["edge_count"] for h in data["holes"]) == [4, 20]
    assert sum(h["is_outer_border"] for h in data["holes"]) == 1


def test_holes_table(holed_ply):
    r = run_cli("holes", holed_ply)
    assert r.returncode == 0, r.stderr
    assert "2 hole(s)" in r.stdout and "perimeter" in r.stdout


def test_clean_writes_mesh_and_report(holed_ply, tmp_path):
    out, rep = tmp_path / "clean.obj", tmp_path / "clean.json"
    r = run_cli("clean", holed_ply, "-o", out, "--report", rep, "-q")
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    v, f = hf.load_mesh(str(out))
    assert len(f) == 48
    report = json.loads(rep.read_text())
    assert report["clean"]["output_faces"] == 48


@pytest.mark.parametrize("command", [[], ["holes"], ["clean"], ["fill"], ["repair"], ["demo"]])
def test_help(command):
    r = run_cli(*command, "--help")
    assert r.returncode == 0
    assert "usage: holefill" in r.stdout


def _bad_inputs(tmp_path):
    cases = {}
    cases["missing file"] = tmp_path / "missing.obj"
    (tmp_path / "adir.obj").mkdir()
    cases["directory"] = tmp_path / "adir.obj"
    (tmp_path / "mesh.xyz").write_text("v 0 0 0\n")
    cases["unknown extension"] = tmp_path / "mesh.xyz"
    for ext in ("obj", "ply", "stl", "off"):
        (tmp_path / f"empty.{ext}").write_bytes(b"")
        cases[f"empty {ext}"] = tmp_path / f"empty.{ext}"
        (tmp_path / f"noise.{ext}").write_bytes(np.random.default_rng(7).bytes(4096))
        cases[f"random bytes {ext}"] = tmp_path / f"noise.{ext}"
    good = tmp_path / "good.ply"
    hf.save_mesh(str(good), *grid(6))
    data = good.read_bytes()
    (tmp_path / "truncated.ply").write_bytes(data[: len(data) * 2 // 3])
    cases["truncated binary ply"] = tmp_path / "truncated.ply"
    (tmp_path / "range.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    cases["index out of range"] = tmp_path / "range.obj"
    (tmp_path / "nan.obj").write_text("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n")
    cases["nan coordinate"] = tmp_path / "nan.obj"
    (tmp_path / "inf.off").write_text("OFF\n3 1 0\n0 0 0\ninf 0 0\n0 1 0\n3 0 1 2\n")
    cases["infinite coordinate"] = tmp_path / "inf.off"
    (tmp_path / "points.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n")
    cases["points without faces"] = tmp_path / "points.obj"
    return cases


@pytest.mark.parametrize("command", ["holes", "clean", "fill", "repair"])
def test_bad_inputs_fail_in_one_line_without_output(tmp_path, command):
    for what, path in _bad_inputs(tmp_path).items():
        out = tmp_path / f"out-{command}.ply"
        extra = ["-o", out] if command in ("clean", "fill", "repair") else []
        r = run_cli(command, path, *extra)
        assert r.returncode == 2, (what, r.returncode, r.stderr)
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1, (what, r.stderr)
        assert lines[0].startswith("holefill: error: "), (what, lines)
        assert "Traceback" not in r.stderr and r.stdout == "", what
        assert not out.exists(), what
        # the same message as MeshError in Python
        with pytest.raises(hf.MeshError) as info:
            hf.detect_holes(hf.load_mesh(str(path)))
        assert lines[0] == f"holefill: error: {info.value}", what


def test_clean_refuses_bad_output_before_work(holed_ply, tmp_path):
    r = run_cli("clean", holed_ply, "-o", tmp_path / "out.xyz")
    assert r.returncode == 2 and "unknown extension" in r.stderr
    r = run_cli("clean", holed_ply, "-o", tmp_path / "nodir" / "out.ply")
    assert r.returncode == 2 and "does not exist" in r.stderr
    assert not (tmp_path / "nodir").exists()


def test_failed_clean_keeps_existing_output(tmp_path):
    out = tmp_path / "out.ply"
    out.write_bytes(b"precious")
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\n")
    r = run_cli("clean", bad, "-o", out)
    assert r.returncode == 2
    assert out.read_bytes() == b"precious"
    assert sorted(os.listdir(tmp_path)) == ["bad.obj", "out.ply"]


def test_demo_writes_its_outputs(tmp_path):
    r = run_cli("demo", tmp_path / "out")
    assert r.returncode == 0, r.stderr
    for name in ("demo_input.ply", "demo_output.ply", "demo_report.json", "demo_before_after.png"):
        assert (tmp_path / "out" / name).stat().st_size > 0, name
    report = json.loads((tmp_path / "out" / "demo_report.json").read_text())
    assert report["holes"]["hole_count"] == 5
    assert report["fill"]["filled"] == 5
    assert report["output"]["holes_left"] == 0
    v, f = hf.load_mesh(str(tmp_path / "out" / "demo_output.ply"))
    assert len(hf.detect_holes((v, f))) == 0


def test_holes_on_real_scan():
    path = shared_model_path("woody.obj")
    r = run_cli("holes", path, "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["hole_count"] >= 1


def test_fill_writes_closed_mesh_and_report(holed_ply, tmp_path):
    out, rep = tmp_path / "filled.ply", tmp_path / "fill.json"
    r = run_cli("fill", holed_ply, "-o", out, "--report", rep, "--keep-borders")
    assert r.returncode == 0, r.stderr
    report = json.loads(rep.read_text())
    statuses = sorted(h["status"] for h in report["holes"])
    assert statuses == ["excluded", "filled"]
    v, f = hf.load_mesh(str(out))
    left = hf.detect_holes((v, f))
    assert len(left) == 1 and left[0].is_outer_border


def test_fill_closes_the_teapot_and_keep_pierced_leaves_its_handle_end_open(tmp_path):
    out, rep = tmp_path / "teapot.ply", tmp_path / "fill.json"
    r = run_cli("fill", shared_model_path("teapot.obj"), "-o", out, "--report", rep)
    assert r.returncode == 0, r.stderr
    report = json.loads(rep.read_text())
    assert [h["status"] for h in report["holes"]] == ["filled"] * 6
    assert sum(h["crossing"] is not None for h in report["holes"]) == 1
    assert len(hf.detect_holes(hf.load_mesh(str(out)))) == 0
    r = run_cli("fill", shared_model_path("teapot.obj"), "-o", out, "--report", rep, "--keep-pierced", "--strict")
    assert r.returncode == 3, r.stderr
    report = json.loads(rep.read_text())
    assert sorted(h["status"] for h in report["holes"]) == ["filled"] * 5 + ["left_open"]


def test_fill_options_are_checked(holed_ply, tmp_path):
    for bad in (["--method", "magic"], ["--max-hole-edges", "0"], ["--holes", "a,b"], ["--threads", "-2"]):
        r = run_cli("fill", holed_ply, "-o", tmp_path / "x.ply", *bad)
        assert r.returncode == 2, bad
        assert not (tmp_path / "x.ply").exists()


def test_fill_strict_exit_status(tmp_path):
    # a hole selected by --holes that does not exist is reported, not an error; strict mode
    # only fails when a hole is left open, which the clean grid case never does
    path = tmp_path / "g.ply"
    hf.save_mesh(str(path), *grid(4, removed={(1, 1)}))
    r = run_cli("fill", path, "-o", tmp_path / "o.ply", "--strict", "--keep-borders")
    assert r.returncode == 0, r.stderr


def _without_timings(report: dict) -> dict:
    report = {k: v for k, v in report.items() if k not in ("seconds", "input", "output")}
    report["holes"] = [{k: v for k, v in h.items() if k != "seconds"} for h in report["holes"]]
    return report


def test_fill_in_the_core_writes_what_the_python_path_writes(tmp_path):
    # a file without attributes is read, filled and written in the core; the output and the
    # report are those of load_mesh + fill_holes + save_mesh
    path = tmp_path / "g.ply"
    hf.save_mesh(str(path), *grid(8, removed={(1, 1), (2, 5), (5, 3), (6, 6)}))
    out, rep = tmp_path / "o.ply", tmp_path / "o.json"
    r = run_cli("fill", path, "-o", out, "--report", rep, "--keep-borders")
    assert r.returncode == 0, r.stderr
    (v, f, _), report = hf.fill_holes(hf.load_mesh(str(path), attributes=True), keep_borders=True)
    hf.save_mesh(str(tmp_path / "p.ply"), v, f)
    assert out.read_bytes() == (tmp_path / "p.ply").read_bytes()
    expected = report.to_dict()
    assert expected["attributes"] is not None
    assert _without_timings(json.loads(rep.read_text())) == _without_timings(expected)
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def test_fill_carries_the_colours_of_a_file_that_has_them(tmp_path):
    # a file with attributes takes the Python path, read once: the colours come back
    v, f = grid(6, removed={(2, 2)})
    colours = np.tile(np.array([[10, 200, 30]], dtype=np.uint8), (len(v), 1))
    path = tmp_path / "c.ply"
    hf.save_mesh(str(path), v, f, attributes=hf.Attributes(vertex={"color": colours}))
    out = tmp_path / "o.ply"
    r = run_cli("fill", path, "-o", out, "--keep-borders")
    assert r.returncode == 0, r.stderr
    fv, ff, attrs = hf.load_mesh(str(out), attributes=True)
    assert len(ff) > len(f)
    assert np.array_equal(attrs.vertex["color"][: len(v)], colours)
    assert len(attrs.vertex["color"]) == len(fv)

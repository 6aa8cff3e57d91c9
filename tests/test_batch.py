"""`holefill batch` and holefill_rs.batch.run: rows, outputs, failure isolation, resume,
timeout, the Dask path and the HTML page."""

from __future__ import annotations

import csv
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import holefill_rs
from holefill_rs import batch, demo, detect_holes, load_mesh, save_mesh

# Spawned workers import this sitecustomize (via PYTHONPATH): it makes files named crash_*,
# segv_* and slow_* kill their worker, crash it or hang, as a failing file would.
SABOTAGE = '''
import os, time
import holefill_rs.io as _io
_load = _io.load_mesh
def load_mesh(path, *args, **kwargs):
    name = os.path.basename(str(path))
    if name.startswith("crash_"):
        os._exit(7)
    if name.startswith("segv_"):
        import ctypes
        ctypes.string_at(0)
    if name.startswith("slow_"):
        time.sleep(120)
    return _load(path, *args, **kwargs)
_io.load_mesh = load_mesh
'''


def holed_shape(shift: float = 0.0):
    """A small closed blob with two holes cut in."""
    v, f = demo.make_shape(subdivisions=2)
    v = v + shift
    centroids = v[f].mean(axis=1)
    top, side = v[np.argmax(v[:, 2])], v[np.argmax(v[:, 0])]
    keep = (np.linalg.norm(centroids - top, axis=1) > 0.3) & (np.linalg.norm(centroids - side, axis=1) > 0.35)
    return v, f[keep]


@pytest.fixture
def sabotage(tmp_path, monkeypatch):
    site = tmp_path / "site"
    site.mkdir()
    (site / "sitecustomize.py").write_text(SABOTAGE)
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(site), os.environ.get("PYTHONPATH", "")]))


def make_inputs(root: Path, good=("a.ply", "sub/b.obj", "sub/deeper/c.off"), broken=True):
    for i, name in enumerate(good):
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        save_mesh(str(root / name), *holed_shape(shift=0.1 * i))
    if broken:
        (root / "garbage.obj").write_text("this is not an obj file\nf 1 2 x\n")
        (root / "empty.stl").write_bytes(b"")
    return root


def rows_by_name(rows):
    return {Path(r["file"]).name: r for r in rows}


def test_mixed_folder_gives_rows_outputs_for_the_good_and_exit_1(tmp_path, sabotage):
    src = make_inputs(tmp_path / "in")
    save_mesh(str(src / "crash_d.ply"), *holed_shape())
    save_mesh(str(src / "segv_e.ply"), *holed_shape())
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "holefill_rs.cli", "batch", str(src), "-o", str(out),
                           "--workers", "2", "--no-thumbnails"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    rows = rows_by_name(json.loads((out / "batch.json").read_text())["rows"])
    assert set(rows) == {"a.ply", "b.obj", "c.off", "garbage.obj", "empty.stl", "crash_d.ply", "segv_e.ply"}
    for rel in ("a.ply", "sub/b.obj", "sub/deeper/c.off"):
        row = rows[Path(rel).name]
        assert row["status"] == "ok" and row["error"] is None
        assert row["holes_found"] == 2 and row["holes_filled"] == 2 and row["holes_left_open"] == 0
        assert row["faces_after"] > row["faces_before"]
        v, f = load_mesh(str(out / rel))
        assert len(f) == row["faces_after"] and len(detect_holes((v, f))) == 0
        report = json.loads((out / (rel + ".json")).read_text())
        assert report["input_sha256"] == batch.file_sha256(str(src / rel)) and report["op"] == "fill"
    for name in ("garbage.obj", "empty.stl", "crash_d.ply", "segv_e.ply"):
        assert rows[name]["status"] == "failed" and rows[name]["error"]
        assert not (out / name).exists() and not (out / (name + ".json")).exists()
    assert "empty" in rows["empty.stl"]["error"]
    assert "exit status 7" in rows["crash_d.ply"]["error"]
    assert "SIGSEGV" in rows["segv_e.ply"]["error"]
    assert not list(out.rglob("*.tmp"))
    with open(out / "batch.csv", newline="") as fh:
        table = list(csv.DictReader(fh))
    assert [r["file"] for r in table] == sorted(r["file"] for r in table) and len(table) == 7
    assert {r["status"] for r in table} == {"ok", "failed"}


def test_resume_redoes_nothing_and_redoes_a_changed_input(tmp_path):
    src = make_inputs(tmp_path / "in", broken=False)
    out = tmp_path / "out"
    first = batch.run([str(src)], str(out), workers=2, thumbnails=False)
    assert [r["status"] for r in first] == ["ok"] * 3
    outputs = sorted(p for p in out.rglob("*") if p.is_file() and p.suffix != ".html" and not p.name.startswith("batch."))
    stamps = {p: p.stat().st_mtime_ns for p in outputs}
    again = batch.run([str(src)], str(out), workers=2, thumbnails=False, resume=True)
    assert [r["status"] for r in again] == ["skipped"] * 3
    assert [r["faces_after"] for r in again] == [r["faces_after"] for r in first]
    assert {p: p.stat().st_mtime_ns for p in outputs} == stamps
    save_mesh(str(src / "a.ply"), *holed_shape(shift=5.0))
    third = rows_by_name(batch.run([str(src)], str(out), workers=1, thumbnails=False, resume=True))
    assert third["a.ply"]["status"] == "ok"
    assert third["b.obj"]["status"] == third["c.off"]["status"] == "skipped"
    # other options: done again
    fourth = batch.run([str(src)], str(out), workers=1, thumbnails=False, resume=True, fair="none")
    assert [r["status"] for r in fourth] == ["ok"] * 3


def test_resume_redoes_an_output_that_does_not_match_its_report(tmp_path):
    """The batch does not fsync each file (it flushes once at its end): an output cut short
    by a power loss, or changed since, no longer has its report's hash and is done again."""
    src = make_inputs(tmp_path / "in", broken=False)
    out = tmp_path / "out"
    first = rows_by_name(batch.run([str(src)], str(out), workers=1, thumbnails=False))
    report = json.loads((out / "sub" / "b.obj.json").read_text())
    whole = (out / "sub" / "b.obj").read_bytes()
    (out / "sub" / "b.obj").write_bytes(whole[: len(whole) // 2])
    again = rows_by_name(batch.run([str(src)], str(out), workers=1, thumbnails=False, resume=True))
    assert again["b.obj"]["status"] == "ok"
    assert again["a.ply"]["status"] == again["c.off"]["status"] == "skipped"
    assert (out / "sub" / "b.obj").read_bytes() == whole
    assert again["b.obj"]["faces_after"] == first["b.obj"]["faces_after"]
    assert report["output_sha256"] == hashlib.sha256(whole).hexdigest()


def test_timeout_is_a_failed_row_and_the_batch_goes_on(tmp_path, sabotage):
    src = make_inputs(tmp_path / "in", good=("a.ply",), broken=False)
    save_mesh(str(src / "slow_b.ply"), *holed_shape())
    out = tmp_path / "out"
    rows = rows_by_name(batch.run([str(src)], str(out), workers=1, timeout=3, thumbnails=False))
    assert rows["slow_b.ply"]["status"] == "failed" and "timed out after 3 s" in rows["slow_b.ply"]["error"]
    assert rows["a.ply"]["status"] == "ok" and (out / "a.ply").is_file()
    assert not (out / "slow_b.ply").exists() and not list(out.rglob("*.tmp"))


def test_inputs_files_globs_and_bad_names(tmp_path):
    src = make_inputs(tmp_path / "in", broken=False)
    tasks = batch.plan([str(src / "a.ply"), str(src / "sub" / "**" / "*.off")], str(tmp_path / "out"))
    assert sorted(t.rel for t in tasks) == ["a.ply", os.path.join("deeper", "c.off")]
    proc = subprocess.run([sys.executable, "-m", "holefill_rs.cli", "batch", str(tmp_path / "nope.ply"), "-o",
                           str(tmp_path / "out")], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and proc.stderr.startswith("holefill: error: ") and proc.stderr.count("\n") == 1
    (tmp_path / "other").mkdir()
    shutil.copy(src / "a.ply", tmp_path / "other" / "a.ply")
    with pytest.raises(holefill_rs.MeshError, match="would both be written"):
        batch.plan([str(src / "a.ply"), str(tmp_path / "other" / "a.ply")], str(tmp_path / "out"))


def test_repair_and_clean_ops(tmp_path):
    src = make_inputs(tmp_path / "in", good=("a.ply",), broken=False)
    rows = batch.run([str(src)], str(tmp_path / "clean"), op="clean", workers=1, thumbnails=False)
    assert rows[0]["status"] == "ok" and rows[0]["holes_found"] == 2 and rows[0]["holes_left_open"] == 2
    rows = batch.run([str(src)], str(tmp_path / "repair"), op="repair", workers=1, thumbnails=False)
    assert rows[0]["status"] == "ok" and rows[0]["holes_left_open"] == 0 and rows[0]["holes_filled"] >= 2


def test_dask_task_reads_a_shared_path_or_takes_the_bytes(tmp_path):
    src = make_inputs(tmp_path / "in", good=("a.ply",), broken=False)
    path = str(src / "a.ply")
    sha = batch.file_sha256(path)
    shared = batch.dask_task(path, sha, None, "fill", {}, False)
    assert shared["via"] == "path"
    assert batch.dask_task(str(tmp_path / "elsewhere.ply"), sha, None, "fill", {}, False) == {"need_bytes": True}
    sent = batch.dask_task(str(tmp_path / "elsewhere.ply"), sha, Path(path).read_bytes(), "fill", {}, False)
    assert sent["via"] == "bytes" and sent["mesh_bytes"] == shared["mesh_bytes"]


def test_dask_local_cluster_gives_the_local_pools_outputs_byte_for_byte(tmp_path):
    distributed = pytest.importorskip("dask.distributed", reason="the Dask extra (pip install 'holefill[dask]')")
    src = make_inputs(tmp_path / "in")
    local = batch.run([str(src)], str(tmp_path / "local"), workers=2, thumbnails=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        remote = batch.run([str(src)], str(tmp_path / "dask"), client=client, thumbnails=False)
    assert [(Path(r["file"]).name, r["status"]) for r in remote] == [(Path(r["file"]).name, r["status"]) for r in local]
    assert all(r["input_via"] == "path" for r in remote)
    assert [r["error"] for r in remote] == [r["error"] for r in local]
    for rel in ("a.ply", "sub/b.obj", "sub/deeper/c.off"):
        assert (tmp_path / "dask" / rel).read_bytes() == (tmp_path / "local" / rel).read_bytes()
    assert not (tmp_path / "dask" / "garbage.obj").exists()


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        if shutil.which(name):
            return shutil.which(name)
    pytest.skip("headless Chromium not installed (Debian package 'chromium'; `make test` installs it)")


def test_html_page_loads_in_chromium_with_a_row_and_a_thumbnail_per_file(tmp_path):
    pytest.importorskip("matplotlib", reason="thumbnails need matplotlib")
    browser = _chromium()
    src = make_inputs(tmp_path / "in", good=("a.ply", "sub/b.obj"))
    out = tmp_path / "out"
    rows = batch.run([str(src)], str(out), workers=2)
    page = (out / "index.html").read_text()
    assert "http://" not in page and "https://" not in page
    proc = subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", "--virtual-time-budget=5000",
                           "--dump-dom", (out / "index.html").as_uri()], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    dom = proc.stdout
    body = re.search(r"<tbody>(.*)</tbody>", dom, re.S).group(1)
    assert body.count("<tr") == len(rows) == 4
    ok = sum(r["status"] == "ok" for r in rows)
    assert ok == 2
    assert re.search(r'data-images-loaded="(\d+)"', dom).group(1) == str(ok)
    assert re.search(r'data-images-broken="(\d+)"', dom).group(1) == "0"


def test_ctrl_c_keeps_the_finished_files_and_leaves_no_partial_one(tmp_path, sabotage):
    import signal
    import time

    src = make_inputs(tmp_path / "in", good=("a.ply", "b.ply"), broken=False)
    v, f = demo.make_shape(subdivisions=1)
    save_mesh(str(src / "slow_c.ply"), v, f[:-3])  # the smallest file, so the last one taken
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "holefill_rs.cli", "batch", str(src), "-o", str(out),
                             "--workers", "1", "--no-thumbnails"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    deadline = time.monotonic() + 120
    while not ((out / "a.ply.json").exists() and (out / "b.ply.json").exists()) and time.monotonic() < deadline:
        time.sleep(0.1)
    time.sleep(0.5)  # the worker is now inside the slow file
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "interrupted" in stderr and "Traceback" not in stderr
    rows = rows_by_name(json.loads((out / "batch.json").read_text())["rows"])
    assert rows["a.ply"]["status"] == rows["b.ply"]["status"] == "ok"
    assert rows["slow_c.ply"]["status"] == "failed" and "interrupted" in rows["slow_c.ply"]["error"]
    assert load_mesh(str(out / "a.ply"))[1].shape[0] == rows["a.ply"]["faces_after"]
    assert not (out / "slow_c.ply").exists() and not list(out.rglob("*.tmp"))


def test_batch_keeps_vertex_colours(tmp_path):
    """A coloured PLY through ``batch`` (fill and repair): the original vertices keep their
    colours bit for bit, the new ones get colours too."""
    from holefill_rs import Attributes

    v, f = holed_shape()
    used = np.unique(f)
    v, f = v[used], np.searchsorted(used, f)
    colours = np.c_[np.linspace(0, 255, len(v)).astype(np.uint8), np.full((len(v), 2), 90, np.uint8)]
    src = tmp_path / "in"
    src.mkdir()
    save_mesh(src / "col.ply", v, f, attributes=Attributes(vertex={"color": colours}))
    for op in ("fill", "repair"):
        rows = batch.run([str(src)], str(tmp_path / op), op=op, workers=1, thumbnails=False)
        assert rows[0]["status"] == "ok", rows
        out_v, out_f, attrs = load_mesh(tmp_path / op / "col.ply", attributes=True)
        assert len(out_v) > len(v) and len(attrs.vertex["color"]) == len(out_v)
        assert attrs.vertex["color"].dtype == np.uint8
        if op == "fill":  # the fill keeps the original vertices first and in order
            assert np.array_equal(attrs.vertex["color"][: len(v)], colours)

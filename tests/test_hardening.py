"""Hardening: no panic reaches Python as anything but MeshError, and Ctrl-C stops a long
fill."""

from __future__ import annotations

import inspect
import signal
import subprocess
import sys
import time

import pytest

import holefill_rs as hf
from holefill_rs import MeshError, _core
from conftest import grid, run_cli


@pytest.mark.parametrize("where", ["run", "outside"])
def test_a_panic_arrives_as_mesh_error(where):
    with pytest.raises(MeshError, match=r"^internal error in holefill \(please report\): a panic .* on purpose"):
        _core._panic_for_test(where)
    # the module still works after a panic
    open_tetrahedron = ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 2, 1], [0, 1, 3], [1, 2, 3]])
    (v, f), report = hf.fill_holes(open_tetrahedron)
    assert report.filled == 1 and len(f) == 4


def test_every_exported_function_is_guarded():
    functions = [name for name in dir(_core) if not name.startswith("__") and callable(getattr(_core, name))]
    assert "fill_holes" in functions and "read_mesh" in functions
    for name in functions:
        function = getattr(_core, name)
        assert type(function).__name__ == "Guarded", name
        assert function.__name__ == name
    assert "vertices" in inspect.signature(_core.fill_holes).parameters
    assert "Fills holes" in _core.fill_holes.__doc__


# a grid with many small square holes: one fill of it takes many seconds on one thread
LONG_FILL = """
import sys, time
import numpy as np
import holefill_rs as hf
n = {n}
ii, jj = np.meshgrid(np.arange(n + 1), np.arange(n + 1))
vertices = np.c_[ii.ravel(), jj.ravel(), np.zeros(ii.size)].astype(np.float64)
faces = []
for j in range(n):
    for i in range(n):
        if i % 4 == 2 and j % 4 == 2:
            continue
        a, b, c, d = j * (n + 1) + i, j * (n + 1) + i + 1, (j + 1) * (n + 1) + i + 1, (j + 1) * (n + 1) + i
        faces += [[a, b, c], [a, c, d]]
faces = np.array(faces)
print("ready", flush=True)
started = time.monotonic()
try:
    hf.fill_holes((vertices, faces), threads=1, fair="{fair}")
    print("finished", time.monotonic() - started, flush=True)
except KeyboardInterrupt:
    print("interrupted", time.monotonic() - started, flush=True)
"""


def test_ctrl_c_interrupts_a_long_fill():
    child = subprocess.Popen([sys.executable, "-c", LONG_FILL.format(n=400, fair="auto")],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "ready"
        time.sleep(1.0)
        child.send_signal(signal.SIGINT)
        sent = time.monotonic()
        out, err = child.communicate(timeout=60)
        stopped_after = time.monotonic() - sent
    finally:
        child.kill()
    assert child.returncode == 0, err
    assert out.startswith("interrupted"), (out, err)
    assert stopped_after < 2.0, stopped_after


def test_max_memory_refuses_a_file_above_it_in_one_line(tmp_path):
    v, f = grid(30, removed={(4, 4)})
    path, out = tmp_path / "grid.ply", tmp_path / "out.ply"
    hf.save_mesh(path, v, f)
    done = run_cli("fill", path, "-o", out, "--max-memory", "64K")
    assert done.returncode == 2, done.stderr
    assert done.stderr.startswith("holefill: error: cannot read") and done.stderr.count("\n") == 1, done.stderr
    assert "above the memory limit of 64.0 KiB" in done.stderr
    assert not out.exists()
    assert run_cli("fill", path, "-o", out, "--max-memory", "1G").returncode == 0
    assert out.exists()
    done = run_cli("fill", path, "-o", out, "--max-memory", "lots")
    assert done.returncode == 2 and "expected a size" in done.stderr


def test_a_hostile_header_fails_fast_through_python(tmp_path):
    path = tmp_path / "trillion.ply"
    path.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty float x\n"
                     b"property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                     b"end_header\n" + bytes(12))
    with pytest.raises(MeshError, match=r"expected 1000000000000 vertices, got 1\)$"):
        hf.load_mesh(path)

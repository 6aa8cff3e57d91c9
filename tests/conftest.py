"""Shared fixtures of the Python tests."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

# the helper module of the io tests gets pytest's assertion messages too
pytest.register_assert_rewrite("mesh_files")

SHARED_MODELS = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "models"


def shared_model_path(name: str) -> Path:
    """Path of a shared test model; skips the test when the shared folder is absent."""
    path = SHARED_MODELS / name
    if not path.is_file():
        pytest.skip(f"shared model {name} not found at {SHARED_MODELS} (tests on real models need ../shared)")
    return path


def grid(n: int, removed=()):
    """An ``n × n`` grid of unit cells at z = 0 as ``(vertices, faces)``, minus the cells in
    ``removed`` (pairs ``(i, j)``)."""
    ii, jj = np.meshgrid(np.arange(n + 1), np.arange(n + 1))
    vertices = np.c_[ii.ravel(), jj.ravel(), np.zeros(ii.size)].astype(np.float64)
    faces = []
    for j in range(n):
        for i in range(n):
            if (i, j) in removed:
                continue
            a, b, c, d = j * (n + 1) + i, j * (n + 1) + i + 1, (j + 1) * (n + 1) + i + 1, (j + 1) * (n + 1) + i
            faces += [[a, b, c], [a, c, d]]
    return vertices, np.array(faces, dtype=np.int64)


def run_cli(*args, cwd=None):
    """Runs ``holefill ARGS`` in a subprocess; returns the CompletedProcess."""
    return subprocess.run([sys.executable, "-m", "holefill_rs.cli", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, timeout=300)

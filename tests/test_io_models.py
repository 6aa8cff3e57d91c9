"""Tests of holefill_rs.io on the shared real models: the face counts of their README, UV
seams kept, agreement with trimesh."""

from __future__ import annotations

import re

import numpy as np
import pytest

from conftest import SHARED_MODELS as MODELS
from holefill_rs.io import load_mesh


def readme_face_counts():
    if not MODELS.is_dir():
        pytest.skip(f"shared models not found at {MODELS}")
    table = {}
    for line in (MODELS / "README.md").read_text().splitlines():
        match = re.match(r"\|\s*([\w.-]+\.obj)\s*\|\s*([\d,]+)\s*\|", line)
        if match:
            table[match.group(1)] = int(match.group(2).replace(",", ""))
    return table


def model_names():
    if not MODELS.is_dir():
        return ["<missing>"]
    return sorted(p.name for p in MODELS.glob("*.obj")) or ["<missing>"]


@pytest.mark.parametrize("name", model_names())
def test_real_models(name):
    table = readme_face_counts()
    path = MODELS / name
    if not path.is_file():
        pytest.skip(f"shared models not found at {MODELS}")
    assert name in table, f"{name} is not in the README table"
    vertices, faces = load_mesh(path)
    assert faces.shape == (table[name], 3)
    # vertices exactly as in the file: count and values of the 'v' lines, not welded
    rows = [ln.split()[1:4] for ln in path.read_text().splitlines() if ln.startswith("v ")]
    assert vertices.shape == (len(rows), 3)
    assert np.array_equal(vertices, np.array(rows, dtype=np.float64))
    assert vertices.flags["C_CONTIGUOUS"] and faces.flags["C_CONTIGUOUS"]
    assert faces.min() >= 0 and faces.max() < len(vertices)


def test_readme_table_matches_known_counts():
    table = readme_face_counts()
    assert table.get("spot.obj") == 5856
    assert table.get("suzanne.obj") == 968  # 32 triangles + 468 quads in the file
    assert set(table) == {p.name for p in MODELS.glob("*.obj")}  # every model is in the table


def test_spot_keeps_its_uv_seam_vertices():
    if not (MODELS / "spot.obj").is_file():
        pytest.skip(f"shared models not found at {MODELS}")
    vertices, faces = load_mesh(MODELS / "spot.obj")
    # trimesh's default OBJ loader splits these along UV seams into 3,225 vertices
    assert vertices.shape == (2930, 3) and faces.shape == (5856, 3)


def canonical_triangles(corners: np.ndarray) -> np.ndarray:
    """Triangles ``(m, 3, 3)`` as corner positions, each rotated (winding kept) to start at its
    lexicographically smallest corner, sorted: equal for the same triangles in any order."""
    keys = np.lexsort(corners.transpose(2, 0, 1)[::-1].reshape(3, -1)).argsort().reshape(-1, 3)
    first = keys.argmin(axis=1)
    rolled = corners[np.arange(len(corners))[:, None], (first[:, None] + np.arange(3)) % 3]
    flat = rolled.reshape(len(rolled), -1)
    return flat[np.lexsort(flat.T[::-1])]


def test_readme_models_agree_with_trimesh():
    """The Rust readers give the same triangles as trimesh's OBJ loader on every shared model
    (compared as corner positions: trimesh splits vertices along UV seams)."""
    trimesh = pytest.importorskip("trimesh")
    names = [n for n in model_names() if n != "<missing>"]
    if not names:
        pytest.skip(f"shared models not found at {MODELS}")
    for name in names:
        vertices, faces = load_mesh(MODELS / name)
        theirs = trimesh.load(MODELS / name, process=False, force="mesh")
        ours = canonical_triangles(vertices[faces])
        reference = canonical_triangles(np.asarray(theirs.vertices)[np.asarray(theirs.faces)])
        assert np.array_equal(ours, reference), name

"""Tests of holefill_rs.io with per-vertex and per-face attributes: round trips in PLY, OBJ
and OFF, attributes that do not fit refused, hostile headers, texture coordinates per corner."""

from __future__ import annotations

import os

import numpy as np
import pytest

from conftest import SHARED_MODELS as MODELS
from holefill_rs.errors import MeshError
from holefill_rs.io import load_mesh, save_mesh
from mesh_files import TRIANGLE_OFF, XYZ_FLOAT, assert_one_line_error, icosahedron, ply_header, write


def attributed_icosahedron():
    """The icosahedron with every attribute kind, in the types scanners write."""
    from holefill_rs.attributes import Attributes

    v, f = icosahedron()
    rng = np.random.default_rng(3)
    attributes = Attributes(
        vertex={
            "color": rng.integers(0, 256, (12, 4)).astype(np.uint8),
            "normal": (v - v.mean(0)).astype(np.float32),
            "uv": rng.random((12, 2)),
            "quality": rng.random(12).astype(np.float32),
            "confidence": rng.integers(-300, 300, 12).astype(np.int16),
            "intensity": rng.integers(0, 60000, 12).astype(np.uint16),
        },
        face={"color": rng.integers(0, 256, (20, 3)).astype(np.uint8), "segment": np.arange(20, dtype=np.int32)},
        texcoords=rng.random((30, 2)),
        face_texcoords=rng.integers(0, 30, (20, 3)),
        source_names={"uv": ("texture_u", "texture_v"), "face:color": ("red", "green", "blue")},
    )
    return v, f, attributes


@pytest.mark.parametrize("ascii", [False, True])
def test_ply_attributes_round_trip_with_types_and_names(tmp_path, ascii):
    v, f, attributes = attributed_icosahedron()
    path = tmp_path / "rich.ply"
    save_mesh(path, v, f, attributes, ascii=ascii)
    header = path.read_bytes()[:1200]
    for line in (b"property uchar red", b"property uchar alpha", b"property float nx", b"property double texture_u",
                 b"property short confidence", b"property ushort intensity", b"property int segment"):
        assert line in header, line
    v2, f2, back = load_mesh(path, attributes=True)
    assert np.array_equal(v2, v) and np.array_equal(f2, f)
    assert set(back.vertex) == set(attributes.vertex) and set(back.face) == set(attributes.face)
    for table, original in ((back.vertex, attributes.vertex), (back.face, attributes.face)):
        for key, values in original.items():
            assert table[key].dtype == values.dtype, key
            assert np.array_equal(table[key], values), key
    assert back.source_names["uv"] == ("texture_u", "texture_v")
    corners = attributes.texcoords[attributes.face_texcoords]
    assert np.array_equal(back.texcoords[back.face_texcoords], corners)


def test_obj_attributes_round_trip(tmp_path):
    v, f, attributes = attributed_icosahedron()
    attributes.vertex["color"] = attributes.vertex["color"][:, :3] / 255.0
    path = tmp_path / "rich.obj"
    save_mesh(path, v, f, attributes)
    v2, f2, back = load_mesh(path, attributes=True)
    assert np.array_equal(v2, v) and np.array_equal(f2, f)
    assert np.array_equal(back.vertex["color"], attributes.vertex["color"])  # float colours, bit for bit
    assert np.array_equal(back.vertex["normal"], attributes.vertex["normal"].astype(np.float64))
    assert np.array_equal(back.texcoords, attributes.texcoords)
    assert np.array_equal(back.face_texcoords, attributes.face_texcoords)
    assert back.face == {}  # OBJ has no face properties


def test_obj_colour_normal_and_texcoord_lines(tmp_path):
    text = (
        "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 1 1 0 0 0 1\nv 0 1 0 0.5 0.5 0.5\n"
        "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\nvn 0 0 -1\n"
        "f 1/1/1 2/2/1 3/3/1 4/1/2\n"
    )
    v, f, back = load_mesh(write(tmp_path / "c.obj", text), attributes=True)
    assert f.tolist() == [[0, 1, 2], [0, 2, 3]]
    assert back.vertex["color"].tolist() == [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0.5, 0.5, 0.5]]
    assert back.vertex["normal"].tolist() == [[0, 0, 1], [0, 0, 1], [0, 0, 1], [0, 0, -1]]
    assert back.face_texcoords.tolist() == [[0, 1, 2], [0, 2, 0]]
    assert back.texcoords.tolist() == [[0, 0], [1, 0], [1, 1]]


def test_off_colours_round_trip(tmp_path):
    v, f, attributes = attributed_icosahedron()
    keep = {k: attributes.vertex[k] for k in ("color", "normal")}
    attributes.vertex = keep
    path = tmp_path / "rich.off"
    save_mesh(path, v, f, attributes)
    assert path.read_bytes().startswith(b"CNOFF\n")
    _, _, back = load_mesh(path, attributes=True)
    assert back.vertex["color"].dtype == np.uint8
    assert np.array_equal(back.vertex["color"], keep["color"])
    assert np.array_equal(back.vertex["normal"], keep["normal"].astype(np.float64))


def test_ply_polygon_face_colours_follow_their_triangles(tmp_path):
    header = ply_header("ascii", [("vertex", 5, XYZ_FLOAT + ["uchar red", "uchar green", "uchar blue"]),
                                  ("face", 2, ["list uchar int vertex_indices", "uchar red", "uchar green",
                                               "uchar blue", "float quality"])])  # fmt: skip
    body = b"0 0 0 1 2 3\n1 0 0 4 5 6\n1 1 0 7 8 9\n0 1 0 10 11 12\n2 2 0 13 14 15\n"
    body += b"4 0 1 2 3 200 100 50 0.25\n3 1 4 2 9 8 7 -1.5\n"
    v, f, back = load_mesh(write(tmp_path / "poly.ply", header + body), attributes=True)
    assert f.tolist() == [[0, 1, 2], [0, 2, 3], [1, 4, 2]]
    assert back.vertex["color"].dtype == np.uint8 and back.vertex["color"][4].tolist() == [13, 14, 15]
    assert back.face["color"].tolist() == [[200, 100, 50], [200, 100, 50], [9, 8, 7]]
    assert back.face["quality"].dtype == np.float32 and back.face["quality"].tolist() == [0.25, 0.25, -1.5]


def test_load_without_attributes_keeps_the_pair(tmp_path):
    v, f, attributes = attributed_icosahedron()
    save_mesh(tmp_path / "a.ply", v, f, attributes)
    result = load_mesh(tmp_path / "a.ply")
    assert isinstance(result, tuple) and len(result) == 2
    _, _, empty = load_mesh(write(tmp_path / "plain.off", TRIANGLE_OFF + "3 0 1 2\n"), attributes=True)
    assert empty.is_empty()


def test_save_refuses_attributes_that_do_not_fit(tmp_path):
    from holefill_rs.attributes import Attributes

    v, f = icosahedron()
    cases = {
        "rows": (Attributes(vertex={"q": np.zeros(5)}), "has 5 rows"),
        "dtype": (Attributes(vertex={"q": np.array(["a"] * 12)}), "no mesh format stores"),
        "range": (Attributes(vertex={"q": np.full(12, 2**40)}), "32-bit"),
    }
    for name, (attributes, expected) in cases.items():
        path = tmp_path / f"{name}.ply"
        with pytest.raises(MeshError) as excinfo:
            save_mesh(path, v, f, attributes)
        assert expected in assert_one_line_error(excinfo, path), name
    assert os.listdir(tmp_path) == []


def test_hostile_header_fails_fast(tmp_path):
    header = b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\n"
    header += b"property float x\nproperty float y\nproperty float z\nend_header\n"
    path = write(tmp_path / "hostile.ply", header + bytes(120))
    with pytest.raises(MeshError) as excinfo:
        load_mesh(path)
    assert "expected 1000000000000 vertices, got 10" in assert_one_line_error(excinfo, path)


def test_spot_texture_coordinates_per_corner():
    if not (MODELS / "spot.obj").is_file():
        pytest.skip(f"shared models not found at {MODELS}")
    vertices, faces, attributes = load_mesh(MODELS / "spot.obj", attributes=True)
    assert attributes.texcoords.shape == (3225, 2) and attributes.face_texcoords.shape == (5856, 3)
    rows = [ln.split()[1:3] for ln in (MODELS / "spot.obj").read_text().splitlines() if ln.startswith("vt ")]
    assert np.array_equal(attributes.texcoords, np.array(rows, dtype=np.float64))

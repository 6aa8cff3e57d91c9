"""Tests of holefill_rs.io: load_mesh / save_mesh round trips, and what each reader accepts
in OBJ, PLY and OFF files."""

from __future__ import annotations

import os
import struct

import numpy as np
import pytest

from holefill_rs.io import SUPPORTED_EXTENSIONS, load_mesh, save_mesh
from mesh_files import GRID, GRID_TRIANGLES, STRIP_A, STRIP_B, ascii_ply, binary_ply, icosahedron, ply_header, write


def signed_volume(v, f):
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def assert_grid_faces(vertices, faces):
    assert np.array_equal(vertices, np.array(GRID))
    assert [tuple(t) for t in faces.tolist()] == GRID_TRIANGLES
    # consistent winding: every triangle is counter-clockwise seen from +z
    a, b, c = vertices[faces[:, 0]], vertices[faces[:, 1]], vertices[faces[:, 2]]
    normals = np.cross(b - a, c - a)
    assert np.all(normals[:, 2] > 0)


# --------------------------------------------------------------------------- round trips


ROUND_TRIPS = [
    ("mesh.obj", {}),
    ("mesh.ply", {}),
    ("mesh.ply", {"ascii": True}),
    ("mesh.off", {}),
    ("MESH.PLY", {}),
    ("Mesh.Obj", {}),
]


@pytest.mark.parametrize("name, options", ROUND_TRIPS)
def test_round_trip_exact(tmp_path, name, options):
    v, f = icosahedron()
    path = tmp_path / name
    save_mesh(path, v, f, **options)
    v2, f2 = load_mesh(path)
    assert v2.dtype == np.float64 and f2.dtype == np.int64
    assert v2.flags["C_CONTIGUOUS"] and f2.flags["C_CONTIGUOUS"]
    assert np.array_equal(v2, v)  # bit for bit, no float32 or short decimal detour
    assert np.array_equal(f2, f)
    assert sorted(os.listdir(tmp_path)) == [name]  # no temporary left behind


def test_ply_encodings_on_disk(tmp_path):
    v, f = icosahedron()
    save_mesh(tmp_path / "b.ply", v, f)
    save_mesh(tmp_path / "a.ply", v, f, ascii=True)
    binary = (tmp_path / "b.ply").read_bytes()
    text = (tmp_path / "a.ply").read_bytes()
    assert b"format binary_little_endian 1.0" in binary[:200]
    assert b"format ascii 1.0" in text[:200]
    header_end = binary.index(b"end_header\n") + len(b"end_header\n")
    assert len(binary) - header_end == 12 * 3 * 8 + 20 * (1 + 3 * 4)  # double xyz, int lists


@pytest.mark.parametrize("ascii", [False, True])
def test_round_trip_stl(tmp_path, ascii):
    v, f = icosahedron()
    path = tmp_path / "mesh.stl"
    save_mesh(path, v, f, ascii=ascii)
    data = path.read_bytes()
    if ascii:
        assert data.lstrip().lower().startswith(b"solid")
    else:
        assert len(data) == 84 + 50 * len(f)
    v2, f2 = load_mesh(path)
    # STL is a triangle soup; identical corners are merged again -> 12 vertices
    assert v2.shape == (12, 3) and f2.shape == (20, 3)
    assert v2.dtype == np.float64 and f2.dtype == np.int64
    tolerance = 1e-3 if not ascii else 1e-9  # binary STL stores float32 (values ~1.2e4)
    # same triangles, same corner order (winding), same face order
    assert np.allclose(v2[f2], v[f], rtol=0, atol=tolerance)
    # and as point sets
    assert np.allclose(np.sort(v2, axis=0), np.sort(v, axis=0), rtol=0, atol=tolerance)
    assert signed_volume(v2 - v2.mean(0), f2) > 0


def test_stl_merges_only_exactly_identical_positions(tmp_path):
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0, 0, 1e-30]], dtype=float)
    f = np.array([[0, 1, 2], [2, 1, 3], [4, 1, 2]])
    path = tmp_path / "soup.stl"
    save_mesh(path, v, f, ascii=True)
    v2, f2 = load_mesh(path)
    # 9 corners, 5 distinct positions (1e-30 is not 0), numbered by first appearance
    assert v2.tolist() == v.tolist()
    assert f2.tolist() == f.tolist()


def test_save_accepts_trimesh(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    v, f = icosahedron()
    mesh = trimesh.Trimesh(v, f, process=False)
    save_mesh(tmp_path / "t.off", mesh)
    v2, f2 = load_mesh(tmp_path / "t.off")
    assert np.array_equal(v2, v) and np.array_equal(f2, f)


def test_supported_extensions():
    assert isinstance(SUPPORTED_EXTENSIONS, tuple)
    assert set(SUPPORTED_EXTENSIONS) == {".obj", ".ply", ".stl", ".off"}


# --------------------------------------------------------------------------------- OBJ


OBJ_POLYGONS = """\
# square, pentagon, triangle in z=0
mtllib nothing.mtl
o thing
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 2 0 0
v 3 0 0
v 3 1 0
v 2.5 2 0
v 2 1 0
vt 0 0
vt 1 0
vt 1 1
vn 0 0 1
g square
usemtl red
f 1/1/1 2/2/1 3/3/1 4/1/1
g pentagon
s off
f 5//1 6//1 7//1 8//1 9//1
v 5 5 5
f -1 -4 -3
f 1/2 3/2 4/2  # a comment
l 1 2
"""


def test_obj_polygons_and_index_forms(tmp_path):
    v, f = load_mesh(write(tmp_path / "poly.obj", OBJ_POLYGONS))
    assert v.shape == (10, 3)
    assert v[7].tolist() == [2.5, 2.0, 0.0] and v[9].tolist() == [5.0, 5.0, 5.0]
    assert f.tolist() == [
        [0, 1, 2], [0, 2, 3],  # quad: fan around its first corner
        [4, 5, 6], [4, 6, 7], [4, 7, 8],  # pentagon
        [9, 6, 7],  # negative indices, relative to the 10 vertices defined so far
        [0, 2, 3],  # a/b form with a trailing comment
    ]  # fmt: skip
    # the polygons keep their counter-clockwise winding
    a, b, c = v[f[:6, 0]], v[f[:5, 1]], v[f[:5, 2]]
    assert np.all(np.cross(b - a[:5], c - a[:5])[:, 2] > 0)


def test_obj_relative_indices_use_vertices_defined_so_far(tmp_path):
    text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 1 1 0\nf -3 -1 -2\nf -1/-1/-1 -2//-2 -3\n"
    v, f = load_mesh(write(tmp_path / "rel.obj", text))
    assert f.tolist() == [[0, 1, 2], [1, 3, 2], [3, 2, 1]]


def test_obj_vertices_kept_exactly_as_in_file(tmp_path):
    # duplicated positions (a UV seam), an unreferenced vertex, odd spacing, CRLF, w/colours
    text = (
        "v 0.1 0.2 0.3\r\n"
        "v  1e-300   -0.0\t7\r\n"
        "v 0.1 0.2 0.3 1.0\r\n"
        "v 9 9 9 0.5 0.5 0.5\r\n"
        "vt 0 0\r\nvt 1 1\r\n"
        "f 1/1 2/2 3/1\r\n"
    )
    v, f = load_mesh(write(tmp_path / "seam.obj", text))
    assert v.tolist() == [[0.1, 0.2, 0.3], [1e-300, -0.0, 7.0], [0.1, 0.2, 0.3], [9, 9, 9]]
    assert np.signbit(v[1, 1])
    assert f.tolist() == [[0, 1, 2]]


def test_obj_line_continuation(tmp_path):
    v, f = load_mesh(write(tmp_path / "cont.obj", "v 0 0 0\nv 1 0 0\nv 0 1 \\\n 0\nf 1 2 \\\n3\n"))
    assert v.shape == (3, 3) and f.tolist() == [[0, 1, 2]]


# --------------------------------------------------------------------------------- PLY


@pytest.mark.parametrize("encoding", ["ascii", "<", ">"])
def test_ply_tristrips_with_restart(tmp_path, encoding):
    strips = [STRIP_A + [-1] + STRIP_B]
    data = ascii_ply(GRID, strip_lists=strips) if encoding == "ascii" else binary_ply(
        encoding, GRID, strip_lists=strips
    )
    v, f = load_mesh(write(tmp_path / "strips.ply", data))
    assert_grid_faces(v, f)


@pytest.mark.parametrize("encoding", ["ascii", "<", ">"])
def test_ply_tristrips_stitched_with_degenerates(tmp_path, encoding):
    # one strip over both rows, joined by repeating 3 and 8: the four stitching
    # triangles are degenerate and dropped, the parity of the rest is unchanged
    strips = [STRIP_A + [3, 8] + STRIP_B]
    data = ascii_ply(GRID, strip_lists=strips) if encoding == "ascii" else binary_ply(
        encoding, GRID, strip_lists=strips
    )
    v, f = load_mesh(write(tmp_path / "stitched.ply", data))
    assert_grid_faces(v, f)


def test_ply_tristrips_several_records_and_faces(tmp_path):
    # two strip records (each starts with even parity) plus a face element
    data = binary_ply("<", GRID, face_lists=[[0, 1, 5]], strip_lists=[STRIP_A, STRIP_B])
    v, f = load_mesh(write(tmp_path / "both.ply", data))
    assert f.tolist()[0] == [0, 1, 5]
    assert_grid_faces(v, f[1:])


@pytest.mark.parametrize("encoding", ["ascii", "<", ">"])
def test_ply_quads_and_mixed_polygons(tmp_path, encoding):
    # mixed lengths force the record-by-record path; order of faces must be kept
    faces = [[0, 1, 5, 4], [1, 2, 6], [2, 3, 7, 6, 5]]
    data = ascii_ply(GRID, face_lists=faces) if encoding == "ascii" else binary_ply(
        encoding, GRID, face_lists=faces
    )
    v, f = load_mesh(write(tmp_path / "quads.ply", data))
    assert f.tolist() == [[0, 1, 5], [0, 5, 4], [1, 2, 6], [2, 3, 7], [2, 7, 6], [2, 6, 5]]


@pytest.mark.parametrize("encoding", ["ascii", "<", ">"])
def test_ply_all_quads(tmp_path, encoding):
    faces = [[0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6]]
    data = ascii_ply(GRID, face_lists=faces) if encoding == "ascii" else binary_ply(
        encoding, GRID, face_lists=faces
    )
    v, f = load_mesh(write(tmp_path / "allquads.ply", data))
    assert f.tolist() == [[0, 1, 5], [0, 5, 4], [1, 2, 6], [1, 6, 5], [2, 3, 7], [2, 7, 6]]


def test_ply_extra_properties_and_elements(tmp_path):
    # double coordinates between other vertex properties, a face flag after the list,
    # an unrelated element with lists before the faces, uint indices, big endian
    vertex_props = ["uchar red", "double x", "float nx", "double y", "double z", "ushort k"]
    face_props = ["int tag", "list uchar uint vertex_indices", "uchar flags"]
    header = ply_header(
        "binary_big_endian",
        [("vertex", 3, vertex_props), ("note", 2, ["list uchar char text"]),
         ("face", 2, face_props)],
    )  # fmt: skip
    pts = [(0.5, 1.25, -3.0), (1.0, 0.0, 0.0), (0.0, 1.0, 1e100)]
    body = b"".join(struct.pack(">Bdfddh", 7, x, 0.0, y, z, 1) for x, y, z in pts)
    body += struct.pack(">B2b", 2, 65, 66) + struct.pack(">B0b", 0)
    body += struct.pack(">iB3IB", 9, 3, 0, 1, 2, 1) + struct.pack(">iB3IB", 9, 3, 2, 1, 0, 1)
    v, f = load_mesh(write(tmp_path / "extra.ply", header + body))
    assert v.tolist() == [list(p) for p in pts]
    assert f.tolist() == [[0, 1, 2], [2, 1, 0]]


def test_ply_vertex_order_kept(tmp_path):
    # duplicated and unreferenced vertices stay, in file order
    pts = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 0), (5, 5, 5)]
    v, f = load_mesh(write(tmp_path / "dup.ply", binary_ply("<", pts, face_lists=[[3, 1, 2]])))
    assert v.tolist() == [list(map(float, p)) for p in pts]
    assert f.tolist() == [[3, 1, 2]]


# --------------------------------------------------------------------------------- OFF


def test_off_polygons_comments_and_colours(tmp_path):
    text = (
        "OFF # header\n# a comment line\n\n6 2 0\n"
        "0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 0 0\n2 1 0 \n"
        "4 0 1 2 3\n"
        "4 1 4 5 2 255 0 0\n"
    )
    v, f = load_mesh(write(tmp_path / "quads.off", text))
    assert v.shape == (6, 3)
    assert f.tolist() == [[0, 1, 2], [0, 2, 3], [1, 4, 5], [1, 5, 2]]


def test_off_counts_on_header_line_and_coff(tmp_path):
    v, f = load_mesh(write(tmp_path / "a.off", "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"))
    assert f.tolist() == [[0, 1, 2]]
    text = "COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n3 2 1 0\n"
    v, f = load_mesh(write(tmp_path / "c.off", text))
    assert v.tolist() == [[0, 0, 0], [1, 0, 0], [0, 1, 0]] and f.tolist() == [[2, 1, 0]]

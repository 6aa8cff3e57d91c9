"""Tests of holefill_rs.io: load_mesh / save_mesh for OBJ, PLY, STL and OFF."""

from __future__ import annotations

import os
import re
import struct
from pathlib import Path

import numpy as np
import pytest

from holefill_rs.errors import MeshError
from holefill_rs.io import SUPPORTED_EXTENSIONS, load_mesh, save_mesh

MODELS = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "models"


# ----------------------------------------------------------------------------- helpers


def icosahedron():
    """A closed, consistently outward-oriented icosahedron with awkward float values."""
    t = (1.0 + 5.0**0.5) / 2.0
    v = np.array(
        [
            [-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0],
            [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
            [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1],
        ],
        dtype=np.float64,
    )  # fmt: skip
    v = v / 3.0 + np.array([0.1, -1e-7, 12345.678901234567])  # not representable in float32
    f = np.array(
        [
            [0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11],
            [1, 5, 9], [5, 11, 4], [11, 10, 2], [10, 7, 6], [7, 1, 8],
            [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9],
            [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1],
        ],
        dtype=np.int64,
    )  # fmt: skip
    return v, f


def signed_volume(v, f):
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def write(path: Path, content) -> Path:
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    return path


def ply_header(fmt, elements):
    """elements: [(name, count, [property lines])]"""
    out = ["ply", f"format {fmt} 1.0", "comment test"]
    for name, count, props in elements:
        out.append(f"element {name} {count}")
        out.extend(f"property {p}" for p in props)
    out.append("end_header")
    return ("\n".join(out) + "\n").encode()


XYZ_FLOAT = ["float x", "float y", "float z"]


def binary_ply(order, vertices, face_lists=None, strip_lists=None, index_type="i"):
    """A binary PLY with float vertices and faces and/or tristrips as int lists."""
    fmt = "binary_little_endian" if order == "<" else "binary_big_endian"
    elements = [("vertex", len(vertices), XYZ_FLOAT)]
    if face_lists is not None:
        elements.append(("face", len(face_lists), ["list uchar int vertex_indices"]))
    if strip_lists is not None:
        elements.append(("tristrips", len(strip_lists), ["list int int vertex_indices"]))
    body = b"".join(struct.pack(order + "3f", *p) for p in vertices)
    for lists, count_code in ((face_lists, "B"), (strip_lists, "i")):
        for lst in lists or []:
            body += struct.pack(order + count_code, len(lst))
            body += struct.pack(order + f"{len(lst)}{index_type}", *lst)
    return ply_header(fmt, elements) + body


def ascii_ply(vertices, face_lists=None, strip_lists=None):
    elements = [("vertex", len(vertices), XYZ_FLOAT)]
    if face_lists is not None:
        elements.append(("face", len(face_lists), ["list uchar int vertex_indices"]))
    if strip_lists is not None:
        elements.append(("tristrips", len(strip_lists), ["list int int vertex_indices"]))
    lines = [" ".join(repr(float(c)) for c in p) for p in vertices]
    for lists in (face_lists, strip_lists):
        for lst in lists or []:
            lines.append(" ".join(str(i) for i in [len(lst), *lst]))
    return ply_header("ascii", elements) + ("\n".join(lines) + "\n").encode()


def assert_one_line_error(excinfo, path):
    """The MeshError names the file, is one line and carries no chained traceback."""
    err = excinfo.value
    assert type(err) is MeshError
    message = str(err)
    assert "\n" not in message and "\r" not in message, message
    assert Path(path).name in message, message
    assert err.__cause__ is None, message
    assert err.__context__ is None or err.__suppress_context__, message
    return message


# grid of 3 rows x 4 columns in the z=0 plane; vertex r*4+c sits at (c, r)
GRID = [(float(c), float(r), 0.0) for r in range(3) for c in range(4)]
STRIP_A = [4, 0, 5, 1, 6, 2, 7, 3]  # rows 0-1
STRIP_B = [8, 4, 9, 5, 10, 6, 11, 7]  # rows 1-2
GRID_TRIANGLES = [
    (4, 0, 5), (5, 0, 1), (5, 1, 6), (6, 1, 2), (6, 2, 7), (7, 2, 3),
    (8, 4, 9), (9, 4, 5), (9, 5, 10), (10, 5, 6), (10, 6, 11), (11, 6, 7),
]  # fmt: skip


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


# ---------------------------------------------------------------------------- bad input

TRIANGLE_OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
TRIANGLE_OFF = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n"
TRIANGLE = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)]


def binary_stl(triangles):
    data = bytearray(80) + struct.pack("<I", len(triangles))
    for tri in triangles:
        data += struct.pack("<3f", 0, 0, 1) + struct.pack("<9f", *np.ravel(tri)) + b"\0\0"
    return bytes(data)


BAD_FILES = {
    # name: (content, words that the message must contain)
    "oor.obj": (TRIANGLE_OBJ + "f 1 2 4\n", "vertex 4"),
    "zero.obj": (TRIANGLE_OBJ + "f 0 1 2\n", "index 0"),
    "before.obj": (TRIANGLE_OBJ + "f -1 -2 -4\n", "before the first vertex"),
    "shortface.obj": (TRIANGLE_OBJ + "f 1 2\n", "fewer than 3"),
    "badnumber.obj": (TRIANGLE_OBJ + "v 1 x 2\nf 1 2 3\n", "line 4"),
    "badindex.obj": (TRIANGLE_OBJ + "f 1 2 three\n", "line 4"),
    "nan.obj": (TRIANGLE_OBJ.replace("v 1 0 0", "v 1 nan 0") + "f 1 2 3\n", "non-finite"),
    "inf.obj": (TRIANGLE_OBJ.replace("v 1 0 0", "v 1 -inf 0") + "f 1 2 3\n", "non-finite"),
    "points.obj": (TRIANGLE_OBJ, "has no faces (3 vertices)"),
    "text.obj": ("hello world\nthis is not a mesh\n", "no OBJ"),
    "oor.off": (TRIANGLE_OFF + "3 0 1 3\n", "vertex index 3"),
    "neg.off": (TRIANGLE_OFF + "3 0 -1 2\n", "negative"),
    "nan.off": (TRIANGLE_OFF.replace("1 0 0", "1 NaN 0") + "3 0 1 2\n", "non-finite"),
    "points.off": ("OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", "has no faces (3 vertices)"),
    "truncated.off": ("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "truncated"),
    "shortverts.off": ("OFF\n30 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "expected 30 vertices"),
    "notoff.off": ("PLY\n3 1 0\n", "not an OFF"),
    "oor.ply": (ascii_ply(TRIANGLE, face_lists=[[0, 1, 3]]), "vertex index 3"),
    "oor_bin.ply": (binary_ply("<", TRIANGLE, face_lists=[[0, 1, 3]]), "vertex index 3"),
    "neg.ply": (ascii_ply(TRIANGLE, face_lists=[[0, -1, 2]]), "negative"),
    "neg_bin.ply": (binary_ply(">", TRIANGLE, face_lists=[[0, 1, 2], [0, -5, 2]]), "negative"),
    "negstrip.ply": (ascii_ply(TRIANGLE, strip_lists=[[0, 1, -2, 2]]), "-2"),
    "oorstrip.ply": (binary_ply("<", TRIANGLE, strip_lists=[[0, 1, 2, 3]]), "vertex index 3"),
    "nan.ply": (ascii_ply([(0, 0, 0), (1, float("nan"), 0), (0, 1, 0)], [[0, 1, 2]]),
                "non-finite"),  # fmt: skip
    "inf_bin.ply": (binary_ply("<", [(0, 0, 0), (1, 0, float("inf")), (0, 1, 0)], [[0, 1, 2]]),
                    "non-finite"),  # fmt: skip
    "points.ply": (ascii_ply(TRIANGLE), "has no faces (3 vertices)"),
    "pointsface0.ply": (ascii_ply(TRIANGLE, face_lists=[]), "has no faces (3 vertices)"),
    "twocorners.ply": (ascii_ply(TRIANGLE, face_lists=[[0, 1]]), "only 2 corners"),
    "noheaderend.ply": (b"ply\nformat ascii 1.0\nelement vertex 3\n", "end_header"),
    "badformat.ply": (b"ply\nformat weird 1.0\nend_header\n", "format"),
    "noxyz.ply": (ply_header("ascii", [("vertex", 1, ["float a"]), ("face", 0,
                  ["list uchar int vertex_indices"])]) + b"1\n", "x/y/z"),  # fmt: skip
    "words.ply": (ply_header("ascii", [("vertex", 1, XYZ_FLOAT)]) + b"1 2 three\n", "non-number"),
    "nan.stl": (binary_stl([[(0, 0, 0), (1, float("nan"), 0), (0, 1, 0)]]), "non-finite"),
    "empty_solid.stl": ("solid x\nendsolid x\n", "no triangles"),
    "zero.stl": (bytes(84), "no triangles"),
    "badfacet.stl": ("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                     "endloop\nendfacet\nendsolid x\n", "facet 0"),  # fmt: skip
    "short.stl": (b"\x01\x02\x03", "not an STL"),
}


@pytest.mark.parametrize("name", sorted(BAD_FILES))
def test_bad_files(tmp_path, name):
    content, expected = BAD_FILES[name]
    path = write(tmp_path / name, content)
    with pytest.raises(MeshError) as excinfo:
        load_mesh(path)
    message = assert_one_line_error(excinfo, path)
    assert message.startswith(f"cannot read '{path}': "), message
    assert expected in message, message


def test_missing_file(tmp_path):
    path = tmp_path / "nope.obj"
    with pytest.raises(MeshError) as excinfo:
        load_mesh(path)
    assert "no such file" in assert_one_line_error(excinfo, path)


def test_directory(tmp_path):
    path = tmp_path / "folder.ply"
    path.mkdir()
    with pytest.raises(MeshError) as excinfo:
        load_mesh(path)
    assert "directory" in assert_one_line_error(excinfo, path)


@pytest.mark.parametrize("name", ["mesh.xyz", "mesh", "mesh.obj.gz"])
def test_unknown_extension(tmp_path, name):
    path = write(tmp_path / name, TRIANGLE_OBJ + "f 1 2 3\n")
    with pytest.raises(MeshError) as excinfo:
        load_mesh(path)
    assert "unknown format" in assert_one_line_error(excinfo, path)


@pytest.mark.parametrize("ext", SUPPORTED_EXTENSIONS)
@pytest.mark.parametrize("content", [b"", b"\n  \n"], ids=["empty", "blank"])
def test_empty_file(tmp_path, ext, content):
    path = write(tmp_path / f"empty{ext}", content)
    with pytest.raises(MeshError) as excinfo:
        load_mesh(path)
    assert "empty" in assert_one_line_error(excinfo, path)


@pytest.mark.parametrize("ext", SUPPORTED_EXTENSIONS)
@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("prefix", [b"", b"ply\n", b"solid ", b"OFF\n", b"v 1 2 3\nf "])
def test_random_bytes(tmp_path, ext, seed, prefix):
    rng = np.random.default_rng(seed)
    path = write(tmp_path / f"random{ext}", prefix + rng.bytes(int(rng.integers(1, 5000))))
    with pytest.raises(MeshError) as excinfo:
        load_mesh(path)
    assert_one_line_error(excinfo, path)


@pytest.mark.parametrize("ext", SUPPORTED_EXTENSIONS)
def test_random_text(tmp_path, ext):
    rng = np.random.default_rng(7)
    words = ["v", "f", "1", "-2", "3.5", "nan", "facet", "vertex", "/", "#", "\n", "ply"]
    path = write(tmp_path / f"words{ext}", " ".join(rng.choice(words, 3000)))
    with pytest.raises(MeshError) as excinfo:
        load_mesh(path)
    assert_one_line_error(excinfo, path)


def test_truncated_binary_ply(tmp_path):
    v, f = icosahedron()
    full = tmp_path / "full.ply"
    save_mesh(full, v, f)
    data = full.read_bytes()
    header = data.index(b"end_header\n") + len(b"end_header\n")
    vertex_bytes = 12 * 24
    cases = {
        header: "expected 12 vertices, got 0",
        header + 5 * 24 + 3: "expected 12 vertices, got 5",
        header + vertex_bytes: "expected 20 faces, got 0",
        header + vertex_bytes + 7 * 13 + 5: "expected 20 faces, got 7",
        len(data) - 1: "expected 20 faces, got 19",
    }
    for cut, expected in cases.items():
        path = write(tmp_path / f"cut{cut}.ply", data[:cut])
        with pytest.raises(MeshError) as excinfo:
            load_mesh(path)
        message = assert_one_line_error(excinfo, path)
        assert f"file is truncated ({expected})" in message


def test_truncated_binary_ply_with_polygons(tmp_path):
    faces = [[0, 1, 5, 4], [1, 2, 6], [2, 3, 7, 6, 5]]
    data = binary_ply("<", GRID, face_lists=faces)
    for cut, got in ((len(data) - 1, 2), (len(data) - 30, 1)):
        path = write(tmp_path / f"poly{cut}.ply", data[:cut])
        with pytest.raises(MeshError) as excinfo:
            load_mesh(path)
        assert f"expected 3 faces, got {got}" in assert_one_line_error(excinfo, path)


def test_truncated_text_files(tmp_path):
    v, f = icosahedron()
    for name, options in [("t.ply", {"ascii": True}), ("t.off", {}), ("t.stl", {"ascii": True})]:
        full = tmp_path / f"full_{name}"
        save_mesh(full, v, f, **options)
        data = full.read_bytes()
        path = write(tmp_path / name, data[: len(data) * 2 // 3])
        with pytest.raises(MeshError) as excinfo:
            load_mesh(path)
        assert "truncated" in assert_one_line_error(excinfo, path)


def test_truncated_binary_stl(tmp_path):
    v, f = icosahedron()
    full = tmp_path / "full.stl"
    save_mesh(full, v, f)
    path = write(tmp_path / "cut.stl", full.read_bytes()[: 84 + 50 * 8 + 20])
    with pytest.raises(MeshError) as excinfo:
        load_mesh(path)
    message = assert_one_line_error(excinfo, path)
    assert "truncated" in message and "20 triangles" in message and "holds 8" in message


def test_path_with_newline_stays_one_line(tmp_path):
    path = tmp_path / "odd\nname.obj"
    with pytest.raises(MeshError) as excinfo:
        load_mesh(path)
    assert "\n" not in str(excinfo.value)


# ---------------------------------------------------------------------------------- save


def test_save_into_missing_directory(tmp_path):
    v, f = icosahedron()
    path = tmp_path / "missing" / "out.ply"
    with pytest.raises(MeshError) as excinfo:
        save_mesh(path, v, f)
    message = assert_one_line_error(excinfo, path)
    assert message.startswith("cannot write") and "does not exist" in message
    assert not path.exists() and not path.parent.exists()
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("ext", SUPPORTED_EXTENSIONS)
@pytest.mark.parametrize("failing", ["fsync", "replace", "write"])
def test_failing_save_leaves_existing_file_and_no_temporary(tmp_path, monkeypatch, ext, failing):
    import holefill_rs.io as hio

    v, f = icosahedron()
    path = write(tmp_path / f"existing{ext}", b"original content")

    def boom(*args, **kwargs):
        raise OSError(28, "No space left on device")

    if failing == "write":
        real_fdopen = os.fdopen

        class FailingFile:
            def __init__(self, handle):
                self.handle = handle

            def __enter__(self):
                return self

            def __exit__(self, *exc):
                self.handle.close()

            def write(self, data):
                self.handle.write(data[: len(data) // 2])
                boom()

        monkeypatch.setattr(hio.os, "fdopen", lambda fd, mode: FailingFile(real_fdopen(fd, mode)))
    else:
        monkeypatch.setattr(hio.os, failing, boom)
    with pytest.raises(MeshError) as excinfo:
        save_mesh(path, v, f)
    monkeypatch.undo()
    message = assert_one_line_error(excinfo, path)
    assert "No space left on device" in message
    assert path.read_bytes() == b"original content"
    assert os.listdir(tmp_path) == [path.name]


def test_failing_save_without_existing_file_leaves_nothing(tmp_path, monkeypatch):
    import holefill_rs.io as hio

    v, f = icosahedron()

    def boom(*args, **kwargs):
        raise OSError(5, "Input/output error")

    monkeypatch.setattr(hio.os, "replace", boom)
    with pytest.raises(MeshError):
        save_mesh(tmp_path / "new.obj", v, f)
    monkeypatch.undo()
    assert os.listdir(tmp_path) == []


BAD_MESHES = {
    "nan": (lambda v, f: (np.where(np.arange(36).reshape(12, 3) == 4, np.nan, v), f),
            "non-finite"),  # fmt: skip
    "out_of_range": (lambda v, f: (v, np.vstack([f, [[0, 1, 12]]])), "vertex index 12"),
    "negative": (lambda v, f: (v, np.vstack([f, [[0, -1, 2]]])), "negative"),
    "no_faces": (lambda v, f: (v, np.empty((0, 3), dtype=int)), "has no faces (12 vertices)"),
    "bad_shape": (lambda v, f: (v[:, :2], f), "shape"),
    "float_faces": (lambda v, f: (v, f + 0.5), "integers"),
}


@pytest.mark.parametrize("case", sorted(BAD_MESHES))
def test_save_invalid_mesh_leaves_existing_file(tmp_path, case):
    make, expected = BAD_MESHES[case]
    v, f = make(*icosahedron())
    path = write(tmp_path / "keep.off", b"original")
    with pytest.raises(MeshError) as excinfo:
        save_mesh(path, v, f)
    message = assert_one_line_error(excinfo, path)
    assert expected in message, message
    assert path.read_bytes() == b"original"
    assert os.listdir(tmp_path) == ["keep.off"]


def test_save_unknown_extension_and_directory_target(tmp_path):
    v, f = icosahedron()
    with pytest.raises(MeshError) as excinfo:
        save_mesh(tmp_path / "out.xyz", v, f)
    assert "unknown format" in assert_one_line_error(excinfo, tmp_path / "out.xyz")
    (tmp_path / "dir.obj").mkdir()
    with pytest.raises(MeshError) as excinfo:
        save_mesh(tmp_path / "dir.obj", v, f)
    assert "directory" in assert_one_line_error(excinfo, tmp_path / "dir.obj")
    assert sorted(os.listdir(tmp_path)) == ["dir.obj"]


def test_save_replaces_existing_file_and_keeps_its_mode(tmp_path):
    v, f = icosahedron()
    path = write(tmp_path / "m.ply", b"old")
    os.chmod(path, 0o640)
    save_mesh(path, v, f)
    assert os.stat(path).st_mode & 0o777 == 0o640
    assert np.array_equal(load_mesh(path)[0], v)
    fresh = tmp_path / "fresh.ply"
    save_mesh(fresh, v, f)
    umask = os.umask(0)
    os.umask(umask)
    assert os.stat(fresh).st_mode & 0o777 == 0o666 & ~umask
    assert sorted(os.listdir(tmp_path)) == ["fresh.ply", "m.ply"]


# --------------------------------------------------------------------------- real models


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


# ----------------------------------------------------------------------------- attributes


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

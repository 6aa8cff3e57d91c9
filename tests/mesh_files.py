"""Mesh files for the tests of holefill_rs.io (tests/test_io_*.py): an awkward icosahedron,
PLY headers and bodies, a grid of tristrips, a one-triangle file in each text format, and the
check that a MeshError is one line."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

from holefill_rs.errors import MeshError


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


TRIANGLE_OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
TRIANGLE_OFF = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n"
TRIANGLE = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)]

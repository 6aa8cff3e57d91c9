"""Tests of holefill_rs.io on bad input (malformed, truncated, random and missing files,
each a one-line MeshError) and of saving safely (atomic replacement, nothing left behind
when a save fails)."""

from __future__ import annotations

import os
import struct

import numpy as np
import pytest

from holefill_rs.errors import MeshError
from holefill_rs.io import SUPPORTED_EXTENSIONS, load_mesh, save_mesh
from mesh_files import (
    GRID, TRIANGLE, TRIANGLE_OBJ, TRIANGLE_OFF, XYZ_FLOAT, ascii_ply, assert_one_line_error, binary_ply,
    icosahedron, ply_header, write,
)


# ---------------------------------------------------------------------------- bad input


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

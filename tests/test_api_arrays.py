"""Property-based tests (hypothesis) of the array interface of fill_holes, clean and
detect_holes: every integer dtype, memory order and strided view of the same mesh gives the
same result, and every malformed array a one-line MeshError."""

from __future__ import annotations

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis", reason="hypothesis is installed by `make test`")
from hypothesis import HealthCheck, given, settings, strategies as st  # noqa: E402

import holefill_rs as hf  # noqa: E402
from holefill_rs import MeshError  # noqa: E402
from conftest import grid  # noqa: E402

SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
INDEX_DTYPES = [np.int32, np.uint32, np.int64, np.uint64, np.int16, np.uint16]


@st.composite
def holed_grids(draw):
    """A small grid with a few cells removed, as canonical (float64, int64, C) arrays."""
    n = draw(st.integers(2, 7))
    cells = [(i, j) for i in range(n) for j in range(n)]
    removed = draw(st.sets(st.sampled_from(cells), max_size=max(1, len(cells) // 3)))
    v, f = grid(n, removed=removed)
    if len(f) == 0:
        v, f = grid(n)
    return v, f


def layout(array: np.ndarray, how: str) -> np.ndarray:
    """The same values as ``array`` stored another way: C or Fortran order, or a strided
    view into a larger buffer (non-contiguous)."""
    if how == "C":
        return np.ascontiguousarray(array)
    if how == "F":
        return np.asfortranarray(array)
    wide = np.zeros((array.shape[0] * 2, array.shape[1] * 2), dtype=array.dtype)
    wide[::2, ::2] = array
    view = wide[::2, ::2]
    assert not view.flags.c_contiguous and not view.flags.f_contiguous
    return view


def same(a, b):
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


mesh_layouts = st.tuples(holed_grids(), st.sampled_from(INDEX_DTYPES), st.sampled_from([np.float64, np.float32]),
                         st.sampled_from(["C", "F", "strided"]), st.sampled_from(["C", "F", "strided"]))


def converted(mesh, index_dtype, float_dtype, vertex_layout, face_layout):
    v, f = mesh
    # float32 only where the grid's integer coordinates are exact in it
    return layout(v.astype(float_dtype), vertex_layout), layout(f.astype(index_dtype), face_layout)


@SETTINGS
@given(mesh_layouts)
def test_fill_holes_takes_every_dtype_and_layout(case):
    mesh, *how = case
    expected, expected_report = hf.fill_holes(mesh)
    got, report = hf.fill_holes(converted(mesh, *how))
    same(got, expected)
    assert report.filled == expected_report.filled


@SETTINGS
@given(mesh_layouts)
def test_clean_takes_every_dtype_and_layout(case):
    mesh, *how = case
    same(hf.clean(converted(mesh, *how))[0], hf.clean(mesh)[0])


@SETTINGS
@given(mesh_layouts)
def test_detect_holes_takes_every_dtype_and_layout(case):
    mesh, *how = case
    expected = hf.detect_holes(mesh)
    got = hf.detect_holes(converted(mesh, *how))
    assert [list(h.vertices) for h in got.holes] == [list(h.vertices) for h in expected.holes]


FUNCTIONS = {"fill_holes": hf.fill_holes, "clean": hf.clean, "detect_holes": hf.detect_holes}


def breakages():
    """Ways to spoil a valid mesh, each with the words its message must contain."""
    def fractional_faces(v, f):
        return v, f.astype(np.float64) + 0.5

    def negative_index(v, f):
        f = f.copy()
        f[len(f) // 2, 1] = -1
        return v, f

    def out_of_range(v, f):
        f = f.copy()
        f[-1, 2] = len(v) + 7
        return v, f

    def nan_position(v, f):
        v = v.copy()
        v[len(v) // 2, 0] = np.nan
        return v, f

    def infinite_position(v, f):
        v = v.copy()
        v[0, 2] = np.inf
        return v, f

    def faces_of_two(v, f):
        return v, f[:, :2]

    def faces_of_four(v, f):
        return v, np.c_[f, f[:, :1]]

    def flat_faces(v, f):
        return v, f.ravel()

    def vertices_of_two(v, f):
        return v[:, :2], f

    def three_dimensional(v, f):
        return v[None], f

    def text_vertices(v, f):
        return v.astype(str).astype(object) + "x", f

    return st.sampled_from([
        (fractional_faces, "integer"), (negative_index, "vertex"), (out_of_range, "vertex"),
        (nan_position, "non-finite"), (infinite_position, "non-finite"), (faces_of_two, "shape"),
        (faces_of_four, "shape"), (flat_faces, "shape"), (vertices_of_two, "shape"),
        (three_dimensional, "shape"), (text_vertices, "numeric"),
    ])


@SETTINGS
@given(holed_grids(), breakages(), st.sampled_from(sorted(FUNCTIONS)), st.sampled_from(INDEX_DTYPES[:3]))
def test_malformed_arrays_raise_one_line_mesh_error(mesh, breakage, function, dtype):
    spoil, words = breakage
    v, f = mesh
    if spoil.__name__ == "negative_index" and np.dtype(dtype).kind == "u":
        dtype = np.int64  # an unsigned array holds no negative index
    if spoil.__name__ != "fractional_faces":
        f = f.astype(dtype)
    with pytest.raises(MeshError) as caught:
        FUNCTIONS[function](spoil(v, f))
    message = str(caught.value)
    assert words in message and "\n" not in message, message

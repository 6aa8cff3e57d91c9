"""The batch report's thumbnails: the Rust rasteriser and the PNG writer."""

from __future__ import annotations

import io

import numpy as np
import pytest

from holefill_rs import MeshError, _core, demo
from holefill_rs.thumbnail import MARKED, SURFACE, before_after_png, encode_png

Image = pytest.importorskip("PIL.Image", reason="Pillow (a matplotlib dependency) decodes the PNGs")


def decode(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


def test_png_round_trips_through_another_decoder():
    rng = np.random.default_rng(3)
    picture = rng.integers(0, 256, size=(7, 11, 3), dtype=np.uint8)
    assert np.array_equal(decode(encode_png(picture)), picture)


def test_before_after_shows_the_marked_faces_in_red_on_white():
    vertices, faces = demo.make_shape(subdivisions=3)
    marked = vertices[faces].mean(axis=1)[:, 2] > 0.6
    png = before_after_png((vertices, faces), (vertices, faces), np.zeros(len(faces), bool), marked,
                           width=200, height=100)
    picture = decode(png).astype(int)
    assert picture.shape == (100, 200, 3)
    assert (picture[0, 0] == 255).all() and (picture[-1, -1] == 255).all()
    reddish = (picture[..., 0] > picture[..., 2] + 60)
    assert not reddish[:, :100].any(), "nothing is marked before"
    assert reddish[:, 100:].sum() > 50, "the marked top shows red after"
    bluish = (picture[..., 2] > picture[..., 0] + 40)
    assert bluish[:, :100].sum() > 1000 and bluish[:, 100:].sum() > 500
    # shaded, not flat: the surface shows more than a handful of tones
    assert len({tuple(p) for p in picture[:, :100][bluish[:, :100]]}) > 10
    assert MARKED[0] > MARKED[2] and SURFACE[2] > SURFACE[0]


def test_render_faces_refuses_wrong_colours_and_sizes():
    vertices, faces = demo.make_shape(subdivisions=1)
    colours = np.zeros((len(faces), 3), np.uint8)
    with pytest.raises(MeshError, match="colours"):
        _core.render_faces(vertices, faces, colours[:-1], 10, 10, 20.0, -50.0)
    with pytest.raises(MeshError, match="out of range"):
        _core.render_faces(vertices, faces, colours, 0, 10, 20.0, -50.0)

"""Small before/after pictures of a mesh, drawn by the Rust rasteriser
(:func:`holefill_rs._core.render_faces`) and written as PNG without a plotting library:
the batch report's thumbnails. They take milliseconds and little memory for meshes of any
size (the demo's larger, titled picture is drawn with matplotlib in :mod:`holefill_rs.demo`).
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

from . import _core

#: Colours of the faces: the surface, and the faces marked (around the holes, or new).
SURFACE = (140, 179, 230)
MARKED = (242, 64, 51)
#: The view of the demo's picture (degrees).
ELEVATION, AZIMUTH = 20.0, -50.0


def encode_png(rgb: np.ndarray) -> bytes:
    """PNG bytes of an ``uint8 (height, width, 3)`` RGB picture."""
    rgb = np.ascontiguousarray(rgb, dtype=np.uint8)
    height, width, channels = rgb.shape
    if channels != 3:
        raise ValueError(f"expected an RGB picture, got {channels} channels")

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    rows = np.concatenate([np.zeros((height, 1), np.uint8), rgb.reshape(height, width * 3)], axis=1)
    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(rows.tobytes(), 6))
            + chunk(b"IEND", b""))


def before_after_png(before, after, marked_before: np.ndarray, marked_after: np.ndarray, *,
                     width: int = 336, height: int = 154) -> bytes:
    """PNG of two meshes side by side (each ``(vertices, faces)``), the faces in each
    ``marked`` mask in red, the rest in blue, seen from the demo's angle."""
    panels = []
    for (vertices, faces), marked in ((before, marked_before), (after, marked_after)):
        vertices = np.ascontiguousarray(vertices, dtype=np.float64)
        faces = np.ascontiguousarray(faces, dtype=np.int64)
        colors = np.where(np.asarray(marked, bool)[:, None], np.array(MARKED, np.uint8),
                          np.array(SURFACE, np.uint8)).astype(np.uint8)
        panels.append(_core.render_faces(vertices, faces, np.ascontiguousarray(colors), width // 2, height,
                                         ELEVATION, AZIMUTH))
    return encode_png(np.concatenate(panels, axis=1))

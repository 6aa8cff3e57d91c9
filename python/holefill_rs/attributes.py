"""What a mesh carries besides positions and faces: per-vertex colours, normals, texture
coordinates and scalars, per-face colours and scalars, and per-corner texture coordinates.

The readers fill an :class:`Attributes`, the writers write it back with the input's property
names and types, and every command keeps it on the original vertices (``fill`` appends patch
vertices, ``clean`` removes and splits vertices: the attributes follow the vertex map).

Canonical keys (every array's first axis is the vertex or face count):

- ``vertex["color"]``: ``(n, 3)`` or ``(n, 4)``, ``uint8`` (0..255) or float (0..1) as stored;
- ``vertex["normal"]``: ``(n, 3)`` float;
- ``vertex["uv"]``: ``(n, 2)`` float, per-vertex texture coordinates (PLY ``s``/``t``,
  ``u``/``v``, ``texture_u``/``texture_v``);
- any other scalar vertex property under its own name, ``(n,)`` in its stored dtype;
- ``face["color"]``: ``(m, 3)`` or ``(m, 4)``; other scalar face properties by name, ``(m,)``;
- ``texcoords`` ``(k, 2)`` float64 with ``face_texcoords`` ``(m, 3)`` int64: texture
  coordinates per face corner (OBJ ``vt`` with its ``f v/vt`` indices); -1 where a corner
  has none.

``source_names`` maps a canonical key to the property names it was read from (e.g.
``{"uv": ("s", "t")}``; face keys as ``"face:" + key``, e.g. ``{"face:color": ("red",
"green", "blue")}``), so a writer can give the output the input's names.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Optional, Tuple

import numpy as np

from .errors import MeshError


@dataclass
class Attributes:
    """Per-vertex, per-face and per-corner data of a mesh (see the module docstring)."""

    vertex: Dict[str, np.ndarray] = field(default_factory=dict)
    face: Dict[str, np.ndarray] = field(default_factory=dict)
    texcoords: Optional[np.ndarray] = None
    face_texcoords: Optional[np.ndarray] = None
    source_names: Dict[str, Tuple[str, ...]] = field(default_factory=dict)

    def is_empty(self) -> bool:
        """True when the mesh carries nothing besides positions and faces."""
        return not self.vertex and not self.face and self.texcoords is None

    def check(self, vertex_count: int, face_count: int) -> None:
        """Raises :class:`MeshError` when an array does not match the mesh's counts."""
        for where, arrays, count in (("vertex", self.vertex, vertex_count), ("face", self.face, face_count)):
            for name, values in arrays.items():
                if len(values) != count:
                    raise MeshError(f"{where} attribute {name!r} has {len(values)} rows for {count} {where}s")
        if (self.texcoords is None) != (self.face_texcoords is None):
            raise MeshError("texcoords and face_texcoords must be given together")
        if self.face_texcoords is not None:
            corners = np.asarray(self.face_texcoords)
            if corners.shape != (face_count, 3):
                raise MeshError(f"face_texcoords must have shape ({face_count}, 3), got {corners.shape}")
            if corners.size and (corners.max() >= len(self.texcoords) or corners.min() < -1):
                raise MeshError("face_texcoords index out of range")

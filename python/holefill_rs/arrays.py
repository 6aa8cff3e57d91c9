"""Meshes as arrays: what every function of holefill takes (a ``trimesh.Trimesh`` or a
``(vertices, faces)`` pair), checked and converted to the core's ``float64``/``int64`` arrays,
and a result of the same kind as the input."""

from __future__ import annotations

import sys
from typing import Tuple, Union

import numpy as np

from .errors import MeshError


def _trimesh():
    """The trimesh module if it has been imported, else ``None``: a ``trimesh.Trimesh`` can
    only exist once its module is loaded, so ``import holefill_rs`` never imports trimesh."""
    return sys.modules.get("trimesh")


ArrayMesh = Tuple[np.ndarray, np.ndarray]


MeshLike = Union["trimesh.Trimesh", ArrayMesh]


def as_arrays(mesh: MeshLike) -> ArrayMesh:
    """``(vertices float64 (n,3), faces int64 (m,3))`` C-contiguous copies-if-needed of ``mesh``.

    Raises :class:`MeshError` for anything that is not a mesh of that shape.
    """
    trimesh = _trimesh()
    if trimesh is not None and isinstance(mesh, trimesh.Trimesh):
        vertices, faces = mesh.vertices, mesh.faces
    elif isinstance(mesh, (tuple, list)) and len(mesh) == 2:
        vertices, faces = mesh
    else:
        raise MeshError(f"expected a trimesh.Trimesh or a (vertices, faces) pair, got {type(mesh).__name__}")
    try:
        vertices = np.ascontiguousarray(vertices, dtype=np.float64)
        faces_in = np.asarray(faces)
    except (TypeError, ValueError) as exc:
        raise MeshError(f"mesh arrays are not numeric: {exc}") from None
    if faces_in.size == 0:
        faces_in = faces_in.reshape(0, 3)
    if vertices.size == 0:
        vertices = vertices.reshape(0, 3)
    if vertices.ndim != 2 or vertices.shape[1] != 3:
        raise MeshError(f"vertices must have shape (n, 3), got {vertices.shape}")
    if faces_in.ndim != 2 or faces_in.shape[1] != 3:
        raise MeshError(f"faces must have shape (m, 3), got {faces_in.shape}")
    if faces_in.dtype.kind not in "iu":
        if faces_in.dtype.kind == "f" and np.all(np.isfinite(faces_in)) and np.all(faces_in == np.round(faces_in)):
            faces_in = faces_in.astype(np.int64)
        else:
            raise MeshError(f"faces must be integer indices, got dtype {faces_in.dtype}")
    if faces_in.dtype == np.uint64 and faces_in.size and faces_in.max() > np.iinfo(np.int64).max:
        raise MeshError("face index out of range")
    return vertices, np.ascontiguousarray(faces_in, dtype=np.int64)


def like(template: MeshLike, vertices: np.ndarray, faces: np.ndarray) -> MeshLike:
    """A mesh of the same kind as ``template`` holding ``vertices`` and ``faces``."""
    trimesh = _trimesh()
    if trimesh is not None and isinstance(template, trimesh.Trimesh):
        return trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
    return vertices, faces


def _is_trimesh(mesh) -> bool:
    trimesh = _trimesh()
    return trimesh is not None and isinstance(mesh, trimesh.Trimesh)

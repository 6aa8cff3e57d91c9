"""A surface with a regular repeating relief, for tests and benchmarks of detail recovery:
a torus with ``bumps_u × bumps_v`` bumps ``h cos(bumps_u u) cos(bumps_v v)`` along its
normal, and the cutting of a round hole out of a mesh."""

from __future__ import annotations

import numpy as np


def bumpy_torus(major: float = 1.0, minor: float = 0.45, bumps_u: int = 16, bumps_v: int = 8, height: float = 0.04,
                samples: int = 8):
    """``(vertices, faces)`` of the torus ``((R + r cos v) cos u, (R + r cos v) sin u, r sin v)``
    displaced by the relief, ``samples`` vertices per bump period in each direction; closed,
    manifold, outward-oriented."""
    nu, nv = bumps_u * samples, bumps_v * samples
    u, v = np.meshgrid(np.arange(nu) * 2 * np.pi / nu, np.arange(nv) * 2 * np.pi / nv, indexing="ij")
    u, v = u.ravel(), v.ravel()
    normal = np.c_[np.cos(v) * np.cos(u), np.cos(v) * np.sin(u), np.sin(v)]
    centre = np.c_[major * np.cos(u), major * np.sin(u), np.zeros_like(u)]
    vertices = centre + (minor + height * np.cos(bumps_u * u) * np.cos(bumps_v * v))[:, None] * normal
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    a = i * nv + j
    b = ((i + 1) % nu) * nv + j
    c = ((i + 1) % nu) * nv + (j + 1) % nv
    d = i * nv + (j + 1) % nv
    faces = np.r_[np.c_[a.ravel(), b.ravel(), c.ravel()], np.c_[a.ravel(), c.ravel(), d.ravel()]]
    return vertices, faces.astype(np.int64)


def torus_angles(points: np.ndarray, major: float = 1.0) -> np.ndarray:
    """``(u, v)`` torus angles of ``points`` ``(k, 3)``."""
    points = np.atleast_2d(points)
    u = np.arctan2(points[:, 1], points[:, 0])
    v = np.arctan2(points[:, 2], np.hypot(points[:, 0], points[:, 1]) - major)
    return np.c_[u, v]


def cut_hole(vertices: np.ndarray, faces: np.ndarray, centre, radius: float):
    """The mesh without the faces whose centroid lies within ``radius`` of ``centre``, its
    unused vertices dropped: ``(vertices, faces, removed_triangles (k, 3, 3))``."""
    centroids = vertices[faces].mean(axis=1)
    cut = np.linalg.norm(centroids - np.asarray(centre, dtype=np.float64), axis=1) < radius
    kept = faces[~cut]
    used = np.unique(kept)
    index = np.full(len(vertices), -1)
    index[used] = np.arange(len(used))
    return vertices[used], index[kept], vertices[faces[cut]]

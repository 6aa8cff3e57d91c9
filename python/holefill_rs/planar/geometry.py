"""Vectorised plane geometry of the planar workflow: polygon and triangle areas, points in
a polygon, distances to segments.
"""

from __future__ import annotations

import numpy as np


def polygon_area(polygon: np.ndarray) -> float:
    """Signed area of a closed polygon (positive when counter-clockwise)."""
    x, y = polygon[:, 0], polygon[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def triangle_areas(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Signed areas of triangles (positive when counter-clockwise)."""
    if len(triangles) == 0:
        return np.zeros(0)
    a, b, c = points[triangles[:, 0]], points[triangles[:, 1]], points[triangles[:, 2]]
    return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))


def points_in_polygon(query: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Even-odd test of each query point against a closed polygon (boolean array)."""
    query = np.asarray(query, dtype=np.float64).reshape(-1, 2)
    inside = np.zeros(len(query), dtype=bool)
    a = polygon
    b = np.roll(polygon, -1, axis=0)
    chunk = max(1, 2_000_000 // max(1, len(polygon)))
    for s in range(0, len(query), chunk):
        q = query[s:s + chunk]
        qx, qy = q[:, 0:1], q[:, 1:2]
        ay, by = a[None, :, 1], b[None, :, 1]
        straddles = (ay > qy) != (by > qy)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_cross = a[None, :, 0] + (qy - ay) * (b[None, :, 0] - a[None, :, 0]) / (by - ay)
        inside[s:s + chunk] = np.count_nonzero(straddles & (qx < x_cross), axis=1) % 2 == 1
    return inside


def distance_to_segments(query: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of each query point to the nearest of the segments ``a[i]–b[i]``."""
    query = np.asarray(query, dtype=np.float64).reshape(-1, 2)
    out = np.full(len(query), np.inf)
    if len(a) == 0:
        return out
    d = b - a
    dd = np.maximum(np.einsum("ij,ij->i", d, d), 1e-300)
    chunk = max(1, 2_000_000 // max(1, len(a)))
    for s in range(0, len(query), chunk):
        q = query[s:s + chunk, None, :]
        t = np.clip(np.einsum("qij,ij->qi", q - a[None], d) / dd[None], 0.0, 1.0)
        foot = a[None] + t[..., None] * d[None]
        out[s:s + chunk] = np.sqrt(((q - foot) ** 2).sum(axis=2)).min(axis=1)
    return out

"""``fill_holes(mesh, guide="learned")``: the new vertices of each filled hole move to the
surface the learned model completes for the hole's patch of original vertices; a patch
whose moved vertices would make faces intersect keeps its faired positions."""

from __future__ import annotations

import numpy as np

from .. import _core
from ..errors import MeshError

GUIDES = ("fairing", "learned")


def guide_by_completion(vertices: np.ndarray, faces: np.ndarray, original_vertices: int, original_faces: int,
                        guide: str, patch_points: int = 2048, seed: int = 0) -> np.ndarray:
    """The vertices of a filled mesh with each patch's new vertices (index >=
    ``original_vertices``) moved along their normals onto the mean of their 3 nearest
    completed points (so the triangulation keeps its layout); the
    completion is :func:`~holefill_rs.learn.complete_patch` of half (P1) of the original
    vertices around the patch (the ``patch_points`` nearest, within 2.5 hole radii). ``guide="fairing"`` returns the
    vertices as they are."""
    if guide not in GUIDES:
        raise MeshError(f"unknown guide '{guide}' (choose from {', '.join(GUIDES)})")
    if guide == "fairing" or len(vertices) == original_vertices:
        return vertices
    from .complete import MIN_POINTS, complete_patch, default_model

    model = default_model()
    face_patch, _ = _core.patch_borders(vertices, faces, original_vertices, original_faces)
    new_faces = faces[original_faces:]
    vertex_patch = np.full(len(vertices), -1)
    for k in range(3):
        vertex_patch[new_faces[:, k]] = np.where(new_faces[:, k] >= original_vertices, face_patch, -1)
    original = np.ascontiguousarray(vertices[:original_vertices])
    if original_vertices < 2 * MIN_POINTS:
        return vertices
    rng = np.random.default_rng(seed)
    out = vertices.copy()
    crossings = _core.self_intersections(out, faces)
    normals = _core.vertex_normals(np.ascontiguousarray(out), faces)
    for patch in np.unique(vertex_patch[vertex_patch >= 0]):
        moved = np.flatnonzero(vertex_patch == patch)
        centre = out[moved].mean(0)
        # the patch: as in training, about 2.5 hole radii across (a hole of 15 % of it) or N points
        nearest = _core.k_nearest(original, centre[None], min(patch_points, original_vertices))[0]
        reach = 2.5 * np.linalg.norm(out[moved] - centre, axis=1).max()
        nearest = nearest[np.linalg.norm(original[nearest] - centre, axis=1) <= reach]
        if len(nearest) < 2 * MIN_POINTS:
            continue
        around = original[nearest]
        p1 = around[rng.choice(len(around), len(around) // 2, replace=False)]
        dense = np.ascontiguousarray(complete_patch(p1, model, seed=seed))
        targets = dense[_core.k_nearest(dense, np.ascontiguousarray(out[moved]), 3)].mean(1)
        before = out[moved].copy()
        offset = np.einsum("ij,ij->i", targets - out[moved], normals[moved])
        out[moved] = before + offset[:, None] * normals[moved]
        now = _core.self_intersections(out, faces)
        if now > crossings:
            out[moved] = before
    return out

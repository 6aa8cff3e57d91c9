"""The demo of the README: a closed shape the project generates itself, with several kinds
of holes cut into it, filled by the main pipeline (`fill_holes` with its defaults).

Outputs in the chosen folder: ``demo_input.ply`` (the holed mesh), ``demo_output.ply``
(the result), ``demo_report.json`` and ``demo_before_after.png``.
"""

from __future__ import annotations

import io
import time
from pathlib import Path
from typing import List, Tuple

import numpy as np

HOLE_KINDS = (
    "small round hole",
    "large round hole on a bulge (curved, non-planar)",
    "long narrow slot",
    "single missing triangle",
    "irregular hole with a sharp corner",
)


def make_shape(subdivisions: int = 4) -> Tuple[np.ndarray, np.ndarray]:
    """A closed, smooth, blobby genus-0 surface: a unit icosphere with radial bumps."""
    import trimesh

    sphere = trimesh.creation.icosphere(subdivisions=subdivisions)
    v = np.asarray(sphere.vertices, dtype=np.float64)
    x, y, z = v[:, 0], v[:, 1], v[:, 2]
    radius = 1.0 + 0.18 * np.sin(3.0 * x) * np.cos(2.0 * y) + 0.12 * z**2
    return v * radius[:, None] * np.array([1.3, 1.0, 0.9]), np.asarray(sphere.faces, dtype=np.int64)


def _faces_near(vertices: np.ndarray, faces: np.ndarray, center: np.ndarray, radius: float) -> np.ndarray:
    centroids = vertices[faces].mean(axis=1)
    return np.linalg.norm(centroids - center, axis=1) < radius


def cut_demo_holes(vertices: np.ndarray, faces: np.ndarray) -> Tuple[np.ndarray, List[str]]:
    """Faces to keep after cutting one hole of each kind in :data:`HOLE_KINDS`."""
    centroids = vertices[faces].mean(axis=1)
    remove = np.zeros(len(faces), dtype=bool)
    # small round hole
    remove |= _faces_near(vertices, faces, np.array([0.0, 0.0, 1.1]), 0.18)
    # large hole on the bulge along +x
    remove |= _faces_near(vertices, faces, vertices[np.argmax(vertices[:, 0])], 0.45)
    # a slot: a thin band around a short arc on the -y side
    band = (np.abs(centroids[:, 2]) < 0.05) & (centroids[:, 1] < -0.6) & (np.abs(centroids[:, 0]) < 0.5)
    remove |= band
    # one missing triangle on the -x side
    remove[int(np.argmin(centroids[:, 0]))] = True
    # an irregular hole with a corner: the union of two offset discs on the -z side
    bottom = vertices[np.argmin(vertices[:, 2])]
    remove |= _faces_near(vertices, faces, bottom + np.array([0.15, 0.0, 0.0]), 0.2)
    remove |= _faces_near(vertices, faces, bottom + np.array([-0.1, 0.2, 0.0]), 0.16)
    return ~remove, list(HOLE_KINDS)


def make_demo_mesh() -> Tuple[np.ndarray, np.ndarray]:
    """The holed demo mesh: :func:`make_shape` with :func:`cut_demo_holes` applied."""
    vertices, faces = make_shape()
    keep, _ = cut_demo_holes(vertices, faces)
    return vertices, faces[keep]


def render_before_after(before, after, highlight_before, highlight_after, path: str, *,
                        figsize=(11, 5.5), dpi: int = 110) -> None:
    """Writes a two-panel PNG of two meshes, with the faces in each ``highlight`` mask (the
    faces around the holes before, the new faces after) drawn in red; ``figsize`` (inches)
    and ``dpi`` set its size (the batch report's thumbnails are small)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from .io import write_bytes_atomic

    fig = plt.figure(figsize=figsize, dpi=dpi)
    light = np.array([0.4, -0.5, 0.8])
    light /= np.linalg.norm(light)
    panels = [(before, highlight_before, "before"), (after, highlight_after, "after")]
    for i, ((v, f), mark, title) in enumerate(panels):
        ax = fig.add_subplot(1, 2, i + 1, projection="3d")
        tri = v[f]
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
        shade = 0.35 + 0.65 * np.clip(n @ light, 0.0, 1.0)
        base = np.where(mark[:, None], [[0.95, 0.25, 0.2]], [[0.55, 0.7, 0.9]])
        colors = np.c_[base * shade[:, None], np.ones_like(shade)]
        ax.add_collection3d(Poly3DCollection(tri, facecolors=colors, edgecolors=(0, 0, 0, 0.08), linewidths=0.2))
        lo, hi = v.min(axis=0), v.max(axis=0)
        mid, half = (lo + hi) / 2, (hi - lo).max() / 2
        for set_lim, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), mid):
            set_lim(c - half, c + half)
        ax.view_init(elev=20, azim=-50)
        ax.set_axis_off()
        ax.set_title(f"{title}: {len(f)} faces, {int(mark.sum())} in red")
    fig.subplots_adjust(left=0, right=1, bottom=0, top=0.92, wspace=0)
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    write_bytes_atomic(path, buffer.getvalue())
    plt.close(fig)


def faces_touching(faces: np.ndarray, holes) -> np.ndarray:
    """Mask of the faces with a corner on one of ``holes``' loops."""
    on_loop = np.zeros(int(faces.max()) + 1, dtype=bool)
    for hole in holes:
        on_loop[np.asarray(hole.vertices)] = True
    return on_loop[faces].any(axis=1)


def run(outdir: str, console) -> dict:
    """Runs the demo into ``outdir`` and returns its report."""
    from . import api
    from .io import save_mesh, write_json

    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    vertices, faces = make_demo_mesh()
    save_mesh(str(out / "demo_input.ply"), vertices, faces)
    holes = api.detect_holes((vertices, faces))
    console.info(f"demo mesh: {len(vertices)} vertices, {len(faces)} faces, {len(holes)} holes cut "
                 f"({', '.join(HOLE_KINDS)})")
    result, fill_report = api.fill_holes((vertices, faces))
    holes_after = api.detect_holes(result)
    console.info(f"filled {fill_report.filled} of {len(fill_report.holes)} holes "
                 f"({', '.join(h.method or h.status for h in fill_report.holes)}), "
                 f"{holes_after and len(holes_after) or 0} left open, in {fill_report.seconds:.3f} s")
    save_mesh(str(out / "demo_output.ply"), *result)
    report = {
        "input": {"vertices": int(len(vertices)), "faces": int(len(faces))},
        "hole_kinds": list(HOLE_KINDS),
        "holes": holes.to_dict(),
        "fill": fill_report.to_dict(),
        "output": {"vertices": int(len(result[0])), "faces": int(len(result[1])),
                   "holes_left": len(holes_after)},
        "seconds": round(time.perf_counter() - t0, 3),
    }
    write_json(str(out / "demo_report.json"), report)
    new_faces = np.arange(len(result[1])) >= len(faces)
    render_before_after((vertices, faces), result, faces_touching(faces, holes), new_faces,
                        str(out / "demo_before_after.png"))
    console.info(f"wrote {out}/demo_input.ply, demo_output.ply, demo_report.json, demo_before_after.png")
    return report

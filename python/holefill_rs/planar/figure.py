"""Step 6 of the planar workflow: a figure like the paper's (points, boundary, holes
coloured, new triangles) as PNG.
"""

from __future__ import annotations

import numpy as np

from .workflow import PlanarResult


def save_figure(result: PlanarResult, path) -> None:
    """A PNG like the paper's figures: left, the control points, the boundary and the
    triangulation with its holes coloured; right, the mesh after filling with the new
    triangles in red. Written atomically."""
    import io as _io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection

    from ..io import write_bytes_atomic

    fig, axes = plt.subplots(1, 2, figsize=(12, 6), dpi=100)
    colours = plt.get_cmap("tab10")
    for ax, title in zip(axes, ["triangulation and holes", f"after {result.options.method.upper()}"]):
        if result.image is not None:
            h, w = result.image.shape
            ax.imshow(result.image, cmap="gray", extent=(-0.5, w - 0.5, -0.5, h - 0.5), alpha=0.35,
                      vmin=0, vmax=1)
        ax.set_aspect("equal")
        ax.set_title(title)
        ax.set_xticks([])
        ax.set_yticks([])
    p, t = result.before_points, result.before_triangles
    ax = axes[0]
    if len(t):
        ax.triplot(p[:, 0], p[:, 1], t, color="0.45", lw=0.4)
    for i, hole in enumerate(result.holes):
        ax.add_collection(PolyCollection(p[t[hole.triangles]], facecolor=colours(i % 10), alpha=0.55,
                                         edgecolor="none"))
    b = p[np.r_[np.arange(result.counts.get("boundary_points", len(result.boundary))), 0]]
    ax.plot(b[:, 0], b[:, 1], color="tab:blue", lw=1.2, label="boundary")
    ax.plot(p[:, 0], p[:, 1], ".", color="k", ms=2.5, label=f"{len(p)} control points")
    ax.legend(loc="lower right", fontsize=8)
    ax = axes[1]
    q, f, new = result.points, result.triangles, result.new_triangles
    if len(f):
        ax.triplot(q[:, 0], q[:, 1], f[~new] if (~new).any() else f[:0], color="0.45", lw=0.4)
    if new.any():
        ax.add_collection(PolyCollection(q[f[new]], facecolor=(1, 0.85, 0.85), edgecolor="tab:red", lw=0.6))
    bb = q[np.r_[result.boundary, result.boundary[:1]]]
    ax.plot(bb[:, 0], bb[:, 1], color="tab:blue", lw=1.2)
    tab = result.table()
    ax.text(0.01, 0.01, f"vertices {tab['vertices_before']} → {tab['vertices_after']}, triangles "
            f"{tab['triangles_before']} → {tab['triangles_after']}, fill {tab['fill_time_s'] * 1e3:.1f} ms",
            transform=ax.transAxes, fontsize=8, va="bottom")
    for ax in axes:
        ax.autoscale_view()
    fig.tight_layout()
    buffer = _io.BytesIO()
    fig.savefig(buffer, format="png")
    plt.close(fig)
    write_bytes_atomic(path, buffer.getvalue())

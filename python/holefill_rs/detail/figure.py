"""The figure of a detail recovery, like Fig. 6 of Wang, Hu et al. 2017: the holed input,
the smooth fill, the detailed fill, and the source regions in colour (matplotlib, loaded
only here)."""

from __future__ import annotations

import numpy as np

from ..errors import MeshError


def save_detail_figure(holed, smooth, detailed, report, path: str, *, dpi: int = 110) -> None:
    """Writes a PNG of four panels: around the first hole with a detail report, the holed
    input, the smooth fill and the detailed fill (new faces tinted), and the source region
    (faces within r1 of the winning patches' centres, blue), seen from the same direction."""
    import io

    try:
        import matplotlib
    except ImportError:
        raise MeshError("the detail figure needs matplotlib (pip install matplotlib)") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection

    from ..io import write_bytes_atomic

    hv, hf_ = np.asarray(holed[0], dtype=float), np.asarray(holed[1], dtype=np.int64)
    sv, sf = np.asarray(smooth[0], dtype=float), np.asarray(smooth[1], dtype=np.int64)
    dv, df = np.asarray(detailed[0], dtype=float), np.asarray(detailed[1], dtype=np.int64)
    entries = [h for h in report.holes if h.status == "filled" and h.detail and h.detail.get("radius")]
    n_in = report.input_vertices
    new_faces = np.arange(report.input_faces, len(df))
    if entries:
        d = entries[0].detail
        centre = np.asarray(d["target_centre"] if d.get("target_centre") else dv[n_in:].mean(0))
        radius = 1.5 * d["radius"]
    else:
        d, centre = None, dv[n_in:].mean(0) if len(dv) > n_in else dv.mean(0)
        radius = 0.25 * float(np.linalg.norm(dv.max(0) - dv.min(0)))
    def panel(ax, v, f, title, colour_new=None, at=None, tint=(1.0, 0.9, 0.8)):
        middle = centre if at is None else at
        keep = np.linalg.norm(v[f].mean(1) - middle, axis=1) < radius
        faces = f[keep]
        n = np.cross(v[faces[:, 1]] - v[faces[:, 0]], v[faces[:, 2]] - v[faces[:, 0]])
        normal = _unit(n.sum(0))  # seen from the mean normal of the faces around the panel's centre
        a = _unit(np.cross(normal, [1.0, 0, 0] if abs(normal[0]) < 0.9 else [0, 1.0, 0]))
        b = np.cross(normal, a)
        light = _unit(normal + 0.5 * a + 0.5 * b)
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
        shade = np.clip(n @ light, 0, 1) * 0.8 + 0.2
        front = n @ normal > -0.2
        depth = (v[faces].mean(1) - middle) @ normal
        order = np.argsort(depth)
        order = order[front[order]]
        colours = np.c_[shade, shade, shade]
        if colour_new is not None:
            is_new = np.isin(np.flatnonzero(keep), colour_new)
            colours[is_new] = colours[is_new] * np.asarray(tint)
        rel = v - middle
        xy = np.stack([rel[faces] @ a, rel[faces] @ b], axis=-1)
        ax.add_collection(PolyCollection(xy[order], facecolors=colours[order], edgecolors="none"))
        ax.set_xlim(-radius, radius)
        ax.set_ylim(-radius, radius)
        ax.set_aspect("equal")
        ax.set_axis_off()
        ax.set_title(title, fontsize=9)

    fig, axes = plt.subplots(1, 4, figsize=(13, 3.6), dpi=dpi)
    panel(axes[0], hv, hf_, "holed input")
    panel(axes[1], sv, sf, "smooth fill", colour_new=new_faces)
    panel(axes[2], dv, df, "detailed fill" if d is None or d["status"] == "recovered" else
          f"detail kept smooth: {d['reason']}"[:60], colour_new=new_faces)
    if d is not None and d.get("source_centres"):
        sources = np.asarray(d["source_centres"])
        near_source = np.linalg.norm(dv[df].mean(1)[:, None, :] - sources[None], axis=2).min(1) < d["radius"]
        panel(axes[3], dv, df, "source region (blue)", colour_new=np.flatnonzero(near_source),
              at=sources[0], tint=(0.55, 0.7, 1.0))
    else:
        axes[3].set_axis_off()
        axes[3].set_title("no source region", fontsize=9)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    plt.close(fig)
    write_bytes_atomic(path, buffer.getvalue())


def _unit(v: np.ndarray) -> np.ndarray:
    return v / (np.linalg.norm(v) or 1.0)

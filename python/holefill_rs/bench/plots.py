"""The report's PNG plots: accuracy against missing area, time against boundary length and
against mesh size.
"""

from __future__ import annotations

from pathlib import Path
from typing import List, Sequence

from .accuracy import failed
from .numbers import fit_exponent, median


def write_plots(rows: List[dict], scaling: List[dict], names: List[str], ratios: Sequence[float], out_dir: Path,
           prefix: str) -> List[str]:
    """Writes the report's PNG plots into ``out_dir`` (names starting with ``prefix``) and
    returns their file names; none without matplotlib."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return []
    files = []
    markers = "osD^v<>ph*XP"
    # Chamfer vs missing ratio
    fig, ax = plt.subplots(figsize=(8, 5))
    colours = plt.get_cmap("tab20").colors
    for i, name in enumerate(names):
        xs, ys = [], []
        for r in ratios:
            med = median([row["chamfer"] / row["diagonal"] * 1e3 for row in rows
                           if row["tool"] == name and row["kind"] == "cut" and row["ratio"] == r
                           and row.get("chamfer") is not None and not failed(row)])
            if med is not None:
                xs.append(r * 100)
                ys.append(med)
        if xs:
            style = "-" if name.startswith("holefill") else "--"
            ax.plot(xs, ys, style, marker=markers[i % len(markers)], label=name, color=colours[i % len(colours)],
                    lw=2.5 if name == "holefill" else 1)
    ax.set_xlabel("missing area (%)")
    ax.set_ylabel("median Chamfer distance (×1e-3 of the bounding-box diagonal)")
    ax.set_title("Accuracy on disc holes cut from the closed models (median over each tool's filled cases)",
                 fontsize=10)
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    path = out_dir / f"{prefix}chamfer_vs_ratio.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    files.append(path.name)
    # time vs boundary length / mesh size
    for series, xlabel, fname, xkey in (("boundary", "hole boundary edges", "time_vs_boundary.png", "boundary_edges"),
                                        ("mesh", "mesh faces", "time_vs_mesh_size.png", "faces")):
        pts = [r for r in scaling if r.get("series") == series and r.get("status") == "ok"]
        if not pts and series == "mesh":
            continue
        fig, ax = plt.subplots(figsize=(8, 5))
        tools = sorted({r["tool"] for r in pts}, key=lambda n: (not n.startswith("holefill"), n))
        for i, name in enumerate(tools):
            p = sorted((r[xkey] or r["size"], r["seconds"]) for r in pts if r["tool"] == name)
            xs, ys = zip(*p)
            k = fit_exponent(xs, ys)
            ax.loglog(xs, ys, "-", marker=markers[i % len(markers)],
                      label=f"{name} (slope {k:.2f})" if k is not None else name)
        if series == "boundary":  # the cut cases too, as points (labelled when there is no scaling series)
            for i, name in enumerate(names):
                p = [(row["input_boundary_edges"], row["seconds"]) for row in rows
                     if row["tool"] == name and row["kind"] == "cut" and row.get("seconds")
                     and row.get("input_boundary_edges")]
                if p and (name in tools or not tools):
                    xs, ys = zip(*p)
                    k = tools.index(name) if name in tools else i
                    ax.scatter(xs, ys, s=8, alpha=0.3 if tools else 0.8, marker=markers[k % len(markers)],
                               label=None if tools else name)
            ax.set_xscale("log")
            ax.set_yscale("log")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("fill time (s)")
        ax.set_title("Time vs " + xlabel + (" (generated sphere cap; dots: cut cases)" if series == "boundary"
                                            else " (generated torus, ~100-edge hole)"))
        ax.grid(alpha=0.3, which="both")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
        fig.tight_layout()
        path = out_dir / f"{prefix}{fname}"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        files.append(path.name)
    return files

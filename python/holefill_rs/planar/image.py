"""Steps 1 and 2 of the planar workflow, from the image: the object's boundary (Canny edges
or an Otsu mask, the scanline step, outliers removed, thinned) and the control points
inside it (see :mod:`holefill_rs.planar`).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from ..errors import MeshError
from .geometry import distance_to_segments, points_in_polygon, polygon_area
from .options import PlanarOptions, as_points, make_options


def read_image(image) -> np.ndarray:
    """A grey image in [0, 1] (``float64 (H, W)``) from a file path or an array.

    Colour is converted to luminance; transparent pixels count as white. A missing file,
    a directory, an empty or unreadable file, or an image smaller than 8 × 8 pixels raises
    ``MeshError``.
    """
    if isinstance(image, (str, os.PathLike)):
        path = os.fspath(image)
        if not os.path.exists(path):
            raise MeshError(f"cannot read '{path}': no such file")
        if os.path.isdir(path):
            raise MeshError(f"cannot read '{path}': is a directory")
        if os.path.getsize(path) == 0:
            raise MeshError(f"cannot read '{path}': the file is empty")
        try:
            import warnings

            from skimage import io as skio

            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                array = skio.imread(path)
        except Exception as exc:  # noqa: BLE001 - any decoder failure is a bad image
            raise MeshError(f"cannot read '{path}': not an image, or a format that cannot be decoded "
                            f"({type(exc).__name__})") from None
        name = f"'{path}'"
    else:
        array = np.asarray(image)
        name = "the image"
    if array.dtype == object or array.size == 0:
        raise MeshError(f"cannot read {name}: not an image")
    array = np.squeeze(array)
    if array.ndim == 3 and array.shape[-1] in (2, 4):
        alpha = array[..., -1:].astype(np.float64)
        alpha = alpha / (np.iinfo(array.dtype).max if np.issubdtype(array.dtype, np.integer) else 1.0)
        colour = _unit(array[..., :-1])
        array = colour * alpha + (1.0 - alpha)
    if array.ndim == 3 and array.shape[-1] == 3:
        array = _unit(array) @ np.array([0.2125, 0.7154, 0.0721])
    elif array.ndim == 3 and array.shape[-1] == 1:
        array = _unit(array[..., 0])
    if array.ndim != 2:
        raise MeshError(f"cannot read {name}: expected a grey or colour image, got an array of shape {array.shape}")
    gray = _unit(array)
    if min(gray.shape) < 8:
        raise MeshError(f"cannot read {name}: {gray.shape[1]} × {gray.shape[0]} pixels is too small (at least 8 × 8)")
    if not np.isfinite(gray).all():
        raise MeshError(f"cannot read {name}: the image has non-finite values")
    return gray


def _unit(array: np.ndarray) -> np.ndarray:
    if array.dtype == bool:
        return array.astype(np.float64)
    if np.issubdtype(array.dtype, np.integer):
        return array.astype(np.float64) / float(np.iinfo(array.dtype).max)
    return np.clip(array.astype(np.float64), 0.0, 1.0)


def edge_map(gray: np.ndarray, sigma: float = 1.0, low: Optional[float] = None,
             high: Optional[float] = None) -> np.ndarray:
    """Canny edges (boolean ``(H, W)``) with the double threshold ``low``/``high``."""
    from skimage.feature import canny

    return canny(gray, sigma=sigma, low_threshold=low, high_threshold=high)


def threshold_mask(gray: np.ndarray) -> np.ndarray:
    """The object by Otsu's threshold (boolean ``(H, W)``): of the two sides of the
    threshold, the one that covers less of the image's border."""
    from skimage.filters import threshold_otsu

    if float(gray.max() - gray.min()) < 1e-9:
        return np.zeros(gray.shape, dtype=bool)
    t = threshold_otsu(gray)
    dark = gray <= t
    border = np.concatenate([dark[0], dark[-1], dark[:, 0], dark[:, -1]])
    return dark if border.mean() < 0.5 else ~dark


def scanline_points(mask: np.ndarray) -> np.ndarray:
    """The paper's scanline step: the first and last set pixel of every row and every
    column of ``mask``, as unique ``(row, column)`` pairs (``int (k, 2)``)."""
    mask = np.asarray(mask, dtype=bool)
    found = []
    rows = np.flatnonzero(mask.any(axis=1))
    if len(rows):
        first = mask[rows].argmax(axis=1)
        last = mask.shape[1] - 1 - mask[rows, ::-1].argmax(axis=1)
        found += [np.c_[rows, first], np.c_[rows, last]]
    cols = np.flatnonzero(mask.any(axis=0))
    if len(cols):
        first = mask[:, cols].argmax(axis=0)
        last = mask.shape[0] - 1 - mask[::-1, cols].argmax(axis=0)
        found += [np.c_[first, cols], np.c_[last, cols]]
    if not found:
        return np.zeros((0, 2), dtype=np.int64)
    return np.unique(np.concatenate(found).astype(np.int64), axis=0)


@dataclass
class Boundary:
    """The outer boundary traced from an image.

    Attributes
    ----------
    polygon : float64 (m, 2)
        The boundary after outlier removal and thinning, counter-clockwise, y up.
    dense : float64 (k, 2)
        The ordered scanline points after outlier removal (before thinning).
    scanline_points : int
        Points the scanline step found.
    outliers_removed : int
        Of those, points removed as outliers (off the main outline, or by the distance rule).
    user_points : int
        User points merged into the polygon.
    """

    polygon: np.ndarray
    dense: np.ndarray
    scanline_points: int
    outliers_removed: int
    user_points: int = 0


def pixel_to_xy(rc: np.ndarray, height: int) -> np.ndarray:
    """``(row, column)`` pixels of an image of ``height`` rows as ``(x, y)`` points, y up."""
    rc = np.asarray(rc, dtype=np.float64).reshape(-1, 2)
    return np.c_[rc[:, 1], (height - 1) - rc[:, 0]]


def user_to_xy(points, height: int, what: str) -> np.ndarray:
    """``(column, row)`` pixel positions a user gives as ``(x, y)`` points, y up (checked as
    :func:`~holefill_rs.planar.options.as_points` does)."""
    p = as_points(points, what)
    return np.c_[p[:, 0], (height - 1) - p[:, 1]] if len(p) else p


def _order_along_outline(region: np.ndarray, pixels: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Orders the pixels (``(row, col)``) of ``region``'s border along its outer contour;
    returns ``(ordered pixels, contour)``."""
    from scipy.spatial import cKDTree
    from skimage.measure import find_contours

    padded = np.pad(region.astype(np.float64), 1)
    contours = find_contours(padded, 0.5)
    contour = max(contours, key=len) - 1.0
    tree = cKDTree(contour)
    _, nearest = tree.query(pixels.astype(np.float64))
    # position along the contour: the nearest vertex, refined by the projection on the
    # segment that follows it
    nxt = contour[(nearest + 1) % len(contour)]
    seg = nxt - contour[nearest]
    t = np.einsum("ij,ij->i", pixels - contour[nearest], seg) / np.maximum(np.einsum("ij,ij->i", seg, seg), 1e-12)
    key = nearest + np.clip(t, -0.49, 0.49)
    return pixels[np.argsort(key, kind="stable")], contour


def _remove_spikes(polygon: np.ndarray, distance: float) -> Tuple[np.ndarray, int]:
    """Removes points farther than ``distance`` from the chord of their neighbours,
    repeatedly; returns the polygon and the number removed."""
    removed = 0
    p = polygon
    while len(p) > 3:
        prev, nxt = np.roll(p, 1, axis=0), np.roll(p, -1, axis=0)
        d = prev - nxt
        dd = np.maximum(np.einsum("ij,ij->i", d, d), 1e-300)
        t = np.clip(np.einsum("ij,ij->i", p - nxt, d) / dd, 0.0, 1.0)
        off = np.linalg.norm(p - (nxt + t[:, None] * d), axis=1)
        bad = off > distance
        if not bad.any():
            break
        # remove the worst of each run of neighbours, so that a wide spike shrinks from its tip
        worst = bad & (off >= np.roll(off, 1)) & (off >= np.roll(off, -1))
        if not worst.any():
            worst = bad
        p = p[~worst]
        removed += int(worst.sum())
    return p, removed


def _douglas_peucker(polygon: np.ndarray, tolerance: float) -> np.ndarray:
    """Indices of a closed polygon's points that keep it within ``tolerance``."""
    n = len(polygon)
    if n <= 3:
        return np.arange(n)
    far = int(np.argmax(np.linalg.norm(polygon - polygon[0], axis=1)))
    keep = {0, far}
    stack = [(0, far), (far, n)]
    while stack:
        i, j = stack.pop()
        if j - i < 2:
            continue
        a, b = polygon[i], polygon[j % n]
        idx = np.arange(i + 1, j)
        d = distance_to_segments(polygon[idx], a[None], b[None])
        k = int(np.argmax(d))
        if d[k] > tolerance:
            m = int(idx[k])
            keep.add(m)
            stack += [(i, m), (m, j)]
    return np.array(sorted(keep))


def _thin(polygon: np.ndarray, spacing: float, tolerance: float) -> np.ndarray:
    """Keeps the Douglas–Peucker corners and, between them, points about ``spacing`` apart."""
    n = len(polygon)
    corners = _douglas_peucker(polygon, tolerance)
    seg = np.linalg.norm(np.roll(polygon, -1, axis=0) - polygon, axis=1)
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    keep = []
    for c0, c1 in zip(corners, np.r_[corners[1:], corners[0] + n]):
        keep.append(c0)
        start, stop = arc[c0], arc[c1] if c1 <= n else arc[n] + arc[c1 - n]
        last = start
        for i in range(c0 + 1, c1):
            s = arc[i] if i <= n else arc[n] + arc[i - n]
            if s - last >= spacing and stop - s >= 0.5 * spacing:
                keep.append(i % n)
                last = s
    keep = np.array(keep)
    _, first = np.unique(keep, return_index=True)
    return polygon[keep[np.sort(first)]]


def _insert_points(polygon: np.ndarray, extra: np.ndarray) -> np.ndarray:
    """Inserts each extra point where it lengthens the polygon least."""
    p = [tuple(q) for q in polygon]
    for q in extra:
        arr = np.asarray(p)
        nxt = np.roll(arr, -1, axis=0)
        cost = np.linalg.norm(arr - q, axis=1) + np.linalg.norm(nxt - q, axis=1) - np.linalg.norm(nxt - arr, axis=1)
        i = int(np.argmin(cost))
        p.insert(i + 1, (float(q[0]), float(q[1])))
    return np.asarray(p, dtype=np.float64)


def _object_edges(gray: np.ndarray, opts: PlanarOptions) -> Tuple[np.ndarray, np.ndarray]:
    """``(pixels the scanline step scans, Canny edges)`` for the options' boundary source."""
    edges = edge_map(gray, opts.sigma, opts.canny_low, opts.canny_high)
    if opts.boundary_source == "canny":
        return edges, edges
    mask = threshold_mask(gray)
    return (mask if opts.boundary_source == "threshold" else (mask | edges)), edges


def trace_boundary(gray: np.ndarray, options: Optional[PlanarOptions] = None, *,
                   boundary_points=None, **overrides) -> Boundary:
    """The object's outer boundary (:class:`Boundary`) from a grey image (step 1).

    Raises ``MeshError`` when the image shows no object (no edge, or a uniform image) or the
    traced outline is too small to be a polygon.
    """
    opts = make_options(options, overrides)
    gray = np.asarray(gray, dtype=np.float64)
    height, width = gray.shape
    if float(gray.max() - gray.min()) < 1e-6:
        raise MeshError("the image is uniform (all one colour): no object to trace")
    scanned, _ = _object_edges(gray, opts)
    pixels = scanline_points(scanned)
    if len(pixels) < 3:
        raise MeshError(f"no object found: {opts.boundary_source} found {len(pixels)} boundary pixels "
                        f"(try lower --canny-low/--canny-high or --boundary threshold)")
    from skimage.measure import label

    # the region the scanlines enclose: inside the first/last pixel of its row and column
    rows = scanned.any(axis=1)
    cols = scanned.any(axis=0)
    r_first = np.where(rows, scanned.argmax(axis=1), width)
    r_last = np.where(rows, width - 1 - scanned[:, ::-1].argmax(axis=1), -1)
    c_first = np.where(cols, scanned.argmax(axis=0), height)
    c_last = np.where(cols, height - 1 - scanned[::-1].argmax(axis=0), -1)
    cc, rr = np.meshgrid(np.arange(width), np.arange(height))
    region = ((cc >= r_first[:, None]) & (cc <= r_last[:, None]) & (rr >= c_first[None, :]) & (rr <= c_last[None, :]))
    labels = label(region, connectivity=2)
    if labels.max() == 0:
        raise MeshError("no object found in the image")
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    main = labels == int(np.argmax(sizes))
    on_main = main[pixels[:, 0], pixels[:, 1]]
    off_outline = int((~on_main).sum())
    pixels = pixels[on_main]
    if len(pixels) < 3 or main.sum() < 9:
        raise MeshError(f"no object found: the traced outline has {len(pixels)} pixels")
    ordered, _ = _order_along_outline(main, pixels)
    dense = pixel_to_xy(ordered, height)
    dense, spikes = _remove_spikes(dense, opts.outlier_distance)
    if polygon_area(dense) < 0:
        dense = dense[::-1].copy()
    if len(dense) < 3 or abs(polygon_area(dense)) < 1.0:
        raise MeshError("no object found: the traced boundary encloses no area")
    spacing = opts.spacing if opts.spacing is not None else max(3.0, max(height, width) / 40.0)
    polygon = _thin(dense, spacing, opts.corner_tolerance)
    extra = user_to_xy(boundary_points, height, "boundary_points") if boundary_points is not None else np.zeros((0, 2))
    if len(extra):
        polygon = _insert_points(polygon, extra)
    if len(polygon) < 3:
        raise MeshError("no object found: the traced boundary has fewer than 3 points")
    return Boundary(polygon=polygon, dense=dense, scanline_points=int(len(on_main)),
                    outliers_removed=off_outline + spikes, user_points=int(len(extra)))


def interior_control_points(gray: np.ndarray, boundary: Boundary, spacing: float,
                            options: Optional[PlanarOptions] = None) -> np.ndarray:
    """Control points inside the object from its Canny edges, at least ``spacing / 2`` from
    the boundary (y-up coordinates): one point for each small mark (a connected set of edge
    pixels no wider than ``spacing``, such as a dot drawn on the object) and one per
    ``spacing`` grid cell along longer feature lines."""
    opts = options or PlanarOptions()
    edges = edge_map(gray, opts.sigma, opts.canny_low, opts.canny_high)
    rc = np.argwhere(edges)
    if len(rc) == 0:
        return np.zeros((0, 2))
    xy = pixel_to_xy(rc, gray.shape[0])
    poly = boundary.polygon
    inside = points_in_polygon(xy, poly)
    xy = xy[inside]
    if len(xy) == 0:
        return xy
    from scipy.spatial import cKDTree

    dense = boundary.dense
    d, _ = cKDTree(dense).query(xy)
    d = np.minimum(d, distance_to_segments(xy, poly, np.roll(poly, -1, axis=0)))
    far = d >= 0.5 * spacing
    xy, rc = xy[far], rc[inside][far]
    if len(xy) == 0:
        return xy
    from skimage.measure import label

    mask = np.zeros(edges.shape, dtype=bool)
    mask[rc[:, 0], rc[:, 1]] = True
    labels = label(mask, connectivity=2)[rc[:, 0], rc[:, 1]]
    out = []
    order = np.argsort(labels, kind="stable")
    splits = np.flatnonzero(np.diff(labels[order])) + 1
    for group in np.split(order, splits):
        g = xy[group]
        if np.linalg.norm(g.max(axis=0) - g.min(axis=0)) <= spacing:
            # a small mark (a dot, a cross): one point at its pixel nearest to its centre
            out.append(g[np.argmin(np.linalg.norm(g - g.mean(axis=0), axis=1))][None])
            continue
        # a longer feature line: one pixel per grid cell, the one nearest the cell's centre
        cells = np.floor(g / spacing).astype(np.int64)
        centre = (cells + 0.5) * spacing
        o = np.lexsort((np.linalg.norm(g - centre, axis=1), cells[:, 1], cells[:, 0]))
        _, first = np.unique(cells[o], axis=0, return_index=True)
        out.append(g[o[first]])
    return np.concatenate(out)

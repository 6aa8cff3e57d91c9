"""The benchmark's meshes: the shared models and their variants (``-closed``, ``-x4``,
``-noisy``), and the generated ones (icosphere, a sphere with a graded hole of a chosen
boundary length, a torus of a chosen size with one hole).
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import List, Tuple

import numpy as np

from .metrics import compact


def icosphere(subdivisions: int) -> Tuple[np.ndarray, np.ndarray]:
    """A unit icosphere (closed, 20 * 4**subdivisions faces, outward winding)."""
    t = (1.0 + 5 ** 0.5) / 2.0
    v = np.array([[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t],
                  [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]], dtype=np.float64)
    f = np.array([[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4], [11, 10, 2],
                  [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5],
                  [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]], dtype=np.int64)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    for _ in range(subdivisions):
        edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
        uniq, inv = np.unique(edges, axis=0, return_inverse=True)
        inv = inv.reshape(-1)
        mid = v[uniq].mean(axis=1)
        mid /= np.linalg.norm(mid, axis=1, keepdims=True)
        m = len(f)
        a, b, c = inv[:m] + len(v), inv[m:2 * m] + len(v), inv[2 * m:] + len(v)
        v = np.vstack([v, mid])
        f = np.concatenate([np.c_[f[:, 0], a, c], np.c_[f[:, 1], b, a], np.c_[f[:, 2], c, b], np.c_[a, b, c]])
    return v, f


def subdivide(vertices: np.ndarray, faces: np.ndarray, levels: int = 1) -> Tuple[np.ndarray, np.ndarray]:
    """Midpoint subdivision, ``4**levels`` faces per face: the same piecewise-flat surface
    at a finer resolution (edges halved per level, orientation kept). Vertices come first
    in their order, then one per edge of each level."""
    v, f = np.asarray(vertices, dtype=np.float64), np.asarray(faces, dtype=np.int64)
    for _ in range(levels):
        edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
        uniq, inv = np.unique(edges, axis=0, return_inverse=True)
        inv = inv.reshape(-1) + len(v)
        m = len(f)
        a, b, c = inv[:m], inv[m:2 * m], inv[2 * m:]
        v = np.vstack([v, v[uniq].mean(axis=1)])
        f = np.concatenate([np.c_[f[:, 0], a, c], np.c_[f[:, 1], b, a], np.c_[f[:, 2], c, b], np.c_[a, b, c]])
    return v, f


def vertex_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Area-weighted unit vertex normals (zero where a vertex has no face area)."""
    v, f = np.asarray(vertices, dtype=np.float64), np.asarray(faces, dtype=np.int64)
    fn = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    n = np.zeros_like(v)
    for k in range(3):
        np.add.at(n, f[:, k], fn)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return np.divide(n, length, out=np.zeros_like(n), where=length > 0)


def add_normal_noise(vertices: np.ndarray, faces: np.ndarray, share: float, seed: int = 0) -> np.ndarray:
    """The vertices moved along their normals by normal (Gaussian) noise of standard
    deviation ``share`` of the bounding-box diagonal: a scan's measurement noise."""
    v = np.asarray(vertices, dtype=np.float64)
    diag = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
    rng = np.random.default_rng(seed)
    return v + vertex_normals(v, faces) * rng.normal(0.0, share * diag, size=(len(v), 1))


#: Relative standard deviation of the noise of the benchmark's ``-noisy`` variants.
NOISE_SHARE = 0.001


def load_model(name: str, models_dir: Path) -> Tuple[np.ndarray, np.ndarray]:
    """A shared model (welded and cleaned with ``clean(non_destructive=True)``), a
    generated one (``icosphere``), or a variant made from one by suffixes, applied in
    order: ``-closed`` (its holes filled by holefill's default fill: the bunny's real scan
    holes under its base), ``-x4`` / ``-x16`` (one / two levels of :func:`subdivide`),
    ``-noisy`` (:func:`add_normal_noise` of ``NOISE_SHARE`` of the diagonal, seed 0), e.g.
    ``stanford-bunny-closed-x4``."""
    from .. import api, io

    base, suffixes = name, []
    for suffix in ("-noisy", "-x16", "-x4", "-closed"):
        if base.endswith(suffix):
            base = base[: -len(suffix)]
            suffixes.insert(0, suffix)
    if base == "icosphere":
        v, f = icosphere(3)
    else:
        path = Path(models_dir) / f"{base}.obj"
        if not path.is_file():
            raise FileNotFoundError(f"model {base} not found at {path}")
        v, f = io.load_mesh(str(path))
        (v, f), _ = api.clean((v, f), non_destructive=True)
    v, f = np.asarray(v, dtype=np.float64), np.asarray(f, dtype=np.int64)
    for suffix in suffixes:
        if suffix == "-closed":
            (v, f), report = api.fill_holes((v, f))
            if report.left_open:
                raise ValueError(f"model {name}: the fill left {report.left_open} hole(s) of {base} open")
            v, f = np.asarray(v, dtype=np.float64), np.asarray(f, dtype=np.int64)
        elif suffix == "-noisy":
            v = add_normal_noise(v, f, NOISE_SHARE, seed=0)
        else:
            v, f = subdivide(v, f, 1 if suffix == "-x4" else 2)
    return v, f


def _zip_rings(a0: int, n0: int, a1: int, n1: int) -> np.ndarray:
    """Triangles joining ring ``a0 .. a0+n0-1`` and ring ``a1 .. a1+n1-1`` (vertices at
    equal angle steps from angle 0), walking both by angle."""
    tris, i, j = [], 0, 0
    while i < n0 or j < n1:
        next_a = (i + 1) / n0 if i < n0 else 2.0
        next_b = (j + 1) / n1 if j < n1 else 2.0
        if next_a <= next_b:
            tris.append((a0 + i % n0, a0 + (i + 1) % n0, a1 + j % n1))
            i += 1
        else:
            tris.append((a0 + i % n0, a1 + (j + 1) % n1, a1 + j % n1))
            j += 1
    return np.array(tris, dtype=np.int64)


def graded_sphere_hole(h: int, cap_deg: float = 40.0, full_rows: int = 3) -> Tuple[np.ndarray, np.ndarray]:
    """A unit sphere with one round hole of exactly ``h`` boundary edges around the north
    pole (a cap of ``cap_deg`` degrees removed). ``full_rows`` rows of ``h`` vertices
    follow the hole; after them the edge length grows by 1.5 per row, so the mesh has O(h)
    well-shaped faces; a fan to the south pole closes it."""
    if h < 8:
        raise ValueError("h must be at least 8")
    theta = math.radians(cap_deg)
    e = 2 * math.pi * math.sin(theta) / h
    rows: List[Tuple[float, int]] = [(theta, h)]
    while True:
        theta_next = theta + 0.87 * e
        e_next = e if len(rows) <= full_rows else 1.5 * e
        if math.pi - theta_next < e_next:
            break
        n = h if len(rows) <= full_rows else max(6, int(round(2 * math.pi * math.sin(theta_next) / e_next)))
        theta, e = theta_next, e_next
        rows.append((theta, n))
    verts, starts, count = [], [], 0
    for th, k in rows:
        phi = 2 * math.pi * np.arange(k) / k
        starts.append(count)
        count += k
        verts.append(np.c_[math.sin(th) * np.cos(phi), math.sin(th) * np.sin(phi), np.full(k, math.cos(th))])
    faces = [_zip_rings(starts[i], rows[i][1], starts[i + 1], rows[i + 1][1]) for i in range(len(rows) - 1)]
    k, s = rows[-1][1], starts[-1]
    j = np.arange(k)
    faces.append(np.c_[s + j, s + (j + 1) % k, np.full(k, count)])
    v = np.vstack(verts + [np.array([[0.0, 0.0, -1.0]])])
    f = np.concatenate(faces).astype(np.int64)
    normals = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    flip = np.einsum("ij,ij->i", normals, v[f].mean(axis=1)) < 0
    f[flip] = f[flip][:, ::-1]
    return v, f


def torus_with_hole(target_faces: int, hole_radius_cells: float = 12.0) -> Tuple[np.ndarray, np.ndarray]:
    """A closed torus grid of about ``target_faces`` faces (2 * n * m, n = 2m) with one
    hole of about 100 boundary edges whatever the size (the faces within
    ``hole_radius_cells`` grid cells of one point removed)."""
    m = max(8, int(round(math.sqrt(target_faces / 4.0))))
    n = 2 * m
    R, r = 1.0, 0.4
    i, j = np.meshgrid(np.arange(n), np.arange(m), indexing="ij")
    u, w = 2 * math.pi * i / n, 2 * math.pi * j / m
    v = np.c_[((R + r * np.cos(w)) * np.cos(u)).ravel(), ((R + r * np.cos(w)) * np.sin(u)).ravel(),
              (r * np.sin(w)).ravel()]
    idx = lambda a, b: (a % n) * m + (b % m)  # noqa: E731
    a, b = i.ravel(), j.ravel()
    q0, q1, q2, q3 = idx(a, b), idx(a + 1, b), idx(a + 1, b + 1), idx(a, b + 1)
    f = np.concatenate([np.c_[q0, q1, q2], np.c_[q0, q2, q3]])
    ci, cj = n / 2.0, m / 4.0
    cell_i = np.concatenate([a, a]) + 0.5
    cell_j = np.concatenate([b, b]) + 0.5
    keep = (cell_i - ci) ** 2 + (cell_j - cj) ** 2 > hole_radius_cells ** 2
    return compact(v, f[keep])




def default_models_dir() -> Path:
    """``$HOLEFILL_MODELS_DIR``, else ``../shared/data/models`` from the working directory
    (the repository root under ``make``), else the same beside this source tree."""
    env = os.environ.get("HOLEFILL_MODELS_DIR")
    if env:
        return Path(env)
    candidates = [Path.cwd().parent / "shared" / "data" / "models",
                  Path(__file__).resolve().parents[3].parent / "shared" / "data" / "models"]
    for c in candidates:
        if c.is_dir():
            return c
    return candidates[0]
